/* Fluid and body forces on one floe (paper section 4, eq 6; docs/model.md (part 3)).
 *
 * Buoyancy: the floe is split into prisms along its own axis over its
 * planform, ray by ray in azimuth (core disk: 2-point Gauss in r between the
 * kinks, exact; rounded rim, parametrised by theta with s = R2 sin(theta) and
 * local half thickness R2 cos(theta): each piece between kinks integrated in
 * closed form). Each prism is a segment along the floe normal; its part below
 * the local water surface is exact, so the submerged volume and its centroid
 * are exact along every ray and only the azimuthal sum (trapezoid over the
 * rays) approximates. */
#include "dem_internal.h"

#include <math.h>
#include <stdlib.h>

void dem_water_at(const dem *d, double x, double *H, double *U, double *fp, double *S)
{
    const ij_flow_sections *f = &d->flow;
    int n = d->nsec;
    if (n == 1) {
        *H = f->stage[0];
        *U = f->velocity[0];
        *fp = f->porous_force[0];
        *S = f->slope[0];
        return;
    }
    int k;
    double w;
    if (x <= d->sx[0]) {
        k = 0;
        w = 0;
    } else if (x >= d->sx[n - 1]) {
        k = n - 2;
        w = 1;
    } else {
        /* first guess by a multiplication (no division); the two loops
         * below make k exact whatever the guess, so k is the same as
         * with the division */
        k = (int)((x - d->sx[0]) * d->sx_inv_dx);
        if (k < 0) k = 0;
        if (k > n - 2) k = n - 2;
        while (k > 0 && d->sx[k] > x) k--;
        while (k < n - 2 && d->sx[k + 1] <= x) k++;
        w = (x - d->sx[k]) / (d->sx[k + 1] - d->sx[k]);
    }
    *H = (1 - w) * f->stage[k] + w * f->stage[k + 1];
    *U = (1 - w) * f->velocity[k] + w * f->velocity[k + 1];
    *fp = (1 - w) * f->porous_force[k] + w * f->porous_force[k + 1];
    *S = (1 - w) * f->slope[k] + w * f->slope[k + 1];
}

/* Gauss-Legendre nodes on [0, 1] (Newton on P_n). */
void dem_gauss01(int n, double *x, double *w)
{
    for (int i = 0; i < n; i++) {
        double z = cos(M_PI * (i + 0.75) / (n + 0.5)), pp = 1;
        for (int it = 0; it < 100; it++) {
            double p1 = 1, p2 = 0;
            for (int j = 0; j < n; j++) {
                double p3 = p2;
                p2 = p1;
                p1 = ((2 * j + 1) * z * p2 - j * p3) / (j + 1);
            }
            pp = n * (z * p1 - p2) / (z * z - 1);
            double z1 = z;
            z = z1 - p1 / pp;
            if (fabs(z - z1) < 1e-15) break;
        }
        x[i] = 0.5 * (1 - z);
        w[i] = 1.0 / ((1 - z * z) * pp * pp);
    }
}

/* Submerged part of the prism at planform point p (half length t along n). */
static inline void prism(ij_vec3 p, ij_vec3 n, double t, double dA, double H0, double S, double cx,
                         double *V, ij_vec3 *M)
{
    double Hp = H0 + S * (p.x - cx), nz = n.z, lo, hi;
    if (fabs(nz) < 1e-12) {
        if (p.z >= Hp) return;
        lo = -t;
        hi = t;
    } else {
        double lamH = (Hp - p.z) / nz;
        if (nz > 0) {
            lo = -t;
            hi = lamH < t ? lamH : t; /* fmin without the libm call (no NaN here) */
        } else {
            lo = lamH > -t ? lamH : -t;
            hi = t;
        }
        if (hi <= lo) return;
    }
    double dV = (hi - lo) * dA;
    *V += dV;
    *M = v3_axpy(*M, dV, v3_axpy(p, 0.5 * (lo + hi), n));
}

/* Breaks of [lo, hi]: lo, the kinks inside, hi (sorted). Returns the count.
 * At most 4 kinks: insertion sort (qsort's call overhead dominated here). */
static int breaks(double lo, double hi, const double *k, int nk, double *out)
{
    int m = 0;
    out[m++] = lo;
    for (int i = 0; i < nk; i++)
        if (k[i] > lo && k[i] < hi) {
            int j = m++;
            while (j > 1 && out[j - 1] > k[i]) {
                out[j] = out[j - 1];
                j--;
            }
            out[j] = k[i];
        }
    out[m++] = hi;
    return m;
}

/* Submerged volume and its centroid below the plane z = H0 + S (x - c.x).
 * Along each azimuth ray the submerged length of the prisms is piecewise
 * smooth, with kinks where the water plane meets the floe's top or bottom
 * face (core, in r) or its rounded rim (in theta: a sin + b cos = c, closed
 * form). The Gauss rules are applied between kinks, so a flat or tilted floe
 * is integrated to near machine precision along the rays. */
static double submerged(const dem *d, int i, double H0, double S, ij_vec3 *cb)
{
    ij_vec3 c = d->x[i], n = d->ez[i], e1 = d->ex[i], e2 = d->ey[i];
    double R1 = d->r1[i], R2 = d->r2[i];
    /* vertical half extent; q > 0 ? q : 0 is fmax(0, q) without the libm
     * call (same value, NaN included: both give 0) */
    double q = 1.0 - n.z * n.z;
    double hz = R1 * sqrt(q > 0 ? q : 0.0) + R2;
    double slack = fabs(S) * d->rout[i];
    if (c.z + hz <= H0 - slack) {
        *cb = c;
        return d->vol[i];
    }
    if (c.z - hz >= H0 + slack) {
        *cb = c;
        return 0.0;
    }
    /* Nearly flat floes (tilt < 5.7 deg): the faces stay on their side of the
     * water plane and the submerged length is linear in cos(phi), sin(phi)
     * around the rim, which 4 rays integrate exactly (righting moment
     * included); tilted floes use the scene's azimuth count. */
    static const double c4[4] = {M_SQRT1_2, -M_SQRT1_2, -M_SQRT1_2, M_SQRT1_2};
    static const double s4[4] = {M_SQRT1_2, M_SQRT1_2, -M_SQRT1_2, -M_SQRT1_2};
    const int flat = fabs(n.z) > 0.995;
    const int naz = flat ? 4 : d->P.buoyancy_azimuth, nrim = d->P.buoyancy_rim;
    const double *tc = flat ? c4 : d->qcos, *ts = flat ? s4 : d->qsin;
    double V = 0;
    ij_vec3 M = v3(0, 0, 0);
    double dphi = 2 * M_PI / naz, nz = n.z;
    for (int a = 0; a < naz; a++) {
        ij_vec3 dir = v3_add(v3_scale(e1, tc[a]), v3_scale(e2, ts[a]));
        /* Height of the water plane above the floe's mid-plane point at
         * radius r of this ray: C0 - r dz (exact: the slope S enters dz) */
        double dz = dir.z - S * dir.x, C0 = H0 - c.z;
        /* core, r in [0, R1]: kinks where the water meets the faces lam = -+R2:
         * C0 - r dz = -+R2 nz */
        double kk[4], br[6];
        int nk = 0;
        if (fabs(dz) > 1e-12) {
            kk[nk++] = (C0 + R2 * nz) / dz;
            kk[nk++] = (C0 - R2 * nz) / dz;
        }
        int nb = breaks(0.0, R1, kk, nk, br);
        for (int b = 0; b + 1 < nb; b++) {
            double r0 = br[b], r1 = br[b + 1], h = r1 - r0;
            for (int g = 0; g < 2; g++) {
                double r = r0 + h * d->qcore_x[g];
                prism(v3_axpy(c, r, dir), n, R2, r * h * d->qcore_w[g] * dphi, H0, S, c.x, &V, &M);
            }
        }
        /* rim, th in [0, pi/2]: kinks where the water meets the prism ends,
         * R2 (dz sin th +- nz cos th) = C0 - R1 dz */
        nk = 0;
        {   /* rho and Cc do not depend on the sign: one asin, one atan2
             * (atan2(-B, A) = -atan2(B, A)) for both */
            double A = R2 * dz, B = R2 * nz, rho = sqrt(A * A + B * B), Cc = C0 - R1 * dz;
            if (!(rho < 1e-15 || fabs(Cc) > rho)) {
                double psi = atan2(B, A), as = asin(Cc / rho);
                for (int sg = -1; sg <= 1; sg += 2) { /* B = sg R2 nz: its angle is sg psi */
                    kk[nk++] = as - sg * psi;
                    kk[nk++] = M_PI - as - sg * psi;
                }
            }
        }
        for (int k = 0; k < nk; k++) { /* into [0, 2 pi) */
            while (kk[k] < 0) kk[k] += 2 * M_PI;
            while (kk[k] >= 2 * M_PI) kk[k] -= 2 * M_PI;
        }
        nb = breaks(0.0, 0.5 * M_PI, kk, nk, br);
        if (fabs(nz) > 1e-6) {
            /* Exact integral of each piece between kinks (derived in
             * docs/model.md (part 3), "Buoyancy"): with u = sin th, v = cos th the
             * prism at th has half length t = R2 v, radius rho = R1 + R2 u,
             * planform weight rho R2 v dth dphi, and its end on the water side
             * is Ls = a + b u along the water-side normal; the submerged
             * length is 2t (full), 0 (dry) or t + Ls (cut), so every moment
             * is a polynomial in u, v whose primitives need th, u, v at the
             * breaks only. */
            double an = fabs(nz), sig = nz > 0 ? 1.0 : -1.0;
            double pa = (C0 - R1 * dz) / an, pb = -R2 * dz / an;
            double t0 = 0, u0 = 0, v0 = 1;
            for (int b = 0; b + 1 < nb; b++) {
                double t1 = br[b + 1], u1, v1;
                if (b + 2 == nb) {
                    u1 = 1;
                    v1 = 0;
                } else {
                    ij_sincos(t1, &u1, &v1);
                }
                /* regime of the piece, read at its mid-angle: the normalised
                 * chord mid-point (the arc is < pi/2), no sin/cos needed */
                double su = u0 + u1, sv = v0 + v1, sn = 1.0 / sqrt(su * su + sv * sv);
                double um = su * sn, vm = sv * sn;
                double Lm = pa + pb * um, tm = R2 * vm;
                if (Lm > -tm) { /* not dry */
                    double dt_ = t1 - t0;
                    double u02 = u0 * u0, u12 = u1 * u1;
                    double dP0 = u1 - u0, dP1 = 0.5 * (u12 - u02), dP2 = (u12 * u1 - u02 * u0) / 3.0;
                    double dP3 = 0.25 * (u12 * u12 - u02 * u02);
                    double dQ0 = 0.5 * (dt_ + (u1 * v1 - u0 * v0));
                    double dQ1 = -(v1 * v1 * v1 - v0 * v0 * v0) / 3.0;
                    double dQ2 = 0.125 * (dt_ - (u1 * v1 * (1 - 2 * u12) - u0 * v0 * (1 - 2 * u02)));
                    double Vp, Mr, Mn;
                    if (Lm >= tm) { /* fully submerged prisms */
                        Vp = 2 * R2 * R2 * (R1 * dQ0 + R2 * dQ1);
                        Mr = 2 * R2 * R2 * (R1 * R1 * dQ0 + 2 * R1 * R2 * dQ1 + R2 * R2 * dQ2);
                        Mn = 0;
                    } else { /* cut by the water plane */
                        double dR0 = dP0 - dP2, dR1 = dP1 - dP3; /* int u^k v^3 dth */
                        Vp = R2 * (pa * R1 * dP0 + (pa * R2 + pb * R1) * dP1 + pb * R2 * dP2 + R1 * R2 * dQ0 +
                                   R2 * R2 * dQ1);
                        Mr = R2 * (pa * R1 * R1 * dP0 + (2 * pa * R1 * R2 + pb * R1 * R1) * dP1 +
                                   (pa * R2 * R2 + 2 * pb * R1 * R2) * dP2 + pb * R2 * R2 * dP3 +
                                   R2 * (R1 * R1 * dQ0 + 2 * R1 * R2 * dQ1 + R2 * R2 * dQ2));
                        Mn = 0.5 * sig * R2 *
                             (pa * pa * R1 * dP0 + (pa * pa * R2 + 2 * pa * pb * R1) * dP1 +
                              (2 * pa * pb * R2 + pb * pb * R1) * dP2 + pb * pb * R2 * dP3 -
                              R2 * R2 * (R1 * dR0 + R2 * dR1));
                    }
                    V += dphi * Vp;
                    M = v3_add(M, v3_add(v3_scale(c, dphi * Vp), v3_add(v3_scale(dir, dphi * Mr),
                                                                        v3_scale(n, dphi * Mn))));
                }
                t0 = t1;
                u0 = u1;
                v0 = v1;
            }
        } else { /* floe on edge: Gauss-Legendre between the kinks */
            for (int b = 0; b + 1 < nb; b++) {
                double t0 = br[b], h = br[b + 1] - t0;
                for (int g = 0; g < nrim; g++) {
                    double th = t0 + h * d->qrim_x[g], wt = h * d->qrim_w[g];
                    double st, ct;
                    ij_sincos(th, &st, &ct); /* th in [0, pi/2]: inline series */
                    double rad = R1 + R2 * st;
                    prism(v3_axpy(c, rad, dir), n, R2 * ct, rad * R2 * ct * wt * dphi, H0, S, c.x, &V, &M);
                }
            }
        }
    }
    *cb = V > 0 ? v3_scale(M, 1.0 / V) : c;
    return V;
}

/* Buoyancy, gravity, slope pressure, porous drag on every submerged floe;
 * water drag (eq 6) on exposed ones. Writes floe i only. */
void dem_fluid(dem *d, int i, double H, double U, double fp, double S)
{
    ij_vec3 c = d->x[i];
    ij_vec3 cb;
    double Vs = submerged(d, i, H, S, &cb);
    d->vsub[i] = Vs;
    ij_vec3 *fk = &d->fk[(size_t)i * DEM_F_NKIND];
    const double rw = d->rho_w, g = d->g;
    ij_vec3 Fb = v3(0, 0, rw * g * Vs);
    ij_vec3 Fp = v3(-rw * g * Vs * S, 0, 0);
    ij_vec3 Fs = v3(fp * Vs, 0, 0);
    ij_vec3 Fd = v3(0, 0, 0);
    if (Vs > 0 && d->exposed[i]) {
        ij_vec3 V = v3_sub(d->v[i], v3(U, 0, 0)); /* floe relative to the water */
        ij_vec3 n = d->ez[i];
        double vn = v3_dot(V, n);
        ij_vec3 Vt = v3_axpy(V, -vn, n);
        double R = d->r1[i] + d->r2[i];
        double A = M_PI * R * R, frac = Vs / d->vol[i];
        double kq = -0.5 * rw * A * frac;
        Fd = v3_add(v3_scale(n, kq * d->P.cd_normal * fabs(vn) * vn),
                    v3_scale(Vt, kq * d->P.cd_tangential * v3_norm(Vt)));
    }
    fk[DEM_F_BUOYANCY] = Fb;
    fk[DEM_F_PRESSURE] = Fp;
    fk[DEM_F_POROUS] = Fs;
    fk[DEM_F_DRAG] = Fd;
    fk[DEM_F_GRAVITY] = v3(0, 0, -d->mass[i] * g);
    /* buoyancy, pressure and seepage act at the centre of buoyancy; drag at the centre */
    ij_vec3 Fc = v3_add(v3_add(Fb, Fp), Fs);
    d->ff[i] = v3_add(Fc, Fd);
    d->tf[i] = v3_cross(v3_sub(cb, c), Fc);
}
