#!/usr/bin/env bash
# IPOPT reference for the jump NLP: install CasADi 3.8.0 (bundles IPOPT 3.14 + MUMPS) into
# .deps/ipopt-reference once, export the problem from the Rust crate, solve it with IPOPT.
#
#   scripts/ipopt-reference/run.sh [reference.py arguments: --goals, --runs, --json, --check, ...]
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../.." && pwd)"
deps="$root/.deps/ipopt-reference"
stamp="$deps/.installed-casadi-3.8.0"
python="${PYTHON:-python3}"

if [[ ! -f "$stamp" ]]; then
    echo "installing casadi==3.8.0 and numpy into $deps" >&2
    mkdir -p "$deps"
    "$python" -m pip install --quiet --disable-pip-version-check --root-user-action=ignore --upgrade \
        --target "$deps" "casadi==3.8.0" numpy >&2
    touch "$stamp"
fi

# The export is not timed, so the dev profile will do (the workspace optimizes it; `cargo test`
# has usually built it already).
echo "building the export_problem example" >&2
(cd "$root" && cargo build --quiet -p jump-trajopt --example export_problem)
problem="$root/.deps/ipopt-reference-problem.json"
"${CARGO_TARGET_DIR:-$root/target}/debug/examples/export_problem" > "$problem.tmp"
mv "$problem.tmp" "$problem"

PYTHONPATH="$deps${PYTHONPATH:+:$PYTHONPATH}" exec "$python" "$here/reference.py" \
    --problem "$problem" "$@"
