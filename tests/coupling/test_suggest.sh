#!/usr/bin/env bash
# launch/bench.sh suggest on a synthetic speed-vs-error.csv with a known
# answer: three runs of the release case, A (10 s, every error 2 %), B (2 s,
# 8 %), C (5 s, 4 % but the pier impulse 6 %), floors 1 %; the pier peak
# has a spread of 20 % and errors up to 25 %, so it is not judged below 20 %:
#   5 % -> A (B and C exceed it somewhere), the pier peak named as not judged;
#   10 % -> B (cheapest), 6 % -> C;
#   1 %: no run reaches it (exit 1, naming the best); 0.5 %: below every
#   spread (exit 1, "not resolvable"); the pier peak asked for by name at
#   5 %: exit 1; a bare "5": exit 2; a scene with 10 times the floes: the
#   suggestion says so.
B=$1
HERE=$(cd "$(dirname "$0")" && pwd)
ROOT=$(cd "$HERE/../.." && pwd)
fail() { echo "FAIL: $*"; exit 1; }
T=$(mktemp -d); trap 'rm -rf "$T"' EXIT
/usr/bin/python3 - "$T/s.csv" <<'PY'
import csv, sys
cols = ["case", "kind", "run", "knob", "value", "scheme", "window_s", "dem_dt_s", "flow_model",
        "dx_m", "flow_dt_s", "floes", "knob_tolerance", "reach_m", "duration_s", "wall_s",
        "windows", "load1", "status", "quantity", "against", "error", "floor"]
qs = ["stage_max", "stage_rms", "discharge_ics", "ice_front", "pier_peak", "pier_impulse"]
runs = {"reference": (40.0, 0.01, 0.001, {}), "A": (10.0, 0.02, 0.002, {}),
        "B": (2.0, 0.5, 0.004, {q: 0.08 for q in qs}), "C": (5.0, 0.2, 0.004, {"pier_impulse": 0.06})}
base = {"A": 0.02, "B": 0.08, "C": 0.04, "reference": 0.0}
with open(sys.argv[1], "w", newline="") as f:
    w = csv.DictWriter(f, fieldnames=cols)
    w.writeheader()
    for name, (wall, win, dt, over) in runs.items():
        for q in qs:
            w.writerow({"case": "release", "kind": "release", "run": name,
                        "knob": "reference" if name == "reference" else "window", "value": win,
                        "scheme": "gauss-seidel", "window_s": win, "dem_dt_s": dt, "flow_model": "fv",
                        "dx_m": 3, "flow_dt_s": win, "floes": 120, "knob_tolerance": "", "reach_m": 120,
                        "duration_s": 50, "wall_s": wall, "windows": int(50 / win), "load1": 1.0,
                        "status": "ok", "quantity": q, "against": "reference",
                        "error": 0.25 if q == "pier_peak" and name != "reference" else
                                 over.get(q, base[name]),
                        "floor": 0.2 if q == "pier_peak" else 0.01})
PY
S=$HERE/release_short.yaml
sug() { bash "$ROOT/launch/bench.sh" suggest "$S" --csv "$T/s.csv" --tolerance "$@"; }
out=$(sug 5%) || fail "5 %: $out"
echo "$out" | grep -q "time.dt_couple: 0.02 s" || fail "5 % should suggest A (window 0.02): $out"
echo "$out" | grep -q "ice.numerics.dt: 0.002 s" || fail "5 %: A's DEM step: $out"
echo "$out" | grep -q "largest 2 %" || fail "5 %: A's expected error: $out"
echo "$out" | grep -q "measured wall time: 10.00 s" || fail "5 %: A's wall time: $out"
echo "$out" | grep -q "not judged, their ensemble spread exceeds 5 %: pier_peak 20 %" ||
    fail "5 %: the pier peak is not named as not judged: $out"
echo "$out" | grep -q "expected error:.*pier_peak" && fail "5 %: the pier peak judged: $out"
out=$(sug 5% --quantity pier_peak 2>&1) && fail "the pier peak by name at 5 % was suggested: $out"
echo "$out" | grep -q "no setting reaches 5 % on pier_peak: the ensemble spread there is pier_peak 20 %" ||
    fail "the pier peak by name: $out"
out=$(sug 0.10) || fail "10 %: $out"
echo "$out" | grep -q "time.dt_couple: 0.5 s" || fail "10 % should suggest B (window 0.5): $out"
out=$(sug 6%) || fail "6 %: $out"
echo "$out" | grep -q "time.dt_couple: 0.2 s" || fail "6 % should suggest C (window 0.2): $out"
out=$(sug 1% 2>&1) && fail "1 % was suggested: $out"
echo "$out" | grep -q "no benchmarked setting reaches 1 %" || fail "1 %: $out"
out=$(sug 0.5% 2>&1) && fail "0.5 % was suggested: $out"
echo "$out" | grep -q "not resolvable" || fail "0.5 %: $out"
out=$(sug 5 2>&1); rc=$?
[ $rc = 2 ] && echo "$out" | grep -q "give a percentage" || fail "a bare 5: exit $rc: $out"
sed 's/count: 120,/count: 1200,/' "$S" > "$T/big.yaml"
out=$(bash "$ROOT/launch/bench.sh" suggest "$T/big.yaml" --csv "$T/s.csv" --tolerance 5%) || fail "big: $out"
echo "$out" | grep -q "the scene has 1200 floes, the benchmark 120" || fail "no floe-count caveat: $out"
echo "$out"
echo PASS
