/* Contact geometry and force laws (docs/model.md (part 3) "Contacts").
 *
 * Every contact is a small manifold: a few sample points on the core disk of
 * floe a, each with a signed gap (core-to-surface distance minus the swept
 * radii) and a normal pointing from the other body towards a. A single
 * closest point jumps when two flat faces touch (stacked floes, a floe lying
 * on the bed); several samples whose forces are weighted by their share of
 * the overlap give a continuous force with the right limits: one touching
 * sample -> k_n delta, n equal samples -> k_n delta in total. */
#include "dem_force.h"

#include <math.h>
#include <stdlib.h>

void dem_combine(const dem *d, int ns, const ij_vec3 *pt, const ij_vec3 *nrm, const double *gap,
                 ij_vec3 ca, ij_vec3 va, ij_vec3 wa, double ma, ij_vec3 cb, ij_vec3 vb, ij_vec3 wb,
                 double mb, double mu, ij_vec3 *hist, dem_contact_out *o)
{
    combine_impl(d, ns, pt, nrm, gap, ca, va, wa, ma, cb, vb, wb, mb, mu, hist, o, 0);
}

/* Floe-floe: core disk to core disk minus (R2a + R2b), sampled (see top).
 * Returns o->touching; pairs found apart before the force law leave *o as it
 * was (only the flag returned and *hist = 0 are written: most listed pairs
 * are apart, and their 270-byte records then stay out of the cache). */
int dem_pair_contact(const dem *d, int i, int j, ij_vec3 *hist, dem_contact_out *o)
{
    const dem_geo *gi = &d->geo[i], *gj = &d->geo[j];
    ij_vec3 ca = gi->x, cb = gj->x, na = gi->n, nb = gj->n;
    double Ra = gi->r1, Rb = gj->r1, sa = gi->r2, sb = gj->r2;
    ij_vec3 dab = v3_sub(cb, ca);
    double reach = gi->rout + gj->rout;
    ij_vec3 pa[DEM_MAXS], pb[DEM_MAXS];
    int ns = 0;
    if (v3_norm2(dab) >= reach * reach) { /* bounding spheres apart */
        *hist = v3(0, 0, 0);
        return 0; /* apart: the record is not touched (readers check the flag) */
    }
    /* Pairs that pass the sphere test but are apart by an exact lower bound
     * of the core-disk distance (dem_disk_dist2_lower): the projections
     * below would reach the same verdict, at several times the cost. In the
     * jam this rejects half the pairs that pass the sphere test (floes a
     * layer apart, in-layer neighbours just out of reach). The 1e-9 margin
     * (far above round-off) leaves borderline pairs to the full test. */
    if (dem_disk_dist2_lower(dab, na, nb, Ra, Rb) > (sa + sb) * (sa + sb) * (1.0 + 1e-9)) {
        *hist = v3(0, 0, 0);
        return 0; /* apart: the record is not touched (readers check the flag) */
    }
    {
        /* The closest pair of the two core disks, by alternating projections
         * (convex sets: converges to the closest points) started from A's rim
         * point towards B's centre, where edge-to-edge contacts already are.
         * At the closest pair the force k delta n is the exact gradient of the
         * contact energy (envelope theorem), so the contact is conservative;
         * a rim point only "towards the other centre" is not, once floes tilt
         * or raft (this was the dominant energy-balance error). */
        /* Near-parallel floes whose projections overlap (stacked): the face
         * contact has no unique closest pair and the projections would only
         * creep along the faces; there the lens points and the rim points
         * nearest the other plane carry the contact, and pair 0 gets one
         * iteration. */
        double cab = v3_dot(na, nb);
        int lens = 0;
        ij_vec3 lm = na, ld2 = dab; /* mean normal and dab across it (reused for the lens points) */
        if (fabs(cab) > 0.9) {
            lm = v3_unit_or(v3_axpy(na, cab > 0 ? 1.0 : -1.0, nb), 1e-12, na);
            ld2 = v3_perp(dab, lm);
            lens = v3_norm2(ld2) < (Ra + Rb) * (Ra + Rb);
        }
        const int iters0 = lens ? 1 : DEM_PROJ_ITERS;
        ij_vec3 u = v3_perp(dab, na);
        double um = v3_norm(u);
        pa[0] = um > 1e-9 * Ra ? v3_axpy(ca, Ra / um, u) : ca;
        pb[0] = disk_closest(cb, nb, Rb, pa[0]);
        int converged = 0;
        for (int it = 0; it < iters0; it++) {
            ij_vec3 qa = disk_closest(ca, na, Ra, pb[0]);
            double mv = v3_norm2(v3_sub(qa, pa[0]));
            pa[0] = qa;
            if (mv < 1e-12) { /* moved < 1 um: at the closest pair (pb within 1 um too) */
                converged = 1;
                break;
            }
            pb[0] = disk_closest(cb, nb, Rb, pa[0]);
        }
        ns = 1;
        double gap0 = v3_norm(v3_sub(pa[0], pb[0])) - (sa + sb);
        /* Apart: the refined pair bounds the distance from above and is the
         * minimum once converged. Unconverged stacked floes are checked with
         * the other samples. */
        /* converged: pair 0 is the minimum distance, no other sample can touch */
        if (gap0 > 0 && (!lens || converged)) {
            *hist = v3(0, 0, 0); /* apart: no further samples needed */
            return 0;
        }
        /* Touching (or parallel): more starts, each refined the same way. For
         * non-parallel disks they land on the same closest pair (duplicates do
         * not change the overlap-weighted force); for stacked or tilted floes
         * they give the other points of the manifold. */
        u = v3_perp(v3_neg(dab), nb);
        um = v3_norm(u);
        int has_s2 = 0;
        if (um > 1e-9 * Rb && (lens || fabs(cab) < 0.999)) { /* else it lands on pair 0 */
            has_s2 = 1;
            pb[ns] = v3_axpy(cb, Rb / um, u);
            pa[ns] = disk_closest(ca, na, Ra, pb[ns]);
            ns++;
        }
        ij_vec3 w = v3_perp(nb, na);
        double wm = v3_norm(w);
        if (wm > 0.05) { /* rim points nearest the other floe's plane */
            double ha = v3_dot(v3_sub(ca, cb), nb);
            pa[ns] = v3_axpy(ca, (ha > 0 ? -Ra : Ra) / wm, w);
            pb[ns] = disk_closest(cb, nb, Rb, pa[ns]);
            ns++;
            ij_vec3 w2 = v3_perp(na, nb);
            double wm2 = v3_norm(w2);
            double hb = v3_dot(v3_sub(cb, ca), na);
            pb[ns] = v3_axpy(cb, (hb > 0 ? -Rb : Rb) / wm2, w2);
            pa[ns] = disk_closest(ca, na, Ra, pb[ns]);
            ns++;
        }
        for (int s = 1; s < ns; s++)
            for (int it = 0; it < (lens && s == 1 && has_s2 ? 1 : DEM_PROJ_ITERS); it++) {
                ij_vec3 qa = disk_closest(ca, na, Ra, pb[s]);
                double mv = v3_norm2(v3_sub(qa, pa[s]));
                pa[s] = qa;
                if (mv < 1e-12) break;
                pb[s] = disk_closest(cb, nb, Rb, pa[s]);
            }
        /* flat on flat: the lens where the two projected disks overlap */
        if (fabs(cab) > 0.9) {
            const ij_vec3 m = lm, d2 = ld2;
            double dd = v3_norm(d2);
            double mna = v3_dot(m, na);
            if (dd < Ra + Rb) {
                if (dd > fabs(Ra - Rb) + 1e-6 * Ra) {
                    ij_vec3 uu = v3_scale(d2, 1.0 / dd), vv = v3_cross(m, uu);
                    double aa = (dd * dd + Ra * Ra - Rb * Rb) / (2 * dd);
                    double q = Ra * Ra - aa * aa; /* fmax(q, 0) inline (same value) */
                    double hh = sqrt(q > 0 ? q : 0.0);
                    for (int sgn = -1; sgn <= 1; sgn += 2) {
                        ij_vec3 P = v3_axpy(v3_axpy(ca, aa, uu), sgn * hh, vv);
                        double t = -v3_dot(v3_sub(P, ca), na) / mna;
                        pa[ns] = disk_closest(ca, na, Ra, v3_axpy(P, t, m));
                        pb[ns] = disk_closest(cb, nb, Rb, pa[ns]);
                        ns++;
                    }
                } else {
                    /* one projected disk inside the other: two rim points of the
                     * smaller one across the line of centres */
                    ij_vec3 vv = v3_unit_or(dd > 1e-9 ? v3_cross(m, d2) : v3_perp(d->ex[i], m), 1e-12,
                                            d->ey[i]);
                    for (int sgn = -1; sgn <= 1; sgn += 2) {
                        if (Ra <= Rb) {
                            pa[ns] = disk_closest(ca, na, Ra, v3_axpy(ca, sgn * Ra, vv));
                            pb[ns] = disk_closest(cb, nb, Rb, pa[ns]);
                        } else {
                            pb[ns] = disk_closest(cb, nb, Rb, v3_axpy(cb, sgn * Rb, vv));
                            pa[ns] = disk_closest(ca, na, Ra, pb[ns]);
                        }
                        ns++;
                    }
                }
            }
        }
    }
    ij_vec3 pt[DEM_MAXS], nr[DEM_MAXS];
    double gp[DEM_MAXS];
    for (int s = 0; s < ns; s++) {
        ij_vec3 r = v3_sub(pa[s], pb[s]);
        double dist = v3_norm(r);
        ij_vec3 n = dist > 1e-12 ? v3_scale(r, 1.0 / dist) : v3_unit_or(v3_neg(dab), 1e-12, nb);
        gp[s] = dist - (sa + sb);
        nr[s] = n;
        /* midpoint of the overlap between the two surfaces */
        pt[s] = v3_scale(v3_add(v3_axpy(pb[s], sb, n), v3_axpy(pa[s], -sa, n)), 0.5);
    }
    /* the force law inlined here (the hottest caller) */
    combine_impl(d, ns, pt, nr, gp, ca, d->v[i], d->ww[i], gi->mass, cb, d->v[j], d->ww[j],
                 gj->mass, d->P.mu_ice, hist, o, 0);
    return o->touching;
}

/* ---- bed: triangles binned once in a static grid ---------------------------- */
