/* Numerical shortcuts of the DEM's inner loops against exact answers:
 *  - ij_sincos (inline series used by the buoyancy rim quadrature and the
 *    rotation update) against libm sin/cos on [-pi/2, pi/2];
 *  - dem_atan2_pos (inline atan2 of the buoyancy kinks) against libm atan2
 *    over the quarter plane;
 *  - dem_disk_dist2_lower (early rejection of listed pairs that are apart)
 *    must never exceed the true squared distance of two disks, computed
 *    here by alternating projections run to convergence (convex sets: they
 *    converge to the closest pair; 20000 iterations, stopped below 1e-15 m
 *    of movement), for random sizes, tilts and offsets, and it must be
 *    useful: reject most of a set of clearly separated pairs. */
#include "dem_fluid.h"
#include "dem_internal.h"
#include "dem_test_util.h"
#include "ij_test.h"


int main(void)
{
    ij_test_seed(12345);
    /* ij_sincos: 2e6 points; libm is correctly rounded to < 1 ulp, the series
     * adds a few roundings: 4e-16 absolute (values <= 1) */
    double es = 0, ec = 0;
    for (int k = 0; k <= 2000000; k++) {
        double x = -M_PI_2 + k * (M_PI / 2000000), s, c;
        ij_sincos(x, &s, &c);
        es = fmax(es, fabs(s - sin(x)));
        ec = fmax(ec, fabs(c - cos(x)));
    }
    printf("ij_sincos: max |error| sin %.3g, cos %.3g\n", es, ec);
    IJ_CHECK(es < 4e-16);
    IJ_CHECK(ec < 4e-16);
    {   /* outside the series range it falls back to libm exactly */
        double s, c;
        ij_sincos(2.5, &s, &c);
        IJ_CHECK(s == sin(2.5) && c == cos(2.5));
    }

    /* q4_exp_half against libm's cos(a/2), sin(a/2)/a on both branches
     * (series below |h| = 0.1 rad, ij_sincos above): the series' omitted
     * terms are < 3e-20, so the error is rounding only; 4e-16 as above.
     * q4_renormalize: exact normalisation of a near-unit product to 2 ulp. */
    {
        double eq = 0, en = 0;
        for (int k = 0; k < 200000; k++) {
            double a = k < 100000 ? 0.1 * urand() : 0.1 + 2.0 * urand();
            ij_vec3 u = runit(), h = v3_scale(u, a);
            ij_quat e = q4_exp_half(h);
            double an = v3_norm(h);
            double sref = sin(0.5 * an) / an, cref = cos(0.5 * an);
            eq = fmax(eq, fabs(e.w - cref));
            eq = fmax(eq, fmax(fabs(e.x - h.x * sref), fmax(fabs(e.y - h.y * sref), fabs(e.z - h.z * sref))));
            ij_quat q = q4_normalize(q4(urand() - 0.5, urand() - 0.5, urand() - 0.5, urand() - 0.5));
            ij_quat p = q4_mul(q, e), r = q4_renormalize(p);
            double nn = sqrt(p.w * p.w + p.x * p.x + p.y * p.y + p.z * p.z);
            en = fmax(en, fmax(fmax(fabs(r.w - p.w / nn), fabs(r.x - p.x / nn)),
                               fmax(fabs(r.y - p.y / nn), fabs(r.z - p.z / nn))));
        }
        printf("q4_exp_half: max |error| %.3g; q4_renormalize: %.3g\n", eq, en);
        IJ_CHECK(eq < 4e-16);
        IJ_CHECK(en < 4.5e-16);
        ij_quat far = q4_renormalize(q4(2, 0, 0, 0)); /* far from unit: exact branch */
        IJ_CHECK(far.w == 1.0 && far.x == 0.0);
    }

    /* dem_atan2_pos: 4e6 directions evenly in angle (every branch: lo/hi
     * <= 0.66, the pi/4 fold above it, swapped octant), unit and scaled
     * lengths, the axes exactly, and random (y, x) pairs; libm's atan2 is
     * within 1 ulp: 4.5e-16 rad covers both */
    {
        double ea = 0;
        for (int k = 0; k <= 4000000; k++) {
            double t = k * (M_PI_2 / 4000000), s = k == 4000000 ? 1.0 : sin(t), c = k == 4000000 ? 0.0 : cos(t);
            double sc = k % 3 ? 1.0 : (k % 2 ? 3e-3 : 7e2);
            ea = fmax(ea, fabs(dem_atan2_pos(s * sc, c * sc) - atan2(s * sc, c * sc)));
        }
        for (int k = 0; k < 1000000; k++) {
            double y = urand(), x = urand() * (k % 2 ? 1 : 1e-3);
            ea = fmax(ea, fabs(dem_atan2_pos(y, x) - atan2(y, x)));
        }
        printf("dem_atan2_pos: max |error| %.3g rad\n", ea);
        IJ_CHECK(ea < 4.5e-16);
        IJ_CHECK(dem_atan2_pos(0.0, 1.0) == 0.0);
        IJ_CHECK(fabs(dem_atan2_pos(1.0, 0.0) - M_PI_2) <= 2.3e-16);
        IJ_CHECK(fabs(dem_atan2_pos(1.0, 1.0) - M_PI_4) <= 1.2e-16);
    }

    /* disk lower bound: 20000 random pairs (Table-1-like sizes, any tilt,
     * offsets up to 3.5 m), half of them nearly coplanar like a jam */
    int bad = 0, far = 0, rejected = 0;
    double worst = 0;
    for (int k = 0; k < 20000; k++) {
        double Ra = 0.7 + 0.6 * urand(), Rb = 0.7 + 0.6 * urand();
        ij_vec3 na = runit(), nb;
        if (k % 2) { /* nearly coplanar: tilt within 10 deg */
            na = v3_unit_or(v3_add(v3(0, 0, 1), v3_scale(runit(), 0.17 * urand())), 1e-12, v3(0, 0, 1));
            nb = v3_unit_or(v3_add(v3(0, 0, 1), v3_scale(runit(), 0.17 * urand())), 1e-12, v3(0, 0, 1));
        } else {
            nb = runit();
        }
        ij_vec3 ca = v3(0, 0, 0), dab = v3_scale(runit(), 3.5 * urand());
        if (k % 2) dab.z *= 0.3; /* layers */
        double lb2 = dem_disk_dist2_lower(dab, na, nb, Ra, Rb);
        double t2 = ref_disk_dist2(ca, na, Ra, v3_add(ca, dab), nb, Rb);
        /* the bound may not exceed the true distance; 1e-12 m^2 covers the
         * convergence of the reference (movement < 1e-15 m per iteration) */
        if (lb2 > t2 + 1e-12) bad++;
        if (lb2 - t2 > worst) worst = lb2 - t2;
        if (t2 > 0.8 * 0.8) { /* apart by more than 0.8 m: the jam's swept radii 0.6 m */
            far++;
            if (lb2 > 0.6 * 0.6) rejected++;
        }
    }
    printf("disk lower bound: %d of 20000 above the true distance (worst excess %.3g m^2); rejects %d of %d "
           "pairs apart by > 0.8 m\n", bad, worst, rejected, far);
    IJ_CHECK(bad == 0);
    /* usefulness: most clearly separated pairs are rejected without the
     * projections (in the bench jam the bound rejects 99 % of the listed
     * pairs that are apart but pass the sphere test) */
    IJ_CHECK(rejected > 0.5 * far);
    return ij_test_finish("dem_numerics");
}
