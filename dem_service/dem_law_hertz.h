/* The Hertz-Mindlin contact law with Coulomb friction (the `gran model
 * hertz` of LIGGGHTS), scalar and 4-lane forms: docs/model.md (part 3)
 * "Hertz-Mindlin". Of one sample of overlap del > 0 and approach speed vapp:
 *   elastic  f_e = (4/3) E* sqrt(R* del) del               (Hertz; Johnson 1985)
 *   damping  f_d = 2 sqrt(5/6) zeta sqrt(S_n m*) vapp,
 *            S_n = 2 E* sqrt(R* del)                        (Tsuji et al. 1992)
 *   no tension: f_d = -f_e when f_e + f_d < 0,
 *   stored energy (2/5) f_e del;
 * tangential spring k_t = 8 G* sqrt(R* del) (Mindlin 1949), dashpot
 * 2 sqrt(5/6) zeta sqrt(k_t m*), at the contact's largest overlap.
 * E*, G* of ice on ice (E / (2 (1 - nu^2)), G / (2 (2 - nu)), G = E / (2 (1 +
 * nu))) or of ice on a rigid body (twice those); R* = R / 2 floe on floe, R
 * on a fixed body (R: ice.contact.hertz_radius). The pair's constants are
 * K = {k, c}: f_e = k sqrt(del) del, f_d = c del^(1/4) vapp with
 * k = (4/3) E* sqrt(R*), c = sqrt(m* cc), cc = (2 sqrt(5/6) zeta)^2 2 E* sqrt(R*)
 * (hertz_setup). Called only through dem_law.h. */
#ifndef DEM_LAW_HERTZ_H
#define DEM_LAW_HERTZ_H

#include "dem_internal.h"
#include "dem_v4.h"

#include <math.h>

/* the constants of the law from the scene (dem_law_setup) */
static inline void hertz_setup(dem *d)
{
    const double E = d->P.youngs_modulus, nu = d->P.poisson_ratio, G = E / (2.0 * (1.0 + nu));
    const double R = d->P.hertz_radius > 0 ? d->P.hertz_radius : 0.5 * d->P.diameter;
    for (int s = 0; s < 2; s++) { /* s = 0: floe on floe; 1: floe on a fixed (rigid) body */
        const double es = (s ? 1.0 : 0.5) * E / (1.0 - nu * nu), rs = s ? R : 0.5 * R;
        const double z = 2.0 * sqrt(5.0 / 6.0) * d->zeta;
        d->hz_k[s] = (4.0 / 3.0) * es * sqrt(rs);
        d->hz_cc[s] = z * z * 2.0 * es * sqrt(rs);
    }
    const double gs_over_es = G * (1.0 - nu * nu) / (E * (2.0 - nu)); /* G* / E*, the same in both cases */
    d->hz_ktr = 6.0 * gs_over_es;                                      /* 8 G* / ((4/3) E*) */
    d->hz_ctr = sqrt(4.0 * gs_over_es);                                /* sqrt(8 G* / (2 E*)) */
}

static inline __attribute__((always_inline)) void hertz_pair(const dem *d, double meff, int fixed, double *k,
                                                             double *c)
{
    *k = d->hz_k[fixed];
    *c = sqrt(meff * d->hz_cc[fixed]);
}
static inline __attribute__((always_inline)) void hertz_pair4(const dem *d, dem_v4 meff, dem_v4 *k, dem_v4 *c)
{
    *k = DEM_B4(d->hz_k[0]);
    *c = v4_sqrt(meff * DEM_B4(d->hz_cc[0]));
}

/* one sample's forces weighted by del */
static inline __attribute__((always_inline)) void hertz_w(double k, double c, double del, double vapp, double *fe,
                                                          double *fd)
{
    const double q = sqrt(del);
    *fe = k * q * del * del;
    *fd = c * sqrt(q) * del * vapp;
    if (*fe + *fd < 0) *fd = -*fe; /* no tension */
}
static inline __attribute__((always_inline)) void hertz_w4(dem_v4 k, dem_v4 c, dem_v4 del, dem_v4 vapp, dem_v4 *fe,
                                                           dem_v4 *fd)
{
    const dem_v4 q = v4_sqrt(del);
    *fe = k * q * del * del;
    *fd = v4_max(-*fe, c * v4_sqrt(q) * del * vapp);
}
/* one sample's forces (a contact of one sample) */
static inline __attribute__((always_inline)) void hertz_1(double k, double c, double del, double vapp, double *fe,
                                                          double *fd)
{
    const double q = sqrt(del);
    *fe = k * q * del;
    *fd = c * sqrt(q) * vapp;
    if (*fe + *fd < 0) *fd = -*fe; /* no tension */
}
static inline __attribute__((always_inline)) void hertz_1_4(dem_v4 k, dem_v4 c, dem_v4 del, dem_v4 vapp,
                                                            dem_v4 *fe, dem_v4 *fd)
{
    const dem_v4 q = v4_sqrt(del);
    *fe = k * q * del;
    *fd = v4_max(-*fe, c * v4_sqrt(q) * vapp);
}
/* the stored normal energy of a sample: (2/5) f_e del */
#define HERTZ_EFAC 0.4
/* tangential stiffness 8 G* sqrt(R* dmax) = hz_ktr k sqrt(dmax); dashpot
 * 2 sqrt(5/6) zeta sqrt(k_t m*) = c dmax^(1/4) hz_ctr */
static inline __attribute__((always_inline)) double hertz_kt(const dem *d, double k, double dmax)
{
    return d->hz_ktr * k * sqrt(dmax);
}
static inline __attribute__((always_inline)) double hertz_ct(const dem *d, double c, double dmax)
{
    return c * sqrt(sqrt(dmax)) * d->hz_ctr;
}
static inline __attribute__((always_inline)) dem_v4 hertz_kt4(const dem *d, dem_v4 k, dem_v4 dmax)
{
    return DEM_B4(d->hz_ktr) * k * v4_sqrt(dmax);
}
static inline __attribute__((always_inline)) dem_v4 hertz_ct4(const dem *d, dem_v4 c, dem_v4 dmax)
{
    return c * v4_sqrt(v4_sqrt(dmax)) * DEM_B4(d->hz_ctr);
}
/* the stiffness of the stable step: the tangent stiffness df_e/d del =
 * 2 E* sqrt(R* del) = (3/2) k sqrt(del) of the stiffer case (a rigid body)
 * at the largest overlap the scene allows, max_overlap x thickness */
static inline double hertz_k_stable(const dem *d)
{
    return 1.5 * d->hz_k[1] * sqrt(d->P.max_overlap * d->P.thickness);
}

#endif
