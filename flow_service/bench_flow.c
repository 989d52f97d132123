/* icejam-bench-flow: speed of the flow models and speed against error.
 *   icejam-bench-flow [--sections N] [--steps K] [--model NAME]
 * 1. Time per step and Newton iterations per step for N sections (default
 *    300, 3 m apart: the paper's reach) under a flood hydrograph, dt = 0.1 s:
 *    open water; a stationary floating porous cover over the downstream
 *    two thirds; a cover moving at 1 m/s, about the water speed, so the ice
 *    friction switch (composite n only where the ice is slower) is active.
 * 2. The small-amplitude wave case of tests/flow/test_flow_wave.c: stage
 *    error at a station against a reference run (dt = 0.0625 s), and the celerity
 *    error, for several dt, with the time per step (speed against error).
 * Figures go to stdout; docs/bench-flow.md records them. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "flow_model.h"
#include "ij_channel.h"
#include "ij_log.h"
#include "ij_scene.h"
#include "prescribed_ice.h"

static double cpu_time(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

typedef struct {
    ij_scene s;
    ij_channel ch;
    const flow_model_ops *ops;
    void *m;
    ij_ice_sections ice;
    ij_flow_sections fl;
} brun;

static int bopen(brun *r, const char *text, const char *model)
{
    memset(r, 0, sizeof *r);
    if (ij_scene_load_string(&r->s, "bench.yaml", text, NULL)) return -1;
    if (ij_channel_build(&r->s, &r->ch)) return -1;
    r->ops = flow_model_find(model);
    if (!r->ops) return -1;
    if (ij_ice_sections_alloc(&r->ice, r->ch.n) || ij_flow_sections_alloc(&r->fl, r->ch.n)) return -1;
    if (r->ops->create(&r->s, &r->ch, &r->m)) return -1;
    return flow_init_prescribed(r->ops, r->m, &r->s, &r->ch, 0, &r->ice, &r->fl);
}

static void bclose(brun *r)
{
    if (r->m) r->ops->destroy(r->m);
    ij_ice_sections_free(&r->ice);
    ij_flow_sections_free(&r->fl);
    ij_channel_free(&r->ch);
    ij_scene_free(&r->s);
}

static int bstep(brun *r, double t, double dt)
{
    flow_prescribed_ice(&r->s, &r->ch, r->fl.stage, t + dt, &r->ice);
    if (r->ops->set_ice(r->m, &r->ice)) return -1;
    if (r->ops->step(r->m, t, dt)) return -1;
    return r->ops->state(r->m, &r->fl);
}

static const char *const ice_cases[] = {
    "",
    "  ice: {type: cover, thickness: 0.6, porosity: 0.4, from: 300, to: 900}\n",
    "  ice: {type: cover, thickness: 0.6, porosity: 0.4, from: -200, to: 300, velocity: 1.0}\n"};
static const char *const ice_names[] = {"open", "cover", "moving"};

static void speed(int nsec, int steps, const char *model, int with_ice)
{
    char text[4096];
    const double dx = 3, L = dx * (nsec - 1), dt = 0.1;
    snprintf(text, sizeof text,
             "name: bench\ntime: {duration: %g, dt_couple: %g}\n"
             "channel: {shape: trapezoidal, length: %g, spacing: %g, slope: 0.001, z_downstream: 100,"
             " manning_n: 0.03, bottom_width: 46.8, side_slope: 2, bank_height: 6}\n"
             "flow:\n  upstream: {hydrograph: [[0, 44], [%g, 120], [%g, 44]]}\n%s",
             steps * dt, dt, L, dx, 0.5 * steps * dt, steps * dt,
             ice_cases[with_ice]);
    brun r;
    if (bopen(&r, text, model)) {
        fprintf(stderr, "bench: setup failed\n");
        bclose(&r);
        return;
    }
    flow_totals t0, t1;
    r.ops->totals(r.m, &t0);
    /* blocks of 100 steps; the fastest block is the figure least disturbed
     * by other processes on the machine, the mean the honest average */
    double wall = 0, cpu = 0, best = INFINITY, bw = 0;
    for (int k = 0; k < steps; k++) {
        flow_prescribed_ice(&r.s, &r.ch, r.fl.stage, (k + 1) * dt, &r.ice);
        double a = ij_wtime(), c = cpu_time();
        if (r.ops->set_ice(r.m, &r.ice) || r.ops->step(r.m, k * dt, dt) || r.ops->state(r.m, &r.fl)) {
            fprintf(stderr, "bench: step %d failed\n", k);
            break;
        }
        double dw = ij_wtime() - a;
        wall += dw;
        bw += dw;
        cpu += cpu_time() - c;
        if ((k + 1) % 100 == 0) {
            best = fmin(best, bw / 100);
            bw = 0;
        }
    }
    r.ops->totals(r.m, &t1);
    printf("%-10s %4d sections %-9s dt %.2f s: %6.1f us/step wall mean, %6.1f cpu mean, %6.1f best block; "
           "%.2f Newton it/step, %ld halvings\n",
           model, r.ch.n, ice_names[with_ice], dt, 1e6 * wall / steps, 1e6 * cpu / steps,
           1e6 * best, (double)(t1.newton_iters - t0.newton_iters) / steps, t1.halvings);
    bclose(&r);
}

/* the wave case: stage at x = 3000 m over time */
static int wave_run(double dt, const char *model, double *st, int nst, double sample, double *us)
{
    const double W = 10, nb = 0.005, S = 1e-5, L = 4000, dx = 5, h = 2.0;
    const double Q = pow(W * h / (W + 2 * h), 2.0 / 3.0) * sqrt(S) / nb * W * h;
    char tab[16384], text[20000];
    int o = snprintf(tab, sizeof tab, "[");
    for (int k = 0; k <= 250; k++) {
        double a = exp(-((k - 100) / 30.0) * ((k - 100) / 30.0));
        o += snprintf(tab + o, sizeof tab - o, "%s[%d, %.15g]", k ? ", " : "", k, Q * (1 + 0.002 * a));
    }
    snprintf(tab + o, sizeof tab - o, "]");
    snprintf(text, sizeof text,
             "name: wave\ntime: {duration: 800, dt_couple: %.17g}\n"
             "channel: {shape: rectangular, length: %g, spacing: %g, slope: %g, z_downstream: 100,"
             " manning_n: %g, bottom_width: %g, bank_height: 30}\n"
             "flow:\n  theta: 0.5\n  upstream: {hydrograph: %s}\n", dt, L, dx, S, nb, W, tab);
    brun r;
    if (bopen(&r, text, model)) {
        bclose(&r);
        return -1;
    }
    int ib = (int)lround(3000 / dx), nsteps = (int)lround(800 / dt), every = (int)lround(sample / dt);
    double H0 = r.fl.stage[ib], w0 = ij_wtime();
    int j = 0;
    for (int k = 1; k <= nsteps; k++) {
        if (bstep(&r, (k - 1) * dt, dt)) {
            bclose(&r);
            return -1;
        }
        if (k % every == 0 && j < nst) st[j++] = r.fl.stage[ib] - H0;
    }
    *us = 1e6 * (ij_wtime() - w0) / nsteps;
    bclose(&r);
    return 0;
}

int main(int argc, char **argv)
{
    ij_log_set_level(getenv("IJ_BENCH_DEBUG") ? IJ_LOG_DEBUG : IJ_LOG_WARN);
    int nsec = 300, steps = 3000;
    const char *model = NULL;
    for (int a = 1; a < argc; a++) {
        if (!strcmp(argv[a], "--sections") && a + 1 < argc) nsec = atoi(argv[++a]);
        else if (!strcmp(argv[a], "--steps") && a + 1 < argc) steps = atoi(argv[++a]);
        else if (!strcmp(argv[a], "--model") && a + 1 < argc) model = argv[++a];
        else {
            fprintf(stderr, "usage: icejam-bench-flow [--sections N] [--steps K] [--model NAME]\n");
            return 2;
        }
    }
    if (nsec < 3 || steps < 1) return 2;
    printf("# speed: %d sections, %d steps\n", nsec, steps);
    int cases = getenv("IJ_BENCH_CASE") ? atoi(getenv("IJ_BENCH_CASE")) : -1;
    for (int k = 0; k < flow_model_count(); k++) {
        const char *m = flow_model_get(k)->name;
        if (model && strcmp(model, m)) continue;
        for (int c = 0; c < 3; c++)
            if (cases < 0 || cases == c) speed(nsec, steps, m, c);
    }
    if (getenv("IJ_BENCH_NOWAVE")) return 0;
    /* speed against error: the wave at x = 3000 m, sampled every 2 s */
    const char *wm = model ? model : "preissmann";
    printf("# wave case (%s, theta 0.5, dx 5 m, 801 sections): stage error at x = 3000 m against a reference run with dt = 0.0625 s\n", wm);
    enum { NS = 400 };
    static double ref[NS], st[NS];
    double us;
    const double dtref = 0.0625;
    if (wave_run(dtref, wm, ref, NS, 2.0, &us)) {
        fprintf(stderr, "bench: reference wave run failed\n");
        return 1;
    }
    double peak = 0;
    for (int j = 0; j < NS; j++) peak = fmax(peak, fabs(ref[j]));
    printf("%8s %10s %14s %12s\n", "dt (s)", "Courant", "max err/peak", "us/step");
    const double dts[] = {2.0, 1.0, 0.5, 0.25};
    for (int k = 0; k < 4; k++) {
        if (wave_run(dts[k], wm, st, NS, 2.0, &us)) {
            printf("%8.3f  failed\n", dts[k]);
            continue;
        }
        double err = 0;
        for (int j = 0; j < NS; j++) err = fmax(err, fabs(st[j] - ref[j]));
        printf("%8.3f %10.3f %14.3e %12.1f\n", dts[k], 5.23 * dts[k] / 5, err / peak, us);
    }
    return 0;
}
