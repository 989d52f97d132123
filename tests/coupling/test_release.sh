#!/usr/bin/env bash
# The preparation and release chain through launch/run.sh, reduced
# (tests/coupling/release_short.yaml: 120 floes placed at rest behind a
# barrier, released on the equilibrium criterion):
#   1. the run completes, its log is complete;
#   2. results.h5 and summary.json record the release as "equilibrium" and
#      the DEM's log says when and why;
#   3. check_run.py release recomputes the criterion from the flow and force
#      output at the removal time (and one window earlier, when it must not
#      hold) and sees the accumulation run downstream after it;
#   4. the run's checkpoint at the release (checkpoint.at_release) restarts
#      the release (launch/run.sh --restart): from the release on every
#      exported series has the same bytes as the run that never stopped
#      (check_restart.py: no tolerance, the same computation), so the whole
#      chain of the paper's case (preparation, release on the criterion,
#      checkpoint, release runs restarted from it) holds reduced.
B=$1
source "$(dirname "$0")/runsh_env.sh"
S=$HERE/release_short.yaml
nice -n 5 "$ROOT/launch/run.sh" "$S" --out "$T/r" > "$T/r.out" 2>&1 ||
    { tail -n 20 "$T/r.out"; cat "$T/r/dem.log"; fail "run.sh failed"; }
grep -q "log COMPLETE" "$T/r.out" || { cat "$T/r.out"; fail "log incomplete"; }
t=$(/usr/bin/python3 -c "import h5py,sys; print('%g' % h5py.File(sys.argv[1],'r').attrs['barrier_removed_at'])" "$T/r/results.h5")
grep -q "barrier at chainage 60 m removed at t = $t s (equilibrium at t = $t s: the flow through the toe" \
    "$T/r/dem.log" || { cat "$T/r/dem.log"; fail "the DEM's log does not say when ($t s) and why"; }
/usr/bin/python3 - "$T/r/summary.json" "$t" <<'PY' || fail "summary.json lacks the release"
import json, sys
s = json.load(open(sys.argv[1]))
assert s["barrier_release"] == "equilibrium", s.get("barrier_release")
assert abs(s["barrier_removed_at_s"] - float(sys.argv[2])) < 1e-4, s.get("barrier_removed_at_s")
print("summary.json: released at", s["barrier_removed_at_s"], "s,", s["barrier_release"])
PY
# barrier chainage, flow and force tolerances, settle time: as in the scene
/usr/bin/python3 "$HERE/check_run.py" release "$T/r/results.h5" 60 0.02 0.02 4 || fail "release checks"
# 4. the release restarted from its checkpoint
ck=$(ls -d "$T"/r/checkpoints/step_* 2>/dev/null)
[ "$(echo "$ck" | wc -w)" = 1 ] || fail "expected one checkpoint (at the release) in $T/r/checkpoints, found: $ck"
nice -n 5 "$ROOT/launch/run.sh" "$S" --out "$T/rr" --restart "$ck" > "$T/rr.out" 2>&1 ||
    { tail -n 20 "$T/rr.out"; fail "the restart from the release checkpoint failed"; }
# the checkpoint's time: the end of the window of the release, window K of step_K
k=$(basename "$ck"); k=$((10#${k#step_}))
t0=$(/usr/bin/python3 -c "import sys; print(int(sys.argv[1]) * 0.1)" "$k") # dt_couple 0.1 s
/usr/bin/python3 "$HERE/check_restart.py" "$T/r" "$T/rr" "$t0" || fail "the restarted release differs"
rm -rf "$T"
echo PASS
