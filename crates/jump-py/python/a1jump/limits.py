"""The motor limits (paper, Algorithm 1) over numpy arrays."""

from __future__ import annotations

import json
from typing import Any

import numpy as np

from . import _a1jump


def apply_limits(
    tau: Any,
    qdot: Any,
    mode: str = "voltage-and-power",
    *,
    params: str | dict[str, float] = "a1",
) -> np.ndarray:
    """Limits joint torques ``tau`` (N m) at joint speeds ``qdot`` (rad/s) as the motors and
    the battery allow (Rust ``motor_limits::MotorModel::apply``).

    Args:
        tau: shape ``(n,)`` (one robot, ``1 <= n <= 64`` motors) or ``(batch, n)`` (each row
            limited on its own: the battery-power stage couples the motors of one row).
        qdot: joint speeds, the shape of ``tau``.
        mode: "saturate" (clip to the torque limit), "voltage" (motor voltage then clip), or
            "voltage-and-power" (then the battery-power scale).
        params: "a1" (gear ratio 9, the paper's), "a1-lab-gear" (8.5), or a dict of
            ``MotorParams`` fields overriding the A1's (e.g. ``{"battery_power_w": 800.0}``).

    Returns:
        The limited torques, a new float64 array of the shape of ``tau``.

    Raises:
        ValueError: shape mismatch, NaN or infinite input, unknown mode or parameters.
    """
    tau = np.asarray(tau, dtype=np.float64)
    qdot = np.asarray(qdot, dtype=np.float64)
    if isinstance(params, dict):
        return _a1jump.apply_limits(tau, qdot, mode, None, json.dumps(params))
    return _a1jump.apply_limits(tau, qdot, mode, params, None)
