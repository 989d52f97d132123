/* MacDonald-type benchmark (MacDonald et al. 1997, J. Hydraul. Res. 35(3)):
 * choose a smooth depth h(x) in a rectangular channel, derive the bed that
 * makes it the exact steady solution, S0(x) = Sf(h) + (1 - Fr^2) h'(x), and
 * recover h(x) from the model. The bed is written into the channel profiles
 * here (the scene's channel is flat; every section is then shifted). */
#include "flow_test_util.h"
#include "ij_test.h"
#include "pm_core.h"

static const double W = 10, Q = 20, nb = 0.03, g = 9.81, L = 1000;

static double h_of(double x) { return 2.0 + 0.5 * exp(-16 * (x / L - 0.5) * (x / L - 0.5)); }
static double dh_of(double x)
{
    double s = x / L - 0.5;
    return 0.5 * exp(-16 * s * s) * (-32 * s / L);
}
static double S0_of(double x)
{
    double h = h_of(x), A = W * h, P = W + 2 * h;
    double Sf = nb * nb * Q * Q * pow(P, 4.0 / 3.0) / pow(A, 10.0 / 3.0);
    double Fr2 = Q * Q * W / (g * A * A * A);
    return Sf + (1 - Fr2) * dh_of(x);
}
/* z(x) = z(L) + int_x^L S0, composite Simpson with 2000 intervals */
static double z_of(double x)
{
    const int m = 2000;
    double hs = (L - x) / m, s = S0_of(x) + S0_of(L);
    for (int k = 1; k < m; k++) s += (k % 2 ? 4 : 2) * S0_of(x + k * hs);
    return 100.0 + s * hs / 3;
}

static double run(double dx)
{
    char text[2048];
    ft_fmt(text, sizeof text,
           "name: macdonald\ntime: {duration: 1, dt_couple: 1}\n"
           "channel: {shape: rectangular, length: %g, spacing: %g, slope: 0, z_downstream: 100, "
           "manning_n: %g, bottom_width: %g, bank_height: 30}\n"
           "flow:\n  upstream: {discharge: %g}\n  downstream: {type: stage, stage: %.15g}\n",
           L, dx, nb, W, Q, 100 + h_of(L));
    ft_run r;
    memset(&r, 0, sizeof r);
    double worst = INFINITY;
    if (ij_scene_load_string(&r.s, "mac.yaml", text, NULL) != 0) return worst;
    r.loaded = 1;
    if (ij_channel_build(&r.s, &r.ch) != 0) goto out;
    r.built = 1;
    for (int i = 0; i < r.ch.n; i++) { /* the derived bed */
        double dz = z_of(r.ch.x[i]) - r.ch.z_bed[i];
        for (int k = 0; k < r.ch.np; k++) r.ch.pz[(size_t)i * r.ch.np + k] += dz;
        r.ch.z_bed[i] += dz;
        r.ch.z_bank[i] += dz;
    }
    r.ops = flow_model_find("preissmann");
    if (ij_ice_sections_alloc(&r.ice, r.ch.n) || ij_flow_sections_alloc(&r.fl, r.ch.n)) goto out;
    if (r.ops->create(&r.s, &r.ch, &r.m) || ft_init(&r)) goto out;
    worst = 0;
    for (int i = 0; i < r.ch.n; i++)
        worst = fmax(worst, fabs(r.fl.stage[i] - r.ch.z_bed[i] - h_of(r.ch.x[i])));
out:
    ft_close(&r);
    return worst;
}

int main(void)
{
    ij_log_set_level(IJ_LOG_WARN);
    double e1 = run(10), e2 = run(5);
    double order = log2(e1 / e2);
    printf("MacDonald: bed drop %.3f m; max |h - h_exact| %.3e m (dx 10), %.3e m (dx 5), order %.2f\n",
           z_of(0) - z_of(L), e1, e2, order);
    /* The chosen h(x) varies by 0.5 m; the scheme is second order, so the
     * error must fall ~4x when dx halves (measured order 2.00; >= 1.7 allows
     * for the Simpson quadrature of the bed, ~1e-12 m). Measured 2.2e-6 m at
     * dx = 5 m; 2e-5 m is 10x that, while a missing or first-order term
     * gives errors of millimetres to centimetres. */
    IJ_CHECK(order >= 1.7);
    IJ_CHECK_ABS(e2, 0, 2e-5);
    return ij_test_finish("flow.macdonald");
}
