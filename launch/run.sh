#!/usr/bin/env bash
# Run a scene end to end: install what is missing, build, start the logger and
# the services the scene needs, show progress, stop cleanly, export the log to
# HDF5 and draw the figures.
#
#   launch/run.sh [S.yaml] [--out DIR] [--restart CKPT] [--flow-cmd "CMD"] [--dem-cmd "CMD"]
#   launch/run.sh S.yaml --role flow|dem|logger --lcm-url URL --run-id ID --key FILE [--out DIR] ...
#
# DIR (default runs/NAME-YYYYmmdd-HHMMSS) receives run.lcm (every message),
# results.h5 with its tables gauges.csv, piers.csv, profiles.csv and the
# ParaView files paraview/ beside it, figures/*.png, summary.json, the
# services' logs flow.log / dem.log and, with the scene's checkpoint section,
# checkpoints/step_KKKKKK/{dem,flow}.h5. --restart CKPT resumes from such a
# checkpoint folder (the scene may differ from the one that wrote it only in
# name, seed, duration, output and snapshot intervals, timeouts, threads and
# the checkpoint section: docs/scene.md); results then start at its time.
#
# Services: a scene with no `ice` section runs the flow alone; one with a
# `prescribed_flow` section runs the DEM alone; otherwise both. --flow-cmd
# replaces the flow process by any program that speaks the protocol
# (docs/protocol.md); it gets IJ_SCENE, IJ_RUN_ID, IJ_LCM_URL and IJ_KEY_FILE
# (the path of the run's key, DIR/run.key, mode 0600) in its environment.
#
# Network: the run isolates itself in a private network namespace when it can
# (root: unshare -n; otherwise unprivileged user namespaces: unshare -rn), with
# loopback up and the multicast route 224.0.0.0/4 on lo. Otherwise it stays on
# the host with ttl=0 (nothing leaves the machine) and a port of its own.
#
# Two hosts: --role starts one part of the run only (flow, dem, or logger:
# the record, results and figures), on the host's own network with the bus
# URL (its ttl: 1 reaches the LAN), run id and key file (icejam-key FILE,
# copied to every host) given, the same for every role;
# start the logger first (docs/launcher.md, "Two hosts").
set -uo pipefail
HERE=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
# shellcheck source=launch/lib.sh
source "$HERE/lib.sh"
# shellcheck source=launch/logger.sh
source "$HERE/logger.sh"
# shellcheck source=launch/roles.sh
source "$HERE/roles.sh"

usage() {
    sed -n '2,32p' "$HERE/run.sh" | sed 's/^# \{0,1\}//'
}

SCENE=""
OUT=""
FLOW_CMD=""
DEM_CMD=""
RESTART=""
ROLE="" ROLE_URL="" ROLE_ID="" ROLE_KEY=""
ARGS=("$@")
while [ $# -gt 0 ]; do
    case "$1" in
        --out) OUT=${2:?--out needs a folder}; shift 2 ;;
        --flow-cmd) FLOW_CMD=${2:?--flow-cmd needs a command}; shift 2 ;;
        --dem-cmd) DEM_CMD=${2:?--dem-cmd needs a command}; shift 2 ;;
        --restart) RESTART=${2:?--restart needs a checkpoint folder}; shift 2 ;;
        --role) ROLE=${2:?--role needs flow, dem or logger}; shift 2 ;;
        --lcm-url) ROLE_URL=${2:?--lcm-url needs a URL}; shift 2 ;;
        --run-id) ROLE_ID=${2:?--run-id needs a number}; shift 2 ;;
        --key) ROLE_KEY=${2:?--key needs a key file}; shift 2 ;;
        -h|--help) usage; exit 0 ;;
        -*) echo "run.sh: unknown option '$1'" >&2; usage >&2; exit 2 ;;
        *) if [ -n "$SCENE" ]; then echo "run.sh: one scene only ('$SCENE', '$1')" >&2; exit 2; fi
           SCENE=$1; shift ;;
    esac
done
ij_role_check_options || exit 2
SCENE=${SCENE:-$IJ_ROOT/launch/scenes/default.yaml}
if [ ! -r "$SCENE" ]; then
    echo "run.sh: cannot read scene '$SCENE'" >&2
    exit 2
fi
SCENE=$(cd "$(dirname "$SCENE")" && pwd)/$(basename "$SCENE")
if [ -n "$RESTART" ]; then
    if [ ! -d "$RESTART" ]; then
        echo "run.sh: --restart '$RESTART' is not a checkpoint folder (OUT/checkpoints/step_KKKKKK)" >&2
        exit 2
    fi
    RESTART=$(cd "$RESTART" && pwd)
fi

# ---- outside the namespace: install, build, then re-enter isolated ----
if [ "${IJ_RUN_INNER:-0}" != 1 ]; then
    # IJ_RUN_NO_BUILD=1 (tests, an existing build in ICEJAM_BUILD_DIR): skip both
    if [ "${IJ_RUN_NO_BUILD:-0}" != 1 ]; then
        ij_install_deps || exit 1
        ij_build || exit 1
    fi
    export ICEJAM_BUILD_DIR
    # IJ_RUN_HOST=1 forces the host network (ttl=0, own port), e.g. to debug
    if [ -n "$ROLE" ]; then
        # a role runs on the network it is in: the host's, shared with the other hosts
        IJ_RUN_INNER=1 IJ_NETNS=0 exec bash "$HERE/run.sh" "${ARGS[@]}"
    elif [ "${IJ_RUN_HOST:-0}" = 1 ]; then
        :
    elif [ "$(id -u)" -eq 0 ] && unshare -n true 2>/dev/null; then
        IJ_RUN_INNER=1 IJ_NETNS=1 exec unshare -n -- bash "$HERE/run.sh" "${ARGS[@]}"
    elif unshare -rn true 2>/dev/null; then
        IJ_RUN_INNER=1 IJ_NETNS=1 exec unshare -rn -- bash "$HERE/run.sh" "${ARGS[@]}"
    fi
    echo "run.sh: no private network namespace available: running on the host with ttl=0" >&2
    IJ_RUN_INNER=1 IJ_NETNS=0 exec bash "$HERE/run.sh" "${ARGS[@]}"
fi

B=$ICEJAM_BUILD_DIR

if [ -n "$ROLE" ]; then
    ij_role_network
else
    if [ "${IJ_NETNS:-0}" = 1 ]; then
        ip link set lo up && ip link set lo multicast on &&
            ip route add 224.0.0.0/4 dev lo 2>/dev/null || true
        PORT=7667
    else
        PORT=$((20000 + $$ % 20000))
    fi
    export IJ_LCM_URL="udpm://239.255.76.67:$PORT?ttl=0&recv_buf_size=4194304"
    export IJ_RUN_ID=$(( $(od -An -N8 -tu8 /dev/urandom | tr -d ' ') & 0x7fffffffffffffff ))
fi
export IJ_SCENE=$SCENE

# Which services: top-level keys of the scene (the services validate the rest).
HAS_ICE=0; HAS_PF=0
grep -qE '^ice:' "$SCENE" && HAS_ICE=1
grep -qE '^prescribed_flow:' "$SCENE" && HAS_PF=1
SERVICES=()
[ $HAS_PF = 0 ] && SERVICES+=(flow)
[ $HAS_ICE = 1 ] && SERVICES+=(dem)
if [ ${#SERVICES[@]} = 0 ]; then
    echo "run.sh: $SCENE: a prescribed_flow section needs an ice section" >&2
    exit 2
fi
EXPECT=$(IFS=,; echo "${SERVICES[*]}")
ij_role_services "$SCENE" || exit 2

# Check the scene before anything starts: a bad scene is one clear message
# (file, line, key) and exit 2, not an empty log. Every service loads the
# whole scene, so the DEM's check (or the flow's, without ice) covers it.
if [ $HAS_ICE = 1 ]; then
    "$B/dem_service/icejam-dem" --scene "$SCENE" --check --quiet || {
        echo "run.sh: $SCENE is not a valid scene (above); nothing was run" >&2; exit 2; }
else
    "$B/flow_service/icejam-flow" --scene "$SCENE" --check -q || {
        echo "run.sh: $SCENE is not a valid scene (above); nothing was run" >&2; exit 2; }
fi
# A restart's checkpoint is checked first (scene, sections, every dataset),
# each service reading its own file.
if [ -n "$RESTART" ]; then
    for s in "${RUN_HERE[@]}"; do
        if [ "$s" = flow ] && [ -z "$FLOW_CMD" ]; then
            "$B/flow_service/icejam-flow" --scene "$SCENE" --check --restart "$RESTART" -q
        elif [ "$s" = dem ] && [ -z "$DEM_CMD" ]; then
            "$B/dem_service/icejam-dem" --scene "$SCENE" --check --restart "$RESTART" --quiet
        fi || { echo "run.sh: cannot restart $SCENE from $RESTART (above); nothing was run" >&2; exit 2; }
    done
fi

# The run folder, made only now that the scene passed its check. The scene's
# name becomes part of a folder name: only letters, digits, '.', '_' and '-'
# are kept, and it never starts with '.', so it cannot leave runs/.
NAME=$(sed -n 's/^name:[[:space:]]*\([^#[:space:]]*\).*/\1/p' "$SCENE" | head -1 |
       tr -c 'A-Za-z0-9._\n-' '_' | sed 's/^[.]*//')
NAME=${NAME:-run}
OUT=${OUT:-$IJ_ROOT/runs/$NAME-$(date +%Y%m%d-%H%M%S)}
mkdir -p "$OUT/figures" || exit 1
OUT=$(cd "$OUT" && pwd)
# The run's key: every message is authenticated with it (docs/protocol.md).
# A new one per launch, readable by this user only; its path, never the key,
# goes on the command lines.
# With --role, every host's part of the run takes the one key file given.
if [ -n "$ROLE" ]; then
    KEYFILE=$(cd "$(dirname "$ROLE_KEY")" && pwd)/$(basename "$ROLE_KEY")
else
    KEYFILE=$OUT/run.key
    rm -f "$KEYFILE"
    "$B/tools/icejam-key" "$KEYFILE" || { echo "run.sh: cannot create the run's key $KEYFILE" >&2; exit 1; }
fi
export IJ_KEY_FILE=$KEYFILE
# The services' checkpoint options (argument lists, like their command lines).
CKPT_ARGS=(--key "$KEYFILE" --checkpoint-dir "$OUT/checkpoints")
[ -n "$RESTART" ] && CKPT_ARGS+=(--restart "$RESTART")

declare -A PID=()
LOGGER=""
MONITOR=""
T0=$(date +%s.%N)
FAILED=""
INTERRUPTED=0

stop_all() {  # stop the services we started, by pid: TERM, then KILL
    local s p
    for s in "${!PID[@]}"; do
        p=${PID[$s]}
        kill -0 "$p" 2>/dev/null && kill -TERM "$p" 2>/dev/null
    done
    for _ in 1 2 3 4 5 6 7 8 9 10; do
        local alive=0
        for s in "${!PID[@]}"; do kill -0 "${PID[$s]}" 2>/dev/null && alive=1; done
        [ $alive = 0 ] && break
        sleep 0.2
    done
    for s in "${!PID[@]}"; do kill -0 "${PID[$s]}" 2>/dev/null && kill -KILL "${PID[$s]}" 2>/dev/null; done
}
on_interrupt() {
    INTERRUPTED=1
    echo "" >&2
    echo "run.sh: interrupted: stopping the services" >&2
    stop_all
}
trap on_interrupt INT TERM
# never leave our logger or monitor behind, whatever the exit path
trap '[ -n "$LOGGER" ] && kill -INT "$LOGGER" 2>/dev/null; [ -n "$MONITOR" ] && kill -TERM "$MONITOR" 2>/dev/null' EXIT

echo "icejam: scene $SCENE -> $OUT (services: $EXPECT$([ -n "$ROLE" ] && echo "; role $ROLE"); run $IJ_RUN_ID; $IJ_LCM_URL$([ "${IJ_NETNS:-0}" = 1 ] && echo ', private network namespace'))" >&2
# ahead of every other process when we may (launch/logger.sh says why)
# Every process of the run gets a parent-death signal: a launcher killed
# outright (SIGKILL, no trap runs) takes its logger, monitor and services
# with it instead of leaving them on the bus.
PDEATH_INT=(); PDEATH_TERM=()
if setpriv --pdeathsig INT true 2>/dev/null; then
    PDEATH_INT=(setpriv --pdeathsig INT); PDEATH_TERM=(setpriv --pdeathsig TERM)
fi
if [ -z "$ROLE" ] || [ "$ROLE" = logger ]; then
# shellcheck disable=SC2046
$(ij_logger_prio) "${PDEATH_INT[@]}" "$B/tools/icejam-logger" --lcm-url="$IJ_LCM_URL" "$OUT/run.lcm" &
LOGGER=$!
for _ in $(seq 1 50); do [ -e "$OUT/run.lcm" ] && break; sleep 0.05; done
sleep 0.2
"${PDEATH_TERM[@]}" "$B/tools/icejam-monitor" --run-id "$IJ_RUN_ID" --expect "$EXPECT" --lcm-url "$IJ_LCM_URL" \
    --key "$KEYFILE" &
MONITOR=$!
[ "$ROLE" = logger ] && echo "icejam: logger listening; start the services' roles now" >&2
fi

for s in "${RUN_HERE[@]}"; do
    # The services' own command lines are argument lists (a scene path with
    # quotes or $(...) stays a path); a --flow-cmd / --dem-cmd is the user's
    # own shell text, run by bash, with the scene in IJ_SCENE.
    if [ "$s" = flow ]; then
        user_cmd=$FLOW_CMD
        argv=("$B/flow_service/icejam-flow" --scene "$SCENE" "${CKPT_ARGS[@]}")
    else
        user_cmd=$DEM_CMD
        argv=("$B/dem_service/icejam-dem" --scene "$SCENE" "${CKPT_ARGS[@]}")
    fi
    # The services run at a lower priority than the logger: on a busy machine
    # the recorder must keep up (LCM drops silently when its ring is full).
    # OMP_WAIT_POLICY=passive: the DEM's OpenMP threads sleep instead of
    # spinning between parallel regions, so they do not take the core the flow
    # (or any other process) needs (docs/bench-dem.md, "Build and environment").
    if [ -n "$user_cmd" ]; then
        OMP_WAIT_POLICY=${OMP_WAIT_POLICY:-passive} "${PDEATH_TERM[@]}" bash -c "exec nice -n 5 $user_cmd" \
            > >(tee "$OUT/$s.log") 2>&1 &
    else
        OMP_WAIT_POLICY=${OMP_WAIT_POLICY:-passive} "${PDEATH_TERM[@]}" nice -n 5 "${argv[@]}" \
            > >(tee "$OUT/$s.log") 2>&1 &
    fi
    PID[$s]=$!
done

# Wait: the first non-zero exit stops the others.
declare -A CODE=()
while [ ${#CODE[@]} -lt ${#PID[@]} ] && [ $INTERRUPTED = 0 ]; do
    for s in "${!PID[@]}"; do
        [ -n "${CODE[$s]:-}" ] && continue
        if ! kill -0 "${PID[$s]}" 2>/dev/null; then
            wait "${PID[$s]}"
            CODE[$s]=$?
            if [ "${CODE[$s]}" != 0 ] && [ -z "$FAILED" ]; then
                FAILED=$s
                echo "" >&2
                echo "run.sh: $s exited with code ${CODE[$s]} (see $OUT/$s.log): stopping the run" >&2
                # give the partner a moment to report the failure itself, then stop it
                sleep 1
                stop_all
            fi
        fi
    done
    # The logger is the run's record: if it stops, the run stops and fails.
    if [ -z "$FAILED" ] && [ -n "$LOGGER" ] && ! kill -0 "$LOGGER" 2>/dev/null; then
        wait "$LOGGER"; LRC=$?; LOGGER=""
        FAILED=logger
        echo "" >&2
        echo "run.sh: the logger stopped (exit $LRC): $OUT/run.lcm is no longer recorded; stopping the run" >&2
        stop_all
    fi
    sleep 0.1
done
for s in "${!PID[@]}"; do
    [ -n "${CODE[$s]:-}" ] || { wait "${PID[$s]}"; CODE[$s]=$?; }
done
if [ "$ROLE" = flow ] || [ "$ROLE" = dem ]; then
    ij_role_service_end; exit $?
fi
[ "$ROLE" = logger ] && ij_role_wait_logger
sleep 0.3   # let the logger write the last messages
if [ -n "$LOGGER" ]; then
    kill -INT "$LOGGER" 2>/dev/null; wait "$LOGGER"; LRC=$?; LOGGER=""
    if [ "$LRC" != 0 ] && [ -z "$FAILED" ]; then
        FAILED=logger
        echo "run.sh: the logger ended with exit $LRC (its record may be incomplete)" >&2
    fi
fi
[ -n "$MONITOR" ] && { kill -TERM "$MONITOR" 2>/dev/null; wait "$MONITOR" 2>/dev/null; MONITOR=""; }
T1=$(date +%s.%N)
WALL=$(awk -v a="$T0" -v b="$T1" 'BEGIN { printf "%.3f", b - a }')

STATUS=ok
[ -n "$FAILED" ] && STATUS=failed
[ $INTERRUPTED = 1 ] && STATUS=interrupted
for s in "${!CODE[@]}"; do [ "${CODE[$s]}" != 0 ] && [ "$STATUS" = ok ] && STATUS=failed && FAILED=$s; done

echo "icejam: exporting the log" >&2
"$B/tools/icejam-export" "$OUT/run.lcm" "$OUT/results.h5" --key "$KEYFILE" --scene "$SCENE" \
    --csv "$OUT" --paraview "$OUT/paraview" \
    > "$OUT/export.txt"
ERC=$?
cat "$OUT/export.txt" >&2
if [ $ERC = 5 ]; then
    # results.h5 is whole, the tables beside it are not: a failed run's record
    echo "run.sh: the tables (CSV) or ParaView files beside results.h5 could not be written (above)" >&2
    STATUS=failed; FAILED=${FAILED:-export}
fi
if [ $ERC = 1 ]; then
    # nothing to export (e.g. a scene error before the handshake): say so in summary.json
    printf '{\n  "status": "%s",\n  "failed_process": "%s",\n  "wall_seconds": %s,\n  "log_complete": false,\n  "log_report": "no results: see %s"\n}\n' \
        "failed" "${FAILED:-export}" "$WALL" "$OUT/export.txt" > "$OUT/summary.json"
    echo "run.sh: export failed: no results (see the services' logs in $OUT)" >&2
    exit 1
fi
# A log the exporter finds incomplete (missing steps, no end message, a
# truncated file) is never an ok run, whatever the processes said.
if [ $ERC = 3 ] && [ "$STATUS" = ok ]; then
    STATUS=incomplete
    echo "run.sh: the log is incomplete (above): the run's record is not whole" >&2
fi
# Events that fail authentication (forged on the bus, or the file changed):
# the results are built from the authentic ones, the run is not ok.
if [ $ERC = 4 ] && [ "$STATUS" = ok ]; then
    STATUS=tampered
    echo "run.sh: the log holds events that fail authentication (above)" >&2
fi
CODES=""
for s in "${!CODE[@]}"; do CODES="$CODES $s=${CODE[$s]}"; done
/usr/bin/python3 "$IJ_ROOT/tools/figures.py" "$OUT/results.h5" --out "$OUT/figures" \
    --scene-dir "$(dirname "$SCENE")" --summary "$OUT/summary.json" --status "$STATUS" --wall "$WALL" \
    --failed "${FAILED:-}" --codes "$CODES" --log-complete $([ $ERC = 0 ] || [ $ERC = 5 ] && echo 1 || echo 0) >&2 ||
    echo "run.sh: figures failed (results.h5 is fine)" >&2
echo "icejam: $STATUS; results in $OUT" >&2
[ "$STATUS" = ok ] && exit 0
exit 1
