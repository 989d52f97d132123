#!/usr/bin/env bash
# The README's quick coupled case as a user runs it: launch/scenes/
# coupled_short.yaml (300 floes onto 5 piers, 40 s) whole, both real
# services over udpm in a private network namespace: both exit 0, the log is
# complete and its balances close (check_run.py: water books, impulse water
# <-> ice each window, ice momentum, the floes load the piers). A shipped
# scene that a model refuses part way is a broken example.
B=$1
HERE=$(cd "$(dirname "$0")" && pwd)
ROOT=$(cd "$HERE/../.." && pwd)
source "$HERE/netns.sh"
T=$(mktemp -d)
run short "$ROOT/launch/scenes/coupled_short.yaml" 131
/usr/bin/python3 "$HERE/check_run.py" balance "$T/short.h5" gauss-seidel || fail "coupled_short: balances"
rm -rf "$T"
echo PASS
