#!/bin/sh
# Regenerates docs/results/ (README.md and the figures) from the repository root:
#   JUMPCTL=target/release/jumpctl sh docs/results/regenerate.sh
# JUMPCTL must be built with the simulator (`cargo build --release -p cli --features mujoco`)
# and find libmujoco (LD_LIBRARY_PATH=.deps/mujoco after scripts/setup.sh). Everything it makes
# goes to runs/results/ (not committed). On 2 cores the evaluations take about 15 minutes.
#
# The policies are the one-decision-per-episode ("bandit") runs of configs/*-bandit-capped.toml
# (the capped exploration spread, fixed small temperature and mean penalty), three
# seeds per setting of Figs. 4-5 and one per ablation mode. They are trained only with TRAIN=1
# (two at a time; each stops at the step count of the runs on the page, so the result is the
# same run: same seed, same result): 6000 episodes each (about 5-7 minutes per run with two
# runs sharing the 2 cores), and 12000 for blocks-10cm with high gains (about 12-15 minutes).
# Otherwise the run folders must already be in runs/results/.
# SKIP_EVAL=1 redraws the figures and the page from existing runs and evaluations.
set -eu
J=${JUMPCTL:-target/release/jumpctl}
# plot and report need no simulator; any build of jumpctl with them will do.
P=${JUMPCTL_PLOT:-$J}
R=runs/results
D=docs/results
E="--episodes 100 --threads 2"
# The jump library the runs were trained on (committed at 460d5c6 and unchanged since), extracted
# into runs/results/library so that a library being rewritten in the working tree is not used.
REV=${LIBRARY_REV:-460d5c6}
L=$R/library
mkdir -p $L
for f in $(git ls-tree --name-only $REV assets/trajectories/ | grep '\.json$'); do
  git show $REV:$f > $L/$(basename $f)
done
SETTINGS="ideal-high ideal-low blocks-5cm-high blocks-5cm-low blocks-10cm-high blocks-10cm-low"
# the learner's configs and run folders: configs/<setting>-$C.toml, $R/<setting>-$C-seed<k>
C=bandit-capped

if [ -z "${SKIP_EVAL:-}" ]; then

if [ -n "${TRAIN:-}" ]; then
  # a config per run: the setting's config with the extracted library
  jobs=""
  for s in $SETTINGS ablation-saturate ablation-voltage ablation-voltage-and-power; do
    case $s in ablation-*) seeds=0;; *) seeds="0 1 2";; esac
    for k in $seeds; do
      printf 'base = "%s/configs/%s-%s.toml"\n[jump]\ntrajectories = "%s"\n' \
        "$(pwd)" $s $C "$(pwd)/$L" > $R/$s-$C-seed$k.toml
      jobs="$jobs $s:$k"
    done
  done
  # the longest runs first, so that the two workers finish together
  for job in $jobs; do case $job in blocks-10cm-high:*) echo $job;; esac; done > $R/jobs
  for job in $jobs; do case $job in blocks-10cm-high:*) ;; *) echo $job;; esac; done >> $R/jobs
  # a run folder with a checkpoint is resumed (a finished run then only re-evaluates)
  xargs -P 2 -L 1 sh -c '
    s=${0%%:*}; k=${0##*:}; run='"$R"'/$s-'$C'-seed$k
    n=6000; [ $s = blocks-10cm-high ] && n=12000
    resume=""; [ -f $run/checkpoint.sac ] && resume=--resume
    '"$J"' train --config $run.toml --seed $k --out $run --total-steps $n $resume >> $run.log 2>&1' \
    < $R/jobs
fi

# Feed-forward baseline, every setting of Figs. 4-5, on the 13-jump library.
for noise in ideal blocks-5cm blocks-10cm; do
  for g in high low; do
    $J eval --trajectories $L --noise $noise --gains $g $E --out $R/eval-ff-$noise-$g
  done
done
# Every policy, 100 episodes on its own environment (--run: offset bound, decision rate, noise
# and gains of the run's config); the same 100 episode seeds as the baseline.
for s in $SETTINGS; do
  for k in 0 1 2; do
    $J eval --run $R/$s-$C-seed$k --trajectories $L $E --out $R/eval-$s-$C-seed$k
  done
done

# The ablation (paper Cases 1-3): policies trained with the controller in each limit mode,
# evaluated on the plant that obeys both limits with a 6 cm block under the front feet, on the
# paper's three targets; one (deterministic) episode each, with its trace.
for m in saturate voltage voltage-and-power; do
  for ref in x0.60_z0.20 x0.60_z0.00 x0.70_z0.10; do
    $J eval --trajectories $L --run $R/ablation-$m-$C-seed0 --limits $m \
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

# Figures (each writes <figure>.cmd with its own command line): per noise setting, both gains,
# the deterministic evaluations during training and the rolling mean of the training episodes.
for noise in ideal blocks-5cm blocks-10cm; do
  h=$R/$noise-high-$C; l=$R/$noise-low-$C
  for metric in eval rolling; do
    $P plot training --group "high gains=$h-seed0,$h-seed1,$h-seed2" \
      --group "low gains=$l-seed0,$l-seed1,$l-seed2" --metric $metric \
      --baseline "high gains=$R/eval-ff-$noise-high" --baseline "low gains=$R/eval-ff-$noise-low" \
      --title "SAC, one decision per episode, $noise: 3 seeds (min-max band), baseline dotted" \
      --out $D/training-$noise-$metric.png
  done
done
T=traces/episode_0.csv
A=$R/trace-ablation
$P plot trace --trace $A-saturate-x0.60_z0.20/$T $A-voltage-x0.60_z0.20/$T \
  $A-voltage-and-power-x0.60_z0.20/$T \
  --label "Case 1: trained with saturate" --label "Case 2: trained with voltage" \
  --label "Case 3: trained with voltage-and-power" --panels all \
  --title "Ablation policies, jump (0.6, 0.2), 6 cm front block, plant with both limits" \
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

# The page: every evaluation, every run, every figure (the argument list is built in "$@").
set -- --eval
for s in $SETTINGS; do
  noise=${s%-*}; g=${s##*-}
  set -- "$@" "feed-forward $g@$noise=$R/eval-ff-$noise-$g"
  for k in 0 1 2; do set -- "$@" "SAC $g, seed $k@$noise=$R/eval-$s-$C-seed$k"; done
done
for m in saturate voltage voltage-and-power; do
  case $m in saturate) c=1;; voltage) c=2;; *) c=3;; esac
  set -- "$@" "Case $c ($m)@(0.6, 0.2), front block, limited plant=$A-$m-x0.60_z0.20" \
    "Case $c ($m)@(0.6, 0), front block, limited plant=$A-$m-x0.60_z0.00" \
    "Case $c ($m)@(0.7, 0.1), front block, limited plant=$A-$m-x0.70_z0.10"
done
for mode in saturate voltage voltage-and-power; do
  set -- "$@" "feed-forward, controller $mode@(0.6, 0.2), front block, limited plant=$R/trace-ff-$mode-x0.60_z0.20"
done
set -- "$@" --train
for s in $SETTINGS; do for k in 0 1 2; do set -- "$@" $R/$s-$C-seed$k; done; done
for m in saturate voltage voltage-and-power; do set -- "$@" $R/ablation-$m-$C-seed0; done
set -- "$@" --figure
for noise in ideal blocks-5cm blocks-10cm; do
  set -- "$@" \
    "$D/training-$noise-eval.png=SAC under $noise (3 seeds per gain setting): deterministic evaluations (20 episodes each) while training, feed-forward dotted" \
    "$D/training-$noise-rolling.png=The same runs: rolling mean of 100 training episodes (with the exploration noise)"
done
set -- "$@" \
  "$D/ablation-x0.60_z0.20.png=Ablation, jump (0.6, 0.2), 6 cm front block, plant with both limits: RR thigh and calf, total power" \
  "$D/trace-limit-modes-motors.png=RR thigh and calf, jump (0.6, 0.2): feed-forward controller limit modes, 6 cm front block, limited plant" \
  "$D/trace-limit-modes-power.png=Total power, jump (0.6, 0.2): feed-forward controller limit modes, 6 cm front block, limited plant" \
  "$D/trace-targets-power.png=Total power for the three targets, both limits, 6 cm front block"
$P report --title "jumpctl results" --out $D/README.md --notes $D/notes.md \
  --command "sh docs/results/regenerate.sh  # all the evaluations, figures and this page" "$@"
