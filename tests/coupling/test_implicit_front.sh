#!/usr/bin/env bash
# Explicit coupling oscillates where implicit does not: the first 8 s of
# tests/coupling/fast_front.yaml (200 floes held behind a barrier in the
# flow, fv) coupled with windows of 1 s, by gauss-seidel and by
# coupling.scheme implicit (tolerance 1e-2), against a gauss-seidel run with
# windows of 0.1 s averaged over the 1 s windows (check_run.py oscillation:
# the window-to-window total variation of the water drag on the ice and its
# largest difference from the reference, with the bounds and the measured
# values there).
B=$1
HERE=$(cd "$(dirname "$0")" && pwd)
source "$HERE/netns.sh"
T=$(mktemp -d)
scene() { # DT SCHEME -> the scene on stdout
    local cp="scheme: $2,"
    [ "$2" = implicit ] && cp="scheme: implicit, implicit: {tolerance: 1e-2, max_iterations: 40},"
    sed -e "s/duration: 30, dt_couple: 0.1, output_interval: 0.1, snapshot_interval: 0.5/duration: 8, dt_couple: $1, output_interval: $1, snapshot_interval: 2.0/" \
        -e "s/^coupling: {scheme: gauss-seidel,/coupling: {$cp/" "$HERE/fast_front.yaml"
}
scene 0.1 gauss-seidel > "$T/ref.yaml"
scene 1.0 gauss-seidel > "$T/gs.yaml"
scene 1.0 implicit > "$T/imp.yaml"
grep -q "duration: 8, dt_couple: 1.0" "$T/imp.yaml" && grep -q "scheme: implicit" "$T/imp.yaml" ||
    fail "the scenes were not made from fast_front.yaml"
run ref "$T/ref.yaml" 401
run gs "$T/gs.yaml" 402
run imp "$T/imp.yaml" 403
grep "flow: implicit:" "$T/imp.flow.log"
/usr/bin/python3 "$HERE/check_run.py" oscillation "$T/ref.h5" "$T/gs.h5" "$T/imp.h5" ||
    fail "oscillation"
rm -rf "$T"
echo PASS
