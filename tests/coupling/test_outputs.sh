#!/usr/bin/env bash
# The results files of every producer against docs/outputs.md, on
# tests/coupling/jam_short.yaml (12 s: the floes reach the piers):
#   1. a coupled run whose flow runs `--model fv` (the scene says
#      preissmann), exported; the flow's replay of its ice without --model;
#      the flow alone (--standalone); the DEM alone (prescribed_flow added):
#      each file holds exactly the names, units, integer counters, time
#      scales and provenance docs/outputs.md gives it (check_names.py)
#      /coupling: every window one dt_couple, each estimate recomputed from
#      the stored states (check_adaptive.py law)
#   2. provenance: the coupled results and the replay say the diffusive model
#      ran, the replay took it from the log (and reproduces the recorded flow
#      bit for bit, which the preissmann model would not), the services' logs
#      name it
#   3. the CSV tables (icejam-export --csv --profile-times) and summary.json's
#      peak table against the results file (check_tables.py)
#   4. the ParaView files (--paraview) of the coupled run and of the DEM alone
#      read with VTK's readers against their results files (check_vtk.py),
#      and tools/render.py's frames; without python3-vtk9 this part is
#      skipped (exit 77 after every other check passed)
B=$1
HERE=$(cd "$(dirname "$0")" && pwd)
DOCS=$HERE/../../docs/outputs.md
source "$HERE/netns.sh"
T=$(mktemp -d)
S=$T/jam.yaml
cp "$HERE/jam_short.yaml" "$S"
(cat "$S"; echo "prescribed_flow: {stage: 101.5, velocity: 0.5}") > "$T/dem_alone.yaml"
PY=/usr/bin/python3

# 1. the four producers
start_logger "$T/run.lcm"
export IJ_RUN_ID=131
nice -n 5 "$B/dem_service/icejam-dem" --scene "$S" 2> "$T/dem.log" &
d=$!
nice -n 5 "$B/flow_service/icejam-flow" --scene "$S" --model fv 2> "$T/flow.log" ||
    { cat "$T/flow.log"; fail "coupled flow failed"; }
wait $d || { cat "$T/dem.log"; fail "coupled dem failed"; }
stop_logger
"$B/tools/icejam-export" "$T/run.lcm" "$T/run.h5" --scene "$S" --csv "$T/csv" --profile-times 0,6.05,12 \
    --paraview "$T/run/paraview" > "$T/export.txt" ||
    { cat "$T/export.txt"; fail "export: log incomplete"; }
"$B/flow_service/icejam-flow" --scene "$S" --replay-ice "$T/run.lcm" --out "$T/replay.h5" \
    2> "$T/replay.log" || { cat "$T/replay.log"; fail "replay failed"; }
"$B/flow_service/icejam-flow" --scene "$S" --standalone --out "$T/flow_alone.h5" \
    2> "$T/flow_alone.log" || { cat "$T/flow_alone.log"; fail "flow standalone failed"; }
"$B/dem_service/icejam-dem" --scene "$T/dem_alone.yaml" --standalone --out "$T/dem_alone.h5" \
    2> "$T/dem_alone.log" || { cat "$T/dem_alone.log"; fail "dem standalone failed"; }
$PY "$HERE/check_names.py" "$DOCS" C "$T/run.h5" R "$T/replay.h5" F "$T/flow_alone.h5" \
    D "$T/dem_alone.h5" || fail "results files and docs/outputs.md disagree"
# /coupling of fixed windows with a row per window: every window's estimate
# recomputed from the stored flow and ice states (check_adaptive.py law)
$PY "$HERE/check_adaptive.py" law "$T/run.h5" "$S" 100 || fail "/coupling: windows or estimates"

# 2. provenance: the model that ran, everywhere
attr() { $PY -c "import h5py,sys; v=h5py.File(sys.argv[1],'r').attrs[sys.argv[2]]; print(v.decode() if isinstance(v,bytes) else v)" "$1" "$2"; }
[ "$(attr "$T/run.h5" flow_model)" = fv ] || fail "results.h5 flow_model '$(attr "$T/run.h5" flow_model)', want fv"
[ "$(attr "$T/replay.h5" flow_model)" = fv ] || fail "replay ran '$(attr "$T/replay.h5" flow_model)', not the recorded fv"
grep -q "the model the run recorded, 'fv'" "$T/replay.log" || fail "replay log does not say it took the recorded model"
$PY "$HERE/check_run.py" replay "$T/run.h5" "$T/replay.h5" || fail "replay of the recorded model differs"
grep -q "flow model 'fv', scene $S" "$T/flow.log" || fail "flow.log does not name the model and scene"
[ "$(attr "$T/flow_alone.h5" flow_model)" = preissmann ] || fail "standalone flow_model"
[ "$(attr "$T/dem_alone.h5" flow_model)" = prescribed_flow ] || fail "dem standalone flow_model"
[ "$(attr "$T/run.h5" seed)" = 5 ] || fail "seed '$(attr "$T/run.h5" seed)', the scene's is 5"

case "$(attr "$T/run.h5" command_line)" in *icejam-export*run.lcm*) ;; *) fail "command_line";; esac

# 3. tables and the summary's peaks
$PY "$HERE/../../tools/figures.py" "$T/run.h5" --out "$T/fig" --summary "$T/summary.json" \
    --codes "flow=0 dem=0" 2> "$T/figures.log" || { cat "$T/figures.log"; fail "figures.py"; }
$PY "$HERE/check_tables.py" "$T/run.h5" "$T/csv" "$T/summary.json" 0,6.05,12 || fail "tables"
"$B/tools/icejam-export" "$T/run.lcm" "$T/bad.h5" --scene "$S" --csv "$T/csv2" --profile-times 13 \
    > "$T/bad.txt" 2>&1 && fail "a profile time after the run's end was accepted"
grep -q "13 s is outside the flow rows (0 to 12 s)" "$T/bad.txt" || { cat "$T/bad.txt"; fail "profile-times error"; }

# 4. ParaView files through VTK's readers, and frames
"$B/tools/icejam-export" "$T/dem_alone.h5" --paraview "$T/dem_pv" 2> "$T/dem_pv.log" ||
    { cat "$T/dem_pv.log"; fail "ParaView files of the DEM standalone"; }
skip=0
for pair in "run.h5 run/paraview" "dem_alone.h5 dem_pv"; do
    set -- $pair
    $PY "$HERE/check_vtk.py" "$T/$1" "$T/$2"; rc=$?
    [ $rc = 77 ] && { skip=1; break; }
    [ $rc = 0 ] || fail "ParaView files of $1"
done
if [ $skip = 0 ]; then
    $PY "$HERE/../../tools/render.py" "$T/run" --every 3 --size 320 180 2> "$T/render.log" ||
        { cat "$T/render.log"; fail "render.py"; }
    $PY - "$T/run/frames" <<'PY' || fail "render.py frames"
import sys, os
from vtkmodules.vtkIOImage import vtkPNGReader
from vtkmodules.util.numpy_support import vtk_to_numpy
d = sys.argv[1]
names = sorted(os.listdir(d))
want = [f"{v}_{k:06d}.png" for k in (0, 3, 6) for v in ("oblique", "plan")]
assert names == sorted(want), names
for n in names:
    r = vtkPNGReader(); r.SetFileName(os.path.join(d, n)); r.Update()
    img = r.GetOutput()
    assert img.GetDimensions()[:2] == (320, 180), (n, img.GetDimensions())
    px = vtk_to_numpy(img.GetPointData().GetScalars())
    colours = len({tuple(p) for p in px[::7]})
    assert colours > 20, (n, colours)   # bed, banks, piers and floes drawn, not a blank frame
print(f"ok   render.py: {len(names)} frames of 320 x 180, plan and oblique")
PY
fi
rm -rf "$T"
[ $skip = 1 ] && { echo "SKIP: the ParaView part (no python3-vtk9); everything else PASSED"; exit 77; }
echo PASS
