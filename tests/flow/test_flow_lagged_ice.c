/* Floating ice given by the DEM sits on the stage the DEM was sent; under
 * the jacobi coupling scheme that stage lags the model's by one window. The
 * model places floating ice hydrostatically on its own stage (draft
 * rho_i/rho_w of the layer thickness), so the result must not depend on
 * which stage the ice was positioned on. (Taking the draft as stage -
 * bottom would re-anchor the ice to the lagged elevation every window and
 * go unstable within 60 s of a flood hydrograph: Q reversed, Newton failing.)
 * Check: a run with the ice placed on the previous window's stage equals, bit
 * for bit, a run with the ice placed on the current stage, and stays
 * physical (discharge between 0.9 x 44 and 1.05 x 120 m^3/s everywhere). */
#include "flow_test_util.h"
#include "ij_test.h"

static const char *text =
    "name: lag\ntime: {duration: 400, dt_couple: 0.5}\n"
    "channel: {shape: trapezoidal, length: 831, spacing: 3, slope: 0.001, z_downstream: 100,"
    " manning_n: 0.03, bottom_width: 46.8, side_slope: 2, bank_height: 6}\n"
    "flow:\n  upstream: {hydrograph: [[0, 44], [50, 44], [150, 120], [250, 44]]}\n"
    "  ice: {type: cover, thickness: 0.8, porosity: 0.4, from: 200, to: 700}\n";

static int run(int lagged, double *final_stage, int *nsec, double *qmin, double *qmax)
{
    ft_run r;
    if (ft_open(&r, text, "preissmann")) {
        ft_close(&r);
        return -1;
    }
    const int n = r.ch.n;
    *nsec = n;
    double *lag = malloc(n * sizeof(double)), *cur = malloc(n * sizeof(double));
    memcpy(lag, r.fl.stage, n * sizeof(double));
    const double dt = 0.5;
    int rc = 0;
    *qmin = INFINITY;
    *qmax = -INFINITY;
    for (int k = 0; k < 800 && rc == 0; k++) {
        memcpy(cur, r.fl.stage, n * sizeof(double));
        flow_prescribed_ice(&r.s, &r.ch, lagged ? lag : cur, r.t + dt, &r.ice);
        rc = r.ops->set_ice(r.m, &r.ice);
        if (!rc) rc = r.ops->step(r.m, r.t, dt);
        r.t += dt;
        r.ops->state(r.m, &r.fl);
        memcpy(lag, cur, n * sizeof(double));
        for (int i = 0; i < n; i++) {
            *qmin = fmin(*qmin, r.fl.discharge[i]);
            *qmax = fmax(*qmax, r.fl.discharge[i]);
        }
    }
    memcpy(final_stage, r.fl.stage, n * sizeof(double));
    free(lag);
    free(cur);
    ft_close(&r);
    return rc;
}

int main(void)
{
    ij_log_set_level(IJ_LOG_WARN);
    static double a[400], b[400];
    double qa0, qa1, qb0, qb1;
    int na = 0, nb = 0;
    IJ_CHECK(run(0, a, &na, &qa0, &qa1) == 0);
    IJ_CHECK(run(1, b, &nb, &qb0, &qb1) == 0);
    IJ_CHECK(na == nb && na > 0 && na <= 400);
    IJ_CHECK(memcmp(a, b, (size_t)na * sizeof(double)) == 0);
    printf("discharge range: current-stage ice %.3f..%.3f, lagged-stage ice %.3f..%.3f m^3/s\n",
           qa0, qa1, qb0, qb1);
    /* physical: no section sees less than 90 % of the base flow (measured:
     * a 2 % dip ahead of the rising front, the scheme's dispersion) nor more
     * than 105 % of the peak inflow; the unstable version reached -89 */
    IJ_CHECK(qb0 >= 0.9 * 44 && qb1 <= 1.05 * 120);
    return ij_test_finish("flow.lagged_ice");
}
