#!/usr/bin/env bash
# Every test of the workspace: the docs check, formatting, lints, unit/integration/doc tests of
# the default members (no simulator), then the MuJoCo-backed crates, the Python package, the
# IPOPT reference's model check (installs casadi==3.8.0 into .deps/ipopt-reference), then the
# docs.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
scripts/setup.sh
unset RUSTFLAGS # it would replace the rpath flags of .cargo/config.toml

echo "== docs: no work-period markers; checked statements in step (scripts/check-docs.sh)"
scripts/check-docs.sh
echo "== cargo fmt --check"
cargo fmt --all -- --check
echo "== cargo clippy"
cargo clippy --locked --workspace --all-targets --features cli/mujoco -- -D warnings
echo "== tests: default members (no simulator)"
cargo test --locked
echo "== tests: simulator-backed crates"
# Their README doctests are linked in a temporary folder, out of reach of the rpaths in
# .cargo/config.toml, so they find libmujoco through the loader's path.
export LD_LIBRARY_PATH="$root/.deps/mujoco${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}"
cargo test --locked -p sim-mujoco -p jump-env -p model-gap -p cli --features cli/mujoco
echo "== Python package (a1jump): maturin build into .venv, pytest"
scripts/python-tests.sh
echo "== IPOPT reference (scripts/ipopt-reference): its CasADi model against the Rust model"
scripts/ipopt-reference/run.sh --check
echo "== docs"
RUSTDOCFLAGS="-D warnings" cargo doc --locked --workspace --no-deps --features cli/mujoco
echo "== all tests passed"
