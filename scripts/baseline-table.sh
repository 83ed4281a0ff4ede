#!/usr/bin/env bash
# The README's baseline table: the paper's feed-forward controller (no learned offsets) on the
# committed jump library, 100 episodes per setting (seeds 0..99), three noise presets x high and
# low joint gains, controller limits voltage-and-power. Writes runs/baseline/<noise>-<gains>/
# (episodes.csv, summary.json) and runs/baseline/REPORT.md. Takes about a minute on 2 cores.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
scripts/setup.sh
cargo build --release --locked -p cli --features mujoco
j=target/release/jumpctl
labels=()
for noise in ideal blocks-5cm blocks-10cm; do
  for gains in high low; do
    out="runs/baseline/$noise-$gains"
    $j eval --policy feedforward --noise "$noise" --gains "$gains" --episodes 100 --seed 0 \
      --threads 2 --out "$out" "$@"
    labels+=("$noise, $gains gains=$out")
  done
done
$j report --out runs/baseline/REPORT.md --command "scripts/baseline-table.sh" --eval "${labels[@]}"
cat runs/baseline/REPORT.md
