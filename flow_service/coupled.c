/* The flow service's coupled mode: the flow model behind flow_model.h driven
 * window by window by the lockstep protocol (common/ij_couple.h,
 * docs/protocol.md).
 *
 *   handshake
 *   init(no ice); publish F(-1)          (the DEM floats its pack on it)
 *   I(-1) <- DEM (initial ice)           | no partner: ice from flow.ice
 *   init(ice I(-1)); publish F(0)
 *   k = 0; while k < nsteps (F(k) announced the window W = F(k).window):
 *       I <- DEM, step k (gauss-seidel) or k-1 (jacobi)
 *       set_ice(I); advance [t_k, t_k+W] in flow.dt sub-steps
 *       the window's error estimate and the next window (ij_couple_window.h;
 *       W = 1 with fixed windows)
 *       publish F(k+W) (+ water volume, boundary volumes, momentum, and the
 *       impulse -sum_i drag_i W dt_couple the water gave the ice); k += W
 *   end message
 *
 * Without an `ice` section the same loop runs with no partner (ice from the
 * scene's flow.ice, like --standalone) and only publishes, so the launcher's
 * logger records a complete log for icejam-export.
 *
 * flow_run_replay() uses the same loop with the ice read from a log. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <lcm/eventlog.h>

#include "ij_auth.h"
#include "ij_eventlog.h"

#include "flow_model.h"
#include "flow_replay.h"
#include "flow_service.h"
#include "icejam_hello_t.h"
#include "icejam_schema.h"
#include "icejam_ice_state_t.h"
#include "ij_channel.h"
#include "ij_couple.h"
#include "ij_couple_window.h"
#include "flow_output.h"
#include "ij_h5.h"
#include "ij_log.h"
#include "implicit.h"
#include "prescribed_ice.h"

enum { ICE_PARTNER, ICE_PRESCRIBED, ICE_REPLAY };

typedef struct flow_run flow_run;
static int run_windows(flow_run *r);
static int replay_window(flow_run *r, int k);

/* Ice states read from a log: [nsteps+1][6][n], index step+1, and the step
 * each one's window ends at (from its time). */
typedef struct {
    int nsteps, n, scheme;
    double dt;
    double *data;
    unsigned char *have;
    int *end;
} replay_ice;

struct flow_run {
    const ij_scene *s;
    ij_channel ch;
    int have_ch;
    const flow_model_ops *ops;
    ij_flow_book book;        /* the books of the last state published (or written) */
    void *m;
    ij_couple *c;              /* NULL in a replay */
    int ice_mode;
    const replay_ice *rp;
    ij_ice_sections ice;
    ij_flow_sections fl;
    flow_writer out;           /* out.h5 NULL: no results file */
    long every;                /* windows between result rows */
    int nsteps;
    int scheme;
    const char *ckpt_dir;      /* checkpoints written under it (NULL: none) */
    long ckpt_every;           /* windows between checkpoints (0: none) */
    const char *restart;       /* checkpoint folder to resume from (NULL: from the start) */
    int k0;                    /* the first window of this run */
    int have;                  /* step of the ice held in ice (-2: none) */
    ij_ice_sections ice_prev;  /* jacobi: the ice before the last one taken (checkpoints);
                                  implicit: I(k) as the DEM published it, to compare */
    flow_implicit *fi;         /* coupling.scheme implicit (NULL otherwise) */
    ij_flow_sections water;    /* implicit: the water of the next iteration */
    double *iter_values;       /* implicit: an iterate's fields [IJ_ICE_NFIELDS * n] */
    int *win_iterations;       /* implicit: evaluations of each window [nsteps] */
    double *win_residual;      /* implicit: the accepted residual of each window [nsteps] */
    ij_window win;             /* the coupling windows (ij_couple_window.h) */
    ij_flow_sections fl_start; /* the water at the start of the window under way */
    ij_ice_sections ice_held;  /* the ice held for the window before it */
    int nwindows;
    int nover;                 /* windows whose estimate exceeded twice the tolerance */
    char err[2600];
    double wall_step; /* s, wall time in the model's steps */
};

static int replay_get(const flow_run *r, int step, ij_ice_sections *out)
{
    const replay_ice *rp = r->rp;
    if (step < -1 || step >= rp->nsteps || !rp->have[step + 1]) {
        ij_error("replay: the log holds no ice state for step %d (t = %g s): the recorded run is "
                 "incomplete (see icejam-export's report)",
                 step, (step + 1) * rp->dt);
        return -1;
    }
    const int n = rp->n;
    const double *base = rp->data + (size_t)(step + 1) * IJ_ICE_NFIELDS * n;
    double *dst[IJ_ICE_NFIELDS];
    ij_ice_sections_fields(out, dst);
    for (int f = 0; f < IJ_ICE_NFIELDS; f++)
        memcpy(dst[f], base + (size_t)f * n, sizeof(double) * n);
    return 0;
}

/* HDF5 rows (only with out_path): the shared writer of flow_output.c. */
static int write_rows(flow_run *r, double t)
{
    if (!r->out.h5)
        return 0;
    return flow_writer_row(&r->out, t, r->ops, r->m, &r->fl, &r->ice, &r->book);
}

/* F(step): the ice of the window before t_step acted over that window,
 * `done` base windows (none before F(1)); it announces the window under way
 * in r->win (from step) and the estimate that chose it. */
static int publish(flow_run *r, int step, double t, int done)
{
    if (flow_book(r->ops, r->m, &r->ice, step <= 0 ? 0.0 : done * r->s->dt_couple, &r->book))
        return -1;
    if (!r->c)
        return 0;
    return ij_couple_send_flow_window(r->c, step, t, &r->fl, &r->book,
                                      step >= 0 && step < r->nsteps ? r->win.m : 0, r->win.err);
}

/* The flow's checkpoint at the boundary t_k, after F(k) was published, before
 * window k is advanced: the model, and the ice F(k) took its impulse from
 * (I(k-1) in gauss-seidel, I(k-2) in jacobi) with its step (`have`).
 * docs/protocol.md, "Checkpoint and restart". */
static int write_checkpoint(flow_run *r, int k, const ij_ice_sections *ice, int have)
{
    char folder[4200];
    ij_ckpt_folder(r->ckpt_dir, k, folder, sizeof folder);
    const double tk = k * r->s->dt_couple, w0 = ij_wtime();
    ij_ckpt *c = ij_ckpt_create(folder, "flow", r->s, r->ch.n, k, tk);
    if (!c) return -1;
    double *f[IJ_ICE_NFIELDS];
    ij_ice_sections_fields(ice, f);
    double wst[IJ_WINDOW_NSTATE];
    ij_window_state(&r->win, wst);
    int rc = r->ops->save(r->m, c) || ij_ckpt_put_i64(c, "coupled.ice_step", have) ||
             ij_ckpt_put(c, "coupled/window_state", IJ_CKPT_F64, wst, IJ_WINDOW_NSTATE, 1) ||
             (r->fi && flow_implicit_save(r->fi, c));
    for (int k2 = 0; k2 < IJ_ICE_NFIELDS && !rc; k2++) {
        char nm[80];
        snprintf(nm, sizeof nm, "coupled/ice_%s", ij_ice_field_names[k2]);
        rc = ij_ckpt_put(c, nm, IJ_CKPT_F64, f[k2], (size_t)r->ch.n, 1);
    }
    if (rc) {
        ij_ckpt_abort(c);
        snprintf(r->err, sizeof r->err, "flow: the checkpoint of window %d could not be written: %s",
                 k, ij_log_last_error());
        return -1;
    }
    if (ij_ckpt_commit(c) != 0) return -1;
    ij_info("flow: checkpoint of window %d (t = %g s) in %s (%.3f s)", k, tk, folder, ij_wtime() - w0);
    return 0;
}

/* The model and the held ice from a checkpoint; r->k0 becomes its window. */
static int read_checkpoint(flow_run *r)
{
    double tk;
    ij_ckpt *c = ij_ckpt_open(r->restart, "flow", r->s, r->ch.n, &r->k0, &tk);
    if (!c) return -1;
    int64_t have = 0;
    double *f[IJ_ICE_NFIELDS];
    ij_ice_sections_fields(&r->ice, f);
    double wst[IJ_WINDOW_NSTATE];
    int rc = r->ops->load(r->m, c) || ij_ckpt_get_i64(c, "coupled.ice_step", &have) ||
             ij_ckpt_get(c, "coupled/window_state", IJ_CKPT_F64, wst, IJ_WINDOW_NSTATE, 1) ||
             (r->fi && flow_implicit_load(r->fi, c));
    if (!rc && (ij_window_set_state(&r->win, wst) != 0 || r->win.k != r->k0)) {
        ij_error("checkpoint: %s: coupled/window_state is not a window from step %d",
                 ij_ckpt_path(c), r->k0);
        rc = 1;
    }
    /* a restart's scene may land windows elsewhere (other output, snapshot
       or checkpoint intervals, a shorter run): the saved window, cut to them */
    if (!rc && r->win.m > ij_window_limit(&r->win, r->k0))
        r->win.m = ij_window_limit(&r->win, r->k0);
    for (int k = 0; k < IJ_ICE_NFIELDS && !rc; k++) {
        char nm[80];
        snprintf(nm, sizeof nm, "coupled/ice_%s", ij_ice_field_names[k]);
        rc = ij_ckpt_get(c, nm, IJ_CKPT_F64, f[k], (size_t)r->ch.n, 1);
    }
    /* the ice held: of the window before (gauss-seidel; it started
       m_prev base windows earlier), or of the one before that (jacobi) */
    const int mp = r->win.m_prev > 0 ? r->win.m_prev : 1;
    if (!rc && r->ice_mode == ICE_PARTNER && (have < r->k0 - mp - 1 || have > r->k0 - mp)) {
        ij_error("checkpoint: %s: its ice is of window %lld, not of %d or %d", ij_ckpt_path(c),
                 (long long)have, r->k0 - mp - 1, r->k0 - mp);
        rc = 1;
    }
    if (!rc && r->k0 >= r->nsteps) {
        ij_error("checkpoint: %s resumes at window %d, the scene's run has %d windows: nothing "
                 "left to run (raise time.duration)",
                 ij_ckpt_path(c), r->k0, r->nsteps);
        rc = 1;
    }
    ij_ckpt_close(c);
    if (rc) {
        snprintf(r->err, sizeof r->err, "flow: cannot restart from %s: %s", r->restart,
                 ij_log_last_error());
        return -1;
    }
    r->have = (int)have;
    ij_info("flow: restarting at window %d (t = %g s) from %s", r->k0, tk, r->restart);
    return 0;
}

/* The loop shared by coupled, flow-alone and replay runs. */
static int run_loop(flow_run *r)
{
    const ij_scene *s = r->s;
    const double dtc = s->dt_couple;
    const double t0 = 0.0;
    if (r->restart) { /* the state at t_k0 and the ice it used: publish F(k0) again */
        if (r->ops->state(r->m, &r->fl) || publish(r, r->k0, r->k0 * dtc, r->win.m_prev))
            return -1;
        return run_windows(r);
    }
    /* Initial state. The DEM places its floes on the water, and the water's
     * steady state depends on the ice: so first the open-water steady state,
     * published as F(-1); the DEM floats its pack on it and answers with I(-1);
     * then the steady state under that ice is F(0). A replay repeats the same
     * two solves, so that its Newton starts from the same guess. */
    if (r->ice_mode == ICE_PARTNER || r->ice_mode == ICE_REPLAY) {
        if (r->ops->init(r->m, t0, NULL) != 0) {
            snprintf(r->err, sizeof r->err, "flow: no open-water steady state (%s)",
                     r->ops->message ? r->ops->message(r->m) : "");
            return -1;
        }
        if (r->ops->state(r->m, &r->fl))
            return -1;
        for (int i = 0; i < r->ch.n; i++)
            r->ice.drag[i] = 0.0;
        if (r->ice_mode == ICE_PARTNER) {
            if (publish(r, -1, t0, 0) != 0 || ij_couple_recv_ice(r->c, -1, &r->ice, NULL) != 0)
                return -1;
        } else if (replay_get(r, -1, &r->ice) != 0) {
            return -1;
        }
    } else {
        if (r->ops->state(r->m, &r->fl))
            return -1;
        flow_prescribed_ice(s, &r->ch, r->fl.stage, t0, &r->ice);
    }
    if (r->ops->init(r->m, t0, &r->ice) != 0) {
        snprintf(r->err, sizeof r->err, "flow: no initial steady state for the initial ice (%s)",
                 r->ops->message ? r->ops->message(r->m) : "");
        return -1;
    }
    if (r->ops->state(r->m, &r->fl))
        return -1;
    if (r->ice_mode == ICE_PRESCRIBED)
        flow_prescribed_ice(s, &r->ch, r->fl.stage, t0, &r->ice);
    ij_window_scales(&r->win, &r->ch, &r->fl);
    ij_window_first(&r->win, 0);
    if (r->ice_mode == ICE_REPLAY && replay_window(r, 0) < 1)
        return -1;
    if (publish(r, 0, t0, 0) || write_rows(r, t0))
        return -1;
    r->have = -1;
    return run_windows(r);
}

/* The window from step k, W base windows, in `sub` steps of the model per
 * base window with the ice held; the state at its end into r->fl. */
static int advance_window(flow_run *r, int k, int W, int sub)
{
    const double dtc = r->s->dt_couple, tk = k * dtc, h = dtc / sub;
    const double ws = ij_wtime();
    for (int j = 0; j < sub * W; j++) {
        double t = tk + j * h;
        if (r->ops->set_ice(r->m, &r->ice))
            return -1;
        int rc = r->ops->step(r->m, t, h);
        if (rc != 0) {
            snprintf(r->err, sizeof r->err,
                     "flow: %s step failed at t = %g s (window from step %d): %s", r->ops->name,
                     t, k, r->ops->message ? r->ops->message(r->m) : "see above");
            ij_error("%s", r->err);
            return -1;
        }
    }
    r->wall_step += ij_wtime() - ws;
    return r->ops->state(r->m, &r->fl);
}

/* An implicit window (implicit.h; docs/protocol.md, "Implicit windows"):
 * for j = 0, 1, ...: the DEM's ice of iteration j, the window from the
 * model's state at t_k (rolled back for j > 0), the residual, and the
 * decision sent back: accept, or repeat with the next water. Then I(k) as
 * the DEM publishes it, which must be the accepted iteration's ice bit for
 * bit; r->fl is F(k+1). */
static int implicit_window(flow_run *r, int k, int sub)
{
    const ij_scene *s = r->s;
    const int n = r->ch.n, maxit = s->implicit.max_iterations;
    const double tk1 = (k + 1) * s->dt_couple;
    ij_ckpt *snap = flow_model_snapshot(r->ops, r->m);
    if (!snap) {
        snprintf(r->err, sizeof r->err, "flow: window %d: %s", k, ij_log_last_error());
        return -1;
    }
    flow_implicit_start(r->fi, &r->fl);
    ij_iterate it = {0};
    it.values = r->iter_values;
    int rc = 0, accepted = 0, j = 0;
    double R = 0;
    int worst = 0, wq = 0;
    for (j = 0; j < maxit && rc == 0; j++) {
        if ((rc = ij_couple_recv_iterate(r->c, k, j, &it)) != 0)
            break;
        double *f[IJ_ICE_NFIELDS];
        ij_ice_sections_fields(&r->ice, f);
        for (int q = 0; q < IJ_ICE_NFIELDS; q++)
            memcpy(f[q], it.values + (size_t)q * n, sizeof(double) * n);
        if (j > 0 && (rc = flow_model_rollback(r->ops, s, &r->ch, &r->m, snap)) != 0) {
            snprintf(r->err, sizeof r->err, "flow: window %d: %s", k, ij_log_last_error());
            break;
        }
        if ((rc = advance_window(r, k, 1, sub)) != 0)
            break;
        const int more = flow_implicit_evaluate(r->fi, &r->fl, &r->water, &R, &worst, &wq);
        ij_debug("flow: implicit window %d, iteration %d: residual %.3g, largest in %s at section %d",
                 k, j, R, flow_implicit_names[wq], worst);
        ij_iterate d = {k, j, more ? IJ_ITER_REPEAT : IJ_ITER_ACCEPT, tk1, R, worst, 0, NULL};
        if (more && j + 1 == maxit) {
            snprintf(r->err, sizeof r->err,
                     "flow: implicit window %d (t = %g .. %g s) did not converge in %d iterations "
                     "(coupling.implicit.max_iterations): relative residual %.3g > tolerance "
                     "%.3g, largest in %s at section %d (chainage %g m); a shorter window "
                     "(time.dt_couple), a larger max_iterations or reuse of earlier windows "
                     "(coupling.implicit.reuse) would help",
                     k, k * s->dt_couple, tk1, maxit, R, s->implicit.tolerance,
                     flow_implicit_names[wq], worst, r->ch.x[worst]);
            ij_error("%s", r->err);
            rc = -1;
            break;
        }
        if (more) {
            const double *src[6] = {r->water.stage, r->water.discharge, r->water.velocity,
                                    r->water.porous_force, r->water.shear_force, r->water.slope};
            for (int q = 0; q < 6; q++)
                memcpy(r->iter_values + (size_t)q * n, src[q], sizeof(double) * n);
            d.nfields = 6;
            d.values = r->iter_values;
        }
        if ((rc = ij_couple_send_iterate(r->c, &d)) != 0)
            break;
        if (!more) {
            accepted = 1;
            break;
        }
    }
    ij_ckpt_close(snap);
    if (rc != 0 || !accepted)
        return -1;
    r->win_iterations[k] = j + 1;
    r->win_residual[k] = R;
    /* I(k) on ICEJAM_ICE: the accepted iteration's ice (the log's, the replay's) */
    if (ij_couple_recv_ice(r->c, k, &r->ice_prev, NULL) != 0)
        return -1;
    double *a[IJ_ICE_NFIELDS], *b[IJ_ICE_NFIELDS];
    ij_ice_sections_fields(&r->ice, a);
    ij_ice_sections_fields(&r->ice_prev, b);
    for (int q = 0; q < IJ_ICE_NFIELDS; q++)
        if (memcmp(a[q], b[q], sizeof(double) * n) != 0) {
            snprintf(r->err, sizeof r->err,
                     "flow: the DEM's ice state of window %d (t = %g s) differs in %s from the "
                     "iteration %d it accepted: the two services disagree on the iteration",
                     k, tk1, ij_ice_field_names[q], j);
            ij_error("%s", r->err);
            return -1;
        }
    return 0;
}

/* Replay: the window of step k is the one the recorded run took (its ice
 * state's end), so every ice state the loop asks for is in the log. */
static int replay_window(flow_run *r, int k)
{
    const replay_ice *rp = r->rp;
    int m = k >= 0 && k < rp->nsteps && rp->have[k + 1] ? rp->end[k + 1] - k : 0;
    if (m < 1) {
        ij_error("replay: the log holds no ice state for the window from step %d (t = %g s): the "
                 "recorded run is incomplete (see icejam-export's report)",
                 k, k * rp->dt);
        return -1;
    }
    r->win.m = m;
    return m;
}

static void copy_sections(double *const *dst, double *const *src, int nf, int n)
{
    for (int f = 0; f < nf; f++)
        memcpy(dst[f], src[f], sizeof(double) * (size_t)n);
}

/* Keep the water at the start of the window and the ice held for the window
 * before: the estimate compares them with what the window ends with. */
static void keep_start(flow_run *r)
{
    double *a[IJ_ICE_NFIELDS], *b[IJ_ICE_NFIELDS];
    ij_ice_sections_fields(&r->ice, a);
    ij_ice_sections_fields(&r->ice_held, b);
    copy_sections(b, a, IJ_ICE_NFIELDS, r->ch.n);
    double *fa[3] = {r->fl.stage, r->fl.discharge, r->fl.velocity};
    double *fb[3] = {r->fl_start.stage, r->fl_start.discharge, r->fl_start.velocity};
    copy_sections(fb, fa, 3, r->ch.n);
}

/* Windows from k0 to the end; the window from k is r->win.m base windows. */
static int run_windows(flow_run *r)
{
    const ij_scene *s = r->s;
    const double dtc = s->dt_couple;
    const double t0 = 0.0;
    /* flow sub-steps per base window: flow.dt divides dt_couple (scene_flow.c checks) */
    double fdt = s->flow.dt > 0 ? s->flow.dt : dtc;
    int sub = (int)floor(dtc / fdt + 0.5);
    if (sub < 1)
        sub = 1;
    int have = r->have, flag_prev = 0;
    double w0 = ij_wtime(), next_report = w0 + 10;
    for (int k = r->k0, W = 1; k < r->nsteps; k += W) {
        W = r->win.m;
        const double tk1 = t0 + (k + W) * dtc;
        int need = r->scheme == IJ_SCHEME_JACOBI ? k - 1 : k, implicit_done = 0;
        keep_start(r);
        /* the checkpoint of t_k: every ckpt_every base windows, or when the
         * DEM flagged it in the ice before: known at the top of window k in
         * gauss-seidel (that ice came for the window before), taken now in
         * jacobi (which keeps the ice before it: the checkpoint holds the ice
         * F(k) was published with) */
        const int due = k > r->k0 && r->ckpt_every > 0 && k % r->ckpt_every == 0;
        double tice = tk1;
        if (r->ice_mode == ICE_PARTNER && need > have && r->scheme == IJ_SCHEME_JACOBI) {
            const int have_prev = have;
            double *a[IJ_ICE_NFIELDS], *b[IJ_ICE_NFIELDS];
            ij_ice_sections_fields(&r->ice, a);
            ij_ice_sections_fields(&r->ice_prev, b);
            copy_sections(b, a, IJ_ICE_NFIELDS, r->ch.n);
            if (ij_couple_recv_ice(r->c, need, &r->ice, NULL) != 0)
                return -1;
            have = need;
            if (k > r->k0 && (due || ij_couple_ice_checkpoint(r->c)) &&
                write_checkpoint(r, k, &r->ice_prev, have_prev) != 0)
                return -1;
        } else if (r->ice_mode == ICE_PARTNER && need > have) {
            if (k > r->k0 && (due || flag_prev) && write_checkpoint(r, k, &r->ice, have) != 0)
                return -1;
            if (r->fi) { /* (implicit windows are one base window: W = 1) */
                if (implicit_window(r, k, sub) != 0)
                    return -1;
                implicit_done = 1;
            } else if (ij_couple_recv_ice(r->c, need, &r->ice, &tice) != 0) {
                return -1;
            }
            have = need;
            flag_prev = ij_couple_ice_checkpoint(r->c);
        } else {
            if (due && write_checkpoint(r, k, &r->ice, have) != 0) /* (never in a replay) */
                return -1;
            if (r->ice_mode == ICE_REPLAY && need > have) {
                if (replay_get(r, need, &r->ice) != 0)
                    return -1;
                have = need;
            } else if (r->ice_mode == ICE_PRESCRIBED) {
                flow_prescribed_ice(s, &r->ch, r->fl.stage, tk1, &r->ice);
            }
        }
        /* the DEM's ice of this window ends where the window announced does */
        if (fabs(tice - tk1) > 1e-9 * (1.0 + tk1)) {
            snprintf(r->err, sizeof r->err,
                     "flow: the DEM's ice state of step %d ends at t = %.9g s, the window F(%d) "
                     "announced (%d base windows) at %.9g s: the partner does not follow "
                     "flow_state_t.window (docs/protocol.md)",
                     k, tice, k, W, tk1);
            ij_error("%s", r->err);
            return -1;
        }
        if (!implicit_done && advance_window(r, k, W, sub) != 0)
            return -1;
        /* the estimate of this window, and the next one (ij_couple_window.h) */
        const double e = ij_window_error(&r->win, &r->fl_start, &r->fl, &r->ice_held, &r->ice,
                                         NULL, NULL);
        r->nwindows++;
        r->nover += r->win.adaptive && e > 2.0 * r->win.tol;
        if (k + W < r->nsteps) {
            ij_window_next(&r->win, e);
            if (r->ice_mode == ICE_REPLAY && replay_window(r, k + W) < 1)
                return -1;
        } else {
            r->win.err = e;
        }
        if (publish(r, k + W, tk1, W))
            return -1;
        if (r->c)
            ij_couple_progress(r->c, k + W - 1, tk1);
        if ((k + W) % r->every == 0 || k + W == r->nsteps) {
            if (r->ice_mode == ICE_PRESCRIBED)
                flow_prescribed_ice(s, &r->ch, r->fl.stage, tk1, &r->ice);
            if (write_rows(r, tk1))
                return -1;
        }
        if (!r->c && ij_wtime() > next_report) {
            ij_info("t = %.1f of %.1f s", tk1, s->duration);
            next_report += 10;
        }
    }
    return 0;
}

static int setup(flow_run *r, const ij_scene *s, const char *model_name, const char *out_path)
{
    memset(r, 0, sizeof *r);
    r->s = s;
    if (ij_channel_build(s, &r->ch) != 0)
        return -1;
    r->have_ch = 1;
    r->ops = flow_model_find(model_name);
    if (!r->ops) {
        ij_error("%s: flow model '%s' is unknown", s->path, model_name);
        return -1;
    }
    ij_info("flow: model '%s' (%s)", r->ops->name, r->ops->summary);
    ij_provenance pv = {"icejam-flow", r->ops->name, s->path, s->hash, s->seed, NULL};
    ij_provenance_log(&pv);
    const int n = r->ch.n;
    if (ij_ice_sections_alloc(&r->ice, n) || ij_ice_sections_alloc(&r->ice_prev, n) ||
        ij_ice_sections_alloc(&r->ice_held, n) || ij_flow_sections_alloc(&r->fl, n) ||
        ij_flow_sections_alloc(&r->fl_start, n) || ij_window_init(&r->win, s) != 0)
        return -1;
    r->nsteps = (int)floor(s->duration / s->dt_couple + 0.5);
    if (s->scheme == IJ_SCHEME_IMPLICIT && s->has_ice) {
        r->fi = flow_implicit_create(s, &r->ch);
        r->iter_values = malloc(sizeof(double) * IJ_ICE_NFIELDS * (size_t)n);
        r->win_iterations = calloc((size_t)r->nsteps + 1, sizeof(int));
        r->win_residual = calloc((size_t)r->nsteps + 1, sizeof(double));
        if (!r->fi || ij_flow_sections_alloc(&r->water, n) || !r->iter_values ||
            !r->win_iterations || !r->win_residual) {
            ij_error("flow: out of memory for the implicit coupling");
            return -1;
        }
    }
    r->scheme = s->scheme;
    r->every = lround(s->output_interval / s->dt_couple);
    if (r->every < 1)
        r->every = 1;
    if (r->ops->create(s, &r->ch, &r->m) != 0)
        return -1;
    if (out_path) {
        if (flow_writer_open(&r->out, out_path, s, &r->ch, r->ops->name, "icejam-flow") != 0)
            return -1;
    }
    return 0;
}

static int teardown(flow_run *r, int code)
{
    if (flow_writer_close(&r->out) != 0)
        code = 1;
    if (r->m)
        r->ops->destroy(r->m);
    ij_ice_sections_free(&r->ice);
    ij_ice_sections_free(&r->ice_prev);
    ij_ice_sections_free(&r->ice_held);
    ij_flow_sections_free(&r->fl);
    flow_implicit_free(r->fi);
    ij_flow_sections_free(&r->water);
    free(r->iter_values);
    free(r->win_iterations);
    free(r->win_residual);
    ij_flow_sections_free(&r->fl_start);
    ij_window_free(&r->win);
    if (r->have_ch)
        ij_channel_free(&r->ch);
    return code;
}

/* Checkpointing needs the model's save/load and, with an interval, a folder. */
static int checkpoint_setup(flow_run *r, const char *ckpt_dir, const char *restart)
{
    const ij_scene *s = r->s;
    r->ckpt_every = s->checkpoint_interval > 0 ? lround(s->checkpoint_interval / s->dt_couple) : 0;
    r->ckpt_dir = ckpt_dir;
    r->restart = restart;
    const int wanted = r->ckpt_every > 0 || s->checkpoint_at_release;
    if ((wanted || restart) && (!r->ops->save || !r->ops->load)) {
        ij_cfg *cf = (ij_cfg *)&s->cfg;
        const ij_node *m = ij_cfg_map(cf, cf->root, "checkpoint", 0);
        if (m)
            ij_cfg_fail(cf, m, r->ckpt_every > 0 ? "interval" : "at_release",
                        "flow model '%s' cannot be checkpointed (it has no save/load "
                        "operations): remove the checkpoint section or choose flow.model "
                        "preissmann or diffusive", r->ops->name);
        ij_error("%s", m ? cf->msg : "flow: this flow model cannot restart from a checkpoint");
        return -1;
    }
    if (wanted && !ckpt_dir) {
        ij_error("%s: the scene asks for checkpoints (checkpoint section): give the folder with "
                 "--checkpoint-dir DIR (launch/run.sh gives OUT/checkpoints)", s->path);
        return -1;
    }
    return 0;
}

int flow_run_coupled(const ij_scene *s, const char *model_name, const char *out_path,
                     const char *ckpt_dir, const char *restart)
{
    flow_run r;
    if (setup(&r, s, model_name, out_path) != 0)
        return teardown(&r, 1);
    if (checkpoint_setup(&r, ckpt_dir, restart) != 0)
        return teardown(&r, 1);
    r.ice_mode = s->has_ice ? ICE_PARTNER : ICE_PRESCRIBED;
    if (restart && read_checkpoint(&r) != 0) {
        ij_error("%s", r.err);
        return teardown(&r, 1);
    }
    ij_couple_opts o;
    ij_couple_opts_init(&o);
    ij_couple_opts_from_scene(&o, s, &r.ch);
    o.flow_model = r.ops->name;
    o.service = "flow";
    o.partner = s->has_ice ? "dem" : "";
    o.restart_step = restart ? r.k0 : 0;
    r.c = ij_couple_open(&o);
    if (!r.c)
        return teardown(&r, 1);
    int rc = ij_couple_handshake(r.c);
    if (rc == 0)
        rc = run_loop(&r);
    const char *why = r.err[0] ? r.err : ij_couple_error(r.c);
    int frc = ij_couple_finish(r.c, rc == 0, rc == 0 ? NULL : (why[0] ? why : "flow failed"));
    if (rc == 0 && frc == 0) {
        ij_couple_stats st;
        ij_couple_get_stats(r.c, &st);
        ij_info("flow: %d windows done in %.2f s (waiting for the DEM %.2f s, endpoint %.3f s, "
                "%d resends); %d base windows of %g s%s",
                r.nwindows, st.wall_seconds, st.wait_seconds, st.couple_seconds, st.resends,
                r.nsteps - r.k0, s->dt_couple, r.win.adaptive ? ", adaptive" : "");
        if (r.win.adaptive && r.nover > 0)
            ij_info("flow: %d windows had an error estimate over twice coupling.window.tolerance "
                    "(%g); each was kept and the next started from coupling.window.min",
                    r.nover, r.win.tol);
        ij_info("flow: wall in the model's steps %.2f s (%s)", r.wall_step, r.ops->name);
        if (r.fi) {
            long tot = 0;
            int most = 0, at = r.k0;
            double worst = 0;
            for (int k = r.k0; k < r.nsteps; k++) {
                tot += r.win_iterations[k];
                if (r.win_iterations[k] > most) most = r.win_iterations[k], at = k;
                worst = fmax(worst, r.win_residual[k]);
            }
            ij_info("flow: implicit: %ld evaluations of %d windows (%.2f per window, at most %d in "
                    "window %d); the largest accepted residual %.3g (tolerance %.3g)",
                    tot, r.nsteps - r.k0, (double)tot / (r.nsteps - r.k0), most, at, worst,
                    s->implicit.tolerance);
        }
    }
    ij_couple_close(r.c);
    r.c = NULL;
    return teardown(&r, rc == 0 && frc == 0 ? 0 : 1);
}

/* ---- replay ---- */

static int read_replay(const char *path, const ij_scene *s, int n, replay_ice *rp)
{
    memset(rp, 0, sizeof *rp);
    lcm_eventlog_t *log = lcm_eventlog_create(path, "r");
    if (!log) {
        ij_error("replay: cannot open LCM log '%s'", path);
        return -1;
    }
    /* Every event is checked against the run's key before it is read
     * (docs/protocol.md, Authentication): a log changed after the run, or
     * another run's, is refused. */
    ij_auth_key key;
    const char *kf = ij_couple_key_path();
    char kwhy[512];
    if (!kf || ij_auth_key_load(kf, &key, kwhy, sizeof kwhy) != 0) {
        ij_error("replay: %s: %s", path,
                 kf ? kwhy : "no key to verify the log with: give --key FILE (the run's key)");
        lcm_eventlog_destroy(log);
        return -1;
    }
    lcm_eventlog_event_t *ev;
    int64_t run_id = 0;
    int have_hello = 0;
    char log_why[256] = "";
    long evno = 0;
    while ((ev = ij_eventlog_next(log, log_why, sizeof log_why))) {
        evno++;
        long plen = 0;
        int a = ij_auth_open(&key, ev->channel, ev->data, ev->datalen, &plen, NULL);
        if (a == IJ_AUTH_OK) {
            ev->datalen = (int32_t)plen;
        } else if (strcmp(ev->channel, IJ_CH_HELLO) == 0 || strcmp(ev->channel, IJ_CH_ICE) == 0) {
            ij_error("replay: %s: event %ld on %s %s: the log was changed, or is not of this "
                     "key's run; nothing replayed",
                     path, evno, ev->channel,
                     a == IJ_AUTH_NONE ? "carries no authentication"
                                       : "fails authentication with the key");
            lcm_eventlog_free_event(ev);
            lcm_eventlog_destroy(log);
            return -1;
        } else {
            lcm_eventlog_free_event(ev);
            continue;
        }
        if (!have_hello && strcmp(ev->channel, IJ_CH_HELLO) == 0) {
            icejam_hello_t h;
            if (icejam_hello_t_decode_checked(ev->data, ev->datalen, &h, NULL, 0) >= 0) {
                have_hello = 1;
                run_id = h.run_id;
                rp->nsteps = h.nsteps;
                rp->n = h.nsections;
                rp->dt = h.dt_couple;
                rp->scheme = h.scheme;
                if (h.scene_hash != (int64_t)s->hash)
                    ij_info("replay: the log's scene differs from %s (fine if only the flow "
                            "section changed)",
                            s->path);
                icejam_hello_t_decode_cleanup(&h);
                long want_steps = s->dt_couple > 0 ? lround(s->duration / s->dt_couple) : 0;
                if (rp->nsteps < 0 || rp->nsteps > want_steps) {
                    ij_error("replay: %s: hello field 'nsteps' is %d; the scene %s has %ld "
                             "windows", path, rp->nsteps, s->path, want_steps);
                    lcm_eventlog_free_event(ev);
                    lcm_eventlog_destroy(log);
                    return -1;
                }
                if (rp->n != n || fabs(rp->dt - s->dt_couple) > 1e-12) {
                    ij_error("replay: %s has %d sections and windows of %g s; the scene %s has "
                             "%d and %g s: they must match",
                             path, rp->n, rp->dt, s->path, n, s->dt_couple);
                    lcm_eventlog_free_event(ev);
                    lcm_eventlog_destroy(log);
                    return -1;
                }
                rp->data = malloc(sizeof(double) * (size_t)(rp->nsteps + 1) * IJ_ICE_NFIELDS * n);
                rp->have = calloc((size_t)rp->nsteps + 1, 1);
                rp->end = calloc((size_t)rp->nsteps + 1, sizeof(int));
                if (!rp->data || !rp->have || !rp->end) {
                    lcm_eventlog_destroy(log);
                    return -1;
                }
            }
        } else if (have_hello && strcmp(ev->channel, IJ_CH_ICE) == 0) {
            icejam_ice_state_t m;
            if (icejam_ice_state_t_decode_checked(ev->data, ev->datalen, &m, NULL, 0) >= 0) {
                if (m.run_id == run_id && m.n == n && m.step >= -1 && m.step < rp->nsteps &&
                    !rp->have[m.step + 1]) {
                    double *base = rp->data + (size_t)(m.step + 1) * IJ_ICE_NFIELDS * n;
                    double *src[IJ_ICE_NFIELDS];
                    ij_ice_msg_fields(&m, src);
                    for (int f = 0; f < IJ_ICE_NFIELDS; f++)
                        memcpy(base + (size_t)f * n, src[f], sizeof(double) * n);
                    rp->have[m.step + 1] = 1;
                    rp->end[m.step + 1] = (int)lround(m.time / rp->dt);
                }
                icejam_ice_state_t_decode_cleanup(&m);
            }
        }
        lcm_eventlog_free_event(ev);
    }
    lcm_eventlog_destroy(log);
    if (log_why[0])
        ij_warn("replay: %s: reading stopped: %s (the events before it are used)", path, log_why);
    if (!have_hello) {
        ij_error("replay: %s holds no ICEJAM_HELLO: not an icejam run log", path);
        return -1;
    }
    return 0;
}

/* The flow model the log's flow service named in its authentic hello (""
 * if none, or no key to verify it with: read_replay then says why). */
static void recorded_model(const char *path, char *out, size_t n)
{
    out[0] = 0;
    ij_auth_key key;
    const char *kf = ij_couple_key_path();
    char kwhy[512];
    if (!kf || ij_auth_key_load(kf, &key, kwhy, sizeof kwhy) != 0)
        return;
    lcm_eventlog_t *log = lcm_eventlog_create(path, "r");
    if (!log)
        return;
    lcm_eventlog_event_t *ev;
    /* the hellos come first: stop at the first state */
    while (!out[0] && (ev = ij_eventlog_next(log, NULL, 0))) {
        int state = strcmp(ev->channel, IJ_CH_FLOW) == 0 || strcmp(ev->channel, IJ_CH_ICE) == 0;
        icejam_hello_t h;
        long plen = 0;
        if (strcmp(ev->channel, IJ_CH_HELLO) == 0 &&
            ij_auth_open(&key, ev->channel, ev->data, ev->datalen, &plen, NULL) == IJ_AUTH_OK &&
            (ev->datalen = (int32_t)plen, 1) &&
            icejam_hello_t_decode_checked(ev->data, ev->datalen, &h, NULL, 0) >= 0) {
            if (strcmp(h.service, "flow") == 0)
                snprintf(out, n, "%s", h.flow_model);
            icejam_hello_t_decode_cleanup(&h);
        }
        lcm_eventlog_free_event(ev);
        if (state)
            break;
    }
    lcm_eventlog_destroy(log);
}

int flow_run_replay(const ij_scene *s, const char *model_name, const char *log_path,
                    const char *out_path)
{
    flow_run r;
    replay_ice rp;
    memset(&rp, 0, sizeof rp);
    if (!out_path) {
        ij_error("replay: an output file is required");
        return 1;
    }
    char rec[64];
    recorded_model(log_path, rec, sizeof rec);
    if (!model_name) {
        if (rec[0] && flow_model_find(rec)) {
            model_name = rec;
            ij_info("replay: the model the run recorded, '%s' (--model NAME for another)", rec);
        } else {
            model_name = s->flow.model;
            ij_info("replay: %s names no flow model%s%s%s: the scene's flow.model '%s'",
                    log_path, rec[0] ? " known here ('" : "", rec, rec[0] ? "')" : "",
                    model_name);
        }
    }
    if (setup(&r, s, model_name, out_path) != 0)
        return teardown(&r, 1);
    int code = 1;
    if (read_replay(log_path, s, r.ch.n, &rp) == 0) {
        r.ice_mode = ICE_REPLAY;
        r.rp = &rp;
        r.scheme = rp.scheme; /* the recorded schedule, so the inputs are the same */
        if (rp.nsteps < r.nsteps)
            r.nsteps = rp.nsteps;
        code = run_loop(&r) == 0 ? 0 : 1;
        if (code == 0)
            ij_info("replay: %d windows of %s on the ice of %s -> %s", r.nsteps, r.ops->name,
                    log_path, out_path);
    }
    free(rp.data);
    free(rp.have);
    free(rp.end);
    return teardown(&r, code);
}
