"""a1jump.sweep on a real local Ray instance: a 2 x 2 sweep of short Pendulum runs, one worker
killed mid-run, every run finishing with the files of the same runs made one by one."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import threading
import time
from pathlib import Path

import pytest

ray = pytest.importorskip("ray", reason="ray is not installed (scripts/python-tests.sh pins it)")

from a1jump import sweep  # noqa: E402

REPO = Path(__file__).resolve().parents[4]


def _jumpctl() -> Path:
    # scripts/python-tests.sh builds the checkout's jumpctl and names it in A1JUMP_JUMPCTL_BIN
    given = os.environ.get("A1JUMP_JUMPCTL_BIN") or os.environ.get("JUMPCTL")
    p = Path(given or sweep.default_jumpctl()).resolve()
    if not p.is_file():
        pytest.fail(f"jumpctl binary {p} is missing: `cargo build -p cli` or set "
                    "A1JUMP_JUMPCTL_BIN")
    return p


def _config(dir: Path, name: str, hidden: int) -> Path:
    p = dir / f"{name}.toml"
    p.write_text(
        'env = "pendulum"\n[sac]\n'
        f"hidden_sizes = [{hidden}, {hidden}]\nlearning_starts = 200\nbatch_size = 32\n"
        "[train]\ntotal_steps = 6000\neval_every_steps = 0\neval_episodes = 2\n"
        "checkpoint_every_steps = 400\n"
    )
    return p


def _sweep_file(dir: Path, configs: list[Path], jumpctl: Path) -> Path:
    p = dir / "sweep.toml"
    p.write_text(
        f'out = "out"\njumpctl = "{jumpctl}"\n'
        f"configs = {json.dumps([c.name for c in configs])}\nseeds = [1, 2]\n"
        "cpus_per_run = 1\nmax_retries = 2\n"
    )
    return p


RUN_FILES = ["checkpoint.sac", "policy.sacp", "episodes.csv", "eval.csv", "losses.csv"]


def test_a_sweep_survives_a_killed_worker_and_matches_serial_runs(tmp_path: Path) -> None:
    jumpctl = _jumpctl()
    configs = [_config(tmp_path, "small", 16), _config(tmp_path, "wider", 24)]
    sweep_file = _sweep_file(tmp_path, configs, jumpctl)
    out = tmp_path / "out"

    # Kill the worker of one run once it has written a checkpoint (a run in mid-course).
    victim = out / "small-seed1"
    killed: dict[str, int] = {}

    def killer() -> None:
        t0 = time.time()
        while time.time() - t0 < 240:
            w = out / "small-seed1.worker.json"
            if (victim / "checkpoint.sac").is_file() and w.is_file():
                pid = json.loads(w.read_text())["pid"]
                os.kill(pid, signal.SIGKILL)
                killed["pid"] = pid
                return
            time.sleep(0.05)

    th = threading.Thread(target=killer, daemon=True)
    th.start()
    lines: list[str] = []
    results = sweep.run_sweep(sweep_file, num_cpus=2, log=lines.append)
    th.join()
    assert "pid" in killed, "the worker was never killed"
    assert [r.state for r in results] == ["finished"] * 4, lines
    by_id = {r.run_id: r for r in results}
    assert by_id["small-seed1"].summary["attempts"] == 2, lines
    assert any("small-seed1: restarted after a worker failure (attempt 2)" in l for l in lines)
    assert any("4/4 runs ended" in l for l in lines)

    # The same runs, one by one with jumpctl: identical files.
    serial = tmp_path / "serial"
    for cfg in configs:
        for seed in [1, 2]:
            run = serial / f"{cfg.stem}-seed{seed}"
            subprocess.run([str(jumpctl), "train", "--config", str(cfg), "--seed", str(seed),
                            "--out", str(run)], check=True, capture_output=True)
            for f in RUN_FILES:
                a = (run / f).read_bytes()
                b = (out / run.name / f).read_bytes()
                assert a == b, f"{run.name}/{f} differs between the sweep and a serial run"

    # Re-running skips the finished runs.
    again = sweep.run_sweep(sweep_file, num_cpus=2, log=lines.append)
    assert [r.state for r in again] == ["skipped"] * 4


def test_a_bad_config_fails_alone_and_is_reported(tmp_path: Path) -> None:
    jumpctl = _jumpctl()
    good = _config(tmp_path, "good", 16)
    bad = tmp_path / "bad.toml"
    bad.write_text('env = "pendulum"\n[sac]\nthreads = 100000\n[train]\ntotal_steps = 400\n')
    sweep_file = _sweep_file(tmp_path, [good, bad], jumpctl)
    lines: list[str] = []
    results = sweep.run_sweep(sweep_file, num_cpus=2, log=lines.append)
    states = {r.run_id: r.state for r in results}
    assert states == {"good-seed1": "finished", "good-seed2": "finished",
                      "bad-seed1": "failed", "bad-seed2": "failed"}, lines
    msg = next(r.message for r in results if r.run_id == "bad-seed1")
    assert "threads" in msg and "exited" in msg, msg


def test_a_malformed_sweep_file_names_the_key(tmp_path: Path) -> None:
    p = tmp_path / "s.toml"
    p.write_text('configs = ["nowhere.toml"]\n')
    with pytest.raises(sweep.SweepError, match="nowhere.toml"):
        sweep.load_sweep(p)
    p.write_text('configs = []\n')
    with pytest.raises(sweep.SweepError, match="configs"):
        sweep.load_sweep(p)
    p.write_text('configs = ["x.toml"]\nseeds = [-1]\n')
    with pytest.raises(sweep.SweepError, match="seeds"):
        sweep.load_sweep(p)
    p.write_text('configs = ["x.toml"]\njumpctl = "no/such/jumpctl"\n')
    (tmp_path / "x.toml").write_text('env = "pendulum"\n')
    with pytest.raises(sweep.SweepError, match="no/such/jumpctl"):
        sweep.load_sweep(p)
    p.write_text('confgs = ["x.toml"]\n')
    with pytest.raises(sweep.SweepError, match="confgs"):
        sweep.load_sweep(p)


def test_overrides_become_configs_on_the_base(tmp_path: Path) -> None:
    cfg = _config(tmp_path, "small", 16)
    p = tmp_path / "s.toml"
    p.write_text(
        'out = "o"\nconfigs = ["small.toml"]\nseeds = [0]\n'
        '[[overrides]]\nname = "ratio4"\nsac = { train_freq = 4 }\n'
    )
    runs, _ = sweep.load_sweep(p)
    assert [r.run_id for r in runs] == ["small-ratio4-seed0"]
    text = Path(runs[0].config).read_text()
    assert f'base = "{cfg.resolve()}"' in text and 'sac = {"train_freq" = 4}' in text
