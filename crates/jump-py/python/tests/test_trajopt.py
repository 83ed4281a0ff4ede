"""solve_jump binds jump-trajopt's solver; its saved file feeds JumpEnv(trajectories=...)."""

from __future__ import annotations

import numpy as np
import pytest

from a1jump import JumpEnv, JumpVecEnv, solve_jump


@pytest.fixture(scope="module")
def short_solve(tmp_path_factory):
    # Two SQP iterations: far from converged (a full solve takes about a minute), but every
    # array, the status and the file path are exercised.
    path = tmp_path_factory.mktemp("trajopt") / "x0.60_z0.20.json"
    sol = solve_jump(0.6, 0.2, settings={"sqp": {"max_iterations": 2}}, save=path)
    return sol, path


def test_solve_jump_returns_the_knots_as_arrays(short_solve):
    sol, path = short_solve
    assert sol["status"] == "max-iterations" and sol["stats"]["iterations"] == 2
    assert sol["goal"] == {"x_m": 0.6, "z_m": 0.2}
    k = sol["t_s"].shape[0]
    grid = ~sol["midpoint"]
    # Grid knots per phase (switch instants duplicated) plus one Hermite-Simpson midpoint in
    # each of the 50 + 30 + 40 intervals.
    assert grid.sum() == 51 + 31 + 41 and sol["midpoint"].sum() == 50 + 30 + 40
    assert sol["q"].shape == sol["qd"].shape == sol["qdd"].shape == (k, 7)
    assert sol["tau_nm"].shape == (k, 4) and sol["force_n"].shape == (k, 2, 2)
    assert np.all(np.diff(sol["t_s"]) >= 0.0) and sol["t_s"][0] == 0.0
    # The initial crouch is imposed: thigh 1.2566 rad, calf -2.355 rad, pitch 0.
    np.testing.assert_allclose(sol["q"][0, 3:], [1.2566, -2.355, 1.2566, -2.355], atol=1e-6)
    assert abs(sol["q"][0, 2]) < 1e-6
    # Forces only in contact: the flight knots have none (NaN) for both feet.
    flight = [i for i, p in enumerate(sol["phase"]) if p == "flight"]
    assert len(flight) == 41 + 40 and np.isnan(sol["force_n"][flight]).all()
    assert np.isfinite(sol["force_n"][0]).all()
    assert path.is_file() and path.stat().st_size > 10_000


def test_an_unconverged_trajectory_is_refused_by_the_env(short_solve):
    sol, path = short_solve
    assert sol["stats"]["violation_inf"] > 1e-5
    with pytest.raises(ValueError, match="x0.60_z0.20"):
        JumpEnv(trajectories=path)


def test_a_loose_max_violation_lets_the_env_track_the_file(short_solve):
    _, path = short_solve
    for env in (JumpEnv(trajectories=[path], max_violation=1e9),):
        assert env._env.reference_names() == ["x0.60_z0.20"]
        env.reset(seed=0)
        steps, done = 0, False
        while not done:
            _, reward, done, truncated, info = env.step(np.zeros(12))
            steps += 1
            assert steps < 1000
        assert info["report"]["reference"] == "x0.60_z0.20"
        assert info["report"]["policy_steps"] == steps
    vec = JumpVecEnv(2, trajectories=path.parent, max_violation=1e9)
    obs, _ = vec.reset(seed=0)
    assert obs.shape == (2, 780)
    with pytest.raises(ValueError, match="max_violation"):
        JumpEnv(trajectories=path, max_violation=float("nan"))


def test_solve_jump_bad_input():
    with pytest.raises(ValueError, match="outside the reachable range"):
        solve_jump(5.0, 0.2)
    with pytest.raises(ValueError):
        solve_jump(float("nan"), 0.2)
    with pytest.raises(ValueError, match="unknown field `max_iter`"):
        solve_jump(0.6, 0.2, settings={"sqp": {"max_iter": 3}})


def test_solve_jump_plans_for_a_robot_folder_and_its_file_records_the_robot(tmp_path):
    import json
    from pathlib import Path

    go1 = Path(__file__).resolve().parents[4] / "assets" / "go1"
    path = tmp_path / "go1_x0.50_z0.00.json"
    sol = solve_jump(
        0.5, 0.0, settings={"sqp": {"method": "interior-point"}}, save=path, robot=go1
    )
    assert sol["status"] == "converged"
    # planned within the Go1's battery (21.6 V; the A1's is 21.5 V) and for the Go1
    assert sol["peak_voltage_v"] <= 21.6 + 1e-6
    assert json.loads(path.read_text())["robot"] == "go1"
    env = JumpEnv(robot=go1, trajectories=path)
    with pytest.raises(ValueError, match="robot `go1`, not for robot `a1`"):
        JumpEnv(trajectories=path)
    env.reset(seed=0)
