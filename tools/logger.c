/* icejam-logger: records every LCM message of the bus into an LCM event log
 * (the format of lcm-logger, read by icejam-export and lcm-logplayer).
 *
 *   icejam-logger [--lcm-url URL] [--queue N] FILE
 *
 * Why not lcm-logger: LCM 1.3.1's lcm-logger subscribes with the default
 * subscription queue of 30 messages and has no option to change it, so a
 * logger kept off the CPU for some tens of milliseconds on a busy machine
 * drops the messages that arrive meanwhile, silently (docs/protocol.md,
 * "The logger"). This one subscribes to every channel with a queue of
 * --queue messages (default 100 000: minutes of a coupled run), counts what
 * it wrote, and flushes the file after each event, so a run that fails (or a
 * logger that is killed) loses none of what was already recorded. SIGINT or
 * SIGTERM: the messages already received are written, then it exits 0.
 * A message it cannot write stops it with an error naming the file. */
#include <errno.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <lcm/eventlog.h>
#include <lcm/lcm.h>

#include "ij_log.h"

typedef struct {
    lcm_eventlog_t *log;
    const char *path;
    long long n;
    int failed;
} logger;

static volatile sig_atomic_t stop_flag = 0;
static void on_sig(int sig)
{
    (void)sig;
    stop_flag = 1;
}

static void on_msg(const lcm_recv_buf_t *rb, const char *ch, void *u)
{
    logger *L = u;
    if (L->failed) return;
    lcm_eventlog_event_t ev;
    ev.eventnum = L->n;
    ev.timestamp = rb->recv_utime;
    ev.channellen = (int32_t)strlen(ch);
    ev.datalen = (int32_t)rb->data_size;
    ev.channel = (char *)ch;
    ev.data = rb->data;
    if (lcm_eventlog_write_event(L->log, &ev) != 0 || fflush(L->log->f) != 0) {
        ij_error("icejam-logger: cannot write message %lld (channel %s) to '%s': %s", L->n, ch, L->path,
                 strerror(errno));
        L->failed = 1;
        return;
    }
    L->n++;
}

int main(int argc, char **argv)
{
    const char *url = NULL, *path = NULL;
    long queue = 100000;
    for (int i = 1; i < argc; i++) {
        if (strncmp(argv[i], "--lcm-url=", 10) == 0)
            url = argv[i] + 10;
        else if (strcmp(argv[i], "--lcm-url") == 0 && i + 1 < argc)
            url = argv[++i];
        else if (strcmp(argv[i], "--queue") == 0 && i + 1 < argc) {
            char *end;
            queue = strtol(argv[++i], &end, 10);
            if (*end || queue < 1 || queue > 100000000) {
                ij_error("icejam-logger: --queue '%s': a number of messages from 1 to 1e8", argv[i]);
                return 2;
            }
        } else if (argv[i][0] == '-' || path) {
            fprintf(stderr, "usage: icejam-logger [--lcm-url URL] [--queue N] FILE\n");
            return 2;
        } else
            path = argv[i];
    }
    if (!path) {
        fprintf(stderr, "usage: icejam-logger [--lcm-url URL] [--queue N] FILE\n");
        return 2;
    }
    logger L = {.path = path};
    L.log = lcm_eventlog_create(path, "w");
    if (!L.log) {
        ij_error("icejam-logger: cannot create the log '%s': %s", path, strerror(errno));
        return 1;
    }
    lcm_t *lcm = lcm_create(url);
    if (!lcm) {
        ij_error("icejam-logger: cannot open LCM '%s'", url ? url : "(default)");
        lcm_eventlog_destroy(L.log);
        return 1;
    }
    lcm_subscription_t *sub = lcm_subscribe(lcm, ".*", on_msg, &L);
    if (!sub || lcm_subscription_set_queue_capacity(sub, (int)queue) != 0) {
        ij_error("icejam-logger: cannot subscribe to every channel with a queue of %ld messages", queue);
        lcm_destroy(lcm);
        lcm_eventlog_destroy(L.log);
        return 1;
    }
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_sig;
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
    while (!stop_flag && !L.failed) lcm_handle_timeout(lcm, 100);
    /* what is already queued is written before the exit (one message per call) */
    while (!L.failed && lcm_handle_timeout(lcm, 0) > 0) {
    }
    lcm_unsubscribe(lcm, sub);
    lcm_destroy(lcm);
    lcm_eventlog_destroy(L.log);
    return L.failed ? 1 : 0;
}
