# Sourced by launch/run.sh, launch/bench_coupling.sh and the coupling tests.
#
# ij_logger_prio: prints the command prefix that lets lcm-logger run ahead of
# every other process on the machine, or nothing when this user may not raise
# a priority. Why: lcm-logger (LCM 1.3.1) subscribes with the default queue of
# 30 messages and cannot be told otherwise, so a logger kept off the CPU for
# some 20 ms on a busy 2-core machine drops the messages that arrive
# meanwhile, silently (seen once in CI: steps 57..62 of a clean run missing
# from the log while the services themselves lost nothing). Under SCHED_RR
# the logger is woken ahead of any normal process; it only copies messages to
# a queue and a file, so it cannot starve the services.
ij_logger_prio() {
    if chrt -r 10 true 2>/dev/null; then
        echo "chrt -r 10"
    elif nice -n -5 true 2>/dev/null; then
        echo "nice -n -5"
    fi
}
