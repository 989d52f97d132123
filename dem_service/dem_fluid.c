/* Fluid and body forces on one floe (paper section 4, eq 6; docs/model.md (part 3)).
 *
 * Buoyancy: the floe is split into prisms along its own axis over its
 * planform. In the floe's frame the water plane is lam_s = a0 - g xi (lam_s
 * along the water-side normal, xi the planform coordinate along the plane's
 * tilt), so the submerged part is mirror-symmetric about the tilt direction.
 * Along each azimuth ray the submerged length of the prisms is piecewise
 * linear in r over the core disk and piecewise trigonometric in theta over
 * the rounded rim (s = R2 sin(theta), half thickness R2 cos(theta)); every
 * piece between kinks is integrated in closed form, so the submerged volume
 * and its centroid are exact along every ray and only the azimuthal sum
 * (trapezoid over the rays, half of them mirror images of the others)
 * approximates. The core disk is integrated in closed form over its whole
 * area (no rays), and for nearly level floes the rim's ray integrals are
 * replaced by their series in the tilt, integrated over the azimuth
 * exactly (one flat ray). */
#include "dem_fluid.h"
#include "ij_seepage.h"

#include "dem_v4.h"

#include <math.h>
#include <stdlib.h>

/* The section interval [sx[k], sx[k+1]) holding x (sx[0] < x < sx[n-1]),
 * from the guess k (out of line: the guess is right but for uneven
 * spacing) */
static __attribute__((noinline)) int section_search(const double *sx, int n, double x, int k)
{
    while (k > 0 && sx[k] > x) k--;
    while (k < n - 2 && sx[k + 1] <= x) k++;
    return k;
}

/* Is the water the same at every section (stage, velocity, porous force,
 * slope, bit for bit)? Then dem_water_at returns section 0's values at any
 * x: the same bits as the interpolation, a + w (a - a) = a. */
void dem_water_prepare(dem *d)
{
    const ij_flow_sections *f = &d->flow;
    /* the pore velocity of the flow's seepage force on ice at rest */
    for (int k = 0; k < d->nsec; k++) d->pore_v[k] = ij_pore_velocity(d->porous_c, f->porous_force[k]);
    int u = 1;
    for (int k = 1; k < d->nsec && u; k++)
        u = f->stage[k] == f->stage[0] && f->velocity[k] == f->velocity[0] &&
            d->pore_v[k] == d->pore_v[0] && f->slope[k] == f->slope[0] &&
            f->shear_force[k] == f->shear_force[0];
    d->water_uniform = u;
    /* one block for dem_water_at (no pointer per array to load) */
    d->water0[0] = d->nsec > 0 ? f->stage[0] : 0.0;
    d->water0[1] = d->nsec > 0 ? f->velocity[0] : 0.0;
    d->water0[2] = d->nsec > 0 ? d->pore_v[0] : 0.0;
    d->water0[3] = d->nsec > 0 ? f->slope[0] : 0.0;
    d->water0[4] = d->nsec > 0 ? f->shear_force[0] : 0.0;
    d->rho_w_g = d->rho_w * d->g; /* (rho_w, g are set before the first call and not changed) */
}

/* The water at chainage x: linear between the two sections around x,
 * a + w (b - a) (exact at the sections and where a = b: a uniform flow is
 * returned bit for bit), the end values outside. One path for every case
 * (one section: k = k1 = 0, w = 0), so no values are loaded before the
 * index is known. Out of line: dem_water_at's uniform case needs no frame. */
static __attribute__((noinline)) void water_interp(const dem *d, double x, double *H, double *U, double *vp,
                                                   double *S, double *sh)
{
    const int n = d->nsec;
    const double *sx = d->sx;
    int k = 0, k1 = 0;
    double w = 0;
    if (n > 1) {
        if (x >= sx[n - 1]) {
            k = k1 = n - 1;
        } else if (x > sx[0]) {
            /* first guess by a multiplication (no division, >= 0 here);
             * the search makes k exact whatever the guess */
            k = (int)((x - sx[0]) * d->sx_inv_dx);
            if (k > n - 2) k = n - 2;
            if (!(sx[k] <= x && x < sx[k + 1])) k = section_search(sx, n, x, k);
            k1 = k + 1;
            w = (x - sx[k]) / (sx[k1] - sx[k]);
        }
    }
    const ij_flow_sections *f = &d->flow;
    *H = f->stage[k] + w * (f->stage[k1] - f->stage[k]);
    *U = f->velocity[k] + w * (f->velocity[k1] - f->velocity[k]);
    *vp = d->pore_v[k] + w * (d->pore_v[k1] - d->pore_v[k]);
    *S = f->slope[k] + w * (f->slope[k1] - f->slope[k]);
    *sh = f->shear_force[k] + w * (f->shear_force[k1] - f->shear_force[k]);
}

/* The water at chainage x (water_interp); when every section is the same
 * (water_uniform), section 0's values: the same bits, a + w (a - a) = a
 * (from their copy water0: every change of the flow calls dem_water_prepare). */
void dem_water_at(const dem *d, double x, double *H, double *U, double *vp, double *S, double *sh)
{
    if (!d->water_uniform) {
        water_interp(d, x, H, U, vp, S, sh);
        return;
    }
    *H = d->water0[0];
    *U = d->water0[1];
    *vp = d->water0[2];
    *S = d->water0[3];
    *sh = d->water0[4];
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


/* ---- floes on edge (|m.n| < 1e-6): Gauss prisms (the general code before
 * the closed forms; the closed forms divide by m.n) ---------------------- */

/* Submerged part of the prism at planform point c + r dir (half length t
 * along n): the water stands C0 - r dz above that point along m =
 * (-S, 0, 1), and mu = m.n. */
static inline void prism(ij_vec3 c, ij_vec3 dir, double r, ij_vec3 n, double t, double dA, double C0,
                         double dz, double mu, double *V, ij_vec3 *M)
{
    double h = C0 - r * dz, lo, hi;
    if (fabs(mu) < 1e-12) {
        if (h <= 0) return;
        lo = -t;
        hi = t;
    } else {
        double lamH = h / mu;
        if (mu > 0) {
            lo = -t;
            hi = lamH < t ? lamH : t;
        } else {
            lo = lamH > -t ? lamH : -t;
            hi = t;
        }
        if (hi <= lo) return;
    }
    double dV = (hi - lo) * dA;
    *V += dV;
    *M = v3_axpy(*M, dV, v3_axpy(v3_axpy(c, r, dir), 0.5 * (lo + hi), n));
}

/* Breaks of [lo, hi]: lo, the kinks inside, hi (sorted). Returns the count. */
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

static __attribute__((noinline)) double submerged_edge(const dem *d, ij_vec3 c, ij_vec3 n, ij_vec3 e1, ij_vec3 e2,
                                                       double R1, double R2, double C0, double S, double mu,
                                                       ij_vec3 *arm)
{
    const int naz = d->P.buoyancy_azimuth, nrim = d->P.buoyancy_rim;
    double V = 0, dphi = 2 * M_PI / naz;
    ij_vec3 M = v3(0, 0, 0);
    for (int a = 0; a < naz; a++) {
        ij_vec3 dir = v3_add(v3_scale(e1, d->qcos[a]), v3_scale(e2, d->qsin[a]));
        double dz = dir.z - S * dir.x, kk[4], br[6];
        int nk = 0;
        if (fabs(dz) > 1e-12) { /* core: the water meets the faces */
            kk[nk++] = (C0 + R2 * mu) / dz;
            kk[nk++] = (C0 - R2 * mu) / dz;
        }
        int nb = breaks(0.0, R1, kk, nk, br);
        for (int b = 0; b + 1 < nb; b++) {
            double r0 = br[b], h = br[b + 1] - r0;
            for (int g = 0; g < 2; g++) {
                double r = r0 + h * d->qcore_x[g];
                prism(c, dir, r, n, R2, r * h * d->qcore_w[g] * dphi, C0, dz, mu, &V, &M);
            }
        }
        /* rim: R2 (dz sin th +- mu cos th) = C0 - R1 dz */
        nk = 0;
        double A = R2 * dz, B = R2 * mu, rho = sqrt(A * A + B * B), Cc = C0 - R1 * dz;
        if (!(rho < 1e-15 || fabs(Cc) > rho)) {
            double psi = atan2(B, A), as = asin(Cc / rho);
            for (int sg = -1; sg <= 1; sg += 2) {
                kk[nk++] = as - sg * psi;
                kk[nk++] = M_PI - as - sg * psi;
            }
        }
        for (int k = 0; k < nk; k++) {
            while (kk[k] < 0) kk[k] += 2 * M_PI;
            while (kk[k] >= 2 * M_PI) kk[k] -= 2 * M_PI;
        }
        nb = breaks(0.0, 0.5 * M_PI, kk, nk, br);
        for (int b = 0; b + 1 < nb; b++) {
            double t0 = br[b], h = br[b + 1] - t0;
            for (int g = 0; g < nrim; g++) {
                double th = t0 + h * d->qrim_x[g], wt = h * d->qrim_w[g], st, ct;
                ij_sincos(th, &st, &ct);
                double rad = R1 + R2 * st;
                prism(c, dir, rad, n, R2 * ct, rad * R2 * ct * wt * dphi, C0, dz, mu, &V, &M);
            }
        }
    }
    *arm = V > 0 ? v3_sub(v3_scale(M, 1.0 / V), c) : v3(0, 0, 0);
    return V;
}

/* ---- closed forms along one ray ----------------------------------------- */

/* Core disk r <= R1 in closed form. With xi the planform coordinate along
 * the tilt and s(xi) = sqrt(R1^2 - xi^2) the half chord, the submerged
 * length is 2 R2 (full) for xi <= xa = (a0 - R2)/g, a0 + R2 - g xi (cut) up
 * to xb = (a0 + R2)/g, 0 beyond; V, the moment along xi and the moment along
 * lam_s are integrals of polynomials in xi times 2 s(xi), with primitives
 * I0 = (xi s + R1^2 asin(xi/R1))/2, I1 = -s^3/3,
 * I2 = xi (2 xi^2 - R1^2) s/8 + R1^4 asin(xi/R1)/8. */
static inline void core_prims(double xi, double R1, double *I)
{
    double s2 = (R1 - xi) * (R1 + xi), s = sqrt(s2 > 0 ? s2 : 0.0);
    double as = dem_atan2_pos(fabs(xi), s), R12 = R1 * R1;
    if (xi < 0) as = -as;
    I[0] = 0.5 * (xi * s + R12 * as);
    I[1] = -(s2 * s) * (1.0 / 3.0);
    I[2] = 0.125 * (xi * (2 * xi * xi - R12) * s + R12 * R12 * as);
}

static void core_disk(double a0, double g, double R1, double R2, double *V, double *Mu, double *Mn)
{
    const double A1 = M_PI * R1 * R1, A4 = 0.25 * A1 * R1 * R1;
    if (fabs(a0) + g * R1 <= R2) {
        /* the water plane misses both faces: L = a0 + R2 - g xi on the
         * whole disk: V = pi R1^2 (a0 + R2), int xi L = -g pi R1^4 / 4,
         * int lam_c L = pi R1^2 (a0^2 - R2^2) / 2 + g^2 pi R1^4 / 8 */
        *V = A1 * (a0 + R2);
        *Mu = -g * A4;
        *Mn = 0.5 * (A1 * (a0 * a0 - R2 * R2) + g * g * A4);
        return;
    }
    *V = *Mu = *Mn = 0;
    if (!(g > 0)) { /* level with the water: all full or all dry */
        if (a0 >= R2) *V = 2 * R2 * A1;
        return;
    }
    double xa = (a0 - R2) / g, xb = (a0 + R2) / g;
    /* primitives at -R1 (s = 0, asin = -pi/2) and at the breaks inside */
    double Ilo[3] = {-0.5 * M_PI * R1 * R1 * 0.5, 0.0, -0.125 * R1 * R1 * R1 * R1 * 0.5 * M_PI}, Ia[3], Ib[3];
    if (xa >= R1) { /* all full */
        *V = 2 * R2 * A1;
        return;
    }
    if (xa > -R1) {
        core_prims(xa, R1, Ia);
        *V += 4 * R2 * (Ia[0] - Ilo[0]);
        *Mu += 4 * R2 * (Ia[1] - Ilo[1]);
    } else {
        xa = -R1;
        Ia[0] = Ilo[0];
        Ia[1] = Ilo[1];
        Ia[2] = Ilo[2];
    }
    if (xb <= -R1) return;
    if (xb < R1) {
        core_prims(xb, R1, Ib);
    } else {
        Ib[0] = -Ilo[0];
        Ib[1] = 0.0;
        Ib[2] = -Ilo[2];
    }
    double d0 = Ib[0] - Ia[0], d1 = Ib[1] - Ia[1], d2 = Ib[2] - Ia[2], ap = a0 + R2;
    *V += 2 * (ap * d0 - g * d1);
    *Mu += 2 * (ap * d1 - g * d2);
    *Mn += (a0 - R2) * (a0 + R2) * d0 - 2 * a0 * g * d1 + g * g * d2;
}

/* Rim along a ray (derived in docs/model.md (part 3), "Buoyancy"): the prism
 * at th has half length t = R2 v, radius R1 + R2 u (u = sin th, v = cos th),
 * planform weight (R1 + R2 u) R2 v dth, and the water line stands at
 * pa + pb u along lam_s. Its submerged length is 2t (full), t + pa + pb u
 * (cut) or 0 (dry), so the integrals of a piece are differences of
 * primitives: full 2 Q, cut Q + P, with Q the part of the prism's own half
 * length (functions of th, u, v, the same for every ray) and P the part of
 * the water line (polynomials in u, since v dth = du). Kinks where the line
 * meets a prism end, pa + pb u = +-R2 v: on the circle u^2 + v^2 = 1, a
 * quadratic in u. The regime of a piece is read at its mid-point. */
typedef struct {
    double R1, R2, R11, R22;
    double qv0, qm0, qv1, qm1; /* Q at th = 0 and at th = pi/2 */
} rim_consts;

static inline void rim_consts_set(rim_consts *rc, double R1, double R2)
{
    rc->R1 = R1;
    rc->R2 = R2;
    rc->R11 = R1 * R1;
    rc->R22 = R2 * R2;
    /* Q_V = R2^2 (R1 Q0 + R2 Q1), Q_M = R2^2 (R1^2 Q0 + 2 R1 R2 Q1 + R2^2 Q2) with
     * Q0 = (th + u v)/2, Q1 = -v^3/3, Q2 = (th - u v (1 - 2u^2))/8 */
    rc->qv0 = -rc->R22 * R2 * (1.0 / 3.0);
    rc->qm0 = -rc->R22 * 2 * R1 * R2 * (1.0 / 3.0);
    rc->qv1 = rc->R22 * R1 * (0.25 * M_PI);
    rc->qm1 = rc->R22 * (rc->R11 * (0.25 * M_PI) + rc->R22 * (0.0625 * M_PI));
}

/* The rim along four rays at once, one a lane (pa[l], pb[l]: ray l's water
 * line; v, mr, mn: its integrals, written). Each lane does the IEEE
 * operations of the scalar one-ray integral (docs/model.md part 3, "Rim,
 * along rays"), so the same bits: the kinks are computed for both
 * roots and sorted by selects; a missing kink is the end of the rim (u, v,
 * th = 1, 0, pi/2, Q = qv1, qm1), so every ray has three pieces, the
 * missing ones of zero length (their regime is full or dry and they add
 * exact zeros). */
/* a vec3 (an lvalue) as a 4-lane vector, lane 3 zero (not read back) */
#define FL_LD3(p) v4_load3(&(p).x)
/* dem_atan2_pos lane-wise (y, x >= 0) */
#define FL_ATAN2(y, x)                                                                                    \
    __extension__({                                                                                       \
        const dem_v4 y_ = (y), x_ = (x);                                                                   \
        const dem_m4 sw_ = y_ > x_;                                                                        \
        const dem_v4 lo_ = v4_sel(sw_, x_, y_), hi_ = v4_sel(sw_, y_, x_);                                 \
        const dem_m4 big_ = lo_ > DEM_B4(0.66) * hi_;                                                       \
        const dem_v4 r_ = v4_sel(big_, lo_ - hi_, lo_) / v4_sel(big_, lo_ + hi_, hi_);                     \
        const dem_v4 z_ = r_ * r_;                                                                         \
        const dem_v4 p_ = (((DEM_B4(-8.750608600031904122785E-1) * z_ - DEM_B4(1.615753718733365076637E1)) * \
                               z_ -                                                                       \
                           DEM_B4(7.500855792314704667340E1)) *                                            \
                              z_ -                                                                        \
                          DEM_B4(1.228866684490136173410E2)) *                                             \
                             z_ -                                                                         \
                         DEM_B4(6.485021904942025371773E1);                                                \
        const dem_v4 q_ = ((((z_ + DEM_B4(2.485846490142306297962E1)) * z_ +                                \
                            DEM_B4(1.650270098316988542046E2)) *                                           \
                               z_ +                                                                       \
                           DEM_B4(4.328810604912902668951E2)) *                                            \
                              z_ +                                                                        \
                          DEM_B4(4.853903996359136964868E2)) *                                             \
                             z_ +                                                                         \
                         DEM_B4(1.945506571482613964425E2);                                                \
        dem_v4 a_ = r_ + r_ * (z_ * p_ / q_);                                                              \
        a_ = v4_sel(big_, DEM_B4(M_PI_4) + (a_ + DEM_B4(3.061616997868383e-17)), a_);                       \
        v4_sel(sw_, DEM_B4(M_PI_2) - (a_ - DEM_B4(6.123233995736766e-17)), a_);                             \
    })

static inline __attribute__((always_inline)) void rim_ray4(const double *pa4, const double *pb4,
                                                           const rim_consts *rc, double *vo, double *mro,
                                                           double *mno)
{
    const double R1 = rc->R1, R2 = rc->R2, R11 = rc->R11, R22 = rc->R22, third = 1.0 / 3.0;
    const dem_v4 pa = {pa4[0], pa4[1], pa4[2], pa4[3]}, pb = {pb4[0], pb4[1], pb4[2], pb4[3]};
    const dem_v4 vR2 = DEM_B4(R2), one = DEM_B4(1.0), zero = DEM_B4(0.0);
    /* the kinks, pa + pb u = +-R2 v on the circle u^2 + v^2 = 1:
     * (R2^2 + pb^2) u^2 + 2 pa pb u + pa^2 - R2^2 = 0, discriminant / 4 =
     * R2^2 (R2^2 + pb^2 - pa^2), roots in the cancellation-free form
     * (|qq| >= sq > 0) */
    const dem_v4 w = (vR2 - pa) * (vR2 + pa) + pb * pb;
    const dem_v4 qa = DEM_B4(R22) + pb * pb, qb = pa * pb, sq = vR2 * v4_sqrt(v4_sel(w > zero, w, zero));
    const dem_v4 qq = -(qb + v4_sel(qb >= zero, sq, -sq));
    const dem_v4 ur[2] = {qq / qa, (pa - vR2) * (pa + vR2) / qq};
    dem_v4 ku[2], kv[2], kt[2];
    dem_m4 ok[2];
    for (int m = 0; m < 2; m++) {
        const dem_v4 u = ur[m];
        ok[m] = (w > zero) & (u > zero) & (u < one);
        /* v from the line (accurate near the rim's equator, where
         * sqrt(1 - u^2) is not), then back onto the circle so that u, v
         * and th agree */
        const dem_v4 v = DEM_ABS4(pa + pb * u) / vR2, sn = one / v4_sqrt(u * u + v * v);
        const dem_v4 un = u * sn, vn = v * sn;
        /* a missing kink: the rim's end */
        ku[m] = v4_sel(ok[m], un, one);
        kv[m] = v4_sel(ok[m], vn, zero);
        kt[m] = v4_sel(ok[m], FL_ATAN2(un, vn), DEM_B4(M_PI_2));
    }
    /* the kinks in order of th: the second root first when it is the only
     * one or its th is smaller (a missing kink is the end, at pi/2) */
    const dem_m4 swp = ok[1] & (~ok[0] | (kt[1] < kt[0]));
    const dem_v4 pu[3] = {v4_sel(swp, ku[1], ku[0]), v4_sel(swp, ku[0], ku[1]), one};
    const dem_v4 pv[3] = {v4_sel(swp, kv[1], kv[0]), v4_sel(swp, kv[0], kv[1]), zero};
    const dem_v4 pt[3] = {v4_sel(swp, kt[1], kt[0]), v4_sel(swp, kt[0], kt[1]), DEM_B4(M_PI_2)};
    const dem_m4 pk[3] = {(swp & ok[1]) | (~swp & ok[0]), (swp & ok[0]) | (~swp & ok[1]), (dem_m4){0, 0, 0, 0}};
    /* P_V = R2 (pa + pb u)(R1 + R2 u) du, P_M = R2 (pa + pb u)(R1 + R2 u)^2 du,
     * P_N = R2/2 ((pa + pb u)^2 - R2^2 v^2)(R1 + R2 u) du, integrated: Horner
     * coefficients of u^1 .. u^4 */
    const dem_v4 v1c = pa * DEM_B4(R1), v2c = DEM_B4(0.5) * (pa * vR2 + pb * DEM_B4(R1)), v3c = DEM_B4(third) * pb * vR2;
    const dem_v4 m1c = pa * DEM_B4(R11), m2c = DEM_B4(0.5) * (DEM_B4(2) * pa * DEM_B4(R1) * vR2 + pb * DEM_B4(R11)),
                m3c = DEM_B4(third) * (pa * DEM_B4(R22) + DEM_B4(2) * pb * DEM_B4(R1) * vR2),
                m4c = DEM_B4(0.25) * pb * DEM_B4(R22);
    /* (pa + pb u)^2 - R2^2 (1 - u^2) */
    const dem_v4 aa = pa * pa - DEM_B4(R22), bb = DEM_B4(2) * pa * pb, cc = pb * pb + DEM_B4(R22);
    const dem_v4 n1c = DEM_B4(0.5) * aa * DEM_B4(R1), n2c = DEM_B4(0.25) * (aa * vR2 + bb * DEM_B4(R1)),
                n3c = DEM_B4(0.5 * third) * (bb * vR2 + cc * DEM_B4(R1)), n4c = DEM_B4(0.125) * cc * vR2;
    /* primitives at the piece start */
    dem_v4 sqv = DEM_B4(rc->qv0), sqm = DEM_B4(rc->qm0), spv = zero, spm = zero, spn = zero;
    dem_v4 u0 = zero, v0 = one, v = zero, mr = zero, mn = zero;
    for (int b = 0; b < 3; b++) {
        /* Q at the piece's end (th, u, v) */
        const dem_v4 u1 = pu[b], v1 = pv[b], th = pt[b], u2 = u1 * u1, uv = u1 * v1;
        const dem_v4 Q0 = DEM_B4(0.5) * (th + uv), Q1 = -(v1 * v1 * v1) * DEM_B4(third),
                    Q2 = DEM_B4(0.125) * (th - uv * (one - DEM_B4(2) * u2));
        const dem_v4 eqv = v4_sel(pk[b], DEM_B4(R22) * (DEM_B4(R1) * Q0 + vR2 * Q1), DEM_B4(rc->qv1));
        const dem_v4 eqm = v4_sel(pk[b], DEM_B4(R22) * (DEM_B4(R11) * Q0 + DEM_B4(2 * R1 * R2) * Q1 + DEM_B4(R22) * Q2),
                                 DEM_B4(rc->qm1));
        /* regime at the mid-point of the arc: the chord's mid-point
         * direction (su, sv), scaled by its length nn (no division) */
        const dem_v4 su = u0 + u1, sv = v0 + v1, nn = v4_sqrt(su * su + sv * sv);
        const dem_v4 Lm = pa * nn + pb * su, tm = vR2 * sv;
        const dem_m4 cut = (Lm > -tm) & (Lm < tm), full = ~cut & (Lm >= tm);
        const dem_v4 epv = vR2 * u1 * (v1c + u1 * (v2c + u1 * v3c));
        const dem_v4 epm = vR2 * u1 * (m1c + u1 * (m2c + u1 * (m3c + u1 * m4c)));
        const dem_v4 epn = vR2 * u1 * (n1c + u1 * (n2c + u1 * (n3c + u1 * n4c)));
        /* cut: Q + P; full: 2 Q; dry: nothing */
        v = v4_sel(cut, v + ((epv - spv) + (eqv - sqv)), v4_sel(full, v + DEM_B4(2) * (eqv - sqv), v));
        mr = v4_sel(cut, mr + ((epm - spm) + (eqm - sqm)), v4_sel(full, mr + DEM_B4(2) * (eqm - sqm), mr));
        mn = v4_sel(cut, mn + (epn - spn), mn);
        sqv = eqv;
        sqm = eqm;
        spv = epv;
        spm = epm;
        spn = epn;
        u0 = u1;
        v0 = v1;
    }
    for (int l = 0; l < 4; l++) {
        vo[l] = v[l];
        mro[l] = mr[l];
        mno[l] = mn[l];
    }
}

/* Submerged volume and the arm to its centroid (see the file comment).
 * Mirror rays: the trapezoid over N rays at azimuths (j + 1/2) 2 pi / N from
 * the tilt direction (cos in cs[j]) has ray j and ray N-1-j mirror images
 * (same integrals, opposite sin), so rays j < N/2 are evaluated with weight
 * 2 and the ray at pi (odd N) with weight 1; the moment across the tilt
 * cancels exactly. */
static double submerged_rays(double a0, double g, double R1, double R2, int N, const double *cs, double *Mu,
                             double *Mn)
{
    double V = 0, mu = 0, mn = 0, w = 2 * M_PI / N;
    rim_consts rc;
    rim_consts_set(&rc, R1, R2);
    /* four rays at a time (rim_ray4; the lanes past the last ray repeat
     * the group's first and are not added) */
    for (int j0 = 0; 2 * j0 < N; j0 += 4) {
        double pa[4], pb[4], v[4], mr[4], m[4];
        int nl = 0;
        while (nl < 4 && 2 * (j0 + nl) < N) nl++;
        for (int l = 0; l < 4; l++) {
            const double k = g * cs[j0 + (l < nl ? l : 0)];
            pa[l] = a0 - k * R1;
            pb[l] = -k * R2;
        }
        rim_ray4(pa, pb, &rc, v, mr, m);
        for (int l = 0; l < nl; l++) {
            const int j = j0 + l;
            const double wj = 2 * j + 1 == N ? w : 2 * w;
            /* 0 + x: the one-ray code added its integrals to zeros */
            V += wj * (0.0 + v[l]);
            mu += wj * cs[j] * (0.0 + mr[l]);
            mn += wj * (0.0 + m[l]);
        }
    }
    double Vc, Muc, Mnc;
    core_disk(a0, g, R1, R2, &Vc, &Muc, &Mnc);
    *Mu = mu + Muc;
    *Mn = mn + Mnc;
    return V + Vc;
}

/* Nearly level floes (submerged_level says when): the rim's ray
 * integrals F(k) expanded about k = 0 (one exact flat ray; its kink at
 * v_k = |a0|/R2, rho_k = R1 + R2 u_k) and integrated over phi exactly:
 *   int F dphi = 2 pi F(0) + (pi/2) g^2 F2 + O(g^4)   (V, M_lam),
 *   int cos(phi) M_r dphi = pi g M_r1 + (pi/8) g^3 M_r3 + O(g^5),
 * F2, M_r1, M_r3 the 2nd, 1st and 3rd derivatives in k at 0. The cut part
 * is [0, th_k], the kink th_k(k) solves a0 - k rho = s R2 cos(th)
 * (s = sign a0): dth_k/dk = t1 = rho_k / (s R2 u_k), second derivative
 * t2 = -v_k (t1^2 - 2 s t1) / u_k; and (derived in docs/model.md (part 3))
 * V2 = -a0 rho_k^3 / (R2 u_k), M_r1 = -R2 J3,
 * M_r3 = -R2 (3 R2 rho_k^2 v_k^2 - rho_k^3 u_k) t1^2 - R2 rho_k^3 v_k t2,
 * M_lam2 = R2 J3 - a0^2 rho_k^3 / (R2 u_k), with J3 = int_0^u_k rho^3 du.
 * With the core disk (the plane off both faces): *V the volume, *Mn the
 * moment along lam_s, *Mug the moment along the tilt divided by g. */
static inline __attribute__((always_inline)) void rim_level(double a0, double g, double R1, double R2, double *V,
                                                            double *Mug, double *Mn)
{
    /* the flat ray (k = 0) in closed form: the water line lam_s = a0 meets
     * the rim once, at (u_k, v_k) (|a0| < R2 here, so u_k > 0); cut on
     * [0, th_k], full beyond when a0 > 0, dry when a0 < 0 (the pieces of
     * rim_ray4 with pb = 0: the same primitives, without the quadratic).
     * Written in sw = R2 u_k = sqrt(R2^2 - a0^2) and |a0| = R2 v_k (the
     * factors R2 cancel: one division, 1/sw, instead of 1/R2, 1/(R2 u_k)
     * and 1/u_k; the same expressions up to round-off) */
    const double R11 = R1 * R1, R22 = R2 * R2, third = 1.0 / 3.0;
    const double aa0 = fabs(a0), w = (R2 - aa0) * (R2 + aa0);
    const double sw = sqrt(w), thk = dem_atan2_pos(sw, aa0); /* atan2(u_k, v_k) */
    /* Q_V at th_k, R2^2 (R1 Q0 + R2 Q1) with R2^2 Q0 = (R2^2 th_k + sw |a0|)/2,
     * R2^3 Q1 = -|a0|^3/3, and at 0 (Q_M is not needed: the flat ray's
     * moment along the ray integrates to 0 against cos(phi)) */
    const double qv = R1 * (0.5 * (R22 * thk + sw * aa0)) - (aa0 * aa0 * aa0) * third, qv0 = -R22 * R2 * third;
    /* P_V and P_N of rim_ray4 at u_k with pa = a0, pb = 0
     * ((pa + pb u)^2 - R2^2 (1 - u^2) = R2^2 u^2 - w; with w = R2^2 u_k^2
     * its primitive R2 u_k (-w R1/2 + u_k (-w R2/4 + u_k (R2^2 R1/6 +
     * u_k R2^3/8))) is -R2^3 u_k^3 (R1/3 + R2 u_k/8) = -sw^3 (R1/3 + sw/8),
     * without cancellation) */
    const double pv = a0 * sw * (R1 + 0.5 * sw);
    const double pn = -(sw * sw * sw) * (third * R1 + 0.125 * sw);
    double v0 = pv + (qv - qv0);
    if (a0 > 0) v0 += 2 * (R22 * R1 * (0.25 * M_PI) - qv); /* the full piece [th_k, pi/2] */
    /* the series terms, with t1, t2 put in (s^2 = 1, sw^2 + a0^2 = R2^2):
     * V2 = -a0 rho_k^3 / sw, R2 J3 = (rho_k^4 - R1^4)/4 = sw (rho_k + R1)
     * (rho_k^2 + R1^2)/4 (without cancellation), M_r1 = -R2 J3,
     * M_r3 = rho_k^4 (rho_k R2^2 - 5 a0^2 sw) / sw^3, M_lam2 = R2 J3 + a0 V2 */
    const double rk = R1 + sw, rk2 = rk * rk, rk3 = rk2 * rk;
    const double J3r = 0.25 * sw * ((rk + R1) * (rk2 + R11));
    const double isw = 1.0 / sw, isw2 = isw * isw;
    const double V2 = -a0 * rk3 * isw;
    const double Mr1 = -J3r, Mr3 = (rk3 * rk) * (rk * R22 - 5 * (aa0 * aa0) * sw) * (isw2 * isw);
    const double Mn2 = J3r + a0 * V2;
    double g2 = g * g;
    /* the core disk: the plane misses both faces here (g R1 < R2 - |a0|),
     * core_disk's first case */
    const double A1 = M_PI * R11, A4 = 0.25 * A1 * R11;
    *V = (2 * M_PI * v0 + 0.5 * M_PI * g2 * V2) + A1 * (a0 + R2);
    *Mug = (M_PI * Mr1 + 0.125 * M_PI * g2 * Mr3) - A4;
    *Mn = (2 * M_PI * pn + 0.5 * M_PI * g2 * Mn2) + 0.5 * (A1 * (a0 * a0 - R22) + g2 * A4);
}

/* Half extent of floe i along m = (-S, 0, 1) from its centre, a bound
 * (exact for S = 0): R1 sqrt(1 - n_z^2) + R2 vertically, widened by the
 * slope over the floe's radius (q > 0 ? q : 0 is fmax(0, q) without the
 * libm call). */
static inline double vertical_extent(const dem *d, int i, double S)
{
    double nz = d->ez[i].z, q = 1.0 - nz * nz;
    return d->r1[i] * sqrt(q > 0 ? q : 0.0) + d->r2[i] + fabs(S) * d->rout[i];
}

/* The floe's frame of the water plane: a point c + xi1 e1 + xi2 e2 + lam n
 * is under water iff lam mu + xi1 A + xi2 B < C0, with m = (-S, 0, 1)
 * (exact on the sloping plane); lam_s < a0 - g xi with a0 = C0 / |mu|,
 * g = G / |mu|, G = |(A, B)|. */
typedef struct {
    double mu, A, B, ian, G, a0, g;
} water_frame;

static inline __attribute__((always_inline)) void frame_set(const dem *d, int i, double C0, double S,
                                                             water_frame *w)
{
    const ij_vec3 n = d->ez[i], e1 = d->ex[i], e2 = d->ey[i];
    w->mu = n.z - S * n.x;
    w->A = e1.z - S * e1.x;
    w->B = e2.z - S * e2.x;
    w->ian = 1.0 / fabs(w->mu);
    w->G = sqrt(w->A * w->A + w->B * w->B);
    w->a0 = C0 * w->ian;
    w->g = w->G * w->ian;
}

/* Nearly level floes: within 2 deg of the water plane (g <= 0.035), and the
 * tilt moves the water line over the floe by less than 0.3 of its distance
 * to the faces, g (R1 + R2) < 0.3 (R2 - |a0|) (strict: u_k > 0; then
 * |a0| < R2, inside the exact bounds of submerged_general): the series in
 * the tilt instead of 4 rays (one flat ray, rim_level). Returns 0 (nothing
 * written) for the other floes and for floes on edge (|mu| < 1e-6: the frame
 * divides by mu). Its moment along the tilt is g Mug, so the arm's part
 * along the tilt direction, g Mug / (V G) = Mug / (V |mu|), needs no
 * division by G. Inline, without calls: the common partly submerged floe. */
static inline __attribute__((always_inline)) int submerged_level(const dem *d, int i, double C0, double S,
                                                                  double *Vs, ij_vec3 *arm)
{
    water_frame w;
    frame_set(d, i, C0, S, &w);
    const double R1 = d->r1[i], R2 = d->r2[i];
    if (!(fabs(w.mu) >= 1e-6 && w.g <= 0.035 && w.g * (R1 + R2) < 0.3 * (R2 - fabs(w.a0)))) return 0;
    double V, Mug, Mn;
    rim_level(w.a0, w.g, R1, R2, &V, &Mug, &Mn);
    if (!(V > 0)) {
        *arm = v3(0, 0, 0);
        *Vs = 0.0;
        return 1;
    }
    double iv = 1.0 / V, su = Mug * w.ian * iv, sn = (w.mu > 0 ? Mn : -Mn) * iv;
    /* ex (su A) + ey (su B) + ez sn, the operations of v3_scale and v3_add
     * per lane (the same bits), the axes loaded again as vectors (not kept
     * in registers from frame_set) */
    const dem_v4 am = (FL_LD3(d->ex[i]) * DEM_B4(su * w.A) + FL_LD3(d->ey[i]) * DEM_B4(su * w.B)) +
                     FL_LD3(d->ez[i]) * DEM_B4(sn);
    *arm = v3(am[0], am[1], am[2]);
    *Vs = V;
    return 1;
}

/* The floe crosses the water plane (|C0| < its extent) and is not nearly
 * level (or naz > 0): on edge the Gauss prisms, else the exact bounds,
 * then the rays. naz = 0: the model's rays; else naz rays with cosines cs
 * (tests). */
static __attribute__((noinline)) double submerged_general(const dem *d, int i, double C0, double S, int naz,
                                                          const double *cs, ij_vec3 *arm)
{
    water_frame w;
    frame_set(d, i, C0, S, &w);
    const double R1 = d->r1[i], R2 = d->r2[i], a0 = w.a0, g = w.g;
    if (fabs(w.mu) < 1e-6)
        return submerged_edge(d, d->x[i], d->ez[i], d->ex[i], d->ey[i], R1, R2, C0, S, w.mu, arm);
    /* exact bounds: lam_s + g xi over the floe lies within +-(R1 g + R2 sqrt(1 + g^2)) */
    double ext = R1 * g + R2 * sqrt(1 + g * g);
    if (a0 >= ext) {
        *arm = v3(0, 0, 0);
        return d->vol[i];
    }
    if (a0 <= -ext) {
        *arm = v3(0, 0, 0);
        return 0.0;
    }
    static const double c4[2] = {M_SQRT1_2, -M_SQRT1_2};
    if (naz == 0) {
        /* Floes within 2 deg of the water plane (g <= 0.035) with the
         * plane off both faces: 4 rays (two evaluations). The ray
         * integrals are then analytic in k = g cos(phi): the trapezoid
         * error is of the 4th order in g in the volume, the 3rd in the
         * moment (docs/model.md (part 3)); others: the scene's count. */
        if (g <= 0.035 && fabs(a0) + g * R1 <= R2) {
            naz = 4;
            cs = c4;
        } else {
            naz = d->P.buoyancy_azimuth;
            cs = d->qcos;
        }
    }
    double Mu, Mn, V = submerged_rays(a0, g, R1, R2, naz, cs, &Mu, &Mn);
    if (!(V > 0)) {
        *arm = v3(0, 0, 0);
        return 0.0;
    }
    /* tilt direction in the world: (A e1 + B e2) / G (any in-plane unit
     * vector when G = 0: then Mu = 0) */
    double iv = 1.0 / V, su = w.G > 0 ? Mu * iv / w.G : 0.0, sn = (w.mu > 0 ? Mn : -Mn) * iv;
    *arm = v3_add(v3_add(v3_scale(d->ex[i], su * w.A), v3_scale(d->ey[i], su * w.B)), v3_scale(d->ez[i], sn));
    return V;
}

/* The floe crosses the water plane: submerged volume and arm (the model's
 * rule for naz = 0, see the file comment and dem_fluid.h). */
static double submerged_partial(const dem *d, int i, double C0, double S, int naz, const double *cs, ij_vec3 *arm)
{
    double V;
    if (naz == 0 && submerged_level(d, i, C0, S, &V, arm)) return V;
    return submerged_general(d, i, C0, S, naz, cs, arm);
}

double dem_submerged(const dem *d, int i, double H0, double S, int naz, ij_vec3 *arm)
{
    double C0 = H0 - d->x[i].z, hz = vertical_extent(d, i, S);
    *arm = v3(0, 0, 0);
    if (C0 >= hz) return d->vol[i];
    if (C0 <= -hz) return 0.0;
    if (naz == 0) return submerged_partial(d, i, C0, S, 0, NULL, arm);
    double *cs = malloc((size_t)naz * sizeof(double));
    for (int a = 0; a < naz; a++) cs[a] = cos((a + 0.5) * 2 * M_PI / naz);
    double V = submerged_partial(d, i, C0, S, naz, cs, arm);
    free(cs);
    return V;
}

/* Water drag (eq 6) on floe i, exposed, with frac = Vs / V > 0 of its
 * volume submerged (the caller's division; 1 when fully submerged, which
 * is vol / vol: the same bits): written into fk[DEM_F_DRAG] and added to
 * ff (out of line, and called last by its callers, so that the common path
 * keeps nothing across it) */
static __attribute__((noinline)) void water_drag(dem *d, int i, double frac, double U, dem_floe_acc *a)
{
    /* the vec3 as 4-lane vectors (x, y, z, z), the operations of ij_vec.h
     * per component (the same bits); lane 3 is not read back */
    const ij_vec3 v = d->v[i], ez = d->ez[i], ff = a->ff;
    const dem_v4 V = {v.x - U, v.y, v.z, v.z}; /* floe relative to the water */
    const dem_v4 n = {ez.x, ez.y, ez.z, ez.z};
    const dem_v4 Vn = V * n;
    const double vn = (Vn[0] + Vn[1]) + Vn[2];
    const dem_v4 Vt = V + n * (-vn), Vt2 = Vt * Vt;
    double R = d->r1[i] + d->r2[i];
    double A = M_PI * R * R;
    double kq = -0.5 * d->rho_w * A * frac;
    const double ct = kq * d->P.cd_tangential * sqrt((Vt2[0] + Vt2[1]) + Vt2[2]);
    const dem_v4 Fd = n * (kq * d->P.cd_normal * fabs(vn) * vn) + Vt * ct;
    a->fk[DEM_F_DRAG] = v3(Fd[0], Fd[1], Fd[2]);
    a->ff = v3(ff.x + Fd[0], ff.y + Fd[1], ff.z + Fd[2]);
}

/* Forces of floe i with Vs submerged but the drag (water_drag adds it);
 * returns the x and z of the force acting at the centre of buoyancy
 * (buoyancy (0, 0, fb), slope pressure and seepage along x), for the
 * caller's moment. The outputs of dem_fluid: these, tf (the callers) and
 * water_drag. */
static inline void fluid_forces(dem *d, int i, double Vs, double vp, double S, double *fx, double *fz,
                                dem_floe_acc *a)
{
    a->vsub = Vs;
    ij_vec3 *fk = a->fk;
    const double g = d->g;
    /* seepage: c (v_p - u)|v_p - u| per m^3 of solid ice, u the floe's
     * velocity along x (ij_seepage.h; docs/model.md part 3 section 4,
     * "Porous drag", and part 2 section 11) */
    /* plus the flow's under-ice shear on the ice, per m^3 of solid ice
     * (part 2 section 11: spread over the section's submerged ice) */
    const double sh = d->water_uniform ? d->water0[4] : d->wat[i].sh;
    double fb = d->rho_w_g * Vs, fpr = -fb * S, fs = (ij_porous_force(d->porous_c, vp, d->v[i].x) + sh) * Vs;
    /* only the components that are not zero: the caller (gather_floe in
     * dem_integrate.c) has zeroed the floe's fk entries of every kind but the
     * contacts before dem_floe_walls and dem_fluid, and no one else writes
     * these kinds (the drag: water_drag, after this) */
    fk[DEM_F_BUOYANCY].z = fb;
    fk[DEM_F_PRESSURE].x = fpr;
    fk[DEM_F_POROUS].x = fs;
    fk[DEM_F_GRAVITY].z = -d->mass[i] * g;
    double x = fpr + fs;
    a->ff = v3(x, 0, fb);
    *fx = x;
    *fz = fb;
}

/* The heave of floe i, cut by the waterline: added mass and radiation
 * damping of a floating disc of the floe's outer radius a (docs/model.md
 * (part 3) "Heave"). Of waterplane A = pi a^2, mass m, heave velocity w:
 *   added mass    m_a = C_a (4/3) rho_w a^3
 *                 (a disc normal to itself in unbounded fluid has (8/3)
 *                 rho_w a^3, Newman 1977 sec. 4.13; the free surface at the
 *                 heave frequencies of floes, ka ~ 1, is taken as its high-
 *                 frequency limit phi = 0, which halves it)
 *   natural frequency w0^2 = rho_w g A / (m + m_a), k = w0^2 / g (deep water)
 *   damping       F = -B w, B = C_r rho_w w0^3 A^2 / (2 g) [2 J1(ka) / (ka)]^2 e^(-2 k d)
 *                 (Haskind's relation B = k |X|^2 omega / (2 rho_w g^2) with
 *                 the Froude-Krylov heave force X = rho_w g A e^(-kd) 2 J1(ka)/(ka)
 *                 of a flat-bottomed body of draft d = (rho_i/rho_w) 2 R2;
 *                 Newman 1962, Newman 1977 sec. 6.19-6.20)
 * The added mass is implicit: the floe's whole vertical force F_z (contacts,
 * fluid, gravity, damping: dem_fluid runs last) becomes F_z m / (m + m_a),
 * the reaction -m_a F_z / (m + m_a) of the water accelerated with it, so
 * that the step's dv_z = dt F_z / (m + m_a) in every integrator path. Both
 * terms are the water's dynamic pressure on the floe: they go into the
 * pressure kind's z (its x is the slope pressure; the drag kind stays eq 6's
 * alone, which the sections' drag and the exposure read) and ff, so the
 * energy book counts them as fluid work: the damping's dissipation and the
 * kinetic energy handed to and taken back from the water. */
static __attribute__((noinline)) void heave_water(dem *d, int i, dem_floe_acc *a)
{
    const double ca = d->P.heave_added_mass, cr = d->P.heave_radiation;
    if (d->held[i] || (ca == 0 && cr == 0)) return;
    const double rw = d->rho_w, g = d->g, ra = d->rout[i], m = d->mass[i];
    const double A = M_PI * ra * ra, ma = ca * (4.0 / 3.0) * rw * ra * ra * ra, mt = m + ma;
    const double w02 = rw * g * A / mt, w0 = sqrt(w02), k = w02 / g, ka = k * ra;
    const double fk = 2.0 * j1(ka) / ka, dr = d->rho_i / rw * 2.0 * d->r2[i];
    const double B = cr * rw * w02 * w0 * A * A / (2.0 * g) * fk * fk * exp(-2.0 * k * dr);
    const double fb = -B * d->v[i].z;
    const double fz = a->fe.z + a->fd.z + a->ft.z + a->ff.z + a->fk[DEM_F_GRAVITY].z + fb;
    const double fh = fb - ma / mt * fz;
    a->fk[DEM_F_PRESSURE].z += fh;
    a->ff.z += fh;
}

/* Forces and moment of a partly submerged floe (Vs at the arm) */
static inline __attribute__((always_inline)) void fluid_forces_arm(dem *d, int i, double Vs, ij_vec3 arm, double U,
                                                                   double vp, double S, dem_floe_acc *a)
{
    double fx, fz;
    fluid_forces(d, i, Vs, vp, S, &fx, &fz, a);
    d->tf[i] = v3(arm.y * fz, arm.z * fx - arm.x * fz, -arm.y * fx); /* arm x (fx, 0, fz) */
    if (Vs > 0 && d->exposed[i]) water_drag(d, i, Vs / d->vol[i], U, a);
    heave_water(d, i, a);
}

/* The partly submerged floes that are not nearly level (out of line) */
static __attribute__((noinline)) void fluid_general(dem *d, int i, double C0, double U, double vp, double S,
                                                    dem_floe_acc *a)
{
    ij_vec3 arm;
    double Vs = submerged_general(d, i, C0, S, 0, NULL, &arm);
    fluid_forces_arm(d, i, Vs, arm, U, vp, S, a);
}

/* Out of line, so that the common path (fully submerged or dry) saves no
 * registers for it; the nearly level floes (most of the partly submerged
 * ones) without calls, the others by a tail call. */
static __attribute__((noinline)) void fluid_partial(dem *d, int i, double C0, double U, double vp, double S,
                                                    dem_floe_acc *a)
{
    ij_vec3 arm;
    double Vs;
    if (submerged_level(d, i, C0, S, &Vs, &arm)) {
        fluid_forces_arm(d, i, Vs, arm, U, vp, S, a);
        return;
    }
    fluid_general(d, i, C0, U, vp, S, a);
}

/* Buoyancy, gravity, slope pressure, porous drag on every submerged floe;
 * water drag (eq 6) on exposed ones. Writes floe i only. Buoyancy, slope
 * pressure and seepage act at the centre of buoyancy, drag at the centre.
 * Called by gather_floe (dem_integrate.c) right after dem_floe_walls, which leaves
 * the floe's half height in a->zext, and with a->fk's entries of the
 * water's kinds zeroed (fluid_forces writes only the nonzero parts). */
void dem_fluid(dem *d, int i, double H, double U, double vp, double S, dem_floe_acc *a)
{
    /* vertical_extent from a->zext: the same expression (R1 sqrt(1 - n_z^2) + R2) + |S| R_out */
    double C0 = H - d->x[i].z, hz = a->zext + fabs(S) * d->rout[i], fx, fz;
    if (!(C0 >= hz) && !(C0 <= -hz)) {
        fluid_partial(d, i, C0, U, vp, S, a);
        return;
    }
    /* fully submerged or dry (most of a jam): no quadrature, no moment */
    const double Vs = C0 >= hz ? d->vol[i] : 0.0;
    fluid_forces(d, i, Vs, vp, S, &fx, &fz, a);
    d->tf[i] = v3(0, 0, 0);
    if (Vs > 0 && d->exposed[i]) water_drag(d, i, 1.0, U, a); /* (Vs / vol = vol / vol = 1) */
}
