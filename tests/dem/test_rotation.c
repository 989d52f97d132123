/* Torque-free rotation of the axisymmetric floe (Euler's equations):
 * kinetic energy and angular momentum are conserved, and in the body frame
 * (w1, w2) turns about the symmetry axis at Omega = (I3 - I1) w3 / I1
 * (Goldstein, Classical Mechanics, 5.6). I1, I3 here come from the test's own
 * quadrature, not from the code. */
#include "dem_test_util.h"
#include "ij_test.h"

static const char *yaml =
    "name: rot\n"
    "time: {duration: 10, dt_couple: 0.1}\n"
    "channel: {shape: rectangular, length: 40, spacing: 4, slope: 0, z_downstream: 100,"
    " manning_n: 0.03, bottom_width: 40, bank_height: 20}\n"
    "ice: {gravity: 0, numerics: {dt: 0.001}}\n"
    "prescribed_flow: {stage: 90}\n";

int main(void)
{
    ij_log_set_level(IJ_LOG_WARN);
    /* moments of inertia by midpoint quadrature of the meridian section */
    double R1 = T1_R1, R2 = T1_R2, rho = 900, I1 = 0, I3 = 0;
    {
        int N = 1500;
        double rm = R1 + R2, zz = 0;
        for (int a = 0; a < N; a++) {
            double r = (a + 0.5) * rm / N;
            for (int b = 0; b < N; b++) {
                double z = -R2 + (b + 0.5) * 2 * R2 / N, s = r - R1;
                if (s > 0 && s * s + z * z > R2 * R2) continue;
                double dV = 2 * M_PI * r * (rm / N) * (2 * R2 / N);
                I3 += rho * r * r * dV;
                zz += rho * z * z * dV;
            }
        }
        I1 = 0.5 * I3 + zz;
    }
    dem_fixture f;
    if (fixture_open(&f, yaml) != 0) return 1;
    dem_set_uniform_water(f.d, 90, 0, 0, 0);
    ij_vec3 w0 = v3(0.5, 0.3, 2.0);
    ij_quat q0 = q4_axis_angle(v3_unit_or(v3(1, 2, 0.5), 0, v3(1, 0, 0)), 0.7);
    dem_add_floe(f.d, T1_D, T1_H, v3(20, 0, 110), v3(0, 0, 0), q0, w0);
    double I1c, I3c;
    dem_floe_props(f.d, 0, NULL, NULL, &I1c, &I3c);
    /* the code's inertia against the quadrature (error ~1e-5 with N = 1500) */
    IJ_CHECK_REL(I1c, I1, 1e-4);
    IJ_CHECK_REL(I3c, I3, 1e-4);
    double E0 = 0.5 * (I1c * (w0.x * w0.x + w0.y * w0.y) + I3c * w0.z * w0.z);
    double Lb0 = sqrt(I1c * I1c * (w0.x * w0.x + w0.y * w0.y) + I3c * I3c * w0.z * w0.z);
    double Omega = (I3 - I1) * w0.z / I1;
    double phase = 0, prev = atan2(w0.y, w0.x);
    ij_vec3 Lw0 = v3(0, 0, 0);
    int nsteps = 100000;
    double emax = 0, lmax = 0, ldir = 0;
    for (int s = 0; s < nsteps; s++) {
        dem_step(f.d);
        ij_quat q;
        ij_vec3 w;
        dem_floe_state(f.d, 0, NULL, NULL, &q, &w);
        double E = 0.5 * (I1c * (w.x * w.x + w.y * w.y) + I3c * w.z * w.z);
        double Lb = sqrt(I1c * I1c * (w.x * w.x + w.y * w.y) + I3c * I3c * w.z * w.z);
        emax = fmax(emax, fabs(E - E0) / E0);
        lmax = fmax(lmax, fabs(Lb - Lb0) / Lb0);
        /* world angular momentum: body L at the half step rotated by the
         * orientation half a step back (w is a half-step velocity) */
        ij_quat qh = q4_mul(q, q4_exp_half(v3_scale(w, -0.5 * dem_dt(f.d))));
        ij_vec3 Lw = q4_rotate(qh, v3(I1c * w.x, I1c * w.y, I3c * w.z));
        if (s == 0) Lw0 = Lw;
        ldir = fmax(ldir, v3_norm(v3_sub(Lw, Lw0)) / Lb0);
        double ang = atan2(w.y, w.x), da = ang - prev;
        while (da > M_PI) da -= 2 * M_PI;
        while (da < -M_PI) da += 2 * M_PI;
        phase += da;
        prev = ang;
    }
    double T = nsteps * dem_dt(f.d);
    printf("energy drift %.2e, |L| drift %.2e, world L change %.2e; precession %.8f rad/s (theory %.8f)\n",
           emax, lmax, ldir, phase / T, Omega);
    /* the implicit midpoint rule (solved in closed form, docs/model.md part 3
     * section 2) keeps E and |L| exactly; what is left is round-off, at most
     * a few ulp a step piling up linearly: 1e5 steps x ~2e-16 = 2e-11, so the
     * tolerance 5e-11 (seen: ~3e-15, a random walk) */
    IJ_CHECK(emax < 5e-11);
    IJ_CHECK(lmax < 5e-11);
    /* the world vector L drifts with the O(dt^2) splitting of body rotation and
     * orientation update: w dt = 2e-3 over 1e5 steps -> bound 1e-3 */
    IJ_CHECK(ldir < 1e-3);
    /* precession rate: phase error of the midpoint rule ~ (Omega dt)^2/12 and
     * the quadrature's inertia error 1e-5: tolerance 1e-4 */
    IJ_CHECK_REL(phase / T, Omega, 1e-4);
    fixture_close(&f);
    return ij_test_finish("dem_rotation");
}
