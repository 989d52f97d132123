/* DEM context: floes, pair list, time stepping, windows (docs/model.md (part 3)).
 *
 * One step (leapfrog / central differences, velocities at half steps):
 *   A  pairs (parallel over the Verlet list): each pair's contact -> its record
 *   B  floes (parallel): gather the pair records in a fixed (CSR) order, walls,
 *      fluid; forces and torques of the floe
 *   C  floes (parallel): v += F/m dt, x += v dt; implicit-midpoint Euler
 *      equations in the body frame, q <- q exp(w dt); energy work with the
 *      mid-step velocity (exactly what changed the kinetic energy)
 *   serial: checks, pier and section sums, then the world may change.
 * No reduction depends on the thread count: every sum over floes or pairs is
 * done serially in index order or per floe in CSR order. */
#include "dem_internal.h"
#include "dem_law.h"
#include "ij_seepage.h"

#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <stdio.h>
#include <string.h>
/* the list tests 4 at a time with AVX2 gathers (DEM_LIST_SCALAR: the scalar
 * code, which gives the same bits) */
#if defined(__AVX2__) && !defined(DEM_LIST_SCALAR)
#define DEM_LIST_AVX2 1
#endif
#ifdef __AVX__
#include <immintrin.h>
#endif
#ifdef _OPENMP
#include <omp.h>
#endif

#include "ij_log.h"

const char *const dem_force_names[DEM_F_NKIND] = {"piers", "bed", "barrier", "drag", "porous",
                                                  "pressure", "buoyancy", "gravity", "contacts"};

/* ---- shape ------------------------------------------------------------------ */

double dem_shape_volume(double R1, double R2)
{
    return 2 * M_PI * R1 * R1 * R2 + M_PI * M_PI * R1 * R2 * R2 + 4.0 / 3.0 * M_PI * R2 * R2 * R2;
}

double dem_shape_surface(double R1, double R2)
{
    return 2 * M_PI * R1 * R1 + 2 * M_PI * M_PI * R1 * R2 + 4 * M_PI * R2 * R2;
}

/* Cylinder r <= R1, |z| <= R2 plus the rim: the half disk s = r - R1 in
 * [0, sqrt(R2^2 - z^2)] revolved about the axis. With the half-disk moments
 * int s dA = 2R2^3/3, int s^2 dA = int z^2 dA = pi R2^4/8, int s^3 dA = 4R2^5/15,
 * int s z^2 dA = 2R2^5/15 (derived in docs/model.md (part 3)):
 *   I3 = rho [pi R1^4 R2 + 2 pi (pi R1^3 R2^2/2 + 2 R1^2 R2^3 + 3 pi R1 R2^4/8 + 4 R2^5/15)]
 *   Z  = int rho z^2 dV = rho [2 pi R1^2 R2^3/3 + 2 pi (pi R1 R2^4/8 + 2 R2^5/15)]
 *   I1 = I3/2 + Z. */
void dem_shape_inertia(double R1, double R2, double *I1, double *I3)
{
    double r2 = R2 * R2, r3 = r2 * R2, r4 = r3 * R2, r5 = r4 * R2;
    double i3 = M_PI * R1 * R1 * R1 * R1 * R2 +
                2 * M_PI * (M_PI * R1 * R1 * R1 * r2 / 2 + 2 * R1 * R1 * r3 + 3 * M_PI * R1 * r4 / 8 +
                            4 * r5 / 15);
    double z = 2 * M_PI * R1 * R1 * r3 / 3 + 2 * M_PI * (M_PI * R1 * r4 / 8 + 2 * r5 / 15);
    *I3 = i3;
    *I1 = 0.5 * i3 + z;
}

/* ---- random numbers (splitmix64: seeded, platform independent) ---------------- */

static unsigned long long rng_next(unsigned long long *s)
{
    unsigned long long z = (*s += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
}
static double rng_uniform(unsigned long long *s) { return (rng_next(s) >> 11) * (1.0 / 9007199254740992.0); }
static double rng_normal(unsigned long long *s)
{
    double u1 = rng_uniform(s), u2 = rng_uniform(s);
    if (u1 < 1e-300) u1 = 1e-300;
    return sqrt(-2 * log(u1)) * cos(2 * M_PI * u2);
}

/* ---- storage ------------------------------------------------------------------ */

#define GROW(p, n) ((p) = realloc((p), (size_t)(n) * sizeof *(p)))

static int floes_reserve(dem *d, int cap)
{
    if (cap <= d->cap) return 0;
    int nc = d->cap ? d->cap : 64;
    while (nc < cap) nc *= 2;
    int ok = 1;
#define R(p) ok &= GROW(d->p, nc) != NULL
#define RK(p, k) ok &= ((d->p = realloc(d->p, (size_t)nc * (k) * sizeof *d->p)) != NULL)
    DEM_FLOE_ARRAYS(R, RK)
#undef R
#undef RK
    if (!ok) {
        ij_error("dem: out of memory for %d floes", nc);
        return -1;
    }
    d->cap = nc;
    return 0;
}

int dem_floes_reserve(dem *d, int cap) { return floes_reserve(d, cap); }

/* The pose-dependent caches of floe i: body axes, world angular velocity
 * and the pair loop's record (its sizes and mass are set once, in add_floe_raw). */
static inline void refresh_axes(dem *d, int i)
{
    ij_vec3 ex, ey, ez;
    q4_axes(d->q[i], &ex, &ey, &ez);
    d->ex[i] = ex;
    d->ey[i] = ey;
    d->ez[i] = ez;
    ij_vec3 w = d->wb[i]; /* body -> world with the axes just computed */
    d->ww[i] = v3_axpy(v3_axpy(v3_scale(ex, w.x), w.y, ey), w.z, ez);
    dem_geo *g = &d->geo[i];
    g->x = d->x[i];
    g->n = ez;
}

static double floe_energy(const dem *d, int i)
{
    ij_vec3 w = d->wb[i];
    return 0.5 * d->mass[i] * v3_norm2(d->v[i]) +
           0.5 * (d->i1[i] * (w.x * w.x + w.y * w.y) + d->i3[i] * w.z * w.z) + d->mass[i] * d->g * d->x[i].z;
}

static int add_floe_raw(dem *d, double R1, double R2, ij_vec3 x, ij_vec3 v, ij_quat q, ij_vec3 wb)
{
    if (floes_reserve(d, d->n + 1) != 0) return -1;
    int i = d->n++;
    d->id[i] = d->next_id++;
    d->r1[i] = R1;
    d->r2[i] = R2;
    d->vol[i] = dem_shape_volume(R1, R2);
    d->mass[i] = d->rho_i * d->vol[i];
    d->inv_m[i] = 1.0 / d->mass[i];
    double I1, I3;
    dem_shape_inertia(R1, R2, &I1, &I3);
    d->i1[i] = d->rho_i * I1;
    d->i3[i] = d->rho_i * I3;
    d->rout[i] = R1 + R2;
    d->x[i] = x;
    d->v[i] = v;
    d->q[i] = q4_normalize(q);
    d->wb[i] = wb;
    d->water_stale = 1;
    dem_geo *g = &d->geo[i];
    g->r1 = R1;
    g->r2 = R2;
    g->rout = d->rout[i];
    g->mass = d->mass[i];
    refresh_axes(d, i);
    const ij_vec3 z = v3(0, 0, 0);
    d->tf[i] = z;
    for (int k = 0; k < DEM_F_NKIND; k++) d->fk[(size_t)i * DEM_F_NKIND + k] = z;
    d->hbed[i] = d->hbar[i] = d->hwl[i] = d->hwr[i] = d->hup[i] = z;
    d->wnear[i] = 0;
    for (int s = 0; s < DEM_NPSLOT; s++) {
        d->pslot_k[(size_t)i * DEM_NPSLOT + s] = -1;
        d->pslot_h[(size_t)i * DEM_NPSLOT + s] = d->pslot_f[(size_t)i * DEM_NPSLOT + s] = z;
        d->pslot_x[(size_t)i * DEM_NPSLOT + s] = z;
    }
    d->xbuild[i] = x;
    d->held[i] = 0;
    d->slp[i] = (dem_sleep_rec){0};
    d->exposed[i] = 1;
    d->entered++;
    d->need_rebuild = 1;
    if (d->e0_set) {
        d->e_in += floe_energy(d, i);
        d->win_pflux = v3_axpy(d->win_pflux, -d->mass[i], v);
    }
    return d->id[i];
}

int dem_add_floe(dem *d, double diameter, double thickness, ij_vec3 x, ij_vec3 v, ij_quat q,
                 ij_vec3 w_body)
{
    double R2 = 0.5 * thickness, R1 = 0.5 * diameter - R2;
    if (!(R1 > 0) || !(R2 > 0)) {
        ij_error("dem: floe diameter %g m must exceed its thickness %g m", diameter, thickness);
        return -1;
    }
    return add_floe_raw(d, R1, R2, x, v, q, w_body);
}

/* Floe leaves: its energy and momentum are booked, arrays compacted (order
 * kept). Its share of the works and impulses is in the running sums already. */
static void remove_floes(dem *d, const unsigned char *gone)
{
    int *map = malloc((size_t)(d->n ? d->n : 1) * sizeof(int));
    int m = 0;
    for (int i = 0; i < d->n; i++) {
        if (gone[i]) {
            map[i] = -1;
            d->e_out += floe_energy(d, i);
            d->win_pflux = v3_axpy(d->win_pflux, d->mass[i], d->v[i]);
            d->left++;
            continue;
        }
        map[i] = m;
        if (m != i) {
#define MV(p) d->p[m] = d->p[i]
#define MVK(p, k) memcpy(&d->p[(size_t)m * (k)], &d->p[(size_t)i * (k)], (k) * sizeof *d->p)
            DEM_FLOE_ARRAYS(MV, MVK)
#undef MV
#undef MVK
        }
        m++;
    }
    /* pair list: drop pairs of gone floes, renumber (monotone: stays sorted) */
    int np = 0;
    for (int p = 0; p < d->np; p++) {
        int a = map[d->pi[p]], b = map[d->pj[p]];
        if (a < 0 || b < 0) continue;
        d->pi[np] = a;
        d->pj[np] = b;
        d->ph[np] = d->ph[p];
        np++;
    }
    d->np = np;
    d->n = m;
    d->need_rebuild = 1;
    d->water_stale = 1;
    free(map);
}

/* ---- Verlet list ------------------------------------------------------------- */

/* Candidates of one floe, sorted ascending (a handful: insertion sort). */
static void sort_small(int *a, int m)
{
    for (int k = 1; k < m; k++) {
        int v = a[k], l = k - 1;
        while (l >= 0 && a[l] > v) {
            a[l + 1] = a[l];
            l--;
        }
        a[l + 1] = v;
    }
}

static int list_order(int *pi, int *pj, ij_vec3 *ph, int np);

/* Two lists from one cell-grid search (docs/model.md part 3, "Neighbour
 * search"), both valid while no centre has moved more than skin/2 since the
 * build (so that no centre distance has shrunk by more than skin):
 *   contact pairs: |x_i - x_j| < R_out,i + R_out,j + skin (every pair whose
 *     bounding spheres can meet), sorted by (i, j), springs carried over;
 *   shadow neighbours: |x_i - x_j| < L_ij + skin, L_ij = shadow_distance
 *     (R_out,i + R_out,j), per floe in both directions (every floe that can
 *     lie within L_ij before the next build). */
static int build_list(dem *d)
{
    double t0 = ij_wtime();
    int n = d->n;
    int *oi = d->pi, *oj = d->pj;
    ij_vec3 *oh = d->ph;
    int onp = d->np;
    d->pi = d->pj = NULL;
    d->ph = NULL;
    if (list_order(oi, oj, oh, onp) != 0) {
        free(oi), free(oj), free(oh);
        d->np = 0;
        ij_error("dem: out of memory for the pair list (%d pairs)", onp);
        return -1;
    }
    const double skin = d->P.skin, sdist = d->P.shadow_distance;
    const double sfac = sdist > 1.0 ? sdist : 1.0; /* the longer of the two reaches */
    int cap = d->pcap > 8 * n ? d->pcap : 8 * n + 16, np = 0; /* ~6 a floe in a jam */
    int *ni = malloc((size_t)cap * sizeof(int)), *nj = malloc((size_t)cap * sizeof(int));
    ij_vec3 *nh = malloc((size_t)cap * sizeof(ij_vec3));
    double *ng = malloc((size_t)cap * sizeof(double)); /* gap lower bound at the build */
    int scap = 2 * cap, ns = 0; /* shadow pairs (i < j) */
    int *si = malloc((size_t)scap * sizeof(int)), *sj = malloc((size_t)scap * sizeof(int));
    double *sl = malloc((size_t)scap * sizeof(double));
    int ok = ni && nj && nh && ng && si && sj && sl;
    if (n > 0 && ok) {
        double x0 = INFINITY, x1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY, rmax = 0;
        for (int i = 0; i < n; i++) {
            x0 = fmin(x0, d->x[i].x);
            x1 = fmax(x1, d->x[i].x);
            y0 = fmin(y0, d->x[i].y);
            y1 = fmax(y1, d->x[i].y);
            rmax = fmax(rmax, d->rout[i]);
        }
        double cs = 2 * sfac * rmax + skin;
        int gx = (int)((x1 - x0) / cs) + 1, gy = (int)((y1 - y0) / cs) + 1;
        if ((double)gx * gy > 4.0 * n + 1024) { /* sparse: cap the grid, cells get longer */
            double sc = sqrt((double)gx * gy / (4.0 * n + 1024));
            cs *= sc;
            gx = (int)((x1 - x0) / cs) + 1;
            gy = (int)((y1 - y0) / cs) + 1;
        }
        size_t nc = (size_t)gx * gy;
        int *cstart = calloc(nc + 1, sizeof(int)), *cell = malloc((size_t)n * sizeof(int));
        int *items = malloc((size_t)n * sizeof(int)), *fill = calloc(nc, sizeof(int));
        int *cand = malloc((size_t)n * sizeof(int));
        ok = cstart && cell && items && fill && cand;
        if (ok) {
            for (int i = 0; i < n; i++) {
                int cx = (int)((d->x[i].x - x0) / cs), cy = (int)((d->x[i].y - y0) / cs);
                cell[i] = cx * gy + cy;
                cstart[cell[i] + 1]++;
            }
            for (size_t c = 0; c < nc; c++) cstart[c + 1] += cstart[c];
            for (int i = 0; i < n; i++) items[cstart[cell[i]] + fill[cell[i]]++] = i;
            int op = 0;
            for (int i = 0; i < n && ok; i++) {
                int cx = cell[i] / gy, cy = cell[i] % gy, nc2 = 0;
                const ij_vec3 xi = d->x[i];
                const double ri = d->rout[i];
                for (int ax = cx - 1; ax <= cx + 1; ax++)
                    for (int ay = cy - 1; ay <= cy + 1; ay++) {
                        if (ax < 0 || ay < 0 || ax >= gx || ay >= gy) continue;
                        size_t c = (size_t)ax * gy + ay;
                        for (int k = cstart[c]; k < cstart[c + 1]; k++) {
                            int j = items[k];
                            if (j <= i) continue;
                            double r = sfac * (ri + d->rout[j]) + skin;
                            if (v3_norm2(v3_sub(xi, d->x[j])) < r * r) cand[nc2++] = j;
                        }
                    }
                sort_small(cand, nc2);
                for (int k = 0; k < nc2; k++) {
                    int j = cand[k];
                    const double reach = ri + d->rout[j], D2 = v3_norm2(v3_sub(xi, d->x[j]));
                    const double L = sdist * reach, rs = L + skin, rc = reach + skin;
                    if (D2 < rs * rs) {
                        if (ns == scap) {
                            scap *= 2;
                            ok &= GROW(si, scap) != NULL;
                            ok &= GROW(sj, scap) != NULL;
                            ok &= GROW(sl, scap) != NULL;
                            if (!ok) break;
                        }
                        si[ns] = i;
                        sj[ns] = j;
                        sl[ns] = L * L; /* the same bits as the test's L^2 */
                        ns++;
                    }
                    if (!(D2 < rc * rc)) continue;
                    /* the core disks within sa + sb + 2 skin (the tilt budget) */
                    const double ssum = d->geo[i].r2 + d->geo[j].r2, rl = ssum + 2 * skin;
                    const double lb = dem_disk_dist2_lower(v3_sub(d->geo[j].x, d->geo[i].x), d->geo[i].n,
                                                           d->geo[j].n, d->geo[i].r1, d->geo[j].r1);
                    if (lb >= rl * rl) continue;
                    if (np == cap) {
                        cap *= 2;
                        ok &= GROW(ni, cap) != NULL;
                        ok &= GROW(nj, cap) != NULL;
                        ok &= GROW(nh, cap) != NULL;
                        ok &= GROW(ng, cap) != NULL;
                        if (!ok) break;
                    }
                    ng[np] = sqrt(lb) - ssum; /* (NaN: never far) */
                    while (op < onp && (oi[op] < i || (oi[op] == i && oj[op] < j))) op++;
                    nh[np] = (op < onp && oi[op] == i && oj[op] == j) ? oh[op] : v3(0, 0, 0);
                    ni[np] = i;
                    nj[np] = j;
                    np++;
                }
            }
        }
        free(cand);
        free(cstart);
        free(cell);
        free(items);
        free(fill);
    }
    free(oi);
    free(oj);
    free(oh);
    /* the far pairs (gap >= DEM_FAR_GAP at the build, no spring) after the
     * others, each part in (i, j) order; 4 entries of room past np for the
     * pair loop's loads of the last block */
    int nnear = 0;
    if (ok && cap < np + 4) {
        cap = np + 4;
        ok &= GROW(ni, cap) != NULL;
        ok &= GROW(nj, cap) != NULL;
        ok &= GROW(nh, cap) != NULL;
        ok &= GROW(ng, cap) != NULL;
    }
    if (ok) {
        int *ti = malloc((size_t)cap * sizeof(int)), *tj = malloc((size_t)cap * sizeof(int));
        ij_vec3 *th = malloc((size_t)cap * sizeof(ij_vec3));
        double *tg = malloc((size_t)cap * sizeof(double));
        ok = ti && tj && th && tg;
        if (ok) {
            int nfar = 0; /* the far pairs first at the end of ni, nj, nh, ng (p >= k), then moved */
            for (int p = 0; p < np; p++) {
                const int far = ng[p] >= DEM_FAR_GAP && nh[p].x == 0 && nh[p].y == 0 && nh[p].z == 0;
                if (far) {
                    ni[nfar] = ni[p], nj[nfar] = nj[p], ng[nfar] = 0.999 * ng[p] - 1e-9; /* (nfar <= p) */
                    nfar++;
                } else {
                    ti[nnear] = ni[p], tj[nnear] = nj[p], th[nnear] = nh[p], tg[nnear] = -INFINITY;
                    nnear++;
                }
            }
            for (int f = 0; f < nfar; f++) {
                const int k = nnear + f;
                ti[k] = ni[f], tj[k] = nj[f], th[k] = v3(0, 0, 0), tg[k] = ng[f];
            }
            for (int p = np; p < np + 4; p++) ti[p] = tj[p] = 0, th[p] = v3(0, 0, 0), tg[p] = INFINITY;
            free(ni), free(nj), free(nh), free(ng);
            ni = ti, nj = tj, nh = th, ng = tg;
        } else {
            free(ti), free(tj), free(th), free(tg);
        }
    }
    d->pnear = nnear;
    d->pi = ni;
    d->pj = nj;
    d->ph = nh;
    d->np = np;
    d->pcap = cap;
    free(d->pout);
    /* 128-byte aligned (64 would do): each 256-byte record on 4 cache lines
     * of its own, two whole 128-byte pairs of lines (the L2's adjacent-line
     * prefetch fetches the other line of a pair) */
    d->pout = aligned_alloc(128, (size_t)(cap ? cap : 1) * sizeof *d->pout);
    free(d->ptouch);
    d->ptouch = calloc((size_t)cap + 4, 1); /* + a whole block of 4 past the end */
    free(d->adj_start);
    free(d->adj);
    free(d->pgi);
    free(d->pgj);
    free(d->nbr_start);
    free(d->nbr_g);
    free(d->nbr_lim2);
    free(d->nbr_hint);
    free(d->pconst);
    free(d->nbuild);
    const size_t np4 = ((size_t)np + 3) / 4 * 4, nmax = (size_t)2 * ns + 4 * (size_t)n + 1; /* padded */
    d->adj_start = calloc((size_t)n + 1, sizeof(int));
    d->adj = malloc((size_t)(2 * np + 1) * sizeof(int));
    d->pgi = calloc(np4 + 4, sizeof(int));
    d->pgj = calloc(np4 + 4, sizeof(int));
    d->nbr_start = calloc((size_t)n + 1, sizeof(int));
    d->nbr_g = malloc(nmax * sizeof(int));
    d->nbr_lim2 = malloc(nmax * sizeof(double));
    d->nbr_hint = calloc((size_t)(n ? n : 1), sizeof(int));
    d->pconst = malloc((np4 / 4 * DEM_PC_N * 4 + 4) * sizeof(double)); /* (every entry written below) */
    if (d->pconst) /* the lanes past np: never near (the pair loop's lower-bound test), always asleep */
        for (size_t p = (size_t)np; p < np4; p++) {
            double *pc = &d->pconst[p / 4 * (4 * DEM_PC_N) + p % 4];
            pc[4 * DEM_PC_RS] = pc[4 * DEM_PC_RB] = 0;
            pc[4 * DEM_PC_THR] = -INFINITY;
            pc[4 * DEM_PC_GAP] = INFINITY;
        }
    free(d->hmove);
    free(d->qhead);
    free(d->pa_near);
    free(d->pa_far);
    free(d->pa_low);
    d->pa_near = malloc(((size_t)n + 1) * sizeof(int));
    d->pa_far = malloc(((size_t)n + 1) * sizeof(int));
    d->pa_low = malloc(((size_t)n + 1) * sizeof(int));
    d->qhead = malloc((size_t)(np ? np : 1) * sizeof *d->qhead);
    d->hmove = calloc(((size_t)n + 3) / 4 * 4 + 4, sizeof(double)); /* zero: at the build */
    d->nbuild = malloc(((size_t)n + 3) / 4 * 32 * sizeof(double) + sizeof(double));
    int *pos = malloc((size_t)(n ? n : 1) * sizeof(int));
    if (!ok || !d->pout || !d->ptouch || !d->adj_start || !d->adj || !d->pgi || !d->pgj || !d->nbr_start ||
        !d->nbr_g || !d->nbr_lim2 || !d->nbr_hint || !d->pconst || !d->nbuild || !d->hmove || !d->qhead || !pos ||
        !d->pa_near || !d->pa_far || !d->pa_low) {
        ij_error("dem: out of memory for the pair list (%d pairs, %d shadow pairs)", np, ns);
        free(si), free(sj), free(sl), free(pos), free(ng);
        d->np = 0;
        return -1;
    }
    /* a carried spring is non-zero only if its pair touched: the flag says so
     * until the pair loop evaluates the pair again (an apart pair is reset
     * only when its flag is set) */
    for (int p = 0; p < np; p++)
        d->ptouch[p] = (nh[p].x != 0 || nh[p].y != 0 || nh[p].z != 0) ? DEM_PAIR_TOUCH : 0;
    for (int p = 0; p < np; p++) {
        d->adj_start[ni[p] + 1]++;
        d->adj_start[nj[p] + 1]++;
        d->pgi[p] = DEM_GEO_STRIDE * ni[p];
        d->pgj[p] = DEM_GEO_STRIDE * nj[p];
        double *pc = &d->pconst[(size_t)(p / 4) * (4 * DEM_PC_N) + p % 4];
        const double ssum = d->r2[ni[p]] + d->r2[nj[p]];
        pc[4 * DEM_PC_RS] = d->r1[ni[p]] + d->r1[nj[p]];
        pc[4 * DEM_PC_RB] = d->r1[nj[p]];
        pc[4 * DEM_PC_THR] = ssum * ssum * (1.0 + 1e-9);
        pc[4 * DEM_PC_GAP] = ng[p];
        d->qhead[p] = (dem_qhead){ni[p], nj[p], p, &nh[p], &d->pout[p]};
    }
    /* the group ranges of the fused step: each part of the list is in
     * (i, j) order, so the pairs whose first floe is in i0 .. i1-1 are
     * pa_near[i0] .. pa_near[i1]-1 and pa_far[i0] .. pa_far[i1]-1 */
    for (int i = 0, p = 0, q = nnear; i <= n; i++) {
        while (p < nnear && ni[p] < i) p++;
        while (q < np && ni[q] < i) q++;
        d->pa_near[i] = p;
        d->pa_far[i] = q;
    }
    for (int i = 0; i <= n; i++) d->pa_low[i] = n;
    for (int p = 0; p < np; p++)
        if (ni[p] < d->pa_low[nj[p]]) d->pa_low[nj[p]] = ni[p];
    for (int i = n - 1; i >= 0; i--)
        if (d->pa_low[i + 1] < d->pa_low[i]) d->pa_low[i] = d->pa_low[i + 1];
    for (int i = 0; i < n; i++) d->adj_start[i + 1] += d->adj_start[i];
    memcpy(pos, d->adj_start, (size_t)n * sizeof(int));
    for (int p = 0; p < np; p++) {
        d->adj[pos[ni[p]]++] = p;
        d->adj[pos[nj[p]]++] = p;
    }
    /* shadow lists: each floe's neighbours in ascending order */
    for (int s = 0; s < ns; s++) {
        d->nbr_start[si[s] + 1]++;
        d->nbr_start[sj[s] + 1]++;
    }
    for (int i = 0; i < n; i++) /* (at least one block: floe_shadowed tests one without a check) */
        d->nbr_start[i + 1] = d->nbr_start[i] + (d->nbr_start[i + 1] > 4 ? (d->nbr_start[i + 1] + 3) / 4 * 4 : 4);
    memcpy(pos, d->nbr_start, (size_t)n * sizeof(int));
    for (int s = 0; s < ns; s++) {
        int a = pos[si[s]]++, b = pos[sj[s]]++;
        d->nbr_g[a] = DEM_GEO_STRIDE * sj[s];
        d->nbr_g[b] = DEM_GEO_STRIDE * si[s];
        d->nbr_lim2[a] = d->nbr_lim2[b] = sl[s];
    }
    for (int i = 0; i < n; i++) /* padding: the floe itself */
        for (int k = pos[i]; k < d->nbr_start[i + 1]; k++) {
            d->nbr_g[k] = DEM_GEO_STRIDE * i;
            d->nbr_lim2[k] = 0;
        }
    free(pos);
    free(si), free(sj), free(sl), free(ng);
    for (int i = 0; i < n; i++) d->xbuild[i] = d->x[i];
    for (int i = 0; i < (n + 3) / 4 * 4; i++) {
        double *b = &d->nbuild[(size_t)(i / 4) * 32 + i % 4];
        const ij_vec3 nb = i < n ? d->geo[i].n : v3(0, 0, 0), xb = i < n ? d->geo[i].x : v3(0, 0, 0);
        b[0] = nb.x, b[4] = nb.y, b[8] = nb.z;
        b[12] = i < n ? skin * skin / (4 * d->r1[i] * d->r1[i]) : INFINITY;
        b[16] = xb.x, b[20] = xb.y, b[24] = xb.z;
        b[28] = i < n ? d->r1[i] : 0;
    }
    d->nbuild_n = n;
    d->need_rebuild = 0;
    d->sleep_dirty = 1;
    d->tph[0] += ij_wtime() - t0;
    return 0;
}

/* Spatial order: floes are renumbered by their cell of the list grid (x-major)
 * at every list rebuild, so that neighbours sit close in memory (the pair loop
 * reads both floes of a pair). Serial and deterministic; ids, histories and
 * accumulators move with their floes. */
typedef struct {
    int i, j;
    ij_vec3 h;
} pair_rec;

static int cmp_pair(const void *a, const void *b)
{
    const pair_rec *x = a, *y = b;
    if (x->i != y->i) return (x->i > y->i) - (x->i < y->i);
    return (x->j > y->j) - (x->j < y->j);
}

/* The old pair list in (i, j) order again before a build: it is that order,
 * or two runs of it (the pairs, then the far pairs: build_list), or, after
 * remove_floes compacted it, still two runs; anything else is sorted. */
static int list_order(int *pi, int *pj, ij_vec3 *ph, int np)
{
    int k = 1;
    while (k < np && (pi[k - 1] < pi[k] || (pi[k - 1] == pi[k] && pj[k - 1] < pj[k]))) k++;
    if (k >= np) return 0;
    pair_rec *a = malloc((size_t)np * sizeof *a), *b = malloc((size_t)np * sizeof *b);
    if (!a || !b) {
        free(a), free(b);
        return -1;
    }
    for (int p = 0; p < np; p++) a[p] = (pair_rec){pi[p], pj[p], ph[p]};
    int two = 1;
    for (int p = k + 1; p < np && two; p++) two = cmp_pair(&a[p - 1], &a[p]) < 0;
    if (two) { /* merge the runs [0, k) and [k, np) */
        int x = 0, y = k, m = 0;
        while (x < k && y < np) b[m++] = cmp_pair(&a[y], &a[x]) < 0 ? a[y++] : a[x++];
        while (x < k) b[m++] = a[x++];
        while (y < np) b[m++] = a[y++];
    } else {
        memcpy(b, a, (size_t)np * sizeof *a);
        qsort(b, (size_t)np, sizeof *b, cmp_pair);
    }
    for (int p = 0; p < np; p++) pi[p] = b[p].i, pj[p] = b[p].j, ph[p] = b[p].h;
    free(a), free(b);
    return 0;
}

/* The floe array base (cap elements of elem bytes) in the order perm:
 * b[k] <- base[perm[k]], into a new buffer that replaces the old one (no copy
 * back); the element sizes of the floe arrays get a copy loop of their own
 * (a fixed-size memcpy is a few moves, not a call). NULL when out of memory
 * (base is then unchanged). */
#define PERMUTE_SIZE(S)                                                                            \
    if (elem == (S)) {                                                                             \
        for (int k = 0; k < n; k++) memcpy(b + (size_t)k * (S), a + (size_t)perm[k] * (S), (S));  \
    } else
static void *permuted(void *base, size_t elem, const int *perm, int n, int cap)
{
    char *a = base, *b = malloc((size_t)cap * elem);
    if (!b) return NULL;
    PERMUTE_SIZE(1) PERMUTE_SIZE(4) PERMUTE_SIZE(8) PERMUTE_SIZE(16) PERMUTE_SIZE(24) PERMUTE_SIZE(32)
    PERMUTE_SIZE(48) PERMUTE_SIZE(sizeof(dem_geo)) PERMUTE_SIZE(DEM_F_NKIND * sizeof(ij_vec3))
    for (int k = 0; k < n; k++) memcpy(b + (size_t)k * elem, a + (size_t)perm[k] * elem, elem);
    free(base);
    return b;
}
#undef PERMUTE_SIZE

static int sort_floes(dem *d)
{
    int n = d->n;
    if (n < 2) return 0;
    double x0 = INFINITY, y0 = INFINITY, y1 = -INFINITY, rmax = 0;
    for (int i = 0; i < n; i++) {
        x0 = fmin(x0, d->x[i].x);
        y0 = fmin(y0, d->x[i].y);
        y1 = fmax(y1, d->x[i].y);
        rmax = fmax(rmax, d->rout[i]);
    }
    double cs = 2 * rmax + d->P.skin;
    long gy = (long)((y1 - y0) / cs) + 1;
    long *key = malloc((size_t)n * sizeof(long));
    int *perm = malloc((size_t)n * sizeof(int)), *inv = malloc((size_t)n * sizeof(int));
    if (!key || !perm || !inv) {
        free(key), free(perm), free(inv);
        return -1;
    }
    int sorted = 1;
    for (int i = 0; i < n; i++) {
        key[i] = (long)((d->x[i].x - x0) / cs) * gy + (long)((d->x[i].y - y0) / cs);
        if (i > 0 && key[i] < key[i - 1]) sorted = 0;
        perm[i] = i;
    }
    if (!sorted) {
        /* stable insertion into key order via merge sort on (key, index) */
        int *a = perm, *b = inv;
        for (int w = 1; w < n; w *= 2) {
            for (int lo = 0; lo < n; lo += 2 * w) {
                int mid = lo + w < n ? lo + w : n, hi = lo + 2 * w < n ? lo + 2 * w : n;
                int p = lo, q = mid, k = lo;
                while (p < mid && q < hi) b[k++] = key[a[q]] < key[a[p]] ? a[q++] : a[p++];
                while (p < mid) b[k++] = a[p++];
                while (q < hi) b[k++] = a[q++];
            }
            int *t = a;
            a = b;
            b = t;
        }
        if (a != perm) memcpy(perm, a, (size_t)n * sizeof(int));
        for (int k = 0; k < n; k++) inv[perm[k]] = k;
        int okp = 1;
#define PM(p)                                                                                      \
    do {                                                                                           \
        void *np_ = permuted(d->p, sizeof *d->p, perm, n, d->cap);                                 \
        if (np_) d->p = np_;                                                                       \
        else okp = 0;                                                                              \
    } while (0)
#define PMK(p, k)                                                                                  \
    do {                                                                                           \
        void *np_ = permuted(d->p, (k) * sizeof *d->p, perm, n, d->cap);                           \
        if (np_) d->p = np_;                                                                       \
        else okp = 0;                                                                              \
    } while (0)
        DEM_FLOE_ARRAYS(PM, PMK)
#undef PM
#undef PMK
        if (!okp) { /* some arrays moved, others not: the state is lost */
            ij_error("dem: out of memory renumbering %d floes", n);
            free(key), free(perm), free(inv);
            return -1;
        }
        /* the pair list keeps its springs: renumber, orient i < j (the spring
         * is the force on i: flip it with the pair), sort by (i, j) */
        pair_rec *pr = malloc((size_t)(d->np ? d->np : 1) * sizeof *pr);
        if (!pr) {
            free(key), free(perm), free(inv);
            return -1;
        }
        for (int p = 0; p < d->np; p++) {
            int a2 = inv[d->pi[p]], b2 = inv[d->pj[p]];
            pr[p].h = d->ph[p];
            if (a2 > b2) {
                int t = a2;
                a2 = b2;
                b2 = t;
                pr[p].h = v3_neg(pr[p].h);
            }
            pr[p].i = a2;
            pr[p].j = b2;
        }
        qsort(pr, (size_t)d->np, sizeof *pr, cmp_pair);
        for (int p = 0; p < d->np; p++) {
            d->pi[p] = pr[p].i;
            d->pj[p] = pr[p].j;
            d->ph[p] = pr[p].h;
        }
        free(pr);
    }
    free(key), free(perm), free(inv);
    return 0;
}

/* ---- creation ---------------------------------------------------------------- */

/* The largest stable step of one contact, the linear spring-dashpot on a
 * mode of mass m_mode whose dashpot c = 2 zeta sqrt(m_trans k_n) is set
 * from the translational pair mass m_trans (lin_pair, called by acc_init in dem_force.h): the
 * mode's damping ratio is z = zeta sqrt(m_trans / m_mode). The DEM's step
 * (integrate_floe) is central differences with the dashpot on the velocity
 * of the half step before, v+ = v- + dt (-k x - c v-)/m, x+ = x + dt v+;
 * its amplification matrix has trace 2 - W^2 - 2 z W and determinant
 * 1 - 2 z W (W = w0 dt, w0 = sqrt(k_n / m_mode)), and the Jury conditions
 * give W < 2 (sqrt(1 + z^2) - z) (Belytschko, Liu & Moran 2000, Nonlinear
 * Finite Elements for Continua and Structures, sec. 6.3, the central
 * difference method with damping): 2/w0 without damping, less with it. */
double dem_stable_step(double kn, double zeta, double m_trans, double m_mode)
{
    const double z = zeta * sqrt(m_trans / m_mode);
    return 2.0 / sqrt(kn / m_mode) * (sqrt(1.0 + z * z) - z);
}

/* The tunnelling guard. The overlap of a floe with a pier of radius r_p is
 * R2 + r_p - |core - axis| and with a floe j R2 + R2_j - |core - core_j|: it
 * grows from 0 to its largest value, R2 + r_p (R2 + R2_j), as the cores
 * cross, and changes by no more than the floes' points move. If a floe's
 * point moves at most s in one step, two samples astride a crossing differ
 * from that largest value by at most s together, so one of them is within
 * s/2 of it: while s <= (largest - limit), with the limit L =
 * max_overlap x thickness, no floe crosses a pier or a floe between two
 * steps without an overlap above L, which stops the run. Floe pairs share
 * the bound (both move): s <= (2 R2 - L)/2 each. The thinnest floe (R2,
 * the time-step check's) and the thinnest pier set the bound; the barrier,
 * the banks and the bed are half-spaces, whose overlap only grows. */
static int step_reach_bound(dem *d, double R2)
{
    const double L = d->P.max_overlap * d->P.thickness;
    double reach = 0.5 * (2 * R2 - L);
    const char *what = "floe against floe";
    int kp = -1;
    for (int k = 0; k < d->P.npiers; k++) {
        const double s = R2 + 0.5 * d->P.piers[k].diameter - L;
        if (s < reach) reach = s, kp = k, what = "floe against pier";
    }
    if (!(reach > 0)) {
        const double deep = kp >= 0 ? R2 + 0.5 * d->P.piers[kp].diameter : 2 * R2;
        char at[48] = "";
        if (kp >= 0) snprintf(at, sizeof at, ", pier %d at chainage %g m", kp + 1, d->P.piers[kp].chainage);
        ij_error("dem: the overlap limit ice.numerics.max_overlap x thickness = %.3g m is not below "
                 "the deepest overlap of the thinnest floe (thickness %.3g m) %s (%.3g m%s): a floe "
                 "could cross it unseen; lower ice.numerics.max_overlap below %.3g",
                 L, 2 * R2, what, deep, at, deep / d->P.thickness);
        return -1;
    }
    d->step_reach = reach;
    return 0;
}

static int setup_common(dem *d, const dem_config *c)
{
    d->P = *c->ice;
    d->rho_i = d->P.density;
    d->rho_w = d->P.water_density;
    d->g = d->P.gravity;
    d->dt = d->P.dt;
    double le = log(d->P.restitution);
    d->zeta = -le / sqrt(M_PI * M_PI + le * le);
    d->sqrt_kt_ratio = sqrt(d->P.kt_ratio);
    dem_law_setup(d);
    d->shadow_cos = cos(d->P.shadow_angle * (M_PI / 180.0));
    for (int k = 0; k < 6; k++) { /* bed samples: rim directions at 60 deg */
        d->rim6_cos[k] = cos(k * (M_PI / 3.0));
        d->rim6_sin[k] = sin(k * (M_PI / 3.0));
    }
    d->nthreads = d->P.threads;
    dem_reseed(d, c->seed); /* (no sizes drawn yet: the generator only) */
    d->nsec = c->nsec > 0 ? c->nsec : 1;
    d->nsub = c->subsections > 0 ? c->subsections : 1;
    d->sx = malloc((size_t)d->nsec * sizeof(double));
    for (int i = 0; i < d->nsec; i++) d->sx[i] = c->sec_x ? c->sec_x[i] : 0.0;
    d->sx_inv_dx = d->nsec > 1 ? (d->nsec - 1) / (d->sx[d->nsec - 1] - d->sx[0]) : 0.0;
    if (ij_flow_sections_alloc(&d->flow, d->nsec) != 0 || ij_ice_sections_alloc(&d->ice_out, d->nsec) != 0)
        return -1;
    d->sec_drag = calloc((size_t)d->nsec, sizeof(double));
    d->pore_v = calloc((size_t)d->nsec, sizeof(double));
    if (!d->sec_drag || !d->pore_v) return -1;
    d->porous_c = c->porous_coef > 0 ? c->porous_coef : 0;
    d->mean_surfaces = c->mean_surfaces;
    d->porosity_max = c->porosity_max > 0 ? c->porosity_max : 0.95;
    d->ch = c->ch;
    d->wall_ymin = c->y_min;
    d->wall_ymax = c->y_max;
    if (dem_bed_build(d, c->tri, c->ntri) != 0) {
        ij_error("dem: out of memory for the bed grid");
        return -1;
    }
    d->barrier_on = d->P.has_barrier;
    d->barrier_off_t = NAN;
    d->wall_xbar = d->barrier_on ? d->P.barrier_chainage : INFINITY; /* (dem_floe_walls) */
    int npier = d->P.npiers;
    d->pier_zbase = calloc((size_t)(npier ? npier : 1), sizeof(double));
    d->win_pier_imp = calloc((size_t)(npier ? npier : 1) * 3, sizeof(double));
    d->win_pier_mom = calloc((size_t)(npier ? npier : 1), sizeof(double));
    d->diag.npier = npier;
    d->diag.pier_force = calloc((size_t)(npier ? npier : 1) * 3, sizeof(double));
    d->diag.pier_moment = calloc((size_t)(npier ? npier : 1), sizeof(double));
    /* copy the piers: the scene may be freed before the DEM */
    if (npier) {
        d->P.piers = malloc((size_t)npier * sizeof(ij_pier));
        memcpy(d->P.piers, c->ice->piers, (size_t)npier * sizeof(ij_pier));
    }
    d->P.pf_x = d->P.pf_stage = d->P.pf_velocity = d->P.pf_porous = NULL; /* not used inside */
    for (int k = 0; k < npier; k++) {
        double z = 0;
        if (d->ch) z = ij_channel_bed_z(d->ch, d->P.piers[k].chainage, d->P.piers[k].y);
        else dem_bed_height(d, d->P.piers[k].chainage, d->P.piers[k].y, &z);
        d->pier_zbase[k] = z;
    }
    /* buoyancy quadrature */
    int naz = d->P.buoyancy_azimuth, nr = d->P.buoyancy_rim;
    d->qcos = malloc((size_t)naz * sizeof(double));
    d->qsin = malloc((size_t)naz * sizeof(double));
    for (int a = 0; a < naz; a++) {
        double phi = (a + 0.5) * 2 * M_PI / naz;
        d->qcos[a] = cos(phi);
        d->qsin[a] = sin(phi);
    }
    dem_gauss01(2, d->qcore_x, d->qcore_w);
    d->qrim_x = malloc((size_t)nr * sizeof(double));
    d->qrim_w = malloc((size_t)nr * sizeof(double));
    dem_gauss01(nr, d->qrim_x, d->qrim_w);
    /* still water at the lowest bed + 1 m until a flow is set */
    for (int i = 0; i < d->nsec; i++) d->flow.stage[i] = d->ch ? d->ch->z_bed[i] + 1.0 : 0.0;
    dem_water_prepare(d);
    d->pack_pending = d->P.pack_count > 0;
    d->need_rebuild = 1;

    /* Time-step check: central differences are stable for omega dt < 2; we ask
     * dt <= dt_fraction sqrt(m_eff/k_n) with m_eff the pair mass of two of the
     * lightest floes struck at the rim (rotation makes the rim lighter:
     * m / (1 + m r^2 / I1)). */
    double d_min = d->P.diameter - 3 * d->P.diameter_sd, h_min = d->P.thickness - 3 * d->P.thickness_sd;
    if (d_min < d->P.diameter_min) d_min = d->P.diameter_min;
    if (d_min <= h_min) d_min = d->P.diameter;
    if (h_min <= 0) h_min = d->P.thickness;
    double R2 = 0.5 * h_min, R1 = 0.5 * d_min - R2;
    if (R1 <= 0) R1 = 0.5 * (d->P.diameter - d->P.thickness), R2 = 0.5 * d->P.thickness;
    double m = d->rho_i * dem_shape_volume(R1, R2), I1, I3;
    dem_shape_inertia(R1, R2, &I1, &I3);
    I1 *= d->rho_i;
    double mr = m / (1 + m * (R1 + R2) * (R1 + R2) / I1);
    for (int k = 0; d->P.pack_floes && k < d->P.pack_count; k++) { /* a file's floes too */
        const double *r = d->P.pack_floes + (size_t)k * IJ_PACK_NCOL;
        double r2 = 0.5 * r[IJ_PACK_THICKNESS], r1 = 0.5 * r[IJ_PACK_DIAMETER] - r2, j1, j3;
        double mk = d->rho_i * dem_shape_volume(r1, r2);
        dem_shape_inertia(r1, r2, &j1, &j3);
        double mrk = mk / (1 + mk * (r1 + r2) * (r1 + r2) / (d->rho_i * j1));
        if (mrk < mr) m = mk, mr = mrk;
    }
    double R2_thin = R2;
    for (int k = 0; d->P.pack_floes && k < d->P.pack_count; k++)
        R2_thin = fmin(R2_thin, 0.5 * d->P.pack_floes[(size_t)k * IJ_PACK_NCOL + IJ_PACK_THICKNESS]);
    if (step_reach_bound(d, R2_thin) != 0) return -1;
    double dt_max = d->P.dt_fraction * sqrt(0.5 * mr / law_k_stable(d));
    if (d->dt > dt_max) {
        const int lin = DEM_LAW_IS_LINEAR(d);
        ij_error("dem: time step ice.numerics.dt = %g s is too large for the stiffness k_n = %g N/m%s "
                 "(lightest floe %.0f kg, rim-struck pair mass %.0f kg): use dt <= %.4g s "
                 "(= %.2f sqrt(m_eff/k_n)) or a softer %s",
                 d->dt, law_k_stable(d),
                 lin ? "" : " (Hertz-Mindlin against a rigid body at the overlap ice.numerics.max_overlap x "
                            "thickness)",
                 m, 0.5 * mr, dt_max, d->P.dt_fraction, lin ? "ice.contact.kn" : "ice.contact.youngs_modulus");
        return -1;
    }
    /* the step must be stable on the damped rim-struck pair (dem_stable_step) */
    const double dt_stab = dem_stable_step(law_k_stable(d), d->zeta, 0.5 * m, 0.5 * mr);
    if (!(d->dt < dt_stab)) {
        ij_error("dem: time step ice.numerics.dt = %g s is not below the stable step %.4g s of the damped "
                 "contact (k_n = %g N/m, lightest floe %.0f kg, rim-struck pair mass %.0f kg, damping ratio "
                 "%.3f of that mode from ice.contact.restitution = %g): use dt < %.4g s, a softer "
                 "ice.contact.kn or a higher restitution",
                 d->dt, dt_stab, law_k_stable(d), m, 0.5 * mr, d->zeta * sqrt(m / mr), d->P.restitution, dt_stab);
        return -1;
    }
    return 0;
}

dem *dem_create_config(const dem_config *c)
{
    dem *d = calloc(1, sizeof *d);
    if (!d) return NULL;
    d->sleep_dirty = 1;
    if (setup_common(d, c) != 0) {
        dem_free(d);
        return NULL;
    }
    return d;
}

dem *dem_create(const ij_scene *s, const ij_channel *ch)
{
    if (!s->has_ice) {
        ij_error("%s: the scene has no 'ice' section", s->path);
        return NULL;
    }
    double *tri = NULL;
    int ntri = 0;
    if (ij_channel_triangles(ch, &tri, &ntri) != 0) return NULL;
    dem_config c = {0};
    c.ice = &s->ice;
    c.tri = tri;
    c.ntri = ntri;
    c.ch = ch;
    c.nsec = ch->n;
    c.sec_x = ch->x;
    c.subsections = s->channel.subsections;
    c.mean_surfaces = s->channel.ice_surfaces == 1;
    c.seed = s->seed;
    c.porous_coef = ij_porous_coef(s->flow.rho_w, s->flow.k_p, s->flow.d_s);
    c.porosity_max = s->flow.porosity_max;
    dem *d = dem_create_config(&c);
    free(tri);
    if (d) { /* defaults that need the built channel (a survey's length is known only now) */
        double xend = ch->x[ch->n - 1];
        if (isnan(d->P.outflow_chainage)) d->P.outflow_chainage = xend - 1.0;
        if (isnan(d->P.pack_x_max)) d->P.pack_x_max = xend;
        if (d->P.pack_count > 0 && d->P.pack_prepare != IJ_PACK_FEED && d->P.pack_x_max <= d->P.pack_x_min) {
            ij_error("%s: ice.pack.x_max %g m must exceed ice.pack.x_min %g m", s->path, d->P.pack_x_max,
                     d->P.pack_x_min);
            dem_free(d);
            return NULL;
        }
    }
    /* the capacity the scene worked out (ice.max_floes or the pack and the feed) */
    if (d) d->P.max_floes = s->ice.capacity;
    return d;
}

void dem_free(dem *d)
{
    if (!d) return;
#define FR(p) free(d->p)
#define FRK(p, k) free(d->p)
    DEM_FLOE_ARRAYS(FR, FRK)
#undef FR
#undef FRK
    void *ptrs[] = {d->pi, d->pj, d->ph, d->pout, d->ptouch, d->adj_start, d->adj, d->pgi, d->pgj,
                    d->nbr_start, d->nbr_g, d->nbr_lim2, d->nbr_hint, d->pconst, d->nbuild, d->hmove, d->qhead,
                    d->pa_near, d->pa_far, d->pa_low, d->tri, d->gstart, d->gitem, d->gzmax, d->gzmax_s, d->gplane, d->bpl,
                    d->sstart, d->sitem, d->szmax_s,
                    d->sx, d->sec_drag, d->pore_v, d->pier_zbase, d->win_pier_imp, d->win_pier_mom,
                    d->diag.pier_force, d->diag.pier_moment, d->qcos, d->qsin, d->qrim_x, d->qrim_w,
                    d->P.piers, d->size_r1, d->size_r2, d->blk, d->drag_sec, d->drag_x,
                    d->blk_closed, d->bnd, d->blk_cost};
    for (size_t k = 0; k < sizeof ptrs / sizeof ptrs[0]; k++) free(ptrs[k]);
    ij_flow_sections_free(&d->flow);
    ij_ice_sections_free(&d->ice_out);
    free(d);
}

/* ---- water ------------------------------------------------------------------- */

int dem_set_flow(dem *d, const ij_flow_sections *f)
{
    if (f->n != d->nsec) {
        ij_error("dem: flow has %d sections, the DEM %d", f->n, d->nsec);
        return -1;
    }
    size_t b = (size_t)d->nsec * sizeof(double);
    memcpy(d->flow.stage, f->stage, b);
    memcpy(d->flow.discharge, f->discharge, b);
    memcpy(d->flow.velocity, f->velocity, b);
    memcpy(d->flow.porous_force, f->porous_force, b);
    memcpy(d->flow.shear_force, f->shear_force, b);
    memcpy(d->flow.slope, f->slope, b);
    dem_water_prepare(d);
    dem_sleep_water(d);
    d->water_stale = 1;
    return 0;
}

void dem_set_uniform_water(dem *d, double stage, double velocity, double porous_force, double slope)
{
    for (int i = 0; i < d->nsec; i++) {
        d->flow.stage[i] = stage + (d->nsec > 1 ? slope * (d->sx[i] - d->sx[0]) : 0.0);
        d->flow.velocity[i] = velocity;
        d->flow.porous_force[i] = porous_force;
        d->flow.shear_force[i] = 0;
        d->flow.slope[i] = slope;
        d->flow.discharge[i] = 0;
    }
    dem_water_prepare(d);
    dem_sleep_water(d);
    d->water_stale = 1;
}

/* ---- pack and feed --------------------------------------------------------------- */

static void draw_size_rng(dem *d, double *R1, double *R2)
{
    double dd = d->P.diameter, h = d->P.thickness;
    for (int it = 0; it < 1000; it++) {
        dd = d->P.diameter + (d->P.diameter_sd > 0 ? d->P.diameter_sd * rng_normal(&d->rng) : 0);
        h = d->P.thickness + (d->P.thickness_sd > 0 ? d->P.thickness_sd * rng_normal(&d->rng) : 0);
        if (dd >= d->P.diameter_min && dd <= d->P.diameter_max && h > 0.01 * d->P.thickness && dd > 1.2 * h)
            break;
        dd = d->P.diameter;
        h = d->P.thickness;
    }
    *R2 = 0.5 * h;
    *R1 = 0.5 * dd - *R2;
}

/* Size of the next id: drawn up front for ids < max_floes (reproducible by id). */
static void draw_size(dem *d, double *R1, double *R2)
{
    int id = d->next_id;
    if (id < d->nsize) {
        *R1 = d->size_r1[id];
        *R2 = d->size_r2[id];
    } else {
        draw_size_rng(d, R1, R2);
    }
}

static void draw_sizes(dem *d)
{
    if (d->nsize > 0 || d->P.max_floes <= 0) return;
    d->nsize = d->P.max_floes;
    d->size_r1 = malloc((size_t)d->nsize * sizeof(double));
    d->size_r2 = malloc((size_t)d->nsize * sizeof(double));
    for (int k = 0; k < d->nsize; k++) draw_size_rng(d, &d->size_r1[k], &d->size_r2[k]);
}

void dem_reseed(dem *d, unsigned long long seed)
{
    d->rng = seed ^ 0x1CE1CE1CE1CEULL;
    for (int k = d->next_id; k < d->nsize; k++) draw_size_rng(d, &d->size_r1[k], &d->size_r2[k]);
}

double dem_perturb_velocities(dem *d, double amplitude)
{
    /* in floe order, three draws a floe, from the generator's current state
     * (a restart's new seed): the same seed, the same perturbation */
    double dke = 0;
    for (int i = 0; i < d->n; i++) {
        ij_vec3 v0 = d->v[i], dv;
        dv.x = amplitude * (2 * rng_uniform(&d->rng) - 1);
        dv.y = amplitude * (2 * rng_uniform(&d->rng) - 1);
        dv.z = amplitude * (2 * rng_uniform(&d->rng) - 1);
        d->v[i] = v3(v0.x + dv.x, v0.y + dv.y, v0.z + dv.z);
        dke += 0.5 * d->mass[i] *
               (d->v[i].x * d->v[i].x + d->v[i].y * d->v[i].y + d->v[i].z * d->v[i].z -
                v0.x * v0.x - v0.y * v0.y - v0.z * v0.z);
    }
    d->e_in += dke; /* the energy budget books it as brought in */
    return dke;
}

void dem_id_sizes(const dem *d, int cap, double *diameter, double *thickness)
{
    for (int k = 0; k < cap; k++) {
        double R1 = NAN, R2 = NAN;
        if (k < d->nsize) {
            R1 = d->size_r1[k];
            R2 = d->size_r2[k];
        }
        if (diameter) diameter[k] = 2 * (R1 + R2);
        if (thickness) thickness[k] = 2 * R2;
    }
    for (int i = 0; i < d->n; i++) {
        int k = d->id[i];
        if (k < cap && k >= d->nsize) {
            if (diameter) diameter[k] = 2 * (d->r1[i] + d->r2[i]);
            if (thickness) thickness[k] = 2 * d->r2[i];
        }
    }
}

static void wet_extent(const dem *d, double x, double H, double *yr, double *yl)
{
    if (d->ch) {
        int k;
        double w;
        ij_channel_locate(d->ch, x, &k, &w);
        int kk = w < 0.5 ? k : k + 1;
        ij_wet wt;
        ij_section_wet(d->ch, kk, H, &wt);
        *yr = wt.y_right;
        *yl = wt.y_left;
    } else {
        *yr = d->wall_ymin;
        *yl = d->wall_ymax;
    }
}

/* Clear of the bed: the bottom of a flat floe at (x, y, z) is above the bed at
 * its centre and 6 rim points. */
static int clear_of_bed(const dem *d, double x, double y, double zc, double R, double R2, double gap)
{
    for (int k = -1; k < 6; k++) {
        double px = x, py = y;
        if (k >= 0) {
            px += R * cos(k * M_PI / 3);
            py += R * sin(k * M_PI / 3);
        }
        double zb;
        if (d->ch) zb = ij_channel_bed_z(d->ch, px, py);
        else if (!dem_bed_height(d, px, py, &zb)) continue;
        if (zc - R2 - gap < zb) return 0;
    }
    return 1;
}

static double float_z(const dem *d, double H, double R2)
{
    /* slab estimate of the draft; the floe settles to the exact one */
    return H - (2 * d->rho_i / d->rho_w - 1) * R2;
}

/* The initial pack (ice.pack): a lattice of flat floes filled from x_max
 * upstream, layer by layer, clear of the bed, barrier and piers. prepare:
 * drift starts every floe at the local water velocity (a pack caught in an
 * ice run), rest at zero (an accumulation placed against a barrier, which the
 * water then presses onto it: no pack-wide impact); feed places nothing here
 * (feed() brings the count in). */
/* The pack of ice.pack.file: each floe where and as the file gives it (a
 * missing z: floating, the slab estimate of its draft), its id its row's
 * order; refused, naming the file and line, outside the reach or with its
 * centre under the bed. The angular velocity is given on the world axes. */
static int place_file_pack(dem *d)
{
    const double *F = d->P.pack_floes;
    double x_end = d->ch ? d->ch->x[d->ch->n - 1] : INFINITY, x_start = d->ch ? d->ch->x[0] : -INFINITY;
    for (int k = 0; k < d->P.pack_count; k++) {
        const double *r = F + (size_t)k * IJ_PACK_NCOL;
        int line = d->P.pack_lines[k];
        double R2 = 0.5 * r[IJ_PACK_THICKNESS], R1 = 0.5 * r[IJ_PACK_DIAMETER] - R2;
        double x = r[IJ_PACK_X], y = r[IJ_PACK_Y], z = r[IJ_PACK_Z];
        if (!(x >= x_start && x <= x_end)) {
            ij_error("%s:%d: floe at chainage %g m is outside the reach (%g .. %g m) "
                     "(ice.pack.file)", d->P.pack_file, line, x, x_start, x_end);
            return -1;
        }
        if (isnan(z)) {
            double H, U, fp, S, sh;
            dem_water_at(d, x, &H, &U, &fp, &S, &sh);
            z = float_z(d, H, R2);
        }
        double zb = -INFINITY;
        if (d->ch)
            zb = ij_channel_bed_z(d->ch, x, y);
        else if (!dem_bed_height(d, x, y, &zb))
            zb = -INFINITY;
        if (z <= zb) {
            ij_error("%s:%d: floe centre at z = %g m is under the bed (%g m at x = %g, y = %g m) "
                     "(ice.pack.file)", d->P.pack_file, line, z, zb, x, y);
            return -1;
        }
        ij_quat q = q4_normalize(q4(r[IJ_PACK_QW], r[IJ_PACK_QX], r[IJ_PACK_QY], r[IJ_PACK_QZ]));
        ij_vec3 wb = q4_rotate_inv(q, v3(r[IJ_PACK_WX], r[IJ_PACK_WY], r[IJ_PACK_WZ]));
        int id = d->next_id;
        if (id < d->nsize) { /* the sizes reported by id are the file's */
            d->size_r1[id] = R1;
            d->size_r2[id] = R2;
        }
        if (add_floe_raw(d, R1, R2, v3(x, y, z), v3(r[IJ_PACK_VX], r[IJ_PACK_VY], r[IJ_PACK_VZ]), q,
                         wb) < 0)
            return -1;
    }
    d->pack_pending = 0;
    return 0;
}

static int place_pack(dem *d)
{
    draw_sizes(d);
    if (d->P.pack_floes) return place_file_pack(d);
    if (d->P.pack_prepare == IJ_PACK_FEED) {
        d->pack_pending = 0;
        return 0;
    }
    int want = d->P.pack_count, placed = 0;
    double R1, R2;
    double dmax = d->P.diameter + 3 * d->P.diameter_sd;
    if (dmax > d->P.diameter_max) dmax = d->P.diameter_max;
    double a = dmax + d->P.pack_gap; /* lattice spacing */
    double layer_h = d->P.thickness + 3 * d->P.thickness_sd + d->P.pack_gap;
    for (int layer = 0; layer < 40 && placed < want; layer++) {
        double off = (layer % 2) * 0.5 * a;
        int row = 0;
        for (double x = d->P.pack_x_max - 0.5 * a - (layer % 2) * 0.25 * a; x >= d->P.pack_x_min + 0.5 * a && placed < want;
             x -= a * 0.8660254037844386, row++) {
            double H, U, fp, S, sh;
            dem_water_at(d, x, &H, &U, &fp, &S, &sh);
            double yr, yl;
            wet_extent(d, x, H, &yr, &yl);
            double y0 = yr + d->P.pack_margin + 0.5 * a + ((row % 2) ? 0.5 * a : 0) + off * 0.5;
            for (double y = y0; y <= yl - d->P.pack_margin - 0.5 * a && placed < want; y += a) {
                draw_size(d, &R1, &R2);
                double z = float_z(d, H, d->P.thickness * 0.5) + layer * layer_h;
                if (!clear_of_bed(d, x, y, z, R1 + R2, d->P.thickness * 0.5 + 1.5 * d->P.thickness_sd, d->P.pack_gap))
                    continue;
                if (d->barrier_on && x + R1 + R2 > d->P.barrier_chainage - d->P.pack_gap) continue;
                int ok = 1;
                for (int k = 0; k < d->P.npiers; k++) {
                    double dx = x - d->P.piers[k].chainage, dy = y - d->P.piers[k].y;
                    double r = R1 + R2 + 0.5 * d->P.piers[k].diameter + d->P.pack_gap;
                    if (dx * dx + dy * dy < r * r) ok = 0;
                }
                if (!ok) continue;
                double vx = d->P.pack_prepare == IJ_PACK_REST ? 0.0 : U;
                if (add_floe_raw(d, R1, R2, v3(x, y, z), v3(vx, 0, 0), q4(1, 0, 0, 0), v3(0, 0, 0)) < 0)
                    return -1;
                placed++;
            }
        }
    }
    if (placed < want) {
        ij_error("dem: ice.pack.count = %d floes do not fit between chainage %g and %g m "
                 "(placed %d in 40 layers): widen ice.pack.x_min/x_max or lower the count",
                 want, d->P.pack_x_min, d->P.pack_x_max, placed);
        return -1;
    }
    d->pack_pending = 0;
    return 0;
}

static void feed(dem *d)
{
    draw_sizes(d);
    if (!(d->P.feed_rate > 0) || d->t < d->P.feed_start || d->t >= d->P.feed_end) return;
    if (d->P.max_floes > 0 && d->next_id >= d->P.max_floes) return;
    if (d->P.pack_prepare == IJ_PACK_FEED && d->next_id >= d->P.pack_count) return;
    d->feed_credit += d->P.feed_rate * d->dt;
    if (d->feed_credit < 1.0) return;
    double x = d->P.feed_chainage, H, U, fp, S, sh;
    dem_water_at(d, x, &H, &U, &fp, &S, &sh);
    double R1, R2;
    draw_size(d, &R1, &R2);
    double yr, yl;
    wet_extent(d, x, H, &yr, &yl);
    double lo = yr + d->P.pack_margin + R1 + R2, hi = yl - d->P.pack_margin - R1 - R2;
    if (hi <= lo) return;
    double y = lo + (hi - lo) * rng_uniform(&d->rng);
    double z = float_z(d, H, R2);
    if (!clear_of_bed(d, x, y, z, R1 + R2, R2, 0.0)) return;
    for (int j = 0; j < d->n; j++) { /* one try per step; the credit waits */
        double r = R1 + R2 + d->rout[j] + d->P.pack_gap;
        if (v3_norm2(v3_sub(d->x[j], v3(x, y, z))) < r * r) return;
    }
    double vx = d->P.feed_velocity >= 0 ? d->P.feed_velocity : U;
    if (add_floe_raw(d, R1, R2, v3(x, y, z), v3(vx, 0, 0), q4(1, 0, 0, 0), v3(0, 0, 0)) >= 0)
        d->feed_credit -= 1.0;
}

int dem_prepare(dem *d)
{
    draw_sizes(d);
    if (d->pack_pending) return place_pack(d);
    return 0;
}

int dem_barrier_standing(const dem *d) { return d->barrier_on; }
double dem_barrier_removed_at(const dem *d) { return d->barrier_off_t; }
int dem_barrier_reason(const dem *d) { return d->barrier_reason; }
void dem_set_barrier_reason(dem *d, int reason) { d->barrier_reason = reason; }

void dem_remove_barrier(dem *d, const char *why)
{
    if (!d->barrier_on) return;
    d->barrier_on = 0;
    d->wall_xbar = INFINITY;
    d->barrier_off_t = d->t;
    dem_wake_all(d);
    ij_info("dem: barrier at chainage %g m removed at t = %g s (%s)", d->P.barrier_chainage, d->t, why);
}

/* Changes of the world, only between steps. */
static int world_changes(dem *d)
{
    if (d->pack_pending && place_pack(d) != 0) return -1;
    if (d->barrier_on && d->P.barrier_release != IJ_RELEASE_EQUILIBRIUM && d->P.barrier_remove >= 0 &&
        d->t >= d->P.barrier_remove - 1e-9 * d->dt)
        dem_remove_barrier(d, "structure.barrier.remove_at");
    unsigned char *gone = NULL;
    for (int i = 0; i < d->n; i++)
        if (d->x[i].x > d->P.outflow_chainage && !d->held[i]) {
            if (!gone) gone = calloc((size_t)d->n, 1);
            gone[i] = 1;
        }
    if (gone) {
        remove_floes(d, gone);
        free(gone);
    }
    feed(d);
    return 0;
}

/* ---- the step ---------------------------------------------------------------- */

/* The water at floe i's centre and what the pair loop's exposure test needs
 * of it (rel, c2r2 in dem_geo); after the floe moves or the flow changes. */
static void floe_water(dem *d, int i)
{
    if (d->held[i] & DEM_ASLEEP) return; /* (its water is frozen: dem_sleep.c) */
    dem_water *w = &d->wat[i];
    dem_water_at(d, d->x[i].x, &w->H, &w->U, &w->vp, &w->S, &w->sh);
    dem_geo *g = &d->geo[i];
    g->rel = v3_sub(d->v[i], v3(w->U, 0, 0)); /* the water comes from direction rel */
    double relm2 = v3_norm2(g->rel);
    g->c2r2 = relm2 > 1e-18 ? d->shadow_cos * d->shadow_cos * relm2 : INFINITY; /* |rel| > 1e-9 m/s */
}

void dem_floe_water(dem *d, int i) { floe_water(d, i); }

/* The pair records' forces (f_el, f_damp, f_t) and torques (t_el, t_damp,
 * t_t; tb_el, tb_damp, tb_t) are each 9 consecutive doubles: the gather
 * sums them as two 4-lane vectors and a scalar with AVX (the same additions,
 * in the same order, as per vec3). */
_Static_assert(offsetof(dem_pair_rec, f_damp) == offsetof(dem_pair_rec, f_el) + 3 * sizeof(double) &&
                   offsetof(dem_pair_rec, f_t) == offsetof(dem_pair_rec, f_el) + 6 * sizeof(double) &&
                   offsetof(dem_pair_rec, t_damp) == offsetof(dem_pair_rec, t_el) + 3 * sizeof(double) &&
                   offsetof(dem_pair_rec, t_t) == offsetof(dem_pair_rec, t_el) + 6 * sizeof(double) &&
                   offsetof(dem_pair_rec, tb_damp) == offsetof(dem_pair_rec, tb_el) + 3 * sizeof(double) &&
                   offsetof(dem_pair_rec, tb_t) == offsetof(dem_pair_rec, tb_el) + 6 * sizeof(double),
               "dem_pair_rec: force and torque triples must be consecutive");

#ifdef __AVX__
typedef double gather_v4 __attribute__((vector_size(32)));
typedef double gather_v2 __attribute__((vector_size(16)));
static inline gather_v4 load4(const double *p)
{
    gather_v4 v;
    memcpy(&v, p, sizeof v);
    return v;
}
static inline gather_v2 load2(const double *p)
{
    gather_v2 v;
    memcpy(&v, p, sizeof v);
    return v;
}
#endif

/* The forces on floe i into a: its pair records (in the order of its
 * CSR list), bed, walls, piers, water. Returns the number of touching
 * pairs with i as first floe (each touching pair is counted by one floe).
 * Inlined into the pass (a call would cost 34 instructions a floe-step in
 * stack realignment and spills). The records' halves of the stored energies
 * are summed whole and halved once (the same bits: halving is exact). */
_Static_assert(sizeof(dem_pair_rec) % sizeof(double) == 0 && offsetof(dem_pair_rec, e_t) ==
                   offsetof(dem_pair_rec, e_el) + sizeof(double),
               "dem_pair_rec: doubles, e_el and e_t consecutive");
_Static_assert(sizeof(dem_water) == 5 * sizeof(double) && offsetof(dem_water, U) == sizeof(double) &&
                   offsetof(dem_water, vp) == 2 * sizeof(double) && offsetof(dem_water, S) == 3 * sizeof(double) &&
                   offsetof(dem_water, sh) == 4 * sizeof(double),
               "dem_water: H, U, vp, S, sh as 5 consecutive doubles, as water0");
/* the gather's 32-bit record offsets in bytes, p sizeof(dem_pair_rec) (unsigned) */
#define DEM_GATHER_NPMAX ((int)(0xffffffffu / sizeof(dem_pair_rec)))
static inline __attribute__((always_inline)) int gather_floe(dem *d, int i, dem_floe_acc *a)
{
    int touch = 0;
    /* (the exposure flag d->exposed[i] is set in the pair loop of dem_step) */
    const int k0 = d->adj_start[i], k1 = d->adj_start[i + 1];
#ifdef __AVX__
    const gather_v4 z4 = {0, 0, 0, 0};
    gather_v4 f0 = z4, f1 = z4, t0 = z4, t1 = z4; /* (fe, fd.x), (fd.yz, ft.xy); (te, td.x), (td.yz, tt.xy) */
    double f8 = 0, t8 = 0, ovl = 0;                /* ft.z, tt.z */
    gather_v2 e2 = {0, 0};                         /* e_el, e_t */
    /* (dem_pair_rec: i second floe reads doubles TB .. O, 0 .. 20, the
     * record's cache lines 0-2; first floe F .. T + 8, 9 .. 29, lines 1-3) */
    enum { F = DEM_PR_AT(f_el), T = DEM_PR_AT(t_el), TB = DEM_PR_AT(tb_el), E = DEM_PR_AT(e_el) };
    enum { O = DEM_PR_AT(overlap) };
    /* one touching record: entry with record r (i second floe: minus the
     * force, the torque on b; first floe: the force, the torque on a) */
#define GATHER_REC(r, SGN, TOFF)                                                                   \
    do {                                                                                           \
        const double *o_ = (r);                                                                    \
        f0 SGN## = load4(o_ + F);                                                                  \
        f1 SGN## = load4(o_ + F + 4);                                                              \
        f8 SGN## = o_[F + 8];                                                                      \
        t0 += load4(o_ + (TOFF));                                                                  \
        t1 += load4(o_ + (TOFF) + 4);                                                              \
        t8 += o_[(TOFF) + 8];                                                                      \
        e2 += load2(o_ + E);                                                                       \
        ovl = ovl > o_[O] ? ovl : o_[O]; /* (one instruction; a NaN overlap: NaN until the next) */ \
    } while (0)
#ifdef DEM_LIST_AVX2
    if (__builtin_expect(d->np <= DEM_GATHER_NPMAX, 1)) {
        /* 16 list entries at a time (most floes' whole list), as two
         * vectors of 8: their touch flags (a gather of the compact flags,
         * 4 bytes from ptouch + p; ptouch has 4 spare bytes past the end;
         * bit 0 to the sign) and, of the touching ones, the first floe (a
         * gather of pi). i's list holds its pairs as second floe (first
         * floe k < i, so smaller p) before those as first floe, each in
         * ascending p: in list order the touching entries are the others'
         * (mask mt & ~mm), then i's own (mm), each in bit order. The same
         * sums in the same order as one by one, without a branch on the
         * side. */
        const __m256i lane = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7), vi = _mm256_set1_epi32(i);
        _Static_assert(sizeof(dem_pair_rec) == 1u << 8, "the record offsets: p << 8");
        const char *P = (const char *)(const void *)d->pout;
        const int *tf = (const int *)(const void *)d->ptouch;
        const int *ad = &d->adj[k0];
        for (int nleft = k1 - k0; nleft > 0; nleft -= 16, ad += 16) { /* (entries k1 - nleft ..) */
            const __m256i left = _mm256_set1_epi32(nleft);
            const __m256i live0 = _mm256_cmpgt_epi32(left, lane);
            const __m256i live1 = _mm256_cmpgt_epi32(left, _mm256_add_epi32(lane, _mm256_set1_epi32(8)));
            const __m256i vp0 = _mm256_maskload_epi32(ad, live0);
            const __m256i vp1 = _mm256_maskload_epi32(ad + 8, live1);
            _Static_assert(DEM_PAIR_TOUCH == 1, "the touch flag is bit 0");
            const __m256i tm0 = _mm256_slli_epi32(_mm256_mask_i32gather_epi32(_mm256_setzero_si256(), tf, vp0, live0, 1), 31);
            const __m256i tm1 = _mm256_slli_epi32(_mm256_mask_i32gather_epi32(_mm256_setzero_si256(), tf, vp1, live1, 1), 31);
            const unsigned mt = (unsigned)_mm256_movemask_ps(_mm256_castsi256_ps(tm0)) |
                                (unsigned)_mm256_movemask_ps(_mm256_castsi256_ps(tm1)) << 8;
            /* (the first floes of all the live entries: this gather does not
             * wait for the touch flags' one; mm keeps the touching ones) */
            const __m256i own0 = _mm256_mask_i32gather_epi32(_mm256_setzero_si256(), d->pi, vp0, live0, 4);
            const __m256i own1 = _mm256_mask_i32gather_epi32(_mm256_setzero_si256(), d->pi, vp1, live1, 4);
            if (!mt) continue;
            const unsigned mm = mt & ((unsigned)_mm256_movemask_ps(_mm256_castsi256_ps(_mm256_cmpeq_epi32(own0, vi))) |
                                      (unsigned)_mm256_movemask_ps(_mm256_castsi256_ps(_mm256_cmpeq_epi32(own1, vi)))
                                          << 8);
            unsigned off[16]; /* byte offsets of the records, p sizeof(dem_pair_rec) */
            _mm256_storeu_si256((__m256i *)(void *)off, _mm256_slli_epi32(vp0, 8));
            _mm256_storeu_si256((__m256i *)(void *)(off + 8), _mm256_slli_epi32(vp1, 8));
            touch += __builtin_popcount(mm);
            for (unsigned m = mt & ~mm; m; m &= m - 1)
                GATHER_REC((const double *)(const void *)(P + off[__builtin_ctz(m)]), -, TB);
            for (unsigned m = mm; m; m &= m - 1)
                GATHER_REC((const double *)(const void *)(P + off[__builtin_ctz(m)]), +, T);
        }
    } else
#endif
        for (int k = k0; k < k1; k++) {
            const int p = d->adj[k];
            const int fl = d->ptouch[p]; /* compact flags: untouched records stay out of cache */
            if (!(fl & DEM_PAIR_TOUCH)) continue;
            if (d->pi[p] == i) {
                touch++;
                GATHER_REC(&d->pout[p].f_el.x - F, +, T);
            } else
                GATHER_REC(&d->pout[p].f_el.x - F, -, TB);
        }
#undef GATHER_REC
    /* fe .. ft and te .. tt are 9 consecutive doubles each, as in the record */
    memcpy(&a->fe.x, &f0, sizeof f0);
    memcpy(&a->fe.x + 4, &f1, sizeof f1);
    a->ft.z = f8;
    memcpy(&a->te.x, &t0, sizeof t0);
    memcpy(&a->te.x + 4, &t1, sizeof t1);
    a->tt.z = t8;
    /* fe + fd + ft in lanes 0-2: fd = (f0[3], f1[0], f1[1]), ft = (f1[2], f1[3], f8) */
    const __m256d fm = _mm256_permute2f128_pd((__m256d)f0, (__m256d)f1, 0x21); /* f0[2] f0[3] f1[0] f1[1] */
    const __m256d fdv = _mm256_shuffle_pd(fm, _mm256_permute2f128_pd(fm, fm, 0x81), 0x5); /* f0[3] f1[0] f1[1] 0 */
    const __m256d ftv = _mm256_permute2f128_pd((__m256d)f1, _mm256_set_pd(0, 0, 0, f8), 0x21); /* f1[2] f1[3] f8 0 */
    const __m256d fc = _mm256_add_pd(_mm256_add_pd((__m256d)f0, fdv), ftv);
    a->eel = 0.5 * e2[0];
    a->eelt = 0.5 * e2[1];
#else /* two-lane SSE2 only: per vec3 (the same sums; the 4-lane form costs more there) */
    const ij_vec3 z = v3(0, 0, 0);
    ij_vec3 fe = z, fd = z, ft = z, te = z, td = z, tt = z;
    double eel = 0, eelt = 0, ovl = 0;
    for (int k = k0; k < k1; k++) {
        int p = d->adj[k];
        const int fl = d->ptouch[p]; /* compact flags: untouched records stay out of cache */
        if (!(fl & DEM_PAIR_TOUCH)) continue;
        const int mine = d->pi[p] == i;
        const dem_pair_rec *o = &d->pout[p];
        if (mine) {
            touch++;
            fe = v3_add(fe, o->f_el);
            fd = v3_add(fd, o->f_damp);
            ft = v3_add(ft, o->f_t);
            te = v3_add(te, o->t_el);
            td = v3_add(td, o->t_damp);
            tt = v3_add(tt, o->t_t);
        } else {
            fe = v3_sub(fe, o->f_el);
            fd = v3_sub(fd, o->f_damp);
            ft = v3_sub(ft, o->f_t);
            te = v3_add(te, o->tb_el);
            td = v3_add(td, o->tb_damp);
            tt = v3_add(tt, o->tb_t);
        }
        eel += o->e_el;
        eelt += o->e_t;
        if (o->overlap > ovl) ovl = o->overlap;
    }
    a->fe = fe;
    a->fd = fd;
    a->ft = ft;
    a->te = te;
    a->td = td;
    a->tt = tt;
    a->eel = 0.5 * eel;
    a->eelt = 0.5 * eelt;
#endif
    a->ovl = ovl;
    ij_vec3 *fk = a->fk = &d->fk[(size_t)i * DEM_F_NKIND];
    _Static_assert(DEM_F_CONTACTS == DEM_F_NKIND - 1 && DEM_F_CONTACTS * 3 % 4 == 0,
                   "the contacts are the last kind, after a whole number of 4 doubles");
#ifdef __AVX__
    for (int k = 0; k < DEM_F_CONTACTS * 3; k += 4) memcpy(&fk->x + k, &z4, sizeof z4);
#else
    for (int k = 0; k < DEM_F_CONTACTS; k++) fk[k] = z;
#endif
#ifdef __AVX__
    _mm_storeu_pd(&fk[DEM_F_CONTACTS].x, _mm256_castpd256_pd128(fc));
    _mm_store_sd(&fk[DEM_F_CONTACTS].z, _mm256_extractf128_pd(fc, 1));
#else
    fk[DEM_F_CONTACTS] = v3_add(v3_add(fe, fd), ft);
#endif
    dem_floe_walls(d, i, a);
    /* (dem_floe_walls does not change the water at the centre; uniform
     * water: every floe's d->wat holds water0, read from there: one cache
     * line for all instead of one a floe) */
    const double *w = d->water_uniform ? d->water0 : &d->wat[i].H;
    dem_fluid(d, i, w[0], w[1], w[2], w[3], a);
    return touch;
}

/* Floe i's rotation from its forces a, and the works (vm: its mid-step
 * velocity, from the translation done already); the works go to the block
 * sums b. */
static void rotate_floe(dem *d, int i, const dem_floe_acc *a, dem_block *b, ij_vec3 vm)
{
    const double dt = d->dt;
    const ij_vec3 tf = d->tf[i];
    const ij_vec3 tq = v3_add(v3_add(a->te, a->td), v3_add(a->tt, tf));
    /* Euler's equations in the body frame, implicit midpoint (it keeps the
     * kinetic energy and |L| of a torque-free body exactly):
     *   w1 = w0 + dt I^-1 (tau_b - wm x I wm),  wm = (w0 + w1)/2.
     * The floe is axisymmetric (I = diag(I1, I1, I3)): the z row has no
     * gyroscopic term, so w1z comes first, and with wmz known the x, y rows
     * are linear in wm; solved exactly (docs/model.md part 3, "Rotation"):
     *   h = dt (I3 - I1) wmz / (2 I1),  p = w0_xy + dt tau_xy / (2 I1),
     *   wm_xy = p + e,  e = h / (1 + h^2) (-(py + h px), px - h py),
     * and w1 = 2 wm - w0 = w0 + dt tau / I + 2 e written as w0 plus its
     * (small) change, so that the rounding is that of the change */
    ij_quat q = d->q[i];
    /* world -> body with the cached axes (the rotation matrix of q) */
    const ij_vec3 ax = d->ex[i], ay = d->ey[i], az = d->ez[i];
    const ij_vec3 tb = v3(v3_dot(ax, tq), v3_dot(ay, tq), v3_dot(az, tq));
    const double I1 = d->i1[i], I3 = d->i3[i];
    const ij_vec3 w0 = d->wb[i];
    const double dtI1 = dt / I1, hdtI1 = 0.5 * dtI1;
    const double w1z = w0.z + dt / I3 * tb.z, wmz = 0.5 * (w0.z + w1z);
    const double h = hdtI1 * (I3 - I1) * wmz, hc = h / (1.0 + h * h);
    const double px = w0.x + hdtI1 * tb.x, py = w0.y + hdtI1 * tb.y;
    const double e_x = -hc * (py + h * px), e_y = hc * (px - h * py);
    const ij_vec3 w1 = v3(w0.x + (dtI1 * tb.x + 2 * e_x), w0.y + (dtI1 * tb.y + 2 * e_y), w1z);
    const ij_vec3 wmb = v3(px + e_x, py + e_y, wmz);
    ij_vec3 wmw = v3_axpy(v3_axpy(v3_scale(ax, wmb.x), wmb.y, ay), wmb.z, az);
    /* work of each force family with the mid-step velocities (docs: energy) */
    b->w_damp += dt * (v3_dot(a->fd, vm) + v3_dot(a->td, wmw));
    b->w_tan += dt * (v3_dot(a->ft, vm) + v3_dot(a->tt, wmw));
    b->w_fluid += dt * (v3_dot(a->ff, vm) + v3_dot(tf, wmw));
    d->wb[i] = w1;
    /* q stays unit to round-off: the cheap renormalisation (ij_vec.h) */
    d->q[i] = q4_renormalize(q4_mul(q, q4_exp_half(v3_scale(w1, dt))));
    refresh_axes(d, i);
}

/* Floe i's step from its forces a: central differences for the centre
 * (v at half steps), then rotate_floe; its works go to the block sums b. */
static void integrate_floe(dem *d, int i, const dem_floe_acc *a, dem_block *b)
{
    const double dt = d->dt;
    /* (the sums of the forces of each kind, the stored energies and the
     * largest overlap: in pass_block) */
    if (d->held[i]) {
        d->v[i] = d->wb[i] = d->ww[i] = v3(0, 0, 0);
        return;
    }
    const ij_vec3 f = v3_add(v3_add(v3_add(a->fe, a->fd), v3_add(a->ft, a->ff)), a->fk[DEM_F_GRAVITY]);
    const ij_vec3 v0 = d->v[i];
    const ij_vec3 v1 = v3_axpy(v0, dt * d->inv_m[i], f);
    const ij_vec3 vm = v3_scale(v3_add(v0, v1), 0.5);
    d->v[i] = v1;
    d->x[i] = v3_axpy(d->x[i], dt, v1);
    rotate_floe(d, i, a, b, vm);
}


/* What the pass's per-floe checks need, once a block */
typedef struct {
    double lim, skin2;  /* m: largest overlap allowed; (skin/2)^2, m^2 */
    double reach;       /* m, the farthest a floe's point may move in a step (step_reach_bound) */
    int xcheck;         /* integrate4 tests the list age itself (else moved_block does) */
    double sx0, sdx;    /* m: first section, section spacing (nsec > 1) */
    int nsec, piers;
} pass_ctx;

/* After floe i's step (a: its forces), its checks, list age and piers, and
 * the sections' drag noted (summed in floe order by dem_step) */
static void floe_post(dem *d, int i, const dem_floe_acc *a, dem_block *b, const pass_ctx *c)
{
    const ij_vec3 x = d->x[i];
    /* moved since the list build; a non-finite x gives r2 NaN or inf, so
     * the finiteness test is only needed when r2 <= skin2 fails */
    const double r2 = v3_norm2(v3_sub(x, d->xbuild[i]));
    b->rebuild |= r2 > c->skin2;
    if (b->fail < 0 &&
        (a->ovl > c->lim || (!(r2 <= c->skin2) && !(isfinite(x.x) && isfinite(x.y) && isfinite(x.z))))) {
        b->fail = i;
        b->fail_ovl = a->ovl;
        b->fail_disp = 0;
    }
    /* the step's reach of the floe's farthest point (its centre moved dt v) */
    const double reach = d->dt * (v3_norm(d->v[i]) + v3_norm(d->wb[i]) * d->rout[i]);
    if (b->fail < 0 && reach > c->reach) {
        b->fail = i;
        b->fail_ovl = a->ovl;
        b->fail_disp = reach;
    }
    if (c->piers)
        for (int s = 0; s < DEM_NPSLOT; s++) b->pier |= d->pslot_k[(size_t)i * DEM_NPSLOT + s] >= 0;
    /* the sections' drag: the floes with one, in order (the others add zero) */
    const double fx = a->fk[DEM_F_DRAG].x;
    if (fx != 0) {
        int sec = c->nsec > 1 ? (int)floor((x.x - c->sx0) / c->sdx + 0.5) : 0;
        if (sec < 0) sec = 0;
        if (sec >= c->nsec) sec = c->nsec - 1;
        const int m = b->ndrag++;
        d->drag_sec[(size_t)(i - i % DEM_BLOCK) + m] = sec;
        d->drag_x[(size_t)(i - i % DEM_BLOCK) + m] = fx;
    }
}

#ifdef __AVX__
/* Four consecutive floes' integrate_floe at once, one floe a lane (GCC
 * vector extensions): per lane exactly the operations of integrate_floe, in
 * the same order (-ffp-contract=off: no fusing), so the same bits; then
 * floe_water and floe_post, also four at a time. A quad with a held floe
 * goes floe by floe (integrate_floe); the translation has no branch, so it
 * is exact in every lane, and the lanes of a turn of 0.1 rad or more in a
 * step (not the series branch of q4_exp_half) or of a product farther than
 * 1e-8 from unit length (q4_renormalize's exact branch) have their rotation
 * redone by rotate_floe. The works go to the lanes' sums W (added to the
 * block's at its end: docs/model.md part 3 section 5). */
#include <immintrin.h>
typedef double v4d __attribute__((vector_size(32)));
typedef struct {
    v4d x, y, z;
} v4d3;
static inline v4d bc4(double s) { return (v4d){s, s, s, s}; }
static inline v4d ld4(const double *p)
{
    v4d v;
    memcpy(&v, p, sizeof v);
    return v;
}
/* 4 consecutive vec3 (12 doubles) to x, y, z lanes and back: 3 loads,
 * 3 128-bit permutes, 3 shuffles */
static inline v4d3 ld43(const ij_vec3 *p)
{
    const double *q = &p[0].x;
    const __m256d r0 = _mm256_loadu_pd(q), r1 = _mm256_loadu_pd(q + 4), r2 = _mm256_loadu_pd(q + 8);
    const __m256d u0 = _mm256_permute2f128_pd(r0, r1, 0x30); /* x0 y0 x2 y2 */
    const __m256d u1 = _mm256_permute2f128_pd(r0, r2, 0x21); /* z0 x1 z2 x3 */
    const __m256d u2 = _mm256_permute2f128_pd(r1, r2, 0x30); /* y1 z1 y3 z3 */
    return (v4d3){(v4d)_mm256_shuffle_pd(u0, u1, 0xA), (v4d)_mm256_shuffle_pd(u0, u2, 0x5),
                  (v4d)_mm256_shuffle_pd(u1, u2, 0xA)};
}
static inline void st43(ij_vec3 *p, v4d3 a)
{
    double *q = &p[0].x;
    const __m256d X = (__m256d)a.x, Y = (__m256d)a.y, Z = (__m256d)a.z;
    const __m256d u0 = _mm256_shuffle_pd(X, Y, 0x0); /* x0 y0 x2 y2 */
    const __m256d u1 = _mm256_shuffle_pd(Z, X, 0xA); /* z0 x1 z2 x3 */
    const __m256d u2 = _mm256_shuffle_pd(Y, Z, 0xF); /* y1 z1 y3 z3 */
    _mm256_storeu_pd(q, _mm256_permute2f128_pd(u0, u1, 0x20));
    _mm256_storeu_pd(q + 4, _mm256_permute2f128_pd(u2, u0, 0x30));
    _mm256_storeu_pd(q + 8, _mm256_permute2f128_pd(u1, u2, 0x31));
}
/* 4 x 4 transpose (rows r[l] to lanes o[k]) */
static inline void tr44(const __m256d r[4], v4d o[4])
{
    const __m256d t0 = _mm256_unpacklo_pd(r[0], r[1]), t1 = _mm256_unpackhi_pd(r[0], r[1]);
    const __m256d t2 = _mm256_unpacklo_pd(r[2], r[3]), t3 = _mm256_unpackhi_pd(r[2], r[3]);
    o[0] = (v4d)_mm256_permute2f128_pd(t0, t2, 0x20);
    o[1] = (v4d)_mm256_permute2f128_pd(t1, t3, 0x20);
    o[2] = (v4d)_mm256_permute2f128_pd(t0, t2, 0x31);
    o[3] = (v4d)_mm256_permute2f128_pd(t1, t3, 0x31);
}
/* lanes a, b, c, e (4 doubles each) to the 4 consecutive doubles at p + l stride */
static inline void st44(double *p, size_t stride, v4d a, v4d b, v4d c, v4d e)
{
    const __m256d r[4] = {(__m256d)a, (__m256d)b, (__m256d)c, (__m256d)e};
    v4d o[4];
    tr44(r, o);
    for (int l = 0; l < 4; l++) _mm256_storeu_pd(p + l * stride, (__m256d)o[l]);
}
_Static_assert(offsetof(dem_floe_acc, fd) == offsetof(dem_floe_acc, fe) + 3 * sizeof(double) &&
                   offsetof(dem_floe_acc, ft) == offsetof(dem_floe_acc, fe) + 6 * sizeof(double) &&
                   offsetof(dem_floe_acc, te) == offsetof(dem_floe_acc, fe) + 9 * sizeof(double) &&
                   offsetof(dem_floe_acc, td) == offsetof(dem_floe_acc, fe) + 12 * sizeof(double) &&
                   offsetof(dem_floe_acc, tt) == offsetof(dem_floe_acc, fe) + 15 * sizeof(double) &&
                   offsetof(dem_floe_acc, ff) == offsetof(dem_floe_acc, fe) + 18 * sizeof(double) &&
                   sizeof(ij_quat) == 4 * sizeof(double) && sizeof(dem_water) == 5 * sizeof(double) &&
                   offsetof(dem_geo, n) == offsetof(dem_geo, x) + 3 * sizeof(double) &&
                   offsetof(dem_geo, c2r2) == offsetof(dem_geo, rel) + 3 * sizeof(double) &&
                   sizeof(dem_floe_acc) % sizeof(double) == 0,
               "dem_floe_acc: fe .. ff as 21 consecutive doubles; dem_geo: x n and rel c2r2 consecutive");
static inline v4d3 add43(v4d3 a, v4d3 b) { return (v4d3){a.x + b.x, a.y + b.y, a.z + b.z}; }
static inline v4d3 scale43(v4d3 a, v4d s) { return (v4d3){a.x * s, a.y * s, a.z * s}; }
static inline v4d3 axpy43(v4d3 a, v4d s, v4d3 b) { return (v4d3){a.x + s * b.x, a.y + s * b.y, a.z + s * b.z}; }
static inline v4d dot43(v4d3 a, v4d3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
static inline ij_vec3 lane3(v4d3 a, int l) { return v3(a.x[l], a.y[l], a.z[l]); }
/* the doubles at p, p + s, p + 2 s, p + 3 s (s in doubles) */
static inline v4d gat4(const double *p, int s)
{
    return (v4d)_mm256_i32gather_pd(p, _mm_setr_epi32(0, s, 2 * s, 3 * s), 8);
}

static inline __attribute__((always_inline)) void integrate4(dem *d, int i, const dem_floe_acc *a, dem_block *b,
                                                           const pass_ctx *c, v4d W[3])
{
    uint32_t held4;
    memcpy(&held4, &d->held[i], sizeof held4);
    if (__builtin_expect(held4 != 0, 0)) {
        for (int l = 0; l < 4; l++) {
            integrate_floe(d, i + l, &a[l], b);
            floe_water(d, i + l);
            floe_post(d, i + l, &a[l], b, c);
        }
        return;
    }
    const double dts = d->dt;
    const v4d dt = bc4(dts), half = bc4(0.5);
    enum { SA = (int)(sizeof(dem_floe_acc) / sizeof(double)), SK = 3 * DEM_F_NKIND, SG = DEM_GEO_STRIDE };
    const double *fk = &d->fk[(size_t)i * DEM_F_NKIND].x; /* (a[l].fk is the floe's entry of d->fk) */
    double *G = &d->geo[i].x.x;
    /* 1. translation (exact in every lane): fe .. ft.y of the 4
     * accumulators by two 4 x 4 transposes, ft.z and ff by gathers */
    v4d pd, pt, pf; /* fd.vm, ft.vm, ff.vm */
    v4d3 vm;
    {
        v4d E[8];
        for (int k = 0; k < 2; k++) {
            const __m256d r[4] = {_mm256_loadu_pd(&a[0].fe.x + 4 * k), _mm256_loadu_pd(&a[1].fe.x + 4 * k),
                                  _mm256_loadu_pd(&a[2].fe.x + 4 * k), _mm256_loadu_pd(&a[3].fe.x + 4 * k)};
            tr44(r, &E[4 * k]);
        }
        const v4d3 fe = {E[0], E[1], E[2]}, fd = {E[3], E[4], E[5]}, ft = {E[6], E[7], gat4(&a[0].ft.z, SA)};
        const v4d3 ff = {gat4(&a[0].ff.x, SA), gat4(&a[0].ff.y, SA), gat4(&a[0].ff.z, SA)};
        const v4d3 fg = {gat4(fk + 3 * DEM_F_GRAVITY, SK), gat4(fk + 3 * DEM_F_GRAVITY + 1, SK),
                         gat4(fk + 3 * DEM_F_GRAVITY + 2, SK)};
        const v4d3 f = add43(add43(add43(fe, fd), add43(ft, ff)), fg);
        const v4d3 v0 = ld43(&d->v[i]);
        const v4d3 v1 = axpy43(v0, dt * ld4(&d->inv_m[i]), f);
        vm = scale43(add43(v0, v1), half);
        pd = dot43(fd, vm);
        pt = dot43(ft, vm);
        pf = dot43(ff, vm);
        const v4d3 x1 = axpy43(ld43(&d->x[i]), dt, v1);
        st43(&d->v[i], v1);
        st43(&d->x[i], x1);
        /* the pair loop's record: x (its 4th double, n.x, is written below) */
        st44(G, SG, x1.x, x1.y, x1.z, x1.x);
        /* list age (moved_block tests it, from its copy of x_build, when it
         * runs: c->xcheck) and checks (x - x is 0 for finite x, NaN else) */
        if (__builtin_expect(c->xcheck, 0)) {
            const v4d3 xb = ld43(&d->xbuild[i]);
            const v4d dx = x1.x - xb.x, dy = x1.y - xb.y, dz = x1.z - xb.z;
            const v4d r2 = dx * dx + dy * dy + dz * dz;
            b->rebuild |= _mm256_movemask_pd(_mm256_cmp_pd((__m256d)r2, _mm256_set1_pd(c->skin2), _CMP_GT_OQ)) != 0;
        }
        const v4d fin = (x1.x - x1.x) + (x1.y - x1.y) + (x1.z - x1.z);
        const v4d ov = gat4(&a[0].ovl, SA);
        const int bad = _mm256_movemask_pd(
            _mm256_or_pd(_mm256_cmp_pd((__m256d)ov, _mm256_set1_pd(c->lim), _CMP_GT_OQ),
                         _mm256_cmp_pd((__m256d)fin, (__m256d)fin, _CMP_UNORD_Q)));
        if (__builtin_expect(bad != 0, 0) && b->fail < 0) {
            const int l = __builtin_ctz((unsigned)bad);
            b->fail = i + l;
            b->fail_ovl = ov[l];
            b->fail_disp = 0;
        }
        /* the sections' drag: the floes with one, in order */
        const v4d fx = gat4(fk + 3 * DEM_F_DRAG, SK);
        const unsigned mdr =
            (unsigned)_mm256_movemask_pd(_mm256_cmp_pd((__m256d)fx, _mm256_setzero_pd(), _CMP_NEQ_UQ));
        if (mdr) {
            const int s0 = c->nsec > 0 ? 0 : c->nsec - 1; /* (as floe_post's clamp) */
            int sec[4] = {s0, s0, s0, s0};
            if (c->nsec > 1) {
                const __m256d s = _mm256_floor_pd((__m256d)((x1.x - bc4(c->sx0)) / bc4(c->sdx) + half));
                const __m128i si = _mm256_cvttpd_epi32(s); /* as (int): out of range INT_MIN, then 0 */
                _mm_storeu_si128((__m128i *)(void *)sec,
                                 _mm_min_epi32(_mm_max_epi32(si, _mm_setzero_si128()), _mm_set1_epi32(c->nsec - 1)));
            }
            int *dsec = &d->drag_sec[(size_t)(i - i % DEM_BLOCK)];
            double *dxs = &d->drag_x[(size_t)(i - i % DEM_BLOCK)];
            if (__builtin_expect(mdr == 15, 1)) { /* (the usual case: the four in order, one store each) */
                const int m0 = b->ndrag;
                _mm_storeu_si128((__m128i *)(void *)&dsec[m0], _mm_loadu_si128((const __m128i *)(const void *)sec));
                _mm256_storeu_pd(&dxs[m0], (__m256d)fx);
                b->ndrag = m0 + 4;
            } else
                for (unsigned m = mdr; m; m &= m - 1) {
                    const int l = __builtin_ctz(m);
                    dsec[b->ndrag] = sec[l];
                    dxs[b->ndrag++] = fx[l];
                }
        }
        if (c->piers)
            for (int s = 0; s < 4 * DEM_NPSLOT; s++) b->pier |= d->pslot_k[(size_t)i * DEM_NPSLOT + s] >= 0;
    }
    /* 2. rotation: te .. tt by two transposes (te.x from a gather) */
    {
        const v4d one = bc4(1.0), two = bc4(2.0);
        v4d E[8]; /* doubles 12 .. 19: td, tt, (ff.x, ff.y) */
        {
            const __m256d r[4] = {_mm256_loadu_pd(&a[0].fe.x + 12), _mm256_loadu_pd(&a[1].fe.x + 12),
                                  _mm256_loadu_pd(&a[2].fe.x + 12), _mm256_loadu_pd(&a[3].fe.x + 12)};
            tr44(r, &E[0]);
        }
        const v4d3 td = {E[0], E[1], E[2]}, tt = {E[3], gat4(&a[0].tt.y, SA), gat4(&a[0].tt.z, SA)};
        const v4d3 te = {gat4(&a[0].te.x, SA), gat4(&a[0].te.y, SA), gat4(&a[0].te.z, SA)};
        const v4d3 tf = ld43(&d->tf[i]);
        const v4d3 tq = add43(add43(te, td), add43(tt, tf));
        const v4d3 ax = ld43(&d->ex[i]), ay = ld43(&d->ey[i]), az = ld43(&d->ez[i]);
        const v4d3 tb = {dot43(ax, tq), dot43(ay, tq), dot43(az, tq)};
        const v4d I1 = ld4(&d->i1[i]), I3 = ld4(&d->i3[i]);
        const v4d3 w0 = ld43(&d->wb[i]);
        const v4d dtI1 = dt / I1, hdtI1 = half * dtI1;
        const v4d w1z = w0.z + dt / I3 * tb.z, wmz = half * (w0.z + w1z);
        const v4d h = hdtI1 * (I3 - I1) * wmz, hc = h / (one + h * h);
        const v4d px = w0.x + hdtI1 * tb.x, py = w0.y + hdtI1 * tb.y;
        const v4d e_x = -hc * (py + h * px), e_y = hc * (px - h * py);
        const v4d3 w1 = {w0.x + (dtI1 * tb.x + two * e_x), w0.y + (dtI1 * tb.y + two * e_y), w1z};
        const v4d3 wmb = {px + e_x, py + e_y, wmz};
        const v4d3 wmw = axpy43(axpy43(scale43(ax, wmb.x), wmb.y, ay), wmb.z, az);
        const v4d wd = dt * (pd + dot43(td, wmw));
        const v4d wt = dt * (pt + dot43(tt, wmw));
        const v4d wf = dt * (pf + dot43(tf, wmw));
        /* q4_exp_half(w1 dt), its series branch */
        const v4d3 hv = scale43(w1, dt);
        const v4d a2 = dot43(hv, hv), x2 = bc4(0.25) * a2;
        { /* the step's reach of each floe's farthest point (floe_post's) */
            const v4d3 v1 = ld43(&d->v[i]);
            const v4d reach = (v4d)_mm256_sqrt_pd((__m256d)dot43(v1, v1)) * dt +
                              (v4d)_mm256_sqrt_pd((__m256d)a2) * ld4(&d->rout[i]);
            const int far = _mm256_movemask_pd(_mm256_cmp_pd((__m256d)reach, _mm256_set1_pd(c->reach), _CMP_GT_OQ));
            if (__builtin_expect(far != 0, 0) && b->fail < 0) {
                const int l = __builtin_ctz((unsigned)far);
                b->fail = i + l;
                b->fail_ovl = 0;
                b->fail_disp = reach[l];
            }
        }
        v4d sn = bc4(1.0 / 362880.0);
        sn = bc4(-1.0 / 5040.0) + x2 * sn;
        sn = bc4(1.0 / 120.0) + x2 * sn;
        sn = bc4(-1.0 / 6.0) + x2 * sn;
        const v4d sh = half + half * (x2 * sn);
        v4d cs = bc4(1.0 / 40320.0);
        cs = bc4(-1.0 / 720.0) + x2 * cs;
        cs = bc4(1.0 / 24.0) + x2 * cs;
        cs = bc4(-0.5) + x2 * cs;
        const v4d bw = one + x2 * cs, bx = hv.x * sh, by = hv.y * sh, bz = hv.z * sh;
        /* q4_mul(q, exp), then q4_renormalize's short branch */
        v4d Q[4];
        {
            const double *qp = &d->q[i].w;
            const __m256d r[4] = {_mm256_loadu_pd(qp), _mm256_loadu_pd(qp + 4), _mm256_loadu_pd(qp + 8),
                                  _mm256_loadu_pd(qp + 12)};
            tr44(r, Q);
        }
        const v4d qw = Q[0], qx = Q[1], qy = Q[2], qz = Q[3];
        const v4d mw = qw * bw - qx * bx - qy * by - qz * bz, mx = qw * bx + qx * bw + qy * bz - qz * by;
        const v4d my = qw * by - qx * bz + qy * bw + qz * bx, mz = qw * bz + qx * by - qy * bx + qz * bw;
        const v4d en = (mw * mw + mx * mx + my * my + mz * mz) - one;
        /* all four lanes: a2 < 0.01, |en| < 1e-8 (ordered compares: false for NaN) */
        const __m256d ok = _mm256_and_pd(_mm256_cmp_pd((__m256d)a2, _mm256_set1_pd(0.01), _CMP_LT_OQ),
                                         _mm256_cmp_pd(_mm256_andnot_pd(_mm256_set1_pd(-0.0), (__m256d)en),
                                                       _mm256_set1_pd(1e-8), _CMP_LT_OQ));
        const int okm = _mm256_movemask_pd(ok);
        const v4d fn = one - half * en;
        const v4d w = mw * fn, x = mx * fn, y = my * fn, z = mz * fn;
        /* q4_axes and refresh_axes */
        const v4d x2q = x + x, y2q = y + y, z2q = z + z;
        const v4d xx = x * x2q, yy = y * y2q, zz = z * z2q, xy = x * y2q, xz = x * z2q, yz = y * z2q;
        const v4d wx = w * x2q, wy = w * y2q, wz = w * z2q;
        const v4d3 ex = {one - (yy + zz), xy + wz, xz - wy};
        const v4d3 ey = {xy - wz, one - (xx + zz), yz + wx};
        const v4d3 ez = {xz + wy, yz - wx, one - (xx + yy)};
        const v4d3 ww = axpy43(axpy43(scale43(ex, w1.x), w1.y, ey), w1.z, ez);
        if (__builtin_expect(okm == 15, 1)) { /* (the usual case) */
            W[0] += wd;
            W[1] += wt;
            W[2] += wf;
            st43(&d->wb[i], w1);
            st43(&d->ex[i], ex);
            st43(&d->ey[i], ey);
            st43(&d->ez[i], ez);
            st43(&d->ww[i], ww);
            st44(&d->q[i].w, 4, w, x, y, z);
            /* the pair loop's record: n (and r1 again, its 4th double) */
            st44(G + 3, SG, ez.x, ez.y, ez.z, gat4(&d->geo[i].r1, SG));
        } else
            for (int l = 0; l < 4; l++) {
                const int k = i + l;
                if (okm >> l & 1) {
                    b->w_damp += wd[l];
                    b->w_tan += wt[l];
                    b->w_fluid += wf[l];
                    d->wb[k] = lane3(w1, l);
                    d->q[k] = q4(w[l], x[l], y[l], z[l]);
                    const ij_vec3 ezl = lane3(ez, l);
                    d->ex[k] = lane3(ex, l);
                    d->ey[k] = lane3(ey, l);
                    d->ez[k] = ezl;
                    d->ww[k] = lane3(ww, l);
                    d->geo[k].n = ezl;
                } else
                    rotate_floe(d, k, &a[l], b, lane3(vm, l));
            }
    }
    /* 3. floe_water: the water at the new centres, rel and c2r2; uniform
     * water (d->water_uniform): dem_water_at's values are section 0's for
     * every x (d->water0), which every floe's d->wat holds already (the
     * refresh of dem_step after any change of the flow or the floes,
     * water_stale, wrote them, and nothing changes them in between): not
     * stored again, and gather_floe reads water0 */
    _Static_assert(sizeof(dem_water) == 5 * sizeof(double) && offsetof(dem_water, U) == sizeof(double) &&
                       offsetof(dem_water, vp) == 2 * sizeof(double) && offsetof(dem_water, S) == 3 * sizeof(double),
                   "dem_water: H, U, vp, S, sh as 5 consecutive doubles (gather stride 5)");
    v4d U;
    if (d->water_uniform) /* (water0: H, U, vp, S, sh, as dem_water_at returns them) */
        U = bc4(d->water0[1]);
    else {
        for (int l = 0; l < 4; l++) {
            dem_water *wa = &d->wat[i + l];
            dem_water_at(d, d->x[i + l].x, &wa->H, &wa->U, &wa->vp, &wa->S, &wa->sh);
        }
        U = gat4(&d->wat[i].U, 5);
    }
    {
        const v4d3 v1 = ld43(&d->v[i]);
        const v4d rx = v1.x - U;
        const v4d relm2 = rx * rx + v1.y * v1.y + v1.z * v1.z;
        const v4d sc2 = bc4(d->shadow_cos * d->shadow_cos);
        const v4d c2r2 = (v4d)_mm256_blendv_pd(_mm256_set1_pd(INFINITY), (__m256d)(sc2 * relm2),
                                               _mm256_cmp_pd((__m256d)relm2, _mm256_set1_pd(1e-18), _CMP_GT_OQ));
        st44(&d->geo[i].rel.x, SG, rx, v1.y, v1.z, c2r2);
    }
}
#endif

/* What a pass over a block needs, xcheck: integrate4 tests the list age */
static pass_ctx pass_ctx_of(const dem *d, int xcheck)
{
    const int nsec = d->nsec;
    return (pass_ctx){.lim = d->P.max_overlap * d->P.thickness,
                      .reach = d->step_reach,
                      .skin2 = 0.25 * d->P.skin * d->P.skin,
                      .xcheck = xcheck,
                      .sx0 = d->sx[0],
                      .sdx = nsec > 1 ? (d->sx[nsec - 1] - d->sx[0]) / (nsec - 1) : 1.0,
                      .nsec = nsec,
                      .piers = d->P.npiers > 0};
}

/* The sums of the forces of each kind over block b's floes i0 .. i1-1 */
static inline void block_kind_sums(const dem *d, dem_block *b, int i0, int i1)
{
    /* the sums of the forces of each kind over the block, floe by floe in
     * index order (fk is not changed after the floe's gather): in local
     * accumulators, which stay in registers */
    enum { NF = 3 * DEM_F_NKIND };
    const double *fa = &d->fk[(size_t)i0 * DEM_F_NKIND].x;
#ifdef __AVX__
    /* (27 doubles a floe: 6 vectors of 4, 2 and 1; the same sums) */
    _Static_assert(NF == 27, "the kinds' sums as 6 x 4 + 2 + 1 doubles");
    /* (six named accumulators: as an array, one stayed in memory) */
    v4d s40 = bc4(0), s41 = bc4(0), s42 = bc4(0), s43 = bc4(0), s44 = bc4(0), s45 = bc4(0);
    __m128d s2 = _mm_setzero_pd();
    double s1 = 0;
    for (int i = i0; i < i1; i++, fa += NF) {
        s40 += ld4(fa);
        s41 += ld4(fa + 4);
        s42 += ld4(fa + 8);
        s43 += ld4(fa + 12);
        s44 += ld4(fa + 16);
        s45 += ld4(fa + 20);
        s2 = _mm_add_pd(s2, _mm_loadu_pd(fa + 24));
        s1 += fa[26];
    }
    _mm256_storeu_pd(b->imp, (__m256d)s40);
    _mm256_storeu_pd(b->imp + 4, (__m256d)s41);
    _mm256_storeu_pd(b->imp + 8, (__m256d)s42);
    _mm256_storeu_pd(b->imp + 12, (__m256d)s43);
    _mm256_storeu_pd(b->imp + 16, (__m256d)s44);
    _mm256_storeu_pd(b->imp + 20, (__m256d)s45);
    _mm_storeu_pd(b->imp + 24, s2);
    b->imp[26] = s1;
#else
    double s[NF] = {0};
    for (int i = i0; i < i1; i++, fa += NF)
        for (int k = 0; k < NF; k++) s[k] += fa[k];
    memcpy(b->imp, s, sizeof s);
#endif
}

/* Forces on the floes of block b, then their integration (pre: their
 * forces, evaluated already, or NULL), and each floe's checks and list
 * age (floe_post; piers and the sections' drag
 * are only noted here, and summed in order by dem_step): the pair records
 * were all made from the state before the step, and the rest reads floe i
 * only, so floes can be advanced one by one, in any order (docs/model.md
 * part 3, section 8). */
static void pass_block(dem *d, int bi, const dem_floe_acc *pre)
{
    dem_block *b = &d->blk[bi];
    memset(b, 0, sizeof *b);
    b->fail = -1;
    const int i0 = bi * DEM_BLOCK, i1 = i0 + DEM_BLOCK < d->n ? i0 + DEM_BLOCK : d->n;
    const pass_ctx c = pass_ctx_of(d, d->np == 0 || d->nbuild_n != d->n); /* (moved_block's early return) */
#ifdef __AVX__
    v4d W[3] = {bc4(0), bc4(0), bc4(0)}; /* the works of the lanes of integrate4 */
#endif
    double e_el = 0, e_t = 0, ovl = 0;
    for (int i4 = i0; i4 < i1;) {
        dem_floe_acc acc[4];
        const dem_floe_acc *a4 = acc;
#ifdef __AVX__
        const int nl = i4 + 4 <= i1 ? 4 : 1;
#else
        const int nl = 1;
#endif
        if (pre) a4 = &pre[i4];
        else
            for (int l = 0; l < nl; l++) {
                const int tc = gather_floe(d, i4 + l, &acc[l]);
                b->touch += tc;
                d->slp[i4 + l].touch = tc;
            }
        for (int l = 0; l < nl; l++) { /* (floe by floe, in index order) */
            e_el += a4[l].eel;
            e_t += a4[l].eelt;
            if (a4[l].ovl > ovl) ovl = a4[l].ovl;
            dem_sleep_rec *r = &d->slp[i4 + l]; /* (what a closed block sums: dem_sleep.c) */
            r->eel = a4[l].eel;
            r->eelt = a4[l].eelt;
            r->ovl = a4[l].ovl;
        }
#ifdef __AVX__
        if (nl == 4) integrate4(d, i4, a4, b, &c, W);
        else
#endif
        {
            integrate_floe(d, i4, a4, b);
            floe_water(d, i4);
            floe_post(d, i4, a4, b, &c);
        }
        i4 += nl;
    }
    b->e_el = e_el;
    b->e_t = e_t;
    b->ovl = ovl;
#ifdef __AVX__
    b->w_damp += (W[0][0] + W[0][1]) + (W[0][2] + W[0][3]);
    b->w_tan += (W[1][0] + W[1][1]) + (W[1][2] + W[1][3]);
    b->w_fluid += (W[2][0] + W[2][1]) + (W[2][2] + W[2][3]);
#endif
    block_kind_sums(d, b, i0, i1);
}

/* A closed block's pass (dem_sleep.c): its floes all sleep and no pair links
 * them to an awake floe, so evaluating them again would give what their last
 * evaluation gave: the sums are made from those values (the floes' fk and
 * dem_sleep_rec) in the order of pass_block, and nothing moves (no work, no
 * list age). floe_post notes the piers and the sections' drag as for an
 * awake floe. */
static void closed_block(dem *d, int bi)
{
    dem_block *b = &d->blk[bi];
    memset(b, 0, sizeof *b);
    b->fail = -1;
    const int i0 = bi * DEM_BLOCK, i1 = i0 + DEM_BLOCK < d->n ? i0 + DEM_BLOCK : d->n;
    const pass_ctx c = pass_ctx_of(d, 0);
    double e_el = 0, e_t = 0, ovl = 0;
    for (int i = i0; i < i1; i++) {
        const dem_sleep_rec *r = &d->slp[i];
        b->touch += (int)r->touch;
        e_el += r->eel;
        e_t += r->eelt;
        if (r->ovl > ovl) ovl = r->ovl;
        dem_floe_acc a;
        memset(&a, 0, sizeof a);
        a.fk = &d->fk[(size_t)i * DEM_F_NKIND];
        a.ovl = r->ovl;
        floe_post(d, i, &a, b, &c);
    }
    b->e_el = e_el;
    b->e_t = e_t;
    b->ovl = ovl;
    block_kind_sums(d, b, i0, i1);
}

static double sum_energy(const dem *d, dem_energy *e)
{
    double K = 0, U = 0, E = d->e_el, Et = d->e_t, wd = d->w_damp, wt = d->w_tan, wf = d->w_fluid;
    for (int i = 0; i < d->n; i++) {
        ij_vec3 w = d->wb[i];
        K += 0.5 * d->mass[i] * v3_norm2(d->v[i]) +
             0.5 * (d->i1[i] * (w.x * w.x + w.y * w.y) + d->i3[i] * w.z * w.z);
        U += d->mass[i] * d->g * d->x[i].z;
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

/* The shadow lists' arrays, copied into locals by the loop over the floes
 * (its stores of exposed[] are char stores: the arrays' pointers in struct
 * dem would be loaded again after each) */
typedef struct {
    const dem_geo *geo;
    const int *start, *g;
    const double *lim2;
    int *hint;
} shadow_lists;

/* Does a neighbour in the block k .. k+3 of i's list shadow it? */
#ifdef DEM_LIST_AVX2
typedef struct {
    __m256d xx, xy, xz, rx, ry, rz, cc;
} shadow_ctx;
static inline int shadow_block(const shadow_lists *S, const shadow_ctx *c, int k)
{
    /* 4 neighbours at a time: the same operations, in the same order, as
     * the scalar test below (so the same answer bit for bit) */
    const double *G = (const double *)S->geo + DEM_GEO_X;
    /* the four neighbours' x: a row load each (x and the next double of
     * the record, n.x) and a transpose, instead of three gathers */
    _Static_assert(DEM_GEO_X + 4 <= DEM_GEO_STRIDE, "dem_geo: 4 doubles from x");
    const int *g = &S->g[k];
    const __m256d r0 = _mm256_loadu_pd(G + g[0]), r1 = _mm256_loadu_pd(G + g[1]);
    const __m256d r2 = _mm256_loadu_pd(G + g[2]), r3 = _mm256_loadu_pd(G + g[3]);
    const __m256d t0 = _mm256_unpacklo_pd(r0, r1), t1 = _mm256_unpackhi_pd(r0, r1); /* x0 x1 z0 z1, y0 y1 . . */
    const __m256d t2 = _mm256_unpacklo_pd(r2, r3), t3 = _mm256_unpackhi_pd(r2, r3);
    const __m256d dx = _mm256_sub_pd(_mm256_permute2f128_pd(t0, t2, 0x20), c->xx);
    const __m256d dy = _mm256_sub_pd(_mm256_permute2f128_pd(t1, t3, 0x20), c->xy);
    const __m256d dz = _mm256_sub_pd(_mm256_permute2f128_pd(t0, t2, 0x31), c->xz);
    const __m256d dr = _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(dx, c->rx), _mm256_mul_pd(dy, c->ry)),
                                     _mm256_mul_pd(dz, c->rz));
    const __m256d dm2 = _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(dx, dx), _mm256_mul_pd(dy, dy)),
                                      _mm256_mul_pd(dz, dz));
    const __m256d in = _mm256_and_pd(_mm256_cmp_pd(dr, _mm256_setzero_pd(), _CMP_GT_OQ),
                                     _mm256_cmp_pd(dm2, _mm256_loadu_pd(&S->lim2[k]), _CMP_LT_OQ));
    return _mm256_movemask_pd(
        _mm256_and_pd(in, _mm256_cmp_pd(_mm256_mul_pd(dr, dr), _mm256_mul_pd(c->cc, dm2), _CMP_GT_OQ)));
}
#else
typedef struct {
    ij_vec3 x, rel;
    double c2r2;
} shadow_ctx;
static inline int shadow_block(const shadow_lists *S, const shadow_ctx *c, int k)
{
    const double *G = (const double *)S->geo + DEM_GEO_X;
    for (int l = k; l < k + 4; l++) {
        const double *gj = G + S->g[l];
        const ij_vec3 dab = v3(gj[0] - c->x.x, gj[1] - c->x.y, gj[2] - c->x.z);
        const double dr = v3_dot(dab, c->rel), dm2 = v3_norm2(dab);
        if (dr > 0 && dm2 < S->lim2[l] && dr * dr > c->c2r2 * dm2) return 1;
    }
    return 0;
}
#endif

/* Exposure rule (docs/model.md part 3): floe i is shadowed when another floe
 * j lies within L_ij = shadow_distance (R_out,i + R_out,j) of it and in the
 * cone of half angle shadow_angle around rel_i (the direction the water comes
 * from): with dab = x_j - x_i and dr = dab.rel_i, dr > 0, |dab|^2 < L_ij^2
 * and dr^2 > cos^2 |dab|^2 |rel_i|^2 (c2r2; no square root). Every such j is
 * in i's shadow list (build_list), so the answer does not depend on the skin
 * or on the age of the list. The last shadower is tried first (a floe's
 * neighbours and flow direction change slowly); the answer is the same
 * whatever the order. */
static inline int floe_shadowed(const shadow_lists *S, int i)
{
    const dem_geo *gi = &S->geo[i];
    const double c2r2 = gi->c2r2;
    const int k0 = S->start[i], k1 = S->start[i + 1];
    /* (|rel| <= 1e-9 m/s: c2r2 = INFINITY, dr^2 > c2r2 dm2 never holds, and
     * the list has a block at least) */
#ifdef DEM_LIST_AVX2
    shadow_ctx c;
    c.xx = _mm256_set1_pd(gi->x.x), c.xy = _mm256_set1_pd(gi->x.y), c.xz = _mm256_set1_pd(gi->x.z);
    c.rx = _mm256_set1_pd(gi->rel.x), c.ry = _mm256_set1_pd(gi->rel.y), c.rz = _mm256_set1_pd(gi->rel.z);
    c.cc = _mm256_set1_pd(c2r2);
#else
    const shadow_ctx c = {gi->x, gi->rel, c2r2};
#endif
    int h = k0 + S->hint[i]; /* the block of the last shadower first */
    if (h >= k1) h = k0;
    if (shadow_block(S, &c, h)) return 1;
    for (int k = k0; k < k1; k += 4)
        if (k != h && shadow_block(S, &c, k)) {
            S->hint[i] = k - k0;
            return 1;
        }
    return 0;
}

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

/* Since the last build: the tilt budget of the contact list (build_list):
 * has a floe's core disk turned so far that its points may have moved by
 * more than skin/2 from the turn alone (R1 |n - n_build| > skin/2)? And
 * hmove[i] = |x - x_build| + R1 |n - n_build| of every floe, a bound of how
 * far any point of its core disk is from where it was at the build (the
 * far pairs' test in dem_pair_list). For the floes of the pass block bi, by
 * the thread that has just moved them, at the end of the step (so for the
 * positions at the start of the next: nothing moves a floe between two
 * steps, and a build sets hmove to zero); a turn past the budget sets the
 * block's rebuild flag (the list is built at the start of the next step, as
 * when the floe has moved more than skin/2). Four floes at a time (the lanes
 * past n compare with INFINITY). */
_Static_assert(DEM_BLOCK % 4 == 0, "moved_block: a pass block holds whole groups of four floes");
static void moved_block(dem *d, int bi)
{
    const int n = d->n;
    if (d->np == 0 || d->nbuild_n != n) return; /* (dem_step builds the list first) */
    const int b0 = bi * (DEM_BLOCK / 4), b1 = (bi + 1) * DEM_BLOCK < n ? (bi + 1) * (DEM_BLOCK / 4) : (n + 3) / 4;
    const double *const nbuild = d->nbuild;
    double *const hmove = d->hmove;
    int t = 0;
    /* the list age, |x - x_build| > skin/2, as the floe pass tests it when
     * moved_block does not run (pass_ctx.xcheck): the same operations on the
     * same values (nbuild's x_build is d->xbuild, geo's x d->x) */
    const double skin2 = 0.25 * d->P.skin * d->P.skin;
#ifdef DEM_LIST_AVX2
    const double *G = (const double *)d->geo;
    const __m128i step = _mm_set1_epi32(4 * DEM_GEO_STRIDE);
    __m128i vi = _mm_mullo_epi32(_mm_add_epi32(_mm_set1_epi32(4 * b0), _mm_setr_epi32(0, 1, 2, 3)),
                                 _mm_set1_epi32(DEM_GEO_STRIDE));
    for (int b = b0; b < b1; b++, vi = _mm_add_epi32(vi, step)) {
        const double *nb = &nbuild[(size_t)b * 32];
        /* lanes past n read floe 0 (their limit is INFINITY) */
        const __m128i vk =
            4 * b + 4 <= n ? vi
                           : _mm_and_si128(vi, _mm_cmplt_epi32(_mm_setr_epi32(4 * b, 4 * b + 1, 4 * b + 2, 4 * b + 3),
                                                               _mm_set1_epi32(n)));
        const __m256d dx = _mm256_sub_pd(_mm256_i32gather_pd(G + DEM_GEO_N, vk, 8), _mm256_loadu_pd(nb));
        const __m256d dy = _mm256_sub_pd(_mm256_i32gather_pd(G + DEM_GEO_N + 1, vk, 8), _mm256_loadu_pd(nb + 4));
        const __m256d dz = _mm256_sub_pd(_mm256_i32gather_pd(G + DEM_GEO_N + 2, vk, 8), _mm256_loadu_pd(nb + 8));
        const __m256d dn2 = _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(dx, dx), _mm256_mul_pd(dy, dy)),
                                          _mm256_mul_pd(dz, dz));
        t |= _mm256_movemask_pd(_mm256_cmp_pd(dn2, _mm256_loadu_pd(nb + 12), _CMP_GT_OQ));
        const __m256d ex = _mm256_sub_pd(_mm256_i32gather_pd(G + DEM_GEO_X, vk, 8), _mm256_loadu_pd(nb + 16));
        const __m256d ey = _mm256_sub_pd(_mm256_i32gather_pd(G + DEM_GEO_X + 1, vk, 8), _mm256_loadu_pd(nb + 20));
        const __m256d ez = _mm256_sub_pd(_mm256_i32gather_pd(G + DEM_GEO_X + 2, vk, 8), _mm256_loadu_pd(nb + 24));
        const __m256d dx2 = _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(ex, ex), _mm256_mul_pd(ey, ey)),
                                          _mm256_mul_pd(ez, ez));
        t |= _mm256_movemask_pd(_mm256_cmp_pd(dx2, _mm256_set1_pd(skin2), _CMP_GT_OQ)) &
             (4 * b + 4 <= n ? 15 : (1 << (n - 4 * b)) - 1); /* (not the lanes past n) */
        _mm256_storeu_pd(&hmove[4 * b], _mm256_add_pd(_mm256_sqrt_pd(dx2), _mm256_mul_pd(_mm256_loadu_pd(nb + 28),
                                                                                       _mm256_sqrt_pd(dn2))));
    }
#else
    const dem_geo *const geo = d->geo;
    const int i1 = 4 * b1 < n ? 4 * b1 : n;
    for (int i = 4 * b0; i < i1; i++) {
        const double *nb = &nbuild[(size_t)(i / 4) * 32 + i % 4];
        const double dn2 = v3_norm2(v3_sub(geo[i].n, v3(nb[0], nb[4], nb[8])));
        const double dx2 = v3_norm2(v3_sub(geo[i].x, v3(nb[16], nb[20], nb[24])));
        t |= dn2 > nb[12];
        t |= dx2 > skin2;
        hmove[i] = sqrt(dx2) + nb[28] * sqrt(dn2);
    }
#endif
    if (t) d->blk[bi].rebuild = 1;
}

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
        const shadow_lists S = {d->geo, d->nbr_start, d->nbr_g, d->nbr_lim2, d->nbr_hint};
        unsigned char *const ex = d->exposed;
        for (int i = i0; i < i1; i++) ex[i] = !floe_shadowed(&S, i);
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
/* A validate build's assertions (cmake -DICEJAM_VALIDATE=ON): a broken
 * invariant aborts with what, which floe and when. */
#define DEM_ASSERT(cond, ...)                                                                           \
    do {                                                                                                \
        if (!(cond)) {                                                                                  \
            ij_error("dem validate: " __VA_ARGS__);                                                     \
            abort();                                                                                    \
        }                                                                                               \
    } while (0)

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
        for (int i = 0; i < n; i++) floe_water(d, i);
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
            const shadow_lists S = {d->geo, d->nbr_start, d->nbr_g, d->nbr_lim2, d->nbr_hint};
            unsigned char *const ex = d->exposed;
#pragma omp for schedule(static) nowait
            for (int i = 0; i < n; i++) ex[i] = !floe_shadowed(&S, i);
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
    if (!d->e0_set) { /* the first step: the energy at the start needs every floe's forces */
        dem_floe_acc *pre = malloc((size_t)(n ? n : 1) * sizeof *pre);
        if (!pre) {
            ij_error("dem: out of memory for %d floes", n);
            return -1;
        }
#pragma omp parallel for schedule(static) if (n > 512)
        for (int i = 0; i < n; i++) gather_floe(d, i, &pre[i]);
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
    }
    if (ran_fused) { /* every block timed: the next split by the measured costs */
        d->cost_valid = 1;
        d->cost_n = n;
    }
    double t2 = ij_wtime(), t3 = t2; /* (the integration runs in the fused pass: no phase of its own) */

    /* the blocks' sums in block order (deterministic); checks, piers,
     * sections, list age */
    double imp[3 * DEM_F_NKIND] = {0};
    double e_el = 0, e_t = 0;
    int touch = 0;
    for (int bi = 0; bi < nb; bi++) {
        const dem_block *b = &d->blk[bi];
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
        for (int k = 0; k < 3 * DEM_F_NKIND; k++) imp[k] += b->imp[k];
        e_el += b->e_el;
        e_t += b->e_t;
        d->w_damp += b->w_damp;
        d->w_tan += b->w_tan;
        d->w_fluid += b->w_fluid;
        touch += b->touch;
        if (b->ovl > d->win_maxovl) d->win_maxovl = b->ovl;
        d->need_rebuild |= b->rebuild;
        if (b->pier) {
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

/* ---- section aggregation, eqs 7-10 -------------------------------------------- */

/* Section aggregation (eqs 7-10), evaluated on a cloud-in-cell assignment.
 *
 * Eq 8 puts a floe in the section that holds its centre. With 3 m sections
 * and 2.6 m floes that makes every section's ice volume jump by a whole floe
 * as a centre crosses a section boundary, and a drifting pack (whose rows
 * cross together) then pumps the water: the displaced volume jumps, and so
 * does the discharge. So each floe is shared between the two sections around
 * its centre with the linear (cloud-in-cell) weights w = 1 - |x - x_s|/dx:
 * the volume per section is then continuous in the floe positions, and the
 * sum over sections is still exactly the ice volume.
 *
 * Pass 1 (eqs 7-9 as in the paper, centres): per section s and transverse
 * subsection j, the envelope Zmax_j - Zmin_j of the floes centred there and
 * their volume give the porosity e_sj of that bin (eq 9 per bin).
 * Pass 2 (weights): floe k, in bin (s0, j), adds w V_k to the solid volume,
 * w V_k/(1 - e_s0j) to the gross volume V' (its share of the bin's envelope),
 * w to the count n_j and w (Zmin_s0j - Zbed_j) to the sum of eq 10 of each of
 * its two sections. Then e_s = 1 - V_s/V'_s (eq 9), ibp_s by eq 10, and the
 * equivalent layer for the hydraulic model: top = ibp + V'_s/(dx T), T the
 * water-surface width, and the covered fraction of T (subsections holding at
 * least one floe's weight). */
/* 3 s^2 - 2 s^3 on [0, 1], 0 below, 1 above (ds: its derivative). */
static double smoothstep01(double x, double *ds)
{
    if (x <= 0) return *ds = 0, 0.0;
    if (x >= 1) return *ds = 0, 1.0;
    *ds = 6 * x * (1 - x);
    return x * x * (3 - 2 * x);
}

/* The top t of a layer from z0 holding the area a in section s:
 * A(t) - A(z0) = a (A of ij_section_wet, glass walls above the banks;
 * increasing in t: bracket, then bisection to 1e-12 m). */
static double layer_top(const ij_channel *ch, int s, double z0, double a)
{
    ij_wet w;
    ij_section_wet(ch, s, z0, &w);
    const double target = w.area + a;
    double lo = z0, hi = z0 + 1;
    for (int k = 0; k < 60; k++) {
        ij_section_wet(ch, s, hi, &w);
        if (w.area >= target) break;
        lo = hi;
        hi = z0 + 2 * (hi - z0);
    }
    for (int k = 0; k < 100 && hi - lo > 1e-12; k++) {
        double m = 0.5 * (lo + hi);
        ij_section_wet(ch, s, m, &w);
        if (w.area < target) lo = m;
        else hi = m;
    }
    return 0.5 * (lo + hi);
}

int dem_get_ice(dem *d, ij_ice_sections *out)
{
    int n = d->nsec, J = d->nsub;
    if (out->n != n) {
        ij_error("dem_get_ice: output has %d sections, the DEM %d", out->n, n);
        return -1;
    }
    size_t nb = (size_t)n * J;
    int *cnt = calloc(nb, sizeof(int));
    double *vol = calloc(nb, sizeof(double)), *zmax = malloc(nb * sizeof(double));
    double *zmin = malloc(nb * sizeof(double)), *zbj = malloc(nb * sizeof(double));
    double *clr = malloc(nb * sizeof(double)); /* eq 10: lowest floe bottom above its own bed */
    double *wcnt = calloc(nb, sizeof(double));     /* pass 2: CIC weight per bin */
    double *sv = calloc((size_t)n, sizeof(double)), *sg = calloc((size_t)n, sizeof(double));
    double *sw = calloc((size_t)n, sizeof(double)), *sb = calloc((size_t)n, sizeof(double));
    double *smv = calloc((size_t)n, sizeof(double));
    int *bin = malloc((size_t)(d->n > 0 ? d->n : 1) * sizeof(int));
    double *fhz = malloc((size_t)(d->n > 0 ? d->n : 1) * sizeof(double));
    double *fcl = malloc((size_t)(d->n > 0 ? d->n : 1) * sizeof(double));
    double *yr_s = malloc((size_t)n * sizeof(double)), *dy_s = malloc((size_t)n * sizeof(double));
    int rc = 0;
    if (!cnt || !vol || !zmax || !zmin || !zbj || !clr || !wcnt || !sv || !sg || !sw || !sb || !smv ||
        !bin || !fhz || !fcl || !yr_s || !dy_s) {
        ij_error("dem_get_ice: out of memory");
        rc = -1;
        goto done;
    }
    for (size_t b = 0; b < nb; b++) {
        zmax[b] = -INFINITY;
        zmin[b] = INFINITY;
        clr[b] = INFINITY;
    }
    const double sdx = n > 1 ? (d->sx[n - 1] - d->sx[0]) / (n - 1) : 1.0;
    /* (the loops over sections, bins and floes that write only their own
     * entries run on the DEM's threads; every sum and extreme over floes is
     * taken serially in floe order: the same bits on any thread count) */
#pragma omp parallel for schedule(static) if (n > 64)
    for (int s = 0; s < n; s++) {
        double yr, yl, zb_sec;
        if (d->ch) {
            yr = d->ch->py[(size_t)s * d->ch->np];
            yl = d->ch->py[(size_t)s * d->ch->np + d->ch->np - 1];
            zb_sec = d->ch->z_bed[s];
        } else {
            yr = d->wall_ymin;
            yl = d->wall_ymax;
            zb_sec = 0;
            dem_bed_height(d, d->sx[s], 0.5 * (yr + yl), &zb_sec);
        }
        yr_s[s] = yr;
        dy_s[s] = (yl - yr) / J;
        for (int j = 0; j < J; j++) {
            double yc = yr + (j + 0.5) * dy_s[s], z = zb_sec;
            if (d->ch) z = ij_channel_bed_z(d->ch, d->sx[s], yc);
            else dem_bed_height(d, d->sx[s], yc, &z);
            zbj[(size_t)s * J + j] = z;
        }
    }
    /* pass 1: bins by centre (eqs 7-9 per bin); each floe's half height and
     * clearance first (fcl: the floe's own), then the bins' sums */
    const int nf = d->n;
#pragma omp parallel for schedule(static) if (nf > 512)
    for (int i = 0; i < nf; i++) {
        ij_vec3 c = d->x[i];
        bin[i] = -1;
        int s = n > 1 ? (int)floor((c.x - d->sx[0]) / sdx + 0.5) : 0;
        if (s < 0 || s >= n) continue;
        double span = dy_s[s] * J;
        int j = span > 0 ? (int)floor((c.y - yr_s[s]) / span * J) : 0;
        if (j < 0) j = 0;
        if (j >= J) j = J - 1;
        double hz = d->r1[i] * sqrt(fmax(0.0, 1 - d->ez[i].z * d->ez[i].z)) + d->r2[i];
        size_t b = (size_t)s * J + j;
        bin[i] = (int)b;
        fhz[i] = hz;
        /* eq 10 against the bed under the floe: the floe's underside on the
         * vertical through its centre (R2/|n_z|, at most its half height:
         * 0 for a floe lying on a plane bed of any slope) above the bed
         * there (ij_channel_bed_z), not against the subsection's centre */
        double zbk = zbj[b];
        if (d->ch) zbk = ij_channel_bed_z(d->ch, c.x, c.y);
        else dem_bed_height(d, c.x, c.y, &zbk);
        double nz = fabs(d->ez[i].z), under = nz * hz > d->r2[i] ? d->r2[i] / nz : hz;
        fcl[i] = c.z - under - zbk;
    }
    for (int i = 0; i < nf; i++) {
        if (bin[i] < 0) continue;
        const size_t b = (size_t)bin[i];
        const double cz = d->x[i].z, hz = fhz[i];
        cnt[b]++;
        vol[b] += d->vol[i];
        zmax[b] = fmax(zmax[b], cz + hz);
        zmin[b] = fmin(zmin[b], cz - hz);
        clr[b] = fmin(clr[b], fcl[i]);
    }
    /* eq 7's mean top and bottom surfaces of each bin: the mean of the floe
     * tops weighted by how little of each floe is covered by higher floes
     * of the bin, and of the bottoms by how little lies under lower ones.
     * Floe q covers floe k by P(d) Z(z_q - z_k): P = 1 when q's centre is
     * within half of k's outer radius R of k's (plan distance d), 0 beyond
     * R; Z = 0 when q is not higher, 1 when it is higher by k's thickness h
     * (smoothsteps between, so the surfaces move continuously with the
     * floes); k's top weight is the product of (1 - P Z) over the bin.
     * Exact for one layer of floes at any heights (no plan overlap: weights
     * 1) and for stacks (the covered floes weigh 0), where the envelope
     * (highest top, lowest bottom) counts every step of the surface as ice
     * thickness. */
    {
        int *off = calloc(nb + 1, sizeof(int)), *lst = malloc((size_t)(d->n > 0 ? d->n : 1) * sizeof(int));
        if (!off || !lst) {
            free(off), free(lst);
            ij_error("dem_get_ice: out of memory");
            rc = -1;
            goto done;
        }
        for (size_t b = 0; b < nb; b++) off[b + 1] = off[b] + cnt[b];
        for (int i = 0; i < d->n; i++) /* (in floe order: deterministic) */
            if (bin[i] >= 0) lst[off[bin[i]] + --cnt[bin[i]]] = i;
        for (size_t b = 0; b < nb; b++) cnt[b] = off[b + 1] - off[b];
#pragma omp parallel for schedule(dynamic, 16) if (nb > 256)
        for (size_t b = 0; b < nb; b++) {
            const int m = off[b + 1] - off[b];
            if (m < 2 || !d->mean_surfaces) continue; /* one floe: its own top and bottom */
            const int *L = lst + off[b];
            double st = 0, swt = 0, sbt = 0, swb = 0;
            for (int p = 0; p < m; p++) {
                const int k = L[p];
                const ij_vec3 ck = d->x[k];
                const double R = d->rout[k], ih = 0.5 / d->r2[k];
                double wt = 1, wb = 1;
                for (int q = 0; q < m; q++) {
                    if (q == p) continue;
                    const ij_vec3 cq = d->x[L[q]];
                    double dxh = cq.x - ck.x, dyh = cq.y - ck.y, d2 = dxh * dxh + dyh * dyh;
                    if (d2 >= R * R) continue;
                    double ds, P = smoothstep01(2 * (R - sqrt(d2)) / R, &ds);
                    double dz = (cq.z - ck.z) * ih;
                    if (dz > 0) wt *= 1 - P * smoothstep01(dz, &ds);
                    else wb *= 1 - P * smoothstep01(-dz, &ds);
                }
                double hz = d->r1[k] * sqrt(fmax(0.0, 1 - d->ez[k].z * d->ez[k].z)) + d->r2[k];
                st += wt * (ck.z + hz), swt += wt;
                sbt += wb * (ck.z - hz), swb += wb;
            }
            /* (the highest floe has top weight 1, the lowest bottom weight 1) */
            zmax[b] = st / swt;
            zmin[b] = sbt / swb;
        }
        free(off), free(lst);
    }
    /* pass 2: cloud-in-cell shares of every floe (floe order: deterministic) */
    for (int i = 0; i < d->n; i++) {
        if (bin[i] < 0) continue;
        const size_t b = (size_t)bin[i];
        const int j = (int)(b % (size_t)J);
        double Vp_bin = sdx * dy_s[b / (size_t)J] * (zmax[b] - zmin[b]);       /* eq 7 */
        double e_bin = Vp_bin > 0 ? (Vp_bin - vol[b]) / Vp_bin : 0;             /* eq 9 */
        ij_seepage_cap(&e_bin, d->porosity_max); /* the seepage law's one cap (flow.porosity_max):
                                                    the bin's gross volume V/(1 - e_max) at most */
        double xi = n > 1 ? (d->x[i].x - d->sx[0]) / sdx : 0;
        int s0 = (int)floor(xi);
        double f = xi - s0;
        for (int k = 0; k < 2; k++) {
            int s = s0 + k;
            double w = k ? f : 1 - f;
            if (n == 1) { s = 0; w = k ? 0 : 1; }
            if (s < 0) { s = 0; }
            if (s >= n) { s = n - 1; }
            if (w <= 0) continue;
            double V = d->vol[i];
            sv[s] += w * V;                                        /* eq 8 */
            sg[s] += w * V / (1 - e_bin);                          /* eq 7 share */
            sw[s] += w;                                            /* n_j of eq 10 */
            sb[s] += w * clr[b];                                   /* eq 10 numerator */
            smv[s] += w * V * d->v[i].x;
            /* the floe's subsection in section s (same y, that section's strips) */
            double span = dy_s[s] * J;
            int jj = span > 0 ? (int)floor((d->x[i].y - yr_s[s]) / span * J) : j;
            if (jj < 0) jj = 0;
            if (jj >= J) jj = J - 1;
            wcnt[(size_t)s * J + jj] += w;
        }
    }
#ifdef ICEJAM_VALIDATE
    { /* eq 8: the cloud-in-cell shares carry every binned floe's volume whole */
        double vs = 0, vf = 0;
        for (int s = 0; s < n; s++) vs += sv[s];
        for (int i = 0; i < d->n; i++) vf += bin[i] >= 0 ? d->vol[i] : 0;
        DEM_ASSERT(fabs(vs - vf) <= 1e-12 * vf, "t = %.6f s: the sections' solid volume %.12g m^3, the "
                   "floes' %.12g m^3 (eq 8)", d->t, vs, vf);
    }
#endif
#pragma omp parallel for schedule(dynamic, 4) if (n > 64)
    for (int s = 0; s < n; s++) {
        out->drag[s] = d->sec_drag[s];
        if (!(sw[s] > 0) || !(sv[s] > 0)) {
            out->porosity[s] = 1.0;
            out->bottom[s] = out->top[s] = d->flow.stage[s];
            out->coverage[s] = 0;
            out->volume[s] = 0;
            out->velocity[s] = 0;
            continue;
        }
        double zb_sec = d->ch ? d->ch->z_bed[s] : zbj[(size_t)s * J];
        if (!d->ch) dem_bed_height(d, d->sx[s], yr_s[s] + 0.5 * dy_s[s] * J, &zb_sec);
        double e = (sg[s] - sv[s]) / sg[s];                        /* eq 9 */
        out->porosity[s] = fmax(e, 0.0); /* (<= porosity_max: a mean of capped bins) */
        out->bottom[s] = zb_sec + sb[s] / sw[s];                   /* eq 10 */
        /* the equivalent layer over the water-surface width T */
        double T = dy_s[s] * J;
        if (d->ch) {
            ij_wet w;
            ij_section_wet(d->ch, s, d->flow.stage[s], &w);
            if (w.top_width > 0) T = w.top_width;
        }
        double wcov = 0;
        for (int j = 0; j < J; j++) wcov += dy_s[s] * fmin(1.0, wcnt[(size_t)s * J + j]);
        double span = fmax(T, wcov);
        /* the layer holds the gross volume in the section's own shape:
         * A(top) - A(bottom) = V'/dx (the flow's stage tables are the same
         * polylines, so the flow holds the DEM's ice on sloping banks too) */
        out->top[s] = d->ch ? layer_top(d->ch, s, out->bottom[s], sg[s] / sdx)
                            : out->bottom[s] + sg[s] / (sdx * span);
        out->coverage[s] = wcov / span;
        out->volume[s] = sv[s];
        out->velocity[s] = smv[s] / sv[s];
    }
done:
    free(cnt), free(vol), free(zmax), free(zmin), free(zbj), free(clr), free(wcnt);
    free(sv), free(sg), free(sw), free(sb), free(smv), free(bin), free(fhz), free(fcl), free(yr_s), free(dy_s);
    return rc;
}

/* ---- snapshot and introspection ------------------------------------------------- */

int dem_capacity(const dem *d)
{
    return d->P.max_floes > d->next_id ? d->P.max_floes : d->next_id;
}

int dem_snapshot(const dem *d, int cap, double *pos, double *quat)
{
    for (int k = 0; k < cap; k++) {
        for (int c = 0; c < 3; c++) pos[3 * k + c] = NAN;
        for (int c = 0; c < 4; c++) quat[4 * k + c] = NAN;
    }
    int m = 0;
    for (int i = 0; i < d->n; i++) {
        int k = d->id[i];
        if (k < 0 || k >= cap) continue;
        pos[3 * k] = d->x[i].x;
        pos[3 * k + 1] = d->x[i].y;
        pos[3 * k + 2] = d->x[i].z;
        quat[4 * k] = d->q[i].w;
        quat[4 * k + 1] = d->q[i].x;
        quat[4 * k + 2] = d->q[i].y;
        quat[4 * k + 3] = d->q[i].z;
        m++;
    }
    return m;
}

void dem_snapshot_dynamics(const dem *d, int cap, double *vel, double *omega, double *fcontact,
                           int *ncontact)
{
    int *slot = malloc(sizeof(int) * ((size_t)d->n + 1));
    for (int k = 0; k < cap; k++) {
        for (int c = 0; c < 3; c++) vel[3 * k + c] = omega[3 * k + c] = fcontact[3 * k + c] = NAN;
        ncontact[k] = 0;
    }
    for (int i = 0; i < d->n; i++) {
        int k = d->id[i];
        if (slot) slot[i] = k >= 0 && k < cap ? k : -1;
        if (k < 0 || k >= cap) continue;
        const ij_vec3 v = d->v[i], w = d->ww[i];
        const ij_vec3 f = d->fk[(size_t)i * DEM_F_NKIND + DEM_F_CONTACTS];
        vel[3 * k] = v.x, vel[3 * k + 1] = v.y, vel[3 * k + 2] = v.z;
        omega[3 * k] = w.x, omega[3 * k + 1] = w.y, omega[3 * k + 2] = w.z;
        fcontact[3 * k] = f.x, fcontact[3 * k + 1] = f.y, fcontact[3 * k + 2] = f.z;
    }
    /* the pairs that touched at their last evaluation, counted at both floes */
    for (int p = 0; slot && p < d->np; p++) {
        if (!(d->ptouch[p] & DEM_PAIR_TOUCH)) continue;
        int a = slot[d->pi[p]], b = slot[d->pj[p]];
        if (a >= 0) ncontact[a]++;
        if (b >= 0) ncontact[b]++;
    }
    free(slot);
}

double dem_time(const dem *d) { return d->t; }
double dem_dt(const dem *d) { return d->dt; }
int dem_nfloes(const dem *d) { return d->n; }
int dem_ncontacts(const dem *d) { return d->ntouch; }
int dem_npairs(const dem *d) { return d->np; }
int dem_barrier_on(const dem *d) { return d->barrier_on; }
int dem_find(const dem *d, int id)
{
    for (int i = 0; i < d->n; i++)
        if (d->id[i] == id) return i;
    return -1;
}
void dem_floe_state(const dem *d, int i, ij_vec3 *x, ij_vec3 *v, ij_quat *q, ij_vec3 *w)
{
    if (x) *x = d->x[i];
    if (v) *v = d->v[i];
    if (q) *q = d->q[i];
    if (w) *w = d->wb[i];
}
void dem_floe_props(const dem *d, int i, double *m, double *V, double *I1, double *I3)
{
    if (m) *m = d->mass[i];
    if (V) *V = d->vol[i];
    if (I1) *I1 = d->i1[i];
    if (I3) *I3 = d->i3[i];
}
ij_vec3 dem_floe_force(const dem *d, int i, int kind) { return d->fk[(size_t)i * DEM_F_NKIND + kind]; }
ij_vec3 dem_floe_fluid_torque(const dem *d, int i) { return d->tf[i]; }
void dem_set_threads(dem *d, int nt) { d->nthreads = nt; }
void dem_hold_floe(dem *d, int i, int hold)
{
    d->held[i] = (unsigned char)((d->held[i] & DEM_ASLEEP) | (hold ? DEM_HELD : 0));
    d->water_stale = 1; /* a held floe's rel changes at its next integration only */
}
void dem_phase_times(const dem *d, double t[5])
{
    for (int k = 0; k < 5; k++) t[k] = d->tph[k];
}
