/* The linear spring-dashpot contact law with Coulomb friction (Hopkins and
 * Daly's floe-floe law; Cundall and Strack 1979), scalar and 4-lane forms:
 * docs/model.md (part 3) "Force laws". Of one sample of overlap del > 0 and
 * approach speed vapp (from the pair's constants K = {k_n, c_n}):
 *   elastic  f_e = k_n del,        damping f_d = c_n vapp,
 *   no tension: f_d = -f_e when f_e + f_d < 0,
 *   c_n = 2 zeta sqrt(m* k_n), zeta = -ln e / sqrt(pi^2 + ln^2 e),
 *   stored energy f_e del / 2;
 * tangential spring k_t = k_n kt_ratio, dashpot c_t = c_n sqrt(kt_ratio).
 * The weighted form (dem_law.h) gives del times the sample's forces (the
 * weight of a sample among several is del / sum del). Called only through
 * dem_law.h. */
#ifndef DEM_LAW_LINEAR_H
#define DEM_LAW_LINEAR_H

#include "dem_internal.h"
#include "dem_v4.h"

#include <math.h>

/* the pair's constants from its mass m* (b fixed: m* = m_a) */
static inline __attribute__((always_inline)) void lin_pair(const dem *d, double meff, double *k, double *c)
{
    *k = d->P.kn;
    *c = 2.0 * d->zeta * sqrt(meff * *k);
}
static inline __attribute__((always_inline)) void lin_pair4(const dem *d, dem_v4 meff, dem_v4 *k, dem_v4 *c)
{
    *k = DEM_B4(d->P.kn);
    *c = DEM_B4(2.0 * d->zeta) * v4_sqrt(meff * *k);
}

/* one sample's forces weighted by del: del f_e = k del^2, del f_d = c del vapp */
static inline __attribute__((always_inline)) void lin_w(double k, double c, double del, double vapp, double *fe,
                                                        double *fd)
{
    *fe = k * del * del;
    *fd = c * del * vapp;
    if (*fe + *fd < 0) *fd = -*fe; /* no tension */
}
/* (no tension as max(-fe, fd): fe + fd < 0 iff fd < -fe exactly, a rounded
 * sum being 0 only when the exact one is; equal or NaN: fd, as the test) */
static inline __attribute__((always_inline)) void lin_w4(dem_v4 k, dem_v4 c, dem_v4 del, dem_v4 vapp, dem_v4 *fe,
                                                         dem_v4 *fd)
{
    *fe = k * del * del;
    *fd = v4_max(-*fe, c * del * vapp);
}
/* one sample's forces (unweighted: a contact of one sample) */
static inline __attribute__((always_inline)) void lin_1(double k, double c, double del, double vapp, double *fe,
                                                        double *fd)
{
    *fe = k * del;
    *fd = c * vapp;
    if (*fe + *fd < 0) *fd = -*fe; /* no tension */
}
static inline __attribute__((always_inline)) void lin_1_4(dem_v4 k, dem_v4 c, dem_v4 del, dem_v4 vapp, dem_v4 *fe,
                                                          dem_v4 *fd)
{
    *fe = k * del;
    *fd = v4_max(-*fe, c * vapp);
}
/* the stored normal energy of a sample: (del f_e) del / 2 weighted, f_e del / 2 */
#define LIN_EFAC 0.5
/* the tangential spring's stiffness and dashpot at the contact's overlap dmax */
static inline __attribute__((always_inline)) double lin_kt(const dem *d, double k, double dmax)
{
    return d->P.kn * d->P.kt_ratio;
}
static inline __attribute__((always_inline)) double lin_ct(const dem *d, double c, double dmax)
{
    return c * d->sqrt_kt_ratio; /* 2 zeta sqrt(m* k_t) */
}
static inline __attribute__((always_inline)) dem_v4 lin_kt4(const dem *d, dem_v4 k, dem_v4 dmax)
{
    return DEM_B4(lin_kt(d, 0.0, 0.0));
}
static inline __attribute__((always_inline)) dem_v4 lin_ct4(const dem *d, dem_v4 c, dem_v4 dmax)
{
    return c * DEM_B4(d->sqrt_kt_ratio);
}
/* the stiffness the stable step is computed with: k_n (constant) */
static inline double lin_k_stable(const dem *d) { return d->P.kn; }

#endif
