#!/usr/bin/env bash
# A/B timing of two builds of jump-trajopt's `solve_jump` example on one jump, run in turn so
# that both see the same host load (the 2-core machines here are noisy: compare medians of
# ratios measured in one run, never single timings).
#
#   scripts/ab-trajopt.sh N X Z BIN_A BIN_B
#
# BIN_A/B: paths to `solve_jump` binaries, e.g. one built from an older revision in a worktree:
#   git worktree add /tmp/base <rev> && (cd /tmp/base && CARGO_TARGET_DIR=/tmp/base-target \
#     cargo build --release -p jump-trajopt --example solve_jump)
# Both run the NLP interior point (through `SETTINGS`, which every build of the example reads).
# Prints the median solve time of each (the solver's own wall time) and B/A.
set -euo pipefail
if [ $# -ne 5 ]; then
  echo "usage: $0 N X Z BIN_A BIN_B" >&2
  exit 2
fi
n=$1 x=$2 z=$3
bins=("$4" "$5")
for b in "${bins[@]}"; do
  [ -x "$b" ] || { echo "$0: $b is not an executable" >&2; exit 2; }
done
for _ in $(seq "$n"); do
  for k in 0 1; do
    out=$(SETTINGS='{"sqp": {"method": "interior-point"}}' RAYON_NUM_THREADS=2 QUIET=1 \
      "${bins[$k]}" "$x" "$z" 2>&1)
    t=$(printf '%s\n' "$out" | grep -oE '[0-9.]+ s, peak' | grep -oE '^[0-9.]+') || {
      echo "$0: no solve time in the output of ${bins[$k]}:" >&2
      printf '%s\n' "$out" >&2
      exit 1
    }
    echo "$k $t"
  done
done | python3 -c '
import statistics, sys
t = {"0": [], "1": []}
for line in sys.stdin:
    k, v = line.split()
    t[k].append(float(v))
a, b = statistics.median(t["0"]), statistics.median(t["1"])
ta, tb = t["0"], t["1"]
print(f"A median {a:.3f} s ({min(ta):.3f}-{max(ta):.3f}), "
      f"B median {b:.3f} s ({min(tb):.3f}-{max(tb):.3f}), B/A {b / a:.3f}")
'
