/* Unit tests of the coupling endpoint over memq:// (one process, one lcm_t
 * shared by both endpoints; the endpoints react in their handlers, so one
 * thread drives both sides). Checks: handshake, exact transfer of states,
 * duplicates and foreign run_ids ignored, loss recovered by request,
 * a silent partner detected within its limit, a wrong fingerprint / scene /
 * malformed or crafted message (an overflowing array count, a negative
 * string length) rejected and counted, a partner failure reported;
 * authentication (docs/protocol.md): messages without a trailer, with
 * another key, with a changed byte, or received before are ignored and
 * counted; two senders with different states for one step end the run
 * naming both; key files, the replay window, the run id from the key;
 * the implicit scheme's iterates (ICEJAM_ITERATE): exact transfer, 40 %
 * loss recovered, duplicates counted, an iteration the other side does not
 * wait for refused naming both, two different iterates of one key a
 * conflict. */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <math.h>
#include <sys/stat.h>
#include <unistd.h>

#include <lcm/lcm.h>

#include "icejam_flow_state_t.h"
#include "icejam_hello_t.h"
#include "icejam_ice_state_t.h"
#include "icejam_status_t.h"
#include "icejam_end_t.h"
#include "icejam_request_t.h"
#include "icejam_diag_t.h"
#include "icejam_iterate_t.h"
#include "ij_auth.h"
#include "ij_couple.h"
#include "ij_log.h"
#include "ij_scene.h"
#include "ij_test.h"

#define NS 7
#define RUN 4242

static double chain[NS] = {0, 3, 6, 9, 12, 15, 18};

/* The run's key in these tests, and a third party holding it (the test's
 * own "flow" sender, to publish hand-made messages). */
static const unsigned char KEY[IJ_AUTH_KEYBYTES] = {
    1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16,
    17, 18, 19, 20, 21, 22, 23, 24, 25, 26, 27, 28, 29, 30, 31, 32};
static ij_auth_ctx sealer;

/* Publish `len` bytes sealed by `a` (NULL: unsealed, as a process without the key). */
static void pub(lcm_t *lcm, ij_auth_ctx *a, const char *ch, const void *buf, int len)
{
    if (!a) {
        lcm_publish(lcm, ch, buf, (unsigned)len);
        return;
    }
    int sl;
    unsigned char *sb = ij_auth_seal(a, ch, buf, len, &sl);
    lcm_publish(lcm, ch, sb, (unsigned)sl);
    free(sb);
}

#define PUB_MSG(T, lcm, a, ch, msg)                                                \
    do {                                                                           \
        int n_ = T##_encoded_size(msg);                                            \
        void *b_ = malloc((size_t)n_);                                             \
        T##_encode(b_, 0, n_, msg);                                                \
        pub(lcm, a, ch, b_, n_);                                                   \
        free(b_);                                                                  \
    } while (0)

static void opts(ij_couple_opts *o, lcm_t *lcm, const char *svc, const char *partner)
{
    ij_couple_opts_init(o);
    o->lcm = lcm;
    o->service = svc;
    o->partner = partner;
    o->run_id = RUN;
    o->key = KEY;
    o->scene_hash = 0x1234abcdULL;
    o->scene_name = "unit";
    o->scene_text = "name: unit\n";
    o->dt_couple = 0.1;
    o->nsteps = 50;
    o->resend_timeout = 0.02;
    o->silent_limit = 0.3;
    o->nsections = NS;
    o->chainage = chain;
    o->heartbeat = -1;   /* silence is what some tests need */
    o->drop_fraction = 0;
    o->quiet = 1;
}

/* A state whose every value is a distinct function of (step, field, section). */
static double val(int step, int field, int i) { return 1000.0 * step + 10.0 * field + i + 0.125; }

static void fill_flow(ij_flow_sections *f, int step)
{
    for (int i = 0; i < NS; i++) {
        f->stage[i] = val(step, 0, i);
        f->discharge[i] = val(step, 1, i);
        f->velocity[i] = val(step, 2, i);
        f->porous_force[i] = val(step, 3, i);
        f->slope[i] = val(step, 4, i);
    }
}

static int flow_ok(const ij_flow_sections *f, int step)
{
    for (int i = 0; i < NS; i++)
        if (f->stage[i] != val(step, 0, i) || f->discharge[i] != val(step, 1, i) ||
            f->velocity[i] != val(step, 2, i) || f->porous_force[i] != val(step, 3, i) ||
            f->slope[i] != val(step, 4, i))
            return 0;
    return 1;
}

static void fill_ice(ij_ice_sections *s, int step)
{
    for (int i = 0; i < NS; i++) {
        s->bottom[i] = val(step, 5, i);
        s->top[i] = val(step, 6, i);
        s->porosity[i] = val(step, 7, i);
        s->volume[i] = val(step, 8, i);
        s->velocity[i] = val(step, 9, i);
        s->drag[i] = val(step, 10, i);
        s->coverage[i] = val(step, 11, i);
    }
}

static int ice_ok(const ij_ice_sections *s, int step)
{
    for (int i = 0; i < NS; i++)
        if (s->bottom[i] != val(step, 5, i) || s->top[i] != val(step, 6, i) ||
            s->porosity[i] != val(step, 7, i) || s->volume[i] != val(step, 8, i) ||
            s->velocity[i] != val(step, 9, i) || s->drag[i] != val(step, 10, i) ||
            s->coverage[i] != val(step, 11, i))
            return 0;
    return 1;
}

static void publish_flow_raw_window(lcm_t *lcm, int64_t run, int step, const ij_flow_sections *f,
                                    int window);
static void publish_flow_raw(lcm_t *lcm, int64_t run, int step, const ij_flow_sections *f)
{
    publish_flow_raw_window(lcm, run, step, f, 1);
}

static void publish_flow_raw_window(lcm_t *lcm, int64_t run, int step, const ij_flow_sections *f,
                                    int window)
{
    icejam_flow_state_t m = {0};
    m.run_id = run;
    m.step = step;
    m.time = step * 0.1;
    m.n = NS;
    m.stage = f->stage;
    m.discharge = f->discharge;
    m.velocity = f->velocity;
    m.porous_force = f->porous_force;
    m.shear_force = f->shear_force;
    m.slope = f->slope;
    /* the bookkeeping ij_couple_send_flow sends without one */
    m.water_volume = m.inflow_volume = m.outflow_volume = m.momentum = m.ice_impulse = NAN;
    m.window = window; /* (ij_couple_send_flow's: 1) */
    m.window_error = NAN;
    PUB_MSG(icejam_flow_state_t, lcm, &sealer, IJ_CH_FLOW, &m);
}

/* The DEM's diagnostics of window k (the flow waits for them with I(k)). */
static int send_diag(ij_couple *c, int k)
{
    icejam_diag_t d;
    memset(&d, 0, sizeof d);
    d.step = k;
    d.time = (k + 1) * 0.1;
    d.barrier_removed_at = -1;
    return ij_couple_send_diag(c, &d);
}

/* An iterate's values: a distinct function of (step, iteration, field, section). */
static void fill_iter(double *v, int nf, int step, int it)
{
    for (int q = 0; q < nf; q++)
        for (int i = 0; i < NS; i++) v[q * NS + i] = 1e4 * step + 100.0 * it + 10.0 * q + i + 0.375;
}

static int iter_ok(const ij_iterate *it, int nf, int step, int iteration, int decision)
{
    double w[IJ_ICE_NFIELDS * NS];
    fill_iter(w, nf, step, iteration);
    return it->step == step && it->iteration == iteration && it->decision == decision &&
           it->nfields == nf && memcmp(it->values, w, sizeof(double) * (size_t)(nf * NS)) == 0;
}

/* The implicit scheme's iterates over their own memq bus. */
static void test_iterates(double drop)
{
    lcm_t *lcm = lcm_create("memq://");
    ij_couple_opts of, od;
    opts(&of, lcm, "flow", "dem");
    opts(&od, lcm, "dem", "flow");
    of.scheme = od.scheme = IJ_SCHEME_IMPLICIT;
    of.drop_fraction = od.drop_fraction = drop;
    of.drop_seed = 3;
    od.drop_seed = 4;
    of.silent_limit = od.silent_limit = 2.0;
    ij_couple *cf = ij_couple_open(&of), *cd = ij_couple_open(&od);
    IJ_CHECK(cf && cd && ij_couple_handshake(cf) == 0 && ij_couple_handshake(cd) == 0);
    double vd[IJ_ICE_NFIELDS * NS], vf[6 * NS], got[IJ_ICE_NFIELDS * NS];
    ij_iterate in = {0};
    in.values = got;
    /* a few windows of a few iterations: DEM ice, flow decision */
    int good = 1;
    for (int k = 0; k < 6; k++)
        for (int j = 0; j <= k % 3; j++) {
            const int accept = j == k % 3;
            fill_iter(vd, IJ_ICE_NFIELDS, k, j);
            ij_iterate d = {k, j, IJ_ITER_DEM, (k + 1) * 0.1, NAN, -1, IJ_ICE_NFIELDS, vd};
            if (ij_couple_send_iterate(cd, &d) || ij_couple_recv_iterate(cf, k, j, &in) ||
                !iter_ok(&in, IJ_ICE_NFIELDS, k, j, IJ_ITER_DEM))
                good = 0;
            fill_iter(vf, accept ? 0 : 6, k, j);
            ij_iterate f = {k, j, accept ? IJ_ITER_ACCEPT : IJ_ITER_REPEAT, (k + 1) * 0.1, 0.5, 2,
                            accept ? 0 : 6, vf};
            if (ij_couple_send_iterate(cf, &f) || ij_couple_recv_iterate(cd, k, j, &in) ||
                !iter_ok(&in, accept ? 0 : 6, k, j, f.decision) || in.residual != 0.5 ||
                in.worst_section != 2)
                good = 0;
        }
    IJ_CHECK(good);
    if (drop > 0) {
        ij_couple_stats st;
        ij_couple_get_stats(cd, &st);
        IJ_CHECK(st.dropped > 0 && st.resends > 0);
        printf("iterates with %.0f %% loss: %d dropped, %d re-sent, all received exactly\n",
               100 * drop, st.dropped, st.resends);
    } else {
        /* a duplicate of the last iterate taken: ignored, counted */
        ij_couple_stats s0, s1;
        ij_couple_get_stats(cf, &s0);
        double w[IJ_ICE_NFIELDS * NS], *rows[IJ_ICE_NFIELDS];
        fill_iter(w, IJ_ICE_NFIELDS, 5, 2);
        for (int q = 0; q < IJ_ICE_NFIELDS; q++) rows[q] = w + q * NS;
        icejam_iterate_t m = {RUN, 5, (5 + 1) * 0.1, (char *)"dem", 2, IJ_ITER_DEM, NAN, -1,
                              IJ_ICE_NFIELDS, NS, rows};
        PUB_MSG(icejam_iterate_t, lcm, &sealer, IJ_CH_ITERATE, &m);
        ij_couple_poll(cf);
        ij_couple_get_stats(cf, &s1);
        IJ_CHECK(s1.duplicates - s0.duplicates == 1);
        /* the flow waits for iteration 0 of window 6, the DEM sends iteration 1 */
        fill_iter(vd, IJ_ICE_NFIELDS, 6, 1);
        ij_iterate d = {6, 1, IJ_ITER_DEM, 0.7, NAN, -1, IJ_ICE_NFIELDS, vd};
        IJ_CHECK(ij_couple_send_iterate(cd, &d) == 0);
        IJ_CHECK(ij_couple_recv_iterate(cf, 6, 0, &in) != 0 &&
                 strstr(ij_couple_error(cf), "iteration 1 of window 6 while we wait for iteration 0 "
                                             "of window 6") != NULL);
        /* two different iterates of one key (7, 0): a conflict */
        fill_iter(vd, IJ_ICE_NFIELDS, 7, 0);
        ij_iterate d7 = {7, 0, IJ_ITER_DEM, 0.8, NAN, -1, IJ_ICE_NFIELDS, vd};
        IJ_CHECK(ij_couple_send_iterate(cd, &d7) == 0);
        ij_couple_poll(cf);
        w[3] += 1.0;
        m.step = 7;
        m.iteration = 0;
        PUB_MSG(icejam_iterate_t, lcm, &sealer, IJ_CH_ITERATE, &m);
        ij_couple_poll(cf);
        IJ_CHECK(ij_couple_recv_iterate(cf, 7, 0, &in) == IJ_COUPLE_ECONFLICT);
    }
    ij_couple_close(cf);
    ij_couple_close(cd);
    lcm_destroy(lcm);
}

int main(void)
{
    ij_log_set_program("test_endpoint");
    ij_flow_sections f, g;
    ij_ice_sections s, t;
    ij_flow_sections_alloc(&f, NS);
    ij_flow_sections_alloc(&g, NS);
    ij_ice_sections_alloc(&s, NS);
    ij_ice_sections_alloc(&t, NS);

    ij_auth_key tkey;
    memcpy(tkey.k, KEY, sizeof tkey.k);
    ij_auth_ctx_init(&sealer, &tkey, "flow");
    lcm_t *lcm = lcm_create("memq://");
    IJ_CHECK(lcm != NULL);
    if (!lcm)
        return ij_test_finish("test_endpoint");

    ij_couple_opts of, od;
    opts(&of, lcm, "flow", "dem");
    opts(&od, lcm, "dem", "flow");
    ij_couple *cf = ij_couple_open(&of);
    ij_couple *cd = ij_couple_open(&od);
    IJ_CHECK(cf && cd);

    /* 1. handshake: both return 0 */
    IJ_CHECK(ij_couple_handshake(cf) == 0);
    IJ_CHECK(ij_couple_handshake(cd) == 0);

    /* 2. lockstep exchange, gauss-seidel: the values arrive bit for bit. */
    ij_ice_sections init = s;
    fill_ice(&init, -1);
    IJ_CHECK(ij_couple_send_ice(cd, -1, 0.0, &s) == 0);
    IJ_CHECK(ij_couple_recv_ice(cf, -1, &t, NULL) == 0);
    IJ_CHECK(ice_ok(&t, -1));
    int good = 1;
    for (int k = 0; k < 10; k++) {
        fill_flow(&f, k);
        ij_flow_book b = {1.0 * k, 2, 3, 4, 5};
        if (ij_couple_send_flow(cf, k, k * 0.1, &f, &b) != 0) good = 0;
        ij_flow_book bb;
        double tt = -1;
        if (ij_couple_recv_flow(cd, k, &g, &bb, &tt) != 0 || !flow_ok(&g, k)) good = 0;
        if (bb.water_volume != 1.0 * k || tt != k * 0.1) good = 0;
        fill_ice(&s, k);
        if (ij_couple_send_ice(cd, ij_couple_ice_step_needed(cd, k), (k + 1) * 0.1, &s) != 0) good = 0;
        if (send_diag(cd, k) != 0) good = 0;
        if (ij_couple_recv_ice(cf, k, &t, NULL) != 0 || !ice_ok(&t, k)) good = 0;
    }
    IJ_CHECK(good);
    IJ_CHECK(ij_couple_ice_step_needed(cd, 5) == 5); /* gauss-seidel */

    /* 3. duplicates and 4. foreign run id: a foreign state for step 10 with
     * other values comes first, then the real one twice. */
    ij_couple_stats st0, st1;
    ij_couple_get_stats(cd, &st0);
    fill_flow(&f, 999);
    publish_flow_raw(lcm, RUN + 1, 10, &f);
    fill_flow(&f, 10);
    IJ_CHECK(ij_couple_send_flow(cf, 10, 1.0, &f, NULL) == 0);
    publish_flow_raw(lcm, RUN, 10, &f);
    IJ_CHECK(ij_couple_recv_flow(cd, 10, &g, NULL, NULL) == 0);
    IJ_CHECK(flow_ok(&g, 10));
    /* a late duplicate of an already consumed step */
    publish_flow_raw(lcm, RUN, 10, &f);
    ij_couple_poll(cd);
    ij_couple_get_stats(cd, &st1);
    IJ_CHECK(st1.foreign - st0.foreign == 1);
    IJ_CHECK(st1.duplicates - st0.duplicates == 2);

    /* 5. malformed: an ice state published on the flow channel (wrong
     * fingerprint) and a truncated buffer are rejected and counted. */
    {
        ij_couple_get_stats(cd, &st0);
        icejam_ice_state_t m = {0};
        m.run_id = RUN; m.step = 11; m.n = NS;
        m.bottom = s.bottom; m.top = s.top; m.porosity = s.porosity;
        m.volume = s.volume; m.velocity = s.velocity; m.drag = s.drag; m.coverage = s.coverage;
        PUB_MSG(icejam_ice_state_t, lcm, &sealer, IJ_CH_FLOW, &m);
        char junk[5] = {1, 2, 3, 4, 5};
        pub(lcm, &sealer, IJ_CH_FLOW, junk, sizeof junk);
        /* The crafted 96-byte datagram: a flow state of this run whose
         * section count 0x20000001 overflows LCM's generated size check
         * (8 + 8 + 4 + 8 bytes precede the count). */
        unsigned char crafted[96];
        {
            icejam_flow_state_t c = {0};
            c.run_id = RUN;
            c.step = 11;
            c.n = 0;
            int len = icejam_flow_state_t_encode(crafted, 0, sizeof crafted, &c);
            IJ_CHECK(len > 0 && len <= (int)sizeof crafted);
            memset(crafted + len, 0x41, sizeof crafted - (size_t)len);
            crafted[28] = 0x20; crafted[29] = 0; crafted[30] = 0; crafted[31] = 0x01;
        }
        pub(lcm, &sealer, IJ_CH_FLOW, crafted, sizeof crafted);
        /* A status whose string length is negative (after run_id, step, time). */
        unsigned char neg[128];
        {
            icejam_status_t c = {0};
            c.run_id = RUN;
            c.service = (char *)"flow";
            c.text = (char *)"";
            int len = icejam_status_t_encode(neg, 0, sizeof neg, &c);
            IJ_CHECK(len > 0);
            neg[28] = 0xff; neg[29] = 0xff; neg[30] = 0xff; neg[31] = 0xf0;
            pub(lcm, &sealer, IJ_CH_STATUS, neg, len);
        }
        ij_couple_poll(cd);
        ij_couple_get_stats(cd, &st1);
        IJ_CHECK(st1.rejected - st0.rejected == 4);
    }

    /* 6. loss: the flow side drops 40% of its publications (deterministic);
     * the DEM side must get every state exactly, by asking again. */
    {
        ij_couple_close(cf);
        of.drop_fraction = 0.4;
        of.drop_seed = 7;
        cf = ij_couple_open(&of);
        /* the new endpoint has an empty ring; start past the consumed steps */
        int all = 1;
        for (int k = 11; k < 41; k++) {
            fill_flow(&f, k);
            ij_couple_send_flow(cf, k, k * 0.1, &f, NULL);
            if (ij_couple_recv_flow(cd, k, &g, NULL, NULL) != 0 || !flow_ok(&g, k)) all = 0;
        }
        IJ_CHECK(all);
        ij_couple_stats sf;
        ij_couple_get_stats(cf, &sf);
        /* 30 states at 40% loss: P(no drop at all) = 0.6^30 ~ 2e-7; the
         * pattern is fixed by the seed anyway, so this is deterministic. */
        IJ_CHECK(sf.dropped > 0);
        IJ_CHECK(sf.resends > 0);
        IJ_CHECK(sf.published[1] == 30);
    }

    /* 6b. windows (flow_state_t.window): the sender refuses a window out of
     * 1 .. nsteps - step (nothing published); the receiver hands out a
     * window of 2 from step 45 and refuses one of 20 from step 47 of 50,
     * naming step, time and the field. */
    {
        fill_flow(&f, 41);
        IJ_CHECK(ij_couple_send_flow_window(cf, 41, 4.1, &f, NULL, 0, NAN) != 0);
        IJ_CHECK(ij_couple_send_flow_window(cf, 41, 4.1, &f, NULL, 10, NAN) != 0);
        fill_flow(&f, 45);
        publish_flow_raw_window(lcm, RUN, 45, &f, 2);
        IJ_CHECK(ij_couple_recv_flow(cd, 45, &g, NULL, NULL) == 0 && flow_ok(&g, 45));
        IJ_CHECK(ij_couple_flow_window(cd, NULL) == 2);
        fill_flow(&f, 47);
        publish_flow_raw_window(lcm, RUN, 47, &f, 20);
        IJ_CHECK(ij_couple_recv_flow(cd, 47, &g, NULL, NULL) != 0);
        const char *e = ij_couple_error(cd);
        IJ_CHECK(strstr(e, "step 47") != NULL && strstr(e, "window = 20") != NULL &&
                 strstr(e, "1 .. 3") != NULL);
        printf("ok: %s\n", e);
    }

    /* 7. silent partner: nobody publishes step 41; the wait ends with
     * ESILENT after silent_limit (0.3 s). Upper bound: limit + one pump
     * slice (100 ms) + slack for a loaded machine. */
    {
        double t0 = ij_wtime();
        int rc = ij_couple_recv_flow(cd, 41, &g, NULL, NULL);
        double dt = ij_wtime() - t0;
        IJ_CHECK(rc == IJ_COUPLE_ESILENT);
        IJ_CHECK(dt >= 0.3 - 0.05 && dt < 1.0);
        const char *e = ij_couple_error(cd);
        IJ_CHECK(strstr(e, "'flow'") != NULL);
        IJ_CHECK(strstr(e, "step 41") != NULL);
        IJ_CHECK(strstr(e, "t = 4.1") != NULL);
    }

    /* 8. partner failure reported by status: the waiting side stops at once. */
    {
        icejam_status_t stt = {0};
        stt.run_id = RUN; stt.step = 41; stt.service = "flow"; stt.state = 2;
        stt.text = "Newton did not converge at section 3";
        PUB_MSG(icejam_status_t, lcm, &sealer, IJ_CH_STATUS, &stt);
        double t0 = ij_wtime();
        int rc = ij_couple_recv_flow(cd, 41, &g, NULL, NULL);
        IJ_CHECK(rc == IJ_COUPLE_EPARTNER);
        IJ_CHECK(ij_wtime() - t0 < 0.2);
        IJ_CHECK(strstr(ij_couple_error(cd), "Newton") != NULL);
    }
    ij_couple_close(cf);
    ij_couple_close(cd);

    /* 9. handshake mismatch: other scene hash -> EMISMATCH naming the hash. */
    {
        ij_couple_opts o1, o2;
        opts(&o1, lcm, "flow", "dem");
        opts(&o2, lcm, "dem", "flow");
        o2.run_id = o1.run_id = RUN + 7;
        o2.scene_hash = 0x9999;
        ij_couple *a = ij_couple_open(&o1), *b = ij_couple_open(&o2);
        int ra = ij_couple_handshake(a);
        IJ_CHECK(ra == IJ_COUPLE_EMISMATCH);
        IJ_CHECK(strstr(ij_couple_error(a), "scene hash") != NULL);
        ij_couple_close(a);
        ij_couple_close(b);
    }
    /* 10. wrong fingerprint: a hand-made hello with one altered fingerprint. */
    {
        ij_couple_opts o2;
        opts(&o2, lcm, "dem", "flow");
        o2.run_id = RUN + 8;
        ij_couple *b = ij_couple_open(&o2);
        icejam_hello_t h = {0};
        char *names[8] = {"icejam.hello_t", "icejam.flow_state_t", "icejam.ice_state_t",
                          "icejam.diag_t", "icejam.floes_t", "icejam.status_t",
                          "icejam.request_t", "icejam.end_t"};
        int64_t fp[8] = {__icejam_hello_t_get_hash(), __icejam_flow_state_t_get_hash() ^ 1,
                         __icejam_ice_state_t_get_hash(), __icejam_diag_t_get_hash(),
                         __icejam_floes_t_get_hash(), __icejam_status_t_get_hash(),
                         __icejam_request_t_get_hash(), __icejam_end_t_get_hash()};
        h.run_id = RUN + 8; h.step = -1; h.service = "flow"; h.partner = "dem"; h.ready = 1;
        h.scene_hash = 0x1234abcd; h.scene_name = ""; h.scene_path = ""; h.scene_text = ""; h.flow_model = "";
        h.dt_couple = 0.1; h.nsteps = 50; h.ntypes = 8; h.type_name = names; h.fingerprint = fp;
        h.nsections = NS;
        double z[NS] = {0};
        h.chainage = z; h.z_bed = z; h.width = z; h.y_left = z; h.y_right = z;
        h.ngauges = 0;
        PUB_MSG(icejam_hello_t, lcm, &sealer, IJ_CH_HELLO, &h);
        int rb = ij_couple_handshake(b);
        IJ_CHECK(rb == IJ_COUPLE_EMISMATCH);
        IJ_CHECK(strstr(ij_couple_error(b), "flow_state_t fingerprint") != NULL);
        ij_couple_close(b);
    }

    /* 10b. section geometry: the partner's chainages shifted 5 m from section
     * 4 on are refused naming section 4 and both chainages; a bed and bank
     * tops off by 0.5 mm (within IJ_COUPLE_GEOM_TOL = 1 mm) are accepted;
     * a width the partner does not give (NaN) where we give one is refused. */
    {
        double shifted[NS], bed[NS], bed2[NS], w[NS], w_nan[NS];
        for (int i = 0; i < NS; i++) {
            shifted[i] = chain[i] + (i >= 4 ? 5.0 : 0.0);
            bed[i] = 10.0 - 0.001 * i;
            bed2[i] = bed[i] + 0.5e-3;
            w[i] = 20.0;
            w_nan[i] = NAN;
        }
        struct { const double *x, *bed, *w; int rc; const char *msg; } cases[3] = {
            {shifted, bed, w, IJ_COUPLE_EMISMATCH, "section 4 (ours at chainage 12 m) with chainage 17 m, ours 12 m"},
            {chain, bed2, w, 0, NULL},
            {chain, bed, w_nan, IJ_COUPLE_EMISMATCH, "section 0 (ours at chainage 0 m) with width nan m, ours 20 m"}};
        for (int k = 0; k < 3; k++) {
            ij_couple_opts o1, o2;
            opts(&o1, lcm, "flow", "dem");
            opts(&o2, lcm, "dem", "flow");
            o2.run_id = o1.run_id = RUN + 20 + k;
            o1.chainage = cases[k].x;
            o1.z_bed = cases[k].bed;
            o1.width = cases[k].w;
            o1.y_left = o1.y_right = bed2;
            o2.z_bed = bed;
            o2.width = w;
            o2.y_left = o2.y_right = bed;
            ij_couple *a = ij_couple_open(&o1), *b = ij_couple_open(&o2);
            int ra = ij_couple_handshake(a);
            int rb = ij_couple_handshake(b);
            IJ_CHECK(ra == cases[k].rc);
            IJ_CHECK(rb == cases[k].rc);
            if (cases[k].msg) {
                if (!strstr(ij_couple_error(b), cases[k].msg))
                    printf("case %d: dem's error: %s\n", k, ij_couple_error(b));
                IJ_CHECK(strstr(ij_couple_error(b), cases[k].msg) != NULL);
            }
            ij_couple_close(a);
            ij_couple_close(b);
        }
    }

    /* 11. jacobi schedule: the flow's window k uses the ice of window k-1. */
    {
        ij_couple_opts o1;
        opts(&o1, lcm, "flow", "");
        o1.scheme = IJ_SCHEME_JACOBI;
        ij_couple *a = ij_couple_open(&o1);
        IJ_CHECK(ij_couple_ice_step_needed(a, 0) == -1);
        IJ_CHECK(ij_couple_ice_step_needed(a, 7) == 6);
        /* partner-less: handshake and finish return at once */
        double t0 = ij_wtime();
        IJ_CHECK(ij_couple_handshake(a) == 0);
        IJ_CHECK(ij_couple_finish(a, 1, NULL) == 0);
        IJ_CHECK(ij_wtime() - t0 < 0.1);
        ij_couple_close(a);
    }

    /* 12. authentication. A fresh pair (run RUN + 20), handshake, then flow
     * states for the DEM with, before each real one, what an attacker on
     * the bus could send. Each must be ignored and counted, and the state
     * handed out must be the real one bit for bit. */
    {
        const int64_t R = RUN + 20;
        ij_couple_opts o1, o2;
        opts(&o1, lcm, "flow", "dem");
        opts(&o2, lcm, "dem", "flow");
        o1.run_id = o2.run_id = R;
        ij_couple *a = ij_couple_open(&o1), *b = ij_couple_open(&o2);
        IJ_CHECK(a && b);
        IJ_CHECK(ij_couple_handshake(a) == 0 && ij_couple_handshake(b) == 0);
        ij_couple_stats b0, b1;
        ij_couple_get_stats(b, &b0);

        /* (a) no key: the same state, unsealed, with other values */
        icejam_flow_state_t m = {0};
        ij_flow_sections bad;
        ij_flow_sections_alloc(&bad, NS);
        fill_flow(&bad, 777);
        m.run_id = R; m.step = -1; m.n = NS;
        m.stage = bad.stage; m.discharge = bad.discharge; m.velocity = bad.velocity;
        m.porous_force = bad.porous_force; m.shear_force = bad.shear_force; m.slope = bad.slope;
        PUB_MSG(icejam_flow_state_t, lcm, NULL, IJ_CH_FLOW, &m);
        /* (b) another key (a process of another run, or a guess) with this run's id */
        ij_auth_key other;
        memset(other.k, 0x5a, sizeof other.k);
        ij_auth_ctx forger;
        ij_auth_ctx_init(&forger, &other, "flow");
        PUB_MSG(icejam_flow_state_t, lcm, &forger, IJ_CH_FLOW, &m);
        /* (c) a sealed state with one stage byte changed after sealing */
        {
            int n = icejam_flow_state_t_encoded_size(&m);
            unsigned char *buf = malloc((size_t)n);
            icejam_flow_state_t_encode(buf, 0, n, &m);
            int sl;
            unsigned char *sb = ij_auth_seal(&sealer, IJ_CH_FLOW, buf, n, &sl);
            sb[40] ^= 0x01; /* inside stage[0] (fingerprint, run, step, time, n: 32 bytes) */
            lcm_publish(lcm, IJ_CH_FLOW, sb, (unsigned)sl);
            free(sb);
            free(buf);
        }
        ij_couple_poll(b);
        ij_couple_get_stats(b, &b1);
        IJ_CHECK(b1.unauthenticated - b0.unauthenticated == 1);
        IJ_CHECK(b1.forged - b0.forged == 2);
        /* the real one, recorded on the way (the attacker's copy) */
        fill_flow(&f, -1);
        IJ_CHECK(ij_couple_send_flow(a, -1, 0.0, &f, NULL) == 0);
        IJ_CHECK(ij_couple_recv_flow(b, -1, &g, NULL, NULL) == 0 && flow_ok(&g, -1));

        /* (d) replay: a recorded datagram of the test's sender sent twice;
         * the second is a replay, however it arrives */
        ij_couple_get_stats(b, &b0);
        {
            fill_flow(&f, 0);
            icejam_flow_state_t r0 = {0};
            r0.run_id = R; r0.step = 0; r0.time = 0; r0.n = NS;
            r0.stage = f.stage; r0.discharge = f.discharge; r0.velocity = f.velocity;
            r0.porous_force = f.porous_force; r0.shear_force = f.shear_force; r0.slope = f.slope;
            r0.water_volume = r0.inflow_volume = r0.outflow_volume = r0.momentum =
                r0.ice_impulse = NAN;
            r0.window = 1;
            r0.window_error = NAN;
            int n = icejam_flow_state_t_encoded_size(&r0);
            unsigned char *buf = malloc((size_t)n);
            icejam_flow_state_t_encode(buf, 0, n, &r0);
            int sl;
            unsigned char *sb = ij_auth_seal(&sealer, IJ_CH_FLOW, buf, n, &sl);
            lcm_publish(lcm, IJ_CH_FLOW, sb, (unsigned)sl);
            lcm_publish(lcm, IJ_CH_FLOW, sb, (unsigned)sl);
            ij_couple_poll(b);
            /* and once more after the step was consumed */
            IJ_CHECK(ij_couple_recv_flow(b, 0, &g, NULL, NULL) == 0 && flow_ok(&g, 0));
            lcm_publish(lcm, IJ_CH_FLOW, sb, (unsigned)sl);
            ij_couple_poll(b);
            free(sb);
            free(buf);
        }
        ij_couple_get_stats(b, &b1);
        IJ_CHECK(b1.replayed - b0.replayed == 2);

        /* (e) conflict: the test's sender and the real flow, both with the
         * key, send different states for step 1: the wait ends with
         * ECONFLICT naming both senders */
        fill_flow(&f, 1);
        publish_flow_raw(lcm, R, 1, &bad);
        IJ_CHECK(ij_couple_send_flow(a, 1, 0.1, &f, NULL) == 0);
        ij_couple_poll(b);
        int rc = ij_couple_recv_flow(b, 1, &g, NULL, NULL);
        IJ_CHECK(rc == IJ_COUPLE_ECONFLICT);
        char sa[32];
        snprintf(sa, sizeof sa, "sender %016llx", (unsigned long long)sealer.sender);
        IJ_CHECK(strstr(ij_couple_error(b), sa) != NULL);
        IJ_CHECK(strstr(ij_couple_error(b), "step 1 of run") != NULL);
        IJ_CHECK(strstr(ij_couple_error(b), "two different ICEJAM_FLOW") != NULL);
        ij_couple_get_stats(b, &b1);
        IJ_CHECK(b1.conflicts == 1);
        ij_flow_sections_free(&bad);
        ij_couple_close(a);
        ij_couple_close(b);
    }

    /* 13. the replay window alone: fresh, repeated, reordered, too old. */
    {
        ij_replay rw;
        memset(&rw, 0, sizeof rw);
        ij_auth_from fr = {"dem", 1, 0xabc, 0};
        int ok = 1;
        for (uint64_t q = 1; q <= 3; q++) {
            fr.seq = q;
            ok &= ij_replay_check(&rw, &fr) == 0;
        }
        fr.seq = 2;
        ok &= ij_replay_check(&rw, &fr) == 1;     /* seen */
        fr.seq = 1500;
        ok &= ij_replay_check(&rw, &fr) == 0;
        fr.seq = 100;
        ok &= ij_replay_check(&rw, &fr) == 1;     /* 1400 back: beyond the window */
        fr.seq = 1499;
        ok &= ij_replay_check(&rw, &fr) == 0;     /* late but new */
        ok &= ij_replay_check(&rw, &fr) == 1;
        fr.seq = 1500 - IJ_REPLAY_WINDOW + 1;
        ok &= ij_replay_check(&rw, &fr) == 0;     /* the oldest the window holds */
        fr.seq = 0;
        ok &= ij_replay_check(&rw, &fr) == 1;     /* never sealed */
        fr.sender = 0xdef; fr.seq = 2;            /* another sender has its own window */
        ok &= ij_replay_check(&rw, &fr) == 0;
        IJ_CHECK(ok);
    }

    /* 14. key files: created 0600 and read back; readable by others, or
     * not a key, refused naming the file; the run id from a key is not the
     * scene's hash and differs between keys. */
    {
        char dir[] = "/tmp/ij_keytestXXXXXX";
        IJ_CHECK(mkdtemp(dir) != NULL);
        char p1[256], p2[256], why[512];
        snprintf(p1, sizeof p1, "%s/a.key", dir);
        snprintf(p2, sizeof p2, "%s/b.key", dir);
        IJ_CHECK(ij_auth_key_create(p1, why, sizeof why) == 0);
        IJ_CHECK(ij_auth_key_create(p1, why, sizeof why) != 0); /* never overwritten */
        IJ_CHECK(ij_auth_key_create(p2, why, sizeof why) == 0);
        struct stat st;
        IJ_CHECK(stat(p1, &st) == 0 && (st.st_mode & 0777) == 0600 && st.st_size == 65);
        ij_auth_key k1, k2;
        IJ_CHECK(ij_auth_key_load(p1, &k1, why, sizeof why) == 0);
        IJ_CHECK(ij_auth_key_load(p2, &k2, why, sizeof why) == 0);
        IJ_CHECK(memcmp(k1.k, k2.k, sizeof k1.k) != 0);
        IJ_CHECK(ij_auth_run_id(&k1) != ij_auth_run_id(&k2) && ij_auth_run_id(&k1) > 0);
        chmod(p1, 0644);
        IJ_CHECK(ij_auth_key_load(p1, &k1, why, sizeof why) != 0 && strstr(why, "mode 644") &&
                 strstr(why, p1));
        FILE *fp = fopen(p2, "w");
        fputs("not a key\n", fp);
        fclose(fp);
        IJ_CHECK(ij_auth_key_load(p2, &k2, why, sizeof why) != 0 && strstr(why, "not a key"));
        /* an endpoint without a run id takes the key's */
        ij_couple_opts o1;
        opts(&o1, lcm, "flow", "");
        o1.run_id = 0;
        unsetenv("IJ_RUN_ID");
        ij_auth_key k;
        memcpy(k.k, KEY, sizeof k.k);
        ij_couple *a = ij_couple_open(&o1);
        IJ_CHECK(a && ij_couple_run_id(a) == ij_auth_run_id(&k) &&
                 ij_couple_run_id(a) != (int64_t)(o1.scene_hash & 0x7fffffffffffffffULL));
        ij_couple_close(a);
        /* no key at all: refused */
        o1.key = NULL;
        unsetenv("IJ_KEY_FILE");
        IJ_CHECK(ij_couple_open(&o1) == NULL);
        unlink(p1);
        unlink(p2);
        rmdir(dir);
    }

    lcm_destroy(lcm);
    test_iterates(0.0);
    test_iterates(0.4);
    ij_flow_sections_free(&f);
    ij_flow_sections_free(&g);
    ij_ice_sections_free(&s);
    ij_ice_sections_free(&t);
    return ij_test_finish("test_endpoint");
}
