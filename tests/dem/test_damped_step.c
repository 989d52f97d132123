/* The stable step with the damping (dem_stable_step, dem.c). The DEM's step
 * is central differences with the dashpot on the half step before:
 *   v+ = v- + dt (-k x - c v-)/m,  x+ = x + dt v+.
 * On (x, v-) its matrix [[1 - W^2, dt (1 - a)], [-w0^2 dt, 1 - a]]
 * (W = w0 dt, a = 2 z W) has trace 2 - W^2 - a and determinant 1 - a; the
 * Jury conditions |det| < 1, |trace| < 1 + det give W < 2 (sqrt(1 + z^2) - z).
 * The dashpot is 2 zeta sqrt(m k) with m the pair's translational mass,
 * while a floe struck at its rim answers with the lighter m_r =
 * m / (1 + m r^2 / I1): its mode's damping ratio is z = zeta sqrt(m / m_r).
 * At restitution 0.05 (zeta = 0.69, z = 1.55 for the Table 1 floe) the
 * bound is W < 0.59, below the accuracy check's W <= dt_fraction (up to 1).
 * Checked: (1) a step below the accuracy bound but above the damped one is
 * refused; (2) at 0.9 of the damped bound a tilted floe dropped on the bed
 * (its rim strikes first) leaves with no more energy than it came with, and
 * never holds more during the contact. */
#include <string.h>

#include "dem_test_util.h"
#include "ij_test.h"

static dem *open_dem(dem_fixture *f, double dt)
{
    char yaml[1024];
    snprintf(yaml, sizeof yaml,
             "name: damped\n"
             "time: {duration: 10, dt_couple: 0.1}\n"
             "channel: {shape: rectangular, length: 40, spacing: 4, slope: 0, z_downstream: 100,"
             " manning_n: 0.03, bottom_width: 40, bank_height: 20}\n"
             "ice:\n"
             "  gravity: 0\n"
             "  floe: {diameter: 2.6, thickness: 0.6}\n"
             "  contact: {kn: 1.0e6, restitution: 0.05}\n"
             "  numerics: {dt: %.17g, dt_fraction: 1.0}\n"
             "prescribed_flow: {stage: 90}\n",
             dt);
    if (ij_scene_load_string(&f->s, "damped.yaml", yaml, ".") != 0) exit(1);
    if (ij_channel_build(&f->s, &f->ch) != 0) exit(1);
    f->d = dem_create(&f->s, &f->ch);
    return f->d;
}

int main(void)
{
    ij_log_set_level(IJ_LOG_ERROR);
    const double kn = 1e6, e = 0.05;
    /* the Table 1 floe (shape functions checked by dem_float/dem_rotation) */
    double I1, I3;
    const double m = 900 * dem_shape_volume(T1_R1, T1_R2);
    dem_shape_inertia(T1_R1, T1_R2, &I1, &I3);
    I1 *= 900;
    I3 *= 900;
    const double r = T1_R1 + T1_R2, mr = m / (1 + m * r * r / I1);
    const double zeta = -log(e) / sqrt(M_PI * M_PI + log(e) * log(e));
    /* the check's mode: two such floes struck at the rim, pair masses m/2, m_r/2 */
    const double z = zeta * sqrt(m / mr), w0 = sqrt(kn / (0.5 * mr));
    const double dt_damped = 2 / w0 * (sqrt(1 + z * z) - z), dt_old = 1.0 / w0;
    printf("zeta %.4f, mode damping ratio %.4f; damped stable step %.6f s, accuracy bound %.6f s\n", zeta, z,
           dt_damped, dt_old);
    IJ_CHECK(dt_damped < 0.9 * dt_old); /* the case below is one the old check accepted */

    /* (1) just below the old bound, above the damped one: refused */
    dem_fixture f;
    IJ_CHECK(open_dem(&f, 0.95 * dt_old) == NULL);
    if (f.d) dem_free(f.d);
    ij_channel_free(&f.ch);
    ij_scene_free(&f.s);

    /* (2) at 0.9 of the damped bound: a floe tilted 10 degrees about x falls
     * at 1 m/s onto the bed (z = 100 m), its lowest rim 1 mm above it */
    if (!open_dem(&f, 0.9 * dt_damped)) return ij_test_finish("dem_damped_step");
    dem_set_uniform_water(f.d, 90, 0, 0, 0);
    const double th = 10 * M_PI / 180;
    const double zc = 100 + T1_R1 * sin(th) + T1_R2 * cos(th) + T1_R2 * 0 + 1e-3;
    const int id = dem_add_floe(f.d, T1_D, T1_H, v3(20, 0, zc), v3(0, 0, -1), q4(cos(th / 2), sin(th / 2), 0, 0),
                                v3(0, 0, 0));
    (void)id;
    dem_energy en;
    dem_energy_now(f.d, &en);
    const double e0 = en.kinetic + en.elastic;
    double emax = e0;
    int ok = 1;
    for (int s = 0; s * 0.9 * dt_damped < 1.0; s++) {
        if (dem_step(f.d) != 0) {
            ok = 0;
            break;
        }
        dem_energy_now(f.d, &en);
        emax = fmax(emax, en.kinetic + en.elastic);
    }
    dem_energy_now(f.d, &en);
    printf("initial %.3f J, largest during the impact %.3f J, after %.3f J (elastic %.3g J)\n", e0, emax,
           en.kinetic + en.elastic, en.elastic);
    IJ_CHECK(ok);
    /* the energy's own rounding: 1e-9 of it */
    IJ_CHECK(emax <= e0 * (1 + 1e-9));
    IJ_CHECK(en.kinetic + en.elastic <= e0);
    fixture_close(&f);
    return ij_test_finish("dem_damped_step");
}
