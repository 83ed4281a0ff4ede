"""Shared fixtures: the Rust reference binary (crates/jump-py/examples/reference.rs)."""

from __future__ import annotations

import json
import os
import subprocess
from pathlib import Path
from typing import Any

import pytest

REPO = Path(__file__).resolve().parents[4]


def _reference_bin() -> Path:
    env = os.environ.get("A1JUMP_REFERENCE_BIN")
    return Path(env) if env else REPO / "target" / "debug" / "examples" / "reference"


@pytest.fixture(scope="session")
def rust_reference(tmp_path_factory: pytest.TempPathFactory):
    """Runs the Rust reference binary: ``rust_reference("rollout", {...}) -> dict``."""
    binary = _reference_bin()
    if not binary.is_file():
        pytest.fail(
            f"the Rust reference binary {binary} is missing: build it with "
            "`cargo build -p jump-py --example reference` (scripts/python-tests.sh does) or set "
            "A1JUMP_REFERENCE_BIN"
        )
    tmp = tmp_path_factory.mktemp("rust")
    counter = iter(range(1_000_000))

    def run(command: str, payload: dict[str, Any]) -> dict[str, Any]:
        k = next(counter)
        src, dst = tmp / f"in{k}.json", tmp / f"out{k}.json"
        src.write_text(json.dumps(payload))
        subprocess.run([str(binary), command, str(src), str(dst)], check=True)
        return json.loads(dst.read_text())

    return run
