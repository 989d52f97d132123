/* The DEM service's coupled mode: the DEM (dem.h) driven window by window by
 * the lockstep protocol (common/ij_couple.h, docs/protocol.md).
 *
 *   handshake
 *   build the DEM; F(-1) <- flow (open water); place the pack floating on it;
 *   publish I(-1): the initial ice, drag 0
 *   k = 0; while k < nsteps:
 *       F(k) <- flow (the water at t_k)   | prescribed_flow: from the scene
 *       its window W = F(k).window base windows (1 with fixed windows; checked
 *       against the scene, ij_window_check)
 *       dem_set_flow(F(k)); dem_advance to t_k+W in m pieces (sub-cycles
 *       with ice.dt), averaging the m samples of the sections
 *       publish I(k) (eqs 7-10, window means), diagnostics of window k,
 *       and every snapshot_interval a floe snapshot; k += W
 *   end message
 *
 * The DEM's loop is the same in both schemes: it always advances window k with
 * the water of t_k. The scheme only changes which ice the flow uses (k or
 * k-1), so in jacobi the flow's window k runs while the DEM computes it. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dem.h"
#include "dem_checkpoint.h"
#include "dem_release.h"
#include "dem_service.h"
#include "ij_channel.h"
#include "ij_couple.h"
#include "ij_couple_window.h"
#include "ij_log.h"

/* Message buffers. lcm-gen represents double a[n][3] as double ** (row
 * pointers), so every 2-D field is a flat array plus its row pointers. */
typedef struct {
    icejam_diag_t m;
    double *pier_force;       /* [npier*3] */
    double **pier_force_rows;
    double *pier_moment;
    icejam_floes_t f;
    dem_snap snap;            /* by id slot (dem_output.c) */
    double **pos_rows, **quat_rows, **vel_rows, **omega_rows, **fc_rows;
    double *pier_pos;         /* [npier*3] */
    double **pier_pos_rows;
    double *pier_r;
    int cap;
} dem_out;

static void fill_diag(dem *d, const dem_diag *g, int step, double t, double window, dem_out *o)
{
    icejam_diag_t *m = &o->m;
    m->step = step;
    m->time = t;
    for (int j = 0; j < 3; j++) {
        m->f_piers[j] = g->force[DEM_F_PIERS][j];
        m->f_bed[j] = g->force[DEM_F_BED][j];
        m->f_barrier[j] = g->force[DEM_F_BARRIER][j];
        m->f_drag[j] = g->force[DEM_F_DRAG][j];
        m->f_porous[j] = g->force[DEM_F_POROUS][j];
        m->f_pressure[j] = g->force[DEM_F_PRESSURE][j];
        m->f_gravity_buoyancy[j] = g->force[DEM_F_BUOYANCY][j] + g->force[DEM_F_GRAVITY][j];
        m->momentum_rate[j] = g->momentum_rate[j];
        m->residual[j] = g->residual[j];
    }
    dem_ice_momentum(d, m->momentum);
    m->npier = g->npier;
    for (int p = 0; p < g->npier; p++) {
        for (int j = 0; j < 3; j++)
            o->pier_force[3 * p + j] = g->pier_force[3 * p + j];
        o->pier_moment[p] = g->pier_moment[p];
    }
    m->pier_force = o->pier_force_rows;
    m->pier_moment = o->pier_moment;
    m->kinetic = g->energy.kinetic;
    m->potential = g->energy.potential;
    m->elastic = g->energy.elastic;
    m->dissipated_normal = g->energy.dissipated_normal;
    m->dissipated_friction = g->energy.dissipated_friction;
    m->fluid_work = g->energy.fluid_work;
    m->energy_inflow = g->energy.inflow;
    m->energy_outflow = g->energy.outflow;
    m->energy_error = g->energy.error;
    m->nfloes = g->nfloes;
    m->entered = g->entered;
    m->left = g->left;
    m->ncontacts = dem_ncontacts(d);
    m->max_overlap = g->max_overlap;
    m->substeps = (int)floor(window / dem_dt(d) + 0.5);
    double toff = dem_barrier_removed_at(d);
    m->barrier_removed_at = isnan(toff) ? -1.0 : toff;
}

static int send_snapshot(ij_couple *c, dem *d, int step, double t, dem_out *o)
{
    ij_h5_floes_row fr;
    if (dem_snap_fill(d, &o->snap, t, &fr) != 0)
        return -1;
    int cap = fr.nf;
    if (cap > o->cap) {
        o->cap = cap;
        o->pos_rows = realloc(o->pos_rows, sizeof(double *) * (size_t)cap);
        o->quat_rows = realloc(o->quat_rows, sizeof(double *) * (size_t)cap);
        o->vel_rows = realloc(o->vel_rows, sizeof(double *) * (size_t)cap);
        o->omega_rows = realloc(o->omega_rows, sizeof(double *) * (size_t)cap);
        o->fc_rows = realloc(o->fc_rows, sizeof(double *) * (size_t)cap);
        if (!o->pos_rows || !o->quat_rows || !o->vel_rows || !o->omega_rows || !o->fc_rows)
            return -1;
    }
    for (int i = 0; i < cap; i++) {
        o->pos_rows[i] = o->snap.pos + 3 * (size_t)i;
        o->quat_rows[i] = o->snap.quat + 4 * (size_t)i;
        o->vel_rows[i] = o->snap.vel + 3 * (size_t)i;
        o->omega_rows[i] = o->snap.omega + 3 * (size_t)i;
        o->fc_rows[i] = o->snap.fc + 3 * (size_t)i;
    }
    o->f.step = step;
    o->f.time = t;
    o->f.nf = cap;
    o->f.position = o->pos_rows;
    o->f.orientation = o->quat_rows;
    o->f.r1 = o->snap.r1;
    o->f.r2 = o->snap.r2;
    o->f.velocity = o->vel_rows;
    o->f.angular_velocity = o->omega_rows;
    o->f.contact_force = o->fc_rows;
    o->f.contacts = o->snap.nc;
    return ij_couple_send_floes(c, &o->f);
}

/* Every value of a partner's flow state must be a number: a NaN or an
 * infinity would spread through the floes it touches and give a quiet wrong
 * answer. The first one found is the error (section, chainage, step, time). */
static int flow_finite(const ij_flow_sections *f, const ij_channel *ch, int step, double t,
                       char *why, size_t len)
{
    static const char *const names[6] = {"stage", "discharge", "velocity", "porous_force",
                                         "shear_force", "slope"};
    const double *a[6] = {f->stage, f->discharge, f->velocity, f->porous_force, f->shear_force,
                          f->slope};
    for (int i = 0; i < f->n; i++)
        for (int k = 0; k < 6; k++)
            if (!isfinite(a[k][i])) {
                snprintf(why, len, "dem: the flow state of step %d (t = %g s) has %s = %g at "
                         "section %d (chainage %g m): the flow model sent a value that is not "
                         "a number (docs/protocol.md, flow_state_t)",
                         step, t, names[k], a[k][i], i, ch->x[i]);
                ij_error("%s", why);
                return -1;
            }
    return 0;
}

/* Window means. The flow needs the ice averaged over the window (docs/protocol.md,
 * "The exchange"), but dem_get_ice() gives the
 * sections at one instant. So the window is advanced in m equal pieces and the
 * m samples are averaged; drag and the diagnostics of dem_get_diag() are
 * already means over each piece, so their average is the window mean, and the
 * impulse exchanged stays exact. m is the largest of 5..1 dividing the
 * window's DEM steps, so every piece is a whole number of steps and the
 * trajectory is the one of an undivided window. */
static int samples_per_window(const ij_scene *s)
{
    long nsub = s->ice.dt > 0 ? lround(s->dt_couple / s->ice.dt) : 1;
    for (int m = 5; m > 1; m--)
        if (nsub % m == 0)
            return m;
    return 1;
}

typedef struct {
    ij_ice_sections sum;      /* sums of the samples */
    dem_diag g;               /* averaged diagnostics (pier arrays owned here) */
} window_mean;

static void ice_add(ij_ice_sections *acc, const ij_ice_sections *x, int first)
{
    double *a[IJ_ICE_NFIELDS], *b[IJ_ICE_NFIELDS];
    ij_ice_sections_fields(acc, a);
    ij_ice_sections_fields(x, b);
    for (int f = 0; f < IJ_ICE_NFIELDS; f++)
        for (int i = 0; i < acc->n; i++)
            a[f][i] = first ? b[f][i] : a[f][i] + b[f][i];
}

static void diag_add(dem_diag *acc, const dem_diag *g, int first)
{
    for (int k = 0; k < DEM_F_NKIND; k++)
        for (int j = 0; j < 3; j++)
            acc->force[k][j] = first ? g->force[k][j] : acc->force[k][j] + g->force[k][j];
    for (int j = 0; j < 3; j++) {
        acc->momentum_rate[j] = first ? g->momentum_rate[j] : acc->momentum_rate[j] + g->momentum_rate[j];
        acc->residual[j] = first ? g->residual[j] : acc->residual[j] + g->residual[j];
    }
    for (int p = 0; p < g->npier && p < acc->npier; p++) {
        for (int j = 0; j < 3; j++)
            acc->pier_force[3 * p + j] =
                first ? g->pier_force[3 * p + j] : acc->pier_force[3 * p + j] + g->pier_force[3 * p + j];
        acc->pier_moment[p] = first ? g->pier_moment[p] : acc->pier_moment[p] + g->pier_moment[p];
    }
    acc->max_overlap = first || g->max_overlap > acc->max_overlap ? g->max_overlap : acc->max_overlap;
    /* state at the end of the window: the last sample's */
    acc->t1 = g->t1;
    acc->energy = g->energy;
    acc->nfloes = g->nfloes;
    acc->entered = g->entered;
    acc->left = g->left;
}

static void window_scale(window_mean *w, ij_ice_sections *out, int m)
{
    const double f = 1.0 / m;
    double *a[IJ_ICE_NFIELDS], *b[IJ_ICE_NFIELDS];
    ij_ice_sections_fields(&w->sum, a);
    ij_ice_sections_fields(out, b);
    for (int k = 0; k < IJ_ICE_NFIELDS; k++)
        for (int i = 0; i < out->n; i++)
            b[k][i] = m == 1 ? a[k][i] : a[k][i] * f;
    if (m == 1)
        return;
    dem_diag *g = &w->g;
    for (int k = 0; k < DEM_F_NKIND; k++)
        for (int j = 0; j < 3; j++)
            g->force[k][j] *= f;
    for (int j = 0; j < 3; j++) {
        g->momentum_rate[j] *= f;
        g->residual[j] *= f;
    }
    for (int p = 0; p < g->npier; p++) {
        for (int j = 0; j < 3; j++)
            g->pier_force[3 * p + j] *= f;
        g->pier_moment[p] *= f;
    }
}

/* Window k of W base windows from the DEM's state at t_k with the water set: in m pieces, the
 * window means into ice and w (samples_per_window). tw: wall times by phase. */
static int advance_window(dem *d, int k, int W, double dtc, int m, ij_ice_sections *ice,
                          window_mean *w, double tw[5], char *why, size_t whylen)
{
    const double tk1 = (k + W) * dtc, wlen = W * dtc;
    for (int j = 0; j < m; j++) {
        double tj = j + 1 == m ? tk1 : k * dtc + (j + 1) * (wlen / m);
        double w0 = ij_wtime();
        if (dem_advance(d, tj) != 0) {
            snprintf(why, whylen, "dem: the DEM stopped in window %d (t = %g .. %g s): %s", k,
                     k * dtc, tk1, ij_log_last_error());
            return -1;
        }
        double w1 = ij_wtime();
        tw[2] += w1 - w0;
        if (dem_get_ice(d, ice) != 0)
            return -1;
        tw[3] += ij_wtime() - w1;
        ice_add(&w->sum, ice, j == 0);
        diag_add(&w->g, dem_get_diag(d), j == 0);
    }
    window_scale(w, ice, m);
    w->g.t0 = k * dtc;
    return 0;
}

/* An implicit window (docs/protocol.md, "Implicit windows"): the DEM's state
 * at t_k kept in memory; for j = 0, 1, ...: the window with the water of
 * iteration j (F(k) for j = 0, already set; else the flow's), its ice sent
 * as iteration j, the flow's decision awaited; repeat: back to t_k (a DEM
 * rebuilt from the state kept) with the water the decision carries. On
 * accept *d, ice and w are the accepted iteration's. tph_acc/tph0: the phase
 * times of the DEMs replaced, added up. */
static int implicit_window(const ij_scene *s, const ij_channel *ch, ij_couple *c, dem **d, int k,
                           int m, ij_flow_sections *fl, ij_ice_sections *ice, window_mean *w,
                           ij_iterate *it, double tw[5], double tph_acc[5], double tph0[5],
                           long rb[2], double *rb_wall, char *why, size_t whylen)
{
    const int n = ch->n;
    const double dtc = s->dt_couple, tk1 = (k + 1) * dtc;
    ij_ckpt *snap = ij_ckpt_mem("dem");
    if (!snap || dem_checkpoint_save(*d, snap) != 0) {
        snprintf(why, whylen, "dem: window %d: the DEM's state could not be kept for the "
                 "iteration: %s", k, ij_log_last_error());
        ij_ckpt_close(snap);
        return -1;
    }
    int rc = 0;
    for (int j = 0; rc == 0; j++) {
        rb[0]++;
        if (j > 0) {
            double tph[5], w0 = ij_wtime();
            dem_phase_times(*d, tph);
            dem *d2 = dem_checkpoint_restore(s, ch, snap);
            rb[1]++;
            *rb_wall += ij_wtime() - w0;
            if (!d2) {
                snprintf(why, whylen, "dem: window %d, iteration %d: %s", k, j, ij_log_last_error());
                rc = -1;
                break;
            }
            dem_free(*d);
            *d = d2;
            for (int q = 0; q < 5; q++)
                tph_acc[q] += tph[q] - tph0[q];
            dem_phase_times(*d, tph0);
            if ((rc = dem_set_flow(*d, fl)) != 0)
                break;
        }
        if ((rc = advance_window(*d, k, 1, dtc, m, ice, w, tw, why, whylen)) != 0)
            break;
        double *f[IJ_ICE_NFIELDS];
        ij_ice_sections_fields(ice, f);
        for (int q = 0; q < IJ_ICE_NFIELDS; q++)
            memcpy(it->values + (size_t)q * n, f[q], sizeof(double) * n);
        ij_iterate mine = {k, j, IJ_ITER_DEM, tk1, NAN, -1, IJ_ICE_NFIELDS, it->values};
        if ((rc = ij_couple_send_iterate(c, &mine)) != 0 ||
            (rc = ij_couple_recv_iterate(c, k, j, it)) != 0)
            break;
        if (it->decision == IJ_ITER_ACCEPT)
            break;
        if (it->decision != IJ_ITER_REPEAT || it->nfields != 6) {
            snprintf(why, whylen, "dem: the flow's decision on iteration %d of window %d is %d "
                     "with %d fields: neither accept nor repeat with the water (docs/protocol.md)",
                     j, k, it->decision, it->nfields);
            ij_error("%s", why);
            rc = -1;
            break;
        }
        double *dst[6] = {fl->stage, fl->discharge, fl->velocity, fl->porous_force,
                          fl->shear_force, fl->slope};
        for (int q = 0; q < 6; q++)
            memcpy(dst[q], it->values + (size_t)q * n, sizeof(double) * n);
        rc = flow_finite(fl, ch, k + 1, tk1, why, whylen);
    }
    ij_ckpt_close(snap);
    return rc;
}

/* The DEM's checkpoint at the boundary t_k, after I(k-1) was published (and
 * its diagnostics and snapshot): the DEM, and I(k-1), which a restart
 * publishes again (the flow of a jacobi run needs it for window k).
 * docs/protocol.md, "Checkpoint and restart". */
static int write_checkpoint(const ij_scene *s, const char *dir, int k, const dem *d,
                            const ij_ice_sections *ice)
{
    char folder[4200];
    ij_ckpt_folder(dir, k, folder, sizeof folder);
    const double tk = k * s->dt_couple, w0 = ij_wtime();
    ij_ckpt *c = ij_ckpt_create(folder, "dem", s, ice->n, k, tk);
    if (!c)
        return -1;
    double *f[IJ_ICE_NFIELDS];
    ij_ice_sections_fields(ice, f);
    int rc = dem_checkpoint_save(d, c);
    for (int j = 0; j < IJ_ICE_NFIELDS && !rc; j++) {
        char nm[80];
        snprintf(nm, sizeof nm, "coupled/ice_%s", ij_ice_field_names[j]);
        rc = ij_ckpt_put(c, nm, IJ_CKPT_F64, f[j], (size_t)ice->n, 1);
    }
    if (rc) {
        ij_ckpt_abort(c);
        return -1;
    }
    if (ij_ckpt_commit(c) != 0)
        return -1;
    ij_info("dem: checkpoint of window %d (t = %g s, %d floes) in %s (%.3f s)", k, tk, dem_nfloes(d),
            folder, ij_wtime() - w0);
    return 0;
}

/* The DEM and I(k-1) from a checkpoint; *k0: its window. Another seed in the
 * scene than in the checkpoint starts a new random stream for what follows. */
static int read_checkpoint(const ij_scene *s, const char *folder, int nsteps, dem *d,
                           ij_ice_sections *ice, int *k0)
{
    double tk;
    ij_ckpt *c = ij_ckpt_open(folder, "dem", s, ice->n, k0, &tk);
    if (!c)
        return -1;
    const int reseed = ij_ckpt_seed(c) != s->seed;
    int rc = dem_checkpoint_load(d, c, reseed, s->seed);
    if (!rc && reseed && s->restart_perturbation > 0) {
        double dke = dem_perturb_velocities(d, s->restart_perturbation);
        ij_info("dem: restart with seed %llu (the checkpoint's: %llu): floe velocities perturbed "
                "by up to %g m/s (kinetic energy %+.3g J, booked as brought in)",
                (unsigned long long)s->seed, (unsigned long long)ij_ckpt_seed(c),
                s->restart_perturbation, dke);
    }
    double *f[IJ_ICE_NFIELDS];
    ij_ice_sections_fields(ice, f);
    for (int j = 0; j < IJ_ICE_NFIELDS && !rc; j++) {
        char nm[80];
        snprintf(nm, sizeof nm, "coupled/ice_%s", ij_ice_field_names[j]);
        rc = ij_ckpt_get(c, nm, IJ_CKPT_F64, f[j], (size_t)ice->n, 1);
    }
    if (!rc && fabs(dem_time(d) - tk) > 1e-9 * (1 + tk)) {
        ij_error("checkpoint: %s: the DEM is at t = %.9g s, the checkpoint's window at %.9g s",
                 ij_ckpt_path(c), dem_time(d), tk);
        rc = -1;
    }
    if (!rc && *k0 >= nsteps) {
        ij_error("checkpoint: %s resumes at window %d, the scene's run has %d windows: nothing "
                 "left to run (raise time.duration)",
                 ij_ckpt_path(c), *k0, nsteps);
        rc = -1;
    }
    if (!rc)
        ij_info("dem: restarting at window %d (t = %g s, %d floes%s) from %s", *k0, tk, dem_nfloes(d),
                reseed ? ", a new random stream from the scene's seed" : "", folder);
    ij_ckpt_close(c);
    return rc ? -1 : 0;
}

int dem_check_restart(const ij_scene *s, const ij_channel *ch, const char *restart)
{
    dem *d = dem_create(s, ch);
    ij_ice_sections ice;
    memset(&ice, 0, sizeof ice);
    int k0 = 0, rc = d && ij_ice_sections_alloc(&ice, ch->n) == 0 ? 0 : -1;
    const int nsteps = (int)floor(s->duration / s->dt_couple + 0.5);
    if (rc == 0)
        rc = read_checkpoint(s, restart, nsteps, d, &ice, &k0);
    ij_ice_sections_free(&ice);
    dem_free(d);
    return rc == 0 ? 0 : 1;
}

int dem_run_coupled(const ij_scene *s, const ij_channel *ch, const char *ckpt_dir,
                    const char *restart)
{
    const int has_partner = !s->has_prescribed_flow;
    /* the flow model is the partner's: its hello and the results say which ran */
    ij_provenance pv = {"icejam-dem", has_partner ? "the partner's" : "prescribed_flow", s->path,
                        s->hash, s->seed, NULL};
    ij_provenance_log(&pv);
    const long ck_every = s->checkpoint_interval > 0 ? lround(s->checkpoint_interval / s->dt_couple) : 0;
    if ((ck_every > 0 || s->checkpoint_at_release) && !ckpt_dir) {
        ij_error("%s: the scene asks for checkpoints (checkpoint section): give the folder with "
                 "--checkpoint-dir DIR (launch/run.sh gives OUT/checkpoints)",
                 s->path);
        return 1;
    }
    const int n = ch->n;
    /* a restart reads its checkpoint first: the handshake carries its window */
    dem *d = NULL;
    int k0 = 0;
    ij_ice_sections ice0;
    memset(&ice0, 0, sizeof ice0);
    if (restart) {
        const int nsteps = (int)floor(s->duration / s->dt_couple + 0.5);
        d = dem_create(s, ch);
        if (!d || ij_ice_sections_alloc(&ice0, n) != 0 ||
            read_checkpoint(s, restart, nsteps, d, &ice0, &k0) != 0) {
            ij_error("dem: cannot restart from %s (above)", restart);
            dem_free(d);
            ij_ice_sections_free(&ice0);
            return 1;
        }
    }
    ij_couple_opts opt;
    ij_couple_opts_init(&opt);
    ij_couple_opts_from_scene(&opt, s, ch);
    opt.service = "dem";
    opt.partner = has_partner ? "flow" : "";
    opt.restart_step = k0;
    ij_couple *c = ij_couple_open(&opt);
    if (!c) {
        dem_free(d);
        ij_ice_sections_free(&ice0);
        return 1;
    }
    const int nsteps = opt.nsteps;
    const double dtc = s->dt_couple;
    int rc = ij_couple_handshake(c);
    char why[1400] = "";
    dem_out o;
    memset(&o, 0, sizeof o);
    ij_flow_sections fl;
    ij_ice_sections ice;
    memset(&fl, 0, sizeof fl);
    memset(&ice, 0, sizeof ice);
    if (rc == 0 && !d) {
        d = dem_create(s, ch);
        if (!d) {
            rc = -1;
            snprintf(why, sizeof why, "dem: the DEM could not be built from the scene: %s",
                     ij_log_last_error());
        }
    }
    window_mean wm;
    memset(&wm, 0, sizeof wm);
    ij_window win; /* the scene's window rules: the flow decides, the DEM checks */
    if (ij_window_init(&win, s) != 0 && rc == 0) {
        rc = -1;
        snprintf(why, sizeof why, "dem: out of memory");
    }
    int nwindows = 0;
    const int m = samples_per_window(s);
    wm.g.npier = s->ice.npiers;
    wm.g.pier_force = calloc(3 * (size_t)s->ice.npiers + 3, sizeof(double));
    wm.g.pier_moment = calloc((size_t)s->ice.npiers + 1, sizeof(double));
    if (rc == 0 && (ij_flow_sections_alloc(&fl, n) || ij_ice_sections_alloc(&ice, n) ||
                    ij_ice_sections_alloc(&wm.sum, n) || !wm.g.pier_force || !wm.g.pier_moment)) {
        rc = -1;
        snprintf(why, sizeof why, "dem: out of memory");
    }
    /* piers (static) for the snapshots and uniform floe radii from the scene */
    int np = s->ice.npiers;
    o.pier_force = calloc(3 * (size_t)np + 3, sizeof(double));
    o.pier_force_rows = calloc((size_t)np + 1, sizeof(double *));
    o.pier_moment = calloc((size_t)np + 1, sizeof(double));
    o.pier_pos = calloc(3 * (size_t)np + 3, sizeof(double));
    o.pier_pos_rows = calloc((size_t)np + 1, sizeof(double *));
    o.pier_r = calloc((size_t)np + 1, sizeof(double));
    if (!o.pier_force || !o.pier_force_rows || !o.pier_moment || !o.pier_pos ||
        !o.pier_pos_rows || !o.pier_r)
        rc = -1;
    for (int p = 0; p < np && rc == 0; p++) {
        o.pier_force_rows[p] = o.pier_force + 3 * p;
        o.pier_pos_rows[p] = o.pier_pos + 3 * p;
        ij_pier_base(s, ch, p, o.pier_pos + 3 * p, &o.pier_r[p]);
    }
    o.f.npier = np;
    o.f.pier_position = o.pier_pos_rows;
    o.f.pier_radius = o.pier_r;
    /* the barrier's equilibrium release (dem_release.h) */
    const int eq_release = s->ice.has_barrier && s->ice.barrier_release == IJ_RELEASE_EQUILIBRIUM;
    dem_release rel;
    memset(&rel, 0, sizeof rel);
    int release_reason = d ? dem_barrier_reason(d) : DEM_RELEASE_STANDING; /* (a restart's) */
    if (rc == 0 && eq_release && dem_release_init(&rel, &s->ice, ch->x, n, dtc) != 0) {
        rc = -1;
        snprintf(why, sizeof why, "dem: out of memory");
    }
    /* The criterion's history (dem_release.h) is not in a checkpoint: a
     * restart while the barrier still waits for equilibrium would release at
     * another time than the run that never stopped. Refused, not guessed. */
    if (rc == 0 && restart && eq_release && dem_barrier_standing(d)) {
        rc = -1;
        snprintf(why, sizeof why, "dem: %s holds a jam whose barrier still waits for the "
                 "equilibrium release (structure.barrier.release: equilibrium): a restart there "
                 "is not supported; restart from the checkpoint at the release "
                 "(checkpoint.at_release) or from any checkpoint after it", restart);
        ij_error("%s", why);
    }
    long snap_every = s->snapshot_interval > 0 ? lround(s->snapshot_interval / dtc) : 0;

    /* The pack floats on the open-water state F(-1) of the flow (or on the
     * prescribed flow); its aggregation is the initial ice I(-1). */
    if (rc == 0 && k0 > 0) {
        /* the state of the checkpoint: I(k0-1) again, for the flow */
        rc = ij_couple_send_ice(c, k0 - 1, k0 * dtc, &ice0);
    } else if (rc == 0) {
        if (has_partner) {
            rc = ij_couple_recv_flow(c, -1, &fl, NULL, NULL);
            if (rc == 0)
                rc = flow_finite(&fl, ch, -1, 0.0, why, sizeof why);
        } else
            dem_prescribed_flow_at(s, ch, &fl);
        if (rc == 0 && (dem_set_flow(d, &fl) != 0 || dem_prepare(d) != 0)) {
            rc = -1;
            snprintf(why, sizeof why, "dem: the initial pack could not be placed: %s",
                     ij_log_last_error());
        }
    }
    if (rc == 0 && k0 == 0) {
        if (dem_get_ice(d, &ice) != 0) {
            rc = -1;
        } else {
            for (int i = 0; i < n; i++)
                ice.drag[i] = 0.0; /* no window yet */
            rc = ij_couple_send_ice(c, -1, 0.0, &ice);
        }
    }
    if (rc == 0 && snap_every > 0 && k0 == 0)
        send_snapshot(c, d, -1, 0.0, &o);
    /* wall time by phase (the run's last info line): receiving the flow
     * (waiting included), setting the water, the steps, the aggregation, and
     * sending ice, diagnostics, snapshots and checkpoints */
    double tw[5] = {0, 0, 0, 0, 0}, tph0[5] = {0, 0, 0, 0, 0}, tph_acc[5] = {0, 0, 0, 0, 0};
    if (d)
        dem_phase_times(d, tph0);
    /* coupling.scheme implicit: each window iterated (implicit_window) */
    const int implicit = s->scheme == IJ_SCHEME_IMPLICIT && has_partner;
    ij_iterate it = {0};
    long rb[2] = {0, 0}; /* evaluations, rollbacks */
    double rb_wall = 0;  /* s, rebuilding the DEM for the rollbacks */
    if (implicit && !(it.values = malloc(sizeof(double) * IJ_ICE_NFIELDS * (size_t)n))) {
        rc = -1;
        snprintf(why, sizeof why, "dem: out of memory");
    }
    for (int k = k0, W = 1; k < nsteps && rc == 0; k += W) {
        const int barrier_before = d ? dem_barrier_on(d) : 0;
        double w0 = ij_wtime(), w1;
        if (has_partner) {
            if ((rc = ij_couple_recv_flow(c, k, &fl, NULL, NULL)) != 0 ||
                (rc = flow_finite(&fl, ch, k, k * dtc, why, sizeof why)) != 0)
                break;
            W = ij_couple_flow_window(c, NULL);
            char wwhy[600];
            if (ij_window_check(&win, k, W, wwhy, sizeof wwhy) != 0) {
                rc = -1;
                snprintf(why, sizeof why, "dem: the flow state of step %d asks for %s "
                         "(docs/protocol.md, flow_state_t.window)", k, wwhy);
                ij_error("%s", why);
                break;
            }
        } else {
            dem_prescribed_flow_at(s, ch, &fl);
        }
        const double tk1 = (k + W) * dtc, wlen = W * dtc;
        nwindows++;
        w1 = ij_wtime();
        tw[0] += w1 - w0;
        if (dem_set_flow(d, &fl) != 0) {
            rc = -1;
            break;
        }
        w0 = ij_wtime();
        tw[1] += w0 - w1;
        if (eq_release && dem_barrier_standing(d)) {
            char text[1200];
            int r = dem_release_check(&rel, k * dtc, fl.discharge, 0, text, sizeof text);
            if (r < 0) {
                rc = -1;
                snprintf(why, sizeof why, "dem: %s", text);
                ij_error("%s", why);
                break;
            }
            if (r != DEM_RELEASE_STANDING) {
                release_reason = r;
                dem_set_barrier_reason(d, r);
                if (r == DEM_RELEASE_MAX_WAIT)
                    ij_warn("dem: %s", text);
                dem_remove_barrier(d, text);
            }
        }
        if (implicit) /* (implicit windows are one base window: W = 1) */
            rc = implicit_window(s, ch, c, &d, k, m, &fl, &ice, &wm, &it, tw, tph_acc, tph0, rb,
                                 &rb_wall, why, sizeof why);
        else
            rc = advance_window(d, k, W, dtc, m, &ice, &wm, tw, why, sizeof why);
        if (rc != 0)
            break;
        w0 = ij_wtime();
        /* a checkpoint at t_k+W: every ck_every base windows, or after the
         * window the barrier went in (checkpoint.at_release); I(k) tells the flow */
        const int released = barrier_before && !dem_barrier_on(d);
        const int ck = k + W < nsteps && ((ck_every > 0 && (k + W) % ck_every == 0) ||
                                          (s->checkpoint_at_release && released));
        if ((rc = ij_couple_send_ice_ckpt(c, k, tk1, &ice, ck)) != 0)
            break;
        const dem_diag *g = &wm.g;
        if (eq_release && dem_barrier_standing(d))
            dem_release_record(&rel, g->force[DEM_F_BARRIER][0]);
        if (release_reason == DEM_RELEASE_STANDING && !isnan(dem_barrier_removed_at(d))) {
            release_reason = DEM_RELEASE_CLOCK; /* remove_at, inside dem_advance */
            dem_set_barrier_reason(d, release_reason);
        }
        fill_diag(d, g, k, tk1, wlen, &o);
        o.m.barrier_release = (int8_t)release_reason;
        if ((rc = ij_couple_send_diag(c, &o.m)) != 0)
            break;
        if (snap_every > 0 && (k + W) % snap_every == 0)
            send_snapshot(c, d, k, tk1, &o);
        if (ck && write_checkpoint(s, ckpt_dir, k + W, d, &ice) != 0) {
            rc = -1;
            snprintf(why, sizeof why, "dem: the checkpoint of window %d could not be written: %s", k + W,
                     ij_log_last_error());
            break;
        }
        ij_couple_progress(c, k + W - 1, tk1);
        tw[4] += ij_wtime() - w0;
    }
    if (rc == 0 && eq_release && dem_barrier_standing(d)) {
        char text[1200];
        dem_release_check(&rel, (nsteps - 1) * dtc, fl.discharge, 1, text, sizeof text);
        rc = -1;
        snprintf(why, sizeof why, "dem: %s", text);
        ij_error("%s", why);
    }
    dem_release_free(&rel);
    ij_window_free(&win);
    const char *text = why[0] ? why : ij_couple_error(c);
    int frc = ij_couple_finish(c, rc == 0, rc == 0 ? NULL : (text[0] ? text : "dem failed"));
    if (rc == 0 && frc == 0) {
        ij_couple_stats st;
        ij_couple_get_stats(c, &st);
        ij_info("dem: %d windows done in %.2f s (waiting for the flow %.2f s, endpoint %.3f s, "
                "%d resends); %d base windows of %g s",
                nwindows, st.wall_seconds, st.wait_seconds, st.couple_seconds, st.resends,
                nsteps - k0, dtc);
        double tph[5];
        dem_phase_times(d, tph);
        for (int q = 0; q < 5; q++) /* (with the DEMs an implicit run replaced) */
            tph[q] += tph_acc[q];
        /* (the steps' split is dem_step's: with the fused pipeline, "pairs"
         * is the exposure, the halo pairs and the wait at the barrier, and
         * the pipelined pairs are in "floes") */
        ij_info("dem: wall by phase (s): receive flow %.2f (waiting %.2f), set water %.2f, steps %.2f "
                "(list %.2f, exposure and halo pairs %.2f, pairs and floe pass %.2f, serial sums "
                "%.2f), aggregation %.2f, send and write %.2f",
                tw[0], st.wait_seconds, tw[1], tw[2], tph[0] - tph0[0], tph[1] - tph0[1],
                tph[2] - tph0[2], tph[4] - tph0[4], tw[3], tw[4]);
        if (implicit)
            ij_info("dem: implicit: %ld evaluations of %d windows, %ld rollbacks (%.3f s rebuilding "
                    "the DEM from its state in memory, %.2f ms each)",
                    rb[0], nsteps - k0, rb[1], rb_wall, rb[1] ? 1e3 * rb_wall / rb[1] : 0.0);
        if (s->ice.sleep) {
            int na;
            long long ns, nw;
            dem_sleep_counts(d, &na, &ns, &nw);
            ij_info("dem: sleeping floes: %d of %d asleep at the end; %lld put to sleep and %lld "
                    "woken in the run",
                    na, dem_nfloes(d), ns, nw);
        }
    }
    ij_couple_close(c);
    free(it.values);
    if (d)
        dem_free(d);
    ij_flow_sections_free(&fl);
    ij_ice_sections_free(&ice);
    ij_ice_sections_free(&ice0);
    ij_ice_sections_free(&wm.sum);
    free(wm.g.pier_force);
    free(wm.g.pier_moment);
    free(o.pier_force);
    free(o.pier_force_rows);
    free(o.pier_moment);
    free(o.pier_pos);
    free(o.pier_pos_rows);
    free(o.pier_r);
    dem_snap_free(&o.snap);
    free(o.pos_rows);
    free(o.quat_rows);
    free(o.vel_rows);
    free(o.omega_rows);
    free(o.fc_rows);
    return rc == 0 && frc == 0 ? 0 : 1;
}
