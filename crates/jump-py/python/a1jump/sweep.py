"""Training sweeps on a Ray cluster: configs x seeds x overrides, one Ray task per run.

Each run is the project's own ``jumpctl train`` (and, for jump runs with ``[eval]``, ``jumpctl
eval --run``) started by a Ray task on a worker, in its own run folder ``<out>/<run id>`` with its
log ``<out>/<run id>.log``, exactly as a run started by hand. So ``jumpctl report`` and
``docs/results/regenerate.sh`` read a sweep's folders like any others.

A sweep file (TOML)::

    out = "runs/sweep"                    # results root (``--out`` overrides)
    jumpctl = "target/release/jumpctl"   # binary on the workers (default: $JUMPCTL, then
                                          # jumpctl on PATH, then ./target/release, ./target/debug)
    configs = ["configs/blocks-10cm-high-fast.toml", "configs/blocks-10cm-low-fast.toml"]
    seeds = [0, 1, 2]
    total_steps = 2000000                 # optional: ``jumpctl train --total-steps``
    cpus_per_run = 1                      # Ray resources of one run
    max_retries = 3                       # restarts of a run whose worker died

    [eval]                                # optional, jump runs only
    episodes = 100
    seed = 0

    [[overrides]]                         # optional: variants, each merged over every config
    name = "replay-1"
    sac = { train_freq = 1 }

Paths are relative to the sweep file's folder. An override becomes a config file
``<out>/configs/<config>-<name>.toml`` whose ``base`` is the config (jumpctl's own merging).

Faults: a run whose worker dies is retried by Ray (``max_retries``) and resumes from its last
checkpoint (``jumpctl train --resume``; the resumed run is bit-identical to an uninterrupted one).
``jumpctl`` runs as the worker's child and is killed with it, so its folder lock ends with the
worker. A run that fails on its own (a bad config) is reported with the end of its log and does
not stop the others. A finished run leaves ``<out>/<run id>.done.json``; re-running the sweep
skips it.

Use: ``python -m a1jump.sweep SWEEP.toml [--out DIR] [--address ADDR] [--num-cpus N]``. Without
``--address`` a local Ray instance is started on this machine; with it the driver joins that
cluster (every worker needs this checkout, built, at the same path, and ``out`` on a file system
all workers share, so that a retried run finds its checkpoint).
"""

from __future__ import annotations

import argparse
import ctypes
import dataclasses
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import time
import tomllib
from pathlib import Path
from typing import Any, Callable


class SweepError(ValueError):
    """A sweep file that cannot be run (names the file and the key)."""


@dataclasses.dataclass(frozen=True)
class RunSpec:
    """One run of a sweep."""

    run_id: str
    config: str
    seed: int
    total_steps: int | None
    out: str
    jumpctl: str
    cwd: str
    eval_episodes: int | None
    eval_seed: int


@dataclasses.dataclass
class RunResult:
    """How a run ended: ``state`` is ``finished``, ``skipped`` (finished before) or ``failed``."""

    run_id: str
    state: str
    message: str = ""
    summary: dict[str, Any] = dataclasses.field(default_factory=dict)


def _toml_value(v: Any, where: str) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, float)):
        return repr(v)
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, list):
        return "[" + ", ".join(_toml_value(x, where) for x in v) + "]"
    if isinstance(v, dict):
        items = ", ".join(f"{json.dumps(k)} = {_toml_value(x, where)}" for k, x in v.items())
        return "{" + items + "}"
    raise SweepError(f"{where}: cannot write a value of type {type(v).__name__}")


def _override_config(base: Path, name: str, tables: dict[str, Any], out: Path) -> Path:
    lines = [f"base = {json.dumps(str(base.resolve()))}"]
    for key, value in tables.items():
        lines.append(f"{key} = {_toml_value(value, f'overrides {name!r}: {key}')}")
    path = out / "configs" / f"{base.stem}-{name}.toml"
    path.parent.mkdir(parents=True, exist_ok=True)
    _write_atomic(path, "\n".join(lines) + "\n")
    return path


def _write_atomic(path: Path, text: str) -> None:
    tmp = path.with_name(f".{path.name}.tmp-{os.getpid()}")
    with open(tmp, "w") as f:
        f.write(text)
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)


def default_jumpctl() -> Path:
    """``$JUMPCTL``, else ``jumpctl`` on ``PATH``, else ``target/release/jumpctl`` under the
    current folder (a checkout), else ``target/debug/jumpctl``."""
    if os.environ.get("JUMPCTL"):
        return Path(os.environ["JUMPCTL"])
    on_path = shutil.which("jumpctl")
    if on_path:
        return Path(on_path)
    release = Path("target") / "release" / "jumpctl"
    return release if release.is_file() else Path("target") / "debug" / "jumpctl"


def load_sweep(path: str | os.PathLike[str], out: str | os.PathLike[str] | None = None
               ) -> tuple[list[RunSpec], dict[str, Any]]:
    """Reads a sweep file and expands it into runs. Returns the runs and the Ray options."""
    path = Path(path)
    try:
        doc = tomllib.loads(path.read_text())
    except (OSError, tomllib.TOMLDecodeError) as e:
        raise SweepError(f"{path}: {e}") from e
    known = {"out", "jumpctl", "configs", "seeds", "total_steps", "cpus_per_run",
             "max_retries", "eval", "overrides"}
    unknown = sorted(set(doc) - known)
    if unknown:
        raise SweepError(f"{path}: unknown key(s) {', '.join(unknown)}")
    here = path.parent

    def typed(key: str, kind: type, default: Any = None) -> Any:
        v = doc.get(key, default)
        if v is not None and (not isinstance(v, kind) or isinstance(v, bool) and kind is int):
            raise SweepError(f"{path}: `{key}` must be a {kind.__name__}, not {v!r}")
        return v

    root = Path(out) if out is not None else here / typed("out", str, "runs/sweep")
    configs = typed("configs", list)
    seeds = typed("seeds", list, [0])
    if not configs:
        raise SweepError(f"{path}: `configs` must list at least one config")
    if not seeds or not all(isinstance(s, int) and not isinstance(s, bool) and s >= 0
                            for s in seeds):
        raise SweepError(f"{path}: `seeds` must be a list of integers >= 0, not {seeds!r}")
    total = typed("total_steps", int)
    cpus = doc.get("cpus_per_run", 1)
    if isinstance(cpus, bool) or not isinstance(cpus, (int, float)) or not 0 < cpus <= 1024:
        raise SweepError(f"{path}: `cpus_per_run` must be in (0, 1024], not {cpus}")
    retries = typed("max_retries", int, 3)
    if not 0 <= retries <= 100:
        raise SweepError(f"{path}: `max_retries` must be in 0..=100, not {retries}")
    ev = doc.get("eval") or {}
    if not isinstance(ev, dict) or set(ev) - {"episodes", "seed"}:
        raise SweepError(f"{path}: `[eval]` takes `episodes` and `seed` only")
    jumpctl = Path(here / doc["jumpctl"]) if "jumpctl" in doc else default_jumpctl()
    if not jumpctl.is_file():
        raise SweepError(
            f"{path}: the jumpctl binary {jumpctl} does not exist (build it with `cargo build "
            "--release -p cli --features mujoco`, or set `jumpctl` or $JUMPCTL)"
        )
    overrides = doc.get("overrides", [])
    if not isinstance(overrides, list):
        raise SweepError(f"{path}: `overrides` must be an array of tables ([[overrides]])")
    variants: list[tuple[str, dict[str, Any]]] = [("", {})]
    for i, o in enumerate(overrides):
        name = o.get("name") if isinstance(o, dict) else None
        if not isinstance(name, str) or not re.fullmatch(r"[A-Za-z0-9_.-]+", name):
            raise SweepError(f"{path}: overrides[{i}] needs a `name` of letters, digits, -_.")
        variants.append((name, {k: v for k, v in o.items() if k != "name"}))
    if overrides:
        variants = variants[1:]
    runs = []
    for c in configs:
        if not isinstance(c, str):
            raise SweepError(f"{path}: `configs` must be paths, not {c!r}")
        cfg = here / c
        if not cfg.is_file():
            raise SweepError(f"{path}: config {c!r} not found (looked at {cfg})")
        for name, tables in variants:
            file = _override_config(cfg, name, tables, root) if name else cfg
            stem = f"{cfg.stem}-{name}" if name else cfg.stem
            for s in seeds:
                runs.append(RunSpec(
                    run_id=f"{stem}-seed{s}", config=str(file.resolve()), seed=s,
                    total_steps=total, out=str(root.resolve()), jumpctl=str(jumpctl.resolve()),
                    cwd=os.getcwd(),
                    eval_episodes=ev.get("episodes"), eval_seed=int(ev.get("seed", 0)),
                ))
    ids = [r.run_id for r in runs]
    if len(set(ids)) != len(ids):
        raise SweepError(f"{path}: two runs share a name (configs with the same file name?)")
    return runs, {"num_cpus": float(cpus), "max_retries": retries}


def _die_with_parent() -> None:
    """In the child: ask Linux to kill it when the worker that started it dies."""
    try:
        libc = ctypes.CDLL("libc.so.6", use_errno=True)
        libc.prctl(1, signal.SIGKILL)  # PR_SET_PDEATHSIG
    except OSError:
        pass


def _jumpctl(spec: RunSpec, args: list[str], log: Path) -> str:
    with open(log, "a") as f:
        f.write(f"$ jumpctl {' '.join(args)}\n")
        f.flush()
        # the error alone in the log, without a backtrace
        env = {k: v for k, v in os.environ.items()
               if k not in ("RUST_BACKTRACE", "RUST_LIB_BACKTRACE")}
        p = subprocess.run([spec.jumpctl, *args], stdout=subprocess.PIPE, stderr=f, text=True,
                           preexec_fn=_die_with_parent, cwd=spec.cwd, env=env)
        f.write(p.stdout)
    if p.returncode != 0:
        tail = "".join(log.read_text().splitlines(keepends=True)[-8:])
        raise RuntimeError(f"{spec.run_id}: jumpctl {args[0]} exited {p.returncode}:\n{tail}")
    return p.stdout


def run_one(spec: RunSpec) -> dict[str, Any]:
    """Trains (resuming if the folder has a checkpoint) and evaluates one run; the Ray task."""
    out = Path(spec.out)
    run = out / spec.run_id
    log = out / f"{spec.run_id}.log"
    done = out / f"{spec.run_id}.done.json"
    if done.is_file():
        return json.loads(done.read_text())
    worker = out / f"{spec.run_id}.worker.json"
    attempt = json.loads(worker.read_text())["attempt"] + 1 if worker.is_file() else 1
    _write_atomic(worker, json.dumps({"pid": os.getpid(), "attempt": attempt}))
    start = time.time()
    args = ["train", "--config", spec.config, "--seed", str(spec.seed), "--out", str(run)]
    if spec.total_steps is not None:
        args += ["--total-steps", str(spec.total_steps)]
    if (run / "checkpoint.sac").is_file():
        args.append("--resume")
    elif run.is_dir() and any(run.iterdir()):
        args.append("--overwrite")  # a start killed before its first checkpoint
    stdout = _jumpctl(spec, args, log)
    summary: dict[str, Any] = {"run_id": spec.run_id, "config": spec.config, "seed": spec.seed,
                               "attempts": attempt, "wall_s": round(time.time() - start, 1)}
    m = re.search(r"done: (\d+) steps, (\d+) episodes", stdout)
    if m:
        summary["env_steps"], summary["episodes"] = int(m[1]), int(m[2])
    m = re.search(r"mean return (-?[\d.]+(?:e-?\d+)?) over (\d+) episodes", stdout)
    if m:
        summary["final_eval_mean_return"] = float(m[1])
    recorded = tomllib.loads((run / "config.toml").read_text())
    if spec.eval_episodes and recorded.get("env") == "jump":
        _jumpctl(spec, ["eval", "--run", str(run), "--episodes", str(spec.eval_episodes),
                        "--seed", str(spec.eval_seed), "--out", str(run / "eval")], log)
        summary["eval"] = str(run / "eval")
    _write_atomic(done, json.dumps(summary, indent=1) + "\n")
    return summary


def _bar(done: int, total: int, width: int = 30) -> str:
    filled = width * done // max(total, 1)
    return f"[{'#' * filled}{'.' * (width - filled)}] {done}/{total} runs ended"


def run_sweep(path: str | os.PathLike[str], out: str | os.PathLike[str] | None = None,
              address: str | None = None, num_cpus: int | None = None,
              log: Callable[[str], None] = print, poll_s: float = 0.5) -> list[RunResult]:
    """Runs a sweep on Ray (a local instance without ``address``) and returns each run's end.

    Prints one line per run state change (queued, running, restarted, finished, failed) and the
    overall bar after each end.
    """
    import ray  # the sweep's only dependency beyond the package's own

    runs, opts = load_sweep(path, out)
    Path(runs[0].out).mkdir(parents=True, exist_ok=True)
    started_here = not ray.is_initialized()
    if started_here:
        if address:
            ray.init(address=address, log_to_driver=False)
        else:
            ray.init(num_cpus=num_cpus, include_dashboard=False, log_to_driver=False)
    task = ray.remote(num_cpus=opts["num_cpus"], max_retries=opts["max_retries"],
                      retry_exceptions=False)(run_one)
    results: dict[str, RunResult] = {}
    pending = {}
    for spec in runs:
        done = Path(spec.out) / f"{spec.run_id}.done.json"
        if done.is_file():
            results[spec.run_id] = RunResult(spec.run_id, "skipped", "finished before",
                                             json.loads(done.read_text()))
            log(f"{spec.run_id}: skipped (finished before)")
        else:
            pending[task.remote(spec)] = spec
            log(f"{spec.run_id}: queued")
    seen: dict[str, int] = {}
    try:
        while pending:
            ready, _ = ray.wait(list(pending), num_returns=1, timeout=poll_s)
            for spec in pending.values():
                w = Path(spec.out) / f"{spec.run_id}.worker.json"
                try:
                    attempt = json.loads(w.read_text())["attempt"]
                except (OSError, ValueError, KeyError):
                    continue
                if seen.get(spec.run_id) != attempt:
                    seen[spec.run_id] = attempt
                    log(f"{spec.run_id}: running" if attempt == 1 else
                        f"{spec.run_id}: restarted after a worker failure (attempt {attempt})")
            for ref in ready:
                spec = pending.pop(ref)
                try:
                    summary = ray.get(ref)
                    results[spec.run_id] = RunResult(spec.run_id, "finished", summary=summary)
                    ret = summary.get("final_eval_mean_return")
                    log(f"{spec.run_id}: finished ({summary.get('env_steps')} steps, "
                        f"{summary['wall_s']} s" + (f", mean return {ret}" if ret is not None
                                                     else "") + ")")
                except Exception as e:  # a run's own failure: report it, keep the others going
                    cause = getattr(e, "cause", None) or e
                    results[spec.run_id] = RunResult(spec.run_id, "failed", str(cause))
                    log(f"{spec.run_id}: failed: {cause}")
                ended = sum(r.state != "skipped" for r in results.values())
                log(_bar(ended, ended + len(pending)))
    finally:
        if started_here:
            ray.shutdown()
    ordered = [results[r.run_id] for r in runs]
    _write_atomic(Path(runs[0].out) / "sweep.json",
                  json.dumps([dataclasses.asdict(r) for r in ordered], indent=1) + "\n")
    return ordered


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m a1jump.sweep", description=__doc__.split("\n")[0])
    p.add_argument("sweep", help="sweep file (TOML)")
    p.add_argument("--out", help="results root (overrides the file's `out`)")
    p.add_argument("--address", help="join this Ray cluster instead of starting a local one")
    p.add_argument("--num-cpus", type=int, help="CPUs of the local Ray instance")
    a = p.parse_args(argv)
    try:
        results = run_sweep(a.sweep, a.out, a.address, a.num_cpus)
    except SweepError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    failed = [r for r in results if r.state == "failed"]
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
