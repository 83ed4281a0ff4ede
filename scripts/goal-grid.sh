#!/bin/sh
# Goals between the library's: a 5 x 5 grid (x 0.55-0.75 m, z 0.05-0.25 m) planned on demand
# with `jumpctl jump`, each tracked once with the feed-forward controller and once with a
# trained policy (which reads the goal from its observation), and written as a Markdown table:
#   JUMPCTL=target/release/jumpctl sh scripts/goal-grid.sh [POLICY] [GAINS] [NOISE] > docs/results/goal-grid.md
# Defaults: assets/policies/blocks-10cm-low.sacp, low gains, ideal conditions, seed 0. Runs go
# to runs/goal-grid/ (not committed). A goal the optimizer does not converge on is marked so.
set -eu
J=${JUMPCTL:-target/release/jumpctl}
POLICY=${1:-assets/policies/blocks-10cm-low.sacp}
GAINS=${2:-low}
NOISE=${3:-ideal}
R=runs/goal-grid
mkdir -p $R
field() { python3 -c "import json,sys; r=json.load(open(sys.argv[1])); print(r[sys.argv[2]])" "$1" "$2"; }
cell() {
  if [ -f "$1/report.json" ]; then
    printf '%.1f (%s)' "$(field "$1/report.json" reward)" \
      "$( [ "$(field "$1/report.json" landed)" = True ] && echo landed || echo missed )"
  else
    printf 'not converged'
  fi
}
echo "Goals between the library's, planned on demand (\`jumpctl jump\`), $NOISE, $GAINS gains,"
echo "seed 0: reward (landed within 5 cm and 10 degrees after the hold, or missed), feed-forward"
echo "against \`$POLICY\`. Regenerate: \`sh scripts/goal-grid.sh $POLICY $GAINS $NOISE\`."
echo
echo "| x (m) | z (m) | feed-forward | policy |"
echo "|---|---|---|---|"
ff_sum=0; pol_sum=0; n=0; ff_land=0; pol_land=0
for x in 0.55 0.60 0.65 0.70 0.75; do
  for z in 0.05 0.10 0.15 0.20 0.25; do
    ff=$R/ff-$x-$z; pol=$R/pol-$x-$z
    rm -rf "$ff" "$pol"
    $J jump --x $x --z $z --gains $GAINS --noise $NOISE --no-picture --out "$ff" > "$ff.log" 2>&1 || true
    $J jump --x $x --z $z --gains $GAINS --noise $NOISE --no-picture --policy "$POLICY" --out "$pol" > "$pol.log" 2>&1 || true
    echo "| $x | $z | $(cell "$ff") | $(cell "$pol") |"
    if [ -f "$ff/report.json" ] && [ -f "$pol/report.json" ]; then
      n=$((n + 1))
      ff_sum=$(python3 -c "print($ff_sum + $(field "$ff/report.json" reward))")
      pol_sum=$(python3 -c "print($pol_sum + $(field "$pol/report.json" reward))")
      [ "$(field "$ff/report.json" landed)" = True ] && ff_land=$((ff_land + 1))
      [ "$(field "$pol/report.json" landed)" = True ] && pol_land=$((pol_land + 1))
    fi
  done
done
echo
if [ $n -gt 0 ]; then
  python3 -c "print(f'Over the {$n} planned goals: feed-forward mean {$ff_sum/$n:.2f}, {$ff_land} landed; policy mean {$pol_sum/$n:.2f}, {$pol_land} landed.')"
fi
