#!/usr/bin/env bash
# Install what is missing, build, and run the whole test suite with ctest.
#   launch/test.sh [ctest arguments...]     e.g. launch/test.sh -R flow
# Then, with clang there (installed with the rest), build the libFuzzer
# targets (tests/fuzz/, build-clang/) and fuzz each for ICEJAM_FUZZ_SECONDS
# (25 s; 0 skips them).
# Then the baseline build (build-baseline/, no AVX), the whole suite there
# and the check that it gives the native build's bits (ICEJAM_BASELINE=0
# skips).
# ICEJAM_SANITIZE=1 builds into build-sanitize/ with GCC's ASan+UBSan and runs
# there; ICEJAM_SANITIZE=clang builds into build-clang/ with clang's (the
# fuzz build: float-cast-overflow included, as in every sanitizer build) and
# runs the whole suite there, the fuzz tests included.
# ICEJAM_VALIDATE=1 builds into build-validate/ with the numerics' runtime
# assertions (-DICEJAM_VALIDATE=ON, docs/verification.md "Validate build")
# and runs the tests chosen by the arguments there (CI: the DEM's).
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"

IJ_PACKAGES="$IJ_PACKAGES clang"
ij_install_deps
ij_install_test_deps ||
    echo "icejam: could not install $IJ_TEST_PACKAGES: coupling_ensemble_slurm will skip" >&2
fuzz_seconds=${ICEJAM_FUZZ_SECONDS:-25}
clang_build() {
    ICEJAM_BUILD_DIR=$IJ_ROOT/build-clang ICEJAM_BUILD_TYPE=RelWithDebInfo CC=clang \
        ij_build -DICEJAM_FUZZ=ON -DICEJAM_FUZZ_SECONDS="$fuzz_seconds"
}
if [ "${ICEJAM_VALIDATE:-0}" = 1 ]; then
    ICEJAM_BUILD_DIR=$IJ_ROOT/build-validate ij_build -DICEJAM_VALIDATE=ON
    cd "$IJ_ROOT/build-validate"
    exec ctest --output-on-failure -j 2 --timeout 600 "$@"
fi
case "${ICEJAM_SANITIZE:-0}" in
clang)
    clang_build
    cd "$IJ_ROOT/build-clang"
    # One OpenMP thread a process unless a test sets its own count (the
    # thread tests do): clang 14's LeakSanitizer tracer crashes (signal 11,
    # "Tracer caught signal 11") at the exit of a service whose libomp worker
    # threads are alive, now and then under load, which fails the run with
    # nothing found. No result depends on the thread count.
    export OMP_NUM_THREADS=${OMP_NUM_THREADS:-1}
    exec ctest --output-on-failure -j 2 --timeout 900 "$@"
    ;;
1)
    ICEJAM_BUILD_DIR=$IJ_ROOT/build-sanitize ICEJAM_BUILD_TYPE=RelWithDebInfo \
        ij_build -DICEJAM_SANITIZE=ON
    cd "$IJ_ROOT/build-sanitize"
    exec ctest --output-on-failure -j 2 --timeout 900 "$@"
    ;;
esac
ij_build
(cd "$ICEJAM_BUILD_DIR" && ctest --output-on-failure -j 2 --timeout 600 "$@")
# The baseline instruction set (ICEJAM_ARCH=baseline: no AVX, the plain-C
# forms of dem_service/dem_v4.h) into build-baseline/, the whole suite there
# (the fuzz runs aside: they are the clang build's), then the same bits in
# both builds: the scenes of tests/dem/test_samebits.c (their hashes) and
# launch/same_bits.sh's dense bench jam (its floes); a difference fails the
# run.
# ICEJAM_BASELINE=0 skips it; only for the whole suite (no ctest arguments).
if [ "${ICEJAM_BASELINE:-1}" != 0 ] && [ $# = 0 ]; then
    ICEJAM_BUILD_DIR=$IJ_ROOT/build-baseline ij_build -DICEJAM_ARCH=baseline
    (cd "$IJ_ROOT/build-baseline" && ctest --output-on-failure -j 2 --timeout 600 -LE fuzz)
    sb=$(mktemp)
    "$ICEJAM_BUILD_DIR/tests/dem/test_dem_samebits" --write "$sb" >/dev/null
    "$IJ_ROOT/build-baseline/tests/dem/test_dem_samebits" --expect "$sb" ||
        { rm -f "$sb"; echo "icejam: the baseline build's DEM scenes differ from the native build's" >&2; exit 1; }
    rm -f "$sb"
    bash "$IJ_ROOT/launch/same_bits.sh" "$ICEJAM_BUILD_DIR" "$IJ_ROOT/build-baseline"
fi
if [ "$fuzz_seconds" != 0 ] && [ $# = 0 ] && command -v clang >/dev/null; then
    clang_build
    cd "$IJ_ROOT/build-clang"
    ctest --output-on-failure -j 2 -L fuzz
    cat tests/fuzz/*/summary.txt
fi
