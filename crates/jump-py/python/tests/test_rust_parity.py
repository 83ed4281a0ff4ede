"""The Python package gives bit-for-bit the numbers of the Rust engine run directly (the
reference example binary), for the same seeds, actions and inputs."""

from __future__ import annotations

import numpy as np
import pytest

from a1jump import JumpEnv, JumpVecEnv, apply_limits


def _bits(x) -> np.ndarray:
    return np.asarray(x, dtype=np.float64).view(np.uint64)


CASES = [
    # (seed, noise, limit_mode, plant_limits, hold_seconds, action scale)
    (0, "ideal", "voltage-and-power", None, 0.6, 0.5),
    (7, "blocks-10cm", "voltage", None, 0.6, 1.0),
    (123456789, "blocks-5cm", "saturate", "voltage-and-power", 0.5, 0.8),
]


@pytest.mark.parametrize("seed,noise,mode,plant,hold,scale", CASES)
def test_python_env_equals_rust_env(rust_reference, seed, noise, mode, plant, hold, scale):
    rng = np.random.default_rng(seed % 1000)
    steps = round(hold * 50)
    # Values beyond [-1, 1] too: both sides must clip them the same way.
    actions = rng.uniform(-1.2, 1.2, size=(steps + 5, 12)) * scale
    rust = rust_reference(
        "rollout",
        {
            "seed": seed,
            "noise": noise,
            "limit_mode": mode,
            "plant_limits": plant,
            "hold_seconds": hold,
            "actions": actions.tolist(),
        },
    )
    env = JumpEnv(noise=noise, limit_mode=mode, plant_limits=plant or "none", hold_seconds=hold)
    obs, _ = env.reset(seed=seed)
    assert np.array_equal(_bits(obs), _bits(rust["reset_obs"]))
    assert len(rust["steps"]) == steps
    for k, expected in enumerate(rust["steps"]):
        obs, reward, terminated, truncated, info = env.step(actions[k])
        assert np.array_equal(_bits(obs), _bits(expected["obs"])), f"step {k}"
        assert _bits(reward) == _bits(expected["reward"]), f"step {k}"
        assert (terminated, truncated) == (expected["terminated"], expected["truncated"])
    assert terminated
    assert info["report"] == rust["report"]
    # The episode did something: not a trivially equal standstill.
    assert rust["report"]["peak_power_w"] > 1.0


def test_vector_env_equals_single_envs_stepped_one_by_one():
    n, hold = 3, 0.3
    vec = JumpVecEnv(n, threads=2, noise="blocks-5cm", hold_seconds=hold)
    singles = [JumpEnv(noise="blocks-5cm", hold_seconds=hold) for _ in range(n)]
    obs, info = vec.reset(seed=40)
    assert obs.shape == (n, 780) and list(info["episode_seed"]) == [40, 41, 42]
    for i, env in enumerate(singles):
        o, _ = env.reset(seed=40 + i)
        assert np.array_equal(_bits(o), _bits(obs[i]))
    rng = np.random.default_rng(0)
    steps = round(hold * 50)
    for k in range(steps):
        actions = rng.uniform(-1, 1, size=(n, 12))
        obs, rewards, term, trunc, infos = vec.step(actions)
        for i, env in enumerate(singles):
            o, r, t, tr, inf = env.step(actions[i])
            assert np.array_equal(_bits(o), _bits(obs[i])) and _bits(r) == _bits(rewards[i])
            assert (t, tr) == (term[i], trunc[i])
            if t:
                assert infos["_report"][i] and infos["report"][i] == inf["report"]
    assert term.all(), "every episode ends at the same step"
    # Next-step autoreset: the following step starts new episodes (actions ignored).
    obs, rewards, term, trunc, infos = vec.step(np.full((n, 12), np.float64(0.3)))
    assert not term.any() and np.all(rewards == 0.0) and "report" not in infos
    # The autoreset episodes are reproducible from the reset seed.
    vec2 = JumpVecEnv(n, threads=1, noise="blocks-5cm", hold_seconds=hold)
    vec2.reset(seed=40)
    rng = np.random.default_rng(0)
    for k in range(steps):
        vec2.step(rng.uniform(-1, 1, size=(n, 12)))
    obs2, *_ = vec2.step(np.zeros((n, 12)))
    assert np.array_equal(_bits(obs), _bits(obs2))


MODES = ["saturate", "voltage", "voltage-and-power"]


@pytest.mark.parametrize("mode", MODES)
@pytest.mark.parametrize("params", ["a1", "a1-lab-gear"])
def test_apply_limits_matches_rust_exactly(rust_reference, mode, params):
    rng = np.random.default_rng(hash((mode, params)) % 2**32)
    rows = 400
    tau = rng.uniform(-60, 60, size=(rows, 12))
    qdot = rng.uniform(-30, 30, size=(rows, 12))
    # Edge cases: zeros, regenerating motors, beyond the no-load speed, torques within limits.
    tau[0] = 0.0
    qdot[1] = -np.sign(tau[1]) * 20.0
    qdot[2] = rng.uniform(-80, 80, size=12)
    tau[3] = rng.uniform(-1, 1, size=12)
    rust = rust_reference(
        "limits", {"mode": mode, "params": params, "tau": tau.tolist(), "qdot": qdot.tolist()}
    )
    expected = np.array(rust["tau"])
    batch = apply_limits(tau, qdot, mode, params=params)
    assert batch.shape == tau.shape
    assert np.array_equal(_bits(batch), _bits(expected))
    for i in range(0, rows, 37):  # one robot at a time, and non-contiguous views
        assert np.array_equal(_bits(apply_limits(tau[i], qdot[i], mode, params=params)), _bits(expected[i]))
    strided = apply_limits(tau[::2], qdot[::2], mode, params=params)
    assert np.array_equal(_bits(strided), _bits(expected[::2]))
    # The limits did change something (the inputs exceed them).
    assert not np.array_equal(batch, tau)
    assert np.all(np.abs(batch) <= 33.5)


def test_apply_limits_enforces_the_battery_power():
    tau = np.full(12, 30.0)
    qdot = np.full(12, 15.0)
    out = apply_limits(tau, qdot, "voltage-and-power", params={"battery_power_w": 500.0})
    # Electrical power with the A1 constants (joint side, gear ratio 9).
    r, kt, kv, g = 0.348, 0.118, 0.118, 9.0
    power = np.sum(r * out**2 / (kt * g) ** 2 + kv * out * qdot / kt)
    assert power == pytest.approx(500.0, rel=1e-9)
    assert np.all(out < 30.0)
