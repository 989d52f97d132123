#!/usr/bin/env bash
# The run's logger (tools/icejam-logger), the part the other coupling tests do
# not reach:
# 1. a bad command line or an unwritable log: a message naming the option or
#    the file, a non-zero exit, no log left behind for a bad option;
# 2. a logger kept off the CPU while a coupled pair (icejam-fakepeer) runs
#    flat out: SIGSTOP for 1.5 s, then SIGCONT. The kernel's socket buffer
#    holds what arrives meanwhile; on SIGCONT LCM's receive thread hands it to
#    the subscription queue faster than the logger writes it (a flush per
#    event). With LCM's default queue of 30 messages (lcm-logger's) most of it
#    would be dropped silently; icejam-logger's queue of 100 000 must keep
#    every message: the export of the log must be complete (no gap in any
#    channel's steps). Tolerance: none, every message must be in the log.
B=$1
L=$B/tools/icejam-logger
T=$(mktemp -d)
fail() { echo "FAIL: $*"; rm -rf "$T"; exit 1; }
expect_error() {  # pattern args...: non-zero exit and the pattern on stderr
    local pat=$1; shift
    if "$L" "$@" > "$T/out" 2> "$T/err"; then fail "icejam-logger $*: exit 0"; fi
    grep -q -- "$pat" "$T/err" || { cat "$T/err"; fail "icejam-logger $*: no '$pat' in the message"; }
}
if [ "${IJ_TEST_NETNS:-0}" != 1 ]; then  # (the command-line part needs no network)
    expect_error "usage: icejam-logger" 
    expect_error "usage: icejam-logger" --bogus "$T/a.lcm"
    expect_error "usage: icejam-logger" "$T/a.lcm" "$T/b.lcm"
    expect_error "queue '0'" --queue 0 "$T/a.lcm"
    expect_error "queue 'many'" --queue many "$T/a.lcm"
    expect_error "queue '1e9'" --queue 1e9 "$T/a.lcm"
    [ -e "$T/a.lcm" ] && fail "a bad option left a log behind"
    expect_error "$T/no/such/dir/a.lcm" "$T/no/such/dir/a.lcm"
    echo "command line: clear errors, non-zero exits"
    rm -rf "$T"
fi
source "$(dirname "$0")/netns.sh"
T=$(mktemp -d)
P=$B/tools/icejam-fakepeer
start_logger "$T/burst.lcm"
kill -STOP "$LOGGER_PID"
$P --service dem --run-id 9 --steps 400 --sections 120 --scheme gauss-seidel --resend 0.02 > "$T/dem.out" &
d=$!
$P --service flow --run-id 9 --steps 400 --sections 120 --scheme gauss-seidel --resend 0.02 > "$T/flow.out" ||
    { kill -CONT "$LOGGER_PID"; fail "fake flow failed"; }
wait $d || { kill -CONT "$LOGGER_PID"; fail "fake dem failed"; }
sleep 1.5
kill -CONT "$LOGGER_PID"
stop_logger
"$B/tools/icejam-export" "$T/burst.lcm" "$T/burst.h5" > "$T/export" 2>&1 || {
    cat "$T/export"; fail "the log of a stalled logger is not complete"; }
echo "stalled 1.5 s during the run: export complete"
tail -n 3 "$T/export"
rm -rf "$T"
echo PASS
