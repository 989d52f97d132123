/* Buoyancy internals of dem_fluid.c that the tests check directly
 * (tests/dem/test_numerics.c, tests/dem/test_buoyancy.c). */
#ifndef DEM_FLUID_H
#define DEM_FLUID_H

#include "dem_internal.h"

/* atan2(y, x) for y, x >= 0, not both 0 (an angle in [0, pi/2]), inline.
 * The argument is folded onto [0, 0.66] (lo/hi, or (lo - hi)/(lo + hi)
 * shifted by pi/4, one division either way) and atan there is Cephes' 4/5
 * rational in r^2 (S. L. Moshier, Cephes Math Library, atan.c: the same
 * coefficients; relative error ~1e-16 on the folded range). The libm call
 * it replaces cost ~140 instructions; this ~30. test_numerics checks it
 * against libm atan2 on a dense grid of the quarter plane (|error| <
 * 4.5e-16 rad). */
static inline double dem_atan2_pos(double y, double x)
{
    const int swap = y > x;
    const double lo = swap ? x : y, hi = swap ? y : x;
    const int big = lo > 0.66 * hi;
    const double r = big ? (lo - hi) / (lo + hi) : lo / hi;
    const double z = r * r;
    const double p = (((-8.750608600031904122785E-1 * z - 1.615753718733365076637E1) * z -
                       7.500855792314704667340E1) * z - 1.228866684490136173410E2) * z -
                     6.485021904942025371773E1;
    const double q = ((((z + 2.485846490142306297962E1) * z + 1.650270098316988542046E2) * z +
                       4.328810604912902668951E2) * z + 4.853903996359136964868E2) * z +
                     1.945506571482613964425E2;
    /* 6.123233995736766e-17: pi/2 - double(pi/2), the bits M_PI_2 lacks */
    double a = r + r * (z * p / q);
    if (big) a = M_PI_4 + (a + 3.061616997868383e-17);
    return swap ? M_PI_2 - (a - 6.123233995736766e-17) : a;
}

/* Submerged volume of floe i below the plane z = H0 + S (x - x_c) (m^3),
 * and the arm from the floe centre to the centroid of the submerged part
 * (m). naz = 0: the model's choice (nearly level floes: the series in the
 * tilt; 4 rays when the floe is within 2 deg of the water plane and the
 * plane misses both faces; else buoyancy_azimuth rays); naz > 0: that many
 * rays (tests: convergence of the azimuthal sum). */
double dem_submerged(const dem *d, int i, double H0, double S, int naz, ij_vec3 *arm);

#endif
