#!/usr/bin/env bash
# A partner killed mid-run (SIGKILL at window 40): the other side must exit
# non-zero within silent_limit (2 s) + one heartbeat + margin, with an error
# naming the partner, the step and the time; the log up to then must be
# readable and icejam-export must report the truncation (exit 3), not crash.
B=$1
source "$(dirname "$0")/netns.sh"
P=$B/tools/icejam-fakepeer
T=$(mktemp -d)
start_logger "$T/run.lcm"
nice -n 5 $P --service dem --run-id 9 --steps 400 --sections 50 --silent 2 --work-ms 2 --die-at 40 \
    > /dev/null 2>&1 &
d=$!
t0=$(date +%s.%N)
nice -n 5 $P --service flow --run-id 9 --steps 400 --sections 50 --silent 2 --work-ms 2 > "$T/flow.out" 2> "$T/flow.err"
rc=$?
t1=$(date +%s.%N)
wait $d
stop_logger
cat "$T/flow.err"
[ $rc != 0 ] || fail "flow exited 0 although its partner was killed"
el=$(awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.3f", b - a }')
# 2 s limit + 0.5 s heartbeat + 40 windows of work + scheduling slack
awk -v e="$el" 'BEGIN { exit !(e < 5.0) }' || fail "flow took $el s to notice the dead partner"
grep -q "partner 'dem' silent" "$T/flow.err" || fail "error does not name the partner"
grep -q "step 4[01]" "$T/flow.err" || fail "error does not name the step"
grep -q "t = 4" "$T/flow.err" || fail "error does not name the time"
$B/tools/icejam-export "$T/run.lcm" "$T/run.h5" > "$T/export.txt"
erc=$?
cat "$T/export.txt"
[ $erc = 3 ] || fail "export exit $erc, want 3 (incomplete)"
grep -q "dem: NO END MESSAGE" "$T/export.txt" || fail "export does not report the missing end"
grep -q "flow: ended FAILED" "$T/export.txt" || fail "export does not report the flow's failure"
/usr/bin/python3 - "$T/run.h5" <<'PY' || fail "the partial results are not readable"
import sys, h5py
f = h5py.File(sys.argv[1], "r")
n = f["flow/time"].shape[0]
assert 40 <= n <= 43, n           # states up to the kill, nothing after
assert f["ice/time"].shape[0] >= 40
print("partial results: %d flow rows" % n)
PY
# a truncated file (the last event cut in half) is reported, not crashed on
sz=$(stat -c %s "$T/run.lcm")
head -c $((sz - 100)) "$T/run.lcm" > "$T/cut.lcm"
$B/tools/icejam-export "$T/cut.lcm" "$T/cut.h5" > "$T/cut.txt"
[ $? = 3 ] || fail "export of a cut log should exit 3"
grep -q "unreadable bytes" "$T/cut.txt" || fail "cut log not reported: $(cat "$T/cut.txt")"
rm -rf "$T"
echo PASS
