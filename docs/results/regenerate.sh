#!/bin/sh
# Regenerates docs/results/ (README.md and the figures) from the repository root:
#   JUMPCTL=target/release/jumpctl sh docs/results/regenerate.sh
# JUMPCTL must be built with the simulator (`cargo build --release -p cli --features mujoco`)
# and find libmujoco (LD_LIBRARY_PATH=.deps/mujoco after scripts/setup.sh). Everything it makes
# goes to runs/results/ (not committed). On 2 cores: about 10 minutes for the three short
# ablation trainings and 10 minutes of evaluations.
#
# The learned policies under 0-10 cm blocks are the three one-hour runs of
# configs/blocks-10cm-high-1h.toml (session 7). They are trained only with TRAIN_1H=1 (three at
# once, then about an hour; each stops at the step count its session-7 run reached in its
# hour, so the result is the same run); otherwise the runs must already be in
# runs/results/b10-1h-seed<k>.
# SKIP_EVAL=1 redraws the figures and the page from existing runs and evaluations;
# SKIP_TRAIN=1 keeps existing short ablation runs.
set -eu
J=${JUMPCTL:-target/release/jumpctl}
# plot and report need no simulator; any build of jumpctl with them will do.
P=${JUMPCTL_PLOT:-$J}
R=runs/results
D=docs/results
E="--episodes 100 --threads 2"
# The jump library as committed at this revision (the runs here were trained on it), extracted
# into runs/results/library so that a library being rewritten in the working tree is not used.
REV=${LIBRARY_REV:-c68504d}
L=$R/library
mkdir -p $L
for f in $(git ls-tree --name-only $REV assets/trajectories/ | grep '\.json$'); do
  git show $REV:$f > $L/$(basename $f)
done
# Steps each seed's one-hour run reached: its last checkpoint before the hour was up (training
# stops at exactly total_steps, so these reproduce those checkpoints).
STEPS_1H="0:230035 1:235015 2:230020"
B=$R/b10-1h
if [ -z "${SKIP_EVAL:-}" ]; then

if [ -n "${TRAIN_1H:-}" ]; then
  for ks in $STEPS_1H; do
    k=${ks%%:*}; n=${ks##*:}
    sed -e "s|^trajectories = .*|trajectories = \"$L\"|" -e "s|^total_steps = .*|total_steps = $n|" \
      configs/blocks-10cm-high-1h.toml > $R/b10-1h-seed$k.toml
    $J train --config $R/b10-1h-seed$k.toml --seed $k --out $B-seed$k > $B-seed$k.log 2>&1 &
  done
  wait
fi
if [ -z "${SKIP_TRAIN:-}" ]; then
  for m in saturate voltage voltage-and-power; do
    $J train --config configs/short-ablation-$m.toml --out $R/short-ablation-$m-seed0 \
      > $R/short-ablation-$m.log 2>&1 &
  done
  wait
fi

# Feed-forward baseline, every setting of Figs. 4-5, on the 13-jump library.
for noise in ideal blocks-5cm blocks-10cm; do
  for g in high low; do
    $J eval --trajectories $L --noise $noise --gains $g $E --out $R/eval-ff-$noise-$g
  done
done
# The one-hour policies, 100 episodes each on their own environment (--run: offset bound,
# ramping, noise and gains of the run's config).
for k in 0 1 2; do
  $J eval --run $B-seed$k --trajectories $L $E --out $R/eval-b10-1h-seed$k
done

# The ablation (paper Cases 1-3): policies trained with the controller in each limit mode,
# evaluated on the plant that obeys both limits with a 6 cm block under the front feet, on the
# paper's three targets; one (deterministic) episode each, with its trace.
for m in saturate voltage voltage-and-power; do
  for ref in x0.60_z0.20 x0.60_z0.00 x0.70_z0.10; do
    $J eval --trajectories $L --run $R/short-ablation-$m-seed0 --limits $m \
      --plant-limits voltage-and-power --reference jump_$ref --noise front-block-6cm --episodes 1 \
      --traces 1 --out $R/trace-ablation-$m-$ref
  done
done
# The same scene with the feed-forward controller in each limit mode, jump (0.6, 0.2); and the
# three targets with both limits.
for mode in saturate voltage voltage-and-power; do
  $J eval --trajectories $L --limits $mode --plant-limits voltage-and-power --reference jump_x0.60_z0.20 \
    --noise front-block-6cm --episodes 1 --traces 1 --out $R/trace-ff-$mode-x0.60_z0.20
done
for ref in x0.60_z0.00 x0.70_z0.10; do
  $J eval --trajectories $L --limits voltage-and-power --plant-limits voltage-and-power --reference jump_$ref \
    --noise front-block-6cm --episodes 1 --traces 1 --out $R/trace-ff-voltage-and-power-$ref
done

fi

# Figures (each writes <figure>.cmd with its own command line).
$P plot training --run $B-seed0 $B-seed1 $B-seed2 --label "SAC, 1 h" \
  --baseline "feed-forward=$R/eval-ff-blocks-10cm-high" \
  --title "SAC under 0-10 cm blocks, high gains, 3 seeds (band min-max), baseline dotted" \
  --out $D/training-b10-1h.png
$P plot training --run $B-seed0 $B-seed1 $B-seed2 --label "SAC, 1 h" --metric eval \
  --baseline "feed-forward=$R/eval-ff-blocks-10cm-high" \
  --title "Deterministic evaluations while training (10 episodes each)" \
  --out $D/training-b10-1h-eval.png
T=traces/episode_0.csv
A=$R/trace-ablation
$P plot trace --trace $A-saturate-x0.60_z0.20/$T $A-voltage-x0.60_z0.20/$T \
  $A-voltage-and-power-x0.60_z0.20/$T \
  --label "Case 1: trained with saturate" --label "Case 2: trained with voltage" \
  --label "Case 3: trained with voltage-and-power" --panels all \
  --title "Short ablation policies, jump (0.6, 0.2), 6 cm front block, plant with both limits" \
  --out $D/ablation-x0.60_z0.20.png
$P plot trace --trace $R/trace-ff-saturate-x0.60_z0.20/$T $R/trace-ff-voltage-x0.60_z0.20/$T \
  $R/trace-ff-voltage-and-power-x0.60_z0.20/$T \
  --label "controller: saturate" --label "controller: voltage" --label "controller: voltage-and-power" \
  --panels motors --out $D/trace-limit-modes-motors.png
$P plot trace --trace $R/trace-ff-saturate-x0.60_z0.20/$T $R/trace-ff-voltage-x0.60_z0.20/$T \
  $R/trace-ff-voltage-and-power-x0.60_z0.20/$T \
  --label "controller: saturate" --label "controller: voltage" --label "controller: voltage-and-power" \
  --panels power --out $D/trace-limit-modes-power.png
$P plot trace --trace $R/trace-ff-voltage-and-power-x0.60_z0.20/$T \
  $R/trace-ff-voltage-and-power-x0.60_z0.00/$T $R/trace-ff-voltage-and-power-x0.70_z0.10/$T \
  --label "(0.6, 0.2)" --label "(0.6, 0)" --label "(0.7, 0.1)" --panels power --out $D/trace-targets-power.png

$P report --title "jumpctl results" --out $D/README.md --notes $D/notes.md \
  --command "sh docs/results/regenerate.sh  # all the evaluations, figures and this page" \
  --eval "feed-forward high@ideal=$R/eval-ff-ideal-high" "feed-forward low@ideal=$R/eval-ff-ideal-low" \
    "feed-forward high@blocks-5cm=$R/eval-ff-blocks-5cm-high" "feed-forward low@blocks-5cm=$R/eval-ff-blocks-5cm-low" \
    "feed-forward high@blocks-10cm=$R/eval-ff-blocks-10cm-high" "feed-forward low@blocks-10cm=$R/eval-ff-blocks-10cm-low" \
    "SAC 1 h, seed 0@blocks-10cm=$R/eval-b10-1h-seed0" \
    "SAC 1 h, seed 1@blocks-10cm=$R/eval-b10-1h-seed1" \
    "SAC 1 h, seed 2@blocks-10cm=$R/eval-b10-1h-seed2" \
    "Case 1 (saturate, short)@(0.6, 0.2), front block, limited plant=$A-saturate-x0.60_z0.20" \
    "Case 1 (saturate, short)@(0.6, 0), front block, limited plant=$A-saturate-x0.60_z0.00" \
    "Case 1 (saturate, short)@(0.7, 0.1), front block, limited plant=$A-saturate-x0.70_z0.10" \
    "Case 2 (voltage, short)@(0.6, 0.2), front block, limited plant=$A-voltage-x0.60_z0.20" \
    "Case 2 (voltage, short)@(0.6, 0), front block, limited plant=$A-voltage-x0.60_z0.00" \
    "Case 2 (voltage, short)@(0.7, 0.1), front block, limited plant=$A-voltage-x0.70_z0.10" \
    "Case 3 (voltage-and-power, short)@(0.6, 0.2), front block, limited plant=$A-voltage-and-power-x0.60_z0.20" \
    "Case 3 (voltage-and-power, short)@(0.6, 0), front block, limited plant=$A-voltage-and-power-x0.60_z0.00" \
    "Case 3 (voltage-and-power, short)@(0.7, 0.1), front block, limited plant=$A-voltage-and-power-x0.70_z0.10" \
    "feed-forward, controller saturate@(0.6, 0.2), front block, limited plant=$R/trace-ff-saturate-x0.60_z0.20" \
    "feed-forward, controller voltage@(0.6, 0.2), front block, limited plant=$R/trace-ff-voltage-x0.60_z0.20" \
    "feed-forward, controller voltage-and-power@(0.6, 0.2), front block, limited plant=$R/trace-ff-voltage-and-power-x0.60_z0.20" \
  --train $B-seed0 $B-seed1 $B-seed2 $R/short-ablation-saturate-seed0 \
    $R/short-ablation-voltage-seed0 $R/short-ablation-voltage-and-power-seed0 \
  --figure "$D/training-b10-1h.png=SAC under 0-10 cm blocks (one hour, 3 seeds): rolling mean of 100 training episodes, baseline dotted" \
    "$D/training-b10-1h-eval.png=The same runs: deterministic evaluations (10 episodes each)" \
    "$D/ablation-x0.60_z0.20.png=Ablation (short policies), jump (0.6, 0.2), 6 cm front block, plant with both limits: RR thigh and calf, total power" \
    "$D/trace-limit-modes-motors.png=RR thigh and calf, jump (0.6, 0.2): feed-forward controller limit modes, 6 cm front block, limited plant" \
    "$D/trace-limit-modes-power.png=Total power, jump (0.6, 0.2): feed-forward controller limit modes, 6 cm front block, limited plant" \
    "$D/trace-targets-power.png=Total power for the three targets, both limits, 6 cm front block"
