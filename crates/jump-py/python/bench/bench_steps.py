"""Policy steps per second of a1jump's JumpEnv (single) and JumpVecEnv (N envs on T threads)
against the Rust env run alone (the same loop in Rust, compiled into the same extension).

    .venv/bin/python crates/jump-py/python/bench/bench_steps.py [--steps 1500] [--repeats 5]

Every configuration runs all-zero actions on a 1 s hold reference (50 steps an episode) with
the default noise (ideal) and limits, resetting with seeds 0, 1, ... when an episode ends; the
configurations are interleaved `repeats` times and the medians reported. Resets are included
in the time; for the vector env only the steps that stepped an episode are counted (the
autoreset step of an environment runs its reset instead).
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import time

import numpy as np

from a1jump import JumpEnv, JumpVecEnv


def _cpu_s() -> float:
    t = os.times()
    return t.user + t.system


def measured(run):
    """(steps/s, process CPU seconds per wall second) of ``run() -> (steps, wall_s)``."""
    cpu = _cpu_s()
    steps, wall = run()
    return steps / wall, (_cpu_s() - cpu) / wall


def rust_rate(steps: int) -> tuple[int, float]:
    env = JumpEnv(hold_seconds=1.0)
    n, _, seconds = env.rust_benchmark(steps, 0)
    return n, seconds


def python_rate(steps: int) -> tuple[int, float]:
    env = JumpEnv(hold_seconds=1.0)
    action = np.zeros(12)
    start = time.perf_counter()
    episode = 0
    env.reset(seed=episode)
    for _ in range(steps):
        _, _, terminated, truncated, _ = env.step(action)
        if terminated or truncated:
            episode += 1
            env.reset(seed=episode)
    return steps, time.perf_counter() - start


def vector_rate(steps: int, num_envs: int, threads: int) -> tuple[int, float]:
    vec = JumpVecEnv(num_envs, threads=threads, hold_seconds=1.0)
    actions = np.zeros((num_envs, 12))
    calls = max(1, steps // num_envs)
    start = time.perf_counter()
    vec.reset(seed=0)
    resetting = np.zeros(num_envs, dtype=bool)
    counted = 0
    for _ in range(calls):
        _, _, terminated, truncated, _ = vec.step(actions)
        counted += int(num_envs - resetting.sum())
        resetting = terminated | truncated
    return counted, time.perf_counter() - start


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=1500, help="policy steps per measurement")
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    configs = {
        "rust single": lambda: rust_rate(args.steps),
        "python single": lambda: python_rate(args.steps),
        "python vec N=2 T=1": lambda: vector_rate(args.steps, 2, 1),
        "python vec N=2 T=2": lambda: vector_rate(args.steps, 2, 2),
        "python vec N=4 T=2": lambda: vector_rate(args.steps, 4, 2),
    }
    rates: dict[str, list[float]] = {k: [] for k in configs}
    cpu: dict[str, list[float]] = {k: [] for k in configs}
    for _ in range(args.repeats):
        for name, run in configs.items():
            rate, busy = measured(run)
            rates[name].append(rate)
            cpu[name].append(busy)
    medians = {k: statistics.median(v) for k, v in rates.items()}
    base = medians["rust single"]
    print(f"cores: {os.cpu_count()}, load average: {os.getloadavg()[0]:.1f}, "
          f"steps per measurement: {args.steps}, repeats: {args.repeats}")
    print(f"{'configuration':<22}{'median steps/s':>16}{'min':>8}{'max':>8}"
          f"{'vs rust single':>16}{'cpu/wall':>10}")
    for k, m in medians.items():
        print(f"{k:<22}{m:>16.0f}{min(rates[k]):>8.0f}{max(rates[k]):>8.0f}{m / base:>16.2f}"
              f"{statistics.median(cpu[k]):>10.2f}")
    print(json.dumps({"medians_steps_per_s": medians, "all": rates, "cpu_per_wall": cpu}))


if __name__ == "__main__":
    main()
