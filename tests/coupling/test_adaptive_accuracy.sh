#!/usr/bin/env bash
# Adaptive coupling windows at their tolerance against a fixed small-window
# reference (tests/coupling/adaptive_jam.yaml, the short jam run 20 s, and the
# same scene with fixed windows of time.dt_couple), through launch/run.sh:
# the gauge stages within tol h_ref and the total pier force of the jam
# pressed on the piers (from 10 s) within 2 tol of the reference, with fewer
# windows (check_adaptive.py accuracy, which states why these bounds hold);
# both runs' windows follow the controller's law (check_adaptive.py law).
B=$1
source "$(dirname "$0")/runsh_env.sh"
S=$HERE/adaptive_jam.yaml
PY=/usr/bin/python3
sed 's/^  window: {adaptive: true.*/  window: {adaptive: false}/' "$S" > "$T/ref.yaml"
grep -q "window: {adaptive: false}" "$T/ref.yaml" || fail "the reference scene keeps adaptive windows"
nice -n 5 "$ROOT/launch/run.sh" "$S" --out "$T/a" > "$T/a.out" 2>&1 || { tail -n 20 "$T/a.out"; fail "adaptive run failed"; }
nice -n 5 "$ROOT/launch/run.sh" "$T/ref.yaml" --out "$T/r" > "$T/r.out" 2>&1 || { tail -n 20 "$T/r.out"; fail "reference run failed"; }
for x in a r; do grep -q "log COMPLETE" "$T/$x.out" || { cat "$T/$x.out"; fail "$x: log incomplete"; }; done
# (no window of these runs spans two output rows: the estimates are
# recomputed in test_adaptive.sh and test_outputs.sh)
$PY "$HERE/check_adaptive.py" law "$T/a/results.h5" "$S" 0 || fail "controller law (adaptive)"
$PY "$HERE/check_adaptive.py" law "$T/r/results.h5" "$T/ref.yaml" 0 || fail "controller law (fixed)"
$PY "$HERE/check_adaptive.py" accuracy "$T/a/results.h5" "$T/r/results.h5" "$S" 10 || fail "accuracy"
rm -rf "$T"
echo PASS
