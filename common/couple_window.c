/* Coupling windows that control their own error: the estimate and the
 * controller (ij_couple_window.h; docs/model.md, "The coupling window"). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "ij_channel.h"
#include "ij_couple_window.h"
#include "ij_scene.h"

const char *const ij_window_field_names[IJ_WIN_NFIELDS] = {
    "stage", "discharge", "velocity", "ice thickness", "ice velocity x coverage"};

static int cmp_int(const void *a, const void *b)
{
    int x = *(const int *)a, y = *(const int *)b;
    return (x > y) - (x < y);
}

/* The base step of a scheduled time: the boundary at or just before it, so
 * that the window holding the event starts no earlier than needed and the
 * one after it starts from min. */
static void add_event(ij_window *w, double t)
{
    if (!(t > 0.0))
        return;
    const int k = (int)floor(t / w->dt + 1e-9);
    if (k <= 0 || k >= w->nsteps)
        return;
    w->events[w->nevents++] = k;
}

static void add_table_times(ij_window *w, const double *tab, int nrows)
{
    for (int i = 0; tab && i < nrows; i++)
        add_event(w, tab[2 * i]);
}

int ij_window_init(ij_window *w, const ij_scene *s)
{
    memset(w, 0, sizeof *w);
    w->adaptive = s->window_adaptive;
    w->dt = s->dt_couple;
    w->nsteps = (int)floor(s->duration / s->dt_couple + 0.5);
    w->m_min = w->adaptive ? (int)lround(s->window_min / s->dt_couple) : 1;
    w->m_max = w->adaptive ? (int)lround(s->window_max / s->dt_couple) : 1;
    if (w->m_min < 1)
        w->m_min = 1;
    if (w->m_max < w->m_min)
        w->m_max = w->m_min;
    w->tol = s->window_tolerance;
    w->safety = s->window_safety;
    w->shrink = s->window_shrink;
    w->grow = s->window_grow;
    const double iv[3] = {s->output_interval, s->snapshot_interval, s->checkpoint_interval};
    for (int j = 0; j < 3; j++)
        w->every[j] = iv[j] > 0 ? lround(iv[j] / s->dt_couple) : 0;
    const ij_flow_scene *fl = &s->flow;
    int cap = 1 + fl->up_n + fl->up_stage_n;
    const int down_timed = fl->down_type == IJ_FLOW_DOWN_STAGE ||
                           fl->down_type == IJ_FLOW_DOWN_DISCHARGE;
    if (down_timed)
        cap += fl->down_n;
    w->events = malloc(sizeof(int) * (size_t)cap);
    if (!w->events)
        return -1;
    if (w->adaptive) {
        if (s->ice.has_barrier && s->ice.barrier_release == IJ_RELEASE_CLOCK)
            add_event(w, s->ice.barrier_remove);
        add_table_times(w, fl->up_table, fl->up_n);
        add_table_times(w, fl->up_stage_table, fl->up_stage_n);
        if (down_timed)
            add_table_times(w, fl->down_table, fl->down_n);
        qsort(w->events, (size_t)w->nevents, sizeof(int), cmp_int);
        int u = 0;
        for (int i = 0; i < w->nevents; i++)
            if (u == 0 || w->events[i] != w->events[u - 1])
                w->events[u++] = w->events[i];
        w->nevents = u;
    }
    w->h_ref = w->q_ref = w->u_ref = 1.0;
    w->err = NAN;
    return 0;
}

void ij_window_free(ij_window *w)
{
    free(w->events);
    w->events = NULL;
    w->nevents = 0;
}

void ij_window_scales(ij_window *w, const ij_channel *ch, const ij_flow_sections *f0)
{
    double hs = 0.0, ws = 0.0, umax = 0.0, qmax = 0.0;
    for (int i = 0; i < ch->n; i++) {
        hs += fmax(f0->stage[i] - ch->z_bed[i], 0.0);
        ws += ch->width[i];
        umax = fmax(umax, fabs(f0->velocity[i]));
        qmax = fmax(qmax, fabs(f0->discharge[i]));
    }
    const double h = hs / ch->n, b = ws / ch->n;
    w->h_ref = h > 1e-3 ? h : 1e-3;
    w->u_ref = fmax(umax, 0.1 * sqrt(9.81 * w->h_ref));
    w->q_ref = fmax(qmax, w->u_ref * w->h_ref * b);
}

/* The next multiple of `every` after k. */
static int next_multiple(int k, long every)
{
    return (int)((k / every + 1) * every);
}

int ij_window_limit(const ij_window *w, int k)
{
    int end = w->nsteps;
    for (int j = 0; j < 3; j++)
        if (w->every[j] > 0 && next_multiple(k, w->every[j]) < end)
            end = next_multiple(k, w->every[j]);
    for (int i = 0; i < w->nevents; i++)
        if (w->events[i] > k) {
            if (w->events[i] < end)
                end = w->events[i];
            break;
        }
    return end - k;
}

int ij_window_check(const ij_window *w, int k, int m, char *why, size_t len)
{
    const int lim = ij_window_limit(w, k);
    if (m >= 1 && m <= lim && m <= w->m_max)
        return 0;
    if (!w->adaptive)
        snprintf(why, len, "a window of %d base windows from step %d (t = %g s): the scene's "
                 "windows are fixed (coupling.window.adaptive false), every one is 1",
                 m, k, k * w->dt);
    else
        snprintf(why, len, "a window of %d base windows from step %d (t = %g s): the scene allows "
                 "1 to %d there (coupling.window.max %g s, and the next output, snapshot, "
                 "checkpoint, event or the end of the run %d base windows ahead)",
                 m, k, k * w->dt, lim < w->m_max ? lim : w->m_max, w->m_max * w->dt, lim);
    return -1;
}

double ij_window_error(const ij_window *w, const ij_flow_sections *f0, const ij_flow_sections *f1,
                       const ij_ice_sections *i0, const ij_ice_sections *i1, int *sec, int *field)
{
    double e = 0.0;
    int where = 0, what = 0;
    for (int i = 0; i < f0->n; i++) {
        const double d[IJ_WIN_NFIELDS] = {
            fabs(f1->stage[i] - f0->stage[i]) / w->h_ref,
            fabs(f1->discharge[i] - f0->discharge[i]) / w->q_ref,
            fabs(f1->velocity[i] - f0->velocity[i]) / w->u_ref,
            fabs((i1->top[i] - i1->bottom[i]) - (i0->top[i] - i0->bottom[i])) / w->h_ref,
            fabs(i1->velocity[i] * i1->coverage[i] - i0->velocity[i] * i0->coverage[i]) /
                w->u_ref};
        for (int f = 0; f < IJ_WIN_NFIELDS; f++)
            if (d[f] > e || isnan(d[f])) {
                e = d[f];
                where = i;
                what = f;
                if (isnan(e))
                    goto done;
            }
    }
done:
    if (sec)
        *sec = where;
    if (field)
        *field = what;
    return e;
}

static int after_event(const ij_window *w, int k)
{
    for (int i = 0; i < w->nevents; i++)
        if (w->events[i] == k)
            return 1;
    return 0;
}

static int clamp_window(const ij_window *w, int k, int m)
{
    if (m < w->m_min)
        m = w->m_min;
    if (m > w->m_max)
        m = w->m_max;
    const int lim = ij_window_limit(w, k);
    return m < lim ? m : lim;
}

int ij_window_first(ij_window *w, int k0)
{
    w->k = k0;
    w->m = clamp_window(w, k0, w->m_min);
    w->err = NAN;
    w->m_prev = 0;
    return w->m;
}

int ij_window_next(ij_window *w, double err)
{
    const int k = w->k + w->m;
    int m = 1;
    if (w->adaptive) {
        /* the estimate is O(h^(p+1)) with p = 0 (the partner state is held
           constant over a window): exponent 1 */
        double f = err > 0.0 ? w->safety * (w->tol / err) : w->grow;
        if (isnan(f) || f < w->shrink)
            f = w->shrink;
        if (f > w->grow)
            f = w->grow;
        /* a window far over the tolerance is kept (neither service can roll
           back) and the next one starts again from min */
        const double h = err > 2.0 * w->tol || after_event(w, k) ? w->m_min : floor(w->m * f + 1e-9);
        m = (int)(h < 1.0 ? 1.0 : h > w->m_max ? w->m_max : h);
    }
    w->m_prev = w->m;
    w->k = k;
    w->m = clamp_window(w, k, m);
    w->err = err;
    return w->m;
}

void ij_window_state(const ij_window *w, double st[IJ_WINDOW_NSTATE])
{
    st[0] = w->k;
    st[1] = w->m;
    st[2] = w->err;
    st[3] = w->h_ref;
    st[4] = w->q_ref;
    st[5] = w->u_ref;
    st[6] = w->m_prev;
}

int ij_window_set_state(ij_window *w, const double st[IJ_WINDOW_NSTATE])
{
    if (!(st[1] >= 1 && st[1] <= w->nsteps) || !(st[3] > 0 && st[4] > 0 && st[5] > 0) ||
        !(st[6] >= 0 && st[6] <= st[0]))
        return -1;
    w->k = (int)st[0];
    w->m = (int)st[1];
    w->err = st[2];
    w->h_ref = st[3];
    w->q_ref = st[4];
    w->u_ref = st[5];
    w->m_prev = (int)st[6];
    return 0;
}
