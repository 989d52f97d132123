#!/usr/bin/env bash
# Do the native build and the baseline build (no AVX: the plain-C forms of
# dem_service/dem_v4.h) give the same bits? Each runs the same dense jam
# (icejam-bench-dem: 1500 floes in 3 layers against a barrier, 300 settling
# steps, 200 timed steps on 1 and 2 threads) and writes its floes at the end
# (x, v, q, w per floe, binary); exit 0 when the two files are byte for byte
# equal. launch/test.sh runs it after the baseline build's tests.
#   launch/same_bits.sh NATIVE_BUILD_DIR BASELINE_BUILD_DIR
set -euo pipefail
[ $# = 2 ] || { echo "usage: launch/same_bits.sh NATIVE_BUILD_DIR BASELINE_BUILD_DIR" >&2; exit 2; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
k=0
for b in "$1" "$2"; do
    k=$((k + 1))
    "$b/dem_service/icejam-bench-dem" --floes 1500 --settle 300 --steps 200 --threads "1 2" \
        --save-end "$tmp/end$k.bin" >"$tmp/log$k.txt" 2>&1 ||
        { cat "$tmp/log$k.txt" >&2; echo "same_bits.sh: the jam failed in $b" >&2; exit 1; }
done
if cmp -s "$tmp/end1.bin" "$tmp/end2.bin"; then
    echo "same_bits.sh: $1 and $2 give the same floes after the jam ($(md5sum <"$tmp/end1.bin" | cut -c1-16))"
else
    echo "same_bits.sh: $1 and $2 give different floes after the same jam (cmp: $(cmp "$tmp/end1.bin" "$tmp/end2.bin" || true))" >&2
    exit 1
fi
