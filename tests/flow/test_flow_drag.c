/* The ice's drag on the water (ij_ice_sections.drag, N per section, +x)
 * enters the momentum equation as a source D/(rho_w L). In uniform flow the
 * friction then balances gravity plus the drag:
 *   g A (S_f - S_0) = D / (rho_w L)  ->  Q = K(h) sqrt(S_0 + D/(rho_w g A(h) L)),
 * a closed form for the uniform depth (found here by bisection). A push
 * downstream (D > 0) must lower the depth, a pull raise it. */
#include "flow_test_util.h"
#include "ij_test.h"

static double depth_with_drag(double Q, double W, double n, double S, double D, double L)
{
    double lo = 1e-3, hi = 20;
    for (int k = 0; k < 200; k++) {
        double h = 0.5 * (lo + hi), A = W * h, P = W + 2 * h;
        double K = pow(A, 5.0 / 3.0) / (n * pow(P, 2.0 / 3.0));
        double Sf = S + D / (1000.0 * 9.81 * A * L);
        if (K * sqrt(Sf) < Q) lo = h;
        else hi = h;
    }
    return 0.5 * (lo + hi);
}

static void run(const char *model, double D)
{
    const double W = 20, n = 0.03, S = 0.001, Q = 30, dx = 10;
    const double hd = depth_with_drag(Q, W, n, S, D, dx);
    char text[2048];
    ft_fmt(text, sizeof text,
           "name: drag\ntime: {duration: 50, dt_couple: 5}\n"
           "channel: {shape: rectangular, length: 500, spacing: %g, slope: %g, z_downstream: 100,"
           " manning_n: %g, bottom_width: %g, bank_height: 30}\n"
           "flow:\n  upstream: {discharge: %g}\n  downstream: {type: stage, stage: %.15g}\n",
           dx, S, n, W, Q, 100 + hd);
    ft_run r;
    if (ft_open_noinit(&r, text, model) != 0) {
        IJ_CHECK(0);
        ft_close(&r);
        return;
    }
    r.ops->state(r.m, &r.fl);
    for (int i = 0; i < r.ch.n; i++) { /* no ice, only the drag */
        r.ice.bottom[i] = r.ice.top[i] = r.fl.stage[i];
        r.ice.drag[i] = D;
    }
    int rc = r.ops->init(r.m, 0, &r.ice);
    IJ_CHECK(rc == 0);
    for (int k = 0; k < 10 && rc == 0; k++) {
        rc = r.ops->set_ice(r.m, &r.ice);
        rc = rc ? rc : r.ops->step(r.m, 5.0 * k, 5.0);
    }
    IJ_CHECK(rc == 0);
    r.ops->state(r.m, &r.fl);
    double worst = 0;
    for (int i = 0; i < r.ch.n; i++) worst = fmax(worst, fabs(r.fl.stage[i] - r.ch.z_bed[i] - hd));
    printf("%-10s drag %+8.0f N per section: uniform depth %.6f m (closed form), worst %.2e m\n",
           model, D, hd, worst);
    /* uniform flow is exact in the scheme (docs/model.md (part 2) section 5):
     * Newton tolerance and round-off, 1e-8 m */
    IJ_CHECK_ABS(worst, 0, 1e-8);
    ft_close(&r);
}

int main(void)
{
    ij_log_set_level(IJ_LOG_WARN);
    const double h0 = depth_with_drag(30, 20, 0.03, 0.001, 0, 10);
    /* sign: a downstream push lowers the depth, a pull raises it */
    IJ_CHECK(depth_with_drag(30, 20, 0.03, 0.001, 2000, 10) < h0);
    for (int k = 0; k < flow_model_count(); k++) {
        const char *m = flow_model_get(k)->name;
        run(m, 0);
        run(m, 2000);   /* 2 kN per 10 m section: ~ 1 Pa on 20 m of width */
        run(m, -2000);
    }
    return ij_test_finish("flow.drag");
}
