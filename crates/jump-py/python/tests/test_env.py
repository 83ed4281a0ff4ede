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
    check_env(env, skip_render_check=True)
    check_env(JumpEnv(hold_seconds=0.2))  # the render check too, with render_mode None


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
    assert a1jump.NOISE_PRESETS == [
        "ideal",
        "blocks-5cm",
        "blocks-10cm",
        "blocks-5cm-per-foot",
        "blocks-10cm-per-foot",
        "front-block-6cm",
    ]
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
    assert report["landed"] and report["landing_error_m"] < 0.03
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


def test_render_without_render_mode_returns_none_and_unknown_modes_are_refused():
    env = JumpEnv(hold_seconds=0.2)
    env.reset(seed=0)
    assert env.render() is None
    with pytest.raises(NotImplementedError, match="renderer"):
        JumpEnv(render_mode="human")
    with pytest.raises(ValueError, match="render_width"):
        JumpEnv(render_mode="rgb_array", render_width=0)


def _robot_pixels(img: np.ndarray) -> int:
    """Pixels that are neither the white sky nor the floor's two colours (jump-render's
    defaults): the robot and obstacles."""
    flat = img.reshape(-1, 3)
    skip = np.array([[255, 255, 255], [222, 216, 204], [90, 80, 70]], dtype=np.uint8)
    return int((~(flat[:, None, :] == skip[None, :, :]).all(axis=2).any(axis=1)).sum())


def test_render_rgb_array_draws_the_current_state():
    env = JumpEnv(render_mode="rgb_array", hold_seconds=0.2, render_width=320, render_height=200)
    assert "rgb_array" in env.metadata["render_modes"]
    # before the first reset there is no state: a clear RuntimeError, not a blank frame
    with pytest.raises(RuntimeError, match="reset"):
        env.render()
    env.reset(seed=0)
    img = env.render()
    assert isinstance(img, np.ndarray)
    assert img.shape == (200, 320, 3) and img.dtype == np.uint8
    robot = _robot_pixels(img)
    assert robot > 0.02 * 320 * 200, robot
    # the window is fixed at x in [-0.5, 1.5] m (0.00625 m per pixel): the trunk of the robot
    # standing at x = 0 is centred on column 80 of 320 (jump-render's default trunk colour)
    trunk = np.nonzero((img == np.array([150, 180, 220], dtype=np.uint8)).all(axis=2))
    assert trunk[1].size > 100
    assert abs(trunk[1].mean() - 80.0) < 5.0, trunk[1].mean()
    # and its width is the trunk box's 0.267 m = 43 px (plus the hip discs' 0.046 m radius)
    assert 40 <= trunk[1].max() - trunk[1].min() <= 80, (trunk[1].min(), trunk[1].max())
    # default size, and it follows the state: a step changes the picture
    big = JumpEnv(render_mode="rgb_array", hold_seconds=0.2)
    big.reset(seed=0)
    first = big.render()
    assert first.shape == (320, 480, 3)
    for _ in range(3):
        big.step(np.full(12, 1.0))
    assert not np.array_equal(first, big.render())


def test_render_shows_the_blocks_of_the_episode():
    env = JumpEnv("blocks-10cm", render_mode="rgb_array", hold_seconds=0.2)
    env.reset(seed=1)
    img = env.render()
    # jump-render's default obstacle colour: the blocks under the feet are drawn
    obstacle = np.array([170, 160, 150], dtype=np.uint8)
    assert (img.reshape(-1, 3) == obstacle).all(axis=1).sum() > 50, "no block drawn"
    # an ideal episode has no blocks
    ideal = JumpEnv("ideal", render_mode="rgb_array", hold_seconds=0.2)
    ideal.reset(seed=1)
    assert (ideal.render().reshape(-1, 3) == obstacle).all(axis=1).sum() == 0


def test_gymnasium_check_env_with_rgb_array_rendering():
    check_env(JumpEnv(render_mode="rgb_array", hold_seconds=0.2))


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


def test_a_robot_folder_runs_its_own_jumps_and_refuses_another_robots():
    from pathlib import Path

    repo = Path(__file__).resolve().parents[4]
    go1 = repo / "assets" / "go1"
    env = JumpEnv(robot=go1, trajectories=go1 / "trajectories", reference_index=0)
    # the Go1's motor (23.7 N m) and landing gains are the settings' defaults
    assert env.settings["controller"]["motor"]["torque_limit_nm"] == 23.7
    assert env.settings["landing"]["kd_nm_s_per_rad"] == 6.0
    env.reset(seed=0)
    terminated = False
    while not terminated:
        _, reward, terminated, _, info = env.step(np.zeros(12))
    assert reward > 90.0 and info["report"]["landed"]
    # an A1 trajectory is refused for the Go1, naming both robots
    a1_jump = repo / "assets" / "trajectories" / "jump_x0.60_z0.00.json"
    with pytest.raises(ValueError, match="robot `a1`, not for robot `go1`"):
        JumpEnv(robot=go1, trajectories=a1_jump)
    with pytest.raises(ValueError, match="robot.toml"):
        JumpEnv(robot=repo / "assets")
    vec = a1jump.JumpVecEnv(2, robot=go1, trajectories=go1 / "trajectories")
    obs, _ = vec.reset(seed=0)
    assert obs.shape == (2, a1jump.OBSERVATION_DIM)
