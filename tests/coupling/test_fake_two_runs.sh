#!/usr/bin/env bash
# Two runs at once on one network (the worst case: same multicast group and
# port, which the launcher avoids with a namespace per run): each pair must
# complete with exactly the states of a run alone (checksums), ignoring the
# other run's messages by run_id (foreign counts > 0).
B=$1
source "$(dirname "$0")/netns.sh"
P=$B/tools/icejam-fakepeer
T=$(mktemp -d)
common="--steps 300 --sections 80 --resend 0.05"
# reference: run 1 alone
nice -n 5 $P --service dem --run-id 1 $common > "$T/ref.dem" & d=$!
nice -n 5 $P --service flow --run-id 1 $common > "$T/ref.flow" || fail "reference run failed"
wait $d || fail "reference dem failed"
# run 1 and run 2 (other scene hash too) together. Run 2 starts first and
# lasts much longer (1200 steps of >= 1 ms work), so run 1 (0.2 s
# alone) runs inside it even on a loaded machine: with equal runs, run 1
# could finish before run 2 sent anything, and the overlap check failed.
long="--steps 1200 --work-ms 1 --sections 80 --resend 0.05"
nice -n 5 $P --service dem --run-id 2 --hash 0xbeef $long > "$T/b.dem" & b1=$!
nice -n 5 $P --service flow --run-id 2 --hash 0xbeef $long > "$T/b.flow" & b2=$!
nice -n 5 $P --service dem --run-id 1 $common > "$T/a.dem" & a1=$!
nice -n 5 $P --service flow --run-id 1 $common > "$T/a.flow" || fail "run 1 flow failed"
wait $a1 || fail "run 1 dem failed"
wait $b1 || fail "run 2 dem failed"
wait $b2 || fail "run 2 flow failed"
for s in flow dem; do
    [ "$(awk '{print $3}' "$T/ref.$s")" = "$(awk '{print $3}' "$T/a.$s")" ] ||
        fail "run 1 $s saw other states when run 2 was running"
    f=$(sed -n 's/.*foreign \([0-9]*\).*/\1/p' "$T/a.$s")
    [ "${f:-0}" -gt 0 ] || fail "run 1 $s received no foreign message: the test did not overlap"
done
echo "run 1: $(cat "$T/a.flow")"
rm -rf "$T"
echo PASS
