/* Gradually varied flow: M1 behind a raised downstream stage and M2 towards
 * a drop, rectangular and trapezoidal, against an independent RK4
 * integration of dh/dx = (S0 - Sf)/(1 - Fr^2) (Chow 1959, ch. 9). The
 * four-point scheme is second order in dx for steady flow, so the error is
 * checked at two spacings and must fall by about 4 (order >= 1.7). */
#include "flow_test_util.h"
#include "ij_test.h"

typedef struct {
    double b, z, n, S, Q, g;
} gvf;

static double rhs(const gvf *p, double h)
{
    double A = tz_A(p->b, p->z, h), P = tz_P(p->b, p->z, h), B = tz_B(p->b, p->z, h);
    double Sf = p->n * p->n * p->Q * p->Q * pow(P, 4.0 / 3.0) / pow(A, 10.0 / 3.0);
    double Fr2 = p->Q * p->Q * B / (p->g * A * A * A);
    return (p->S - Sf) / (1 - Fr2);
}

/* depth `up` m upstream of depth h0, RK4 with steps <= 0.25 m */
static double integrate(const gvf *p, double h0, double up)
{
    int steps = (int)ceil(up / 0.25);
    if (steps == 0) return h0;
    double dx = -up / steps, h = h0;
    for (int k = 0; k < steps; k++) {
        double k1 = rhs(p, h), k2 = rhs(p, h + 0.5 * dx * k1);
        double k3 = rhs(p, h + 0.5 * dx * k2), k4 = rhs(p, h + dx * k3);
        h += dx / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
    }
    return h;
}

static double critical_depth(const gvf *p)
{
    double lo = 1e-6, hi = 50;
    for (int k = 0; k < 200; k++) {
        double h = 0.5 * (lo + hi), A = tz_A(p->b, p->z, h), B = tz_B(p->b, p->z, h);
        if (p->Q * p->Q * B / (p->g * A * A * A) > 1) lo = h;
        else hi = h;
    }
    return 0.5 * (lo + hi);
}

/* Max |h - h_rk4| over the sections for spacing dx. */
static double run(const gvf *p, const char *shape, double L, double dx, double hd)
{
    char text[2048], zs[64] = "";
    if (p->z > 0) ft_fmt(zs, sizeof zs, "side_slope: %g, ", p->z);
    ft_fmt(text, sizeof text,
           "name: gvf\ntime: {duration: 1, dt_couple: 1}\n"
           "channel: {shape: %s, length: %g, spacing: %g, slope: %g, z_downstream: 100, "
           "manning_n: %g, bottom_width: %g, %sbank_height: 30}\n"
           "flow:\n  upstream: {discharge: %g}\n  downstream: {type: stage, stage: %.15g}\n",
           shape, L, dx, p->S, p->n, p->b, zs, p->Q, 100 + hd);
    ft_run r;
    double worst = INFINITY;
    if (ft_open(&r, text, "preissmann") == 0) {
        worst = 0;
        for (int i = 0; i < r.ch.n; i++) {
            double want = integrate(p, hd, L - r.ch.x[i]);
            worst = fmax(worst, fabs(r.fl.stage[i] - r.ch.z_bed[i] - want));
        }
    }
    ft_close(&r);
    return worst;
}

static void profile(const char *name, const char *shape, double b, double z, double Q, double frac)
{
    gvf p = {b, z, 0.03, 0.001, Q, 9.81};
    double hn = ft_normal_depth(Q, b, z, p.n, p.n, p.S, 0, 0, 0), hc = critical_depth(&p);
    /* M1: frac > 1 times normal depth; M2: between critical and normal */
    double hd = frac > 1 ? frac * hn : hc + frac * (hn - hc);
    double L = 1500;
    double e1 = run(&p, shape, L, 10, hd), e2 = run(&p, shape, L, 5, hd);
    double order = log2(e1 / e2);
    printf("%s %s: h_n %.4f h_c %.4f h_d %.4f m; error %.3e (dx 10) %.3e (dx 5) order %.2f\n", name,
           shape, hn, hc, hd, e1, e2, order);
    /* Second order: measured 1.99-2.00; 1.7 leaves room for the M2 drawdown
     * whose high derivatives near the drop delay the asymptotic regime. A
     * first-order term (e.g. an upwinded friction slope) gives ~1. */
    IJ_CHECK(order >= 1.7);
    /* Measured 1.5e-4 m (M2) and 6e-7 m (M1) at dx = 5 m; 5e-4 m is 3x the
     * M2 figure, and a wrong term (convective, Fr^2) misses by centimetres. */
    IJ_CHECK_ABS(e2, 0, 5e-4);
}

int main(void)
{
    ij_log_set_level(IJ_LOG_WARN);
    profile("M1", "rectangular", 20, 0, 30, 2.0);
    profile("M1", "trapezoidal", 20, 1.5, 40, 2.5);
    profile("M2", "rectangular", 20, 0, 30, 0.3);
    profile("M2", "trapezoidal", 20, 1.5, 40, 0.3);
    return ij_test_finish("flow.gvf");
}
