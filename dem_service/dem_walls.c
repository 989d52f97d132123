/* Floe contacts with fixed bodies: the bed (triangles binned once in a grid),
 * the side walls, the upstream end, the barrier and the piers
 * (docs/model.md (part 3) "Contacts"). */
#include "dem_force.h"

#include <math.h>
#include <stdlib.h>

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

int dem_bed_build(dem *d, const double *tri, int ntri)
{
    d->ntri = ntri;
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
    d->gcs = 2.0;
    d->ginv = 1.0 / d->gcs;
    d->gx0 = x0 - reach_f - d->gcs;
    d->gy0 = y0 - reach_f - d->gcs;
    d->gnx = (int)((x1 - x0 + 2 * reach_f) / d->gcs) + 3;
    d->gny = (int)((y1 - y0 + 2 * reach_f) / d->gcs) + 3;
    size_t nc = (size_t)d->gnx * d->gny;
    d->gstart = calloc(nc + 1, sizeof(int));
    d->gzmax = malloc(nc * sizeof(double));
    if (!d->gstart || !d->gzmax) return -1;
    for (size_t c = 0; c < nc; c++) d->gzmax[c] = -INFINITY;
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
            double bx0 = fmin(T->a.x, fmin(T->b.x, T->c.x)), bx1 = fmax(T->a.x, fmax(T->b.x, T->c.x));
            double by0 = fmin(T->a.y, fmin(T->b.y, T->c.y)), by1 = fmax(T->a.y, fmax(T->b.y, T->c.y));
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
                            if (pass == 0) d->gstart[c + 1]++;
                            else d->gitem[d->gstart[c] + fill[c]++] = t;
                        } else if (pass == 0 && zt > d->gzmax[c]) {
                            d->gzmax[c] = zt;
                        }
                    }
            }
        }
        free(fill);
    }
    return 0;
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

/* Nearest bed point to p among the triangles binned at p. Returns 0 if none.
 * Pass 1: triangles under which p projects inside (barycentric coordinates
 * from the precomputed Gram matrix): their nearest point is the projection,
 * at the plane distance. Pass 2: Ericson's closest-point test for the
 * others, skipping every triangle whose plane is no closer than the best so
 * far (no point of a triangle is closer than its plane). On a piecewise
 * planar bed pass 1 finds the triangle under p and pass 2 skips all the
 * rest: one barycentric test per listed triangle instead of Ericson's test. */
static int bed_nearest_in(const dem *d, long c, ij_vec3 p, ij_vec3 *q, ij_vec3 *ntri)
{
    double best = INFINITY;
    const int k0 = d->gstart[c], k1 = d->gstart[c + 1];
    /* plane distances^2 of pass 1, kept for pass 2 (same expression, so the
     * same values: pass 2 need not recompute them); cells listing more
     * triangles than the buffer recompute them */
    double h2[16];
    const int keep = k1 - k0 <= 16;
    for (int k = k0; k < k1; k++) {
        const dem_tri *T = &d->tri[d->gitem[k]];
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
        const dem_tri *T = &d->tri[d->gitem[k]];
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

/* bed_nearest_in for the cell of p (callers that have the cell call the
 * former directly: one cell computation less per sample) */
static int bed_nearest(const dem *d, ij_vec3 p, ij_vec3 *q, ij_vec3 *ntri)
{
    long c = bed_cell(d, p.x, p.y);
    if (c < 0) return 0;
    return bed_nearest_in(d, c, p, q, ntri);
}

/* Plane wall, within reach (plane_contact below decides that): o on the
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

/* Plane wall: the reach test inlined in the caller (4 walls per floe per
 * step, nearly all out of reach: the call with two vectors by value cost
 * more than the test), the samples out of line. Same test as before, same
 * results. */
static inline void plane_contact(dem *d, int i, ij_vec3 o, ij_vec3 nw, double mu, ij_vec3 *hist,
                                 dem_contact_out *out)
{
    if (!(v3_dot(v3_sub(d->x[i], o), nw) < d->rout[i])) {
        /* out of reach (nearly every floe, every wall): what dem_combine
         * does with no sample, without the call */
        *hist = v3(0, 0, 0);
        out->touching = 0;
        out->overlap = 0;
        out->e_el = out->e_t = 0;
        return;
    }
    plane_contact_near(d, i, o, nw, mu, hist, out);
}

static void add_out(dem *d, int i, const dem_contact_out *o, int kind)
{
    if (!o->touching) return;
    d->fe[i] = v3_add(d->fe[i], o->f_el);
    d->fd[i] = v3_add(d->fd[i], o->f_damp);
    d->ft[i] = v3_add(d->ft[i], o->f_t);
    d->te[i] = v3_add(d->te[i], o->t_el);
    d->td[i] = v3_add(d->td[i], o->t_damp);
    d->tt[i] = v3_add(d->tt[i], o->t_t);
    ij_vec3 F = v3_add(v3_add(o->f_el, o->f_damp), o->f_t);
    ij_vec3 *fk = &d->fk[(size_t)i * DEM_F_NKIND + kind];
    *fk = v3_add(*fk, F);
    d->eel[i] += o->e_el;
    d->eelt[i] += o->e_t;
    if (o->overlap > d->ovl[i]) d->ovl[i] = o->overlap;
}

/* Bed, side walls, barrier and piers acting on floe i (writes only floe i). */
void dem_floe_walls(dem *d, int i)
{
    ij_vec3 c = d->x[i], n = d->ez[i];
    double R = d->r1[i], s = d->r2[i];
    dem_contact_out o;

    /* bed */
    if (d->ntri > 0) {
        long cell = bed_cell(d, c.x, c.y);
        double q1 = 1.0 - n.z * n.z; /* q1 > 0 ? q1 : 0: fmax(0, q1) without the libm call */
        double zlow = c.z - (R * sqrt(q1 > 0 ? q1 : 0.0) + s);
        if (cell >= 0 && zlow <= d->gzmax[cell] + d->P.skin) {
            ij_vec3 pt[DEM_MAXS], nr[DEM_MAXS];
            double gp[DEM_MAXS];
            ij_vec3 cand[DEM_MAXS];
            int nc = 0;
            cand[nc++] = c;
            for (int k = 0; k < 6; k++)
                cand[nc++] = v3_axpy(v3_axpy(c, R * d->rim6_cos[k], d->ex[i]), R * d->rim6_sin[k], d->ey[i]);
            ij_vec3 q0, n0;
            /* the centre is also sample 0 below: its nearest bed point is
             * found once and reused there (same call, same result) */
            const int have0 = bed_nearest(d, c, &q0, &n0);
            if (have0) {
                ij_vec3 u = v3_perp(v3_neg(n0), n);
                double um = v3_norm(u);
                if (um > 1e-3) cand[nc++] = v3_axpy(c, R / um, u);
            }
            int ns = 0;
            for (int k = 0; k < nc; k++) {
                ij_vec3 q, nt;
                /* a sample higher than R2 above every bed point within reach of its
                 * cell cannot touch (gzmax covers the cell grown by a floe radius) */
                long ck = bed_cell(d, cand[k].x, cand[k].y);
                if (ck < 0 || cand[k].z - s > d->gzmax[ck]) continue;
                if (k == 0) {
                    if (!have0) continue;
                    q = q0;
                    nt = n0;
                } else if (!bed_nearest_in(d, ck, cand[k], &q, &nt)) {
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
            combine_static(d, ns, pt, nr, gp, c, d->v[i], d->ww[i], d->mass[i], c, d->P.mu_bed,
                           &d->hbed[i], &o);
            add_out(d, i, &o, DEM_F_BED);
        } else {
            d->hbed[i] = v3(0, 0, 0);
        }
    }

    /* side walls: vertical "glass walls" at the bank tops */
    double yr, yl;
    int walls = 0;
    if (d->ch) {
        int k;
        double w;
        ij_channel_locate(d->ch, c.x, &k, &w);
        const int np = d->ch->np;
        yr = (1 - w) * d->ch->py[(size_t)k * np] + w * d->ch->py[(size_t)(k + 1) * np];
        yl = (1 - w) * d->ch->py[(size_t)k * np + np - 1] + w * d->ch->py[(size_t)(k + 1) * np + np - 1];
        walls = 1;
    } else if (d->wall_ymax > d->wall_ymin) {
        yr = d->wall_ymin;
        yl = d->wall_ymax;
        walls = 1;
    }
    if (walls) {
        plane_contact(d, i, v3(c.x, yr, c.z), v3(0, 1, 0), d->P.mu_bed, &d->hwr[i], &o);
        add_out(d, i, &o, DEM_F_BED);
        plane_contact(d, i, v3(c.x, yl, c.z), v3(0, -1, 0), d->P.mu_bed, &d->hwl[i], &o);
        add_out(d, i, &o, DEM_F_BED);
    }

    /* upstream end of the reach: a wall at the first section */
    if (d->nsec > 1) {
        plane_contact(d, i, v3(d->sx[0], c.y, c.z), v3(1, 0, 0), d->P.mu_bed, &d->hup[i], &o);
        add_out(d, i, &o, DEM_F_BED);
    }

    /* barrier */
    if (d->barrier_on) {
        plane_contact(d, i, v3(d->P.barrier_chainage, c.y, c.z), v3(-1, 0, 0), d->P.mu_barrier,
                      &d->hbar[i], &o);
        add_out(d, i, &o, DEM_F_BARRIER);
    } else {
        d->hbar[i] = v3(0, 0, 0);
    }

    /* piers: vertical cylinders, core disk to axis minus (R2 + pier radius) */
    for (int s2 = 0; s2 < DEM_NPSLOT; s2++) d->pslot_f[(size_t)i * DEM_NPSLOT + s2] = v3(0, 0, 0);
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
        add_out(d, i, &o, DEM_F_PIERS);
        if (o.touching) {
            d->pslot_f[si] = v3_add(v3_add(o.f_el, o.f_damp), o.f_t);
            d->pslot_x[si] = o.point;
        } else {
            d->pslot_k[si] = -1;
            d->pslot_h[si] = v3(0, 0, 0);
        }
    }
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
