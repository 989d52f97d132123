/* The contact law's one interface: every contact path (general, stacked,
 * edge, tilted, bed, walls, piers, barrier) turns its geometry into samples
 * (point, normal, overlap del, approach speed vapp) and asks the law, here,
 * for the pair's constants K = {k, c}, each sample's normal forces (weighted
 * by del among several samples, or alone), the stored energy and the
 * tangential spring's stiffness and dashpot. The law is chosen by the scene
 * (ice.contact.law, docs/scene-ice.md) from this table:
 *   linear         dem_law_linear.h  (the default)
 *   hertz_mindlin  dem_law_hertz.h
 * A new law is one file with the same functions and one case below.
 * docs/model.md (part 3) "Force laws". */
#ifndef DEM_LAW_H
#define DEM_LAW_H

#include "dem_law_hertz.h"
#include "dem_law_linear.h"

#define DEM_LAW_IS_LINEAR(d) ((d)->P.contact_law == IJ_LAW_LINEAR)

/* the law's constants from the scene (at creation, after d->zeta) */
static inline void dem_law_setup(dem *d)
{
    if (d->P.contact_law == IJ_LAW_HERTZ_MINDLIN) hertz_setup(d);
}

/* the pair's constants: m* its mass, fixed: b is a fixed body */
static inline __attribute__((always_inline)) void law_pair(const dem *d, double meff, int fixed, double *k,
                                                           double *c)
{
    if (DEM_LAW_IS_LINEAR(d)) lin_pair(d, meff, k, c);
    else hertz_pair(d, meff, fixed, k, c);
}
static inline __attribute__((always_inline)) void law_pair4(const dem *d, dem_v4 meff, dem_v4 *k, dem_v4 *c)
{
    if (DEM_LAW_IS_LINEAR(d)) lin_pair4(d, meff, k, c);
    else hertz_pair4(d, meff, k, c);
}
/* a sample's forces times del (one of several) */
static inline __attribute__((always_inline)) void law_w(const dem *d, double k, double c, double del, double vapp,
                                                        double *fe, double *fd)
{
    if (DEM_LAW_IS_LINEAR(d)) lin_w(k, c, del, vapp, fe, fd);
    else hertz_w(k, c, del, vapp, fe, fd);
}
static inline __attribute__((always_inline)) void law_w4(const dem *d, dem_v4 k, dem_v4 c, dem_v4 del, dem_v4 vapp,
                                                         dem_v4 *fe, dem_v4 *fd)
{
    if (DEM_LAW_IS_LINEAR(d)) lin_w4(k, c, del, vapp, fe, fd);
    else hertz_w4(k, c, del, vapp, fe, fd);
}
/* the forces of a contact of one sample */
static inline __attribute__((always_inline)) void law_1(const dem *d, double k, double c, double del, double vapp,
                                                        double *fe, double *fd)
{
    if (DEM_LAW_IS_LINEAR(d)) lin_1(k, c, del, vapp, fe, fd);
    else hertz_1(k, c, del, vapp, fe, fd);
}
static inline __attribute__((always_inline)) void law_1_4(const dem *d, dem_v4 k, dem_v4 c, dem_v4 del, dem_v4 vapp,
                                                          dem_v4 *fe, dem_v4 *fd)
{
    if (DEM_LAW_IS_LINEAR(d)) lin_1_4(k, c, del, vapp, fe, fd);
    else hertz_1_4(k, c, del, vapp, fe, fd);
}
/* the stored normal energy is efac x (sum of the samples' fe' del) / (sum del),
 * or efac fe del for one sample */
static inline __attribute__((always_inline)) double law_efac(const dem *d)
{
    return DEM_LAW_IS_LINEAR(d) ? LIN_EFAC : HERTZ_EFAC;
}
/* the tangential spring's stiffness and dashpot at the contact's largest overlap */
static inline __attribute__((always_inline)) double law_kt(const dem *d, double k, double dmax)
{
    return DEM_LAW_IS_LINEAR(d) ? lin_kt(d, k, dmax) : hertz_kt(d, k, dmax);
}
static inline __attribute__((always_inline)) double law_ct(const dem *d, double c, double dmax)
{
    return DEM_LAW_IS_LINEAR(d) ? lin_ct(d, c, dmax) : hertz_ct(d, c, dmax);
}
static inline __attribute__((always_inline)) dem_v4 law_kt4(const dem *d, dem_v4 k, dem_v4 dmax)
{
    return DEM_LAW_IS_LINEAR(d) ? lin_kt4(d, k, dmax) : hertz_kt4(d, k, dmax);
}
static inline __attribute__((always_inline)) dem_v4 law_ct4(const dem *d, dem_v4 c, dem_v4 dmax)
{
    return DEM_LAW_IS_LINEAR(d) ? lin_ct4(d, c, dmax) : hertz_ct4(d, c, dmax);
}
/* the stiffness the stable time step is computed with (dem.c) */
static inline double law_k_stable(const dem *d)
{
    return DEM_LAW_IS_LINEAR(d) ? lin_k_stable(d) : hertz_k_stable(d);
}

#endif
