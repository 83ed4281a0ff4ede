#!/usr/bin/env bash
# The main job, end to end and quick (a few minutes on 2 cores): set up, build jumpctl with the
# simulator; evaluate the committed 50 Hz policy (assets/policies) against the feed-forward
# baseline under 0-10 cm front/rear blocks on the committed 13-jump library; optimize a 0.6 m
# jump, evaluate the baseline on it in MuJoCo (ideal ground and 5 cm blocks), train SAC foot
# offsets briefly (a smoke run of the pipeline), evaluate that policy, and write a small report
# to runs/demo/REPORT.md. Numbers are real and honest: the short training is far from the
# paper's (see README). The optimizer often stops at its iteration limit slightly short
# of its 1e-6 tolerance; the demo tracks such a trajectory if its constraint violation is below
# 1e-3 (--max-violation).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
scripts/setup.sh
unset RUSTFLAGS
cargo build --release --locked -p cli --features mujoco
j=target/release/jumpctl
demo=runs/demo
mkdir -p "$demo"

echo "== the robot stands (1 s)"
$j stand --seconds 1 --every 0.25

echo "== the committed policy against the feed-forward baseline, 0-10 cm blocks, low gains, 20 episodes each"
$j eval --noise blocks-10cm --gains low --episodes 20 --seed 0 --out "$demo/eval-baseline-blocks10"
$j eval --policy assets/policies/blocks-10cm-low.sacp --noise blocks-10cm --gains low \
  --episodes 20 --seed 0 --out "$demo/eval-committed-blocks10"

echo "== optimize a jump: 0.6 m forward onto flat ground"
$j trajopt --x 0.6 --z 0.0 --out "$demo/trajectories"

echo "== the feed-forward baseline in MuJoCo"
$j eval --max-violation 1e-3 --trajectories "$demo/trajectories" --noise ideal --episodes 10 --out "$demo/eval-baseline-ideal"
$j eval --max-violation 1e-3 --trajectories "$demo/trajectories" --noise blocks-5cm --episodes 20 --out "$demo/eval-baseline-blocks5"

echo "== a short SAC training of the foot offsets (blocks up to 5 cm)"
cat > "$demo/train.toml" <<TOML
seed = 0
env = "jump"
[jump]
trajectories = "$demo/trajectories"
max_violation = 1e-3
noise = "blocks-5cm"
gains = "high"
[sac]
hidden_sizes = [256, 256]
learning_starts = 500
[train]
total_steps = 2000
eval_every_steps = 1000
eval_episodes = 5
checkpoint_every_steps = 1000
progress_every_steps = 100
TOML
$j train --overwrite --config "$demo/train.toml" --out "$demo/train"   # a fresh smoke run each time
$j eval --max-violation 1e-3 --trajectories "$demo/trajectories" --noise blocks-5cm --episodes 20 \
  --policy "$demo/train/policy.sacp" --out "$demo/eval-policy-blocks5"

$j report --out "$demo/REPORT.md" --command "scripts/demo.sh" \
  --eval "feed-forward, library, blocks 0-10 cm, low gains=$demo/eval-baseline-blocks10" \
         "committed 50 Hz policy, library, blocks 0-10 cm, low gains=$demo/eval-committed-blocks10" \
         "baseline, ideal=$demo/eval-baseline-ideal" "baseline, blocks 5 cm=$demo/eval-baseline-blocks5" \
         "SAC 2000 steps, blocks 5 cm=$demo/eval-policy-blocks5" \
  --train "$demo/train"
cat "$demo/REPORT.md"
