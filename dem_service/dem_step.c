/* One DEM step and one window: the pipeline (pairs, floe pass, checks,
 * sums) fused per group of blocks on the threads, its split by measured
 * cost, the energy book, the validate build's checks, and dem_advance.
 * No reduction depends on the thread count: every sum over floes or pairs
 * is done serially in index order or per floe in CSR order. */
#include "dem_internal.h"
#include "dem_law.h"

#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <stdio.h>
#include <string.h>
#ifdef _OPENMP
#include <omp.h>
#endif

#include "ij_log.h"
#include "ij_seepage.h"

static double sum_energy(const dem *d, dem_energy *e)
{
    double K = 0, U = 0, E = d->e_el, Et = d->e_t, wd = d->w_damp, wt = d->w_tan, wf = d->w_fluid;
    for (int i = 0; i < d->n; i++) {
        K += dem_floe_kinetic(d, i);
        U += dem_floe_potential(d, i);
    }
    e->kinetic = K;
    e->potential = U;
    e->elastic = E + Et;
    e->dissipated_normal = -wd;
    e->dissipated_friction = -wt - (Et - d->e_tan0);
    e->fluid_work = wf;
    e->inflow = d->e_in;
    e->outflow = d->e_out;
    double now = K + U + E + Et;
    double res = now + d->e_out - d->e_in - d->e0 - wf + e->dissipated_normal + e->dissipated_friction;
    double scale = fabs(e->dissipated_normal) + fabs(e->dissipated_friction) + fabs(wf) + K + E + Et;
    e->error = d->e0_set && scale > 0 ? fabs(res) / scale : 0.0;
    return now;
}

void dem_energy_now(dem *d, dem_energy *e) { sum_energy(d, e); }

/* Room for the block sums and the drag notes of n floes. */
static int blocks_reserve(dem *d, int n)
{
    int nb = (n + DEM_BLOCK - 1) / DEM_BLOCK;
    if (nb <= d->blk_cap) return 0;
    int nc = d->blk_cap ? d->blk_cap : 16;
    while (nc < nb) nc *= 2;
    dem_block *b = realloc(d->blk, (size_t)nc * sizeof *b);
    if (b) d->blk = b;
    int *s = realloc(d->drag_sec, (size_t)nc * DEM_BLOCK * sizeof *s);
    if (s) d->drag_sec = s;
    double *x = realloc(d->drag_x, (size_t)nc * DEM_BLOCK * sizeof *x);
    if (x) d->drag_x = x;
    double *c = realloc(d->blk_cost, (size_t)nc * sizeof *c);
    if (c) {
        d->blk_cost = c;
        d->cost_valid = 0;
    }
    if (!b || !s || !x || !c) {
        ij_error("dem: out of memory for %d floes", n);
        return -1;
    }
    d->blk_cap = nc;
    return 0;
}

#define DEM_PAIR_CHUNK 128 /* blocks of 4 list pairs a call of dem_pair_list */

/* The fused step, in a parallel region (every thread calls it; 0, by all
 * threads alike, when the split is degenerate: then nothing was done).
 * The pairs (a, b) have a < b, so a pair reads no floe below its first
 * floe a: once the pairs whose first floe is in a group G of consecutive
 * floes (pa_near, pa_far: two ranges of the list) have been evaluated,
 * every pair of a floe of G has been, and no later pair (first floe above
 * G) reads a floe of G: G's floe pass (gather, walls, fluid, integration,
 * moved_block) can run at once, on the records just written, still in
 * cache (docs/model.md part 3, section 8). Floes are advanced in groups of
 * DEM_PIPE_GROUP pass blocks. Threads: a static split of the blocks
 * (thread t: floes m_t .. m_{t+1}-1); the pairs of t that read a floe of
 * t+1 are those with first floe in pa_low[m_{t+1}] .. m_{t+1}-1 (its
 * halo): evaluated, with every floe's exposure (which reads the
 * neighbours' state), before a barrier, half by t and half by t+1; then
 * each thread runs its pipeline without the halo. No thread reads a floe
 * another integrates after the barrier. The results do not depend on the
 * split or the group size (a pair's result does not depend on its call;
 * the block sums are summed in block order by dem_step). */
#ifndef DEM_PIPE_GROUP
#define DEM_PIPE_GROUP 4 /* pass blocks a group of the fused step */
#endif
#define DEM_PIPE_PAIRW 2 /* the static split's cost of a floe, in near pairs */
/* Block b's cost for the split: its measured time (blk_cost) once every
 * block has been timed, else its floes and near pairs by first floe. */
static inline double block_cost(const dem *d, int b, int measured)
{
    if (measured) return d->blk_cost[b];
    const int n = d->n, m0 = b * DEM_BLOCK, m1 = m0 + DEM_BLOCK < n ? m0 + DEM_BLOCK : n;
    return (double)(d->pa_near[m1] - d->pa_near[m0]) + (double)DEM_PIPE_PAIRW * (m1 - m0);
}
/* The first blocks of the T threads' shares (first[0] = 0 .. first[T] =
 * nb): the blocks' costs split evenly. The measured costs balance the
 * threads where the static ones do not (tilted, piled and grounded floes
 * cost several times a floating one); both threads compute the same split
 * from the same costs, which no thread writes before the barrier. */
static void pipe_split(const dem *d, int T, int measured, int *first)
{
    const int nb = (d->n + DEM_BLOCK - 1) / DEM_BLOCK;
    double total = 0;
    for (int b = 0; b < nb; b++) total += block_cost(d, b, measured);
    first[0] = 0;
    double acc = 0;
    int b = 0;
    for (int t = 1; t < T; t++) {
        const double want = total * t / T;
        while (b < nb && acc + block_cost(d, b, measured) <= want) acc += block_cost(d, b++, measured);
        first[t] = b;
    }
    first[T] = nb;
}
/* a split is degenerate when a halo reaches below the first floe of the
 * thread before */
static int split_ok(const dem *d, int T, const int *first)
{
    const int n = d->n;
    for (int u = 1; u < T; u++) {
        const int mu = first[u] * DEM_BLOCK, mp = first[u - 1] * DEM_BLOCK;
        if (mu < n && d->pa_low[mu] < mp) return 0;
    }
    return 1;
}
#define DEM_PIPE_MAXT 64
static int step_fused(dem *d, double *t1)
{
    const int n = d->n;
#ifdef _OPENMP
    const int T = omp_get_num_threads(), t = omp_get_thread_num();
#else
    const int T = 1, t = 0;
#endif
    const int *const pa = d->pa_near, *const pf = d->pa_far, *const low = d->pa_low;
    /* the split: thread u's floes from DEM_BLOCK first[u]: by the measured
     * costs, or the static ones when those are degenerate or not yet known */
    if (T > DEM_PIPE_MAXT) return 0;
    int first[DEM_PIPE_MAXT + 1];
    const int measured = d->cost_valid && d->cost_n == n;
    pipe_split(d, T, measured, first);
    if (!split_ok(d, T, first)) {
        if (!measured) return 0;
        pipe_split(d, T, 0, first);
        if (!split_ok(d, T, first)) return 0;
    }
    const int b0 = first[t], b1 = first[t + 1];
    const int i0 = b0 * DEM_BLOCK < n ? b0 * DEM_BLOCK : n, i1 = b1 * DEM_BLOCK < n ? b1 * DEM_BLOCK : n;
    /* this thread's halo: first floes h .. i1-1 (none for the last) */
    const int h = i1 < n && low[i1] < i1 ? low[i1] : i1;
    /* the first three pairs of each of this thread's two ranges go before the
     * barrier too: gather_floe reads a pair's touch flag as the 4 bytes from
     * it (one vpgatherdd for 8 pairs), so the flags of the three pairs after
     * another thread's last one must not be written while that thread
     * gathers (their bits are masked off, but the bytes would be read while
     * written: a data race). After the barrier each thread writes the flags
     * of nq1 .. pa[h]-1 and fq1 .. pf[h]-1 only. */
    const int nq1 = pa[i0] + 3 < pa[h] ? pa[i0] + 3 : pa[h], fq1 = pf[i0] + 3 < pf[h] ? pf[i0] + 3 : pf[h];
    {
        dem_exposure_range(d, i0, i1);
        /* the first half of my halo, the second half of the one before */
        if (h < i1) {
            const int nm = (pa[h] + pa[i1]) / 2, fm = (pf[h] + pf[i1]) / 2;
            dem_pair_ranges(d, pa[h], nm, pf[h], fm);
        }
        dem_pair_ranges(d, pa[i0], nq1, pf[i0], fq1);
        if (t > 0 && i0 < n) {
            const int hp = low[i0] < i0 ? low[i0] : i0;
            if (hp < i0) {
                const int nm = (pa[hp] + pa[i0]) / 2, fm = (pf[hp] + pf[i0]) / 2;
                dem_pair_ranges(d, nm, pa[i0], fm, pf[i0]);
            }
        }
    }
#pragma omp barrier
#pragma omp master
    *t1 = ij_wtime();
    for (int g = b0; g < b1; g += DEM_PIPE_GROUP) {
        const int ge = g + DEM_PIPE_GROUP < b1 ? g + DEM_PIPE_GROUP : b1;
        const double tg = ij_wtime();
        /* the group's pairs, those of closed blocks left out (dem_sleep.c:
         * they would give what they gave); runs of open blocks one call */
        for (int bs = g; bs < ge;) {
            if (dem_block_closed(d, bs)) {
                bs++;
                continue;
            }
            int be = bs + 1;
            while (be < ge && !dem_block_closed(d, be)) be++;
            const int f0 = bs * DEM_BLOCK, f1 = be * DEM_BLOCK < h ? be * DEM_BLOCK : h;
            if (f0 < f1) {
                const int nlo = pa[f0] > nq1 ? pa[f0] : nq1, flo = pf[f0] > fq1 ? pf[f0] : fq1;
                dem_pair_ranges(d, nlo, pa[f1] > nlo ? pa[f1] : nlo, flo, pf[f1] > flo ? pf[f1] : flo);
            }
            bs = be;
        }
        for (int bi = g; bi < ge; bi++) {
            if (dem_block_closed(d, bi)) {
                closed_block(d, bi);
                continue;
            }
            pass_block(d, bi, NULL);
            moved_block(d, bi);
        }
        /* the group's time to its blocks by their static costs, smoothed */
        const double dt = ij_wtime() - tg;
        double w = 0;
        for (int bi = g; bi < ge; bi++) w += block_cost(d, bi, 0);
        for (int bi = g; bi < ge; bi++) {
            const double c = w > 0 ? dt * block_cost(d, bi, 0) / w : dt / (ge - g);
            d->blk_cost[bi] = measured ? 0.8 * d->blk_cost[bi] + 0.2 * c : c;
        }
    }
    return 1;
}

#ifdef ICEJAM_VALIDATE

/* After a good step: every floe's state finite, its orientation a unit
 * quaternion to round-off, a held floe still, no overlap beyond the limit
 * (the guard's consistency), the energy book's terms finite and the stored
 * energies not negative. */
static void validate_step(dem *d)
{
    for (int i = 0; i < d->n; i++) {
        const ij_vec3 x = d->x[i], v = d->v[i], w = d->wb[i];
        const ij_quat q = d->q[i];
        DEM_ASSERT(isfinite(x.x) && isfinite(x.y) && isfinite(x.z) && isfinite(v.x) && isfinite(v.y) &&
                       isfinite(v.z) && isfinite(w.x) && isfinite(w.y) && isfinite(w.z),
                   "floe %d at t = %.6f s: a state is not finite", d->id[i], d->t);
        DEM_ASSERT(fabs(q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z - 1) < 1e-12,
                   "floe %d at t = %.6f s: |q|^2 - 1 = %.3g", d->id[i], d->t,
                   q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z - 1);
        DEM_ASSERT(!d->held[i] || (v.x == 0 && v.y == 0 && v.z == 0), "held floe %d moves at t = %.6f s",
                   d->id[i], d->t);
    }
    DEM_ASSERT(d->win_maxovl <= d->P.max_overlap * d->P.thickness,
               "t = %.6f s: overlap %.6g m past the limit %.6g m, the guard did not stop the run", d->t,
               d->win_maxovl, d->P.max_overlap * d->P.thickness);
    dem_energy e;
    sum_energy(d, &e);
    DEM_ASSERT(isfinite(e.kinetic) && isfinite(e.potential) && isfinite(e.elastic) &&
                   isfinite(e.dissipated_normal) && isfinite(e.dissipated_friction) && isfinite(e.fluid_work),
               "t = %.6f s: an energy term is not finite", d->t);
    DEM_ASSERT(d->e_el >= 0 && d->e_t >= 0, "t = %.6f s: stored energy negative (normal %.6g J, tangential %.6g J)",
               d->t, d->e_el, d->e_t);
}
#endif

/* The first step: the energy at the start needs every floe's forces, so
 * they are gathered before any floe moves; then the pass, from them. */
static int first_step(dem *d, int nb)
{
    const int n = d->n, np = d->np;
    dem_floe_acc *pre = malloc((size_t)(n ? n : 1) * sizeof *pre);
    if (!pre) {
        ij_error("dem: out of memory for %d floes", n);
        return -1;
    }
#pragma omp parallel for schedule(static) if (n > 512)
    for (int i = 0; i < n; i++) dem_gather_floe(d, i, &pre[i]);
    /* the stored energies summed as the blocks below sum them */
    d->e_el = d->e_t = 0;
    for (int bi = 0; bi < nb; bi++) {
        double e = 0, et = 0;
        for (int i = bi * DEM_BLOCK; i < n && i < (bi + 1) * DEM_BLOCK; i++) {
            e += pre[i].eel;
            et += pre[i].eelt;
        }
        d->e_el += e;
        d->e_t += et;
    }
    dem_energy e;
    d->e_tan0 = d->e_t;
    d->e0 = sum_energy(d, &e);
    d->e0_set = 1;
#pragma omp parallel for schedule(static) if (n > 512)
    for (int bi = 0; bi < nb; bi++) {
        pass_block(d, bi, pre);
        moved_block(d, bi);
    }
    free(pre);
    for (int p = 0; p < np; p++) d->blk[0].touch += d->ptouch[p] & DEM_PAIR_TOUCH;
    return 0;
}

/* A block's refusal: a floe that could cross a pier or floe unseen in one
 * step, or an overlap past the limit (or a state not finite). -1 when the
 * block refuses (d->failed set), else 0. */
static int block_refuse(dem *d, const dem_block *b)
{
    if (b->fail >= 0 && b->fail_disp > 0) {
        const int i = b->fail;
        const double sp = b->fail_disp / d->dt;
        ij_error("dem: floe %d at chainage %.2f m (y %.2f m, z %.2f m), t = %.4f s: its speed %.3g m/s "
                 "(|v| %.3g m/s, |w| R_out %.3g m/s) moves it %.3g m in one step of %g s, more than "
                 "%.3g m, the margin between the overlap limit (ice.numerics.max_overlap x thickness) and "
                 "the deepest overlap of a pier or floe: it could cross one unseen. A step dt <= %.3g s "
                 "would hold it; or check the forcing that drives it",
                 d->id[i], d->x[i].x, d->x[i].y, d->x[i].z, d->t, sp, v3_norm(d->v[i]),
                 v3_norm(d->wb[i]) * d->rout[i], b->fail_disp, d->dt, d->step_reach,
                 d->step_reach / sp);
        d->failed = 1;
        return -1;
    }
    if (b->fail >= 0) {
        int i = b->fail;
        double lim = d->P.max_overlap * d->P.thickness;
        const double mr = d->mass[i] / (1 + d->mass[i] * d->rout[i] * d->rout[i] / d->i1[i]);
        const double ovl = b->fail_ovl;
        ij_error("dem: floe %d at (%.2f, %.2f, %.2f) m, t = %.4f s: %s (overlap %.3f m, limit %.3f m "
                 "= ice.numerics.max_overlap x thickness). Largest stable step for this floe ~ %.4g s "
                 "(dt now %g s); lower ice.numerics.dt or check the forcing/stiffness",
                 d->id[i], d->x[i].x, d->x[i].y, d->x[i].z, d->t,
                 isfinite(d->x[i].x) ? "overlap too large" : "position not finite", ovl, lim,
                 dem_stable_step(law_k_stable(d), d->zeta, 0.5 * d->mass[i], 0.5 * mr), d->dt);
        d->failed = 1;
        return -1;
    }
    return 0;
}

/* The pier impulses and moments of block bi's floes into the window's. */
static void block_piers(dem *d, int bi)
{
    const int n = d->n;
    const int i1 = (bi + 1) * DEM_BLOCK < n ? (bi + 1) * DEM_BLOCK : n;
    for (int i = bi * DEM_BLOCK; i < i1; i++)
        for (int s = 0; s < DEM_NPSLOT; s++) {
            size_t si = (size_t)i * DEM_NPSLOT + s;
            int k = d->pslot_k[si];
            if (k < 0) continue;
            ij_vec3 F = d->pslot_f[si]; /* on the ice; the pier gets -F */
            d->win_pier_imp[3 * k] -= F.x * d->dt;
            d->win_pier_imp[3 * k + 1] -= F.y * d->dt;
            d->win_pier_imp[3 * k + 2] -= F.z * d->dt;
            d->win_pier_mom[k] += -F.x * (d->pslot_x[si].z - d->pier_zbase[k]) * d->dt;
        }
}

/* The blocks' sums in block order (deterministic): refusals, impulses,
 * stored energies and works, touches, overlap, list age, piers and the
 * water drag of each section. -1 when a block refuses. */
static int step_sums(dem *d, int nb)
{
    double imp[3 * DEM_F_NKIND] = {0};
    double e_el = 0, e_t = 0;
    int touch = 0;
    for (int bi = 0; bi < nb; bi++) {
        const dem_block *b = &d->blk[bi];
        if (block_refuse(d, b) != 0) return -1;
        for (int k = 0; k < 3 * DEM_F_NKIND; k++) imp[k] += b->imp[k];
        e_el += b->e_el;
        e_t += b->e_t;
        d->w_damp += b->w_damp;
        d->w_tan += b->w_tan;
        d->w_fluid += b->w_fluid;
        touch += b->touch;
        if (b->ovl > d->win_maxovl) d->win_maxovl = b->ovl;
        d->need_rebuild |= b->rebuild;
        if (b->pier) block_piers(d, bi);
        /* Only the water drag of eq 6 goes back to the flow as a momentum
         * source: the porous force comes from the flow's own seepage
         * friction (ij_flow_sections.porous_force = rho g Sf e/(1-e)), which
         * the flow's friction term already takes from the water; sending it
         * back as well would count it twice. */
        const int *dsec = &d->drag_sec[(size_t)bi * DEM_BLOCK];
        const double *dx = &d->drag_x[(size_t)bi * DEM_BLOCK];
        for (int m = 0; m < b->ndrag; m++) d->sec_drag[dsec[m]] -= dx[m] * d->dt;
    }
    d->e_el = e_el;
    d->e_t = e_t;
    d->ntouch = touch;
    for (int k = 0; k < DEM_F_NKIND; k++)
        d->win_imp[k] = v3_axpy(d->win_imp[k], d->dt, v3(imp[3 * k], imp[3 * k + 1], imp[3 * k + 2]));
    return 0;
}

int dem_step(dem *d)
{
    if (d->failed) return -1;
    if (world_changes(d) != 0) return -1;
    if (d->np > 0 && d->nbuild_n != d->n) d->need_rebuild = 1; /* (the tilt budget: moved_block) */
    if (d->need_rebuild && (sort_floes(d) != 0 || build_list(d) != 0)) return -1;
    if (blocks_reserve(d, d->n) != 0) return -1;
    if (dem_sleep_refresh(d) != 0) return -1;
#ifdef _OPENMP
    if (d->nthreads > 0) omp_set_num_threads(d->nthreads);
#endif
    double t0 = ij_wtime();
    const int np = d->np, n = d->n;
    if (d->water_stale) {
#pragma omp parallel for schedule(static) if (n > 512)
        for (int i = 0; i < n; i++) dem_floe_water(d, i);
        d->water_stale = 0;
    }
    const int nb = (n + DEM_BLOCK - 1) / DEM_BLOCK;
    double t1 = t0;
    /* the fused step (after the first): the list's ranges of the build */
    const int fused = d->e0_set && np > 0 && d->nbuild_n == n && d->pa_near;
    /* exposure of every floe, then the contacts of the list's pairs,
     * DEM_PAIR_CHUNK blocks of 4 a call of dem_pair_list (parallel; each
     * iteration writes its floe's flag or its pairs' records; a pair's result
     * does not depend on the call, the lane or the thread, so the calls can
     * go to the threads as they come: the far pairs at the end of the list
     * cost little, a static split would leave the second thread idle); then
     * the floe pass. Or the fused pipeline (step_fused). */
    const int nblk = (np + 3) / 4;
    int ran_fused = 0;
#pragma omp parallel if (n > 512)
    {
        const int ran = fused && step_fused(d, &t1);
#pragma omp master
        ran_fused = ran;
        if (!ran) {
#pragma omp for schedule(static) nowait
            for (int c = 0; c < n; c += DEM_BLOCK) dem_exposure_range(d, c, c + DEM_BLOCK < n ? c + DEM_BLOCK : n);
#pragma omp for schedule(dynamic, 1)
            for (int c = 0; c < nblk; c += DEM_PAIR_CHUNK)
                dem_pair_list(d, c, c + DEM_PAIR_CHUNK < nblk ? c + DEM_PAIR_CHUNK : nblk);
#pragma omp master
            t1 = ij_wtime();
            if (d->e0_set) {
#pragma omp for schedule(static)
                for (int bi = 0; bi < nb; bi++) {
                    if (dem_block_closed(d, bi)) {
                        closed_block(d, bi);
                        continue;
                    }
                    pass_block(d, bi, NULL);
                    moved_block(d, bi);
                }
            }
        }
    }
    if (!d->e0_set && first_step(d, nb) != 0) return -1;
    if (ran_fused) { /* every block timed: the next split by the measured costs */
        d->cost_valid = 1;
        d->cost_n = n;
    }
    double t2 = ij_wtime(), t3 = t2; /* (the integration is part of the floe pass: phase 3 takes no time) */

    if (step_sums(d, nb) != 0) return -1;
    d->t += d->dt;
    d->step++;
    dem_sleep_step(d);
#ifdef ICEJAM_VALIDATE
    validate_step(d);
#endif
    double t4 = ij_wtime();
    d->tph[1] += t1 - t0;
    d->tph[2] += t2 - t1;
    d->tph[3] += t3 - t2;
    d->tph[4] += t4 - t3;
    return 0;
}

/* ---- windows ----------------------------------------------------------------- */

static ij_vec3 momentum(const dem *d)
{
    ij_vec3 P = v3(0, 0, 0);
    for (int i = 0; i < d->n; i++) P = v3_axpy(P, d->mass[i], d->v[i]);
    return P;
}

int dem_advance(dem *d, double t_end)
{
    if (d->failed) return -1;
    double T = t_end - d->t;
    if (!(T > 0)) return 0;
    if (d->pack_pending && place_pack(d) != 0) return -1;
    int nst = (int)ceil(T / d->P.dt - 1e-9);
    if (nst < 1) nst = 1;
    d->dt = T / nst; /* the window is a whole number of steps */
    double t0 = d->t;
    d->win_t0 = t0;
    d->win_p0 = momentum(d);
    d->win_pflux = v3(0, 0, 0);
    d->win_maxovl = 0;
    for (int k = 0; k < DEM_F_NKIND; k++) d->win_imp[k] = v3(0, 0, 0);
    memset(d->sec_drag, 0, (size_t)d->nsec * sizeof(double));
    memset(d->win_pier_imp, 0, (size_t)(d->P.npiers ? d->P.npiers : 1) * 3 * sizeof(double));
    memset(d->win_pier_mom, 0, (size_t)(d->P.npiers ? d->P.npiers : 1) * sizeof(double));
    for (int s = 0; s < nst; s++) {
        if (dem_step(d) != 0) return -1;
        d->t = t0 + (s + 1) * d->dt;
    }
    d->t = t_end;
    /* window means */
    dem_diag *g = &d->diag;
    g->t0 = t0;
    g->t1 = t_end;
    double sum[3] = {0, 0, 0};
    for (int k = 0; k < DEM_F_NKIND; k++) {
        ij_vec3 I = d->win_imp[k];
        g->force[k][0] = I.x / T;
        g->force[k][1] = I.y / T;
        g->force[k][2] = I.z / T;
        sum[0] += g->force[k][0];
        sum[1] += g->force[k][1];
        sum[2] += g->force[k][2];
    }
    ij_vec3 P1 = momentum(d);
    ij_vec3 dP = v3_add(v3_sub(P1, d->win_p0), d->win_pflux);
    g->momentum_rate[0] = dP.x / T;
    g->momentum_rate[1] = dP.y / T;
    g->momentum_rate[2] = dP.z / T;
    for (int c = 0; c < 3; c++) g->residual[c] = sum[c] - g->momentum_rate[c];
    for (int k = 0; k < d->P.npiers; k++) {
        for (int c = 0; c < 3; c++) g->pier_force[3 * k + c] = d->win_pier_imp[3 * k + c] / T;
        g->pier_moment[k] = d->win_pier_mom[k] / T;
    }
    sum_energy(d, &g->energy);
    g->nfloes = d->n;
    g->entered = d->entered;
    g->left = d->left;
    g->max_overlap = d->win_maxovl;
    for (int i = 0; i < d->nsec; i++) d->sec_drag[i] /= T;
    dem_sleep_window(d, T);
    return 0;
}

const dem_diag *dem_get_diag(const dem *d) { return &d->diag; }
