/* icejam-export: reading the log (two passes, docs/outputs.md) and checking
 * every event (authentication, run id, one state per step). */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "export.h"

const char *const sv_name[SV_N] = {"flow", "dem"};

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
int restart_of(const run_info *r)
{
    const int k0 = r->hello->restart_step; /* the report's test: a hello's value, any number */
    return k0 > 0 && k0 <= r->nsteps ? k0 : 0;
}

void due_steps(run_info *r)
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

int pass1(const char *path, run_info *r)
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

int setup(run_info *r, double output_interval)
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
     * so a crafted hello cannot make the exporter allocate gigabytes or loop
     * over them for minutes. Each window has its own entries: seen and due
     * flags, window length and estimate, four hashes here and the
     * iteration table's count and residual (tables_alloc): 64 bytes. */
    double table_bytes = ((double)r->nrows * (r->n + 10) * 8 * 24) + 64.0 * r->nsteps;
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

/* ---- the tables kept from the log (pass 2) ---- */


int tables_alloc(tables *t, int rows, int n, int nsteps)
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

void tables_free(tables *t)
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

void pass2(const char *path, run_info *r, tables *t, ij_h5 *h)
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

void run_info_free(run_info *r)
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
