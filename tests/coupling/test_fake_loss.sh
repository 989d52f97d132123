#!/usr/bin/env bash
# Protocol over real udpm between two processes (icejam-fakepeer, trivial
# deterministic models), both schemes: the states each side receives are
# bit-identical with and without 25% injected message loss (checksums of every
# received array), and the exported log is complete in every case.
# Tolerance: none, the protocol must deliver the exact bytes. The peers pace
# themselves (2 ms of work per window): flat out (~3000 windows/s) they
# overrun the logger's receive buffers when the CPU is shared, which the export
# then reports as gaps, a logger limit rather than a protocol one.
B=$1
source "$(dirname "$0")/netns.sh"
P=$B/tools/icejam-fakepeer
T=$(mktemp -d)
run_pair() {  # scheme drop tag
    local scheme=$1 drop=$2 tag=$3
    start_logger "$T/$tag.lcm"
    IJ_COUPLE_DROP=$drop IJ_COUPLE_DROP_SEED=11 nice -n 5 $P --service dem --run-id 5 --steps 200 \
        --sections 120 --scheme $scheme --resend 0.02 --work-ms 2 > "$T/$tag.dem" &
    local d=$!
    IJ_COUPLE_DROP=$drop IJ_COUPLE_DROP_SEED=12 nice -n 5 $P --service flow --run-id 5 --steps 200 \
        --sections 120 --scheme $scheme --resend 0.02 --work-ms 2 > "$T/$tag.flow" || fail "flow ($tag) failed"
    wait $d || fail "dem ($tag) failed"
    stop_logger
    $B/tools/icejam-export "$T/$tag.lcm" "$T/$tag.h5" > "$T/$tag.export" ||
        { cat "$T/$tag.export"; fail "export of $tag not complete"; }
}
for scheme in gauss-seidel jacobi; do
    run_pair $scheme 0 ${scheme}_clean
    run_pair $scheme 0.25 ${scheme}_lossy
    for svc in flow dem; do
        a=$(awk '{print $3}' "$T/${scheme}_clean.$svc")
        b=$(awk '{print $3}' "$T/${scheme}_lossy.$svc")
        [ -n "$a" ] && [ "$a" = "$b" ] || fail "$scheme $svc: checksum $a (clean) != $b (lossy)"
        grep -q "dropped 0 " "$T/${scheme}_lossy.$svc" && fail "$scheme $svc: nothing was dropped"
    done
    echo "$scheme: identical with and without loss: $(cat "$T/${scheme}_lossy.flow")"
done
# the two schemes exchange different states (jacobi lags the ice by a window)
[ "$(awk '{print $3}' "$T/gauss-seidel_clean.flow")" != "$(awk '{print $3}' "$T/jacobi_clean.flow")" ] ||
    fail "gauss-seidel and jacobi gave the same states: the schedule is not applied"
rm -rf "$T"
echo PASS
