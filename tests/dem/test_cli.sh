#!/usr/bin/env bash
# icejam-dem's command line: --check accepts a good scene (exit 0) and refuses
# a bad one naming the file, line and key (exit 1); an unknown option or a
# missing value is a usage error (exit 2), in every mode.
B=$1; ROOT=$2
D=$B/dem_service/icejam-dem
T=$(mktemp -d); trap 'rm -rf "$T"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
"$D" --scene "$ROOT/launch/scenes/dem_still.yaml" --check --quiet || fail "--check of a good scene"
sed 's/^  numerics: {dt: /  numerics: {dtt: /' "$ROOT/launch/scenes/dem_still.yaml" > "$T/bad.yaml"
grep -q 'dtt' "$T/bad.yaml" || fail "the test scene no longer has numerics.dt"
"$D" --scene "$T/bad.yaml" --check 2> "$T/err"; rc=$?
[ $rc = 1 ] || fail "bad scene: exit $rc, want 1"
grep -q "bad.yaml:[0-9]*: key 'ice.numerics.dtt'" "$T/err" || { cat "$T/err"; fail "message lacks file, line and key"; }
# missing keys are named as missing, not as a typo of a valid neighbour
grep -v '^time:' "$ROOT/launch/scenes/dem_still.yaml" > "$T/notime.yaml"
"$D" --scene "$T/notime.yaml" --check 2> "$T/err"; rc=$?
[ $rc = 1 ] && grep -q "key 'time': required key is missing" "$T/err" || { cat "$T/err"; fail "missing time: exit $rc"; }
# a misspelt flow.model fails the DEM's check too (the launcher runs it before
# starting anything), with its line, the key and the list of models
grep -q '^  model: [a-z]' "$ROOT/launch/scenes/coupled_short.yaml" || fail "coupled_short.yaml no longer names its flow model"
sed 's/^  model: [a-z]*/  model: preisman/' "$ROOT/launch/scenes/coupled_short.yaml" > "$T/badmodel.yaml"
line=$(grep -n '^  model: preisman' "$T/badmodel.yaml" | cut -d: -f1)
"$D" --scene "$T/badmodel.yaml" --check 2> "$T/err"; rc=$?
[ $rc = 1 ] && grep -q "badmodel.yaml:$line: key 'flow.model': 'preisman' is not one of: preissmann, diffusive, fv" "$T/err" ||
    { cat "$T/err"; fail "misspelt flow.model: exit $rc"; }
# -v and -q as icejam-flow's: -v shows debug messages, -q hides the info line
"$D" --scene "$ROOT/launch/scenes/dem_still.yaml" --check -v 2> "$T/err"; rc=$?
[ $rc = 0 ] || { cat "$T/err"; fail "-v: exit $rc"; }
"$D" --scene "$ROOT/launch/scenes/dem_still.yaml" --check -q 2> "$T/err"; rc=$?
[ $rc = 0 ] && ! grep -q "are valid" "$T/err" || { cat "$T/err"; fail "-q: exit $rc or the info line shown"; }
# a directory is not a scene
mkdir "$T/dir.yaml"
"$D" --scene "$T/dir.yaml" --check 2> "$T/err"; rc=$?
[ $rc = 1 ] && grep -q "dir.yaml: not a scene file (a directory)" "$T/err" || { cat "$T/err"; fail "directory as scene: exit $rc"; }
# the exporter's options are checked too
"$B/tools/icejam-export" a.lcm b.h5 --output-interval abc 2> "$T/err"; rc=$?
[ $rc = 1 ] && grep -q "output-interval 'abc'" "$T/err" || { cat "$T/err"; fail "export --output-interval abc: exit $rc"; }
"$D" --scene "$ROOT/launch/scenes/dem_still.yaml" --bogus 2> "$T/err"; rc=$?
[ $rc = 2 ] && grep -q "unknown option '--bogus'" "$T/err" || fail "unknown option: exit $rc"
"$D" --scene 2> "$T/err"; rc=$?
[ $rc = 2 ] || fail "missing value: exit $rc"
echo PASS
