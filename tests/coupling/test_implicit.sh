#!/usr/bin/env bash
# coupling.scheme implicit (docs/model.md "Implicit coupling", docs/protocol.md
# "Implicit windows") with the real services over udpm, on
# tests/coupling/jam_short.yaml with the fv model, its first 7 s (200 floes
# reach the 5 piers at 5 s; 70 windows of 0.1 s):
#   1. the run completes, its log is complete; /coupling/iterations and
#      /coupling/residual hold every window, each accepted at or below the
#      tolerance after at least one evaluation; the water books and the
#      impulse water <-> ice close every window (check_run.py balance: the
#      flow advanced window k with the accepted I(k), as in gauss-seidel)
#   2. a second run (another run id) with 15 % of the protocol messages
#      dropped (iterates included: they are re-sent on request) gives the
#      same bits (check_run.py same: flow, ice, forces, energies, floes) and
#      the same iterations and residuals
#   3. the flow replayed open loop on the log's ice (icejam-flow --replay-ice)
#      reproduces the accepted flow states bit for bit
#   4. a window that cannot converge (tolerance 1e-12, max_iterations 2):
#      both services exit non-zero, the flow naming the window, its time, the
#      residual, the quantity and section where it is largest and what would
#      help
B=$1
HERE=$(cd "$(dirname "$0")" && pwd)
source "$HERE/netns.sh"
T=$(mktemp -d)
S=$T/imp.yaml
TOL=1e-3
sed -e "s/model: preissmann/model: fv/" -e "s/duration: 12/duration: 7/" \
    -e "s/^coupling: {scheme: gauss-seidel,/coupling: {scheme: implicit, implicit: {tolerance: $TOL, max_iterations: 30},/" \
    "$HERE/jam_short.yaml" > "$S"
grep -q "scheme: implicit" "$S" || fail "the scene does not select the implicit scheme"
CHECK="/usr/bin/python3 $HERE/check_run.py"

# 1.
run a "$S" 301
grep -q "implicit" "$T/a.flow.log" || { cat "$T/a.flow.log"; fail "the flow did not iterate"; }
grep "flow: implicit:" "$T/a.flow.log"
/usr/bin/python3 - "$T/a.h5" "$TOL" <<'EOF' || fail "iterations and residuals"
import sys, h5py, numpy as np
f = h5py.File(sys.argv[1], "r")
tol = float(sys.argv[2])
n, r, t = f["coupling/iterations"][()], f["coupling/residual"][()], f["coupling/time"][()]
want = int(f.attrs["nsteps"])
bad = []
if len(n) != want: bad.append(f"{len(n)} windows of {want}")
if not (n >= 1).all(): bad.append(f"a window without its iterations: {np.flatnonzero(n < 1)}")
if not (r <= tol).all(): bad.append(f"a residual above {tol}: {r.max()}")
if not np.allclose(t, 0.1 * np.arange(1, want + 1), rtol=0, atol=1e-9): bad.append("times")
print(f"implicit: {n.sum()} evaluations in {len(n)} windows ({n.mean():.2f} per window, "
      f"at most {n.max()}), largest accepted residual {r.max():.3g} (tolerance {tol})")
for b in bad: print("FAIL:", b)
sys.exit(1 if bad else 0)
EOF
$CHECK balance "$T/a.h5" gauss-seidel || fail "implicit: balances"

# 2.
run c "$S" 303 IJ_COUPLE_DROP=0.15 IJ_COUPLE_DROP_SEED=7
$CHECK same "$T/a.h5" "$T/c.h5" || fail "a run with loss differs"
/usr/bin/python3 - "$T/a.h5" "$T/c.h5" <<'EOF' || fail "iterations differ between the runs"
import sys, h5py, numpy as np
a, c = (h5py.File(p, "r") for p in sys.argv[1:])
for n in ("coupling/iterations", "coupling/residual"):
    assert np.array_equal(a[n][()], c[n][()]), n
print("iterations and residuals identical in the two runs")
EOF

# 3.
"$B/flow_service/icejam-flow" --scene "$S" --replay-ice "$T/a.lcm" --out "$T/replay.h5" 2> "$T/replay.log" ||
    { cat "$T/replay.log"; fail "replay failed"; }
$CHECK replay "$T/a.h5" "$T/replay.h5" || fail "the replay differs from the accepted states"

# 4.
sed -e "s/tolerance: $TOL, max_iterations: 30/tolerance: 1e-12, max_iterations: 2/" "$S" > "$T/stiff.yaml"
start_logger "$T/d.lcm"
IJ_RUN_ID=304 nice -n 5 "$B/dem_service/icejam-dem" --scene "$T/stiff.yaml" 2> "$T/d.dem.log" &
d=$!
IJ_RUN_ID=304 nice -n 5 "$B/flow_service/icejam-flow" --scene "$T/stiff.yaml" 2> "$T/d.flow.log"
frc=$?
wait $d
drc=$?
stop_logger
[ $frc != 0 ] && [ $drc != 0 ] || { tail -5 "$T/d.flow.log" "$T/d.dem.log"; fail "not converging: exit codes flow $frc, dem $drc"; }
grep -E "error: flow: implicit window 0 \(t = 0 \.\. 0\.1 s\) did not converge in 2 iterations .*relative residual [0-9.e+-]+ > tolerance 1e-12, largest in [a-z_]+ at section [0-9]+ \(chainage [0-9.]+ m\); a shorter window" "$T/d.flow.log" ||
    { cat "$T/d.flow.log"; fail "no message naming the window, residual and section"; }
grep -q "did not converge" "$T/d.dem.log" || { cat "$T/d.dem.log"; fail "the DEM does not say why it stopped"; }
rm -rf "$T"
echo PASS
