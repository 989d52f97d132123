/* The coupling endpoint (ij_couple.h; protocol in docs/protocol.md).
 *
 * Design notes:
 *  - One LCM handler for every subscribed channel decodes by hand (not the
 *    generated *_subscribe), because the generated stubs drop a message that
 *    fails to decode without a word; here it is counted and reported.
 *  - Protocol reactions happen in the handler (answer a hello, re-publish a
 *    requested state, answer an end), the blocking calls only pump LCM and
 *    watch the clocks. So two endpoints sharing one memq:// lcm_t in one
 *    thread (unit tests) work like two processes.
 *  - lcm_handle_timeout() of LCM 1.3.1 dispatches at most one message per call,
 *    so every wait loops on it and re-checks its condition after each message.
 *  - A process receives its own publications: every message that could come
 *    from either side carries `service`, and our own are skipped. Each side
 *    subscribes only to the partner's state channel.
 *  - Every datagram is sealed on the way out (publish_sealed: the message and
 *    the ij_auth.h trailer) and authenticated on the way in (authenticate),
 *    before the validator and the decoder see it.
 *  - The heartbeat thread only publishes ICEJAM_STATUS (lcm_publish is
 *    thread-safe); the progress fields it reads are guarded by a mutex. */
#include "ij_couple.h"

#include <errno.h>
#include <math.h>
#include <pthread.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <lcm/lcm.h>

#include "icejam_end_t.h"
#include "icejam_flow_state_t.h"
#include "icejam_hello_t.h"
#include "icejam_ice_state_t.h"
#include "icejam_iterate_t.h"
#include "icejam_request_t.h"
#include "icejam_schema.h"
#include "icejam_status_t.h"
#include "ij_auth.h"
#include "ij_channel.h"
#include "ij_log.h"
#include "ij_scene.h"

const char *const ij_couple_channel_names[8] = {
    IJ_CH_HELLO, IJ_CH_FLOW, IJ_CH_ICE, IJ_CH_DIAG,
    IJ_CH_FLOES, IJ_CH_STATUS, IJ_CH_REQUEST, IJ_CH_END};
enum { CH_HELLO, CH_FLOW, CH_ICE, CH_DIAG, CH_FLOES, CH_STATUS, CH_REQUEST, CH_END, CH_N };
/* The implicit scheme's channel: not one of the 8 of the end message's
 * counts (a run of the other schemes never uses it). */
enum { CH_ITER = CH_N, CH_ALL };

/* A channel's name, CH_ITER's included. */
static const char *chname(int ch) { return ch == CH_ITER ? IJ_CH_ITERATE : ij_couple_channel_names[ch]; }

/* message types in the hello: 8, and iterate_t with the implicit scheme */
#define NTYPES 9

/* A publication kept for re-sending. */
typedef struct {
    int valid;
    int step;
    int iteration;      /* of an iterate (CH_ITER); 0 otherwise */
    int sends;          /* attempts so far (drives the deterministic drop pattern) */
    double t_pub;       /* wall time of the last publication */
    int len;
    void *buf;
} sent_slot;

/* What was received for a step of the partner's state: the bytes' hash and
 * who sent them, so that two different states for one step are caught. */
#define SEEN_RING 64
typedef struct {
    int valid;
    int step;
    uint64_t hash;
    ij_auth_from from;
} seen_slot;

/* A partner state held until consumed. */
typedef struct {
    int valid;
    int step;
    void *msg;          /* icejam_flow_state_t* or icejam_ice_state_t* */
} recv_slot;

struct ij_couple {
    lcm_t *lcm;
    int own_lcm;
    char service[16], partner[16];
    int has_partner;
    int my_ch, partner_ch;          /* CH_FLOW / CH_ICE */
    int64_t run_id;
    ij_couple_opts o;               /* copy; pointers stay the caller's */
    char err[1024];
    int quiet;

    /* handshake */
    icejam_hello_t hello;           /* our hello (arrays owned here) */
    int hello_sends;
    int got_hello, partner_ready, sent_ready, handshake_done;
    int mismatch;                   /* handshake failed: text in err */

    /* authentication */
    ij_auth_ctx auth;
    ij_replay replay;
    seen_slot seen[SEEN_RING];
    int conflict;                   /* two senders, two states for one step: text in err */

    /* rings */
    sent_slot sent[IJ_COUPLE_RING];
    sent_slot sent_diag[IJ_COUPLE_RING]; /* the DEM's diagnostics, re-sent on request */
    sent_slot sent_floes[IJ_COUPLE_RING]; /* the DEM's floe snapshots, the same */
    unsigned char *diag_seen;       /* flow side: [nsteps], diag(k) received */
    unsigned char *floes_seen;      /* flow side: [nsteps + 1], snapshot of step k at k + 1 */
    long snap_every;                /* windows between snapshots (0: none), as the DEM's */
    int *win_len;                   /* flow side: [nsteps + 1], the window announced in F(k)
                                       (0: no window starts at k) */
    int flow_window;                /* DEM side: window of the flow state handed out last */
    double flow_window_error;       /* and its error estimate */
    double deadline;                /* wall time a wait_for ends at even with the partner
                                       heard (0: none; the diagnostics' wait) */
    recv_slot recvd[IJ_COUPLE_RING];
    /* implicit windows: the iterates this side published (re-sent on
     * request), the partner's latest one not yet handed out, the (step,
     * iteration) handed out last and the one waited for, and the FNV-1a of
     * the bytes of each key's iterate (two different ones: a conflict) */
    sent_slot sent_iter[IJ_COUPLE_RING];
    int iter_sends;
    icejam_iterate_t *iter_held;
    long long iter_held_key, iter_consumed, iter_want;
    uint64_t iter_held_hash, iter_consumed_hash;
    int consumed;                   /* highest partner step handed out (-2: none) */
    int ice_checkpoint;             /* checkpoint flag of the ice state handed out last */
    int last_sent_step;
    double last_time;

    /* end */
    int end_sent;
    void *end_buf;
    int end_len, end_sends;
    int got_partner_end;
    int request_sends;

    /* partner health */
    double t_open;
    double last_heard;              /* wall time of the last message from the partner */
    int partner_failed;
    char partner_text[512];

    /* fault injection */
    double drop;
    uint64_t drop_seed;

    ij_couple_stats st;

    /* heartbeat */
    pthread_t hb_thread;
    int hb_running;
    pthread_mutex_t mu;
    pthread_cond_t cv;
    int hb_stop;
    int progress_step;
    double progress_time;
    double heartbeat;

    lcm_subscription_t *subs[CH_ALL];
    int nsubs;
};

/* ---- small helpers ---- */

static int cfail(ij_couple *c, int code, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));
static int cfail(ij_couple *c, int code, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(c->err, sizeof c->err, fmt, ap);
    va_end(ap);
    ij_error("%s", c->err);
    return code;
}

static int ring_index(int step)
{
    int r = step % IJ_COUPLE_RING;
    return r < 0 ? r + IJ_COUPLE_RING : r;
}

static uint64_t splitmix64(uint64_t x)
{
    x += 0x9E3779B97F4A7C15ULL;
    x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ULL;
    x = (x ^ (x >> 27)) * 0x94D049BB133111EBULL;
    return x ^ (x >> 31);
}

/* Deterministic fault injection: whether attempt `attempt` of message
 * (channel, step) from this service is dropped. Depends on nothing but the
 * seed and the message identity, so a run with loss is repeatable. */
static int drop_this(const ij_couple *c, int ch, int step, int attempt)
{
    if (c->drop <= 0.0)
        return 0;
    uint64_t h = c->drop_seed;
    h = splitmix64(h ^ ij_fnv1a(IJ_FNV_OFFSET, c->service, strlen(c->service)));
    h = splitmix64(h ^ (uint64_t)(ch + 1));
    h = splitmix64(h ^ (uint64_t)(int64_t)step);
    h = splitmix64(h ^ (uint64_t)attempt);
    double u = (double)(h >> 11) * 0x1.0p-53;
    return u < c->drop;
}

/* Seal (ij_auth.h: the message, then its trailer with a fresh sequence
 * number and the MAC) and publish. Every datagram of the endpoint goes
 * through here; a re-send is sealed again (a new sequence number). */
static int publish_sealed(ij_couple *c, int ch, const void *buf, int len)
{
    int slen;
    unsigned char *sealed = ij_auth_seal(&c->auth, chname(ch), buf, len, &slen);
    if (!sealed)
        return -1;
    int rc = lcm_publish(c->lcm, chname(ch), sealed, (unsigned)slen);
    free(sealed);
    return rc;
}

/* Publish pre-encoded bytes; applies the fault injection to every channel
 * but the heartbeat. */
static int publish_raw(ij_couple *c, int ch, const void *buf, int len, int step, int attempt)
{
    if (ch != CH_STATUS && drop_this(c, ch, step, attempt)) {
        c->st.dropped++;
        return 0;
    }
    if (publish_sealed(c, ch, buf, len) != 0)
        return cfail(c, IJ_COUPLE_EFAIL, "coupling: %s: publishing on %s failed (step %d)",
                     c->service, chname(ch), step);
    return 0;
}

typedef int (*enc_size_fn)(const void *);
typedef int (*enc_fn)(void *, int, int, const void *);

static int encode_alloc(const void *msg, enc_size_fn size, enc_fn enc, void **buf, int *len)
{
    int n = size(msg);
    void *b = malloc((size_t)n);
    if (!b)
        return -1;
    if (enc(b, 0, n, msg) != n) {
        free(b);
        return -1;
    }
    *buf = b;
    *len = n;
    return 0;
}

#define ENCODE(T, msg, buf, len)                                                 \
    encode_alloc((msg), (enc_size_fn)T##_encoded_size, (enc_fn)T##_encode, (buf), (len))

/* ---- hello ---- */

static const char *const type_names[NTYPES] = {
    "icejam.hello_t", "icejam.flow_state_t", "icejam.ice_state_t", "icejam.diag_t",
    "icejam.floes_t", "icejam.status_t", "icejam.request_t", "icejam.end_t", "icejam.iterate_t"};

static void type_hashes(int64_t *h)
{
    h[0] = __icejam_hello_t_get_hash();
    h[1] = __icejam_flow_state_t_get_hash();
    h[2] = __icejam_ice_state_t_get_hash();
    h[3] = __icejam_diag_t_get_hash();
    h[4] = __icejam_floes_t_get_hash();
    h[5] = __icejam_status_t_get_hash();
    h[6] = __icejam_request_t_get_hash();
    h[7] = __icejam_end_t_get_hash();
    h[8] = __icejam_iterate_t_get_hash();
}

static int ntypes(const ij_couple_opts *o) { return o->scheme == IJ_SCHEME_IMPLICIT ? NTYPES : NTYPES - 1; }

static char *dupstr(const char *s) { return strdup(s ? s : ""); }

static double *dup_or_nan(const double *src, int n)
{
    double *d = malloc(sizeof(double) * (size_t)(n > 0 ? n : 1));
    if (!d)
        return NULL;
    for (int i = 0; i < n; i++)
        d[i] = src ? src[i] : NAN;
    return d;
}

static int build_hello(ij_couple *c)
{
    icejam_hello_t *h = &c->hello;
    const ij_couple_opts *o = &c->o;
    memset(h, 0, sizeof *h);
    h->run_id = c->run_id;
    h->step = -1;
    h->time = 0.0;
    h->service = dupstr(c->service);
    h->partner = dupstr(c->partner);
    h->scene_hash = (int64_t)o->scene_hash;
    h->scene_name = dupstr(o->scene_name);
    /* Not broadcast: the scene's text and where it lives stay with the
     * services, which read the file themselves; the hash (of the text and the
     * files it names) says whether both read the same. The fields stay in
     * hello_t, empty, and the file's base name is kept for the messages. */
    const char *base = o->scene_path ? strrchr(o->scene_path, '/') : NULL;
    h->scene_path = dupstr(base ? base + 1 : o->scene_path);
    h->scene_text = dupstr("");
    h->flow_model = dupstr(o->flow_model ? o->flow_model : "");
    h->scheme = (int8_t)o->scheme;
    h->dt_couple = o->dt_couple;
    h->output_interval = o->output_interval;
    h->snapshot_interval = o->snapshot_interval;
    h->nsteps = o->nsteps;
    h->restart_step = o->restart_step;
    h->ntypes = ntypes(o);
    h->type_name = calloc(NTYPES, sizeof(char *));
    h->fingerprint = calloc(NTYPES, sizeof(int64_t));
    if (!h->type_name || !h->fingerprint)
        return -1;
    for (int i = 0; i < h->ntypes; i++)
        h->type_name[i] = dupstr(type_names[i]);
    type_hashes(h->fingerprint);
    int n = o->nsections;
    const ij_channel *ch = o->channel;
    h->nsections = n;
    h->chainage = dup_or_nan(ch ? ch->x : o->chainage, n);
    h->z_bed = dup_or_nan(ch ? ch->z_bed : o->z_bed, n);
    h->width = dup_or_nan(ch ? ch->width : o->width, n);
    h->y_left = dup_or_nan(o->y_left, n);
    h->y_right = dup_or_nan(o->y_right, n);
    if (!h->chainage || !h->z_bed || !h->width || !h->y_left || !h->y_right)
        return -1;
    if (ch && ch->n == n && ch->np > 1) {
        /* profile points run in increasing y: first = right bank, last = left */
        for (int i = 0; i < n; i++) {
            h->y_right[i] = ch->py[(size_t)i * ch->np];
            h->y_left[i] = ch->py[(size_t)i * ch->np + ch->np - 1];
        }
    }
    const ij_scene *sc = o->scene;
    int ng = sc ? sc->ngauges : o->ngauges;
    h->ngauges = ng;
    h->gauge_name = calloc((size_t)(ng > 0 ? ng : 1), sizeof(char *));
    h->gauge_chainage = dup_or_nan(sc ? NULL : o->gauge_chainage, ng);
    if (!h->gauge_name || !h->gauge_chainage)
        return -1;
    for (int i = 0; i < ng; i++) {
        if (sc) {
            h->gauge_name[i] = dupstr(sc->gauges[i].name);
            h->gauge_chainage[i] = sc->gauges[i].chainage;
        } else {
            h->gauge_name[i] = dupstr(o->gauge_name ? o->gauge_name[i] : "");
        }
    }
    return 0;
}

static void free_hello(icejam_hello_t *h)
{
    free(h->service);
    free(h->partner);
    free(h->scene_name);
    free(h->scene_path);
    free(h->flow_model);
    free(h->scene_text);
    if (h->type_name)
        for (int i = 0; i < h->ntypes; i++)
            free(h->type_name[i]);
    free(h->type_name);
    free(h->fingerprint);
    free(h->chainage);
    free(h->z_bed);
    free(h->width);
    free(h->y_left);
    free(h->y_right);
    if (h->gauge_name)
        for (int i = 0; i < h->ngauges; i++)
            free(h->gauge_name[i]);
    free(h->gauge_name);
    free(h->gauge_chainage);
    memset(h, 0, sizeof *h);
}

static int send_hello(ij_couple *c)
{
    c->hello.ready = (int8_t)(c->got_hello ? 1 : 0);
    void *buf;
    int len;
    if (ENCODE(icejam_hello_t, &c->hello, &buf, &len) != 0)
        return cfail(c, IJ_COUPLE_EFAIL, "coupling: %s: cannot encode the hello", c->service);
    if (c->hello_sends == 0)
        c->st.published[CH_HELLO]++;
    int rc = publish_raw(c, CH_HELLO, buf, len, -1, c->hello_sends++);
    free(buf);
    if (c->hello.ready)
        c->sent_ready = 1;
    return rc;
}

/* The sections must be the same on both sides: the states are arrays over
 * them. Chainage, bed, top width and bank tops agree when they differ by at
 * most IJ_COUPLE_GEOM_TOL (m): geometry computed from the same scene in
 * another language differs by rounding only (1e-12 m), a model on other
 * sections by at least a survey's precision (cm). A value NaN on one side
 * only (a side that does not know it) differs; NaN on both agrees. Writes
 * the first difference into what[] and returns 1, else 0. */
static int section_difference(const icejam_hello_t *h, const icejam_hello_t *m, char *what,
                              size_t len)
{
    static const char *const names[5] = {"chainage", "bed (z_bed)", "width",
                                         "left bank y (y_left)", "right bank y (y_right)"};
    const double *theirs[5] = {h->chainage, h->z_bed, h->width, h->y_left, h->y_right};
    const double *ours[5] = {m->chainage, m->z_bed, m->width, m->y_left, m->y_right};
    for (int i = 0; i < m->nsections; i++)
        for (int f = 0; f < 5; f++) {
            double a = theirs[f][i], b = ours[f][i];
            if (isnan(a) && isnan(b))
                continue;
            if (!(fabs(a - b) <= IJ_COUPLE_GEOM_TOL)) {
                snprintf(what, len,
                         "section %d (ours at chainage %.6g m) with %s %.9g m, ours %.9g m "
                         "(tolerance %g m): both services must compute on the same sections "
                         "(docs/protocol.md, hello_t)",
                         i, m->chainage[i], names[f], a, b, IJ_COUPLE_GEOM_TOL);
                return 1;
            }
        }
    return 0;
}

/* Compare the partner's hello with ours; the first difference is the error. */
static void check_hello(ij_couple *c, const icejam_hello_t *h)
{
    const icejam_hello_t *m = &c->hello;
    char what[512] = "";
    if (h->scene_hash != m->scene_hash)
        snprintf(what, sizeof what,
                 "scene hash %016llx (%s) differs from ours %016llx (%s): both services must load "
                 "the same scene file",
                 (unsigned long long)h->scene_hash, h->scene_path,
                 (unsigned long long)m->scene_hash, m->scene_path);
    else if (h->nsections != m->nsections)
        snprintf(what, sizeof what, "%d sections, ours %d", h->nsections, m->nsections);
    else if (h->nsteps != m->nsteps || fabs(h->dt_couple - m->dt_couple) > 1e-12 * m->dt_couple)
        snprintf(what, sizeof what, "%d windows of %g s, ours %d of %g s", h->nsteps, h->dt_couple,
                 m->nsteps, m->dt_couple);
    else if (h->scheme != m->scheme)
        snprintf(what, sizeof what, "scheme %d, ours %d", h->scheme, m->scheme);
    else if (h->restart_step != m->restart_step)
        snprintf(what, sizeof what,
                 "it resumes at window %d, we at window %d: restart both services from the same "
                 "checkpoint",
                 h->restart_step, m->restart_step);
    else if (h->ntypes != m->ntypes)
        snprintf(what, sizeof what, "%d message types, ours %d", h->ntypes, m->ntypes);
    else {
        for (int i = 0; i < m->ntypes; i++) {
            if (strcmp(h->type_name[i], m->type_name[i]) != 0 ||
                h->fingerprint[i] != m->fingerprint[i]) {
                snprintf(what, sizeof what,
                         "message type %s fingerprint %016llx, ours %s %016llx: rebuild both "
                         "services from the same messages/*.lcm",
                         h->type_name[i], (unsigned long long)h->fingerprint[i], m->type_name[i],
                         (unsigned long long)m->fingerprint[i]);
                break;
            }
        }
    }
    if (!what[0])
        section_difference(h, m, what, sizeof what);
    if (what[0] && !c->mismatch) {
        c->mismatch = 1;
        snprintf(c->err, sizeof c->err, "coupling: %s: handshake with %s failed: partner has %s",
                 c->service, c->partner, what);
    }
}

/* ---- end ---- */

static int build_and_send_end(ij_couple *c, int ok, const char *text)
{
    icejam_end_t e;
    memset(&e, 0, sizeof e);
    char *names[CH_N];
    int32_t counts[CH_N];
    for (int i = 0; i < CH_N; i++) {
        names[i] = (char *)ij_couple_channel_names[i];
        counts[i] = c->st.published[i];
    }
    counts[CH_END] += 1; /* this message */
    e.run_id = c->run_id;
    e.step = c->last_sent_step;
    e.time = c->last_time;
    e.service = c->service;
    e.ok = (int8_t)ok;
    e.text = (char *)(text ? text : "");
    e.nchannels = CH_N;
    e.channel = names;
    e.count = counts;
    e.resends = c->st.resends;
    e.duplicates = c->st.duplicates;
    e.foreign = c->st.foreign;
    e.rejected = c->st.rejected;
    e.wall_seconds = ij_wtime() - c->t_open;
    e.wait_seconds = c->st.wait_seconds;
    e.couple_seconds = c->st.couple_seconds;
    e.unauthenticated = c->st.unauthenticated;
    e.forged = c->st.forged;
    e.replayed = c->st.replayed;
    free(c->end_buf);
    c->end_buf = NULL;
    if (ENCODE(icejam_end_t, &e, &c->end_buf, &c->end_len) != 0)
        return cfail(c, IJ_COUPLE_EFAIL, "coupling: %s: cannot encode the end message", c->service);
    c->end_sent = 1;
    c->st.published[CH_END] = 1;
    return publish_raw(c, CH_END, c->end_buf, c->end_len, c->last_sent_step, c->end_sends++);
}

static int resend_end(ij_couple *c)
{
    if (!c->end_sent)
        return 0;
    return publish_raw(c, CH_END, c->end_buf, c->end_len, c->last_sent_step, c->end_sends++);
}

/* ---- status ---- */

static void publish_status(ij_couple *c, int state, const char *text)
{
    icejam_status_t s;
    memset(&s, 0, sizeof s);
    pthread_mutex_lock(&c->mu);
    s.step = c->progress_step;
    s.time = c->progress_time;
    pthread_mutex_unlock(&c->mu);
    s.run_id = c->run_id;
    s.service = c->service;
    s.state = (int8_t)state;
    s.wall_seconds = ij_wtime() - c->t_open;
    s.nsteps = c->o.nsteps;
    s.duration = c->o.nsteps * c->o.dt_couple;
    s.text = (char *)(text ? text : "");
    /* Not counted in published[]: heartbeats are a wall-clock matter. */
    void *buf;
    int len;
    if (ENCODE(icejam_status_t, &s, &buf, &len) == 0) {
        publish_sealed(c, CH_STATUS, buf, len);
        free(buf);
    }
}

static void *heartbeat_main(void *arg)
{
    ij_couple *c = arg;
    pthread_mutex_lock(&c->mu);
    while (!c->hb_stop) {
        struct timespec ts;
        clock_gettime(CLOCK_REALTIME, &ts);
        double t = ts.tv_sec + ts.tv_nsec * 1e-9 + c->heartbeat;
        ts.tv_sec = (time_t)t;
        ts.tv_nsec = (long)((t - (double)ts.tv_sec) * 1e9);
        pthread_cond_timedwait(&c->cv, &c->mu, &ts);
        if (c->hb_stop)
            break;
        pthread_mutex_unlock(&c->mu);
        publish_status(c, 0, "");
        pthread_mutex_lock(&c->mu);
    }
    pthread_mutex_unlock(&c->mu);
    return NULL;
}

/* ---- receive side ---- */

/* A partner state of this run for `step` with these bytes: the same step
 * with other bytes from any sender is a conflict (two processes hold this
 * run's id and key), which ends the run naming both. 0, or -1 on a conflict. */
static int check_conflict(ij_couple *c, int step, const void *d, long len,
                          const ij_auth_from *from)
{
    uint64_t h = ij_fnv1a(IJ_FNV_OFFSET, d, (size_t)len);
    seen_slot *e = &c->seen[((step % SEEN_RING) + SEEN_RING) % SEEN_RING];
    if (!e->valid || e->step != step) {
        e->valid = 1;
        e->step = step;
        e->hash = h;
        e->from = *from;
        return 0;
    }
    if (e->hash == h)
        return 0;
    c->st.conflicts++;
    if (!c->conflict) {
        char a[96], b[96];
        ij_auth_from_str(&e->from, a, sizeof a);
        ij_auth_from_str(from, b, sizeof b);
        c->conflict = 1;
        snprintf(c->err, sizeof c->err,
                 "coupling: %s: two different %s for step %d of run %lld: one from %s, another "
                 "from %s: two processes were started with this run's id and key; start each "
                 "run with its own key (launch/run.sh does)",
                 c->service, ij_couple_channel_names[c->partner_ch], step, (long long)c->run_id,
                 a, b);
    }
    return -1;
}

/* Big-endian int64 at byte 8 of an LCM message: every icejam message starts
 * with its fingerprint and then run_id. */
static int64_t peek_run_id(const void *d, long len)
{
    if (len < 16)
        return 0;
    const unsigned char *p = (const unsigned char *)d + 8;
    uint64_t v = 0;
    for (int i = 0; i < 8; i++)
        v = (v << 8) | p[i];
    return (int64_t)v;
}

/* Authentication of a datagram (ij_auth.h), before anything reads it:
 * 1 to go on with the message (its length in *len), 0 when it was ignored
 * (counted: unauthenticated, forged, replayed, foreign, or our own). */
static int authenticate(ij_couple *c, const char *channel, const void *d, long *len,
                        ij_auth_from *from)
{
    long plen = 0;
    int a = ij_auth_open(&c->auth.key, channel, d, *len, &plen, from);
    if (a == IJ_AUTH_NONE) {
        if (++c->st.unauthenticated <= 3)
            ij_warn("coupling: %s: message on %s (%ld bytes) without authentication ignored",
                    c->service, channel, *len);
        return 0;
    }
    if (a != IJ_AUTH_OK) {
        /* Another run's message (its own key) is foreign; one claiming this
         * run that does not verify is a forgery or was changed on the way. */
        if (peek_run_id(d, *len - IJ_AUTH_TRAILER) != c->run_id) {
            c->st.foreign++;
            return 0;
        }
        if (++c->st.forged <= 3) {
            char who[96];
            ij_auth_from_str(from, who, sizeof who);
            ij_warn("coupling: %s: message on %s (%ld bytes) of run %lld claiming to be from %s "
                    "fails authentication: ignored",
                    c->service, channel, *len, (long long)c->run_id, who);
        }
        return 0;
    }
    if (from->sender == c->auth.sender)
        return 0; /* our own publication (multicast loopback) */
    if (ij_replay_check(&c->replay, from)) {
        if (++c->st.replayed <= 3) {
            char who[96];
            ij_auth_from_str(from, who, sizeof who);
            ij_warn("coupling: %s: message on %s from %s, sequence %llu, received before: "
                    "replay ignored",
                    c->service, channel, who, (unsigned long long)from->seq);
        }
        return 0;
    }
    *len = plen;
    return 1;
}

static void store_state(ij_couple *c, int step, void *msg, void (*destroy)(void *))
{
    if (step <= c->consumed) {
        c->st.duplicates++;
        destroy(msg);
        return;
    }
    const int wmax = c->o.max_window > 1 ? c->o.max_window : 1;
    if (step > c->consumed + IJ_COUPLE_RING * wmax) {
        /* Cannot happen in lockstep (the partner is at most one window, of
         * at most max_window steps, ahead); drop it, it will be asked for
         * again when needed. */
        ij_warn("coupling: %s: %s step %d arrived while at step %d; ignored", c->service,
                ij_couple_channel_names[c->partner_ch], step, c->consumed);
        destroy(msg);
        return;
    }
    recv_slot *r = &c->recvd[ring_index(step)];
    if (r->valid && r->step == step) {
        c->st.duplicates++;
        destroy(msg);
        return;
    }
    if (r->valid)
        destroy(r->msg);
    r->valid = 1;
    r->step = step;
    r->msg = msg;
}

/* The key of an iterate: windows, then iterations (max_iterations <= 1000). */
static long long iter_key(int step, int iteration) { return (long long)step * 1024 + iteration; }

/* A partner's iterate: held when it is the newest after the one handed out
 * last; the same key with other bytes is a conflict (as for states). */
static void store_iterate(ij_couple *c, icejam_iterate_t *m, uint64_t hash, const ij_auth_from *from)
{
    const long long key = iter_key(m->step, m->iteration);
    const int same_held = c->iter_held && key == c->iter_held_key;
    const int same_taken = key == c->iter_consumed;
    if ((same_held && hash != c->iter_held_hash) || (same_taken && hash != c->iter_consumed_hash)) {
        c->st.conflicts++;
        if (!c->conflict) {
            char b[96];
            ij_auth_from_str(from, b, sizeof b);
            c->conflict = 1;
            snprintf(c->err, sizeof c->err,
                     "coupling: %s: two different %s for step %d, iteration %d of run %lld "
                     "(the second from %s): two processes were started with this run's id and key; "
                     "start each run with its own key (launch/run.sh does)",
                     c->service, IJ_CH_ITERATE, m->step, m->iteration, (long long)c->run_id, b);
        }
        icejam_iterate_t_destroy(m);
        return;
    }
    if (same_held || key <= c->iter_consumed || (c->iter_held && key < c->iter_held_key)) {
        c->st.duplicates++;
        icejam_iterate_t_destroy(m);
        return;
    }
    if (c->iter_held)
        icejam_iterate_t_destroy(c->iter_held);
    c->iter_held = m;
    c->iter_held_key = key;
    c->iter_held_hash = hash;
}

static void handle_request(ij_couple *c, const icejam_request_t *q)
{
    int ch = -1;
    for (int i = 0; i < CH_N; i++)
        if (strcmp(q->channel, ij_couple_channel_names[i]) == 0)
            ch = i;
    if (strcmp(q->channel, IJ_CH_ITERATE) == 0 && c->o.scheme == IJ_SCHEME_IMPLICIT) {
        /* the newest iterate of the step asked for: in lockstep the partner
         * waits for our newest (it holds the ones before) */
        sent_slot *best = NULL;
        for (int k = 0; k < IJ_COUPLE_RING; k++) {
            sent_slot *e = &c->sent_iter[k];
            if (e->valid && e->step == q->step && (!best || e->iteration > best->iteration))
                best = e;
        }
        if (best && ij_wtime() - best->t_pub >= 0.5 * c->o.resend_timeout) {
            c->st.resends++;
            best->t_pub = ij_wtime();
            publish_raw(c, CH_ITER, best->buf, best->len, best->step, best->sends++);
        }
        return;
    }
    if (ch == CH_HELLO) {
        send_hello(c);
    } else if (ch == CH_END) {
        resend_end(c);
    } else if (ch == c->my_ch || ((ch == CH_DIAG || ch == CH_FLOES) && c->my_ch == CH_ICE)) {
        sent_slot *s = ch == CH_DIAG    ? &c->sent_diag[ring_index(q->step)]
                       : ch == CH_FLOES ? &c->sent_floes[ring_index(q->step)]
                                        : &c->sent[ring_index(q->step)];
        if (s->valid && s->step == q->step) {
            /* A request queued while we computed a long window asks for a
             * state we have just published: the partner gets that copy, and
             * asks again if it was lost. */
            if (ij_wtime() - s->t_pub < 0.5 * c->o.resend_timeout)
                return;
            c->st.resends++;
            s->t_pub = ij_wtime();
            publish_raw(c, ch, s->buf, s->len, s->step, s->sends++);
        } else if (q->step > c->last_sent_step) {
            /* Not computed yet: the partner asked early (it timed out while we
             * were computing). It gets the state when we publish it. */
        } else {
            ij_warn("coupling: %s: %s asked for %s step %d, no longer held (ring of %d)",
                    c->service, q->service, q->channel, q->step, IJ_COUPLE_RING);
        }
    }
}

static void on_message(const lcm_recv_buf_t *rbuf, const char *channel, void *user)
{
    ij_couple *c = user;
    double t0 = ij_wtime();
    int ch = -1;
    for (int i = 0; i < CH_N; i++)
        if (strcmp(channel, ij_couple_channel_names[i]) == 0)
            ch = i;
    if (strcmp(channel, IJ_CH_ITERATE) == 0)
        ch = CH_ITER;
    const void *d = rbuf->data;
    long alen = (long)rbuf->data_size;
    ij_auth_from from;
    if (ch < 0 || !authenticate(c, channel, d, &alen, &from)) {
        c->st.couple_seconds += ij_wtime() - t0;
        return;
    }
    int len = (int)alen;
    int bad = 0;

    char why[256] = "";
    /* Validated before LCM's decoder reads it (ij_msg_check.h): a failed
       check allocates nothing, so the struct is freed, never cleaned up. */
#define DECODE_OR_REJECT(T, var)                                                 \
    T *var = calloc(1, sizeof(T));                                               \
    if (!var || T##_decode_checked(d, len, var, why, sizeof why) < 0) {          \
        free(var);                                                               \
        bad = 1;                                                                 \
        break;                                                                   \
    }

    switch (ch) {
    case CH_HELLO: {
        DECODE_OR_REJECT(icejam_hello_t, h);
        if (h->run_id != c->run_id) {
            c->st.foreign++;
        } else if (strcmp(h->service, c->service) != 0 && strcmp(h->service, c->partner) == 0) {
            c->last_heard = ij_wtime();
            check_hello(c, h);
            int was = c->got_hello;
            c->got_hello = 1;
            if (h->ready)
                c->partner_ready = 1;
            /* Answer: the partner needs our hello with ready = 1. */
            if (!was || !h->ready)
                send_hello(c);
        }
        icejam_hello_t_destroy(h);
        break;
    }
    case CH_FLOW: {
        DECODE_OR_REJECT(icejam_flow_state_t, m);
        if (m->run_id != c->run_id) {
            c->st.foreign++;
            icejam_flow_state_t_destroy(m);
        } else if (m->n != c->o.nsections) {
            ij_warn("coupling: %s: %s step %d has %d sections, expected %d; rejected", c->service,
                    channel, m->step, m->n, c->o.nsections);
            c->st.rejected++;
            icejam_flow_state_t_destroy(m);
        } else if (check_conflict(c, m->step, d, len, &from) != 0) {
            icejam_flow_state_t_destroy(m);
        } else {
            c->last_heard = ij_wtime();
            store_state(c, m->step, m, (void (*)(void *))icejam_flow_state_t_destroy);
        }
        break;
    }
    case CH_ICE: {
        DECODE_OR_REJECT(icejam_ice_state_t, m);
        if (m->run_id != c->run_id) {
            c->st.foreign++;
            icejam_ice_state_t_destroy(m);
        } else if (m->n != c->o.nsections) {
            ij_warn("coupling: %s: %s step %d has %d sections, expected %d; rejected", c->service,
                    channel, m->step, m->n, c->o.nsections);
            c->st.rejected++;
            icejam_ice_state_t_destroy(m);
        } else if (check_conflict(c, m->step, d, len, &from) != 0) {
            icejam_ice_state_t_destroy(m);
        } else {
            c->last_heard = ij_wtime();
            store_state(c, m->step, m, (void (*)(void *))icejam_ice_state_t_destroy);
        }
        break;
    }
    case CH_ITER: {
        DECODE_OR_REJECT(icejam_iterate_t, m);
        const int nf = c->my_ch == CH_FLOW ? IJ_ICE_NFIELDS : 6;
        if (m->run_id != c->run_id) {
            c->st.foreign++;
            icejam_iterate_t_destroy(m);
        } else if (strcmp(m->service, c->partner) != 0) {
            icejam_iterate_t_destroy(m);
        } else if (m->nfields > 0 && (m->n != c->o.nsections || m->nfields != nf)) {
            ij_warn("coupling: %s: %s step %d iteration %d has %d fields of %d sections, "
                    "expected %d of %d; rejected",
                    c->service, channel, m->step, m->iteration, m->nfields, m->n, nf,
                    c->o.nsections);
            c->st.rejected++;
            icejam_iterate_t_destroy(m);
        } else {
            c->last_heard = ij_wtime();
            store_iterate(c, m, ij_fnv1a(IJ_FNV_OFFSET, d, (size_t)len), &from);
        }
        break;
    }
    case CH_DIAG: {
        DECODE_OR_REJECT(icejam_diag_t, m);
        if (m->run_id != c->run_id)
            c->st.foreign++;
        else if (c->diag_seen && m->step >= 0 && m->step < c->o.nsteps) {
            c->last_heard = ij_wtime();
            if (c->diag_seen[m->step])
                c->st.duplicates++;
            c->diag_seen[m->step] = 1;
        }
        icejam_diag_t_destroy(m);
        break;
    }
    case CH_FLOES: {
        DECODE_OR_REJECT(icejam_floes_t, m);
        if (m->run_id != c->run_id)
            c->st.foreign++;
        else if (c->floes_seen && m->step >= -1 && m->step < c->o.nsteps) {
            c->last_heard = ij_wtime();
            if (c->floes_seen[m->step + 1])
                c->st.duplicates++;
            c->floes_seen[m->step + 1] = 1;
        }
        icejam_floes_t_destroy(m);
        break;
    }
    case CH_STATUS: {
        DECODE_OR_REJECT(icejam_status_t, s);
        if (s->run_id != c->run_id)
            c->st.foreign++;
        else if (strcmp(s->service, c->partner) == 0) {
            c->last_heard = ij_wtime();
            if (s->state == 2 && !c->partner_failed) {
                c->partner_failed = 1;
                snprintf(c->partner_text, sizeof c->partner_text, "%s", s->text);
            }
        }
        icejam_status_t_destroy(s);
        break;
    }
    case CH_REQUEST: {
        DECODE_OR_REJECT(icejam_request_t, q);
        if (q->run_id != c->run_id)
            c->st.foreign++;
        else if (strcmp(q->service, c->partner) == 0) {
            c->last_heard = ij_wtime();
            handle_request(c, q);
        }
        icejam_request_t_destroy(q);
        break;
    }
    case CH_END: {
        DECODE_OR_REJECT(icejam_end_t, e);
        if (e->run_id != c->run_id)
            c->st.foreign++;
        else if (strcmp(e->service, c->partner) == 0) {
            c->last_heard = ij_wtime();
            if (!e->ok && !c->partner_failed) {
                c->partner_failed = 1;
                snprintf(c->partner_text, sizeof c->partner_text, "%s", e->text);
            }
            if (c->got_partner_end) {
                c->st.duplicates++;
            } else {
                c->got_partner_end = 1;
                /* The partner may have missed ours: answer once (answering every
                 * end would make the two ends ping-pong forever). */
                resend_end(c);
            }
        }
        icejam_end_t_destroy(e);
        break;
    }
    default:
        break;
    }
#undef DECODE_OR_REJECT
    if (bad) {
        c->st.rejected++;
        if (c->st.rejected <= 5)
            ij_warn("coupling: %s: malformed message on %s (%d bytes) rejected: %s", c->service,
                    channel, len, why[0] ? why : "not a known channel's type");
    }
    c->st.couple_seconds += ij_wtime() - t0;
}

/* ---- open / close ---- */

void ij_couple_opts_init(ij_couple_opts *o)
{
    memset(o, 0, sizeof *o);
    o->scheme = 0;
    o->dt_couple = 0.1;
    o->max_window = 1;
    o->resend_timeout = 0.5;
    o->silent_limit = 20.0;
    o->drop_fraction = -1.0;
    o->output_interval = 0.0;
    o->snapshot_interval = 0.0;
}

void ij_couple_opts_from_scene(ij_couple_opts *o, const ij_scene *s, const ij_channel *ch)
{
    o->scene_hash = s->hash;
    o->scene_name = s->name;
    o->scene_path = s->path;
    o->scene_text = s->text;
    o->scheme = s->scheme;
    o->dt_couple = s->dt_couple;
    o->nsteps = (int)floor(s->duration / s->dt_couple + 0.5);
    o->max_window = s->window_adaptive ? (int)lround(s->window_max / s->dt_couple) : 1;
    o->output_interval = s->output_interval;
    o->snapshot_interval = s->snapshot_interval;
    o->resend_timeout = s->resend_timeout;
    o->silent_limit = s->silent_limit;
    o->scene = s;
    o->channel = ch;
    if (ch)
        o->nsections = ch->n;
}

static const char *default_key_file;
void ij_couple_set_key_file(const char *path) { default_key_file = path; }
const char *ij_couple_key_path(void) { return ij_auth_key_path(default_key_file); }

ij_couple *ij_couple_open(const ij_couple_opts *opt)
{
    ij_couple *c = calloc(1, sizeof *c);
    if (!c) {
        ij_error("coupling: out of memory");
        return NULL;
    }
    c->o = *opt;
    c->quiet = opt->quiet;
    snprintf(c->service, sizeof c->service, "%s", opt->service ? opt->service : "");
    snprintf(c->partner, sizeof c->partner, "%s", opt->partner ? opt->partner : "");
    c->has_partner = c->partner[0] != 0;
    if (strcmp(c->service, "flow") == 0) {
        c->my_ch = CH_FLOW;
        c->partner_ch = CH_ICE;
    } else if (strcmp(c->service, "dem") == 0) {
        c->my_ch = CH_ICE;
        c->partner_ch = CH_FLOW;
    } else {
        ij_error("coupling: service must be \"flow\" or \"dem\", not \"%s\"", c->service);
        free(c);
        return NULL;
    }
    if (!(opt->dt_couple > 0) || opt->nsteps < 1 || opt->nsections < 1 ||
        !(opt->resend_timeout > 0) || !(opt->silent_limit > 0)) {
        ij_error("coupling: %s: bad options (dt_couple %g, nsteps %d, nsections %d, "
                 "resend_timeout %g, silent_limit %g)",
                 c->service, opt->dt_couple, opt->nsteps, opt->nsections, opt->resend_timeout,
                 opt->silent_limit);
        free(c);
        return NULL;
    }
    pthread_mutex_init(&c->mu, NULL);
    pthread_cond_init(&c->cv, NULL);
    c->consumed = -2; /* ice states start at step -1 */
    c->iter_consumed = -1;
    if (opt->restart_step > 0) c->consumed = opt->restart_step - 2; /* I(k-1) and F(k) on */
    c->last_sent_step = -2;
    c->progress_step = -1;

    /* the run's key: every message is sealed and checked with it */
    ij_auth_key key;
    if (opt->key) {
        memcpy(key.k, opt->key, sizeof key.k);
    } else {
        const char *kf = ij_auth_key_path(opt->key_file ? opt->key_file : default_key_file);
        char why[512];
        if (!kf) {
            ij_error("coupling: %s: no key: every message of a run is authenticated with the "
                     "run's key; give --key FILE (launch/run.sh makes one per run, `icejam-key "
                     "FILE` one for a run started by hand; both services need the same)",
                     c->service);
            free(c);
            return NULL;
        }
        if (ij_auth_key_load(kf, &key, why, sizeof why) != 0) {
            ij_error("coupling: %s: %s", c->service, why);
            free(c);
            return NULL;
        }
    }
    if (ij_auth_ctx_init(&c->auth, &key, c->service) != 0) {
        ij_error("coupling: %s: libsodium failed to initialise", c->service);
        free(c);
        return NULL;
    }

    /* run id: option, environment, else derived from the key (random per
     * key, so two runs by hand with their own keys never share one). */
    c->run_id = opt->run_id;
    const char *env = getenv("IJ_RUN_ID");
    if (c->run_id == 0 && env && *env)
        c->run_id = (int64_t)strtoull(env, NULL, 0);
    if (c->run_id == 0)
        c->run_id = ij_auth_run_id(&key);

    /* fault injection (tests) */
    c->drop = opt->drop_fraction;
    c->drop_seed = opt->drop_seed;
    if (c->drop < 0) {
        c->drop = 0;
        const char *e = getenv("IJ_COUPLE_DROP");
        if (e && *e)
            c->drop = atof(e);
        const char *es = getenv("IJ_COUPLE_DROP_SEED");
        if (es && *es)
            c->drop_seed = strtoull(es, NULL, 0);
    }
    if (c->drop > 0 && !c->quiet)
        ij_warn("coupling: %s: TEST fault injection: dropping %.0f%% of protocol messages",
                c->service, 100 * c->drop);

    if (opt->lcm) {
        c->lcm = opt->lcm;
    } else {
        const char *url = opt->url;
        if (!url || !*url)
            url = getenv("IJ_LCM_URL");
        c->lcm = lcm_create(url && *url ? url : NULL);
        if (!c->lcm) {
            ij_error("coupling: %s: cannot open LCM at '%s' (is there a multicast route? "
                     "see docs/protocol.md, Transport)",
                     c->service, url ? url : "(default)");
            free(c);
            return NULL;
        }
        c->own_lcm = 1;
    }
    if (build_hello(c) != 0) {
        ij_error("coupling: out of memory");
        ij_couple_close(c);
        return NULL;
    }
    c->t_open = ij_wtime();
    c->last_heard = c->t_open;

    if (c->has_partner) {
        /* Queue capacities: LCM's default (30) drops silently when a service
         * computes a long window; states are small, keep plenty. */
        /* the flow also takes the DEM's diagnostics and floe snapshots, to
         * ask for lost ones */
        const int chans[7] = {CH_HELLO, c->partner_ch, CH_STATUS, CH_REQUEST, CH_END,
                              CH_DIAG,  CH_FLOES};
        const int nch = c->partner_ch == CH_ICE ? 7 : 5;
        if (nch == 7) {
            /* the DEM's rule (dem_service/coupled.c): a snapshot at step -1 and
             * after every window k with (k + 1) % snap_every == 0 */
            c->snap_every = opt->snapshot_interval > 0
                                ? lround(opt->snapshot_interval / opt->dt_couple)
                                : 0;
            c->diag_seen = calloc((size_t)opt->nsteps + 1, 1);
            c->floes_seen = calloc((size_t)opt->nsteps + 2, 1);
            c->win_len = malloc(sizeof(int) * ((size_t)opt->nsteps + 1));
            for (int k = 0; c->win_len && k <= opt->nsteps; k++)
                c->win_len[k] = 1;
            if (!c->diag_seen || !c->floes_seen || !c->win_len) {
                ij_error("coupling: out of memory");
                ij_couple_close(c);
                return NULL;
            }
        }
        const int implicit = opt->scheme == IJ_SCHEME_IMPLICIT;
        for (int k = 0; k < nch + implicit; k++) {
            const char *name = k < nch ? ij_couple_channel_names[chans[k]] : IJ_CH_ITERATE;
            lcm_subscription_t *s = lcm_subscribe(c->lcm, name, on_message, c);
            if (!s) {
                ij_error("coupling: %s: cannot subscribe to %s", c->service, name);
                ij_couple_close(c);
                return NULL;
            }
            lcm_subscription_set_queue_capacity(s, 1000);
            c->subs[c->nsubs++] = s;
        }
    }

    c->heartbeat = opt->heartbeat == 0 ? 0.5 : opt->heartbeat;
    if (c->heartbeat > 0 && c->heartbeat > opt->silent_limit / 4)
        c->heartbeat = opt->silent_limit / 4;
    if (c->heartbeat > 0) {
        if (pthread_create(&c->hb_thread, NULL, heartbeat_main, c) == 0)
            c->hb_running = 1;
        else
            ij_warn("coupling: %s: no heartbeat thread", c->service);
    }
    return c;
}

void ij_couple_close(ij_couple *c)
{
    if (!c)
        return;
    if (c->hb_running) {
        pthread_mutex_lock(&c->mu);
        c->hb_stop = 1;
        pthread_cond_signal(&c->cv);
        pthread_mutex_unlock(&c->mu);
        pthread_join(c->hb_thread, NULL);
    }
    for (int i = 0; i < c->nsubs; i++)
        lcm_unsubscribe(c->lcm, c->subs[i]);
    free(c->diag_seen);
    free(c->floes_seen);
    free(c->win_len);
    for (int i = 0; i < IJ_COUPLE_RING; i++) {
        free(c->sent_diag[i].buf);
        free(c->sent_floes[i].buf);
        free(c->sent[i].buf);
        free(c->sent_iter[i].buf);
        if (c->recvd[i].valid) {
            if (c->partner_ch == CH_FLOW)
                icejam_flow_state_t_destroy(c->recvd[i].msg);
            else
                icejam_ice_state_t_destroy(c->recvd[i].msg);
        }
    }
    if (c->iter_held)
        icejam_iterate_t_destroy(c->iter_held);
    free(c->end_buf);
    free_hello(&c->hello);
    if (c->own_lcm)
        lcm_destroy(c->lcm);
    pthread_mutex_destroy(&c->mu);
    pthread_cond_destroy(&c->cv);
    free(c);
}

const char *ij_couple_error(const ij_couple *c) { return c->err; }
int64_t ij_couple_run_id(const ij_couple *c) { return c->run_id; }

void ij_couple_get_stats(const ij_couple *c, ij_couple_stats *st)
{
    *st = c->st;
    st->wall_seconds = ij_wtime() - c->t_open;
}

int ij_couple_ice_step_needed(const ij_couple *c, int k)
{
    return c->o.scheme == IJ_SCHEME_JACOBI ? k - 1 : k;
}

void ij_couple_progress(ij_couple *c, int step, double time)
{
    pthread_mutex_lock(&c->mu);
    c->progress_step = step;
    c->progress_time = time;
    pthread_mutex_unlock(&c->mu);
}

/* ---- waiting ---- */

/* Pump LCM for at most `ms` milliseconds (one message at most, LCM 1.3.1). */
static int pump(ij_couple *c, int ms)
{
    int rc = lcm_handle_timeout(c->lcm, ms);
    if (rc < 0)
        return cfail(c, IJ_COUPLE_EFAIL, "coupling: %s: LCM receive failed", c->service);
    return rc;
}

int ij_couple_poll(ij_couple *c)
{
    if (!c->has_partner)
        return 0;
    for (int i = 0; i < 1000; i++) {
        int rc = pump(c, 0);
        if (rc <= 0)
            return rc < 0 ? rc : 0;
    }
    return 0;
}

typedef int (*ready_fn)(ij_couple *c, int step);

static int hello_ready(ij_couple *c, int step)
{
    (void)step;
    return c->mismatch || (c->got_hello && c->partner_ready);
}

static int state_ready(ij_couple *c, int step)
{
    const recv_slot *r = &c->recvd[ring_index(step)];
    return r->valid && r->step == step;
}

static int end_ready(ij_couple *c, int step)
{
    (void)step;
    return c->got_partner_end;
}

/* Wait until ready(c, step). Every resend_timeout without it: `on_timeout`
 * (send a request, or our hello / end again). A partner silent for longer
 * than silent_limit, or one that reports failure, ends the wait. */
static int wait_for(ij_couple *c, ready_fn ready, int step, double simtime, const char *what,
                    int (*on_timeout)(ij_couple *, int))
{
    double t_start = ij_wtime();
    double c_start = c->st.couple_seconds; /* handler time inside the wait is not waiting */
    double t_retry = t_start + c->o.resend_timeout;
    int rc = 0;
    /* Drain what is already queued first: a failure report or the state may be
     * waiting behind a long computation, and must win over the silence check. */
    for (int i = 0; i < 10000 && !ready(c, step) && !c->partner_failed && !c->conflict; i++) {
        int r = pump(c, 0);
        if (r < 0) {
            c->st.wait_seconds += ij_wtime() - t_start - (c->st.couple_seconds - c_start);
            return r;
        }
        if (r == 0)
            break;
    }
    /* A conflict stops the run even with the state in hand: which of the
     * two is the partner's cannot be told. */
    while (c->conflict || !ready(c, step)) {
        if (c->conflict) {
            ij_error("%s", c->err);
            rc = IJ_COUPLE_ECONFLICT;
            break;
        }
        if (c->partner_failed) {
            rc = cfail(c, IJ_COUPLE_EPARTNER,
                       "coupling: %s: partner '%s' failed while we waited for %s (step %d, t = "
                       "%.6g s): %s",
                       c->service, c->partner, what, step, simtime,
                       c->partner_text[0] ? c->partner_text : "(no reason given)");
            break;
        }
        double now = ij_wtime();
        /* a partner silent past the limit is dead or cut off, whatever we waited for */
        if (now - c->last_heard > c->o.silent_limit) {
            rc = cfail(c, IJ_COUPLE_ESILENT,
                       "coupling: %s: partner '%s' silent for %.1f s (limit "
                       "coupling.silent_limit = %g s) while waiting for %s of step %d "
                       "(t = %.6g s): it has died, hung, or cannot reach us over LCM",
                       c->service, c->partner, now - c->last_heard, c->o.silent_limit, what, step,
                       simtime);
            break;
        }
        if (c->deadline > 0 && now > c->deadline) {
            rc = cfail(c, IJ_COUPLE_ESILENT,
                       "coupling: %s: partner '%s' is alive but sent no %s of step %d (t = %.6g "
                       "s) within coupling.silent_limit = %g s of asking: a DEM publishes its "
                       "diagnostics and snapshots after each ice state and again on request "
                       "(docs/protocol.md)",
                       c->service, c->partner, what, step, simtime, c->o.silent_limit);
            break;
        }
        if (now >= t_retry) {
            if (on_timeout && (rc = on_timeout(c, step)) < 0)
                break;
            t_retry = now + c->o.resend_timeout;
        }
        double next = t_retry;
        double silent_at = c->last_heard + c->o.silent_limit;
        if (silent_at < next)
            next = silent_at;
        int ms = (int)ceil((next - now) * 1e3);
        if (ms < 1)
            ms = 1;
        if (ms > 100)
            ms = 100;
        if ((rc = pump(c, ms)) < 0)
            break;
        rc = 0;
    }
    c->st.wait_seconds += ij_wtime() - t_start - (c->st.couple_seconds - c_start);
    return rc;
}

static int send_request_for(ij_couple *c, int ch, int step);

/* Waiting in the handshake: our hello again and, once we hold the partner's
 * (it then answers ours only while it lacks it), a request for its hello
 * with ready = 1: the one it sent may have been lost, and a partner done
 * with its handshake sends no other by itself. */
static int resend_hello_cb(ij_couple *c, int step)
{
    int rc = send_hello(c);
    if (rc == 0 && c->got_hello && !c->partner_ready)
        rc = send_request_for(c, CH_HELLO, step);
    return rc;
}

/* Ask the partner to publish again its message `step` of channel ch. */
static int send_request_for(ij_couple *c, int ch, int step)
{
    icejam_request_t q;
    q.run_id = c->run_id;
    q.step = step;
    q.time = c->last_time;
    q.service = c->service;
    q.channel = (char *)chname(ch);
    void *buf;
    int len;
    if (ENCODE(icejam_request_t, &q, &buf, &len) != 0)
        return cfail(c, IJ_COUPLE_EFAIL, "coupling: %s: cannot encode a request", c->service);
    c->st.requests++;
    c->st.published[CH_REQUEST]++;
    int rc = publish_raw(c, CH_REQUEST, buf, len, step, c->request_sends++);
    free(buf);
    return rc;
}

static int send_request(ij_couple *c, int step)
{
    return send_request_for(c, c->partner_ch, step);
}

static int send_diag_request(ij_couple *c, int step)
{
    return send_request_for(c, CH_DIAG, step);
}

static int diag_ready(ij_couple *c, int step)
{
    return c->diag_seen[step];
}

/* Wait for what the DEM sends besides its state after window `step`
 * (asking again when lost); a live DEM that never sends it ends the wait
 * after silent_limit. */
static int wait_extra(ij_couple *c, ready_fn ready, int step, const char *what,
                      int (*request)(ij_couple *, int))
{
    if (ready(c, step))
        return 0;
    c->deadline = ij_wtime() + c->o.silent_limit;
    int rc = wait_for(c, ready, step, (step + 1) * c->o.dt_couple, what, request);
    c->deadline = 0;
    return rc;
}

/* Flow side: wait for the DEM's diagnostics of window `step` (asking for
 * them when lost), so that the log holds every row. Windows before a
 * restart have none. */
static int wait_diag(ij_couple *c, int step)
{
    if (!c->diag_seen || step < 0 || step < c->o.restart_step || step >= c->o.nsteps)
        return 0;
    return wait_extra(c, diag_ready, step, "diagnostics", send_diag_request);
}

static int send_floes_request(ij_couple *c, int step)
{
    return send_request_for(c, CH_FLOES, step);
}

static int floes_ready(ij_couple *c, int step)
{
    return c->floes_seen[step + 1];
}

/* Flow side: the same for the DEM's floe snapshot after window `step`, when
 * that window has one (at step -1 for a run from the start). */
static int wait_floes(ij_couple *c, int step)
{
    if (!c->floes_seen || c->snap_every <= 0 || step >= c->o.nsteps)
        return 0;
    if (step < 0 ? c->o.restart_step > 0 || step < -1
                 : step < c->o.restart_step || c->win_len[step] < 1 ||
                       (step + c->win_len[step]) % c->snap_every != 0)
        return 0;
    return wait_extra(c, floes_ready, step, "floe snapshot", send_floes_request);
}

/* Waiting for the partner's end: ours again (it may have missed it), and a
 * request for its own (an end re-sent only in answer to ours would be lost
 * for good when both copies were). */
static int resend_end_cb(ij_couple *c, int step)
{
    int rc = resend_end(c);
    return rc < 0 ? rc : send_request_for(c, CH_END, step);
}

int ij_couple_handshake(ij_couple *c)
{
    double t0 = ij_wtime();
    if (!c->has_partner) {
        c->got_hello = 1; /* nothing to wait for: ready = 1 in the log */
        int rc = send_hello(c);
        c->handshake_done = 1;
        c->st.couple_seconds += ij_wtime() - t0;
        return rc;
    }
    int rc = send_hello(c);
    if (rc < 0)
        return rc;
    rc = wait_for(c, hello_ready, -1, 0.0, "the start handshake (hello)", resend_hello_cb);
    if (rc < 0)
        return rc;
    if (c->mismatch) {
        ij_error("%s", c->err);
        return IJ_COUPLE_EMISMATCH;
    }
    /* Make sure the partner holds a ready = 1 hello from us. */
    if (!c->sent_ready)
        send_hello(c);
    c->handshake_done = 1;
    if (!c->quiet)
        ij_info("coupling: %s: handshake with %s done (run %lld, %d sections, %d windows of %g s, "
                "%s)",
                c->service, c->partner, (long long)c->run_id, c->o.nsections, c->o.nsteps,
                c->o.dt_couple,
                c->o.scheme == IJ_SCHEME_JACOBI     ? "jacobi"
                : c->o.scheme == IJ_SCHEME_IMPLICIT ? "implicit"
                                                    : "gauss-seidel");
    return 0;
}

/* ---- publishing states ---- */

/* Keep an encoded publication of `step` in its ring (taking `buf`), for
 * re-sending on request. */
static sent_slot *keep(sent_slot *ring, int step, void *buf, int len)
{
    sent_slot *s = &ring[ring_index(step)];
    free(s->buf);
    s->valid = 1;
    s->step = step;
    s->sends = 0;
    s->buf = buf;
    s->len = len;
    s->t_pub = ij_wtime();
    return s;
}

static int send_state(ij_couple *c, int ch, int step, double time, void *buf, int len)
{
    sent_slot *s = keep(c->sent, step, buf, len);
    c->st.published[ch]++;
    c->last_sent_step = step;
    c->last_time = time;
    return publish_raw(c, ch, s->buf, s->len, step, s->sends++);
}

int ij_couple_send_flow(ij_couple *c, int step, double time, const ij_flow_sections *f,
                        const ij_flow_book *book)
{
    return ij_couple_send_flow_window(c, step, time, f, book, 1, NAN);
}

int ij_couple_send_flow_window(ij_couple *c, int step, double time, const ij_flow_sections *f,
                               const ij_flow_book *book, int window, double window_error)
{
    double t0 = ij_wtime();
    if (step >= 0 && step < c->o.nsteps && (window < 1 || window > c->o.nsteps - step))
        return cfail(c, IJ_COUPLE_EFAIL,
                     "coupling: %s: cannot announce a window of %d base windows from step %d: "
                     "the run has %d, so it must be 1 .. %d",
                     c->service, window, step, c->o.nsteps, c->o.nsteps - step);
    if (step < 0 || step >= c->o.nsteps)
        window = 0;
    if (c->win_len && window > 0) {
        c->win_len[step] = window;
        for (int j = step + 1; j < step + window; j++)
            c->win_len[j] = 0;
    }
    if (c->my_ch != CH_FLOW)
        return cfail(c, IJ_COUPLE_EFAIL, "coupling: %s cannot send a flow state", c->service);
    if (f->n != c->o.nsections)
        return cfail(c, IJ_COUPLE_EFAIL, "coupling: flow state has %d sections, scene %d", f->n,
                     c->o.nsections);
    icejam_flow_state_t m;
    m.run_id = c->run_id;
    m.step = step;
    m.time = time;
    m.n = f->n;
    m.stage = f->stage;
    m.discharge = f->discharge;
    m.velocity = f->velocity;
    m.porous_force = f->porous_force;
    m.shear_force = f->shear_force;
    m.slope = f->slope;
    m.water_volume = book ? book->water_volume : NAN;
    m.inflow_volume = book ? book->inflow_volume : NAN;
    m.outflow_volume = book ? book->outflow_volume : NAN;
    m.momentum = book ? book->momentum : NAN;
    m.ice_impulse = book ? book->ice_impulse : NAN;
    m.window = window;
    m.window_error = window_error;
    void *buf;
    int len;
    if (ENCODE(icejam_flow_state_t, &m, &buf, &len) != 0)
        return cfail(c, IJ_COUPLE_EFAIL, "coupling: cannot encode the flow state");
    int rc = send_state(c, CH_FLOW, step, time, buf, len);
    c->st.couple_seconds += ij_wtime() - t0;
    return rc;
}

int ij_couple_send_ice(ij_couple *c, int step, double time, const ij_ice_sections *s)
{
    return ij_couple_send_ice_ckpt(c, step, time, s, 0);
}

int ij_couple_send_ice_ckpt(ij_couple *c, int step, double time, const ij_ice_sections *s,
                            int checkpoint)
{
    double t0 = ij_wtime();
    if (c->my_ch != CH_ICE)
        return cfail(c, IJ_COUPLE_EFAIL, "coupling: %s cannot send an ice state", c->service);
    if (s->n != c->o.nsections)
        return cfail(c, IJ_COUPLE_EFAIL, "coupling: ice state has %d sections, scene %d", s->n,
                     c->o.nsections);
    icejam_ice_state_t m;
    m.run_id = c->run_id;
    m.step = step;
    m.time = time;
    m.checkpoint = (int8_t)(checkpoint != 0);
    m.n = s->n;
    m.bottom = s->bottom;
    m.top = s->top;
    m.porosity = s->porosity;
    m.volume = s->volume;
    m.velocity = s->velocity;
    m.drag = s->drag;
    m.coverage = s->coverage;
    void *buf;
    int len;
    if (ENCODE(icejam_ice_state_t, &m, &buf, &len) != 0)
        return cfail(c, IJ_COUPLE_EFAIL, "coupling: cannot encode the ice state");
    int rc = send_state(c, CH_ICE, step, time, buf, len);
    c->st.couple_seconds += ij_wtime() - t0;
    return rc;
}

static void copy_n(double *dst, const double *src, int n)
{
    if (dst)
        memcpy(dst, src, sizeof(double) * (size_t)n);
}

/* Hand out and forget the held state of `step` (older ones are gone too). */
static void *take_state(ij_couple *c, int step)
{
    recv_slot *r = &c->recvd[ring_index(step)];
    void *m = r->msg;
    r->valid = 0;
    r->msg = NULL;
    if (step > c->consumed)
        c->consumed = step;
    return m;
}

int ij_couple_recv_flow(ij_couple *c, int step, ij_flow_sections *f, ij_flow_book *book,
                        double *time)
{
    if (c->partner_ch != CH_FLOW)
        return cfail(c, IJ_COUPLE_EFAIL, "coupling: %s does not receive flow states", c->service);
    if (!c->has_partner)
        return cfail(c, IJ_COUPLE_EFAIL, "coupling: %s has no partner to receive from",
                     c->service);
    int rc = wait_for(c, state_ready, step, step > 0 ? step * c->o.dt_couple : 0.0,
                      "the flow state", send_request);
    if (rc < 0)
        return rc;
    double t0 = ij_wtime();
    icejam_flow_state_t *m = take_state(c, step);
    int n = c->o.nsections;
    copy_n(f->stage, m->stage, n);
    copy_n(f->discharge, m->discharge, n);
    copy_n(f->velocity, m->velocity, n);
    copy_n(f->porous_force, m->porous_force, n);
    copy_n(f->shear_force, m->shear_force, n);
    copy_n(f->slope, m->slope, n);
    if (book) {
        book->water_volume = m->water_volume;
        book->inflow_volume = m->inflow_volume;
        book->outflow_volume = m->outflow_volume;
        book->momentum = m->momentum;
        book->ice_impulse = m->ice_impulse;
    }
    if (time)
        *time = m->time;
    c->flow_window = m->window;
    c->flow_window_error = m->window_error;
    icejam_flow_state_t_destroy(m);
    if (step >= 0 && step < c->o.nsteps && (c->flow_window < 1 || c->flow_window > c->o.nsteps - step))
        return cfail(c, IJ_COUPLE_EFAIL,
                     "coupling: %s: the flow state of step %d (t = %g s) has window = %d: a window "
                     "from step %d must be 1 .. %d base windows (docs/protocol.md, flow_state_t)",
                     c->service, step, step * c->o.dt_couple, c->flow_window, step,
                     c->o.nsteps - step);
    c->st.couple_seconds += ij_wtime() - t0;
    return 0;
}

int ij_couple_recv_ice(ij_couple *c, int step, ij_ice_sections *s, double *time)
{
    if (c->partner_ch != CH_ICE)
        return cfail(c, IJ_COUPLE_EFAIL, "coupling: %s does not receive ice states", c->service);
    if (!c->has_partner)
        return cfail(c, IJ_COUPLE_EFAIL, "coupling: %s has no partner to receive from",
                     c->service);
    int rc = wait_for(c, state_ready, step, (step + 1) * c->o.dt_couple, "the ice state",
                      send_request);
    if (rc == 0)
        rc = wait_diag(c, step);
    if (rc == 0)
        rc = wait_floes(c, step);
    if (rc < 0)
        return rc;
    double t0 = ij_wtime();
    icejam_ice_state_t *m = take_state(c, step);
    int n = c->o.nsections;
    double *dst[IJ_ICE_NFIELDS], *src[IJ_ICE_NFIELDS];
    ij_ice_sections_fields(s, dst);
    ij_ice_msg_fields(m, src);
    for (int f = 0; f < IJ_ICE_NFIELDS; f++)
        copy_n(dst[f], src[f], n);
    if (time)
        *time = m->time;
    c->ice_checkpoint = m->checkpoint != 0;
    icejam_ice_state_t_destroy(m);
    c->st.couple_seconds += ij_wtime() - t0;
    return 0;
}

int ij_couple_ice_checkpoint(const ij_couple *c) { return c->ice_checkpoint; }

int ij_couple_flow_window(const ij_couple *c, double *window_error)
{
    if (window_error)
        *window_error = c->flow_window_error;
    return c->flow_window;
}

int ij_couple_send_diag(ij_couple *c, icejam_diag_t *d)
{
    double t0 = ij_wtime();
    d->run_id = c->run_id;
    void *buf;
    int len;
    if (ENCODE(icejam_diag_t, d, &buf, &len) != 0)
        return cfail(c, IJ_COUPLE_EFAIL, "coupling: cannot encode the diagnostics");
    /* kept like a state, for the flow's requests */
    sent_slot *s = keep(c->sent_diag, d->step, buf, len);
    c->st.published[CH_DIAG]++;
    int rc = publish_raw(c, CH_DIAG, buf, len, d->step, s->sends++);
    c->st.couple_seconds += ij_wtime() - t0;
    return rc;
}

int ij_couple_send_floes(ij_couple *c, icejam_floes_t *f)
{
    double t0 = ij_wtime();
    f->run_id = c->run_id;
    c->st.published[CH_FLOES]++;
    void *buf;
    int len;
    int rc = ENCODE(icejam_floes_t, f, &buf, &len);
    if (rc == 0) {
        /* kept like a state, for the flow's requests */
        sent_slot *s = keep(c->sent_floes, f->step, buf, len);
        rc = publish_raw(c, CH_FLOES, buf, len, f->step, s->sends++);
    } else
        rc = cfail(c, IJ_COUPLE_EFAIL, "coupling: cannot encode a floe snapshot");
    c->st.couple_seconds += ij_wtime() - t0;
    return rc;
}

int ij_couple_finish(ij_couple *c, int ok, const char *text)
{
    /* The last state of a run is needed by nobody (the partner's last window
     * used the one before), so nobody would ask for it again if it were lost:
     * publish it once more for the logger. The fault injection spares this
     * copy (attempt -1 is never dropped). */
    if (ok && c->last_sent_step > -2) {
        sent_slot *s = &c->sent[ring_index(c->last_sent_step)];
        if (s->valid && s->step == c->last_sent_step &&
            publish_sealed(c, c->my_ch, s->buf, s->len) != 0)
            ij_warn("coupling: %s: re-publishing the last state failed", c->service);
        /* the same for the DEM's last diagnostics */
        s = &c->sent_diag[ring_index(c->last_sent_step)];
        if (c->my_ch == CH_ICE && s->valid && s->step == c->last_sent_step &&
            publish_sealed(c, CH_DIAG, s->buf, s->len) != 0)
            ij_warn("coupling: %s: re-publishing the last diagnostics failed", c->service);
    }
    /* The flow holds every diagnostic before it ends (in jacobi the last
     * window's came after the last ice state it used). */
    int drc = 0;
    if (ok && c->diag_seen) {
        for (int k = c->o.restart_step > 0 ? c->o.restart_step : 0; k < c->o.nsteps; k++) {
            if (c->win_len && c->win_len[k] < 1)
                continue; /* inside a longer window: nothing starts here */
            if ((drc = wait_diag(c, k)) < 0 || (drc = wait_floes(c, k)) < 0) {
                text = c->err;
                ok = 0;
                break;
            }
        }
    }
    if (c->st.unauthenticated || c->st.forged || c->st.replayed)
        ij_warn("coupling: %s: ignored %d messages without authentication, %d forged (this run's "
                "id, MAC not verifying), %d replayed",
                c->service, c->st.unauthenticated, c->st.forged, c->st.replayed);
    int rc = build_and_send_end(c, ok, text);
    publish_status(c, ok ? 1 : 2, ok ? "finished" : text);
    if (drc < 0)
        return drc;
    if (rc < 0 || !ok || !c->has_partner)
        return rc;
    rc = wait_for(c, end_ready, c->last_sent_step, c->last_time, "the end message",
                  resend_end_cb);
    if (rc == IJ_COUPLE_ESILENT) {
        ij_warn("coupling: %s: no end message from %s (every state was exchanged; the export "
                "will report it)",
                c->service, c->partner);
        return 0;
    }
    if (rc < 0)
        return rc;
    /* Linger briefly: answer a partner that missed our end (it re-sends its own
     * end, which makes our handler re-send ours). */
    double until = ij_wtime() + 2 * c->o.resend_timeout;
    if (c->drop <= 0)
        until = ij_wtime() + 0.05;
    while (ij_wtime() < until)
        if (pump(c, 10) < 0)
            break;
    return 0;
}

void ij_ice_msg_fields(const icejam_ice_state_t *m, double *f[IJ_ICE_NFIELDS])
{
    f[0] = m->bottom;
    f[1] = m->top;
    f[2] = m->porosity;
    f[3] = m->volume;
    f[4] = m->velocity;
    f[5] = m->drag;
    f[6] = m->coverage;
}

/* ---- implicit windows (docs/protocol.md, "Implicit windows") ---- */

int ij_couple_send_iterate(ij_couple *c, const ij_iterate *it)
{
    double t0 = ij_wtime();
    if (c->o.scheme != IJ_SCHEME_IMPLICIT)
        return cfail(c, IJ_COUPLE_EFAIL, "coupling: %s: iterates are for coupling.scheme implicit",
                     c->service);
    const int n = c->o.nsections, nf = it->nfields;
    double **rows = calloc((size_t)(nf > 0 ? nf : 1), sizeof(double *));
    if (!rows)
        return cfail(c, IJ_COUPLE_EFAIL, "coupling: %s: out of memory", c->service);
    for (int f = 0; f < nf; f++)
        rows[f] = it->values + (size_t)f * n;
    icejam_iterate_t m;
    m.run_id = c->run_id;
    m.step = it->step;
    m.time = it->time;
    m.service = c->service;
    m.iteration = it->iteration;
    m.decision = (int8_t)it->decision;
    m.residual = it->residual;
    m.worst_section = it->worst_section;
    m.nfields = nf;
    m.n = nf > 0 ? n : 0;
    m.values = rows;
    void *buf;
    int len;
    int rc = ENCODE(icejam_iterate_t, &m, &buf, &len);
    free(rows);
    if (rc != 0)
        return cfail(c, IJ_COUPLE_EFAIL, "coupling: %s: cannot encode iterate %d of step %d",
                     c->service, it->iteration, it->step);
    sent_slot *s = &c->sent_iter[c->iter_sends++ % IJ_COUPLE_RING];
    free(s->buf);
    *s = (sent_slot){1, it->step, it->iteration, 0, ij_wtime(), len, buf};
    c->st.iterates++;
    c->last_time = it->time;
    rc = publish_raw(c, CH_ITER, s->buf, s->len, s->step, s->sends++);
    c->st.couple_seconds += ij_wtime() - t0;
    return rc;
}

static int iter_ready(ij_couple *c, int step)
{
    (void)step;
    return c->iter_held && c->iter_held_key >= c->iter_want;
}

static int send_iter_request(ij_couple *c, int step)
{
    return send_request_for(c, CH_ITER, step);
}

int ij_couple_recv_iterate(ij_couple *c, int step, int iteration, ij_iterate *out)
{
    if (!c->has_partner || c->o.scheme != IJ_SCHEME_IMPLICIT)
        return cfail(c, IJ_COUPLE_EFAIL, "coupling: %s: no partner iterates to receive",
                     c->service);
    c->iter_want = iter_key(step, iteration);
    int rc = wait_for(c, iter_ready, step, (step + 1) * c->o.dt_couple, "the iterate",
                      send_iter_request);
    if (rc < 0)
        return rc;
    icejam_iterate_t *m = c->iter_held;
    if (c->iter_held_key != c->iter_want) {
        rc = cfail(c, IJ_COUPLE_EFAIL,
                   "coupling: %s: partner '%s' sent iteration %d of window %d while we wait for "
                   "iteration %d of window %d: the two services disagree on the iteration",
                   c->service, c->partner, m->iteration, m->step, iteration, step);
        return rc;
    }
    c->iter_held = NULL;
    c->iter_consumed = c->iter_held_key;
    c->iter_consumed_hash = c->iter_held_hash;
    out->step = m->step;
    out->time = m->time;
    out->iteration = m->iteration;
    out->decision = m->decision;
    out->residual = m->residual;
    out->worst_section = m->worst_section;
    out->nfields = m->nfields;
    for (int f = 0; f < m->nfields; f++)
        memcpy(out->values + (size_t)f * m->n, m->values[f], sizeof(double) * (size_t)m->n);
    icejam_iterate_t_destroy(m);
    return 0;
}
