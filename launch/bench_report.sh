#!/usr/bin/env bash
# The speed-against-error report of the coupled system (not a test):
#
#   launch/bench.sh report [--quick] [--out DIR] [--work DIR] [--cases default,release] [--reuse]
#
# runs, for the default scene and a reduced Cazenovia release, a reference at
# the tightest settings, a seed ensemble restarted from its checkpoint at the
# release, and one run per value of each knob (coupling window and scheme,
# the adaptive window and implicit coupling when the build has them, DEM
# step, flow model, dx, dt, floe count), each through launch/run.sh, then
# writes DIR/speed-vs-error.md, DIR/speed-vs-error.csv and the figures
# DIR/speed-vs-error-*.png (DIR: docs/ by default; the runs go to WORK,
# default runs/speed-vs-error). tools/speed_error.py does the work; the
# page says how long it ran (about 15 min on 2 cores; --quick about 2 min).
# --reuse keeps the runs of WORK that finished with the same scene and
# redraws the page and figures from them.
set -euo pipefail
HERE=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
# shellcheck source=launch/lib.sh
source "$HERE/lib.sh"
if ! { [ "$(id -u)" = 0 ] && unshare -n true 2>/dev/null; } && ! unshare -rn true 2>/dev/null; then
    echo "bench_report: no private network namespace: the runs would share the host network" \
         "and their wall times its traffic; not measuring" >&2
    exit 1
fi
export ICEJAM_BUILD_DIR
exec nice -n "${IJ_BENCH_NICE:-0}" /usr/bin/python3 "$IJ_ROOT/tools/speed_error.py" report "$@"
