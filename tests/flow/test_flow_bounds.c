/* The boundaries and initial states of the Preissmann models, each against an
 * answer computed here (closed forms, the scene's own tables, conservation):
 * - free outfall, steady: the outlet at critical depth h_c = (q^2/g)^(1/3)
 *   (rectangle; Chow 1959 ch. 3);
 * - drawdown of a still lake through a free outfall: runs (no failure at the
 *   first steps), the volume balance closes to round-off, and the outlet
 *   tends to the critical depth of the inflow;
 * - the diffusive model refuses both, naming where: it drops the velocity
 *   head, half the depth at a critical outlet, so its profile there is off
 *   by more than the 10 % of the depth it states (docs/model.md section 8b);
 * - rating curve, steady: the outlet stage where the table's Q(H) equals
 *   the inflow (the table inverted by hand);
 * - upstream stage with a downstream normal depth in a uniform channel: the
 *   discharge is Manning's at that depth (bisection-free closed form);
 * - a gate closing (downstream discharge to 0) on S = 0.005: volume change
 *   equals inflow minus outflow to round-off, and equals the closed-form
 *   integral of the two hydrographs to the theta rule's quadrature error;
 * - the over-bank warning: once per episode, naming section, chainage, time
 *   and the excess (stderr captured); a stage more than the bank height over
 *   the bank top and a rating outlet beyond its table refused. */
#include <unistd.h>

#include "flow_test_util.h"
#include "ij_test.h"

static const double g = 9.81;

static const char *chan =
    "channel: {shape: rectangular, length: 500, spacing: 5, slope: 0.001, z_downstream: 100, "
    "manning_n: 0.03, bottom_width: 10, bank_height: 3}\n";

/* Open the scene and take the volume totals at the start: 0, or the code
 * (the run is closed). */
static int open_totals(ft_run *r, const char *text, const char *model, flow_totals *t0)
{
    int rc = ft_open(r, text, model);
    IJ_CHECK(rc == 0);
    if (rc) {
        ft_close(r);
        return rc;
    }
    return r->ops->totals(r->m, t0);
}

static void free_outfall_steady(const char *model)
{
    char text[2048];
    ft_fmt(text, sizeof text,
           "name: fo\ntime: {duration: 10, dt_couple: 1}\n%s"
           "flow:\n  upstream: {discharge: 5}\n  downstream: {type: free_outfall}\n", chan);
    ft_run r;
    int rc = ft_open(&r, text, model);
    if (strcmp(model, "diffusive") == 0) {
        /* its steady profile is 12 to 15 % of the depth off the full
         * equations' next to the outlet at dx = 10 to 0.25 m (measured
         * against the preissmann model); its own estimate says 12 to 24 %:
         * refused at the steady state, naming the section */
        const char *msg = r.m ? r.ops->message(r.m) : "";
        printf("%-10s free outfall, steady: rc %d: %s\n", model, rc, msg);
        IJ_CHECK(rc != 0 && strstr(msg, "section") && strstr(msg, "chainage") &&
                 strstr(msg, "acceleration"));
        ft_close(&r);
        return;
    }
    IJ_CHECK(rc == 0);
    const int l = r.ch.n - 1;
    double hc = cbrt(0.5 * 0.5 / g), h = r.fl.stage[l] - r.ch.z_bed[l];
    printf("%-10s free outfall, steady: outlet depth %.12f m, h_c = (q^2/g)^(1/3) = %.12f m\n",
           model, h, hc);
    /* the outlet stage is a bisection to 1e-13 m; Newton's tolerance 1e-10 */
    IJ_CHECK_ABS(h, hc, 1e-9);
    /* the profile upstream is an M2 drawdown: depth rises upstream */
    IJ_CHECK(r.fl.stage[l - 1] - r.ch.z_bed[l - 1] > h);
    ft_close(&r);
}

static void drawdown(const char *model)
{
    char text[2048];
    ft_fmt(text, sizeof text,
           "name: dd\ntime: {duration: 4000, dt_couple: 10}\n%s"
           "flow:\n  upstream: {discharge: 5}\n  downstream: {type: free_outfall}\n"
           "  initial: {type: still, stage: 101.5}\n", chan);
    ft_run r;
    flow_totals t0, t1;
    int rc = open_totals(&r, text, model, &t0);
    if (rc) return;
    for (int k = 0; k < 400 && rc == 0; k++) rc = ft_step(&r, 10);
    printf("%-10s drawdown to a free outfall: rc %d%s%s\n", model, rc, rc ? ": " : "",
           rc ? r.ops->message(r.m) : "");
    if (strcmp(model, "diffusive") == 0) {
        /* the lake drains at first by inertia (its profile 69 % of the depth
         * off the preissmann model's after 10 s) and then holds the critical
         * outlet's steady profile: it must stop, saying where and when */
        const char *msg = r.ops->message(r.m);
        IJ_CHECK(rc != 0 && strstr(msg, "section") && strstr(msg, "chainage") &&
                 strstr(msg, "t = ") && strstr(msg, "acceleration"));
        ft_close(&r);
        return;
    }
    IJ_CHECK(rc == 0);
    r.ops->totals(r.m, &t1);
    const int l = r.ch.n - 1;
    double dV = t1.water_volume - t0.water_volume, net = t1.inflow - t1.outflow;
    double h = r.fl.stage[l] - r.ch.z_bed[l], hc = cbrt(0.5 * 0.5 / g);
    printf("%-10s   after %.0f s: outlet depth %.6f m (h_c %.6f), Q_out %.6f m^3/s; "
           "storage change - net inflow %.2e m^3 of %.0f m^3 drained\n",
           model, r.t, h, hc, r.fl.discharge[l], dV - net, -dV);
    /* conservative continuity: round-off of sums of ~1e4 m^3 terms */
    IJ_CHECK_ABS(dV - net, 0, 1e-10 * (t1.inflow + t1.outflow));
    /* drained to the steady state: outflow = inflow and the critical depth
     * of the inflow within 0.1 % (the lake's tail decays exponentially; at
     * 4000 s it is below 1e-4 of the inflow) */
    IJ_CHECK_REL(r.fl.discharge[l], 5.0, 1e-3);
    IJ_CHECK_REL(h, hc, 1e-3);
    ft_close(&r);
}

static void rating(const char *model)
{
    char text[2048];
    ft_fmt(text, sizeof text,
           "name: rt\ntime: {duration: 10, dt_couple: 1}\n%s"
           "flow:\n  upstream: {discharge: 20}\n"
           "  downstream: {type: rating, rating: [[100, 0], [101, 10], [102, 40], [103, 90]]}\n",
           chan);
    ft_run r;
    IJ_CHECK(ft_open(&r, text, model) == 0);
    const int l = r.ch.n - 1;
    double want = 101 + (20.0 - 10.0) / 30.0; /* Q = 20 on the row pair (101, 10)-(102, 40) */
    int rc = 0;
    for (int k = 0; k < 5 && rc == 0; k++) rc = ft_step(&r, 1);
    IJ_CHECK(rc == 0);
    printf("%-10s rating curve, steady: outlet stage %.12f m, Q %.10f; table inverted %.12f m\n",
           model, r.fl.stage[l], r.fl.discharge[l], want);
    /* Newton's tolerance (1e-10 m, 1e-10 relative in Q) */
    IJ_CHECK_ABS(r.fl.stage[l], want, 1e-9);
    IJ_CHECK_ABS(r.fl.discharge[l], 20, 1e-8);
    ft_close(&r);
}

static void upstream_stage(const char *model)
{
    /* uniform channel: a stage at the normal depth h upstream and normal
     * depth downstream carry Manning's discharge of depth h */
    const double W = 10, n = 0.03, S = 0.001, h = 1.2;
    double A = W * h, P = W + 2 * h, Qm = pow(A, 5.0 / 3.0) / (n * pow(P, 2.0 / 3.0)) * sqrt(S);
    char text[2048];
    ft_fmt(text, sizeof text,
           "name: us\ntime: {duration: 10, dt_couple: 1}\n%s"
           "flow:\n  upstream: {type: stage, stage: %.15g}\n", chan, 100 + S * 500 + h);
    ft_run r;
    IJ_CHECK(ft_open(&r, text, model) == 0);
    int rc = 0;
    for (int k = 0; k < 5 && rc == 0; k++) rc = ft_step(&r, 1);
    IJ_CHECK(rc == 0);
    double worst = 0;
    for (int i = 0; i < r.ch.n; i++) worst = fmax(worst, fabs(r.fl.discharge[i] - Qm));
    printf("%-10s upstream stage: Q %.10f m^3/s, Manning at h = %.2f m %.10f (worst %.1e)\n",
           model, r.fl.discharge[0], h, Qm, worst);
    /* uniform flow is exact in the scheme: Newton's tolerance, 1e-10 (1 + Q) */
    IJ_CHECK_ABS(worst, 0, 1e-8);
    ft_close(&r);
}

static void gate_closure(const char *model)
{
    /* S = 0.005, subcritical normal depth: W 10, n 0.04, Q 10 */
    const double W = 10, n = 0.04, S = 0.005, Q0 = 10, L = 500, Tc = 20, T = 300, dt = 1;
    double h = ft_normal_depth(Q0, W, 0, n, n, S, 0, 0.9, 0);
    double zu = 100 + S * L;
    char text[2048];
    ft_fmt(text, sizeof text,
           "name: gate\ntime: {duration: %g, dt_couple: %g}\n"
           "channel: {shape: rectangular, length: %g, spacing: 5, slope: %g, z_downstream: 100, "
           "manning_n: %g, bottom_width: %g, bank_height: 5}\n"
           "flow:\n  theta: 1\n  upstream: {discharge: %g}\n"
           "  downstream: {type: discharge, hydrograph: [[0, %g], [%g, 0]]}\n"
           "  initial: {type: profile, table: [[0, %.15g, %g], [%g, %.15g, %g]]}\n",
           T, dt, L, S, n, W, Q0, Q0, Tc, zu + h, Q0, L, 100 + h, Q0);
    ft_run r;
    flow_totals t0, t1;
    int rc = open_totals(&r, text, model, &t0);
    if (rc) return;
    for (int k = 0; k < (int)(T / dt) && rc == 0; k++) rc = ft_step(&r, dt);
    printf("%-10s gate closure on S = 0.005 (h_n %.4f m, Fr %.2f): rc %d%s%s\n", model, h,
           Q0 / (W * h) / sqrt(g * h), rc, rc ? ": " : "", rc ? r.ops->message(r.m) : "");
    if (strcmp(model, "diffusive") == 0) {
        /* the surge of a closing gate is local acceleration, which the
         * diffusive wave drops: it must stop, saying where and when (a
         * diffusive answer there is wrong, tests/flow/test_flow_hard.c
         * "gate") */
        const char *msg = r.ops->message(r.m);
        IJ_CHECK(rc != 0 && strstr(msg, "section") && strstr(msg, "chainage") &&
                 strstr(msg, "acceleration"));
        ft_close(&r);
        return;
    }
    IJ_CHECK(rc == 0);
    r.ops->totals(r.m, &t1);
    double dV = t1.water_volume - t0.water_volume, net = t1.inflow - t1.outflow;
    /* closed form: Q0 T in, Q0 Tc / 2 out (the linear closure) */
    double exact = Q0 * T - 0.5 * Q0 * Tc;
    printf("%-10s   storage change %.6f m^3, inflow - outflow %.6f (round-off %.1e), closed "
           "form %.6f; Q at the gate %.3e\n", model, dV, net, dV - net, exact,
           r.fl.discharge[r.ch.n - 1]);
    IJ_CHECK_ABS(dV - net, 0, 1e-10 * t1.inflow);
    IJ_CHECK_ABS(r.fl.discharge[r.ch.n - 1], 0, 1e-12);
    /* theta = 1: the outflow integral is the right-point rule of the linear
     * closure, short of the exact one by dt Q0 / 2 */
    IJ_CHECK_ABS(dV, exact, 0.5 * dt * Q0 + 1e-6);
    ft_close(&r);
}

/* Run steps with stderr sent to a file; return what was written. */
static char *capture_run(ft_run *r, int nsteps, double dt, int *rc)
{
    static char buf[65536];
    fflush(stderr);
    int saved = dup(2);
    FILE *f = tmpfile();
    dup2(fileno(f), 2);
    *rc = 0;
    for (int k = 0; k < nsteps && *rc == 0; k++) *rc = ft_step(r, dt);
    fflush(stderr);
    dup2(saved, 2);
    close(saved);
    rewind(f);
    size_t m = fread(buf, 1, sizeof buf - 1, f);
    buf[m] = 0;
    fclose(f);
    return buf;
}

static int count(const char *s, const char *w)
{
    int c = 0;
    for (const char *p = strstr(s, w); p; p = strstr(p + 1, w)) c++;
    return c;
}

static void over_bank(const char *model)
{
    /* the downstream stage rises 0.4 m over the bank top (z 100 + 3), falls
     * back below it and rises again: two episodes, two warnings, not one per
     * step (slow, 1.4 m in 1000 s, so the flow stays gradually varied) */
    char text[2048];
    ft_fmt(text, sizeof text,
           "name: ob\ntime: {duration: 4000, dt_couple: 20}\n%s"
           "flow:\n  upstream: {discharge: 20}\n"
           "  downstream: {type: stage, hydrograph: [[0, 102], [1000, 103.4], [1500, 103.4], "
           "[2500, 102], [3500, 103.4]]}\n", chan);
    ft_run r;
    IJ_CHECK(ft_open(&r, text, model) == 0);
    ij_log_set_level(IJ_LOG_WARN);
    int rc;
    const char *log = capture_run(&r, 200, 20, &rc);
    ij_log_set_level(IJ_LOG_ERROR);
    IJ_CHECK(rc == 0);
    printf("%-10s over-bank log:\n%s", model, log);
    IJ_CHECK(count(log, "over the bank top") == 2);
    IJ_CHECK(strstr(log, "section 100") && strstr(log, "chainage 500.00 m") && strstr(log, "t = "));
    /* the outlet stage crosses the bank top at t = 1000/1.4 = 714 s; the
     * first state over it is less than one step's rise above it
     * (1.4 m / 1000 s x 20 s = 0.028 m) */
    const char *at = strstr(log, "t = "), *by = strstr(log, "by ");
    IJ_CHECK(at && by);
    if (at && by) {
        double t = atof(at + 4), over = atof(by + 3);
        IJ_CHECK(t >= 714 && t <= 714 + 20);
        IJ_CHECK(over > 0 && over <= 0.028 + 1e-9);
    }
    ft_close(&r);
}

/* Refusals of states no river holds: a stage more than the bank height over
 * the bank top (the walls above the banks are no floodplain), and a rating
 * outlet outside its table; each names the section, chainage and time. */
static void refusals(const char *model)
{
    char text[2048];
    /* the outlet stage rises to 3.5 m over the 3 m bank (z 103): refused
     * when it passes 106 (from t = 89 s), at the step to 90 s */
    ft_fmt(text, sizeof text,
           "name: walls\ntime: {duration: 200, dt_couple: 10}\n%s"
           "flow:\n  upstream: {discharge: 1}\n"
           "  downstream: {type: stage, hydrograph: [[0, 102], [100, 106.5]]}\n", chan);
    ft_run r;
    int rc = ft_open(&r, text, model);
    IJ_CHECK(rc == 0);
    for (int k = 0; k < 20 && rc == 0; k++) rc = ft_step(&r, 10);
    const char *msg = r.ops->message(r.m);
    printf("%-10s stage over the walls: rc %d at t = %g s: %s\n", model, rc, r.t, msg);
    if (strcmp(model, "preissmann") == 0) {
        IJ_CHECK(rc != 0 && r.t >= 80 && r.t <= 90);
        IJ_CHECK(strstr(msg, "section") && strstr(msg, "chainage") && strstr(msg, "t = 90.0000 s"));
    } else {
        IJ_CHECK(rc != 0 && r.t <= 90 && strstr(msg, "section") && strstr(msg, "chainage"));
    }
    /* (the diffusive wave is refused first: the flow that fills the reach
     * from the outlet is all inertia) */
    if (strcmp(model, "preissmann") == 0) IJ_CHECK(strstr(msg, "above the bank top") != NULL);
    ft_close(&r);
    /* the inflow rises to 100 m^3/s, beyond the rating table's 40 at 102 m */
    ft_fmt(text, sizeof text,
           "name: rt\ntime: {duration: 200, dt_couple: 10}\n%s"
           "flow:\n  upstream: {hydrograph: [[0, 20], [100, 100]]}\n"
           "  downstream: {type: rating, rating: [[100, 0], [101, 10], [102, 40]]}\n", chan);
    rc = ft_open(&r, text, model);
    IJ_CHECK(rc == 0);
    for (int k = 0; k < 20 && rc == 0; k++) rc = ft_step(&r, 10);
    msg = r.ops->message(r.m);
    printf("%-10s beyond the rating table: rc %d at t = %g s: %s\n", model, rc, r.t, msg);
    if (strcmp(model, "diffusive") == 0) {
        /* the flood it routes without inertia is 16 % of the depth off the
         * preissmann model's at the outlet by 90 s: it stops first, at the
         * inlet, on its own error estimate */
        IJ_CHECK(rc != 0 && strstr(msg, "section") && strstr(msg, "chainage") &&
                 strstr(msg, "acceleration"));
        ft_close(&r);
        return;
    }
    IJ_CHECK(rc != 0 && strstr(msg, "flow.downstream.rating") && strstr(msg, "chainage 500.00 m"));
    ft_close(&r);
}

int main(void)
{
    ij_log_set_level(IJ_LOG_ERROR);
    const char *models[] = {"preissmann", "diffusive"};
    for (int k = 0; k < 2; k++) {
        free_outfall_steady(models[k]);
        drawdown(models[k]);
        rating(models[k]);
        upstream_stage(models[k]);
        gate_closure(models[k]);
        over_bank(models[k]);
        refusals(models[k]);
    }
    return ij_test_finish("flow.bounds");
}
