"""The Rust calls release the GIL: a Python thread keeps running while they compute."""

from __future__ import annotations

import threading
import time

from a1jump import JumpEnv, JumpVecEnv


def _largest_pause_while(call) -> tuple[float, float]:
    """Runs ``call`` in a thread; returns (its duration, the longest pause of a Python loop in
    this thread meanwhile)."""
    started, done = threading.Event(), threading.Event()
    span = [0.0, 0.0]

    def worker():
        started.set()
        span[0] = time.perf_counter()
        call()
        span[1] = time.perf_counter()
        done.set()

    t = threading.Thread(target=worker)
    t.start()
    started.wait()
    last, pause = time.perf_counter(), 0.0
    while not done.is_set():
        now = time.perf_counter()
        pause = max(pause, now - last)
        last = now
    t.join()
    return span[1] - span[0], pause


def test_a_long_rust_call_does_not_block_python_threads():
    env = JumpEnv(hold_seconds=1.0)
    duration, pause = _largest_pause_while(lambda: env.rust_benchmark(1200, 0))
    assert duration > 0.2
    # Holding the GIL would stall this thread for the whole call.
    assert pause < 0.5 * duration, (duration, pause)


def test_vector_reset_and_step_release_the_gil():
    vec = JumpVecEnv(12, threads=1, hold_seconds=1.0)
    # Several resets, so the call lasts well beyond the loop's timer resolution on a fast machine
    # (one reset of 12 envs takes about 0.07 s here when the machine is idle).
    duration, pause = _largest_pause_while(lambda: [vec.reset(seed=s) for s in range(8)])
    assert duration > 0.1
    assert pause < 0.5 * duration, (duration, pause)
