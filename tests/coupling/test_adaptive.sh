#!/usr/bin/env bash
# Adaptive coupling windows (coupling.window; docs/model.md, "The coupling
# window") through launch/run.sh on tests/coupling/adaptive_wave.yaml (steady
# open water, a flood wave from 20 to 21 s, floes fed from 21 s):
#   1. the run completes, its log complete; the windows follow the
#      controller's law from the logged estimates, and the estimates of the
#      windows on output rows recomputed from the stored states
#      (check_adaptive.py law); the quiet river gets windows of max, the
#      rising wave windows of min (check_adaptive.py wave);
#   2. a rerun gives every dataset of results.h5 byte for byte;
#   3. a restart from the checkpoint of 8 s (window 80, in the middle of
#      windows of 2 s) gives from 8 s the rows of the run that never stopped,
#      /coupling included, and the same checkpoint of 16 s (check_restart.py);
#   4. the flow replayed on the logged ice follows the recorded windows and
#      reproduces the flow bit for bit.
B=$1
source "$(dirname "$0")/runsh_env.sh"
S=$HERE/adaptive_wave.yaml
PY=/usr/bin/python3
nice -n 5 "$ROOT/launch/run.sh" "$S" --out "$T/a" > "$T/a.out" 2>&1 || { tail -n 20 "$T/a.out"; fail "run failed"; }
grep -q "log COMPLETE" "$T/a.out" || { cat "$T/a.out"; fail "log incomplete"; }
$PY "$HERE/check_adaptive.py" law "$T/a/results.h5" "$S" || fail "controller law"
$PY "$HERE/check_adaptive.py" wave "$T/a/results.h5" "$S" 20 21 || fail "quiet and wave windows"
nice -n 5 "$ROOT/launch/run.sh" "$S" --out "$T/b" > "$T/b.out" 2>&1 || { tail -n 20 "$T/b.out"; fail "rerun failed"; }
$PY "$HERE/check_adaptive.py" same "$T/a/results.h5" "$T/b/results.h5" || fail "rerun differs"
[ -s "$T/a/checkpoints/step_000080/flow.h5" ] || fail "no checkpoint of window 80"
nice -n 5 "$ROOT/launch/run.sh" "$S" --out "$T/c" --restart "$T/a/checkpoints/step_000080" > "$T/c.out" 2>&1 ||
    { tail -n 20 "$T/c.out"; fail "restarted run failed"; }
grep -q "log COMPLETE" "$T/c/export.txt" || { cat "$T/c/export.txt"; fail "restarted log incomplete"; }
$PY "$HERE/check_restart.py" "$T/a" "$T/c" 8.0 "$T/a/checkpoints/step_000160" \
    "$T/c/checkpoints/step_000160" || fail "restart differs"
"$B/flow_service/icejam-flow" --scene "$S" --replay-ice "$T/a/run.lcm" --key "$T/a/run.key" \
    --out "$T/replay.h5" 2> "$T/replay.log" || { cat "$T/replay.log"; fail "replay failed"; }
$PY "$HERE/check_run.py" replay "$T/a/results.h5" "$T/replay.h5" || fail "replay differs"
rm -rf "$T"
echo PASS
