"""Bad input from Python raises a Python exception with a clear message (never a crash)."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

import a1jump
from a1jump import JumpEnv, JumpVecEnv, apply_limits


@pytest.fixture(scope="module")
def env():
    e = JumpEnv(hold_seconds=0.3)
    e.reset(seed=0)
    return e


def test_wrong_action_shapes(env):
    for bad in (np.zeros(11), np.zeros(13), np.zeros((1, 12)), np.zeros((12, 1)), np.float64(0.0)):
        with pytest.raises(ValueError, match=r"`action` has shape .*expected \(12,\)"):
            env.step(bad)
    with pytest.raises(ValueError):
        env.step(["a"] * 12)  # numpy cannot make floats of it


def test_non_finite_actions(env):
    for v in (np.nan, np.inf, -np.inf):
        a = np.zeros(12)
        a[4] = v
        with pytest.raises(ValueError, match="component 4"):
            env.step(a)
    # The episode is still usable after refused input.
    obs, *_ = env.step(np.zeros(12))
    assert np.isfinite(obs).all()


def test_unknown_presets_modes_and_settings():
    with pytest.raises(ValueError, match=r"unknown noise preset 'blocks-3cm' \(known: ideal, blocks-5cm, blocks-10cm, blocks-5cm-per-foot, blocks-10cm-per-foot, front-block-6cm\)"):
        JumpEnv(noise="blocks-3cm")
    with pytest.raises(ValueError, match="unknown limit mode 'volt'.*voltage-and-power"):
        JumpEnv(limit_mode="volt")
    with pytest.raises(ValueError, match="unknown limit mode"):
        JumpEnv(plant_limits="full")
    with pytest.raises(ValueError, match="unknown field `reward_wieght`"):
        JumpEnv(settings={"reward_wieght": 3.0})
    with pytest.raises(ValueError, match="reward_weight"):
        JumpEnv(settings={"reward_weight": -1.0})
    with pytest.raises(ValueError, match="pre_settle_s"):
        JumpEnv(settings={"pre_settle_s": "long"})
    with pytest.raises(TypeError, match="settings must be a dict"):
        JumpEnv(settings="reward_weight = 3")
    for h in (0.0, -1.0, float("nan"), 1e9):
        with pytest.raises(ValueError, match="hold_seconds"):
            JumpEnv(hold_seconds=h)
    with pytest.raises(ValueError, match="index 1 but only 1 references"):
        JumpEnv(reference_index=1)


def test_bad_trajectory_files(tmp_path):
    with pytest.raises(OSError, match="no_such.json"):
        JumpEnv(trajectories=tmp_path / "no_such.json")
    broken = tmp_path / "broken.json"
    broken.write_text("{not json")
    with pytest.raises(ValueError, match="invalid JSON"):
        JumpVecEnv(2, trajectories=[broken])
    with pytest.raises(ValueError, match="no trajectory files"):
        JumpEnv(trajectories=[])
    empty = tmp_path / "empty_library"
    empty.mkdir()
    with pytest.raises(ValueError, match="empty_library"):
        JumpEnv(trajectories=empty)


def test_step_before_reset_and_bad_seeds():
    env = JumpEnv(hold_seconds=0.2)
    with pytest.raises(RuntimeError, match="call reset first"):
        env.step(np.zeros(12))
    with pytest.raises(Exception):
        env.reset(seed=-1)
    assert issubclass(a1jump.SimulationError, RuntimeError)


def test_vector_env_bad_input_leaves_the_batch_untouched():
    with pytest.raises(ValueError, match="num_envs"):
        JumpVecEnv(0)
    with pytest.raises(ValueError, match="threads"):
        JumpVecEnv(2, threads=0)
    vec = JumpVecEnv(2, hold_seconds=0.2)
    with pytest.raises(ValueError, match="never reset"):
        vec.step(np.zeros((2, 12)))
    vec.reset(seed=1)
    with pytest.raises(ValueError, match=r"`actions` has shape \[3, 12\], expected \(2, 12\)"):
        vec.step(np.zeros((3, 12)))
    bad = np.zeros((2, 12))
    bad[1, 3] = np.nan
    with pytest.raises(ValueError, match="non-finite value NaN at flat index 15"):
        vec.step(bad)
    # Nothing moved: the next step equals a fresh batch's first step.
    ref = JumpVecEnv(2, hold_seconds=0.2)
    ref.reset(seed=1)
    a = np.full((2, 12), 0.2)
    assert np.array_equal(vec.step(a)[0], ref.step(a)[0])


def test_apply_limits_bad_input():
    with pytest.raises(ValueError, match=r"`qdot` has shape \[11\]"):
        apply_limits(np.zeros(12), np.zeros(11))
    with pytest.raises(ValueError, match=r"`tau` has shape \[2, 2, 3\]"):
        apply_limits(np.zeros((2, 2, 3)), np.zeros((2, 2, 3)))
    with pytest.raises(ValueError, match="1 <= n <= 64"):
        apply_limits(np.zeros(65), np.zeros(65))
    with pytest.raises(ValueError, match=r"`speed_rad_s\[2\]` is not finite"):
        apply_limits(np.zeros(12), np.array([0, 0, np.nan] + [0] * 9))
    with pytest.raises(ValueError, match=r"`torque_nm\[0\]` is not finite"):
        apply_limits(np.array([np.inf] + [0.0] * 11), np.zeros(12))
    with pytest.raises(ValueError, match="unknown limit mode 'power'"):
        apply_limits(np.zeros(12), np.zeros(12), "power")
    with pytest.raises(ValueError, match="unknown motor parameters 'go1'"):
        apply_limits(np.zeros(12), np.zeros(12), params="go1")
    with pytest.raises(ValueError, match="battery_power_w"):
        apply_limits(np.zeros(12), np.zeros(12), params={"battery_power_w": -5.0})
    with pytest.raises(ValueError, match="unknown field `batery_power_w`"):
        apply_limits(np.zeros(12), np.zeros(12), params={"batery_power_w": 5.0})


def test_the_interpreter_survives_a_storm_of_bad_calls():
    # In a child interpreter: any crash (abort, segfault) shows as a non-zero exit code.
    code = """
import numpy as np, a1jump
env = a1jump.JumpEnv(hold_seconds=0.2)
n = 0
for bad in [np.zeros(3), np.full(12, np.nan), None, "x", np.zeros((12, 12))]:
    try:
        env.step(bad)
    except (ValueError, RuntimeError, TypeError):
        n += 1
env.reset(seed=0)
for bad in [np.zeros(3), np.full(12, np.nan), np.zeros((2, 6))]:
    try:
        env.step(bad)
    except ValueError:
        n += 1
print(n)
"""
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "8"
