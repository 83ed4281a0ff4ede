#!/bin/sh
# Regenerates docs/results/ (README.md and the figures) from the repository root:
#   JUMPCTL=target/release/jumpctl sh docs/results/regenerate.sh
# JUMPCTL must be built with the simulator (`cargo build --release -p cli --features mujoco`,
# after scripts/setup.sh). Every evaluation uses the paper's MDP (docs/decisions/jump-mdp.md),
# the committed jump library (assets/trajectories) and the baseline's 100 episode seeds
# (--seed 0). Outputs go to runs/results/ (not committed) and the page to docs/results/.
#
# The learned policies are the 50 Hz SAC runs listed in RUNS (config:seed:environment steps).
# With TRAIN=1 they are trained, two at a time, to those step counts (a run folder with a
# checkpoint is resumed; same seed, same result); otherwise their folders must already be in
# runs/results/ for the training figures. The committed policies (assets/policies/*.sacp, the
# actor of each run at its step count) are evaluated without any run folder.
# SKIP_EVAL=1 redraws the figures and the page from existing evaluations.
set -eu
J=${JUMPCTL:-target/release/jumpctl}
P=${JUMPCTL_PLOT:-$J}
R=runs/results
D=docs/results
E="--episodes 100 --seed 0 --threads 2"
RUNS="blocks-10cm-high-fast:0:900005 blocks-10cm-high-fast-10cm:0:650020
  blocks-10cm-low-fast:0:1850025 ideal-high-fast:0:300000 blocks-10cm-low-parallel:0:1100145
  blocks-10cm-low-parallel-utd1:0:1150145 go1-blocks-10cm-low:0:300000"
# committed policy : noise : gains : training run (config-seed)
POLICIES="assets/policies/blocks-10cm-high.sacp:blocks-10cm:high:blocks-10cm-high-fast-seed0
  assets/policies/blocks-10cm-high-10cm.sacp:blocks-10cm:high:blocks-10cm-high-fast-10cm-seed0
  assets/policies/blocks-10cm-low.sacp:blocks-10cm:low:blocks-10cm-low-parallel-utd1-seed0
  assets/policies/ideal-high.sacp:ideal:high:ideal-high-fast-seed0
  assets/policies/go1-blocks-10cm-low.sacp:blocks-10cm:low:go1-blocks-10cm-low-seed0"
mkdir -p $R

if [ -z "${SKIP_EVAL:-}" ]; then

if [ -n "${TRAIN:-}" ]; then
  for job in $RUNS; do echo $job; done | xargs -P 2 -L 1 sh -c '
    c=$(echo $0 | cut -d: -f1); k=$(echo $0 | cut -d: -f2); n=$(echo $0 | cut -d: -f3)
    run='"$R"'/$c-seed$k
    resume=""; [ -f $run/checkpoint.sac ] && resume=--resume
    '"$J"' train --config configs/$c.toml --seed $k --out $run --total-steps $n $resume >> $run.log 2>&1'
fi

# The feed-forward baseline (zero offsets) in every setting.
for noise in ideal blocks-5cm blocks-10cm blocks-10cm-per-foot; do
  for g in high low; do
    $J eval --noise $noise --gains $g $E --out $R/eval-ff-$noise-$g
  done
done
# The Go1's feed-forward baseline (assets/go1, its own library).
for noise in ideal blocks-10cm; do
  for g in high low; do
    $J eval --robot assets/go1 --noise $noise --gains $g $E --out $R/eval-ff-go1-$noise-$g
  done
done
# Every committed policy on the same 100 episodes (a policy's own env settings, when it has
# a <name>.env.toml beside it, e.g. its offset bound; the Go1's with --robot assets/go1).
for p in $POLICIES; do
  f=$(echo $p | cut -d: -f1); noise=$(echo $p | cut -d: -f2); g=$(echo $p | cut -d: -f3)
  name=$(basename $f .sacp); extra=""
  [ -f $f ] || { echo "no policy $f: not evaluated"; continue; }
  [ -f assets/policies/$name.env.toml ] && extra="--env-settings assets/policies/$name.env.toml"
  case $name in go1-*) extra="$extra --robot assets/go1" ;; esac
  $J eval --policy $f --noise $noise --gains $g $extra $E --out $R/eval-policy-$name
done

fi

# Figures 4-5 as the paper plots them: the mean reward of the exploring policy's training
# episodes vs environment steps (rolling mean of 100 episodes), the baseline dotted; beside
# them the deterministic evaluations during training (20 episodes each).
for p in $POLICIES; do
  f=$(echo $p | cut -d: -f1); noise=$(echo $p | cut -d: -f2); g=$(echo $p | cut -d: -f3)
  run=$(echo $p | cut -d: -f4); name=$(basename $f .sacp)
  [ -f $f ] && [ -d $R/$run ] || { echo "skipping the figures of $name: no policy or no run folder $R/$run"; continue; }
  ff=$R/eval-ff-$noise-$g; case $name in go1-*) ff=$R/eval-ff-go1-$noise-$g ;; esac
  for metric in rolling eval; do
    $P plot training --group "SAC, $g gains=$R/$run" --metric $metric \
      --baseline "feed-forward, $g gains=$ff" \
      --title "SAC at 50 Hz, $noise, $g gains ($name)" --out $D/training-$name-$metric.png
  done
done

# One environment against two in parallel (num_envs = 2, otherwise the same config), per
# environment step.
if [ -d $R/blocks-10cm-low-fast-seed0 ] && [ -d $R/blocks-10cm-low-parallel-seed0 ]; then
  for metric in rolling eval; do
    $P plot training --group "one environment=$R/blocks-10cm-low-fast-seed0" \
      --group "two environments=$R/blocks-10cm-low-parallel-seed0" --metric $metric \
      --baseline "feed-forward, low gains=$R/eval-ff-blocks-10cm-low" \
      --title "SAC at 50 Hz, blocks-10cm, low gains: 1 vs 2 environments" \
      --out $D/training-low-parallel-$metric.png
  done
fi

# One gradient step per 4 environment steps against one per step (Table II's replay ratio),
# both on two environments.
if [ -d $R/blocks-10cm-low-parallel-seed0 ] && [ -d $R/blocks-10cm-low-parallel-utd1-seed0 ]; then
  for metric in rolling eval; do
    $P plot training --group "1 update per 4 steps=$R/blocks-10cm-low-parallel-seed0" \
      --group "1 update per step=$R/blocks-10cm-low-parallel-utd1-seed0" --metric $metric \
      --baseline "feed-forward, low gains=$R/eval-ff-blocks-10cm-low" \
      --title "SAC at 50 Hz, blocks-10cm, low gains, 2 environments: replay ratio" \
      --out $D/training-low-utd1-$metric.png
  done
fi

# The page.
set -- --eval
for noise in ideal blocks-5cm blocks-10cm blocks-10cm-per-foot; do
  for g in high low; do set -- "$@" "feed-forward $g@$noise=$R/eval-ff-$noise-$g"; done
done
for noise in ideal blocks-10cm; do
  for g in high low; do set -- "$@" "Go1 feed-forward $g@$noise=$R/eval-ff-go1-$noise-$g"; done
done
for p in $POLICIES; do
  f=$(echo $p | cut -d: -f1); noise=$(echo $p | cut -d: -f2); g=$(echo $p | cut -d: -f3)
  name=$(basename $f .sacp)
  [ -f $R/eval-policy-$name/summary.json ] || continue
  set -- "$@" "SAC $g ($name)@$noise=$R/eval-policy-$name"
done
set -- "$@" --train
for job in $RUNS; do
  c=$(echo $job | cut -d: -f1); k=$(echo $job | cut -d: -f2)
  [ -d $R/$c-seed$k ] && set -- "$@" $R/$c-seed$k
done
set -- "$@" --figure
for p in $POLICIES; do
  f=$(echo $p | cut -d: -f1); name=$(basename $f .sacp)
  [ -f $D/training-$name-rolling.png ] && set -- "$@" \
    "$D/training-$name-rolling.png=$name: rolling mean of 100 training episodes (exploring policy), baseline dotted" \
    "$D/training-$name-eval.png=$name: deterministic evaluations during training (20 episodes each)"
done
[ -f $D/training-low-parallel-rolling.png ] && set -- "$@" \
  "$D/training-low-parallel-rolling.png=blocks-10cm, low gains, one environment against two in parallel: rolling mean of 100 training episodes" \
  "$D/training-low-parallel-eval.png=the same: deterministic evaluations during training (20 episodes each)"
[ -f $D/training-low-utd1-rolling.png ] && set -- "$@" \
  "$D/training-low-utd1-rolling.png=blocks-10cm, low gains, two environments, one gradient step per 4 environment steps against one per step: rolling mean of 100 training episodes" \
  "$D/training-low-utd1-eval.png=the same: deterministic evaluations during training (20 episodes each)"
$P report --title "jumpctl results" --out $D/README.md --notes $D/notes.md \
  --command "sh docs/results/regenerate.sh  # all the evaluations, figures and this page" "$@"
