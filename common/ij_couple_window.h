/* Coupling windows that control their own error (docs/model.md, "The
 * coupling window"; docs/protocol.md, flow_state_t.window).
 *
 * A window is a whole number m of base windows of time.dt_couple, so the
 * protocol's steps stay base windows (t_k = k dt_couple) and a window of m
 * starts at step k and ends at step k + m. The flow service decides every
 * window and announces it in the flow state that starts it, F(k).window; the
 * DEM checks it (ij_window_check) and follows.
 *
 *   - the error estimate of a window (ij_window_error): the largest change,
 *     over the window, of the partner states each model held constant for
 *     it, per section, each normalised by a scale of the run;
 *   - the controller (ij_window_next): m_new = m h(tol/err), the factor
 *     clamped to [shrink, grow], within [min, max], cut so that windows land
 *     on every output, snapshot and checkpoint time, on the barrier's clock
 *     release and on the breakpoints of the boundary tables (after which the
 *     controller starts again from min).
 * With coupling.window.adaptive false every window is one base window, and
 * the estimate is still computed and recorded. Nothing here allocates
 * per window; the functions are pure given the state, so a run, its rerun
 * and its restart choose the same windows. */
#ifndef IJ_COUPLE_WINDOW_H
#define IJ_COUPLE_WINDOW_H

#include "ij_state.h"

struct ij_scene;
struct ij_channel;

/* The fields of the estimate, in the order of its `field` index. */
enum {
    IJ_WIN_STAGE = 0,         /* flow stage, by the depth scale */
    IJ_WIN_DISCHARGE,         /* flow discharge, by the discharge scale */
    IJ_WIN_VELOCITY,          /* flow velocity, by the velocity scale */
    IJ_WIN_ICE_THICKNESS,     /* ice layer thickness top - bottom, by the depth scale */
    IJ_WIN_ICE_VELOCITY,      /* ice velocity times coverage, by the velocity scale */
    IJ_WIN_NFIELDS
};
extern const char *const ij_window_field_names[IJ_WIN_NFIELDS];

/* What a checkpoint keeps of the controller (ij_window_state). */
#define IJ_WINDOW_NSTATE 7

typedef struct {
    int adaptive;
    int nsteps;               /* base windows in the run */
    double dt;                /* s, time.dt_couple */
    int m_min, m_max;         /* base windows */
    double tol, safety, shrink, grow;
    long every[3];            /* output, snapshot, checkpoint strides in base windows (0: none) */
    int nevents;
    int *events;              /* base steps the windows land on and restart from min, increasing */
    /* scales (ij_window_scales) */
    double h_ref, q_ref, u_ref;
    /* the window under way: it starts at step `k`, lasts `m`, chosen on `err`
       (NaN: the first) */
    int k, m;
    double err;
    int m_prev;               /* the window before it (0: none) */
} ij_window;

/* From the scene: bounds, tolerance, strides and events. Returns 0, or -1
 * (out of memory). */
int ij_window_init(ij_window *w, const struct ij_scene *s);
void ij_window_free(ij_window *w);

/* The scales from the flow state at the start of the run and the channel:
 * h_ref the mean depth, u_ref = max(max |U|, 0.1 sqrt(g h_ref)), q_ref =
 * max(max |Q|, u_ref h_ref mean width). */
void ij_window_scales(ij_window *w, const struct ij_channel *ch, const ij_flow_sections *f0);

/* The longest window that may start at step k: to the next output, snapshot
 * or checkpoint time, event or the end of the run, whichever is first. */
int ij_window_limit(const ij_window *w, int k);

/* Whether a window of m from step k is one this scene allows (1 .. limit,
 * at most max, exactly 1 with fixed windows). 0, or -1 with the reason. */
int ij_window_check(const ij_window *w, int k, int m, char *why, size_t len);

/* The estimate of the window that just ended: f0 the water at its start
 * (the state the DEM held), f1 at its end, i0 the ice the flow held for the
 * window before, i1 the ice of this window. The max over sections and
 * fields; *sec and *field (may be NULL) where it is. */
double ij_window_error(const ij_window *w, const ij_flow_sections *f0, const ij_flow_sections *f1,
                       const ij_ice_sections *i0, const ij_ice_sections *i1, int *sec,
                       int *field);

/* The first window, from step k0 (min, cut to the limit). */
int ij_window_first(ij_window *w, int k0);
/* The window that follows the one under way, whose estimate was err. */
int ij_window_next(ij_window *w, double err);

/* The controller's state for a checkpoint, and back (a restart chooses the
 * windows the run that never stopped would have). */
void ij_window_state(const ij_window *w, double st[IJ_WINDOW_NSTATE]);
int ij_window_set_state(ij_window *w, const double st[IJ_WINDOW_NSTATE]);

#endif
