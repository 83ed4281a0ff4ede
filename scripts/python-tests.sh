#!/usr/bin/env bash
# The Python package a1jump (crates/jump-py): builds it with maturin into a project-local virtual
# environment (<repo>/.venv) and runs its pytest suite. Idempotent: the venv, the Python
# dependencies and the builds are reused when nothing changed.
#
#   scripts/python-tests.sh            # set up, build, test (SB3 smoke test included)
#   A1JUMP_NO_TORCH=1 scripts/...      # do not install torch/SB3: the SB3 smoke test is skipped
#   scripts/python-tests.sh -k limits  # extra arguments go to pytest
#
# torch comes from PyPI, whose Linux wheel pulls the CUDA libraries (about 5 GB installed, 2-3 min
# on a fresh machine); the CPU-only index is not reachable from these machines. If torch cannot be
# installed the script goes on and the SB3 test reports itself skipped with the reason.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
scripts/setup.sh # MuJoCo's library in .deps/ (the extension links it)
unset RUSTFLAGS  # it would replace the rpath flags of .cargo/config.toml

venv="$root/.venv"
py="$venv/bin/python"
pip=("$py" -m pip --disable-pip-version-check --no-input --quiet)

# 1. The virtual environment.
if [[ ! -x "$py" ]] || ! "$py" -c 'import sys' 2>/dev/null; then
  echo "python-tests: creating $venv"
  rm -rf "$venv"
  python3 -m venv "$venv"
fi

# 2. Python dependencies, pinned; a stamp names exactly what was installed.
base_reqs=("maturin==1.16.0" "numpy==2.4.6" "gymnasium==1.4.0" "pytest==9.2.0")
sb3_reqs=("stable-baselines3==2.9.2")
onnx_reqs=("onnxruntime==1.32.0") # test_onnx_export.py: runs `jumpctl export`'s models
sweep_reqs=("ray==2.61.0")         # a1jump.sweep and test_sweep.py: runs on a local Ray instance
stamp_base="$venv/.a1jump-base-$(echo "${base_reqs[*]}" | sha1sum | cut -c1-12)"
stamp_sb3="$venv/.a1jump-sb3-$(echo "${sb3_reqs[*]}" | sha1sum | cut -c1-12)"
stamp_onnx="$venv/.a1jump-onnx-$(echo "${onnx_reqs[*]}" | sha1sum | cut -c1-12)"
stamp_sweep="$venv/.a1jump-sweep-$(echo "${sweep_reqs[*]}" | sha1sum | cut -c1-12)"
if [[ ! -f "$stamp_base" ]]; then
  echo "python-tests: installing ${base_reqs[*]}"
  "${pip[@]}" install "${base_reqs[@]}"
  touch "$stamp_base"
fi
# An optional group: installed once (its stamp), or skipped with a warning naming the tests
# that will then report themselves skipped.
install_optional() { # stamp what-is-skipped requirement...
  local stamp="$1" skipped="$2"
  shift 2
  [[ -f "$stamp" ]] && return 0
  echo "python-tests: installing $*"
  if "${pip[@]}" install "$@"; then
    touch "$stamp"
  else
    echo "python-tests: WARNING: $* could not be installed; $skipped will be skipped" >&2
  fi
}
install_optional "$stamp_sweep" "the sweep tests" "${sweep_reqs[@]}"
install_optional "$stamp_onnx" "the ONNX export test" "${onnx_reqs[@]}"
if [[ -n "${A1JUMP_NO_TORCH:-}" ]]; then
  echo "python-tests: A1JUMP_NO_TORCH set: torch and stable-baselines3 not installed"
else
  # with torch from PyPI: large, once
  install_optional "$stamp_sb3" "the SB3 smoke test" "${sb3_reqs[@]}"
fi

# 3. Build the extension with maturin in its own target dir (maturin configures pyo3 for an
#    extension module; sharing target/ would make cargo rebuild pyo3 after every switch), and
#    install the wheel. --auditwheel skip keeps the rpath to .deps/mujoco instead of bundling.
wheels="$root/target/maturin/wheels"
rm -rf "$wheels"
echo "python-tests: maturin build --release"
"$venv/bin/maturin" build --release --quiet --auditwheel skip \
  --manifest-path crates/jump-py/Cargo.toml --interpreter "$py" \
  --target-dir "$root/target/maturin" --out "$wheels"
"${pip[@]}" install --force-reinstall --no-deps "$wheels"/a1jump-*.whl

# 4. The Rust side of the comparisons: a small example binary that runs jump-env, motor-limits
#    and sac's policies directly, and jumpctl itself (`export`; cargo's own target dir and
#    profile).
echo "python-tests: cargo build -p jump-py --example reference; cargo build -p cli"
cargo build --quiet -p jump-py --example reference
cargo build --quiet -p cli --bin jumpctl
export A1JUMP_REFERENCE_BIN="$root/target/debug/examples/reference"
export A1JUMP_JUMPCTL_BIN="$root/target/debug/jumpctl"

# 5. The tests.
echo "python-tests: pytest"
# From the repo root, so that the package sources (without the compiled module) do not shadow
# the installed package.
cd "$root"
exec "$py" -m pytest crates/jump-py/python/tests -q -rs "$@"
