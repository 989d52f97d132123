/* The contact force law shared by the floe-floe pairs (dem_contact.c) and the
 * fixed bodies (dem_walls.c): docs/model.md (part 3) "Force laws". */
#ifndef DEM_FORCE_H
#define DEM_FORCE_H

#include "dem_internal.h"

#include <math.h>

static inline ij_vec3 disk_closest(ij_vec3 c, ij_vec3 n, double R, ij_vec3 p)
{
    ij_vec3 d = v3_perp(v3_sub(p, c), n);
    double r2 = v3_norm2(d);
    if (r2 > R * R) d = v3_scale(d, R / sqrt(r2));
    return v3_add(c, d);
}

/* Combine samples into one contact: normal spring + dashpot per sample,
 * weighted by delta_s / sum(delta); one tangential spring with history and a
 * Coulomb cap at the force-weighted contact point. b may be static (mb = INF). */
/* The body, inlined into dem_combine (any b) and combine_static (b fixed:
 * vb = wb = 0, mb = INF: bed, walls, barrier, piers). For a fixed b the
 * velocity of b's point, 0 + 0 x rb, is +0 in every component (rb finite),
 * and v - (+0) = v exactly, so skipping it gives the same bits. */
static inline __attribute__((always_inline)) void
combine_impl(const dem *d, int ns, const ij_vec3 *pt, const ij_vec3 *nrm, const double *gap, ij_vec3 ca,
             ij_vec3 va, ij_vec3 wa, double ma, ij_vec3 cb, ij_vec3 vb, ij_vec3 wb, double mb, double mu,
             ij_vec3 *hist, dem_contact_out *o, const int bstatic)
{
    const ij_vec3 zero = v3(0, 0, 0);
    double S = 0, dmax = 0;
    for (int s = 0; s < ns; s++)
        if (gap[s] < 0) {
            S += -gap[s];
            if (-gap[s] > dmax) dmax = -gap[s];
        }
    if (!(S > 0)) { /* apart: readers look at `touching` first, the rest is left as is */
        *hist = zero;
        o->touching = 0;
        o->overlap = 0;
        o->e_el = o->e_t = 0;
        return;
    }
    /* sums in locals: as far as the compiler knows, o may alias the sample
     * arrays, so every update through o would be a load and a store */
    ij_vec3 f_el = zero, f_damp = zero, t_el = zero, t_damp = zero;
    double e_el = 0;
    const double kn = d->P.kn, kt = d->P.kn * d->P.kt_ratio, dt = d->dt;
    double meff = isinf(mb) ? ma : ma * mb / (ma + mb);
    double cn = 2.0 * d->zeta * sqrt(meff * kn);
    double ct = cn * d->sqrt_kt_ratio; /* 2 zeta sqrt(meff kt) */
    double N = 0, wtot = 0;
    ij_vec3 xbar = zero, nbar = zero;
    for (int s = 0; s < ns; s++) {
        if (!(gap[s] < 0)) continue;
        double del = -gap[s], w = del / S;
        ij_vec3 x = pt[s], n = nrm[s];
        ij_vec3 ra = v3_sub(x, ca);
        ij_vec3 vrel = v3_add(va, v3_cross(wa, ra));
        if (!bstatic) vrel = v3_sub(vrel, v3_add(vb, v3_cross(wb, v3_sub(x, cb))));
        double vapp = -v3_dot(vrel, n);
        double fe = w * kn * del, fdmp = w * cn * vapp;
        if (fe + fdmp < 0) fdmp = -fe; /* no tension */
        /* both forces act along n at x: one lever arm ra x n for both torques;
         * b's torques follow from the totals below */
        ij_vec3 rn = v3_cross(ra, n);
        f_el = v3_axpy(f_el, fe, n);
        f_damp = v3_axpy(f_damp, fdmp, n);
        t_el = v3_axpy(t_el, fe, rn);
        t_damp = v3_axpy(t_damp, fdmp, rn);
        e_el += 0.5 * w * kn * del * del;
        double F = fe + fdmp;
        /* weights of the tangential point: the sample's force share (its
         * overlap share, tiny, when every sample is unloading at F = 0) */
        double wt = F > 0 ? F : 1e-30 * w;
        N += F;
        wtot += wt;
        xbar = v3_axpy(xbar, wt, x);
        nbar = v3_axpy(nbar, wt, n);
    }
    o->touching = 1;
    o->overlap = dmax;
    o->f_el = f_el;
    o->f_damp = f_damp;
    o->t_el = t_el;
    o->t_damp = t_damp;
    o->e_el = e_el;
    o->e_t = 0;
    /* torques on b about cb from -F at the same points:
     * -sum (x - cb) x F = -(sum (x - ca) x F + (ca - cb) x sum F) */
    ij_vec3 dcab = v3_sub(ca, cb);
    o->tb_el = v3_neg(v3_add(t_el, v3_cross(dcab, f_el)));
    o->tb_damp = v3_neg(v3_add(t_damp, v3_cross(dcab, f_damp)));
    ij_vec3 n = v3_unit_or(nbar, 1e-300, nrm[0]);
    ij_vec3 x = v3_scale(xbar, 1.0 / wtot);
    o->point = x;

    /* tangential spring at x, normal n */
    ij_vec3 ra = v3_sub(x, ca), rb = v3_sub(x, cb);
    ij_vec3 vrel = v3_add(va, v3_cross(wa, ra));
    if (!bstatic) vrel = v3_sub(vrel, v3_add(vb, v3_cross(wb, rb)));
    ij_vec3 vt = v3_perp(vrel, n);
    ij_vec3 h = *hist;
    double hm2 = v3_norm2(h);
    ij_vec3 hp = v3_perp(h, n);
    double hpm2 = v3_norm2(hp);
    /* rotate the stored spring into the current tangent plane, keeping its length */
    h = hpm2 > 1e-300 ? v3_scale(hp, sqrt(hm2 / hpm2)) : v3(0, 0, 0);
    h = v3_axpy(h, -kt * dt, vt);
    double cap = mu * N;
    ij_vec3 F;
    double h2 = v3_norm2(h);
    if (h2 > cap * cap) { /* sliding: Coulomb */
        h = v3_scale(h, cap / sqrt(h2));
        F = h;
    } else {
        F = v3_axpy(h, -ct, vt);
        double F2 = v3_norm2(F);
        if (F2 > cap * cap && F2 > 0) F = v3_scale(F, cap / sqrt(F2));
    }
    *hist = h;
    if (kt > 0) o->e_t = 0.5 * v3_norm2(h) / kt;
    o->f_t = F;
    o->t_t = v3_cross(ra, F);
    o->tb_t = v3_neg(v3_cross(rb, F));
}

/* dem_combine against a fixed body b (zero velocity, infinite mass) */
static inline void combine_static(const dem *d, int ns, const ij_vec3 *pt, const ij_vec3 *nrm,
                                  const double *gap, ij_vec3 ca, ij_vec3 va, ij_vec3 wa, double ma,
                                  ij_vec3 cb, double mu, ij_vec3 *hist, dem_contact_out *o)
{
    const ij_vec3 z = v3(0, 0, 0);
    combine_impl(d, ns, pt, nrm, gap, ca, va, wa, ma, cb, z, z, INFINITY, mu, hist, o, 1);
}

#endif
