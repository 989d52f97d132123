/* icejam-export RUN.lcm OUT.h5: an LCM log of a run -> the HDF5 results file
 * (names of DESIGN.md "Outputs", docs/outputs.md), and a verdict on whether
 * the log is complete: every step of every state channel present, and as many
 * messages as each service says (in its end message) it published.
 *
 * Two passes over the log: the first finds the run (its hello: scene, sections,
 * window, which services ran), the counts and the largest floe snapshot; the
 * second keeps the rows at the output interval and writes them. A log cut short
 * (killed run, partial last event) is reported, never a crash.
 *
 * Every event is authenticated with the run's key before it is read
 * (ij_auth.h): an event that fails (changed after the run, or forged on the
 * bus and recorded) is not used and is named in the report (channel, event
 * number, step), and the log is TAMPERED.
 *
 * Exit: 0 complete; 3 written but incomplete (missing steps, no end message,
 * truncated file); 4 written from the authentic events but the log holds
 * events that fail authentication (TAMPERED, also when incomplete); 5 the log
 * is complete and the results file written, but the tables (--csv) or
 * ParaView files (--paraview) are not; 1 nothing could be written. */
#include <limits.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include <lcm/eventlog.h>

#include "icejam_diag_t.h"
#include "icejam_end_t.h"
#include "icejam_floes_t.h"
#include "icejam_flow_state_t.h"
#include "icejam_hello_t.h"
#include "icejam_ice_state_t.h"
#include "icejam_iterate_t.h"
#include "icejam_schema.h"
#include "icejam_status_t.h"
#include "ij_auth.h"
#include "ij_channel.h"
#include "ij_couple.h"
#include "ij_eventlog.h"
#include "ij_h5.h"
#include "ij_log.h"
#include "ij_scene.h"
#include "paraview.h"
#include "tables.h"

enum { SV_FLOW, SV_DEM, SV_N };
static const char *const sv_name[SV_N] = {"flow", "dem"};

typedef struct {
    /* run */
    int have_hello;
    icejam_hello_t *hello;        /* first hello of the run */
    int64_t run_id;
    int present[SV_N];            /* hello seen from the service */
    icejam_end_t *end[SV_N];
    long foreign, bad, events;
    long trailing_bytes;          /* unreadable bytes at the end of the file */
    long file_bytes;              /* size of the log */
    char stop_why[256];           /* why reading stopped before the end ("" if it did not) */
    double last_status_time[SV_N];
    int last_status_state[SV_N];
    char last_status_text[SV_N][512];
    int nsteps, n, stride, nrows;
    double dt;
    /* which steps were seen (all steps, for completeness) */
    unsigned char *seen_flow;     /* [nsteps+2], step k+1 (k = -1..nsteps) */
    unsigned char *seen_ice;      /* [nsteps+1], step k+1 (k = -1..nsteps-1) */
    unsigned char *seen_diag;     /* [nsteps], step k */
    /* the windows (docs/protocol.md, flow_state_t.window): F(k).window and
       F(k).window_error by step (index k), and which steps a state is due at */
    int *win_len;
    double *win_err;
    unsigned char *due_flow, *due_ice, *due_diag; /* indexed as seen_* */
    int max_nf, max_npier, nsnap, npier_diag;
    int nsnap_seen;               /* distinct floe snapshots in the log */
    char flow_model[64];          /* the flow model the flow service's hello names */
    /* the first authentic state of each step: its bytes' hash and sender, so
       that a second, different one is reported (two senders of one run) */
    uint64_t *hash_flow, *hash_ice;   /* as seen_flow, seen_ice */
    uint64_t *from_flow, *from_ice;
    long nconflict;
    char conflict_text[512];
    /* authentication */
    ij_auth_key key;
    long nfail;                   /* events failing authentication (of this run) */
    long unauth;                  /* of them, without a trailer */
    struct fail_ev {
        long ev;
        char channel[32];
        int step;
        int64_t run_id;
        uint64_t sender;
        int none;
    } fail[64];
    int nfail_kept;
    long nfail_all;               /* before classification */
    uint64_t senders[16];         /* senders of authentic events of this run */
    int nsenders;
} run_info;

static int32_t peek_i32(const unsigned char *p)
{
    return (int32_t)((uint32_t)p[0] << 24 | (uint32_t)p[1] << 16 | (uint32_t)p[2] << 8 | p[3]);
}

/* Authenticate event number `evno`: 1 when it verifies (its length trimmed to
 * the message), 0 when not (pass 1 records it). */
static int verify_event(run_info *r, lcm_eventlog_event_t *ev, long evno, int pass,
                        ij_auth_from *sender)
{
    /* only the protocol's channels are read (LCM's own LCM_SELF_TEST, or
       anything else on the bus, is not the run's) */
    int known_channel = 0;
    for (int i = 0; i < 8; i++)
        known_channel |= strcmp(ev->channel, ij_couple_channel_names[i]) == 0;
    known_channel |= strcmp(ev->channel, IJ_CH_ITERATE) == 0;
    if (!known_channel)
        return 0;
    long plen = 0;
    ij_auth_from from;
    memset(&from, 0, sizeof from);
    int a = ij_auth_open(&r->key, ev->channel, ev->data, ev->datalen, &plen, &from);
    if (a == IJ_AUTH_OK) {
        ev->datalen = (int32_t)plen;
        if (sender)
            *sender = from;
        if (pass == 1) {
            int known = 0;
            for (int i = 0; i < r->nsenders; i++)
                known |= r->senders[i] == from.sender;
            if (!known && r->nsenders < 16)
                r->senders[r->nsenders++] = from.sender;
        }
        return 1;
    }
    if (pass == 1) {
        r->nfail_all++;
        if (r->nfail_kept < 64) {
            struct fail_ev *f = &r->fail[r->nfail_kept++];
            const unsigned char *d = ev->data;
            long n = ev->datalen - (a == IJ_AUTH_NONE ? 0 : IJ_AUTH_TRAILER);
            f->ev = evno;
            snprintf(f->channel, sizeof f->channel, "%s", ev->channel);
            f->step = n >= 20 ? peek_i32(d + 16) : 0;
            f->run_id = n >= 16 ? (int64_t)((uint64_t)peek_i32(d + 8) << 32 |
                                            (uint32_t)peek_i32(d + 12))
                                : 0;
            f->sender = from.sender;
            f->none = a == IJ_AUTH_NONE;
        }
    }
    return 0;
}

/* After pass 1: a failing event of another run id, from none of this run's
 * senders, is another run's (foreign); the others are this run's, tampered. */
static void classify_failures(run_info *r)
{
    int w = 0;
    long foreign = 0;
    for (int i = 0; i < r->nfail_kept; i++) {
        struct fail_ev *f = &r->fail[i];
        int ours = f->run_id == r->run_id;
        for (int k = 0; k < r->nsenders && !f->none; k++)
            ours |= r->senders[k] == f->sender;
        if (!ours) {
            foreign++;
            continue;
        }
        r->unauth += f->none;
        r->fail[w++] = *f;
    }
    /* beyond the 64 kept, counted as this run's */
    r->nfail = w + (r->nfail_all - r->nfail_kept);
    r->nfail_kept = w;
    r->foreign += foreign;
}


typedef struct {
    int rows;
    double *time;
    unsigned char *have;
    double *a[8];                 /* [rows * n] fields (at most 8) */
    double *b[5];                 /* [rows] scalars */
} series;

static int series_alloc(series *s, int rows, int n, int nf, int nb)
{
    memset(s, 0, sizeof *s);
    s->rows = rows;
    s->time = calloc((size_t)rows, sizeof(double));
    s->have = calloc((size_t)rows, 1);
    if (!s->time || !s->have)
        return -1;
    for (int f = 0; f < nf; f++) {
        s->a[f] = malloc(sizeof(double) * (size_t)rows * (size_t)n);
        if (!s->a[f])
            return -1;
        for (size_t i = 0; i < (size_t)rows * (size_t)n; i++)
            s->a[f][i] = NAN;
    }
    for (int f = 0; f < nb; f++) {
        s->b[f] = malloc(sizeof(double) * (size_t)rows);
        if (!s->b[f])
            return -1;
        for (int i = 0; i < rows; i++)
            s->b[f][i] = NAN;
    }
    return 0;
}

static void series_free(series *s)
{
    free(s->time);
    free(s->have);
    for (int f = 0; f < 8; f++)
        free(s->a[f]);
    for (int f = 0; f < 5; f++)
        free(s->b[f]);
}

static int service_index(const char *s)
{
    for (int i = 0; i < SV_N; i++)
        if (strcmp(s, sv_name[i]) == 0)
            return i;
    return -1;
}

/* Row of step (a state at time t_step) or -1 when not kept. */
static int row_of(const run_info *r, int tstep)
{
    if (tstep < 0 || tstep > r->nsteps || tstep % r->stride != 0)
        return -1;
    return tstep / r->stride;
}

/* The step a window from `step` ends at, from its state's end time t (the
 * windows are whole numbers of dt_couple; step + 1 for a time that is not). */
static int end_step(const run_info *r, int step, double t)
{
    const double e = t / r->dt;
    const long k = lround(e);
    return step >= 0 && k > step && k <= r->nsteps && fabs(e - (double)k) < 1e-6 ? (int)k
                                                                                 : step + 1;
}

/* Which steps a state is due at: the windows from the restart step (0 from
 * the start) follow each other by F(k).window; a missing F(k) leaves its
 * window unknown, taken as 1 (its states are then reported missing). */
static int restart_of(const run_info *r)
{
    const int k0 = r->hello->restart_step; /* the report's test: a hello's value, any number */
    return k0 > 0 && k0 <= r->nsteps ? k0 : 0;
}

static void due_steps(run_info *r)
{
    const int k0 = restart_of(r);
    if (k0 == 0) {
        r->due_flow[0] = r->due_flow[1] = 1; /* F(-1), F(0) */
        r->due_ice[0] = 1;                   /* I(-1) */
    } else {
        r->due_flow[k0 + 1] = 1;
        r->due_ice[k0] = 1; /* I(k0-1), published again at the restart */
    }
    for (int k = k0; k < r->nsteps; k += r->win_len[k] > 0 ? r->win_len[k] : 1) {
        r->due_ice[k + 1] = r->due_diag[k] = 1;
        r->due_flow[k + 1 + (r->win_len[k] > 0 ? r->win_len[k] : 1)] = 1;
    }
}

static long file_size(const char *path)
{
    struct stat st;
    return stat(path, &st) == 0 ? (long)st.st_size : -1;
}

/* ---- pass 1 ---- */

static int pass1(const char *path, run_info *r)
{
    lcm_eventlog_t *log = lcm_eventlog_create(path, "r");
    if (!log) {
        ij_error("cannot open LCM log '%s'", path);
        return -1;
    }
    lcm_eventlog_event_t *ev;
    long last_good = 0;
    char *log_why = r->stop_why;
    /* the hello comes first in a normal log, but take it wherever it is */
    while ((ev = ij_eventlog_next(log, log_why, sizeof r->stop_why))) {
        r->events++;
        last_good = ftell(log->f);
        if (!verify_event(r, ev, r->events, 1, NULL)) {
            lcm_eventlog_free_event(ev);
            continue;
        }
        if (strcmp(ev->channel, IJ_CH_HELLO) == 0) {
            icejam_hello_t *h = calloc(1, sizeof *h);
            if (h && icejam_hello_t_decode_checked(ev->data, ev->datalen, h, NULL, 0) >= 0) {
                if (strcmp(h->service, "flow") == 0 && !r->flow_model[0] &&
                    (!r->have_hello || h->run_id == r->run_id))
                    snprintf(r->flow_model, sizeof r->flow_model, "%s", h->flow_model);
                if (!r->have_hello) {
                    r->have_hello = 1;
                    r->hello = h;
                    r->run_id = h->run_id;
                    h = NULL;
                }
            } else {
                r->bad++;
                free(h); /* a failed checked decode leaves nothing to clean up */
                h = NULL;
            }
            if (h)
                icejam_hello_t_destroy(h);
        }
        lcm_eventlog_free_event(ev);
    }
    /* the reader stops at a partial event (having read past it): what follows
     * the last complete event is unreadable */
    long size = file_size(path);
    r->file_bytes = size;
    r->trailing_bytes = size > last_good ? size - last_good : 0;
    lcm_eventlog_destroy(log);
    if (!r->have_hello) {
        ij_error("'%s' (%ld events, %ld failing authentication) holds no authentic "
                 "ICEJAM_HELLO: not an icejam run log, one of another key, or cut before the "
                 "handshake",
                 path, r->events, r->nfail_all);
        return -1;
    }
    classify_failures(r);
    return 0;
}

static int setup(run_info *r, double output_interval)
{
    icejam_hello_t *h = r->hello;
    r->nsteps = h->nsteps;
    r->n = h->nsections;
    r->dt = h->dt_couple;
    double oi = output_interval > 0 ? output_interval : h->output_interval;
    /* in double until it is known to fit: a crafted hello's dt (1e-300, NaN)
     * must not overflow the conversion */
    double stride = oi > 0 ? floor(oi / r->dt + 0.5) : 1;
    r->stride = stride >= 1 && stride <= INT_MAX ? (int)stride : stride > INT_MAX ? INT_MAX : 1;
    r->nrows = r->nsteps / r->stride + 1;
    /* The hello's counts size every table: bound them by what a log of this
     * size can hold (the states of a row take at least 8 bytes a section),
     * so a crafted hello cannot make the exporter allocate gigabytes. */
    double table_bytes = ((double)r->nrows * (r->n + 10) * 8 * 24) + 3.0 * r->nsteps;
    double limit = 256.0 * 1048576 + 64.0 * (double)r->file_bytes;
    if (r->nsteps < 0 || r->n < 1 || !(r->dt > 0) || table_bytes > limit) {
        ij_error("the log's hello claims %d windows of %g s and %d sections (%.3g MB of "
                 "tables) in a log of %ld bytes: not a log icejam wrote",
                 h->nsteps, h->dt_couple, h->nsections, table_bytes / 1e6, r->file_bytes);
        return -1;
    }
    r->seen_flow = calloc((size_t)r->nsteps + 2, 1);
    r->seen_ice = calloc((size_t)r->nsteps + 2, 1);
    r->seen_diag = calloc((size_t)r->nsteps + 2, 1);
    r->win_len = calloc((size_t)r->nsteps + 2, sizeof(int));
    r->win_err = calloc((size_t)r->nsteps + 2, sizeof(double));
    r->due_flow = calloc((size_t)r->nsteps + 2, 1);
    r->due_ice = calloc((size_t)r->nsteps + 2, 1);
    r->due_diag = calloc((size_t)r->nsteps + 2, 1);
    r->hash_flow = calloc((size_t)r->nsteps + 2, sizeof(uint64_t));
    r->hash_ice = calloc((size_t)r->nsteps + 2, sizeof(uint64_t));
    r->from_flow = calloc((size_t)r->nsteps + 2, sizeof(uint64_t));
    r->from_ice = calloc((size_t)r->nsteps + 2, sizeof(uint64_t));
    if (!r->win_len || !r->win_err || !r->due_flow || !r->due_ice || !r->due_diag)
        return 0;
    return r->seen_flow && r->seen_ice && r->seen_diag && r->hash_flow && r->hash_ice &&
                   r->from_flow && r->from_ice
               ? 0
               : -1;
}

/* A state of `step` on `channel`: the first one's hash and sender are kept
 * (hash 0: none yet); a later one with other bytes is a conflict. */
static void same_state(run_info *r, const char *channel, int step, uint64_t *hash,
                       uint64_t *sender, const lcm_eventlog_event_t *ev, const ij_auth_from *from)
{
    uint64_t h = ij_fnv1a(IJ_FNV_OFFSET, ev->data, (size_t)ev->datalen) | 1;
    if (*hash == 0) {
        *hash = h;
        *sender = from->sender;
        return;
    }
    if (*hash == h)
        return;
    if (r->nconflict++ == 0)
        snprintf(r->conflict_text, sizeof r->conflict_text,
                 "two different %s for step %d, from senders %016llx and %016llx (the first "
                 "one is exported)",
                 channel, step, (unsigned long long)*sender, (unsigned long long)from->sender);
}

/* ---- report ---- */

static void missing_ranges(const unsigned char *seen, int n, int offset, char *out, size_t outsize,
                           int *nmiss)
{
    size_t used = 0;
    *nmiss = 0;
    out[0] = 0;
    int shown = 0;
    for (int i = 0; i < n;) {
        if (seen[i]) {
            i++;
            continue;
        }
        int j = i;
        while (j + 1 < n && !seen[j + 1])
            j++;
        *nmiss += j - i + 1;
        if (shown < 6 && used < outsize - 40) {
            if (i == j)
                used += (size_t)snprintf(out + used, outsize - used, "%s%d", shown ? ", " : "",
                                         i + offset);
            else
                used += (size_t)snprintf(out + used, outsize - used, "%s%d..%d", shown ? ", " : "",
                                         i + offset, j + offset);
            shown++;
        } else if (shown == 6 && used < outsize - 8) {
            used += (size_t)snprintf(out + used, outsize - used, ", ...");
            shown++;
        }
        i = j + 1;
    }
}

static int count_of(const icejam_end_t *e, const char *ch)
{
    for (int i = 0; i < e->nchannels; i++)
        if (strcmp(e->channel[i], ch) == 0)
            return e->count[i];
    return -1;
}

static int count_seen(const unsigned char *s, int n)
{
    int k = 0;
    for (int i = 0; i < n; i++)
        k += s[i] != 0;
    return k;
}

/* Builds the report; returns 1 when complete. */
static int report(const run_info *r, char *out, size_t outsize)
{
    size_t u = 0;
    int complete = 1;
#define ADD(...) u += (size_t)snprintf(out + u, u < outsize ? outsize - u : 0, __VA_ARGS__)
    ADD("run %lld, scene '%s', %d windows of %g s, %d sections; %ld events",
        (long long)r->run_id, r->hello->scene_name, r->nsteps, r->dt, r->n, r->events);
    struct {
        int sv;
        const char *what, *ch;
        const unsigned char *seen;
        int n, offset;
    } chk[3] = {/* coupled: F(-1) (open water, for the pack) .. F(N); alone: F(0) .. F(N) */
                {SV_FLOW, "flow states", IJ_CH_FLOW, r->seen_flow + (r->present[SV_DEM] ? 0 : 1),
                 r->nsteps + (r->present[SV_DEM] ? 2 : 1), r->present[SV_DEM] ? -1 : 0},
                {SV_DEM, "ice states", IJ_CH_ICE, r->seen_ice, r->nsteps + 1, -1},
                {SV_DEM, "diagnostics", IJ_CH_DIAG, r->seen_diag, r->nsteps, 0}};
    const int k0 = r->hello->restart_step;
    if (k0 > 0 && k0 <= r->nsteps) {
        /* restarted at window k0 (docs/protocol.md): F(k0) .. F(N), I(k0-1) .. I(N-1),
         * diagnostics k0 .. N-1 */
        ADD("\n  restarted from a checkpoint at window %d (t = %g s)", k0, k0 * r->dt);
        chk[0].seen = r->seen_flow + k0 + 1, chk[0].n = r->nsteps - k0 + 1, chk[0].offset = k0;
        chk[1].seen = r->seen_ice + k0, chk[1].n = r->nsteps - k0 + 1, chk[1].offset = k0 - 1;
        chk[2].seen = r->seen_diag + k0, chk[2].n = r->nsteps - k0, chk[2].offset = k0;
    }
    /* a step no window starts or ends at has no state: counted as neither
       due nor missing */
    const unsigned char *due[3] = {r->due_flow + (chk[0].seen - r->seen_flow),
                                   r->due_ice + (chk[1].seen - r->seen_ice),
                                   r->due_diag + (chk[2].seen - r->seen_diag)};
    unsigned char *eff = malloc((size_t)r->nsteps + 2);
    for (int c = 0; c < 3 && eff; c++) {
        if (!r->present[chk[c].sv])
            continue;
        char miss[256];
        int nmiss, ndue = 0;
        for (int i = 0; i < chk[c].n; i++) {
            eff[i] = chk[c].seen[i] || !due[c][i];
            ndue += due[c][i] != 0;
        }
        missing_ranges(eff, chk[c].n, chk[c].offset, miss, sizeof miss, &nmiss);
        ADD("\n  %s: %d of %d steps", chk[c].what, ndue - nmiss, ndue);
        if (nmiss) {
            complete = 0;
            ADD(", MISSING steps %s", miss);
        }
        const icejam_end_t *e = r->end[chk[c].sv];
        if (e) {
            int pub = count_of(e, chk[c].ch);
            int got = count_seen(chk[c].seen, chk[c].n);
            if (pub >= 0 && pub != got) {
                complete = 0;
                ADD("; %s says it published %d, the log holds %d", sv_name[chk[c].sv], pub, got);
            }
        }
    }
    free(eff);
    if (r->present[SV_DEM] && r->end[SV_DEM]) {
        int pub = count_of(r->end[SV_DEM], IJ_CH_FLOES);
        ADD("\n  floe snapshots: %d", r->nsnap_seen);
        if (pub >= 0 && pub != r->nsnap_seen) {
            complete = 0;
            ADD(", MISSING: dem published %d", pub);
        }
    }
    for (int s = 0; s < SV_N; s++) {
        if (!r->present[s])
            continue;
        const icejam_end_t *e = r->end[s];
        if (!e) {
            complete = 0;
            ADD("\n  %s: NO END MESSAGE: the log is truncated (process killed or logger stopped "
                "early); last status at t = %g s%s%s",
                sv_name[s], r->last_status_time[s], r->last_status_text[s][0] ? ": " : "",
                r->last_status_text[s]);
        } else {
            ADD("\n  %s: ended %s at step %d (t = %g s), wall %.2f s, waiting %.2f s, endpoint "
                "%.3f s, %d resends, %d duplicates, %d foreign, %d rejected, %d unauthenticated, "
                "%d forged, %d replayed",
                sv_name[s], e->ok ? "ok" : "FAILED", e->step, e->time, e->wall_seconds,
                e->wait_seconds, e->couple_seconds, e->resends, e->duplicates, e->foreign,
                e->rejected, e->unauthenticated, e->forged, e->replayed);
            if (!e->ok) {
                complete = 0;
                ADD(": %s", e->text);
            }
        }
    }
    if (r->trailing_bytes > 0) {
        complete = 0;
        ADD("\n  the file ends with %ld unreadable bytes (%s)", r->trailing_bytes,
            r->stop_why[0] ? r->stop_why : "a partial last event: truncated write");
    }
    if (r->foreign)
        ADD("\n  %ld messages of other runs ignored", r->foreign);
    if (r->bad)
        ADD("\n  %ld messages failed to decode", r->bad);
    if (r->nconflict) {
        complete = 0;
        ADD("\n  %ld CONFLICTING states (two processes with this run's key and id): %s",
            r->nconflict, r->conflict_text);
    }
    if (r->nfail) {
        ADD("\n  %ld events of this run FAIL AUTHENTICATION (changed after the run, or forged "
            "on the bus; not used)%s:",
            r->nfail, r->unauth ? ", some without any authentication" : "");
        for (int i = 0; i < r->nfail_kept && i < 10; i++)
            ADD("\n    event %ld on %s (step %d)%s", r->fail[i].ev, r->fail[i].channel,
                r->fail[i].step, r->fail[i].none ? ": no authentication" : "");
        if (r->nfail > 10)
            ADD("\n    ...");
    }
    ADD("\nlog %s%s", complete ? "COMPLETE" : "INCOMPLETE", r->nfail ? ", TAMPERED" : "");
#undef ADD
    return complete;
}

/* ---- the tables kept from the log (pass 2) ---- */

typedef struct {
    series fl, ic;                /* flow (6 fields, 5 books), ice rows */
    /* diagnostics rows: the decoded rows and their pier arrays */
    ij_h5_diag_row *dg;
    unsigned char *dg_have;
    double *pforce, *pmom;        /* [rows*npier*3], [rows*npier] */
    int npier;                    /* -1 until the first diagnostics */
    double barrier_off;           /* diag_t.barrier_removed_at (NaN: never) */
    int barrier_why;
    /* floe snapshots (appended to the file as they come) */
    int nsnap, snap_nf, snap_npier, last_snap_step;
    double *snap_times;
    double *pier_pos, *pier_r;
    double *fbuf;                 /* [snap_nf*18] padded rows of one snapshot */
    int *nbuf;                    /* [snap_nf] its contact counts */
    /* implicit windows: from the flow's accepting iterate of window k, its
       evaluations (iteration + 1; 0: not in the log) and residual */
    int *it_n;                    /* [nsteps] */
    double *it_res;               /* [nsteps] */
    int nwin;
} tables;

static int tables_alloc(tables *t, int rows, int n, int nsteps)
{
    memset(t, 0, sizeof *t);
    t->nwin = nsteps;
    t->it_n = calloc((size_t)nsteps + 1, sizeof(int));
    t->it_res = malloc(sizeof(double) * ((size_t)nsteps + 1));
    if (!t->it_n || !t->it_res) {
        ij_error("out of memory");
        return -1;
    }
    for (int k = 0; k <= nsteps; k++) t->it_res[k] = NAN;
    t->npier = -1;
    t->barrier_off = NAN;
    t->snap_nf = -1;
    t->last_snap_step = -1000000;
    t->dg = calloc((size_t)rows + 1, sizeof *t->dg);
    t->dg_have = calloc((size_t)rows + 1, 1);
    if (series_alloc(&t->fl, rows, n, 6, 5) || series_alloc(&t->ic, rows, n, IJ_ICE_NFIELDS, 0) ||
        !t->dg || !t->dg_have) {
        ij_error("out of memory");
        return -1;
    }
    return 0;
}

static void tables_free(tables *t)
{
    series_free(&t->fl);
    series_free(&t->ic);
    free(t->dg);
    free(t->dg_have);
    free(t->it_n);
    free(t->it_res);
    free(t->pforce);
    free(t->pmom);
    free(t->snap_times);
    free(t->pier_pos);
    free(t->pier_r);
    free(t->fbuf);
    free(t->nbuf);
}

/* ---- pass 2: one handler per channel ---- */

static void on_hello(run_info *r, const lcm_eventlog_event_t *ev)
{
    icejam_hello_t m;
    if (icejam_hello_t_decode_checked(ev->data, ev->datalen, &m, NULL, 0) < 0)
        return;
    if (m.run_id == r->run_id) {
        int s = service_index(m.service);
        if (s >= 0)
            r->present[s] = 1;
    } else
        r->foreign++;
    icejam_hello_t_decode_cleanup(&m);
}

static void on_flow(run_info *r, tables *t, const lcm_eventlog_event_t *ev,
                    const ij_auth_from *from)
{
    icejam_flow_state_t m;
    if (icejam_flow_state_t_decode_checked(ev->data, ev->datalen, &m, NULL, 0) < 0) {
        r->bad++;
        return;
    }
    const int n = r->n;
    if (m.run_id != r->run_id)
        r->foreign++;
    else if (m.n == n && m.step >= -1 && m.step <= r->nsteps) {
        r->present[SV_FLOW] = 1;
        r->seen_flow[m.step + 1] = 1;
        if (m.step >= 0 && m.step < r->nsteps && !r->win_len[m.step] && m.window >= 1 &&
            m.window <= r->nsteps - m.step)
            r->win_len[m.step] = m.window;
        if (m.step >= 0)
            r->win_err[m.step] = m.window_error;
        same_state(r, IJ_CH_FLOW, m.step, r->hash_flow + m.step + 1, r->from_flow + m.step + 1,
                   ev, from);
        int row = row_of(r, m.step);
        if (row >= 0 && !t->fl.have[row]) {
            t->fl.have[row] = 1;
            t->fl.time[row] = m.time;
            double *src[6] = {m.stage, m.discharge, m.velocity, m.porous_force, m.slope,
                              m.shear_force};
            for (int f = 0; f < 6; f++)
                memcpy(t->fl.a[f] + (size_t)row * n, src[f], sizeof(double) * n);
            double b[5] = {m.water_volume, m.inflow_volume, m.outflow_volume, m.momentum,
                           m.ice_impulse};
            for (int f = 0; f < 5; f++)
                t->fl.b[f][row] = b[f];
        }
    }
    icejam_flow_state_t_decode_cleanup(&m);
}

static void on_ice(run_info *r, tables *t, const lcm_eventlog_event_t *ev,
                   const ij_auth_from *from)
{
    icejam_ice_state_t m;
    if (icejam_ice_state_t_decode_checked(ev->data, ev->datalen, &m, NULL, 0) < 0) {
        r->bad++;
        return;
    }
    const int n = r->n;
    if (m.run_id != r->run_id)
        r->foreign++;
    else if (m.n == n && m.step >= -1 && m.step < r->nsteps) {
        r->present[SV_DEM] = 1;
        r->seen_ice[m.step + 1] = 1;
        same_state(r, IJ_CH_ICE, m.step, r->hash_ice + m.step + 1, r->from_ice + m.step + 1, ev,
                   from);
        int row = row_of(r, end_step(r, m.step, m.time));
        if (row >= 0 && !t->ic.have[row]) {
            t->ic.have[row] = 1;
            t->ic.time[row] = m.time;
            double *src[IJ_ICE_NFIELDS];
            ij_ice_msg_fields(&m, src);
            for (int f = 0; f < IJ_ICE_NFIELDS; f++)
                memcpy(t->ic.a[f] + (size_t)row * n, src[f], sizeof(double) * n);
        }
    }
    icejam_ice_state_t_decode_cleanup(&m);
}

/* The row of diagnostics of window k as the results file holds it. */
static void diag_row_of(const icejam_diag_t *m, ij_h5_diag_row *d)
{
    d->time = m->time;
    const double *v[IJ_H5_NFORCE] = {m->f_piers,     m->f_bed,    m->f_barrier,
                                     m->f_drag,      m->f_porous, m->f_pressure,
                                     m->f_gravity_buoyancy, m->momentum_rate, m->residual};
    for (int k = 0; k < IJ_H5_NFORCE; k++)
        memcpy(d->force[k], v[k], sizeof(double) * 3);
    memcpy(d->momentum, m->momentum, sizeof(double) * 3);
    const double e[IJ_H5_NENERGY] = {m->kinetic,          m->potential,          m->elastic,
                                     m->dissipated_normal, m->dissipated_friction, m->fluid_work,
                                     m->energy_inflow,     m->energy_outflow,     m->energy_error};
    memcpy(d->energy, e, sizeof e);
    d->nfloes = m->nfloes;
    d->ncontacts = m->ncontacts;
    d->entered = m->entered;
    d->left = m->left;
    d->substeps = m->substeps;
    d->max_overlap = m->max_overlap;
}

static void on_diag(run_info *r, tables *t, const lcm_eventlog_event_t *ev)
{
    icejam_diag_t m;
    if (icejam_diag_t_decode_checked(ev->data, ev->datalen, &m, NULL, 0) < 0) {
        r->bad++;
        return;
    }
    if (m.run_id != r->run_id)
        r->foreign++;
    else if (m.step >= 0 && m.step < r->nsteps) {
        r->seen_diag[m.step] = 1;
        if (m.barrier_removed_at >= 0 && isnan(t->barrier_off)) {
            t->barrier_off = m.barrier_removed_at;
            t->barrier_why = m.barrier_release;
        }
        int row = row_of(r, end_step(r, m.step, m.time));
        if (t->npier < 0) {
            t->npier = m.npier;
            size_t np1 = (size_t)r->nrows * (size_t)(m.npier ? m.npier : 1);
            t->pforce = malloc(sizeof(double) * np1 * 3);
            t->pmom = malloc(sizeof(double) * np1);
            if (!t->pforce || !t->pmom) {
                t->npier = -2; /* out of memory: the diagnostics are not kept */
                r->bad++;
            }
        }
        if (row >= 0 && !t->dg_have[row] && m.npier == t->npier) {
            t->dg_have[row] = 1;
            diag_row_of(&m, &t->dg[row]);
            for (int p = 0; p < t->npier; p++) {
                memcpy(t->pforce + ((size_t)row * t->npier + p) * 3, m.pier_force[p],
                       sizeof(double) * 3);
                t->pmom[(size_t)row * t->npier + p] = m.pier_moment[p];
            }
        }
    }
    icejam_diag_t_decode_cleanup(&m);
}

/* A snapshot is appended to the file at once. The first fixes the row size;
 * later ones with more floes are cut (reported), fewer are padded with NaN. */
static void on_floes(run_info *r, tables *t, ij_h5 *h, const lcm_eventlog_event_t *ev)
{
    icejam_floes_t m;
    if (icejam_floes_t_decode_checked(ev->data, ev->datalen, &m, NULL, 0) < 0) {
        r->bad++;
        return;
    }
    if (m.run_id != r->run_id)
        r->foreign++;
    else if (m.step > t->last_snap_step) {
        t->last_snap_step = m.step;
        r->nsnap_seen++;
        if (t->snap_nf < 0) {
            t->snap_nf = m.nf;
            t->snap_npier = m.npier;
            t->pier_pos = malloc(sizeof(double) * 3 * (size_t)(m.npier + 1));
            t->pier_r = malloc(sizeof(double) * (size_t)(m.npier + 1));
            t->fbuf = malloc(sizeof(double) * 18 * (size_t)(m.nf + 1));
            t->nbuf = malloc(sizeof(int) * (size_t)(m.nf + 1));
            for (int p = 0; p < m.npier && t->pier_pos && t->pier_r; p++) {
                memcpy(t->pier_pos + 3 * p, m.pier_position[p], sizeof(double) * 3);
                t->pier_r[p] = m.pier_radius[p];
            }
        }
        if (m.nf > t->snap_nf)
            ij_warn("snapshot at t = %g s has %d floes, the first had %d: extra floes not exported",
                    m.time, m.nf, t->snap_nf);
        const int nf = t->snap_nf;
        double *pos = t->fbuf, *ori = pos + 3 * (size_t)nf, *r1 = ori + 4 * (size_t)nf,
               *r2 = r1 + nf, *vel = r2 + nf, *om = vel + 3 * (size_t)nf, *fc = om + 3 * (size_t)nf;
        double *snap_times = realloc(t->snap_times, sizeof(double) * (size_t)(t->nsnap + 1));
        if (t->fbuf && t->nbuf && snap_times) {
            t->snap_times = snap_times;
            for (int k = 0; k < nf; k++) {
                for (int j = 0; j < 3; j++)
                    pos[3 * k + j] = k < m.nf ? m.position[k][j] : NAN;
                for (int j = 0; j < 4; j++)
                    ori[4 * k + j] = k < m.nf ? m.orientation[k][j] : NAN;
                for (int j = 0; j < 3; j++) {
                    vel[3 * k + j] = k < m.nf ? m.velocity[k][j] : NAN;
                    om[3 * k + j] = k < m.nf ? m.angular_velocity[k][j] : NAN;
                    fc[3 * k + j] = k < m.nf ? m.contact_force[k][j] : NAN;
                }
                r1[k] = k < m.nf ? m.r1[k] : NAN;
                r2[k] = k < m.nf ? m.r2[k] : NAN;
                t->nbuf[k] = k < m.nf ? m.contacts[k] : 0;
            }
            ij_h5_floes_row fr = {.time = m.time, .nf = nf, .pos = pos, .quat = ori, .r1 = r1,
                                  .r2 = r2, .vel = vel, .omega = om, .fcontact = fc,
                                  .ncontact = t->nbuf};
            ij_h5_append_floes(h, &fr);
            t->snap_times[t->nsnap++] = m.time;
        }
    }
    icejam_floes_t_decode_cleanup(&m);
}

/* The flow's decision accepting window k: its evaluations and residual. */
static void on_iterate(run_info *r, tables *t, const lcm_eventlog_event_t *ev)
{
    icejam_iterate_t m;
    if (icejam_iterate_t_decode_checked(ev->data, ev->datalen, &m, NULL, 0) < 0) {
        r->bad++;
        return;
    }
    if (m.run_id != r->run_id)
        r->foreign++;
    else if (strcmp(m.service, "flow") == 0 && m.decision == IJ_ITER_ACCEPT && m.step >= 0 &&
             m.step < t->nwin && m.iteration >= 0) {
        t->it_n[m.step] = m.iteration + 1;
        t->it_res[m.step] = m.residual;
    }
    icejam_iterate_t_decode_cleanup(&m);
}

/* /coupling: a row per window of the run whose ice state the log holds; an explicit
 * scheme evaluates each window once and computes no residual (NaN). */
static void on_status(run_info *r, const lcm_eventlog_event_t *ev)
{
    icejam_status_t m;
    if (icejam_status_t_decode_checked(ev->data, ev->datalen, &m, NULL, 0) < 0)
        return;
    int s = service_index(m.service);
    if (m.run_id == r->run_id && s >= 0) {
        r->last_status_time[s] = m.time;
        r->last_status_state[s] = m.state;
        snprintf(r->last_status_text[s], sizeof r->last_status_text[s], "%s", m.text);
    }
    icejam_status_t_decode_cleanup(&m);
}

static void on_end(run_info *r, const lcm_eventlog_event_t *ev)
{
    icejam_end_t *m = calloc(1, sizeof *m);
    if (m && icejam_end_t_decode_checked(ev->data, ev->datalen, m, NULL, 0) >= 0) {
        int s = service_index(m->service);
        if (m->run_id == r->run_id && s >= 0 && !r->end[s]) {
            r->end[s] = m;
            m = NULL;
        }
        if (m)
            icejam_end_t_destroy(m);
    } else {
        free(m);
        r->bad++;
    }
}

static void pass2(const char *path, run_info *r, tables *t, ij_h5 *h)
{
    lcm_eventlog_t *log = lcm_eventlog_create(path, "r");
    lcm_eventlog_event_t *ev;
    long evno = 0;
    ij_auth_from from;
    while (log && (ev = ij_eventlog_next(log, NULL, 0))) { /* pass 1 said why it stops */
        if (!verify_event(r, ev, ++evno, 2, &from)) {
            lcm_eventlog_free_event(ev);
            continue;
        }
        const char *ch = ev->channel;
        if (strcmp(ch, IJ_CH_HELLO) == 0)
            on_hello(r, ev);
        else if (strcmp(ch, IJ_CH_FLOW) == 0)
            on_flow(r, t, ev, &from);
        else if (strcmp(ch, IJ_CH_ICE) == 0)
            on_ice(r, t, ev, &from);
        else if (strcmp(ch, IJ_CH_DIAG) == 0)
            on_diag(r, t, ev);
        else if (strcmp(ch, IJ_CH_FLOES) == 0)
            on_floes(r, t, h, ev);
        else if (strcmp(ch, IJ_CH_STATUS) == 0)
            on_status(r, ev);
        else if (strcmp(ch, IJ_CH_END) == 0)
            on_end(r, ev);
        else if (strcmp(ch, IJ_CH_ITERATE) == 0)
            on_iterate(r, t, ev);
        lcm_eventlog_free_event(ev);
    }
    if (log)
        lcm_eventlog_destroy(log);
}

/* ---- writing the results file ---- */

/* The scene of the run (--scene, checked against the hello's hash by main)
 * and its channel: the channel's whole geometry when it builds to the run's
 * section count; -1 otherwise (the hello's sections are written). */
static int build_run_channel(const icejam_hello_t *hh, const ij_scene *sc, ij_channel *ch)
{
    if (!sc) {
        ij_warn("no --scene: /sections from the hello only (no profiles), /structure from the "
                "snapshots (no heights)");
        return -1;
    }
    if (ij_channel_build(sc, ch) != 0)
        return -1;
    if (ch->n != hh->nsections) {
        ij_channel_free(ch);
        return -1;
    }
    return 0;
}

/* --scene: the run's scene file, refused when its hash is not the one the
 * run's hello carries (the hello carries the hash, not the text). */
static int load_run_scene(const char *path, const icejam_hello_t *hh, ij_scene *sc)
{
    if (ij_scene_load(sc, path) != 0) {
        ij_scene_free(sc);
        ij_error("--scene '%s': cannot load it (above)", path);
        return -1;
    }
    if ((int64_t)sc->hash != hh->scene_hash) {
        ij_error("--scene '%s': hash %016llx, the run's scene has %016llx: not the scene of "
                 "this run",
                 path, (unsigned long long)sc->hash, (unsigned long long)hh->scene_hash);
        ij_scene_free(sc);
        return -1;
    }
    return 0;
}

static int write_sections(ij_h5 *h, const icejam_hello_t *hh, const ij_channel *ch)
{
    if (ch)
        return ij_h5_write_sections(h, ch);
    size_t dn = (size_t)hh->nsections;
    return ij_h5_write(h, "/sections/chainage", hh->chainage, 1, &dn) ||
                   ij_h5_write(h, "/sections/z_bed", hh->z_bed, 1, &dn) ||
                   ij_h5_write(h, "/sections/width", hh->width, 1, &dn) ||
                   ij_h5_write(h, "/sections/y_left", hh->y_left, 1, &dn) ||
                   ij_h5_write(h, "/sections/y_right", hh->y_right, 1, &dn)
               ? -1
               : 0;
}

static int write_flow(ij_h5 *h, const run_info *r, series *fl)
{
    const int n = r->n;
    const icejam_hello_t *hh = r->hello;
    int rc = 0;
    for (int row = 0; row < fl->rows && rc == 0; row++) {
        if (!fl->have[row])
            continue;
        size_t o = (size_t)row * n;
        ij_flow_sections v = {n,          fl->a[0] + o, fl->a[1] + o, fl->a[2] + o,
                              fl->a[3] + o, fl->a[5] + o, fl->a[4] + o};
        ij_flow_book b = {fl->b[0][row], fl->b[1][row], fl->b[2][row], fl->b[3][row],
                          fl->b[4][row]};
        rc = ij_h5_append_flow(h, fl->time[row], &v, &b) ||
             ij_h5_append_gauges(h, hh->chainage, n, hh->ngauges,
                                 (const char *const *)hh->gauge_name, hh->gauge_chainage,
                                 v.stage, v.discharge);
    }
    return rc ? -1 : 0;
}

static int write_ice(ij_h5 *h, const run_info *r, series *ic)
{
    ij_ice_sections v;
    if (ij_ice_sections_alloc(&v, r->n) != 0)
        return -1;
    double *dst[IJ_ICE_NFIELDS];
    ij_ice_sections_fields(&v, dst);
    int rc = 0;
    for (int row = 0; row < ic->rows && rc == 0; row++) {
        if (!ic->have[row])
            continue;
        for (int f = 0; f < IJ_ICE_NFIELDS; f++)
            memcpy(dst[f], ic->a[f] + (size_t)row * r->n, sizeof(double) * r->n);
        rc = ij_h5_append_ice(h, ic->time[row], &v);
    }
    ij_ice_sections_free(&v);
    return rc;
}

static int write_diag(ij_h5 *h, const run_info *r, tables *t, const ij_scene *sc,
                      const ij_channel *ch)
{
    int rc = 0;
    for (int row = 0; row < r->nrows && rc == 0 && t->npier >= 0; row++) {
        if (!t->dg_have[row])
            continue;
        ij_h5_diag_row *d = &t->dg[row];
        d->npier = t->npier;
        d->pier_force = t->pforce + (size_t)row * t->npier * 3;
        d->pier_moment = t->pmom + (size_t)row * t->npier;
        rc = ij_h5_append_diag(h, d);
    }
    if (rc == 0 && sc) /* the piers of the scene, with their heights */
        rc = ij_h5_write_structure(h, sc, ch);
    else if (rc == 0 && t->snap_npier > 0 && t->pier_pos && t->pier_r) {
        size_t d2[2] = {(size_t)t->snap_npier, 3}, d1 = (size_t)t->snap_npier;
        rc = ij_h5_write(h, "/structure/pier_position", t->pier_pos, 2, d2) ||
             ij_h5_write(h, "/structure/pier_radius", t->pier_r, 1, &d1);
    }
    return rc ? -1 : 0;
}

/* /coupling: one row per window the flow announced (F(k).window), with the
 * estimate F(k + W) carried for it. */
/* /coupling: one row per window of the run (the chain of windows the flow
 * announced): its end, its length, the error estimate of the adaptive
 * window (docs/model.md), and, for the implicit scheme (one base window
 * each), the evaluations it took and its final residual (1 and NaN for the
 * explicit schemes) */
static int write_windows(ij_h5 *h, const run_info *r, const tables *t)
{
    const int implicit = r->hello->scheme == IJ_SCHEME_IMPLICIT;
    const int k0 = restart_of(r);
    int rc = 0;
    for (int k = k0; k < r->nsteps && rc == 0 && r->win_len[k] > 0; k += r->win_len[k]) {
        const int e = k + r->win_len[k];
        const int64_t n = implicit ? t->it_n[e - 1] : 1;
        const double res = implicit ? t->it_res[e - 1] : NAN;
        rc = ij_h5_append_window(h, e * r->dt, r->win_len[k] * r->dt,
                                 r->seen_flow[e + 1] ? r->win_err[e] : NAN) ||
             ij_h5_append_int(h, "/coupling/iterations", &n, 0, NULL) ||
             ij_h5_append(h, "/coupling/residual", &res, 0, NULL);
    }
    return rc ? -1 : 0;
}

/* The verdict and the services' end messages, as attributes. */
static int write_run_attrs(ij_h5 *h, const run_info *r, const tables *t, const char *rep,
                           int complete)
{
    char idbuf[32];
    snprintf(idbuf, sizeof idbuf, "%lld", (long long)r->run_id);
    int rc = ij_h5_attr_string(h, "/", "run_id", idbuf);
    rc |= ij_h5_attr_string(h, "/", "log_report", rep);
    rc |= ij_h5_attr_int(h, "/", "log_complete", complete);
    rc |= ij_h5_attr_int(h, "/", "log_authentic", r->nfail == 0);
    rc |= ij_h5_attr_double(h, "/", "dt_couple", r->dt);
    rc |= ij_h5_attr_int(h, "/", "nsteps", r->nsteps);
    if (r->present[SV_DEM]) {
        static const char *const why[4] = {"none", "equilibrium", "remove_at", "max_wait"};
        rc |= ij_h5_attr_double(h, "/", "barrier_removed_at", t->barrier_off);
        rc |= ij_h5_attr_string(h, "/", "barrier_release",
                                t->barrier_why >= 0 && t->barrier_why < 4 ? why[t->barrier_why]
                                                                          : "unknown");
    }
    for (int s = 0; s < SV_N; s++) {
        if (!r->present[s])
            continue;
        char grp[64];
        snprintf(grp, sizeof grp, "/run/%s", sv_name[s]);
        const icejam_end_t *e = r->end[s];
        rc |= ij_h5_attr_int(h, grp, "ended", e != NULL);
        if (!e)
            continue;
        rc |= ij_h5_attr_int(h, grp, "ok", e->ok);
        rc |= ij_h5_attr_string(h, grp, "text", e->text);
        rc |= ij_h5_attr_int(h, grp, "last_step", e->step);
        rc |= ij_h5_attr_double(h, grp, "wall_seconds", e->wall_seconds);
        rc |= ij_h5_attr_double(h, grp, "wait_seconds", e->wait_seconds);
        rc |= ij_h5_attr_double(h, grp, "couple_seconds", e->couple_seconds);
        rc |= ij_h5_attr_int(h, grp, "resends", e->resends);
        rc |= ij_h5_attr_int(h, grp, "duplicates", e->duplicates);
        for (int i = 0; i < e->nchannels; i++) {
            char an[96];
            snprintf(an, sizeof an, "published_%s", e->channel[i]);
            rc |= ij_h5_attr_int(h, grp, an, e->count[i]);
        }
    }
    return rc ? -1 : 0;
}

/* ---- options ---- */

#define MAX_PROFILE_TIMES 64

typedef struct {
    const char *in, *out;
    double output_interval;
    int quiet;
    const char *csv_dir;          /* --csv DIR */
    const char *vtk_dir;          /* --paraview DIR */
    const char *keyfile;          /* --key FILE */
    const char *scene_path;       /* --scene S.yaml */
    double ptimes[MAX_PROFILE_TIMES];
    int nptimes;                  /* --profile-times T1,T2,... */
} options;

static void usage(void)
{
    fprintf(stderr,
            "usage: icejam-export RUN.lcm OUT.h5 [--key FILE] [--scene S.yaml] [--output-interval S]\n"
            "                     [--quiet] [--csv DIR] [--profile-times T1,T2,...] [--paraview DIR]\n"
            "       icejam-export RESULTS.h5 [--csv DIR [--profile-times ...]] [--paraview DIR]\n"
            "  writes the results file of a run from its LCM log and says whether the\n"
            "  log is complete and authentic. --key: the run's key (default: env\n"
            "  IJ_KEY_FILE, else run.key beside the log). --scene: the run's scene file,\n"
            "  checked against the log's scene hash, kept in /scene.\n"
            "  Exit 0 complete, 3 incomplete (file written), 4 events failing\n"
            "  authentication (TAMPERED; file written from the others), 5 results\n"
            "  written but not the tables, 1 error.\n"
            "  --csv DIR: the tables (gauges.csv, piers.csv, profiles.csv) of the results\n"
            "  file into DIR; --profile-times: the times of the profiles (s; default the\n"
            "  first and last flow rows). --paraview DIR: floes_KKKKKK.vtp per snapshot,\n"
            "  floes.pvd (the time series), bed.vtp, banks.vtp, piers.vtp. With a results\n"
            "  file alone: only the tables and ParaView files.\n");
}

/* "T1,T2,..." (s) into o->ptimes. */
static int parse_times(const char *v, options *o)
{
    const char *p = v;
    o->nptimes = 0;
    while (*p) {
        char *end = NULL;
        double t = strtod(p, &end);
        if (end == p || !isfinite(t) || (*end && *end != ',') || o->nptimes == MAX_PROFILE_TIMES) {
            ij_error("--profile-times '%s': give up to %d times in seconds, separated by commas "
                     "(e.g. 0,60,120)",
                     v, MAX_PROFILE_TIMES);
            return -1;
        }
        o->ptimes[o->nptimes++] = t;
        p = *end ? end + 1 : end;
    }
    if (o->nptimes == 0) {
        ij_error("--profile-times needs at least one time (s)");
        return -1;
    }
    return 0;
}

static int ends_with(const char *s, const char *tail)
{
    size_t a = strlen(s), b = strlen(tail);
    return a >= b && strcmp(s + a - b, tail) == 0;
}

/* 0: run; 1: exit 1 (message printed); 2: exit 0 (help). */
static int parse_options(int argc, char **argv, options *o)
{
    memset(o, 0, sizeof *o);
    for (int i = 1; i < argc; i++) {
        if (strcmp(argv[i], "--output-interval") == 0) {
            char *end = NULL;
            const char *v = i + 1 < argc ? argv[++i] : "";
            o->output_interval = strtod(v, &end);
            if (!*v || *end || !(o->output_interval > 0 && o->output_interval < 1e9)) {
                ij_error("--output-interval '%s': give a time in seconds, > 0", v);
                usage();
                return 1;
            }
        } else if (strcmp(argv[i], "--quiet") == 0)
            o->quiet = 1;
        else if (strcmp(argv[i], "--key") == 0 || strcmp(argv[i], "--scene") == 0) {
            if (i + 1 >= argc) {
                ij_error("%s needs a file", argv[i]);
                usage();
                return 1;
            }
            if (strcmp(argv[i], "--key") == 0)
                o->keyfile = argv[++i];
            else
                o->scene_path = argv[++i];
        } else if (strcmp(argv[i], "--csv") == 0 || strcmp(argv[i], "--paraview") == 0) {
            if (i + 1 >= argc) {
                ij_error("%s needs a folder", argv[i]);
                return 1;
            }
            if (argv[i][2] == 'c')
                o->csv_dir = argv[++i];
            else
                o->vtk_dir = argv[++i];
        } else if (strcmp(argv[i], "--profile-times") == 0) {
            const char *v = i + 1 < argc ? argv[++i] : "";
            if (parse_times(v, o) != 0)
                return 1;
        }
        else if (strcmp(argv[i], "-h") == 0 || strcmp(argv[i], "--help") == 0) {
            usage();
            return 2;
        } else if (argv[i][0] == '-') {
            ij_error("unknown option '%s'", argv[i]);
            usage();
            return 1;
        } else if (!o->in)
            o->in = argv[i];
        else if (!o->out)
            o->out = argv[i];
        else {
            usage();
            return 1;
        }
    }
    if (o->in && !o->out && (o->csv_dir || o->vtk_dir) && ends_with(o->in, ".h5"))
        return 0; /* the tables of an existing results file */
    if (!o->in || !o->out) {
        usage();
        return 1;
    }
    return 0;
}

static void run_info_free(run_info *r)
{
    for (int s = 0; s < SV_N; s++)
        if (r->end[s])
            icejam_end_t_destroy(r->end[s]);
    if (r->hello)
        icejam_hello_t_destroy(r->hello);
    free(r->seen_flow);
    free(r->seen_ice);
    free(r->seen_diag);
    free(r->win_len);
    free(r->win_err);
    free(r->due_flow);
    free(r->due_ice);
    free(r->due_diag);
    free(r->hash_flow);
    free(r->hash_ice);
    free(r->from_flow);
    free(r->from_ice);
}

/* The run's key: --key, else IJ_KEY_FILE, else run.key beside the log (where
 * the launcher keeps it). */
static int load_key(const options *o, run_info *r)
{
    char keybuf[4096];
    const char *keyfile = ij_auth_key_path(o->keyfile);
    if (!keyfile) {
        snprintf(keybuf, sizeof keybuf, "%s", o->in);
        char *slash = strrchr(keybuf, '/');
        if (slash)
            snprintf(slash + 1, sizeof keybuf - (size_t)(slash + 1 - keybuf), "run.key");
        else
            snprintf(keybuf, sizeof keybuf, "run.key");
        struct stat kst;
        if (stat(keybuf, &kst) == 0)
            keyfile = keybuf;
    }
    if (!keyfile) {
        ij_error("%s: no key to authenticate the log with: give --key FILE (the run's key; "
                 "launch/run.sh keeps it as run.key beside run.lcm)",
                 o->in);
        return -1;
    }
    char kwhy[512];
    if (ij_auth_key_load(keyfile, &r->key, kwhy, sizeof kwhy) != 0) {
        ij_error("%s", kwhy);
        return -1;
    }
    return 0;
}

/* The flow model the run's flow service said it ran (its hello). */
static const char *flow_model_of(const run_info *r)
{
    if (!r->present[SV_FLOW])
        return "";
    return r->flow_model[0] ? r->flow_model : "unknown: the flow's hello names none";
}

/* Writes OUT.h5 from the tables; 0, or -1 when the file is not whole. */
static int write_results(ij_h5 *h, run_info *r, tables *t, const ij_scene *sc, char *rep,
                         size_t repsize, int *complete)
{
    ij_channel ch;
    int have_ch = build_run_channel(r->hello, sc, &ch) == 0;
    ij_provenance pv = {"icejam-export", flow_model_of(r), r->hello->scene_path,
                        (uint64_t)r->hello->scene_hash, sc ? sc->seed : 0, NULL};
    ij_provenance_log(&pv);
    int rc = ij_h5_provenance(h, &pv);
    if (!sc)
        rc |= ij_h5_attr_string(h, "/", "seed", "unknown: no --scene");
    rc |= write_sections(h, r->hello, have_ch ? &ch : NULL);
    if (r->present[SV_FLOW])
        rc |= write_flow(h, r, &t->fl);
    if (r->present[SV_DEM])
        rc |= write_ice(h, r, &t->ic) ||
              write_diag(h, r, t, have_ch ? sc : NULL, have_ch ? &ch : NULL);
    due_steps(r);
    if (r->present[SV_FLOW] && r->present[SV_DEM])
        rc |= write_windows(h, r, t);
    *complete = report(r, rep, repsize);
    rc |= write_run_attrs(h, r, t, rep, *complete);
    if (have_ch)
        ij_channel_free(&ch);
    return rc ? -1 : 0;
}

/* --csv and --paraview from a results file. */
static int write_tables(const char *h5, const options *o)
{
    int rc = 0;
    if (o->csv_dir && tables_write_csv(h5, o->csv_dir, o->ptimes, o->nptimes) != 0)
        rc = -1;
    if (o->vtk_dir && paraview_write(h5, o->vtk_dir) != 0)
        rc = -1;
    return rc;
}

int main(int argc, char **argv)
{
    ij_log_set_program("icejam-export");
    ij_set_command_line(argc, argv);
    options o;
    int prc = parse_options(argc, argv, &o);
    if (prc)
        return prc == 2 ? 0 : 1;

    if (!o.out) /* the tables of an existing results file */
        return write_tables(o.in, &o) == 0 ? 0 : 1;

    run_info r;
    memset(&r, 0, sizeof r);
    if (load_key(&o, &r) != 0 || pass1(o.in, &r) != 0 || setup(&r, o.output_interval) != 0) {
        run_info_free(&r);
        return 1;
    }
    ij_scene sc;
    memset(&sc, 0, sizeof sc);
    const int have_sc = o.scene_path != NULL;
    if (have_sc && load_run_scene(o.scene_path, r.hello, &sc) != 0) {
        run_info_free(&r);
        return 1;
    }
    tables t;
    if (tables_alloc(&t, r.nrows, r.n, r.nsteps) != 0) {
        if (have_sc)
            ij_scene_free(&sc);
        run_info_free(&r);
        return 1;
    }
    /* The hello carries the scene's hash, not its text (docs/protocol.md):
     * the text in /scene comes from --scene. */
    ij_h5 *h = ij_h5_create(o.out, have_sc && sc.text ? sc.text : r.hello->scene_text);
    if (!h) {
        tables_free(&t);
        if (have_sc)
            ij_scene_free(&sc);
        run_info_free(&r);
        return 1;
    }
    pass2(o.in, &r, &t, h);
    char rep[8192];
    int complete = 0;
    int wrc = write_results(h, &r, &t, have_sc ? &sc : NULL, rep, sizeof rep, &complete);
    if (have_sc)
        ij_scene_free(&sc);
    if (ij_h5_close(h) != 0 || wrc != 0) {
        ij_error("writing %s failed", o.out);
        tables_free(&t);
        run_info_free(&r);
        return 1;
    }
    if (!o.quiet || !complete)
        printf("icejam-export: %s -> %s\n%s\n", o.in, o.out, rep);
    const long nfail = r.nfail;
    tables_free(&t);
    run_info_free(&r);
    if (write_tables(o.out, &o) != 0) {
        ij_error("the tables or ParaView files could not be written (above): %s is whole", o.out);
        return nfail ? 4 : complete ? 5 : 3;
    }
    return nfail ? 4 : complete ? 0 : 3;
}
