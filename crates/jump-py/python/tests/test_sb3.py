"""Stable-Baselines3's SAC trains on JumpEnv for a short run (a smoke test: it runs, the
episodes are the env's, the networks change; learning itself is not asserted)."""

from __future__ import annotations

import numpy as np
import pytest

from a1jump import JumpEnv

try:
    import stable_baselines3
    import torch
except ImportError as e:  # pragma: no cover - depends on the machine
    pytest.skip(
        f"stable-baselines3/torch not installed ({e}); scripts/python-tests.sh installs them "
        "unless A1JUMP_NO_TORCH is set or the install failed",
        allow_module_level=True,
    )


def test_sac_trains_a_few_thousand_steps():
    from stable_baselines3 import SAC

    torch.set_num_threads(1)
    hold = 0.4  # 20 policy steps per episode
    steps = 2000
    env = JumpEnv(noise="blocks-5cm", hold_seconds=hold)
    model = SAC(
        "MlpPolicy",
        env,
        learning_starts=1000,
        train_freq=4,  # 250 updates: keeps the test short on 2 cores
        batch_size=64,
        buffer_size=steps,
        policy_kwargs={"net_arch": [64, 64]},
        seed=0,
        device="cpu",
        verbose=0,
    )
    before = [p.detach().clone() for p in model.actor.parameters()]
    model.learn(total_timesteps=steps)
    assert model.num_timesteps == steps
    assert model.replay_buffer.size() == steps
    # The Monitor wrapper's episodes: every one 20 steps, rewards of the hold reference.
    episodes = list(model.ep_info_buffer)
    assert len(episodes) >= 50
    assert all(e["l"] == 20 for e in episodes)
    # The sparse reward w (1 - position error - orientation error) never exceeds w = 100.
    assert all(e["r"] <= 100.0 for e in episodes)
    assert len({e["r"] for e in episodes}) > 1, "the offsets change the outcome"
    changed = [not torch.equal(b, p) for b, p in zip(before, model.actor.parameters())]
    assert all(changed)
    # The trained policy's actions are valid env actions.
    obs, _ = env.reset(seed=1)
    action, _ = model.predict(obs, deterministic=True)
    assert action.shape == (12,) and np.all(np.abs(action) <= 1.0)
    assert stable_baselines3.__version__
