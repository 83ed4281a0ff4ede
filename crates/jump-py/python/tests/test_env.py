"""JumpEnv as a gymnasium env: the checker, spaces, seeding, episodes, rendering, registration."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import a1jump
from a1jump import JumpEnv


def test_gymnasium_check_env_passes():
    env = JumpEnv(noise="blocks-5cm", hold_seconds=0.3)
    # skip_render_check: there is no renderer (render() returns None, render_modes is empty).
    check_env(env, skip_render_check=True)
    check_env(JumpEnv(hold_seconds=0.2))  # the render check too: render_mode None


def test_spaces_and_constants():
    env = JumpEnv(hold_seconds=0.2)
    assert env.observation_space.shape == (780,) == (a1jump.OBSERVATION_DIM,)
    assert env.observation_space.dtype == np.float64
    assert env.action_space.shape == (12,) == (a1jump.ACTION_DIM,)
    assert np.all(env.action_space.low == -1.0) and np.all(env.action_space.high == 1.0)
    assert a1jump.OBSERVATION_DIM == (2 + a1jump.HISTORY_LEN) * a1jump.STATE_DIM
    fields = a1jump.state_fields()
    assert fields[0][0] == "base_pos" and fields[-1][0] == "foot_contact"
    assert sum(length for _, length, _ in fields) == a1jump.STATE_DIM
    assert a1jump.NOISE_PRESETS == ["ideal", "blocks-5cm", "blocks-10cm"]
    assert a1jump.LIMIT_MODES == ["saturate", "voltage", "voltage-and-power"]


def test_an_episode_of_a_1s_hold_is_50_steps_with_a_sparse_reward_and_a_report():
    env = JumpEnv(hold_seconds=1.0)
    obs, info = env.reset(seed=3)
    assert obs.shape == (780,) and obs.dtype == np.float64 and info["episode_seed"] == 3
    rewards = []
    for k in range(50):
        obs, reward, terminated, truncated, info = env.step(np.zeros(12))
        rewards.append(reward)
        assert terminated == (k == 49) and not truncated
    assert rewards[:-1] == [0.0] * 49
    report = info["report"]
    assert report["policy_steps"] == 50 and report["seed"] == 3 and not report["unstable"]
    # Holding the stand: the body ends within a few cm of where it started, upright.
    assert report["success"] and report["landing_error_m"] < 0.03
    assert abs(report["final_pitch_deg"]) < 3.0 and abs(report["final_roll_deg"]) < 3.0
    assert rewards[-1] == report["reward"] and rewards[-1] > 90.0
    assert env.last_report == report
    with pytest.raises(RuntimeError, match="reset"):
        env.step(np.zeros(12))


def test_settings_presets_and_modes_reach_the_rust_env():
    env = JumpEnv(
        noise="blocks-10cm",
        limit_mode="saturate",
        plant_limits="voltage",
        settings={"landing": {"settle_s": 0.1}, "reward_weight": 50.0},
        hold_seconds=0.2,
    )
    s = env.settings
    assert s["noise"]["max_block_height_m"] == 0.10
    assert s["controller"]["limit_mode"] == "saturate"
    assert s["plant_limits"] == "voltage"
    assert s["landing"]["settle_s"] == 0.1 and s["landing"]["kp_nm_per_rad"] == 100.0
    assert s["reward_weight"] == 50.0
    env.reset(seed=0)
    done = False
    while not done:
        _, reward, done, _, info = env.step(np.zeros(12))
    assert info["report"]["noise"]["block_heights_m"] != [0.0] * 4
    assert reward <= 50.0


def test_reset_seeding_is_reproducible_and_seedless_resets_follow_np_random():
    env = JumpEnv(noise="blocks-10cm", hold_seconds=0.2)
    a, info_a = env.reset(seed=11)
    b, _ = env.reset(seed=11)
    c, _ = env.reset(seed=12)
    assert np.array_equal(a, b) and not np.array_equal(a, c)
    env.reset(seed=5)
    _, i1 = env.reset()
    env.reset(seed=5)
    _, i2 = env.reset()
    assert i1["episode_seed"] == i2["episode_seed"] != 5


def test_render_returns_none_and_render_modes_are_refused():
    env = JumpEnv(hold_seconds=0.2)
    env.reset(seed=0)
    assert env.render() is None
    with pytest.raises(NotImplementedError, match="renderer"):
        JumpEnv(render_mode="rgb_array")


def test_registered_with_gymnasium():
    env = gym.make("a1jump/Jump-v0", hold_seconds=0.2, noise="ideal")
    obs, _ = env.reset(seed=1)
    assert obs.shape == (780,)
    env.close()


def test_actions_are_clipped_to_the_unit_box():
    env = JumpEnv(hold_seconds=0.2)
    env.reset(seed=2)
    big = env.step(np.full(12, 7.0))[0]
    env.reset(seed=2)
    one = env.step(np.ones(12))[0]
    assert np.array_equal(big, one)
