/* Floe contacts with fixed bodies: the bed (triangles binned once in a grid),
 * the side walls, the upstream end, the barrier and the piers
 * (docs/model.md (part 3) "Contacts"). */
#include "dem_force.h"
#include "dem_v4.h"

#include <math.h>
#include <stdlib.h>
#ifdef DEM_BED_CHECK
#include <stdio.h>
#endif

static ij_vec3 tri_closest(const dem_tri *t, ij_vec3 p)
{
    /* Ericson, Real-Time Collision Detection, 5.1.5 */
    ij_vec3 a = t->a, b = t->b, c = t->c;
    ij_vec3 ab = v3_sub(b, a), ac = v3_sub(c, a), ap = v3_sub(p, a);
    double d1 = v3_dot(ab, ap), d2 = v3_dot(ac, ap);
    if (d1 <= 0 && d2 <= 0) return a;
    ij_vec3 bp = v3_sub(p, b);
    double d3 = v3_dot(ab, bp), d4 = v3_dot(ac, bp);
    if (d3 >= 0 && d4 <= d3) return b;
    double vc = d1 * d4 - d3 * d2;
    if (vc <= 0 && d1 >= 0 && d3 <= 0) return v3_axpy(a, d1 / (d1 - d3), ab);
    ij_vec3 cp = v3_sub(p, c);
    double d5 = v3_dot(ab, cp), d6 = v3_dot(ac, cp);
    if (d6 >= 0 && d5 <= d6) return c;
    double vb = d5 * d2 - d1 * d6;
    if (vb <= 0 && d2 >= 0 && d6 <= 0) return v3_axpy(a, d2 / (d2 - d6), ac);
    double va = d3 * d6 - d5 * d4;
    if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0)
        return v3_axpy(b, (d4 - d3) / ((d4 - d3) + (d5 - d6)), v3_sub(c, b));
    double den = 1.0 / (va + vb + vc);
    double v = vb * den, w = vc * den;
    return v3_add(a, v3_add(v3_scale(ab, v), v3_scale(ac, w)));
}

/* ---- planar cells (docs/model.md part 3, "Planar bed") ---------------------------- */

/* Convex polygon in the xy plane (a piece of a cell not yet covered). */
#define PLANE_PV 40
typedef struct {
    int nv;
    double x[PLANE_PV], y[PLANE_PV];
} poly2;

static double poly_area(const poly2 *P)
{
    double a = 0;
    for (int i = 0, j = P->nv - 1; i < P->nv; j = i++) a += P->x[j] * P->y[i] - P->x[i] * P->y[j];
    return 0.5 * a;
}

/* P cut to the closed half-plane a x + b y + c >= 0 (Sutherland-Hodgman).
 * Returns -1 when the piece would have too many vertices. */
static int poly_clip(const poly2 *P, double a, double b, double c, poly2 *out)
{
    out->nv = 0;
    for (int i = 0; i < P->nv; i++) {
        int j = i + 1 < P->nv ? i + 1 : 0;
        double vi = a * P->x[i] + b * P->y[i] + c, vj = a * P->x[j] + b * P->y[j] + c;
        if (out->nv + 2 > PLANE_PV) return -1;
        if (vi >= 0) {
            out->x[out->nv] = P->x[i];
            out->y[out->nv++] = P->y[i];
        }
        if ((vi >= 0) != (vj >= 0)) {
            double t = vi / (vi - vj);
            out->x[out->nv] = P->x[i] + t * (P->x[j] - P->x[i]);
            out->y[out->nv++] = P->y[i] + t * (P->y[j] - P->y[i]);
        }
    }
    return 0;
}

/* Room for twice as many pieces in both lists (at most 8192). */
static int pieces_grow(poly2 **pc, poly2 **pn, int *cap)
{
    if (*cap >= 8192) return -1;
    int c2 = 2 * *cap;
    poly2 *g = realloc(*pc, (size_t)c2 * sizeof *g);
    if (!g) return -1;
    *pc = g;
    g = realloc(*pn, (size_t)c2 * sizeof *g);
    if (!g) return -1;
    *pn = g;
    *cap = c2;
    return 0;
}

/* Is the rectangle [x0, x1] x [y0, y1] covered by the xy projections of the
 * triangles tri[items[0..nit-1]] (coordinates relative to (ox, oy))? The
 * rectangle is cut into convex pieces not inside any triangle so far (each
 * triangle splits a piece into at most 3 pieces outside its 3 edges); it is
 * covered when the pieces left (and those dropped as empty) have a total
 * area <= atol. An edge shared by two triangles gets the same line
 * coefficients with opposite signs in both (computed from its
 * lexicographically lower end), so a shared edge leaves no sliver.
 * Returns 1 covered, 0 not (or too many pieces: not known, treated as not). */
static int rect_covered(const dem *d, const int *items, int nit, double ox, double oy, double x0, double y0,
                        double x1, double y1, double atol)
{
    int cap = 64, np = 1, ok = 0;
    poly2 *pc = malloc((size_t)cap * sizeof *pc), *pn = malloc((size_t)cap * sizeof *pn);
    if (!pc || !pn) goto out;
    pc[0].nv = 4;
    pc[0].x[0] = x0, pc[0].y[0] = y0, pc[0].x[1] = x1, pc[0].y[1] = y0;
    pc[0].x[2] = x1, pc[0].y[2] = y1, pc[0].x[3] = x0, pc[0].y[3] = y1;
    double lost = 0;
    for (int k = 0; k < nit && np > 0; k++) {
        const dem_tri *T = &d->tri[items[k]];
        double vx[3] = {T->a.x - ox, T->b.x - ox, T->c.x - ox}, vy[3] = {T->a.y - oy, T->b.y - oy, T->c.y - oy};
        double cr = (vx[1] - vx[0]) * (vy[2] - vy[0]) - (vy[1] - vy[0]) * (vx[2] - vx[0]);
        if (!(cr != 0)) continue; /* no area: covers nothing */
        if (cr < 0) { /* counter-clockwise */
            double t = vx[1];
            vx[1] = vx[2], vx[2] = t;
            t = vy[1];
            vy[1] = vy[2], vy[2] = t;
        }
        double la[3], lb[3], lc[3]; /* inside (left of the edge): la x + lb y + lc >= 0 */
        for (int e = 0; e < 3; e++) {
            int p = e, q = e + 1 < 3 ? e + 1 : 0;
            int fwd = vx[p] < vx[q] || (vx[p] == vx[q] && vy[p] < vy[q]);
            int lo = fwd ? p : q, hi = fwd ? q : p;
            double a = -(vy[hi] - vy[lo]), b = vx[hi] - vx[lo];
            double c = -(a * vx[lo] + b * vy[lo]);
            double sg = fwd ? 1.0 : -1.0;
            la[e] = sg * a, lb[e] = sg * b, lc[e] = sg * c;
        }
        double tx0 = fmin(vx[0], fmin(vx[1], vx[2])), tx1 = fmax(vx[0], fmax(vx[1], vx[2]));
        double ty0 = fmin(vy[0], fmin(vy[1], vy[2])), ty1 = fmax(vy[0], fmax(vy[1], vy[2]));
        int nn = 0;
        for (int m = 0; m < np; m++) {
            poly2 rest = pc[m], tmp;
            double px0 = INFINITY, px1 = -INFINITY, py0 = INFINITY, py1 = -INFINITY;
            for (int v = 0; v < rest.nv; v++) {
                px0 = fmin(px0, rest.x[v]), px1 = fmax(px1, rest.x[v]);
                py0 = fmin(py0, rest.y[v]), py1 = fmax(py1, rest.y[v]);
            }
            if (px0 >= tx1 || px1 <= tx0 || py0 >= ty1 || py1 <= ty0) { /* apart: kept whole */
                if (nn + 1 > cap && pieces_grow(&pc, &pn, &cap) != 0) goto out;
                pn[nn++] = rest;
                continue;
            }
            for (int e = 0; e < 3 && rest.nv > 0; e++) {
                if (nn + 1 > cap && pieces_grow(&pc, &pn, &cap) != 0) goto out;
                if (poly_clip(&rest, -la[e], -lb[e], -lc[e], &pn[nn]) != 0) goto out;
                double ar = pn[nn].nv >= 3 ? poly_area(&pn[nn]) : 0;
                if (ar > 1e-3 * atol) nn++;
                else lost += fabs(ar);
                if (poly_clip(&rest, la[e], lb[e], lc[e], &tmp) != 0) goto out;
                rest = tmp;
            }
        }
        poly2 *sw = pc;
        pc = pn;
        pn = sw;
        np = nn;
    }
    for (int m = 0; m < np; m++) lost += poly_area(&pc[m]);
    ok = lost <= atol;
out:
    free(pc);
    free(pn);
    return ok;
}

/* Planes of the planar cells. A cell is planar when every triangle listed in
 * it lies within tol of the plane of its largest listed triangle (n.z >=
 * 0.1) and the triangles cover the cell grown by m (the listing reach of a
 * sample): gplane = -2 - (index of its plane in bpl). It gets a plane for
 * floes (gplane = that index >= 0) when every cell a
 * floe centred in it can put a sample in (the cell grown by rmax) is in the
 * grid and lists only triangles within tol of that plane, and these cells
 * are all planar or, when some are not (near the bed's edge), the union of
 * their lists covers the cell grown by rmax + m. */
static int bed_planes_build(dem *d, double m, double rmax)
{
    size_t nc = (size_t)d->gnx * d->gny;
    d->bed_rmax = rmax;
    d->gplane = malloc(nc * sizeof(int));
    int *cpl = malloc(nc * sizeof(int)); /* planar cell: its largest triangle, else -1 */
    long *stamp = malloc((size_t)(d->ntri > 0 ? d->ntri : 1) * sizeof(long)); /* last cell listing a triangle */
    int ucap = 64, *uit = malloc((size_t)ucap * sizeof(int)); /* union of the lists around a cell */
    d->bpl = malloc(nc * sizeof *d->bpl);
    if (!d->gplane || !cpl || !d->bpl || !stamp || !uit) {
        free(cpl);
        free(stamp);
        free(uit);
        return -1;
    }
    for (int t = 0; t < d->ntri; t++) stamp[t] = -1;
    double L = 1.0;
    for (int t = 0; t < d->ntri; t++) {
        const dem_tri *T = &d->tri[t];
        ij_vec3 v[3] = {T->a, T->b, T->c};
        for (int k = 0; k < 3; k++) L = fmax(L, fmax(fabs(v[k].x), fmax(fabs(v[k].y), fabs(v[k].z))));
    }
    const double tol = 1e-12 * L;
    const double atol = 1e-13 * (d->gcs + 2 * m) * (d->gcs + 2 * m);
    for (int ix = 0; ix < d->gnx; ix++)
        for (int iy = 0; iy < d->gny; iy++) {
            size_t c = (size_t)ix * d->gny + iy;
            d->gplane[c] = -1;
            cpl[c] = -1;
            int k0 = d->gstart[c], k1 = d->gstart[c + 1], best = -1;
            double abest = 0;
            for (int k = k0; k < k1; k++) {
                const dem_tri *T = &d->tri[d->gitem[k]];
                double a2 = v3_norm2(v3_cross(T->e0, T->e1));
                if (a2 > abest) abest = a2, best = d->gitem[k];
            }
            if (best < 0 || d->tri[best].n.z < 0.1) continue;
            const dem_tri *B = &d->tri[best];
            int flat = 1;
            for (int k = k0; k < k1 && flat; k++) {
                const dem_tri *T = &d->tri[d->gitem[k]];
                if (fabs(v3_dot(v3_sub(T->a, B->a), B->n)) > tol || fabs(v3_dot(v3_sub(T->b, B->a), B->n)) > tol ||
                    fabs(v3_dot(v3_sub(T->c, B->a), B->n)) > tol)
                    flat = 0;
            }
            if (!flat) continue;
            double ox = d->gx0 + ix * d->gcs, oy = d->gy0 + iy * d->gcs;
            if (rect_covered(d, d->gitem + k0, k1 - k0, ox, oy, -m, -m, d->gcs + m, d->gcs + m, atol))
                cpl[c] = best;
        }
    d->nbpl = 0;
    for (int ix = 0; ix < d->gnx; ix++)
        for (int iy = 0; iy < d->gny; iy++) {
            size_t c = (size_t)ix * d->gny + iy;
            if (cpl[c] < 0) continue;
            const dem_tri *B = &d->tri[cpl[c]];
            double cx0 = d->gx0 + ix * d->gcs, cy0 = d->gy0 + iy * d->gcs, rr = rmax * (1 + 1e-9) + 1e-9;
            int jx0 = (int)floor((cx0 - rr - d->gx0) / d->gcs), jx1 = (int)floor((cx0 + d->gcs + rr - d->gx0) / d->gcs);
            int jy0 = (int)floor((cy0 - rr - d->gy0) / d->gcs), jy1 = (int)floor((cy0 + d->gcs + rr - d->gy0) / d->gcs);
            int ok = !(jx0 < 0 || jy0 < 0 || jx1 >= d->gnx || jy1 >= d->gny), cover = 0, nit = 0;
            for (int jx = jx0; jx <= jx1 && ok; jx++)
                for (int jy = jy0; jy <= jy1 && ok; jy++) {
                    size_t e = (size_t)jx * d->gny + jy;
                    cover |= cpl[e] < 0;
                    for (int k = d->gstart[e]; k < d->gstart[e + 1] && ok; k++) {
                        const int t = d->gitem[k];
                        const dem_tri *T = &d->tri[t];
                        if (fabs(v3_dot(v3_sub(T->a, B->a), B->n)) > tol ||
                            fabs(v3_dot(v3_sub(T->b, B->a), B->n)) > tol ||
                            fabs(v3_dot(v3_sub(T->c, B->a), B->n)) > tol)
                            ok = 0;
                        if (stamp[t] != (long)c) { /* the union of the lists, each triangle once */
                            stamp[t] = (long)c;
                            if (nit == ucap) {
                                int *g = realloc(uit, (size_t)(2 * ucap) * sizeof *g);
                                if (!g) {
                                    ok = 0;
                                    break;
                                }
                                uit = g;
                                ucap *= 2;
                            }
                            uit[nit++] = t;
                        }
                    }
                }
            /* a neighbour cell that is not planar (covered grown by m): the
             * reach of the floe's samples, the cell grown by rr, grown by m,
             * covered by the union of the lists instead (every listed
             * triangle in the plane, as checked above) */
            if (ok && cover) {
                const double g = rr + m, ga = d->gcs + 2 * g;
                ok = rect_covered(d, uit, nit, cx0, cy0, -g, -g, d->gcs + g, d->gcs + g, 1e-13 * ga * ga);
            }
            dem_bed_plane *P = &d->bpl[d->nbpl];
            P->n = B->n;
            P->o = B->a;
            double nxy = sqrt(B->n.x * B->n.x + B->n.y * B->n.y);
            P->hlim = nxy > 0 ? 0.5 * m / nxy : INFINITY;
            if (d->nbpl > 0) { /* neighbours on one plane share an entry */
                const dem_bed_plane *Q = &d->bpl[d->nbpl - 1];
                if (Q->n.x == P->n.x && Q->n.y == P->n.y && Q->n.z == P->n.z && Q->o.x == P->o.x &&
                    Q->o.y == P->o.y && Q->o.z == P->o.z) {
                    d->gplane[c] = ok ? d->nbpl - 1 : -2 - (d->nbpl - 1);
                    continue;
                }
            }
            d->gplane[c] = ok ? d->nbpl : -2 - d->nbpl;
            d->nbpl++;
        }
    if (d->nbpl > 0) { /* keep only what is used (shrinking: cannot fail in practice; kept if it does) */
        dem_bed_plane *g = realloc(d->bpl, (size_t)d->nbpl * sizeof *g);
        if (g) d->bpl = g;
    } else { /* no planar cell (a surveyed bed): nothing reads bpl */
        free(d->bpl);
        d->bpl = NULL;
    }
#ifdef DEM_BED_CHECK
    {
        long ncp = 0, nfp = 0;
        for (size_t c = 0; c < nc; c++) ncp += d->gplane[c] != -1, nfp += d->gplane[c] >= 0;
        fprintf(stderr, "bedplanes: %zu cells, %ld planar, %ld for floes, %d planes\n", nc, ncp, nfp, d->nbpl);
    }
#endif
    free(cpl);
    free(stamp);
    free(uit);
    return 0;
}

/* The plan box of triangle T. */
static void tri_box(const dem_tri *T, double *bx0, double *bx1, double *by0, double *by1)
{
    *bx0 = fmin(T->a.x, fmin(T->b.x, T->c.x));
    *bx1 = fmax(T->a.x, fmax(T->b.x, T->c.x));
    *by0 = fmin(T->a.y, fmin(T->b.y, T->c.y));
    *by1 = fmax(T->a.y, fmax(T->b.y, T->c.y));
}

/* The sample grid (dem_internal.h): sub-cells of gcs / gsub listing, in
 * triangle order, the triangles whose box grown by reach_s meets the
 * sub-cell: the test that made the cells' lists, on a finer grid, so a
 * sub-cell lists a subset of its cell's list holding every triangle within
 * reach_s of any of its points. A sample's nearest bed point within its
 * radius is on such a triangle, so the search over the sub-cell finds the
 * same point (the same triangle first in the same order) whenever the
 * sample can touch; when it cannot, it is apart either way and adds
 * nothing. gsub is gmax (4 in a run: 0.5 m sub-cells), halved while the
 * lists would hold more than 64 entries a triangle on average. */
static int sample_grid_build(dem *d, double reach_s, int gmax)
{
    free(d->sstart), free(d->sitem), free(d->szmax_s);
    d->sstart = d->sitem = NULL;
    d->szmax_s = NULL;
    for (int g = gmax; g >= 1; g /= 2) {
        const double scs = d->gcs / g;
        const int snx = d->gnx * g, sny = d->gny * g;
        const size_t ns = (size_t)snx * sny;
        long long items = 0;
        for (int t = 0; t < d->ntri; t++) {
            const dem_tri *T = &d->tri[t];
            double bx0, bx1, by0, by1;
            tri_box(T, &bx0, &bx1, &by0, &by1);
            long nx = (long)floor((bx1 + reach_s - d->gx0) / scs) - (long)floor((bx0 - reach_s - d->gx0) / scs) + 1;
            long ny = (long)floor((by1 + reach_s - d->gy0) / scs) - (long)floor((by0 - reach_s - d->gy0) / scs) + 1;
            items += (long long)nx * ny;
        }
        if (g > 1 && (items > 64LL * d->ntri || ns > (size_t)1 << 26)) continue;
        d->gsub = g;
        d->snx = snx;
        d->sny = sny;
        d->sinv = 1.0 / scs;
        d->sstart = calloc(ns + 1, sizeof(int));
        d->szmax_s = malloc(ns * sizeof(double));
        if (!d->sstart || !d->szmax_s) return -1;
        for (size_t c = 0; c < ns; c++) d->szmax_s[c] = -INFINITY;
        for (int pass = 0; pass < 2; pass++) {
            int *fill = NULL;
            if (pass == 1) {
                for (size_t c = 0; c < ns; c++) d->sstart[c + 1] += d->sstart[c];
                d->sitem = malloc((size_t)(d->sstart[ns] ? d->sstart[ns] : 1) * sizeof(int));
                fill = calloc(ns, sizeof(int));
                if (!d->sitem || !fill) {
                    free(fill);
                    return -1;
                }
            }
            for (int t = 0; t < d->ntri; t++) {
                const dem_tri *T = &d->tri[t];
                double bx0, bx1, by0, by1;
                tri_box(T, &bx0, &bx1, &by0, &by1);
                double zt = fmax(T->a.z, fmax(T->b.z, T->c.z));
                int ix0 = (int)floor((bx0 - reach_s - d->gx0) / scs), ix1 = (int)floor((bx1 + reach_s - d->gx0) / scs);
                int iy0 = (int)floor((by0 - reach_s - d->gy0) / scs), iy1 = (int)floor((by1 + reach_s - d->gy0) / scs);
                if (ix0 < 0) ix0 = 0;
                if (iy0 < 0) iy0 = 0;
                if (ix1 >= snx) ix1 = snx - 1;
                if (iy1 >= sny) iy1 = sny - 1;
                for (int ix = ix0; ix <= ix1; ix++)
                    for (int iy = iy0; iy <= iy1; iy++) {
                        size_t c = (size_t)ix * sny + iy;
                        if (pass == 0) {
                            d->sstart[c + 1]++;
                            if (zt > d->szmax_s[c]) d->szmax_s[c] = zt;
                        } else {
                            d->sitem[d->sstart[c] + fill[c]++] = t;
                        }
                    }
            }
            free(fill);
        }
        return 0;
    }
    return -1;
}

double dem_bed_sample_grid(dem *d, int g)
{
    if (d->ntri <= 0 || g < 1) return -1;
    if (sample_grid_build(d, d->bed_reach_s, g) != 0) return -1;
    const size_t ns = (size_t)d->snx * d->sny;
    long long cells = 0;
    for (size_t c = 0; c < ns; c++) cells += d->sstart[c + 1] > d->sstart[c];
    return cells ? (double)d->sstart[ns] / (double)cells : 0.0;
}

int dem_bed_build(dem *d, const double *tri, int ntri)
{
    /* box of the pier axes grown by the largest pier radius (the quick
     * reject of the pier loop in dem_floe_walls) */
    d->pier_box[0] = d->pier_box[2] = INFINITY;
    d->pier_box[1] = d->pier_box[3] = -INFINITY;
    /* the bed spring's energy |h|^2 / (2 k_t) as one product (k_n, kt_ratio
     * are set before and not changed) */
    const double kt = lin_kt(d, d->P.kn, 0.0); /* (only the planar bed reads it: linear law) */
    d->bed_ekt = kt > 0 ? 0.5 / kt : 0.0;
    for (int k = 0; k < d->P.npiers; k++) {
        const ij_pier *P = &d->P.piers[k];
        double rp = 0.5 * P->diameter;
        d->pier_box[0] = fmin(d->pier_box[0], P->chainage - rp);
        d->pier_box[1] = fmax(d->pier_box[1], P->chainage + rp);
        d->pier_box[2] = fmin(d->pier_box[2], P->y - rp);
        d->pier_box[3] = fmax(d->pier_box[3], P->y + rp);
    }
    /* the plane walls' positions for dem_floe_walls (infinite: absent):
     * side walls at y_min, y_max without a channel (with one: from the
     * channel at the floe's chainage), the upstream end at the first
     * section when there are several */
    const int flat_walls = !d->ch && d->wall_ymax > d->wall_ymin;
    d->wall_yr = flat_walls ? d->wall_ymin : -INFINITY;
    d->wall_yl = flat_walls ? d->wall_ymax : INFINITY;
    d->wall_xup = d->nsec > 1 ? d->sx[0] : -INFINITY;
    d->walls_general = d->ch != NULL || d->P.npiers > 0;
    d->ntri = ntri;
    d->bed_zmax = -INFINITY;
    d->bed_zreach = -INFINITY; /* bed_zmax + skin */
    if (ntri <= 0) return 0;
    d->tri = malloc((size_t)ntri * sizeof *d->tri);
    if (!d->tri) return -1;
    double x0 = INFINITY, x1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY;
    for (int t = 0; t < ntri; t++) {
        const double *p = tri + 9 * t;
        dem_tri *T = &d->tri[t];
        T->a = v3(p[0], p[1], p[2]);
        T->b = v3(p[3], p[4], p[5]);
        T->c = v3(p[6], p[7], p[8]);
        T->n = v3_unit_or(v3_cross(v3_sub(T->b, T->a), v3_sub(T->c, T->a)), 1e-300, v3(0, 0, 1));
        if (T->n.z < 0) T->n = v3_neg(T->n);
        T->e0 = v3_sub(T->b, T->a);
        T->e1 = v3_sub(T->c, T->a);
        T->d00 = v3_dot(T->e0, T->e0);
        T->d01 = v3_dot(T->e0, T->e1);
        T->d11 = v3_dot(T->e1, T->e1);
        double den = T->d00 * T->d11 - T->d01 * T->d01;
        T->inv = den > 1e-300 * T->d00 * T->d11 ? 1.0 / den : NAN;
        for (int k = 0; k < 3; k++) {
            x0 = fmin(x0, p[3 * k]);
            x1 = fmax(x1, p[3 * k]);
            y0 = fmin(y0, p[3 * k + 1]);
            y1 = fmax(y1, p[3 * k + 1]);
        }
    }
    /* Reach of a sample point: the swept radius (plus skin); for the quick
     * reject of a whole floe: its outer radius. Largest sizes bound both. */
    double rmax = d->P.diameter_max < INFINITY ? 0.5 * d->P.diameter_max
                                               : 0.5 * (d->P.diameter + 4 * d->P.diameter_sd);
    double reach_s = 0.5 * (d->P.thickness + 4 * d->P.thickness_sd) + d->P.skin;
    double reach_f = rmax + d->P.skin;
    /* 2 m cells. (1 m cells list a third fewer triangles on the survey's
     * quads and find the same nearest points, but they change which cells
     * are planar, so the planar shortcut's round-off differs and a chaotic
     * jam ends elsewhere: the suite's equilibrium jam moved by 5 % of its
     * thickness. Kept at the size the suite's figures were measured with.) */
    d->gcs = 2.0;
    d->ginv = 1.0 / d->gcs;
    d->gx0 = x0 - reach_f - d->gcs;
    d->gy0 = y0 - reach_f - d->gcs;
    d->gnx = (int)((x1 - x0 + 2 * reach_f) / d->gcs) + 3;
    d->gny = (int)((y1 - y0 + 2 * reach_f) / d->gcs) + 3;
    size_t nc = (size_t)d->gnx * d->gny;
    d->gstart = calloc(nc + 1, sizeof(int));
    d->gzmax = malloc(nc * sizeof(double));
    d->gzmax_s = malloc(nc * sizeof(double));
    if (!d->gstart || !d->gzmax || !d->gzmax_s) return -1;
    for (size_t c = 0; c < nc; c++) d->gzmax[c] = d->gzmax_s[c] = -INFINITY;
    /* two passes: count, then fill (CSR) */
    for (int pass = 0; pass < 2; pass++) {
        int *fill = NULL;
        if (pass == 1) {
            for (size_t c = 0; c < nc; c++) d->gstart[c + 1] += d->gstart[c];
            d->gitem = malloc((size_t)(d->gstart[nc] ? d->gstart[nc] : 1) * sizeof(int));
            fill = calloc(nc, sizeof(int));
            if (!d->gitem || !fill) return -1;
        }
        for (int t = 0; t < ntri; t++) {
            const dem_tri *T = &d->tri[t];
            double bx0, bx1, by0, by1;
            tri_box(T, &bx0, &bx1, &by0, &by1);
            double zt = fmax(T->a.z, fmax(T->b.z, T->c.z));
            for (int pass2 = 0; pass2 < 2; pass2++) {
                double r = pass2 == 0 ? reach_s : reach_f;
                int ix0 = (int)floor((bx0 - r - d->gx0) / d->gcs), ix1 = (int)floor((bx1 + r - d->gx0) / d->gcs);
                int iy0 = (int)floor((by0 - r - d->gy0) / d->gcs), iy1 = (int)floor((by1 + r - d->gy0) / d->gcs);
                if (ix0 < 0) ix0 = 0;
                if (iy0 < 0) iy0 = 0;
                if (ix1 >= d->gnx) ix1 = d->gnx - 1;
                if (iy1 >= d->gny) iy1 = d->gny - 1;
                for (int ix = ix0; ix <= ix1; ix++)
                    for (int iy = iy0; iy <= iy1; iy++) {
                        size_t c = (size_t)ix * d->gny + iy;
                        if (pass2 == 0) {
                            if (pass == 0) {
                                d->gstart[c + 1]++;
                                if (zt > d->gzmax_s[c]) d->gzmax_s[c] = zt;
                            } else {
                                d->gitem[d->gstart[c] + fill[c]++] = t;
                            }
                        } else if (pass == 0 && zt > d->gzmax[c]) {
                            d->gzmax[c] = zt;
                        }
                    }
            }
        }
        free(fill);
    }
    d->bed_reach_s = reach_s;
    if (sample_grid_build(d, reach_s, 4) != 0) return -1;
    for (size_t c = 0; c < nc; c++) d->bed_zmax = fmax(d->bed_zmax, d->gzmax[c]);
    d->bed_zreach = d->bed_zmax + d->P.skin; /* (the scene's skin: set before, not changed) */
    return bed_planes_build(d, reach_s, rmax);
}

static inline long bed_cell(const dem *d, double x, double y)
{
    /* multiply by the inverse cell size, and truncate only non-negative
     * in-range values (truncation = floor there): no division, no floor()
     * (this runs ~8 times per floe near the bed) */
    double fx = (x - d->gx0) * d->ginv, fy = (y - d->gy0) * d->ginv;
    if (!(fx >= 0 && fy >= 0 && fx < d->gnx && fy < d->gny)) return -1;
    return (long)(int)fx * d->gny + (int)fy;
}

/* The sample grid's sub-cell of (x, y), or -1 outside (bed_cell's way). */
static inline long bed_subcell(const dem *d, double x, double y)
{
    double fx = (x - d->gx0) * d->sinv, fy = (y - d->gy0) * d->sinv;
    if (!(fx >= 0 && fy >= 0 && fx < d->snx && fy < d->sny)) return -1;
    return (long)(int)fx * d->sny + (int)fy;
}

/* Nearest bed point to p among the triangles binned at p (sub-cell c of
 * the sample grid). Returns 0 if none.
 * Pass 1: triangles under which p projects inside (barycentric coordinates
 * from the precomputed Gram matrix): their nearest point is the projection,
 * at the plane distance. Pass 2: Ericson's closest-point test for the
 * others, skipping every triangle whose plane is no closer than the best so
 * far (no point of a triangle is closer than its plane). On a piecewise
 * planar bed pass 1 finds the triangle under p and pass 2 skips all the
 * rest: one barycentric test per listed triangle instead of Ericson's test. */
static inline __attribute__((always_inline)) int bed_nearest_list(const dem *d, const int *start, const int *item, long c,
                                                                   ij_vec3 p, ij_vec3 *q, ij_vec3 *ntri)
{
    double best = INFINITY;
    const int k0 = start[c], k1 = start[c + 1];
    /* plane distances^2 of pass 1, kept for pass 2 (same expression, so the
     * same values: pass 2 need not recompute them); cells listing more
     * triangles than the buffer recompute them */
    double h2[16];
    const int keep = k1 - k0 <= 16;
    for (int k = k0; k < k1; k++) {
        const dem_tri *T = &d->tri[item[k]];
        ij_vec3 ap = v3_sub(p, T->a);
        double hp = v3_dot(ap, T->n);
        if (keep) h2[k - k0] = hp * hp;
        if (hp * hp >= best) continue;
        double d20 = v3_dot(ap, T->e0), d21 = v3_dot(ap, T->e1);
        double bb = (T->d11 * d20 - T->d01 * d21) * T->inv, cc = (T->d00 * d21 - T->d01 * d20) * T->inv;
        if (bb >= 0 && cc >= 0 && bb + cc <= 1) {
            best = hp * hp;
            *q = v3_axpy(p, -hp, T->n);
            *ntri = T->n;
        }
    }
    for (int k = k0; k < k1; k++) {
        const dem_tri *T = &d->tri[item[k]];
        double hp2;
        if (keep) {
            hp2 = h2[k - k0];
        } else {
            double hp = v3_dot(v3_sub(p, T->a), T->n);
            hp2 = hp * hp;
        }
        if (hp2 >= best) continue; /* includes the triangles of pass 1 */
        ij_vec3 cq = tri_closest(T, p);
        double d2 = v3_norm2(v3_sub(p, cq));
        if (d2 < best) {
            best = d2;
            *q = cq;
            *ntri = T->n;
        }
    }
    return best < INFINITY;
}
/* ... in sub-cell c of the sample grid (a sample: what it can touch), or
 * in cell c of the grid (a floe's centre: its nearest point sets the
 * direction of the floe's lowest sample, however far the bed) */
static int bed_nearest_in(const dem *d, long c, ij_vec3 p, ij_vec3 *q, ij_vec3 *ntri)
{
    return bed_nearest_list(d, d->sstart, d->sitem, c, p, q, ntri);
}
static int bed_nearest_cell(const dem *d, long c, ij_vec3 p, ij_vec3 *q, ij_vec3 *ntri)
{
    return bed_nearest_list(d, d->gstart, d->gitem, c, p, q, ntri);
}

/* Plane wall, within reach (wall_contact below decides that): o on the
 * plane, nw its unit normal pointing into the ice side. */
static void plane_contact_near(dem *d, int i, ij_vec3 o, ij_vec3 nw, double mu, ij_vec3 *hist,
                               dem_contact_out *out)
{
    ij_vec3 c = d->x[i];
    double R = d->r1[i], s = d->r2[i];
    ij_vec3 pt[DEM_MAXS], nr[DEM_MAXS];
    double gp[DEM_MAXS];
    int ns = 0;
    {
        ij_vec3 cand[5];
        int nc = 0;
        ij_vec3 u = v3_perp(v3_neg(nw), d->ez[i]);
        double um = v3_norm(u);
        if (um > 1e-6) cand[nc++] = v3_axpy(c, R / um, u);
        cand[nc++] = v3_axpy(c, R, d->ex[i]);
        cand[nc++] = v3_axpy(c, -R, d->ex[i]);
        cand[nc++] = v3_axpy(c, R, d->ey[i]);
        cand[nc++] = v3_axpy(c, -R, d->ey[i]);
        for (int k = 0; k < nc; k++) {
            double dist = v3_dot(v3_sub(cand[k], o), nw);
            gp[ns] = dist - s;
            nr[ns] = nw;
            pt[ns] = v3_axpy(cand[k], -0.5 * (s + dist), nw);
            ns++;
        }
    }
    combine_static(d, ns, pt, nr, gp, c, d->v[i], d->ww[i], d->mass[i], o, mu, hist, out);
}

static inline void add_out(dem_floe_acc *a, const dem_contact_out *o, int kind)
{
    if (!o->touching) return;
    a->fe = v3_add(a->fe, o->f_el);
    a->fd = v3_add(a->fd, o->f_damp);
    a->ft = v3_add(a->ft, o->f_t);
    a->te = v3_add(a->te, o->t_el);
    a->td = v3_add(a->td, o->t_damp);
    a->tt = v3_add(a->tt, o->t_t);
    ij_vec3 F = v3_add(v3_add(o->f_el, o->f_damp), o->f_t);
    ij_vec3 *fk = &a->fk[kind];
    *fk = v3_add(*fk, F);
    a->eel += o->e_el;
    a->eelt += o->e_t;
    if (o->overlap > a->ovl) a->ovl = o->overlap;
}

/* Nearest bed point q (normal nt) of a sample p in cell c: the projection
 * on the cell's plane when the cell is planar and |h| <= hlim (gplane != -1,
 * see bed_planes_build: the projection then lies on the covered part of the
 * cell's triangles, all in the plane), else the triangle search. */
static inline int bed_nearest_at(const dem *d, long c, long sc, ij_vec3 p, ij_vec3 *q, ij_vec3 *nt, int planes)
{
    /* sc < 0: the centre's search, over the cell */
    int g = d->gplane[c];
    if (planes && g != -1) {
        const dem_bed_plane *P = &d->bpl[g >= 0 ? g : -2 - g];
        double h = v3_dot(v3_sub(p, P->o), P->n);
        if (fabs(h) <= P->hlim) {
            *q = v3_axpy(p, -h, P->n);
            *nt = P->n;
            return 1;
        }
    }
    return sc < 0 ? bed_nearest_cell(d, c, p, q, nt) : bed_nearest_in(d, sc, p, q, nt);
}

/* Floe i against the bed, each sample against its nearest bed point (any
 * bed: bed_nearest_at; planes = 0: every sample by the triangle search,
 * for the validation build); cell: the cell of its centre. */
__attribute__((noinline)) static void bed_search_contact(dem *d, int i, long cell, dem_contact_out *o, int planes)
{
    ij_vec3 c = d->x[i], n = d->ez[i];
    double R = d->r1[i], s = d->r2[i];
    ij_vec3 pt[DEM_MAXS], nr[DEM_MAXS];
    double gp[DEM_MAXS];
    ij_vec3 cand[DEM_MAXS];
    int nc = 0;
    cand[nc++] = c;
    for (int k = 0; k < 6; k++)
        cand[nc++] = v3_axpy(v3_axpy(c, R * d->rim6_cos[k], d->ex[i]), R * d->rim6_sin[k], d->ey[i]);
    ij_vec3 q0 = c, n0 = n;
    /* the centre is also sample 0 below: its nearest bed point is
     * found once and reused there (same call, same result) */
    const long sc0 = bed_subcell(d, c.x, c.y);
    const int have0 = bed_nearest_at(d, cell, -1, c, &q0, &n0, planes);
    if (have0) {
        ij_vec3 u = v3_perp(v3_neg(n0), n);
        double um = v3_norm(u);
        if (um > 1e-3) cand[nc++] = v3_axpy(c, R / um, u);
    }
    int ns = 0;
    for (int k = 0; k < nc; k++) {
        ij_vec3 q = q0, nt = n0;
        /* a sample higher than R2 above every bed point within reach of its
         * sub-cell cannot touch: a touching bed point q has |q - p| <= R2, so
         * its (x, y) lies in the sub-cell grown by R2 <= reach_s and q.z >=
         * p.z - R2 > szmax_s (the highest vertex of the triangles listed
         * there). A sample so skipped is apart, and an apart sample adds
         * nothing in combine_static: the same bits as without the test. */
        long ck = k == 0 ? cell : bed_cell(d, cand[k].x, cand[k].y);
        long sk = k == 0 ? sc0 : bed_subcell(d, cand[k].x, cand[k].y);
        if (ck < 0 || sk < 0 || cand[k].z - s > d->szmax_s[sk]) continue;
        if (k == 0) {
            if (!have0) continue;
            q = q0;
            nt = n0;
        } else if (!bed_nearest_at(d, ck, sk, cand[k], &q, &nt, planes)) {
            continue;
        }
        ij_vec3 r = v3_sub(cand[k], q);
        double dist = v3_norm(r);
        ij_vec3 nn;
        if (v3_dot(r, nt) < 0) { /* below the bed surface */
            dist = -dist;
            nn = nt;
        } else {
            nn = dist > 1e-12 ? v3_scale(r, 1.0 / dist) : nt;
        }
        gp[ns] = dist - s;
        nr[ns] = nn;
        pt[ns] = v3_scale(v3_add(q, v3_axpy(cand[k], -s, nn)), 0.5);
        ns++;
    }
    combine_static(d, ns, pt, nr, gp, c, d->v[i], d->ww[i], d->mass[i], c, d->P.mu_bed, &d->hbed[i], o);
}

/* 4-lane vectors (dem_v4.h) for the samples of bed_plane_contact (one lane
 * a sample; each lane the same IEEE operation as the scalar code) and for
 * the vec3 of plane_finish. The helpers are macros and vectors are passed
 * by pointer. */
#define BED_B4(x) DEM_B4(x)
/* max(x, 0) per lane (0 for NaN) */
#define BED_POS(x) v4_pos(x)
/* sum of the lanes */
#define BED_HSUM(x) v4_hsum(x)
/* largest lane of x and y */
#define BED_HMAX2(x, y)                                                                                   \
    __extension__({                                                                                       \
        const dem_v4 x_ = (x), y_ = (y);                                                                  \
        const dem_v4 t_ = v4_sel(x_ > y_, x_, y_);                                                        \
        const double a_ = t_[0] > t_[2] ? t_[0] : t_[2], b_ = t_[1] > t_[3] ? t_[1] : t_[3];              \
        a_ > b_ ? a_ : b_;                                                                                \
    })

/* vec3 as a 4-lane vector (x, y, z, .) for plane_finish: the same IEEE
 * operation per component as ij_vec.h, so the same bits (dot products
 * summed (x + y) + z as v3_dot). Lane 3 is never read back: the products,
 * sums and BED_CROSS keep it apart from lanes 0-2. BED_LD3 from memory, lane
 * 3 zero; p an lvalue. */
#define BED_LD3(p) v4_load3(&(p).x)
#define BED_S3(p, v)                                                                                      \
    do {                                                                                                  \
        const dem_v4 s_ = (v);                                                                            \
        (p).x = s_[0];                                                                                    \
        (p).y = s_[1];                                                                                    \
        (p).z = s_[2];                                                                                    \
    } while (0)
#define BED_DOT(a, b)                                                                                     \
    __extension__({                                                                                       \
        const dem_v4 m_ = (a) * (b);                                                                      \
        (m_[0] + m_[1]) + m_[2];                                                                          \
    })
#define BED_CROSS(a, b)                                                                                   \
    __extension__({                                                                                       \
        const dem_v4 a_ = (a), b_ = (b);                                                                  \
        v4_yzx(a_) * v4_zxy(b_) - v4_zxy(a_) * v4_yzx(b_);                                                \
    })

/* The end of the planar force law (plane_law, plane_closed: the linear
 * law's specialisation, dem_law_linear.h): from the
 * sums over the samples (S = sum del; in 4-lane vectors U = (D2, D2a, D2b,
 * D3): D2 = sum del^2, D2a, D2b = sum del^2 (a, b), D3 = sum del^3; W = (Q,
 * Qa, Qb, Qh): Q = sum del max(q, 0), Qa, Qb = the same times (a, b), Qh =
 * times (R2 - del); X = (wtot, Xa, Xb, Xn): the tangential point's
 * weights), the largest overlap dmax > 0 and c_n: the record o as
 * bed_plane_contact says (o not NULL) and what add_out adds of it to a
 * (a not NULL); the tangential spring hbed[i] by the law of dem_tangential
 * (dem_force.h), written out with the vec3 as 4-lane vectors. */
static inline __attribute__((always_inline)) void plane_finish(dem *d, int i, const ij_vec3 *Np, double S,
                                                               const dem_v4 *Up, const dem_v4 *Wp,
                                                               const dem_v4 *Xp, double dmax, double cn,
                                                               dem_contact_out *o, dem_floe_acc *a)
{
    const dem_v4 N = BED_LD3(*Np), ex = BED_LD3(d->ex[i]), ey = BED_LD3(d->ey[i]);
    const double R = d->r1[i], s = d->r2[i], kn = d->P.kn, mu = d->P.mu_bed;
    const double ct = lin_ct(d, cn, dmax);
    const double iS = 1.0 / S;
    /* lanes: M = k_n (D2, D2a, D2b, D3) / S = (Fe, Ae, Be, 2 e_el),
     * Wq = (Q, Qa, Qb, .) / S, Dd = Wq - M = (Fd, Ad, Bd, .): per lane the
     * operations of the scalar form (kn * D2 * iS, Qa * iS - Ae, ...) */
    const dem_v4 M = (*Up * BED_B4(kn)) * BED_B4(iS), Wq = *Wp * BED_B4(iS), Dd = Wq - M;
    const double Nsum = Wq[0], e_el = LIN_EFAC * M[3];
    const dem_v4 f_el = N * M[0], f_damp = N * Dd[0];
    const dem_v4 RM = M * BED_B4(R), RD = Dd * BED_B4(R); /* R Ae, R Be; R Ad, R Bd */
    const dem_v4 t_el = BED_CROSS(ex * RM[1] + ey * RM[2], N);
    const dem_v4 t_damp = BED_CROSS(ex * RD[1] + ey * RD[2], N);
    /* force-weighted point - centre: R (a ex + b ey) - (R2 + h)/2 N, weighted
     * (X = wtot, Xa, Xb, Xn: RX = (R Xa, R Xb, Xn) / wtot in lanes 1-3) */
    const double iw = 1.0 / (*Xp)[0];
    const dem_v4 RX = (*Xp * (dem_v4){R, R, R, 1.0}) * BED_B4(iw);
    const dem_v4 r = (ex * RX[1] + ey * RX[2]) + N * (-0.5 * (s + RX[3]));

    /* tangential spring at the point, normal N (dem_tangential: the law of the pairs) */
    const double kt = lin_kt(d, kn, dmax), dt = d->dt, cap = mu * Nsum;
    const dem_v4 vrel = BED_LD3(d->v[i]) + BED_CROSS(BED_LD3(d->ww[i]), r);
    const dem_v4 vt = vrel + N * (-BED_DOT(vrel, N));
    dem_v4 h = BED_LD3(d->hbed[i]);
    const double hm2 = BED_DOT(h, h), hn = BED_DOT(h, N);
    /* rotate the stored spring into the current tangent plane, keeping its
     * length (nothing to do when it lies in the plane, hn = 0: h - 0 N
     * scaled by sqrt(hm2 / hm2) = 1 is h; on one plane the spring stays
     * there) */
    if (!(hn == 0.0 && hm2 > 1e-300)) {
        const dem_v4 hp = h + N * (-hn);
        const double hpm2 = BED_DOT(hp, hp);
        h = hpm2 > 1e-300 ? hp * sqrt(hm2 / hpm2) : BED_B4(0.0);
    }
    h = h + vt * (-kt * dt);
    dem_v4 F;
    double h2 = BED_DOT(h, h);
    if (h2 > cap * cap) { /* sliding: Coulomb */
        h = h * (cap / sqrt(h2));
        F = h;
        h2 = BED_DOT(h, h);
    } else { /* (h kept: its |h|^2 is h2, dem_tangential's v3_norm2(h) below) */
        F = h + vt * (-ct);
        const double F2 = BED_DOT(F, F);
        if (F2 > cap * cap && F2 > 0) F = F * (cap / sqrt(F2));
    }
    BED_S3(d->hbed[i], h);
    const double e_t = h2 * d->bed_ekt; /* h2 / (2 k_t): (an energy only: no force reads it) */
    const dem_v4 t_t = BED_CROSS(r, F);
    if (o) {
        o->touching = 1;
        o->overlap = dmax;
        BED_S3(o->f_el, f_el);
        BED_S3(o->f_damp, f_damp);
        BED_S3(o->f_t, F);
        BED_S3(o->t_el, t_el);
        BED_S3(o->t_damp, t_damp);
        BED_S3(o->t_t, t_t);
        BED_S3(o->point, BED_LD3(d->x[i]) + r);
        o->e_el = e_el;
        o->e_t = e_t;
    }
    if (a) { /* add_out of the record */
        BED_S3(a->fe, BED_LD3(a->fe) + f_el);
        BED_S3(a->fd, BED_LD3(a->fd) + f_damp);
        BED_S3(a->ft, BED_LD3(a->ft) + F);
        BED_S3(a->te, BED_LD3(a->te) + t_el);
        BED_S3(a->td, BED_LD3(a->td) + t_damp);
        BED_S3(a->tt, BED_LD3(a->tt) + t_t);
        ij_vec3 *fk = &a->fk[DEM_F_BED];
        BED_S3(*fk, BED_LD3(*fk) + ((f_el + f_damp) + F));
        a->eel += e_el;
        a->eelt += e_t;
        if (dmax > a->ovl) a->ovl = dmax;
    }
}

/* The force law of bed_plane_contact on samples that share the normal N: a
 * specialisation of the linear law (dem_law_linear.h: k_n factored out of
 * the sums), used only with ice.contact.law: linear (bed_plane_contact and
 * bed_cells_contact decline for another law: then the search, whose
 * combine_static takes the law's forces);
 * overlaps del0 (the centre and the rim points at 0, 60, 120 deg), del1
 * (180, 240, 300 deg and the lowest rim point (ua, ub), lane 3); a lane
 * with overlap <= 0 adds exact zeros. Fills the record as
 * bed_plane_contact says; returns 1. */
static inline __attribute__((always_inline)) int plane_law(dem *d, int i, ij_vec3 N, const dem_v4 *del0,
                                                           const dem_v4 *del1, double ua, double ub,
                                                           dem_contact_out *o)
{
    const ij_vec3 ex = d->ex[i], ey = d->ey[i];
    const double R = d->r1[i], s = d->r2[i], s3 = 0.86602540378443865;
    const dem_v4 A0 = {0.0, 1.0, 0.5, -0.5}, B0 = {0.0, 0.0, s3, s3};
    const dem_v4 A1 = {-1.0, -0.5, 0.5, ua}, B1 = {0.0, -s3, -s3, ub};
    const dem_v4 dl0 = BED_POS(*del0), dl1 = BED_POS(*del1);
    const double dmax = BED_HMAX2(dl0, dl1);
    if (!(dmax > 0)) {
        dem_contact_apart(&d->hbed[i], o);
        return 1;
    }
    /* force law: with S = sum del, sample s's spring is w k_n del = k_n
     * del^2 / S and its total normal force w (k_n del + c_n vapp) = del q / S
     * (q = k_n del + c_n vapp), or 0 when q < 0 (no tension): the sums below
     * are over del^2 and del max(q, 0) and are divided by S once */
    const ij_vec3 va = d->v[i], wa = d->ww[i];
    double kn, cn;
    lin_pair(d, d->mass[i], &kn, &cn);
    const double vn = v3_dot(va, N);
    const ij_vec3 nw = v3_cross(N, wa);
    const double pa = R * v3_dot(ex, nw), pb = R * v3_dot(ey, nw);
    /* approach speeds vn + a pa + b pb, times c_n; q = k_n dl - c_n vapp */
    const dem_v4 q0 = BED_B4(kn) * dl0 - BED_B4(cn) * (BED_B4(vn) + (A0 * BED_B4(pa) + B0 * BED_B4(pb)));
    const dem_v4 q1 = BED_B4(kn) * dl1 - BED_B4(cn) * (BED_B4(vn) + (A1 * BED_B4(pa) + B1 * BED_B4(pb)));
    const dem_v4 d20 = dl0 * dl0, d21 = dl1 * dl1;
    const dem_v4 f0 = dl0 * BED_POS(q0), f1 = dl1 * BED_POS(q1); /* del max(q, 0) */
    const double S = BED_HSUM(dl0 + dl1), D2 = BED_HSUM(d20 + d21), D3 = BED_HSUM(d20 * dl0 + d21 * dl1);
    const double D2a = BED_HSUM(d20 * A0 + d21 * A1), D2b = BED_HSUM(d20 * B0 + d21 * B1);
    const double Q = BED_HSUM(f0 + f1), Qa = BED_HSUM(f0 * A0 + f1 * A1), Qb = BED_HSUM(f0 * B0 + f1 * B1);
    const double Qh = BED_HSUM(f0 * (BED_B4(s) - dl0) + f1 * (BED_B4(s) - dl1));
    /* tangential point weights: F_s; when every touching sample is at
     * F_s = 0 (Q = 0), the overlaps del_s instead (the touching samples'
     * overlap-weighted mean point) */
    double wtot = Q, Xa = Qa, Xb = Qb, Xn = Qh;
    if (!(Q > 0)) {
        wtot = S;
        Xa = BED_HSUM(dl0 * A0 + dl1 * A1);
        Xb = BED_HSUM(dl0 * B0 + dl1 * B1);
        Xn = BED_HSUM(dl0 * (BED_B4(s) - dl0) + dl1 * (BED_B4(s) - dl1));
    }
    const dem_v4 U = {D2, D2a, D2b, D3}, W = {Q, Qa, Qb, Qh}, X = {wtot, Xa, Xb, Xn};
    plane_finish(d, i, &N, S, &U, &W, &X, dmax, cn, o, NULL);
    return 1;
}

/* The planar law in closed form (docs/model.md part 3, "Planar bed"), a
 * specialisation of the linear law (the hexagon's sums are polynomials only
 * because the force is linear in the overlap; used only with the linear
 * law, as plane_law), for
 * the common resting floe: every sample touching (sc > rho: the overlap
 * sc - t, t = a ax + b ay, is >= sc - rho on the rim) and every hexagon
 * sample pushing (q = q0 - (a qx + b qy) > 0 on the rim: q0 > |(qx, qy)|).
 * Over the centre and the 6 rim points sum a = sum b = sum ab = 0,
 * sum a^2 = sum b^2 = 3 and every sum of a cubic in (a, b) is 0, so the
 * hexagon's sums are polynomials in sc, ax, ay, q0, qx, qy; the lowest
 * point (ua, ub) = -(ax, ay)/rho, overlap sc + rho, is added as one sample
 * when the floe is tilted (low: rho > 1e-3 R; else it is no sample). The
 * same sums as plane_law up to round-off. Returns 0, having changed
 * nothing, when a condition fails (then plane_law). */
static inline __attribute__((always_inline)) int plane_closed(dem *d, int i, const ij_vec3 *Np, double sc,
                                                              double ax, double ay, double rho, int low,
                                                              dem_contact_out *o, dem_floe_acc *a)
{
    if (!(sc > rho)) return 0;
    /* (the vec3 as 4-lane vectors: the operations of v3_cross and v3_dot per
     * lane, the same bits, with fewer registers) */
    const dem_v4 N = BED_LD3(*Np), ex = BED_LD3(d->ex[i]), ey = BED_LD3(d->ey[i]);
    const double R = d->r1[i], s = d->r2[i];
    double kn, cn;
    lin_pair(d, d->mass[i], &kn, &cn);
    const dem_v4 nw = BED_CROSS(N, BED_LD3(d->ww[i]));
    const double pa = R * BED_DOT(ex, nw), pb = R * BED_DOT(ey, nw);
    /* q at (a, b): k_n (sc - a ax - b ay) - c_n (vn + a pa + b pb) */
    const double q0 = kn * sc - cn * BED_DOT(BED_LD3(d->v[i]), N), qx = kn * ax + cn * pa, qy = kn * ay + cn * pb;
    if (!(q0 > 0 && q0 * q0 > qx * qx + qy * qy)) return 0;
    /* the hexagon (centre + 6 rim points): with P = ax qx + ay qy,
     * sum del = 7 sc, sum del^2 = 7 sc^2 + 3 rho^2, sum del^3 = sc (7 sc^2 + 9 rho^2),
     * sum del^2 (a, b) = -6 sc (ax, ay), sum del q = 7 sc q0 + 3 P,
     * sum del q (a, b) = -3 (sc (qx, qy) + q0 (ax, ay)),
     * sum del^2 q = q0 sum del^2 + 6 sc P */
    const double r2 = ax * ax + ay * ay, P = ax * qx + ay * qy;
    const double D2h = 7 * sc * sc + 3 * r2, Qh6 = 7 * sc * q0 + 3 * P;
    /* the lowest point (tilted): overlap d7 = sc + rho (the largest),
     * q7 = k_n d7 - c_n (vn + ua pa + ub pb); untilted: no such sample, and
     * the largest overlap is at the rim point lowest along N, sc + max |t| */
    /* the sums in two 4-lane vectors, U = (D2, D2a, D2b, D3) and W = (Q,
     * Qa, Qb, Qh) (short-lived: not ten scalars live up to plane_finish) */
    const double c6 = -6 * sc;
    double S = 7 * sc, dmax;
    dem_v4 U = {D2h, c6 * ax, c6 * ay, sc * (7 * sc * sc + 9 * r2)};
    dem_v4 W = {Qh6, -3 * (sc * qx + q0 * ax), -3 * (sc * qy + q0 * ay), s * Qh6 - (q0 * D2h + 6 * sc * P)};
    if (low) {
        const double irho = 1.0 / rho, ua = -ax * irho, ub = -ay * irho; /* (ua, ub) = -(ax, ay)/rho */
        const double d7 = sc + rho, d72 = d7 * d7;
        const double q7 = q0 + kn * rho - cn * (ua * pa + ub * pb), f7 = q7 > 0 ? d7 * q7 : 0.0;
        S += d7;
        /* D2 += d72, D2a += d72 ua, D2b += d72 ub, D3 += d72 d7 (d72 1 = d72);
         * Q += f7, Qa += f7 ua, Qb += f7 ub, Qh += f7 (R2 - d7) */
        U = U + BED_B4(d72) * (dem_v4){1.0, ua, ub, d7};
        W = W + BED_B4(f7) * (dem_v4){1.0, ua, ub, s - d7};
        dmax = d7;
    } else {
        const double s3 = 0.86602540378443865, t1 = 0.5 * ax + s3 * ay, t2 = 0.5 * ax - s3 * ay;
        const double m1 = fabs(ax), m2 = fabs(t1), m3 = fabs(t2), m12 = m1 > m2 ? m1 : m2;
        dmax = sc + (m12 > m3 ? m12 : m3);
    }
    plane_finish(d, i, Np, S, &U, &W, &W, dmax, cn, o, a);
    return 1;
}

/* Floe i over a planar stretch of bed P (its centre's cell has a plane for
 * floes and R1 <= bed_rmax): the samples of bed_search_contact, each one's
 * nearest bed point its projection on the plane, and the force law of
 * combine_impl (dem_force.h) for samples that share one normal, both
 * written in the floe's frame (docs/model.md part 3, "Planar bed").
 * A sample is x = c + R (a ex + b ey) (centre a = b = 0, the 6 rim points
 * at 60 deg, the rim point lowest along N); its height above the plane is
 * h = hc + R (a ex.N + b ey.N), its overlap R2 - h, its normal N, its point
 * x - (R2 + h)/2 N (the middle of the overlap). With one normal: forces
 * F N, torques R (A ex + B ey) x N with A = sum f a, B = sum f b (the N
 * part of the lever arm gives no torque), normal velocities
 * v.N + R (a ex + b ey).(N x w), force-weighted normal N. Same forces,
 * torques and energies as combine_static on the same samples up to
 * round-off, without the per-sample vectors. Fills what add_out reads and
 * the point (not b's torques: b is fixed) and returns 1: by plane_closed
 * when it applies, else (vec = 1) by the 4-lane sums of plane_law; with
 * vec = 0 it returns 2 instead of taking plane_law (the caller takes
 * bed_plane_vec, out of line). Returns 0, having changed nothing, when a
 * sample could project beyond the checked stretch (|h| > hlim): the caller
 * searches instead. Inline into floe_bed (itself out of line, so
 * dem_floe_walls keeps its small prologue), where its record can stay in
 * registers up to add_out. */
static inline __attribute__((always_inline)) int bed_plane_contact(dem *d, int i, const dem_bed_plane *P,
                                                                   dem_contact_out *o, dem_floe_acc *a,
                                                                   const int vec)
{
    if (!DEM_LAW_IS_LINEAR(d)) return 0; /* (a specialisation of the linear law: else the search) */
    const dem_v4 N4 = BED_LD3(P->n), ex4 = BED_LD3(d->ex[i]), ey4 = BED_LD3(d->ey[i]);
    const double R = d->r1[i], s = d->r2[i];
    const double hc = BED_DOT(BED_LD3(d->x[i]) - BED_LD3(P->o), N4); /* v3_dot(v3_sub(c, P->o), N) */
    const double ax = R * BED_DOT(ex4, N4), ay = R * BED_DOT(ey4, N4);
    /* every sample is at |h| <= |hc| + R |(a ex + b ey).N| <= |hc| + sqrt(ax^2 + ay^2) (<= |hc| + R) */
    const double rho = sqrt(ax * ax + ay * ay);
    if (!(fabs(hc) + R <= P->hlim) && !(fabs(hc) + rho <= P->hlim)) return 0;
    /* the samples (a, b) and their overlaps R2 - h, h = hc + a ax + b ay,
     * in two 4-lane vectors: the centre and the 6 rim points at 60 deg
     * (cos, sin = +-1, 0 and +-1/2, +-sqrt(3)/2), and the rim point lowest
     * along N, (a, b) = -(ax, ay)/rho (the in-plane direction of -N: its
     * height hc - rho), when the floe is tilted against the plane by more
     * than 1e-3 (rho > 1e-3 R); else that lane stays apart. A sample apart
     * (overlap <= 0) gets dl = 0 and adds exact zeros to every sum below. */
    const double s3 = 0.86602540378443865, sc = s - hc;
    const int low = rho > 1e-3 * R;
    if (plane_closed(d, i, &P->n, sc, ax, ay, rho, low, o, a)) return 1;
    if (!vec) return 2;
    const double irho = low ? 1.0 / rho : 0.0, ua = -ax * irho, ub = -ay * irho;
    const dem_v4 A0 = {0.0, 1.0, 0.5, -0.5}, B0 = {0.0, 0.0, s3, s3};
    const dem_v4 A1 = {-1.0, -0.5, 0.5, ua}, B1 = {0.0, -s3, -s3, ub};
    dem_v4 del0 = BED_B4(sc) - (A0 * BED_B4(ax) + B0 * BED_B4(ay));
    dem_v4 del1 = BED_B4(sc) - (A1 * BED_B4(ax) + B1 * BED_B4(ay));
    del1[3] = low ? sc + rho : -1.0;
    return plane_law(d, i, P->n, &del0, &del1, ua, ub, o);
}

/* Floe i centred in a planar cell (plane P) whose floe neighbourhood is not
 * all one plane (near the bed's edge, at banks, or R1 > bed_rmax): each
 * sample of bed_search_contact is checked in its own cell. When every
 * sample lies in the grid, in a planar cell whose plane has P's normal N
 * (bit for bit) and within that plane's hlim, each sample's nearest bed
 * point is its projection on its cell's plane (as bed_nearest_at finds it),
 * all touching samples share the normal N, and the planar force law
 * applies (the search gives the same to round-off; a sample the search
 * skips as out of reach, z - R2 > gzmax, is above its plane by more than
 * R2, so it adds nothing here either). A sample in a cell that is not
 * planar is accepted only when the search skips it that way (it is then
 * apart here too). Returns 0, having changed nothing,
 * when a sample fails a test: the caller searches. Heights per sample
 * h = (c - o_k).N + a ax + b ay, o_k the point of the sample's plane (the
 * planes of one normal through coplanar triangles differ by round-off). */
__attribute__((noinline)) static int bed_cells_contact(dem *d, int i, const dem_bed_plane *P, dem_contact_out *o)
{
    if (!DEM_LAW_IS_LINEAR(d)) return 0; /* (plane_law: the linear law's specialisation) */
    const ij_vec3 c = d->x[i], ex = d->ex[i], ey = d->ey[i], N = P->n;
    const double R = d->r1[i], s = d->r2[i], s3 = 0.86602540378443865;
    const double ax = R * v3_dot(ex, N), ay = R * v3_dot(ey, N), rho = sqrt(ax * ax + ay * ay);
    const int low = rho > 1e-3 * R;
    const double irho = low ? 1.0 / rho : 0.0, ua = -ax * irho, ub = -ay * irho;
    const double sa[8] = {0.0, 1.0, 0.5, -0.5, -1.0, -0.5, 0.5, ua}, sb[8] = {0.0, 0.0, s3, s3, 0.0, -s3, -s3, ub};
    double del[8];
    del[7] = -1.0; /* no lowest point: apart */
    for (int k = 0; k < 7 + low; k++) {
        const double px = c.x + R * (sa[k] * ex.x + sb[k] * ey.x), py = c.y + R * (sa[k] * ex.y + sb[k] * ey.y);
        const long ck = bed_cell(d, px, py);
        if (ck < 0) return 0;
        const int g = d->gplane[ck];
        if (g == -1) { /* not planar: only when the search skips it as out of reach */
            if (!(c.z + R * (sa[k] * ex.z + sb[k] * ey.z) - s > d->gzmax[ck])) return 0;
            del[k] = -1.0;
            continue;
        }
        const dem_bed_plane *Q = &d->bpl[g >= 0 ? g : -2 - g];
        if (!(Q->n.x == N.x && Q->n.y == N.y && Q->n.z == N.z)) return 0;
        const double h = v3_dot(v3_sub(c, Q->o), N) + (sa[k] * ax + sb[k] * ay);
        if (!(fabs(h) <= Q->hlim)) return 0;
        del[k] = s - h;
    }
    const dem_v4 del0 = {del[0], del[1], del[2], del[3]}, del1 = {del[4], del[5], del[6], del[7]};
    return plane_law(d, i, N, &del0, &del1, ua, ub, o);
}

/* Plane wall (side wall, upstream end, barrier) at distance dist (along
 * its normal nw, from o on the plane to the floe centre): out of reach of
 * the floe's outer radius it touches nothing (nearly every floe, every
 * wall: the test is inlined, the sampling is not). dist is the value the
 * dot product with the axis-aligned normal gives. */
static inline void wall_contact(dem *d, int i, double dist, double rout, ij_vec3 o, ij_vec3 nw, double mu,
                                ij_vec3 *hist, int kind, dem_floe_acc *a)
{
    if (!(dist < rout)) {
        *hist = v3(0, 0, 0);
        return;
    }
    dem_contact_out out;
    plane_contact_near(d, i, o, nw, mu, hist, &out);
    add_out(a, &out, kind);
}

#ifdef DEM_BED_CHECK
/* Validation build (-DDEM_BED_CHECK): every bed contact is also evaluated
 * with every sample by the triangle search; they must agree to round-off: overlap
 * within 1e-10 m, forces within 1e-7 |F| + k_n 1e-12 m, torques within that
 * times 2 R_out, energies within 1e-7 E + k_n (delta + 1e-12 m) 1e-12 m (F,
 * E, delta: the contact's force, energy, overlap). Aborts on a mismatch. */
static void bed_check(const dem *d, int i, const dem_contact_out *a, const dem_contact_out *b, ij_vec3 ha, ij_vec3 hb)
{
    if (a->touching != b->touching) {
        fprintf(stderr, "bed check: floe %d touching %d (plane) vs %d (search)\n", i, a->touching, b->touching);
        abort();
    }
    if (!a->touching) return;
    double F = 1e-7 * (v3_norm(a->f_el) + v3_norm(a->f_damp) + v3_norm(a->f_t)) + d->P.kn * 1e-12;
    double E = 1e-7 * (a->e_el + a->e_t) + d->P.kn * 1e-12 * (a->overlap + 1e-12);
    double df = fmax(v3_norm(v3_sub(a->f_el, b->f_el)),
                     fmax(v3_norm(v3_sub(a->f_damp, b->f_damp)), v3_norm(v3_sub(a->f_t, b->f_t))));
    double dm = fmax(v3_norm(v3_sub(a->t_el, b->t_el)),
                     fmax(v3_norm(v3_sub(a->t_damp, b->t_damp)), v3_norm(v3_sub(a->t_t, b->t_t))));
    double de = fmax(fabs(a->e_el - b->e_el), fabs(a->e_t - b->e_t));
    if (!(fabs(a->overlap - b->overlap) <= 1e-10 && df <= F && dm <= 2 * d->rout[i] * F && de <= E &&
          v3_norm(v3_sub(ha, hb)) <= F)) {
        fprintf(stderr, "bed check: floe %d: overlap %.17g vs %.17g, |dF| %g, |dT| %g, |dE| %g (tolerances %g, %g)\n", i,
                a->overlap, b->overlap, df, dm, de, F, E);
        abort();
    }
}
#endif

/* The four planes acting on floe i when it is within reach of one (out of
 * line, as the piers): distances of its centre to them, y of the side walls */
__attribute__((noinline)) static void floe_walls_near(dem *d, int i, double dwr, double dwl, double dup,
                                                      double dbar, double yr, double yl, dem_floe_acc *a)
{
    const ij_vec3 c = d->x[i];
    const double rout = d->rout[i];
    wall_contact(d, i, dwr, rout, v3(c.x, yr, c.z), v3(0, 1, 0), d->P.mu_bed, &d->hwr[i], DEM_F_BED, a);
    wall_contact(d, i, dwl, rout, v3(c.x, yl, c.z), v3(0, -1, 0), d->P.mu_bed, &d->hwl[i], DEM_F_BED, a);
    wall_contact(d, i, dup, rout, v3(d->sx[0], c.y, c.z), v3(1, 0, 0), d->P.mu_bed, &d->hup[i], DEM_F_BED, a);
    wall_contact(d, i, dbar, rout, v3(d->P.barrier_chainage, c.y, c.z), v3(-1, 0, 0), d->P.mu_barrier,
                 &d->hbar[i], DEM_F_BARRIER, a);
}

/* Piers acting on floe i (dem_floe_walls; out of line: the pier loop's
 * registers and arrays would otherwise cost every floe a larger prologue) */
__attribute__((noinline)) static void floe_piers(dem *d, int i, dem_floe_acc *a)
{
    ij_vec3 c = d->x[i], n = d->ez[i];
    double R = d->r1[i], s = d->r2[i];
    const double rout = d->rout[i];
    dem_contact_out o;
    for (int s2 = 0; s2 < DEM_NPSLOT; s2++) d->pslot_f[(size_t)i * DEM_NPSLOT + s2] = v3(0, 0, 0);
    {
        /* out of reach of the box of all piers (grown by the largest pier
         * radius): out of reach of every pier (each pier's test below
         * fails: |dx| or |dy| > rout + rp + skin), its slots are released */
        double g = rout + d->P.skin;
        if (c.x < d->pier_box[0] - g || c.x > d->pier_box[1] + g || c.y < d->pier_box[2] - g ||
            c.y > d->pier_box[3] + g) {
            for (int s2 = 0; s2 < DEM_NPSLOT; s2++) {
                size_t si = (size_t)i * DEM_NPSLOT + s2;
                if (d->pslot_k[si] >= 0) {
                    d->pslot_k[si] = -1;
                    d->pslot_h[si] = v3(0, 0, 0);
                }
            }
            return;
        }
    }
    for (int k = 0; k < d->P.npiers; k++) {
        const ij_pier *P = &d->P.piers[k];
        double rp = 0.5 * P->diameter;
        double dx = P->chainage - c.x, dy = P->y - c.y;
        int slot = -1;
        for (int s2 = 0; s2 < DEM_NPSLOT; s2++)
            if (d->pslot_k[(size_t)i * DEM_NPSLOT + s2] == k) slot = s2;
        if (dx * dx + dy * dy > (d->rout[i] + rp + d->P.skin) * (d->rout[i] + rp + d->P.skin)) {
            if (slot >= 0) {
                d->pslot_k[(size_t)i * DEM_NPSLOT + slot] = -1;
                d->pslot_h[(size_t)i * DEM_NPSLOT + slot] = v3(0, 0, 0);
            }
            continue;
        }
        if (slot < 0)
            for (int s2 = 0; s2 < DEM_NPSLOT; s2++)
                if (d->pslot_k[(size_t)i * DEM_NPSLOT + s2] < 0) {
                    slot = s2;
                    break;
                }
        if (slot < 0) continue; /* more piers than slots within reach: cannot happen for
                                   spacing > floe diameter; documented */
        size_t si = (size_t)i * DEM_NPSLOT + slot;
        d->pslot_k[si] = k;
        double zbase = d->pier_zbase[k], ztop = zbase + P->height;
        ij_vec3 cand[2];
        int nc = 0;
        ij_vec3 u = v3_perp(v3(dx, dy, 0), n);
        double um = v3_norm(u);
        if (um > 1e-6) cand[nc++] = v3_axpy(c, R / um, u);
        cand[nc++] = disk_closest(c, n, R, v3(P->chainage, P->y, c.z));
        ij_vec3 pt[2], nr[2];
        double gp[2];
        for (int m = 0; m < nc; m++) {
            ij_vec3 p = cand[m];
            ij_vec3 qa = v3(P->chainage, P->y, fmin(fmax(p.z, zbase), ztop));
            ij_vec3 r = v3_sub(p, qa);
            double dist = v3_norm(r);
            ij_vec3 nn = dist > 1e-12 ? v3_scale(r, 1.0 / dist) : v3(-1, 0, 0);
            gp[m] = dist - rp - s;
            nr[m] = nn;
            pt[m] = v3_scale(v3_add(v3_axpy(qa, rp, nn), v3_axpy(p, -s, nn)), 0.5);
        }
        combine_static(d, nc, pt, nr, gp, c, d->v[i], d->ww[i], d->mass[i], c, d->P.mu_pier,
                       &d->pslot_h[si], &o);
        add_out(a, &o, DEM_F_PIERS);
        if (o.touching) {
            d->pslot_f[si] = v3_add(v3_add(o.f_el, o.f_damp), o.f_t);
            d->pslot_x[si] = o.point;
        } else {
            d->pslot_k[si] = -1;
            d->pslot_h[si] = v3(0, 0, 0);
        }
    }
}

/* bed_plane_contact when its closed form declines (a sample apart or not
 * pushing: out of line, so that the common path keeps its record in
 * registers), added to a */
#ifndef DEM_BED_CHECK
__attribute__((noinline)) static void bed_plane_vec(dem *d, int i, const dem_bed_plane *P, dem_floe_acc *a)
{
    dem_contact_out o = {0}; /* (rare: zeroed for the compiler's flow analysis) */
    if (bed_plane_contact(d, i, P, &o, NULL, 1)) add_out(a, &o, DEM_F_BED); /* 1: the caller checked hlim */
}
#endif

/* floe_bed's other paths (and every path in the validation build): the
 * cells of the samples, the search; cell: the centre's (in the grid, the
 * floe within reach of its gzmax), pl its gplane */
__attribute__((noinline)) static void floe_bed_other(dem *d, int i, long cell, int pl, dem_floe_acc *a)
{
    dem_contact_out o;
#ifdef DEM_BED_CHECK
    ij_vec3 h0 = d->hbed[i];
    dem_contact_out o2;
    bed_search_contact(d, i, cell, &o2, 0);
    ij_vec3 h2 = d->hbed[i];
    d->hbed[i] = h0;
    const int plane_in_chain = 1; /* one record for all paths, for bed_check */
#else
    const int plane_in_chain = 0; /* (floe_bed_plane took the plane) */
#endif
    if (!(plane_in_chain && pl >= 0 && d->r1[i] <= d->bed_rmax && bed_plane_contact(d, i, &d->bpl[pl], &o, NULL, 1)) &&
        !(pl != -1 && bed_cells_contact(d, i, &d->bpl[pl >= 0 ? pl : -2 - pl], &o)))
        bed_search_contact(d, i, cell, &o, 1);
#ifdef DEM_BED_CHECK
    bed_check(d, i, &o, &o2, d->hbed[i], h2);
#endif
    add_out(a, &o, DEM_F_BED);
}

#ifndef DEM_BED_CHECK
/* floe_bed on a plane for floes: bed_plane_contact inline, its record in
 * registers (its address is not passed on), in a function of its own
 * without the other paths' record and calls (the frame they need), and
 * ending in tail calls: bed_plane_vec when the closed form declines,
 * floe_bed_other when the plane does */
__attribute__((noinline)) static void floe_bed_plane(dem *d, int i, long cell, int pl, dem_floe_acc *a)
{
    const int r = bed_plane_contact(d, i, &d->bpl[pl], NULL, a, 0);
    if (r == 1) return; /* added to a */
    if (r == 2) {
        bed_plane_vec(d, i, &d->bpl[pl], a);
        return;
    }
    floe_bed_other(d, i, cell, pl, a);
}
#endif

/* The bed acting on floe i, its lowest point at zlow within reach of
 * bed_zmax (out of line: the contact record and the calls stay out of the
 * common path of dem_floe_walls): a plane for floes by floe_bed_plane; a
 * planar cell: its samples' cells checked (bed_cells_contact); else, or
 * when these decline, the search (floe_bed_other) */
__attribute__((noinline)) static void floe_bed(dem *d, int i, double zlow, dem_floe_acc *a)
{
    const ij_vec3 c = d->x[i];
    long cell = bed_cell(d, c.x, c.y);
    if (!(cell >= 0 && zlow <= d->gzmax[cell] + d->P.skin)) {
        d->hbed[i] = v3(0, 0, 0);
        return;
    }
    int pl = d->gplane[cell];
#ifndef DEM_BED_CHECK
    if (pl >= 0 && d->r1[i] <= d->bed_rmax) {
        floe_bed_plane(d, i, cell, pl, a);
        return;
    }
#endif
    floe_bed_other(d, i, cell, pl, a);
}

/* Bed, side walls, barrier and piers acting on floe i, every case
 * (dem_floe_walls below takes the common one itself) */
__attribute__((noinline)) static void floe_walls_all(dem *d, int i, dem_floe_acc *a)
{
    const ij_vec3 c = d->x[i];

    /* bed: out of reach of the highest bed point within reach of any cell
     * (bed_zmax, -inf without a bed), out of reach of its own cell's
     * (gzmax[cell] <= bed_zmax): most floes stop at this first test */
    {
        const double nz = d->ez[i].z, q1 = 1.0 - nz * nz; /* q1 > 0 ? q1 : 0: fmax(0, q1) without libm */
        const double ext = d->r1[i] * sqrt(q1 > 0 ? q1 : 0.0) + d->r2[i], zlow = c.z - ext;
        a->zext = ext; /* for dem_fluid */
        if (zlow <= d->bed_zreach) floe_bed(d, i, zlow, a); /* bed_zmax + skin */
        else d->hbed[i] = v3(0, 0, 0);
    }

    /* side walls: vertical "glass walls" at the bank tops; the upstream end
     * of the reach: a wall at the first section; the barrier. Distances of
     * the centre to each plane (absent: infinite, from the infinite bounds
     * set by dem_bed_build; their springs are zero and stay zero); nearly
     * every floe is out of reach of all four, and then only their springs
     * are reset */
    const double rout = d->rout[i];
    double yr = d->wall_yr, yl = d->wall_yl;
    if (d->ch) {
        int k;
        double w;
        ij_channel_locate(d->ch, c.x, &k, &w);
        const int np = d->ch->np;
        yr = (1 - w) * d->ch->py[(size_t)k * np] + w * d->ch->py[(size_t)(k + 1) * np];
        yl = (1 - w) * d->ch->py[(size_t)k * np + np - 1] + w * d->ch->py[(size_t)(k + 1) * np + np - 1];
    }
    const double dwr = c.y - yr, dwl = yl - c.y, dup = c.x - d->wall_xup;
    const double dbar = d->wall_xbar - c.x; /* barrier_on ? chainage - c.x : inf (inf - c.x = inf) */
    if (!(dwr < rout) && !(dwl < rout) && !(dup < rout) && !(dbar < rout)) {
        if (d->wnear[i]) { /* (else they are zero already) */
            const ij_vec3 z = v3(0, 0, 0); /* four stores each (not a chain: no reloads) */
            d->hwr[i] = z;
            d->hwl[i] = z;
            d->hup[i] = z;
            d->hbar[i] = z;
            d->wnear[i] = 0;
        }
    } else {
        floe_walls_near(d, i, dwr, dwl, dup, dbar, yr, yl, a);
        d->wnear[i] = 1;
    }

    /* piers: vertical cylinders, core disk to axis minus (R2 + pier radius).
     * pslot_f is read only for slots in use (pslot_k >= 0), and with no
     * piers no slot is ever in use */
    if (d->P.npiers > 0) floe_piers(d, i, a);
}

/* Bed, side walls, barrier and piers acting on floe i (writes only floe i;
 * and a->zext, the floe's half height, which dem_fluid reads next).
 * The common case, no channel, no piers and out of reach of the four plane
 * walls, without calls but the bed's (last: a tail call), so it needs no
 * frame; the rest by floe_walls_all, the same sequence (results the same
 * bits either way: the walls out of reach only reset their springs, and
 * only when wnear[i] says they may be nonzero: a spring is set only
 * within reach, by floe_walls_near, which sets wnear[i]; floes start
 * with zero springs and wnear[i] = 0). */
void dem_floe_walls(dem *d, int i, dem_floe_acc *a)
{
    if (d->walls_general) { /* a channel or piers */
        floe_walls_all(d, i, a);
        return;
    }
    const ij_vec3 c = d->x[i];
    const double rout = d->rout[i];
    const double dwr = c.y - d->wall_yr, dwl = d->wall_yl - c.y, dup = c.x - d->wall_xup;
    const double dbar = d->wall_xbar - c.x; /* barrier_on ? chainage - c.x : inf (inf - c.x = inf) */
    /* out of reach of all four (floe_walls_all's test) when their least
     * distance is (minsd each: a NaN distance may drop out of the minimum,
     * and floe_walls_all counts it out of reach too; dwr and dwl are NaN
     * together, as are dup and dbar) */
    const double m01 = dwr < dwl ? dwr : dwl, m23 = dup < dbar ? dup : dbar, dmin = m01 < m23 ? m01 : m23;
    if (!(dmin >= rout) || d->wnear[i]) {
        floe_walls_all(d, i, a); /* (wnear: it resets the springs) */
        return;
    }
    /* bed: as in floe_walls_all */
    const double nz = d->ez[i].z, q1 = 1.0 - nz * nz;
    const double ext = d->r1[i] * sqrt(q1 > 0 ? q1 : 0.0) + d->r2[i], zlow = c.z - ext;
    a->zext = ext;
    if (zlow <= d->bed_zreach) floe_bed(d, i, zlow, a); /* bed_zmax + skin */
    else d->hbed[i] = v3(0, 0, 0);
}

/* Bed elevation under (x, y) from the binned triangles (pier bases). 0 if none. */
int dem_bed_height(const dem *d, double x, double y, double *z)
{
    if (d->ntri <= 0) return 0;
    long c = bed_cell(d, x, y);
    if (c < 0) return 0;
    for (int k = d->gstart[c]; k < d->gstart[c + 1]; k++) {
        const dem_tri *T = &d->tri[d->gitem[k]];
        /* barycentric coordinates in the xy projection */
        double x1 = T->a.x, y1 = T->a.y, x2 = T->b.x, y2 = T->b.y, x3 = T->c.x, y3 = T->c.y;
        double det = (y2 - y3) * (x1 - x3) + (x3 - x2) * (y1 - y3);
        if (fabs(det) < 1e-300) continue;
        double l1 = ((y2 - y3) * (x - x3) + (x3 - x2) * (y - y3)) / det;
        double l2 = ((y3 - y1) * (x - x3) + (x1 - x3) * (y - y3)) / det;
        double l3 = 1 - l1 - l2;
        if (l1 >= -1e-12 && l2 >= -1e-12 && l3 >= -1e-12) {
            *z = l1 * T->a.z + l2 * T->b.z + l3 * T->c.z;
            return 1;
        }
    }
    return 0;
}
