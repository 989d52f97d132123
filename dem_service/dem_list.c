/* The Verlet neighbour list: the pair list (near and far pairs, CSR by
 * first floe), the shadow lists, the floes' sort along the channel, and the
 * list's age (moved_block: when a rebuild is due). */
#include "dem_internal.h"
#include "dem_law.h"
#include "dem_v4.h"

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

/* One build in the making: the contact pairs (first and second floe,
 * carried spring, gap bound at the build) and the shadow pairs (i < j,
 * L_ij^2) of one search. */
typedef struct {
    int *ni, *nj, np, cap, nnear;
    ij_vec3 *nh;
    double *ng;
    int *si, *sj, ns, scap;
    double *sl;
} list_build;

/* The cell-grid search: every pair (i < j) whose bounding spheres can meet
 * before the next build, with its spring carried from the old list (oi, oj,
 * oh, in (i, j) order), and every pair within the shadow reach, both in
 * (i, j) order. 0 when out of memory (out holds what was allocated). */
static int list_search(dem *d, const int *oi, const int *oj, const ij_vec3 *oh, int onp, list_build *out)
{
    const int n = d->n;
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
    *out = (list_build){.ni = ni, .nj = nj, .np = np, .cap = cap, .nh = nh, .ng = ng,
                        .si = si, .sj = sj, .ns = ns, .scap = scap, .sl = sl};
    return ok;
}

/* The far pairs (gap >= DEM_FAR_GAP at the build, no spring) after the
 * others, each part in (i, j) order; 4 entries of room past np for the
 * pair loop's loads of the last block */
static int list_far_last(list_build *L, int ok)
{
    int *ni = L->ni, *nj = L->nj, np = L->np, cap = L->cap;
    ij_vec3 *nh = L->nh;
    double *ng = L->ng;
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
    L->ni = ni, L->nj = nj, L->nh = nh, L->ng = ng, L->cap = cap, L->nnear = nnear;
    return ok;
}

/* The list's arrays for L's pairs, the old ones freed; 0 when one could
 * not be had. */
static int list_arrays(dem *d, const list_build *L)
{
    const int n = d->n, np = L->np, ns = L->ns, cap = L->cap;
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
    return d->pout && d->ptouch && d->adj_start && d->adj && d->pgi && d->pgj && d->nbr_start && d->nbr_g &&
           d->nbr_lim2 && d->nbr_hint && d->pconst && d->nbuild && d->hmove && d->qhead && d->pa_near &&
           d->pa_far && d->pa_low;
}

/* The contact pairs' indices: touch flags of the carried springs, the
 * floes' CSR adjacency, the pair loop's geometry offsets and constants, the
 * queue heads and the fused step's group ranges (pos: n ints of room). */
static void list_pair_index(dem *d, const list_build *L, int *pos)
{
    const int n = d->n, np = L->np, nnear = L->nnear;
    const int *ni = L->ni, *nj = L->nj;
    ij_vec3 *nh = L->nh;
    const double *ng = L->ng;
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
}

/* The shadow lists' CSR, each floe's neighbours in blocks of 4 (pos: n
 * ints of room). */
static void list_shadow_index(dem *d, const list_build *L, int *pos)
{
    const int n = d->n, ns = L->ns;
    const int *si = L->si, *sj = L->sj;
    const double *sl = L->sl;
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
}

/* The floes' positions and axes at the build, which the list's age is
 * measured from (moved_block, the floe pass). */
static void list_snapshot(dem *d)
{
    const int n = d->n;
    const double skin = d->P.skin;
    for (int i = 0; i < n; i++) d->xbuild[i] = d->x[i];
    for (int i = 0; i < (n + 3) / 4 * 4; i++) {
        double *b = &d->nbuild[(size_t)(i / 4) * 32 + i % 4];
        const ij_vec3 nb = i < n ? d->geo[i].n : v3(0, 0, 0), xb = i < n ? d->geo[i].x : v3(0, 0, 0);
        b[0] = nb.x, b[4] = nb.y, b[8] = nb.z;
        b[12] = i < n ? skin * skin / (4 * d->r1[i] * d->r1[i]) : INFINITY;
        b[16] = xb.x, b[20] = xb.y, b[24] = xb.z;
        b[28] = i < n ? d->r1[i] : 0;
    }
}

/* Two lists from one cell-grid search (docs/model.md part 3, "Neighbour
 * search"), both valid while no centre has moved more than skin/2 since the
 * build (so that no centre distance has shrunk by more than skin):
 *   contact pairs: |x_i - x_j| < R_out,i + R_out,j + skin (every pair whose
 *     bounding spheres can meet), sorted by (i, j), springs carried over;
 *   shadow neighbours: |x_i - x_j| < L_ij + skin, L_ij = shadow_distance
 *     (R_out,i + R_out,j), per floe in both directions (every floe that can
 *     lie within L_ij before the next build). */
int build_list(dem *d)
{
    double t0 = ij_wtime();
    const int n = d->n;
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
    list_build L;
    int ok = list_search(d, oi, oj, oh, onp, &L);
    free(oi);
    free(oj);
    free(oh);
    ok = list_far_last(&L, ok);
    d->pnear = L.nnear;
    d->pi = L.ni;
    d->pj = L.nj;
    d->ph = L.nh;
    d->np = L.np;
    d->pcap = L.cap;
    const int arrays = list_arrays(d, &L);
    int *pos = malloc((size_t)(n ? n : 1) * sizeof(int));
    if (!ok || !arrays || !pos) {
        ij_error("dem: out of memory for the pair list (%d pairs, %d shadow pairs)", L.np, L.ns);
        free(L.si), free(L.sj), free(L.sl), free(pos), free(L.ng);
        d->np = 0;
        return -1;
    }
    list_pair_index(d, &L, pos);
    list_shadow_index(d, &L, pos);
    free(pos);
    free(L.si), free(L.sj), free(L.sl), free(L.ng);
    list_snapshot(d);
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

int sort_floes(dem *d)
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
void moved_block(dem *d, int bi)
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
    const double *G = (const double *)d->geo;
    const dem_i4 step = {4 * DEM_GEO_STRIDE, 4 * DEM_GEO_STRIDE, 4 * DEM_GEO_STRIDE, 4 * DEM_GEO_STRIDE};
    dem_i4 vi = ((dem_i4){4 * b0, 4 * b0 + 1, 4 * b0 + 2, 4 * b0 + 3}) * DEM_GEO_STRIDE;
    for (int b = b0; b < b1; b++, vi += step) {
        const double *nb = &nbuild[(size_t)b * 32];
        /* lanes past n read floe 0 (their limit is INFINITY) */
        const dem_i4 vk = 4 * b + 4 <= n ? vi : vi & ((dem_i4){4 * b, 4 * b + 1, 4 * b + 2, 4 * b + 3} < n);
        const dem_v4 dx = v4_gather(G + DEM_GEO_N, vk) - v4_load(nb);
        const dem_v4 dy = v4_gather(G + DEM_GEO_N + 1, vk) - v4_load(nb + 4);
        const dem_v4 dz = v4_gather(G + DEM_GEO_N + 2, vk) - v4_load(nb + 8);
        const dem_v4 dn2 = dx * dx + dy * dy + dz * dz;
        t |= m4_bits(dn2 > v4_load(nb + 12));
        const dem_v4 ex = v4_gather(G + DEM_GEO_X, vk) - v4_load(nb + 16);
        const dem_v4 ey = v4_gather(G + DEM_GEO_X + 1, vk) - v4_load(nb + 20);
        const dem_v4 ez = v4_gather(G + DEM_GEO_X + 2, vk) - v4_load(nb + 24);
        const dem_v4 dx2 = ex * ex + ey * ey + ez * ez;
        t |= m4_bits(dx2 > DEM_B4(skin2)) & (4 * b + 4 <= n ? 15 : (1 << (n - 4 * b)) - 1); /* (not the lanes past n) */
        v4_store(&hmove[4 * b], v4_sqrt(dx2) + v4_load(nb + 28) * v4_sqrt(dn2));
    }
    if (t) d->blk[bi].rebuild = 1;
}
