#!/bin/sh
# Regenerates docs/results/ (README.md and the figures) from the repository root:
#   JUMPCTL=target/release/jumpctl sh docs/results/regenerate.sh
# JUMPCTL must be built with the simulator (`cargo build --release -p cli --features mujoco`)
# and find libmujoco (LD_LIBRARY_PATH=.deps/mujoco after scripts/setup.sh). The evaluations go to
# runs/results/ (not committed); about a minute in all on 2 cores.
#
# The learned policy is a snapshot of one training run (runs/results-flat06-b10-seed0: SAC on
# the single jump x = 0.6 m, z = 0 under 0-10 cm blocks, high gains, config
# runs/results-flat06-b10-seed0/config.toml) — not the paper's study, which needs the configs/
# runs (3 seeds per setting, see configs/*.toml). runs/ is not committed: on a fresh checkout
# that run and its trajectory library (runs/lib-flat06) are missing, and the lines that use them
# fail; the rest regenerates from the committed library (assets/trajectories).
set -eu
J=${JUMPCTL:-target/release/jumpctl}
# plot and report need no simulator; any build of jumpctl with them will do.
P=${JUMPCTL_PLOT:-$J}
R=runs/results
D=docs/results
E="--episodes 100 --threads 1"
LIB=runs/lib-flat06
# The jump library as committed at this revision (the runs here were trained on it), extracted
# into runs/results/library so that a library being rewritten in the working tree is not used.
REV=${LIBRARY_REV:-ace105d}
L=$R/library
mkdir -p $L
for f in $(git ls-tree --name-only $REV assets/trajectories/ | grep '\.json$'); do
  git show $REV:$f > $L/$(basename $f)
done
RUN=runs/results-flat06-b10-seed0
# SKIP_EVAL=1 redraws the figures and the page from existing runs and evaluations;
# SKIP_TRAIN=1 keeps existing short training runs (about 20 minutes for all six).
if [ -z "${SKIP_EVAL:-}" ]; then

if [ -z "${SKIP_TRAIN:-}" ]; then
  for g in high low; do
    for k in 0 1 2; do
      $J train --config configs/short-blocks-10cm-$g.toml --seed $k \
        --out $R/short-blocks-10cm-$g-seed$k
    done
  done
  for m in saturate voltage voltage-and-power; do
    $J train --config configs/short-ablation-$m.toml --out $R/short-ablation-$m-seed0
  done
fi
# The ablation's policies on the plant that obeys both limits, flat ground (jumpctl eval has no
# fixed 6 cm front block), on the paper's three targets; one (deterministic) episode each.
for m in saturate voltage voltage-and-power; do
  for ref in x0.60_z0.20 x0.60_z0.00 x0.70_z0.10; do
    $J eval --trajectories $L --policy $R/short-ablation-$m-seed0/policy.sacp --limits $m \
      --plant-limits voltage-and-power --reference jump_$ref --noise ideal --episodes 1 \
      --traces 1 --out $R/trace-ablation-$m-$ref
  done
done
for g in high low; do
  for k in 0 1 2; do
    $J eval --trajectories $L --policy $R/short-blocks-10cm-$g-seed$k/policy.sacp --noise blocks-10cm --gains $g $E \
      --out $R/eval-short-blocks-10cm-$g-seed$k
  done
done

# Feed-forward baseline, every setting of Figs. 4-5, on the 13-jump library.
for noise in ideal blocks-5cm blocks-10cm; do
  for g in high low; do
    $J eval --trajectories $L --noise $noise --gains $g $E --out $R/eval-ff-$noise-$g
  done
done

# The learned snapshot and the baseline on its own library and noise.
$J eval --policy $RUN/policy.sacp --trajectories $LIB --noise blocks-10cm --gains high $E \
  --out $R/eval-learned-flat06-blocks-10cm-high
$J eval --trajectories $LIB --noise blocks-10cm --gains high $E \
  --out $R/eval-ff-flat06-blocks-10cm-high

# Limit modes (feed-forward, jump (0.6, 0.2), flat ground) on the plant that obeys both limits,
# with the first episode's trace; and the three targets with both limits.
for mode in saturate voltage voltage-and-power; do
  $J eval --trajectories $L --limits $mode --plant-limits voltage-and-power --reference jump_x0.60_z0.20 \
    --noise ideal --episodes 1 --traces 1 --out $R/trace-ff-$mode-x0.60_z0.20
done
for ref in x0.60_z0.00 x0.70_z0.10; do
  $J eval --trajectories $L --limits voltage-and-power --plant-limits voltage-and-power --reference jump_$ref \
    --noise ideal --episodes 1 --traces 1 --out $R/trace-ff-voltage-and-power-$ref
done

fi

# Figures (each writes <figure>.cmd with its own command line).
S=$R/short-blocks-10cm
$P plot training --group "high=$S-high-seed0,$S-high-seed1,$S-high-seed2" \
  --group "low=$S-low-seed0,$S-low-seed1,$S-low-seed2" \
  --baseline "high=$R/eval-ff-blocks-10cm-high" --baseline "low=$R/eval-ff-blocks-10cm-low" \
  --title "Short SAC runs under 0-10 cm blocks (15k steps, 3 seeds, band min-max)" \
  --out $D/training-short-blocks-10cm.png
$P plot training --run $RUN --label "learned" \
  --baseline "feed-forward=$R/eval-ff-flat06-blocks-10cm-high" \
  --title "SAC on jump (0.6, 0) under 0-10 cm blocks, high gains" --out $D/training-flat06-b10.png
$P plot training --run $RUN --label "learned" --metric eval \
  --baseline "feed-forward=$R/eval-ff-flat06-blocks-10cm-high" \
  --title "Deterministic evaluations while training" --out $D/training-flat06-b10-eval.png
T=traces/episode_0.csv
A=$R/trace-ablation
$P plot trace --trace $A-saturate-x0.60_z0.20/$T $A-voltage-x0.60_z0.20/$T \
  $A-voltage-and-power-x0.60_z0.20/$T \
  --label "Case 1: trained with saturate" --label "Case 2: trained with voltage" \
  --label "Case 3: trained with voltage-and-power" --panels all \
  --title "Short ablation policies, jump (0.6, 0.2), plant with both limits" \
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
    "feed-forward high@blocks-10cm, jump (0.6, 0) only=$R/eval-ff-flat06-blocks-10cm-high" \
    "learned snapshot high@blocks-10cm, jump (0.6, 0) only=$R/eval-learned-flat06-blocks-10cm-high" \
    "short SAC high, seed 0@blocks-10cm=$R/eval-short-blocks-10cm-high-seed0" \
    "short SAC high, seed 1@blocks-10cm=$R/eval-short-blocks-10cm-high-seed1" \
    "short SAC high, seed 2@blocks-10cm=$R/eval-short-blocks-10cm-high-seed2" \
    "short SAC low, seed 0@blocks-10cm=$R/eval-short-blocks-10cm-low-seed0" \
    "short SAC low, seed 1@blocks-10cm=$R/eval-short-blocks-10cm-low-seed1" \
    "short SAC low, seed 2@blocks-10cm=$R/eval-short-blocks-10cm-low-seed2" \
    "Case 1 (saturate, short)@(0.6, 0.2), limited plant=$A-saturate-x0.60_z0.20" \
    "Case 1 (saturate, short)@(0.6, 0), limited plant=$A-saturate-x0.60_z0.00" \
    "Case 1 (saturate, short)@(0.7, 0.1), limited plant=$A-saturate-x0.70_z0.10" \
    "Case 2 (voltage, short)@(0.6, 0.2), limited plant=$A-voltage-x0.60_z0.20" \
    "Case 2 (voltage, short)@(0.6, 0), limited plant=$A-voltage-x0.60_z0.00" \
    "Case 2 (voltage, short)@(0.7, 0.1), limited plant=$A-voltage-x0.70_z0.10" \
    "Case 3 (voltage-and-power, short)@(0.6, 0.2), limited plant=$A-voltage-and-power-x0.60_z0.20" \
    "Case 3 (voltage-and-power, short)@(0.6, 0), limited plant=$A-voltage-and-power-x0.60_z0.00" \
    "Case 3 (voltage-and-power, short)@(0.7, 0.1), limited plant=$A-voltage-and-power-x0.70_z0.10" \
  --train $RUN $S-high-seed0 $S-high-seed1 $S-high-seed2 $S-low-seed0 $S-low-seed1 $S-low-seed2 \
  --figure "$D/training-short-blocks-10cm.png=Short SAC runs under 0-10 cm blocks, high and low gains, baselines dotted" \
    "$D/ablation-x0.60_z0.20.png=Ablation (short policies), jump (0.6, 0.2), plant with both limits: RR thigh and calf, total power" \
    "$D/training-flat06-b10.png=Training curve: rolling mean of 100 training episodes" \
    "$D/training-flat06-b10-eval.png=Training curve: deterministic evaluations (10 episodes each)" \
    "$D/trace-limit-modes-motors.png=RR thigh and calf, jump (0.6, 0.2): controller limit modes on the limited plant" \
    "$D/trace-limit-modes-power.png=Total power, jump (0.6, 0.2): controller limit modes on the limited plant" \
    "$D/trace-targets-power.png=Total power for the three targets, both limits"
