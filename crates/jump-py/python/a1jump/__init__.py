"""a1jump: the jumpctl A1 jump environment (MuJoCo, driven from Rust) for Python.

* :class:`JumpEnv` -- a ``gymnasium.Env``: 780-value observation, 12 foot-offset actions in
  ``[-1, 1]``, the sparse terminal reward of the paper, noise presets and motor-limit modes as
  constructor arguments.
* :class:`JumpVecEnv` -- a ``gymnasium.vector.VectorEnv`` stepping N environments in Rust
  threads with the GIL released (next-step autoreset).
* :func:`apply_limits` -- the motor-voltage and battery-power limits (paper, Algorithm 1) over
  numpy arrays.
* :func:`solve_jump` -- the three-phase jump trajectory optimization (jump-trajopt) for one goal,
  as numpy arrays; ``save=`` writes the trajectory file ``JumpEnv(trajectories=...)`` tracks.

* :func:`record_gap_log`, :func:`analyze_gap` -- the model-gap workflow: record a simulated
  "measured" log with hidden effects, find and fit the effect a log shows.

* :mod:`a1jump.sweep` -- training sweeps (configs x seeds x overrides) as Ray tasks running
  ``jumpctl train``; imported on its own (``from a1jump import sweep``), it needs ``ray``.

``JumpEnv(render_mode="rgb_array").render()`` draws the current state from the side (an
``HxWx3`` uint8 array); the vector env has no ``render()`` images.
"""

from __future__ import annotations

import gymnasium as _gym

from . import _a1jump
from ._a1jump import (
    ACTION_DIM,
    HISTORY_LEN,
    LIMIT_MODES,
    NOISE_PRESETS,
    OBSERVATION_DIM,
    STATE_DIM,
    SimulationError,
    state_fields,
)
from .env import JumpEnv
from .gap import analyze_gap, record_gap_log
from .limits import apply_limits
from .trajopt import solve_jump
from .vector import JumpVecEnv

__version__ = _a1jump.__version__

__all__ = [
    "ACTION_DIM",
    "HISTORY_LEN",
    "LIMIT_MODES",
    "NOISE_PRESETS",
    "OBSERVATION_DIM",
    "STATE_DIM",
    "JumpEnv",
    "JumpVecEnv",
    "SimulationError",
    "analyze_gap",
    "apply_limits",
    "record_gap_log",
    "solve_jump",
    "state_fields",
]

if "a1jump/Jump-v0" not in _gym.registry:
    _gym.register(id="a1jump/Jump-v0", entry_point="a1jump.env:JumpEnv")
