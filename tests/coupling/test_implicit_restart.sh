#!/usr/bin/env bash
# coupling.scheme implicit: checkpoint and restart (docs/protocol.md,
# "Implicit windows"), through launch/run.sh: tests/coupling/jam_short.yaml
# with the fv model, 8 s, checkpoints every 2 s, reuse 2 (the quasi-Newton
# columns of earlier windows are in the flow's checkpoint); restarted from
# window 40 (t = 4 s), every exported series from t = 4 s (/coupling
# included) and the checkpoint of window 60 equal byte for byte to the run
# that never stopped (check_restart.py).
B=$1
HERE=$(cd "$(dirname "$0")" && pwd)
source "$HERE/netns.sh"
T=$(mktemp -d)
S=$T/imp.yaml
sed -e "s/model: preissmann/model: fv/" \
    -e "s/^coupling: {scheme: gauss-seidel,/coupling: {scheme: implicit, implicit: {tolerance: 1e-3, max_iterations: 30},/" \
    "$HERE/jam_short.yaml" > "$S"
R=$T/restart.yaml
sed -e "s/duration: 12/duration: 8/" -e "s/max_iterations: 30}/max_iterations: 30, reuse: 2}/" "$S" > "$R"
echo "checkpoint: {interval: 2.0}" >> "$R"
grep -q "reuse: 2" "$R" || fail "the restart scene does not reuse columns"
export ICEJAM_BUILD_DIR=$B IJ_RUN_NO_BUILD=1
ROOT=$HERE/../..
"$ROOT/launch/run.sh" "$R" --out "$T/ra" > "$T/ra.out" 2>&1 || { tail -20 "$T/ra.out"; fail "full run failed"; }
"$ROOT/launch/run.sh" "$R" --out "$T/rb" --restart "$T/ra/checkpoints/step_000040" > "$T/rb.out" 2>&1 ||
    { tail -20 "$T/rb.out"; fail "restarted run failed"; }
/usr/bin/python3 "$HERE/check_restart.py" "$T/ra" "$T/rb" 4.0 "$T/ra/checkpoints/step_000060" \
    "$T/rb/checkpoints/step_000060" || fail "implicit restart differs"

rm -rf "$T"
echo PASS
