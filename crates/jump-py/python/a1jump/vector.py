"""N jump environments stepped in Rust threads, as a ``gymnasium.vector.VectorEnv``."""

from __future__ import annotations

import json
import os
from typing import Any

import numpy as np
from gymnasium import spaces
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from . import _a1jump
from .env import _settings_json, _trajectory_paths


class JumpVecEnv(VectorEnv):
    """``num_envs`` :class:`a1jump.JumpEnv` s stepped in parallel on ``threads`` Rust threads
    (default: one per core, at most ``num_envs``) with the GIL released.

    Autoreset is gymnasium's next-step mode: the step after an environment's episode ended
    resets it (its action is ignored) and returns reward 0 and the new episode's first
    observation. ``infos["report"]`` / ``infos["_report"]`` hold the episode reports of the
    environments whose episode ended in this step.

    ``reset(seed=s)`` seeds environment i with ``s + i`` (the Rust episode seed); autoreset
    episodes draw their seeds from that seed, so a seeded run is reproducible. The other
    arguments are those of :class:`a1jump.JumpEnv`.
    """

    metadata: dict[str, Any] = {"render_modes": [], "autoreset_mode": AutoresetMode.NEXT_STEP}

    def __init__(
        self,
        num_envs: int,
        *,
        threads: int | None = None,
        noise: str | None = None,
        limit_mode: str | None = None,
        plant_limits: str | None = None,
        hold_seconds: float = 1.0,
        trajectories: Any = None,
        max_violation: float = 1e-5,
        reference_index: int | None = None,
        robot: str | os.PathLike[str] | None = None,
        settings: dict[str, Any] | None = None,
        render_mode: str | None = None,
    ) -> None:
        if render_mode is not None:
            raise NotImplementedError(
                f"render_mode={render_mode!r}: a1jump has no renderer yet (render() returns None)"
            )
        self.render_mode = None
        self._env = _a1jump.RustJumpVecEnv(
            num_envs,
            threads=threads,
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
        self.num_envs = num_envs
        self.threads: int = self._env.threads
        self.single_observation_space = spaces.Box(
            -np.inf, np.inf, shape=(_a1jump.OBSERVATION_DIM,), dtype=np.float64
        )
        self.single_action_space = spaces.Box(
            -1.0, 1.0, shape=(_a1jump.ACTION_DIM,), dtype=np.float64
        )
        self.observation_space = batch_space(self.single_observation_space, num_envs)
        self.action_space = batch_space(self.single_action_space, num_envs)

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        """Resets every environment; returns observations of shape (N, 780) and
        ``{"episode_seed": array of the N seeds}``."""
        super().reset(seed=seed)
        if seed is None:
            seeds = [int(s) for s in self.np_random.integers(0, 2**63, size=self.num_envs)]
        else:
            seeds = [int(seed) + i for i in range(self.num_envs)]
        obs = self._env.reset(seeds)
        return obs, {"episode_seed": np.array(seeds, dtype=np.uint64)}

    def step(
        self, actions: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        """Steps all environments with ``actions`` of shape (N, 12).

        Raises:
            ValueError: wrong shape, NaN or infinite values (nothing is stepped then).
        """
        obs, rewards, terminated, truncated, reports = self._env.step(
            np.asarray(actions, dtype=np.float64)
        )
        infos: dict[str, Any] = {}
        if any(r is not None for r in reports):
            infos["report"] = np.array(
                [json.loads(r) if r is not None else None for r in reports], dtype=object
            )
            infos["_report"] = np.array([r is not None for r in reports], dtype=bool)
        return obs, rewards, terminated, truncated, infos

    def render(self) -> None:
        """No renderer yet: returns None."""
        return None
