#!/usr/bin/env bash
# The preparation and release chain through launch/run.sh, reduced
# (tests/coupling/release_short.yaml: 120 floes placed at rest behind a
# barrier, released on the equilibrium criterion):
#   1. the run completes, its log is complete;
#   2. results.h5 and summary.json record the release as "equilibrium" and
#      the DEM's log says when and why;
#   3. check_run.py release recomputes the criterion from the flow and force
#      output at the removal time (and one window earlier, when it must not
#      hold) and sees the accumulation run downstream after it.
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
rm -rf "$T"
echo PASS
