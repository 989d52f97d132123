#!/usr/bin/env bash
# Benchmarks (not tests): install, build, then print the speed and
# speed-against-error figures of each part. Results are recorded by hand in
# docs/bench-*.md with the machine they were measured on, except `hard`,
# which writes docs/hard-cases.csv, docs/hard-cases.png and the table of
# docs/hard-cases.md itself (the hard cases over a ladder of dx and dt).
# `report` writes docs/speed-vs-error.{md,csv} and its figures (the coupled
# system's errors against wall time over its knobs, launch/bench_report.sh);
# `suggest SCENE --tolerance 5%` reads that CSV and suggests a setting.
#   launch/bench.sh [flow|dem|coupling|hard ...]   (default: flow dem coupling)
#   launch/bench.sh report [--quick] [--out DIR] [--work DIR]
#   launch/bench.sh suggest SCENE --tolerance 5% [--csv FILE] [--quantity Q ...]
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
if [ "${1:-}" = suggest ]; then
    shift
    exec /usr/bin/python3 "$IJ_ROOT/tools/speed_error.py" suggest "$@"
fi
ij_install_deps
ij_build
if [ "${1:-}" = report ]; then
    shift
    exec bash "$IJ_ROOT/launch/bench_report.sh" "$@"
fi
parts=("$@")
[ ${#parts[@]} -eq 0 ] && parts=(flow dem coupling)
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'), $(uname -sr)"
for p in "${parts[@]}"; do
    case "$p" in
    flow) "$ICEJAM_BUILD_DIR/flow_service/icejam-bench-flow"
          bash "$IJ_ROOT/launch/bench_flow_scenes.sh" ;;
    dem) "$ICEJAM_BUILD_DIR/dem_service/icejam-bench-dem" ;;
    coupling) bash "$IJ_ROOT/launch/bench_coupling.sh" ;;
    hard)
        # every model and case over the ladder; a WRONG run still gets its
        # figure, then the command fails
        rc=0
        "$ICEJAM_BUILD_DIR/tests/flow/icejam-bench-hard" --csv "$IJ_ROOT/docs/hard-cases.csv" || rc=$?
        /usr/bin/python3 "$IJ_ROOT/launch/hard_cases_figure.py" "$IJ_ROOT/docs/hard-cases.csv" \
            "$IJ_ROOT/docs/hard-cases.png" "$IJ_ROOT/docs/hard-cases.md"
        [ "$rc" -eq 0 ] || { echo "bench.sh: hard cases with a wrong answer (see above)" >&2; exit "$rc"; } ;;
    *) echo "bench.sh: unknown part '$p' (flow, dem, coupling, hard; or report, suggest alone)" >&2; exit 2 ;;
    esac
done
