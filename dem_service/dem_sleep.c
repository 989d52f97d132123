/* Sleeping floes (docs/model.md part 3, "Sleeping floes"; the scene's
 * ice.numerics.sleep, docs/scene-ice.md), after Box2D's sleeping islands
 * (Catto, Box2D b2Island: bodies below a velocity tolerance for a time
 * sleep as a group and wake when touched).
 *
 * A floe is still at a window's end when |v| + |w| R_out < sleep.velocity;
 * its still time grows by the window, else restarts at 0. A floe still for
 * sleep.time sleeps when every floe of its list pairs (within the list's
 * skin) is asleep or has been still as long: the settled part of a jam
 * falls asleep as islands of the contact graph, with their edges against
 * moving ice kept awake. A sleeping floe keeps its place, its velocity is 0 (its
 * kinetic energy, below 1/2 m sleep.velocity^2, is booked as damping work),
 * its forces, contact springs and water are frozen at their last values
 * (the held bit DEM_ASLEEP: integrate_floe does not move it, floe_water
 * does not refresh it). It wakes
 *   - at the end of any step in which a floe of its list pairs (within the
 *     list's skin of it) is awake and moves faster than sleep.velocity
 *     (dem_sleep_step): a floe thrown at a sleeping island wakes the floes
 *     it will hit before it reaches them (a skin of 0.3 m is 0.15 s at
 *     2 m/s), and the island wakes floe by floe as the push travels through
 *     it (one floe a step, faster than any contact wave);
 *   - when the flow changes the stage at its centre by more than
 *     sleep.wake_stage or the water or pore velocity by more than
 *     sleep.wake_velocity from what it froze (dem_sleep_water);
 *   - when the barrier goes (dem_wake_all).
 * A pass block whose floes all sleep and that no list pair links to an
 * awake floe is closed: its pairs are not evaluated and its pass sums are
 * made from its floes' last evaluation (closed_block, dem_integrate.c); evaluating
 * them again would move nothing (the only thing that could differ is the
 * drag on a sleeper whose exposure an awake floe's velocity changed, which
 * enters the books of the forces, not the motion). Every decision is made
 * serially in floe or list order, so the results do not depend on the
 * thread count. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "dem_internal.h"
#include "ij_log.h"

static double floe_speed(const dem *d, int i)
{
    return v3_norm(d->v[i]) + v3_norm(d->ww[i]) * d->rout[i];
}

static void wake(dem *d, int i)
{
    d->held[i] &= (unsigned char)~DEM_ASLEEP;
    d->slp[i].t = 0;
    dem_floe_water(d, i);
    d->nasleep--;
    d->woken++;
    d->sleep_dirty = 1;
}

static int count_asleep(const dem *d)
{
    int na = 0;
    for (int i = 0; i < d->n; i++) na += (d->held[i] & DEM_ASLEEP) != 0;
    return na;
}

int dem_sleep_refresh(dem *d)
{
    if (!d->sleep_dirty) return 0;
    const int n = d->n, nb = (n + DEM_BLOCK - 1) / DEM_BLOCK;
    const int na = count_asleep(d);
    d->nasleep = na;
    d->nbnd = 0;
    d->sleep_dirty = 0;
    if (na == 0) return 0;
    if (nb > d->blk_closed_cap) {
        unsigned char *c = realloc(d->blk_closed, (size_t)nb);
        if (!c) {
            ij_error("dem: out of memory for the sleeping blocks of %d floes", n);
            return -1;
        }
        d->blk_closed = c;
        d->blk_closed_cap = nb;
    }
    for (int bi = 0; bi < nb; bi++) {
        int all = 1;
        for (int i = bi * DEM_BLOCK; i < n && i < (bi + 1) * DEM_BLOCK && all; i++)
            all = (d->held[i] & DEM_ASLEEP) != 0;
        d->blk_closed[bi] = (unsigned char)all;
    }
    for (int p = 0; p < d->np; p++) {
        const int i = d->pi[p], j = d->pj[p];
        const int si = (d->held[i] & DEM_ASLEEP) != 0, sj = (d->held[j] & DEM_ASLEEP) != 0;
        if (si == sj) continue;
        d->blk_closed[i / DEM_BLOCK] = d->blk_closed[j / DEM_BLOCK] = 0;
        if (d->nbnd == d->bnd_cap) {
            int nc = d->bnd_cap ? 2 * d->bnd_cap : 1024;
            int *b = realloc(d->bnd, (size_t)nc * sizeof *b);
            if (!b) {
                ij_error("dem: out of memory for the sleeping floes' boundary pairs");
                return -1;
            }
            d->bnd = b;
            d->bnd_cap = nc;
        }
        d->bnd[d->nbnd++] = p;
    }
    return 0;
}

void dem_sleep_step(dem *d)
{
    if (d->nasleep == 0) return;
    const double vs = d->P.sleep_velocity;
    for (int k = 0; k < d->nbnd; k++) {
        const int p = d->bnd[k];
        const int i = d->pi[p], j = d->pj[p];
        const int si = (d->held[i] & DEM_ASLEEP) != 0, sj = (d->held[j] & DEM_ASLEEP) != 0;
        if (si == sj) continue; /* (both woken already this step) */
        const int s = si ? i : j, a = si ? j : i;
        if (floe_speed(d, a) >= vs) wake(d, s);
    }
}

void dem_sleep_window(dem *d, double T)
{
    if (!d->P.sleep) return;
    const int n = d->n;
    const double vs = d->P.sleep_velocity, ts = d->P.sleep_time;
    int ncand = 0;
    for (int i = 0; i < n; i++) {
        if (d->held[i]) continue;
        if (floe_speed(d, i) < vs) {
            d->slp[i].t += T;
            ncand += d->slp[i].t >= ts;
        } else {
            d->slp[i].t = 0;
        }
    }
    if (ncand == 0) return;
    /* a candidate with a list neighbour (within the skin) that is neither
     * asleep nor a candidate stays awake (the island's edge) */
    unsigned char *ok = malloc((size_t)n);
    if (!ok) return; /* (no sleep this window: nothing wrong, only slower) */
    for (int i = 0; i < n; i++)
        ok[i] = (unsigned char)((d->held[i] & DEM_ASLEEP) ? 2 : (!d->held[i] && d->slp[i].t >= ts));
    unsigned char *veto = calloc((size_t)n, 1);
    if (!veto) {
        free(ok);
        return;
    }
    for (int p = 0; p < d->np; p++) {
        const int i = d->pi[p], j = d->pj[p];
        if (ok[i] == 1 && !ok[j]) veto[i] = 1;
        if (ok[j] == 1 && !ok[i]) veto[j] = 1;
    }
    double ke = 0;
    for (int i = 0; i < n; i++) {
        if (ok[i] != 1 || veto[i]) continue;
        const ij_vec3 v = d->v[i], wb = d->wb[i];
        ke += 0.5 * d->mass[i] * v3_norm2(v) +
              0.5 * (d->i1[i] * (wb.x * wb.x + wb.y * wb.y) + d->i3[i] * wb.z * wb.z);
        d->v[i] = d->wb[i] = d->ww[i] = v3(0, 0, 0);
        dem_floe_water(d, i); /* (rel with v = 0, the water it freezes) */
        d->held[i] |= DEM_ASLEEP;
        d->nasleep++;
        d->slept++;
        d->sleep_dirty = 1;
    }
    d->w_damp -= ke;
    free(ok);
    free(veto);
}

void dem_sleep_water(dem *d)
{
    if (d->sleep_dirty) d->nasleep = count_asleep(d); /* (a checkpoint just loaded) */
    if (d->nasleep == 0) return;
    const double ws = d->P.wake_stage, wv = d->P.wake_velocity;
    for (int i = 0; i < d->n; i++) {
        if (!(d->held[i] & DEM_ASLEEP)) continue;
        double H, U, vp, S, sh;
        dem_water_at(d, d->x[i].x, &H, &U, &vp, &S, &sh);
        const dem_water *w = &d->wat[i];
        if (fabs(H - w->H) > ws || fabs(U - w->U) > wv || fabs(vp - w->vp) > wv) wake(d, i);
    }
}

void dem_wake_all(dem *d)
{
    for (int i = 0; i < d->n; i++)
        if (d->held[i] & DEM_ASLEEP) wake(d, i);
}

void dem_sleep_counts(const dem *d, int *asleep, long long *slept, long long *woken)
{
    *asleep = count_asleep(d);
    *slept = d->slept;
    *woken = d->woken;
}

void dem_throw_floe(dem *d, int i, ij_vec3 v)
{
    if (d->held[i] & DEM_ASLEEP) wake(d, i);
    d->v[i] = v;
    d->slp[i].t = 0;
    d->water_stale = 1; /* (its exposure follows its velocity) */
}
