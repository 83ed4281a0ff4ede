"""The model-gap workflow (crate model-gap): sim-vs-measured logs, find and fit what is missing."""

from __future__ import annotations

import json
import os
from typing import Any

from . import _a1jump


def record_gap_log(
    path: str | os.PathLike[str],
    effects: str = "",
    *,
    settings: dict[str, Any] | None = None,
) -> int:
    """Records a "measured" log on the simulated A1 with hidden ``effects`` (a spec such as
    ``"joint-damping=0.5, payload=1.5"``; empty = the nominal model plus sensor noise) and
    writes it to ``path`` (CSV, measured-log schema 1). ``settings`` overlays
    ``RecordSettings`` (``duration_s``, ``seed``, ``protocol``, ...). Returns the sample count.

    Raises:
        ValueError: a bad effect spec or setting.
        OSError: ``path`` cannot be written.
    """
    return _a1jump.record_gap_log(
        os.fspath(path), effects, json.dumps(settings) if settings is not None else None
    )


def analyze_gap(
    path: str | os.PathLike[str],
    *,
    settings: dict[str, Any] | None = None,
    report_dir: str | os.PathLike[str] | None = None,
    skip_corrupt_rows: bool = False,
) -> dict[str, Any]:
    """Runs the model-gap workflow on the measured log at ``path``: compares the nominal
    simulator with the log on short windows, searches the candidate effects, fits and names
    those the evidence supports (Rust ``model_gap::analyze``; the GIL is released).

    Returns the ``GapAnalysis`` as a dict: ``outcome`` ("identified", "no-significant-effect",
    "unexplained-residual"), ``identified`` (kind, value, 95 % CI, ...), held-out costs, noise
    floor, rounds, breakdown, replays; ``skipped_rows``; with ``report_dir``, ``files`` (the
    Markdown report, model overlay, JSON and plots written there).

    Raises:
        OSError: the log cannot be read.
        ValueError: a malformed log (the message names line and column), bad settings.
    """
    raw = _a1jump.analyze_gap_json(
        os.fspath(path),
        json.dumps(settings) if settings is not None else None,
        os.fspath(report_dir) if report_dir is not None else None,
        skip_corrupt_rows,
    )
    return json.loads(raw)
