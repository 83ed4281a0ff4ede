"""The jump trajectory optimization (jump-trajopt) from Python."""

from __future__ import annotations

import json
import os
from typing import Any

import numpy as np

from . import _a1jump


def solve_jump(
    x_m: float,
    z_m: float,
    *,
    settings: dict[str, Any] | None = None,
    save: str | os.PathLike[str] | None = None,
    robot: str | os.PathLike[str] | None = None,
) -> dict[str, Any]:
    """Optimizes the jump from the crouch to a landing ``x_m`` ahead and ``z_m`` up (m) with
    the planar 5-link model, direct collocation and SQP (Rust ``jump_trajopt::solve``; the GIL
    is released). This takes about a minute per jump at the default settings.

    Args:
        x_m, z_m: the goal (trunk displacement to touchdown, platform height), m.
        settings: a dict overlaid on ``TrajoptSettings`` defaults, e.g.
            ``{"sqp": {"max_iterations": 20}, "power_limit": True}``.
        save: write the 1 ms trajectory file here (what ``JumpEnv(trajectories=...)`` loads);
            it records the robot.
        robot: a robot folder (URDF + ``robot.toml``, e.g. ``"assets/go1"``): its planar model
            and motor constants (``settings`` is merged over them); None: the bundled A1.

    Returns:
        ``status`` ("converged", "max-iterations", ...: non-convergence is not an error),
        ``stats`` (iterations, ``violation_inf`` = max-norm constraint violation, cost, time),
        ``goal``, ``peak_voltage_v``, ``peak_power_w``, ``max_foot_drift_m``, and the knots as
        arrays: ``t_s`` (K,), ``phase`` (K,) names, ``midpoint`` (K,) bool (the Hermite-Simpson
        interval midpoints; False for grid knots), ``q``/``qd``/``qdd`` (K, 7) as
        ``[x, z, pitch, thigh_F, calf_F, thigh_R, calf_R]``, ``tau_nm`` (K, 4) planar torques,
        ``force_n`` (K, 2, 2) front/rear foot forces (world x, z; NaN when not in contact).

    Raises:
        ValueError: goal out of range, NaN, bad settings.
        OSError: ``save`` cannot be written.
    """
    raw = _a1jump.solve_jump_json(
        float(x_m),
        float(z_m),
        json.dumps(settings) if settings is not None else None,
        os.fspath(save) if save is not None else None,
        os.fspath(robot) if robot is not None else None,
    )
    solution = json.loads(raw)
    knots = solution.pop("knots")
    nan2 = [np.nan, np.nan]
    solution.update(
        t_s=np.array([k["t_s"] for k in knots], dtype=np.float64),
        phase=[k["phase"] for k in knots],
        midpoint=np.array([k.get("midpoint", False) for k in knots], dtype=bool),
        q=np.array([k["q"] for k in knots], dtype=np.float64),
        qd=np.array([k["qd"] for k in knots], dtype=np.float64),
        qdd=np.array([k["qdd"] for k in knots], dtype=np.float64),
        tau_nm=np.array([k["tau_nm"] for k in knots], dtype=np.float64),
        force_n=np.array(
            [[f if f is not None else nan2 for f in k["force_n"]] for k in knots],
            dtype=np.float64,
        ),
    )
    return solution
