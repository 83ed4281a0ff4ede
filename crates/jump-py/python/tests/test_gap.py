"""The model-gap workflow from Python: a log recorded with a hidden joint damping is analysed
and the damping is named and fitted; malformed logs and specs raise."""

from __future__ import annotations

import pytest

from a1jump import analyze_gap, record_gap_log


def test_hidden_damping_is_named_and_fitted(tmp_path):
    log = tmp_path / "damping.csv"
    n = record_gap_log(log, "joint-damping=0.5", settings={"duration_s": 2.5, "seed": 11})
    assert n >= 2000 and log.stat().st_size > 100_000
    report = tmp_path / "report"
    a = analyze_gap(log, report_dir=report)
    assert a["outcome"] == "identified"
    effect = a["identified"][0]
    assert effect["kind"] == "joint-damping"
    assert abs(effect["value"] - 0.5) <= 0.1
    assert a["final_held_out_cost"] < a["nominal_held_out_cost"]
    assert a["skipped_rows"] == 0
    text = open(a["files"]["report"]).read()
    assert "joint-damping" in text


def test_gap_bad_input(tmp_path):
    with pytest.raises(ValueError, match="joint-dampin"):
        record_gap_log(tmp_path / "x.csv", "joint-dampin=0.5")
    with pytest.raises(ValueError, match="duration_s"):
        record_gap_log(tmp_path / "x.csv", settings={"duration_s": -1.0})
    with pytest.raises(OSError, match="missing.csv"):
        analyze_gap(tmp_path / "missing.csv")
    bad = tmp_path / "bad.csv"
    bad.write_text("time_s,q0\n0.0,1.0\n")
    with pytest.raises(ValueError):
        analyze_gap(bad)


def test_a_window_that_does_not_fit_the_log_is_a_value_error(tmp_path):
    """Issue 29, point 3: a window that does not fit the log is an ordinary ValueError (not a
    PanicException, which `except Exception` does not catch) naming the window and the log's
    duration and rate."""
    log = tmp_path / "short.csv"
    record_gap_log(log, settings={"duration_s": 0.5, "seed": 3})
    for window_s, says in [(1e19, "longer than the log"), (1e-9, "at least 2 rows")]:
        with pytest.raises(ValueError, match="window_s") as info:
            analyze_gap(log, settings={"compare": {"window_s": window_s}})
        text = str(info.value)
        assert says in text and "0.500 s" in text and "1000.0 Hz" in text, text
