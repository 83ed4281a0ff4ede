"""The single jump environment as a ``gymnasium.Env``."""

from __future__ import annotations

import json
import os
from typing import Any, SupportsFloat

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from . import _a1jump


def _trajectory_paths(trajectories: Any) -> list[str] | None:
    if trajectories is None:
        return None
    if isinstance(trajectories, (str, os.PathLike)):
        return [os.fspath(trajectories)]
    return [os.fspath(p) for p in trajectories]


def _settings_json(settings: dict[str, Any] | None) -> str | None:
    if settings is None:
        return None
    if not isinstance(settings, dict):
        raise TypeError(f"settings must be a dict (EnvSettings fields), got {type(settings).__name__}")
    return json.dumps(settings)


class JumpEnv(gym.Env[np.ndarray, np.ndarray]):
    """The A1 jump MDP (paper Sections III-B and IV) on MuJoCo, run by the Rust engine.

    Each ``reset`` places the robot on its per-episode blocks (one under the front feet, one
    under the rear feet, by default), lets it settle compliantly (0.3 s) and redraws a start whose
    trunk is more than 0.5 rad from level; each ``step`` runs 20 control steps (1 kHz physics,
    the policy at 50 Hz) of the tracking controller with the action's foot offsets,
    ``action * max_offset_m`` per component (``settings["controller"]["max_offset_m"]``, the
    paper's 0.05 m by default). The step that reaches the end of the contact phases also
    simulates flight to the trajectory's end, where the sparse terminal reward
    ``w (1 - |p - p_goal| - |theta - theta_goal|)`` is taken (``theta``: the rotation angle to
    the goal orientation), then the landing hold; it returns ``terminated=True`` and the episode
    report (``reward``, ``landed``, ``flipped``, ``post_hold_score``, ...) in
    ``info["report"]``. All other rewards are 0.

    Args:
        noise: noise preset, one of ``NOISE_PRESETS`` (e.g. "ideal", "blocks-5cm", "blocks-10cm",
            "blocks-10cm-per-foot");
            None keeps ``settings["noise"]`` (default: ideal).
        limit_mode: the controller's motor limits, one of ``LIMIT_MODES`` ("saturate",
            "voltage", "voltage-and-power"); None keeps the settings' (voltage-and-power).
        plant_limits: limits the simulated motors obey as physics whatever the controller
            assumes (a mode name, or "none"); None keeps the settings' (none).
        hold_seconds: without ``trajectories``, the reference is a hold of the standing pose
            for this long: 1.0 s is 50 steps.
        trajectories: jump-trajopt trajectory files to track (``jumpctl trajopt`` or
            :func:`a1jump.solve_jump` with ``save=`` writes them): a path to a file, to a
            library folder (all its ``*.json``), or a list of such paths.
        max_violation: a trajectory the optimizer did not report converged is tracked only if
            its constraint violation (max norm) is at most this; otherwise ``ValueError``.
        reference_index: always track this reference (None: pick one at random per episode).
        robot: a robot folder (its URDF and ``robot.toml``, e.g. ``"assets/go1"``); None: the
            bundled A1. Its motor, gains and landing gains are the settings' defaults, and
            trajectories planned for another robot raise ``ValueError`` naming both.
        settings: a dict overlaid on the robot's ``EnvSettings`` defaults (nested dicts merge),
            e.g. ``{"landing": {"settle_s": 0.2}, "reward_weight": 50.0}``; unknown fields raise
            ``ValueError``.
        render_mode: None (``render()`` returns None) or ``"rgb_array"``: ``render()`` returns
            the current state drawn from the side (see :meth:`render`).
        render_width: width of the ``render()`` image, pixels.
        render_height: height of the ``render()`` image, pixels.

    Raises:
        ValueError: unknown preset or mode, bad settings, a render size that is not positive.
        OSError: a trajectory file cannot be read.
        NotImplementedError: a ``render_mode`` other than None and ``"rgb_array"`` (``"human"``
            needs a display, which a1jump does not open).
    """

    metadata: dict[str, Any] = {"render_modes": ["rgb_array"], "render_fps": 50}

    def __init__(
        self,
        noise: str | None = None,
        limit_mode: str | None = None,
        plant_limits: str | None = None,
        *,
        hold_seconds: float = 1.0,
        trajectories: Any = None,
        max_violation: float = 1e-5,
        reference_index: int | None = None,
        robot: str | os.PathLike[str] | None = None,
        settings: dict[str, Any] | None = None,
        render_mode: str | None = None,
        render_width: int = 480,
        render_height: int = 320,
    ) -> None:
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise NotImplementedError(
                f"render_mode={render_mode!r}: a1jump's renderer supports "
                f"{self.metadata['render_modes']} (or None)"
            )
        for name, value in (("render_width", render_width), ("render_height", render_height)):
            if not isinstance(value, (int, np.integer)) or isinstance(value, bool) or value <= 0:
                raise ValueError(f"{name} must be a positive int, got {value!r}")
        self.render_mode = render_mode
        self.render_size = (int(render_width), int(render_height))
        self._env = _a1jump.RustJumpEnv(
            settings_json=_settings_json(settings),
            noise=noise,
            limit_mode=limit_mode,
            plant_limits=plant_limits,
            hold_seconds=float(hold_seconds),
            trajectories=_trajectory_paths(trajectories),
            max_violation=float(max_violation),
            reference_index=reference_index,
            robot=None if robot is None else os.fspath(robot),
        )
        self.observation_space = spaces.Box(
            -np.inf, np.inf, shape=(_a1jump.OBSERVATION_DIM,), dtype=np.float64
        )
        self.action_space = spaces.Box(-1.0, 1.0, shape=(_a1jump.ACTION_DIM,), dtype=np.float64)
        self.settings: dict[str, Any] = json.loads(self._env.settings_json())
        self.last_report: dict[str, Any] | None = None

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        """Starts an episode. ``seed`` (an int >= 0) is the Rust env's episode seed: the same
        seed gives the same noise and the same episode as ``JumpEnv::reset(seed)`` in Rust.
        Without a seed one is drawn from ``self.np_random``. ``info["episode_seed"]`` tells it."""
        super().reset(seed=seed)
        if seed is None:
            seed = int(self.np_random.integers(0, 2**63))
        obs = self._env.reset(seed)
        return obs, {"episode_seed": seed}

    def step(
        self, action: np.ndarray
    ) -> tuple[np.ndarray, SupportsFloat, bool, bool, dict[str, Any]]:
        """One policy step; ``action`` has 12 values (clipped to [-1, 1]).

        Raises:
            ValueError: wrong shape, NaN or infinite values.
            RuntimeError: no episode running (call ``reset``).
        """
        obs, reward, terminated, truncated = self._env.step(np.asarray(action, dtype=np.float64))
        info: dict[str, Any] = {}
        if terminated or truncated:
            report = self._env.last_report_json()
            self.last_report = json.loads(report) if report is not None else None
            info["report"] = self.last_report
        return obs, reward, terminated, truncated, info

    def render(self) -> np.ndarray | None:
        """The current state drawn from the side, with ``render_mode="rgb_array"``: a
        ``(render_height, render_width, 3)`` uint8 array (RGB). Between episodes it shows the
        last episode's final state. With ``render_mode=None`` it returns None.

        The picture is jump-render's drawing of the robot's links from the kinematics (trunk
        box, legs, feet; left legs fainter), the floor and the episode's blocks and platform,
        in a fixed world window x in [-0.5, 1.5] m (floor 0.1 m above the bottom edge), so
        the jump's motion shows from frame to frame. MuJoCo's own renderer is not used: it
        needs OpenGL, which CPU-only, display-less machines do not have.

        Raises:
            RuntimeError: ``render()`` before the first ``reset()`` (there is no state yet).
        """
        if self.render_mode is None:
            return None
        width, height = self.render_size
        return self._env.render(width, height)

    def rust_benchmark(self, steps: int, seed: int = 0) -> tuple[int, int, float]:
        """Runs ``steps`` all-zero policy steps in Rust alone (no Python per step), resetting
        with seeds ``seed, seed + 1, ...``: the baseline of the benchmark. Returns
        ``(steps, episodes, seconds)``. Ends the current episode."""
        return self._env.rust_benchmark(steps, seed)
