# Sourced by launch/run.sh, launch/bench_coupling.sh and the coupling tests.
#
# ij_logger_prio: prints the command prefix that lets the run's logger
# (tools/icejam-logger) run ahead of every other process on the machine, or
# nothing when this user may not raise a priority. Why: messages reach the
# logger's LCM subscription queue only while its receive thread runs, and the
# queue drains only while its main thread runs. LCM 1.3.1's own lcm-logger
# keeps the default queue of 30 messages and cannot be told otherwise: kept off
# the CPU for some 20-70 ms on a busy 2-core machine it dropped messages
# silently (in CI: steps 57..62 of a clean run missing from the log; in a
# local suite run steps 41..54; the services themselves lost nothing). icejam-logger
# subscribes with a queue of 100 000 messages; under SCHED_RR it is also woken
# ahead of any normal process. It only copies messages to a file, so it cannot
# starve the services.
ij_logger_prio() {
    if chrt -r 10 true 2>/dev/null; then
        echo "chrt -r 10"
    elif nice -n -5 true 2>/dev/null; then
        echo "nice -n -5"
    fi
}
