/* Normal impact floe-floe and floe-wall on the Hertz-Mindlin law
 * (ice.contact.law: hertz_mindlin) against answers derived here:
 *  - undamped (e = 1): Hertz's contact time
 *      t_c = 2.868 (m*^2 / (R* E*^2 v0))^(1/5)
 *    (Johnson 1985, Contact Mechanics, 11.1: t_c = 2.94 delta* / v0 with
 *    delta* = (15 m* v0^2 / (16 E* R*^(1/2)))^(2/5)), the largest overlap
 *    delta*, and an exit speed equal to the entry speed (no dissipation);
 *  - damped (e = 0.3): the exit-speed ratio and contact time of the ODE
 *      m* x'' = -(4/3) E* sqrt(R*) x^(3/2) - 2 sqrt(5/6) zeta sqrt(2 E* sqrt(R* x) m*) x'
 *    (Tsuji et al. 1992; LIGGGHTS `gran model hertz`; the force clipped at
 *    zero: no tension, so the contact ends when the force does, before the
 *    overlap, and the exit-speed ratio is above e, as for the linear law),
 *    integrated by RK4 in the test (step 1e-7 s, 2e5 steps a contact).
 * E*, R*: ice on ice E / (2 (1 - nu^2)), R / 2; ice on a rigid barrier
 * E / (1 - nu^2), R (R = ice.contact.hertz_radius). */
#include <stdio.h>
#include <string.h>

#include "dem_test_util.h"
#include "ij_test.h"

static const double E = 5.0e8, NU = 0.33, RH = 1.3;

/* wall = 0: floe A hits floe B at rest; wall = 1: floe hits the barrier */
static void run(int wall, double e_n, double *tc, double *e, double *dmax)
{
    char yaml[1024];
    snprintf(yaml, sizeof yaml,
             "name: hertz\n"
             "time: {duration: 10, dt_couple: 0.1}\n"
             "channel: {shape: rectangular, length: 40, spacing: 4, slope: 0, z_downstream: 100,"
             " manning_n: 0.03, bottom_width: 40, bank_height: 20}\n"
             "ice:\n"
             "  gravity: 0\n"
             "  contact: {law: hertz_mindlin, youngs_modulus: %g, poisson_ratio: %g, hertz_radius: %g,"
             " restitution: %g}\n"
             "  numerics: {dt: 1.0e-5}\n"
             "structure: {barrier: {chainage: 30}}\n"
             "prescribed_flow: {stage: 90}\n",
             E, NU, RH, e_n);
    impact_run(yaml, wall, tc, e, dmax);
}

/* the damped Hertzian impact by RK4 (step h): exit-speed ratio, contact time, largest overlap */
static void hertz_ode(double es, double rs, double m, double e_n, double v0, double *e, double *tc, double *dmax)
{
    double le = log(e_n), zeta = -le / sqrt(M_PI * M_PI + le * le);
    double K = 4.0 / 3.0 * es * sqrt(rs), C = 2.0 * sqrt(5.0 / 6.0) * zeta * sqrt(2.0 * es * sqrt(rs) * m);
#define ACC(x, v) (fmax(K * pow(fmax(x, 0), 1.5) + C * pow(fmax(x, 0), 0.25) * (v), 0.0) / -m)
    double x = 0, v = v0, t = 0, h = 1e-7, dm = 0, toff = -1;
    while (1) {
        /* the force ends (no tension) before the overlap does: the contact time */
        if (t > 0 && toff < 0 && !(K * pow(fmax(x, 0), 1.5) + C * pow(fmax(x, 0), 0.25) * v > 0)) toff = t;
        double k1x = v, k1v = ACC(x, v);
        double k2x = v + 0.5 * h * k1v, k2v = ACC(x + 0.5 * h * k1x, v + 0.5 * h * k1v);
        double k3x = v + 0.5 * h * k2v, k3v = ACC(x + 0.5 * h * k2x, v + 0.5 * h * k2v);
        double k4x = v + h * k3v, k4v = ACC(x + h * k3x, v + h * k3v);
        double xn = x + h / 6 * (k1x + 2 * k2x + 2 * k3x + k4x), vn = v + h / 6 * (k1v + 2 * k2v + 2 * k3v + k4v);
        if (xn <= 0 && t > 0) { /* the exit, between t and t + h: linear in x */
            double s = x / (x - xn);
            t += s * h;
            v = v + s * (vn - v);
            break;
        }
        x = xn, v = vn, t += h;
        if (x > dm) dm = x;
    }
#undef ACC
    *e = -v / v0;
    *tc = toff;
    *dmax = dm;
}

int main(void)
{
    ij_log_set_level(IJ_LOG_WARN);
    double m = 900 * dem_shape_volume(T1_R1, T1_R2), v0 = 1.0;
    for (int wall = 0; wall <= 1; wall++) {
        const double es = (wall ? 1.0 : 0.5) * E / (1 - NU * NU), rs = wall ? RH : 0.5 * RH, ms = wall ? m : 0.5 * m;
        double tc, e, dm;
        /* undamped: the closed forms. dt = 1e-5 s against t_c ~ 0.02 s: the
         * contact's start and end each resolved to one step (< 0.1 % of t_c);
         * leapfrog's energy error ~ (w dt)^2 < 1e-5. The constant 2.868 is
         * rounded to 4 digits. Tolerances: t_c 0.5 %, delta* 0.5 %, e 0.1 %. */
        run(wall, 1.0, &tc, &e, &dm);
        const double tca = 2.868 * pow(ms * ms / (rs * es * es * v0), 0.2);
        const double dsa = pow(15.0 * ms * v0 * v0 / (16.0 * es * sqrt(rs)), 0.4);
        printf("%s, undamped: contact time %.6f s (Hertz %.6f), exit ratio %.6f (1), max overlap %.6f m (%.6f)\n",
               wall ? "floe-wall" : "floe-floe", tc, tca, e, dm, dsa);
        IJ_CHECK_REL(tc, tca, 0.005);
        IJ_CHECK_REL(dm, dsa, 0.005);
        IJ_CHECK_REL(e, 1.0, 0.001);
        /* damped, e = 0.3: against the ODE (same dt argument; the damping
         * term is first order in dt in the leapfrog with the half-step
         * velocity: zeta w dt < 2e-3). Tolerance 1 % */
        run(wall, 0.3, &tc, &e, &dm);
        double eo, tco, dmo;
        hertz_ode(es, rs, ms, 0.3, v0, &eo, &tco, &dmo);
        printf("%s, e = 0.3: contact time %.6f s (ODE %.6f), exit ratio %.5f (ODE %.5f), max overlap %.6f m "
               "(ODE %.6f)\n", wall ? "floe-wall" : "floe-floe", tc, tco, e, eo, dm, dmo);
        IJ_CHECK_REL(tc, tco, 0.01);
        IJ_CHECK_REL(e, eo, 0.01);
        IJ_CHECK_REL(dm, dmo, 0.01);
    }
    return ij_test_finish("dem_hertz");
}
