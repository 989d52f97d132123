/* icejam-bench-dem: floe-steps per second of a dense jam against a barrier.
 *
 *   icejam-bench-dem [--floes 8000] [--steps 500] [--settle 1500] [--threads "1 2"] [--skin 0.3]
 *                    [--gap 0] [--push 30] [--save FILE | --load FILE] [--save-end FILE]
 *
 * --save writes the settled floes (x, v, q, w per floe, binary); --load starts
 * from such a file instead of settling (tangential springs restart at zero),
 * e.g. for callgrind runs where settling would take most of the time.
 * --save-end writes the floes after the last timed run, in the same format:
 * the check that two builds or thread counts give the same bits (`cmp`).
 *
 * A flat rectangular channel (bed of triangles, side walls), still water
 * 1.5 m deep, a barrier; floes (Table 1 size) placed in 3 layers of a
 * hexagonal lattice (spacing 2.6 m + gap: with gap 0 each floe starts
 * touching its 6 neighbours in the layer) against it and pushed by a porous
 * force of `push` N/m^3 so the jam stays compact. The default (gap 0, push
 * 30) settles to about 6.3 floe-floe contacts a floe, the dense jam;
 * `--gap 0.05` gives a lighter jam (2.8). After settling, the jam
 * is timed on each thread count in turn (each run goes on from the state the
 * one before left: the settled jam changes little); figures and phase shares are printed
 * (docs/bench-dem.md). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "dem.h"
#include "ij_log.h"
#include "ij_scene.h"
#include "ij_seepage.h"

/* Under `valgrind --tool=callgrind --instr-atstart=no` only the timed steps are
 * counted (instruction counts are repeatable on a busy machine); natively the
 * macros do nothing. */
#if defined(__has_include)
#if __has_include(<valgrind/callgrind.h>)
#include <valgrind/callgrind.h>
#endif
#endif
#ifndef CALLGRIND_START_INSTRUMENTATION
#define CALLGRIND_START_INSTRUMENTATION
#define CALLGRIND_STOP_INSTRUMENTATION
#endif


static double cpu_seconds(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

static dem *make_jam(int nfloes, double skin, double push, double gap, double *len, int place, int law)
{
    static ij_ice_scene ice;
    memset(&ice, 0, sizeof ice);
    ice.density = 900; ice.water_density = 1000; ice.gravity = 9.81;
    ice.diameter = 2.6; ice.thickness = 0.6; ice.diameter_max = INFINITY;
    ice.kn = 1e6; ice.kt_ratio = 0.5; ice.restitution = 0.3;
    ice.mu_ice = 0.3; ice.mu_bed = 0.6; ice.mu_pier = 0.3; ice.mu_barrier = 0.3;
    ice.cd_normal = 1.17; ice.cd_tangential = 0.1; ice.shadow_angle = 45; ice.shadow_distance = 1.25;
    ice.heave_added_mass = 0.0; ice.heave_radiation = 0.0; /* the scene's defaults (off) */
    ice.dt = 0.004; ice.dt_fraction = 0.3; ice.max_overlap = 0.5; ice.skin = skin;
    ice.buoyancy_azimuth = 8; ice.buoyancy_rim = 4; ice.barrier_remove = -1;
    ice.outflow_chainage = 1e9;
    ice.has_barrier = 1;
    /* the contact law (--law): Hertz-Mindlin with the scene defaults' E, nu
     * and contact radius (diameter / 2) */
    ice.contact_law = law;
    ice.youngs_modulus = 1.0e6; ice.poisson_ratio = 0.33; ice.hertz_radius = 0.0;
    double W = 46.8;                 /* Table 1 channel: 9 x 5.2 m */
    double a = 2.6 + gap;            /* lattice spacing */
    int per_row = (int)((W - 1.0) / a);
    int layers = 3;
    int rows = (nfloes + (per_row - 1) * layers - 1) / ((per_row - 1) * layers) + 1;
    double L = rows * a * 0.8660254 + 20.0;
    ice.barrier_chainage = L - 5.0;
    *len = L;
    /* flat bed z = 0: two triangles per 5 m x W cell */
    int nx = (int)(L / 5.0) + 1;
    double *tri = malloc((size_t)nx * 2 * 9 * sizeof(double));
    for (int k = 0; k < nx; k++) {
        double x0 = k * 5.0, x1 = x0 + 5.0, y0 = -0.5 * W - 1, y1 = 0.5 * W + 1;
        double t1[9] = {x0, y0, 0, x1, y0, 0, x1, y1, 0}, t2[9] = {x0, y0, 0, x1, y1, 0, x0, y1, 0};
        memcpy(tri + 18 * k, t1, sizeof t1);
        memcpy(tri + 18 * k + 9, t2, sizeof t2);
    }
    double sx[2] = {0, L};
    dem_config c = {0};
    c.ice = &ice; c.tri = tri; c.ntri = 2 * nx; c.nsec = 2; c.sec_x = sx; c.subsections = 9;
    c.seed = 1; c.y_min = -0.5 * W; c.y_max = 0.5 * W;
    /* the seepage law of the scene defaults (k_p 0.7, d_s of the Table 1 floe):
     * `push` is the force on the jam at rest */
    {
        ij_scene ds;
        memset(&ds, 0, sizeof ds);
        if (ij_scene_load_string(&ds, "bench.yaml", "name: b\ntime: {duration: 1, dt_couple: 1}\n"
                                 "channel: {shape: rectangular, length: 12, slope: 0, manning_n: 0.03, bottom_width: 5,"
                                 " bank_height: 2}\n", ".") != 0) {
            free(tri);
            return NULL;
        }
        c.porous_coef = ij_porous_coef(ds.flow.rho_w, ds.flow.k_p, ds.flow.d_s);
        ij_scene_free(&ds);
    }
    dem *d = dem_create_config(&c);
    free(tri);
    if (!d) return NULL;
    dem_set_uniform_water(d, 1.5, 0.0, push, 0.0);
    int placed = place ? 0 : nfloes;
    for (int layer = 0; layer < layers && placed < nfloes; layer++)
        for (int r = 0; r < rows && placed < nfloes; r++) {
            double x = ice.barrier_chainage - 1.4 - r * a * 0.8660254;
            for (int k = 0; k < per_row && placed < nfloes; k++) {
                double y = -0.5 * W + 0.6 + 1.3 + k * a + ((r + layer) % 2) * 0.5 * a;
                if (y > 0.5 * W - 1.35) continue;
                double z = 1.5 - 0.24 + layer * 0.65;
                dem_add_floe(d, 2.6, 0.6, v3(x, y, z), v3(0, 0, 0), q4(1, 0, 0, 0), v3(0, 0, 0));
                placed++;
            }
        }
    return d;
}

/* x, v, q, w_body of every floe, binary (the format --load reads) */
static int save_floes(dem *d, const char *path)
{
    FILE *sf = fopen(path, "wb");
    int n = dem_nfloes(d), ok = sf && fwrite(&n, sizeof n, 1, sf) == 1;
    for (int k = 0; ok && k < n; k++) {
        ij_vec3 x, v, w;
        ij_quat q;
        dem_floe_state(d, k, &x, &v, &q, &w);
        double b[13] = {x.x, x.y, x.z, v.x, v.y, v.z, q.w, q.x, q.y, q.z, w.x, w.y, w.z};
        ok = fwrite(b, sizeof b, 1, sf) == 1;
    }
    if (sf && fclose(sf) != 0) ok = 0;
    if (!ok) fprintf(stderr, "icejam-bench-dem: cannot write %s\n", path);
    return ok ? 0 : -1;
}

int main(int argc, char **argv)
{
    ij_log_set_program("icejam-bench-dem");
    int nf = 8000, steps = 500, settle = 1500;
    double skin = 0.3, push = 30.0, gap = 0.0;
    int law = IJ_LAW_LINEAR;
    const char *threads = "1 2", *save = NULL, *load = NULL, *save_end = NULL;
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--floes") && i + 1 < argc) nf = atoi(argv[++i]);
        else if (!strcmp(argv[i], "--steps") && i + 1 < argc) steps = atoi(argv[++i]);
        else if (!strcmp(argv[i], "--settle") && i + 1 < argc) settle = atoi(argv[++i]);
        else if (!strcmp(argv[i], "--threads") && i + 1 < argc) threads = argv[++i];
        else if (!strcmp(argv[i], "--skin") && i + 1 < argc) skin = atof(argv[++i]);
        else if (!strcmp(argv[i], "--save") && i + 1 < argc) save = argv[++i];
        else if (!strcmp(argv[i], "--load") && i + 1 < argc) load = argv[++i];
        else if (!strcmp(argv[i], "--save-end") && i + 1 < argc) save_end = argv[++i];
        else if (!strcmp(argv[i], "--push") && i + 1 < argc) push = atof(argv[++i]);
        else if (!strcmp(argv[i], "--gap") && i + 1 < argc) gap = atof(argv[++i]);
        else if (!strcmp(argv[i], "--law") && i + 1 < argc) {
            const char *name = argv[++i];
            law = -1;
            for (int k = 0; ij_contact_law_names[k]; k++)
                if (!strcmp(name, ij_contact_law_names[k])) law = k;
            if (law < 0) {
                fprintf(stderr, "icejam-bench-dem: --law '%s' is not one of: linear, hertz_mindlin\n", name);
                return 2;
            }
        }
        else {
            fprintf(stderr, "usage: icejam-bench-dem [--law linear|hertz_mindlin] [--floes N] [--steps N] [--settle N] [--threads \"1 2\"] "
                            "[--skin M] [--gap M] [--push N/m3] [--save FILE | --load FILE] [--save-end FILE]\n");
            return 2;
        }
    }
    double L;
    FILE *lf = NULL;
    if (load) {
        lf = fopen(load, "rb");
        if (!lf || fread(&nf, sizeof nf, 1, lf) != 1) {
            fprintf(stderr, "icejam-bench-dem: cannot read %s\n", load);
            return 1;
        }
        settle = 0;
    }
    dem *d = make_jam(nf, skin, push, gap, &L, !load, law);
    if (!d) return 1;
    if (lf) { /* x, v, q, w_body per floe, as written by --save */
        for (int k = 0; k < nf; k++) {
            double b[13];
            if (fread(b, sizeof b, 1, lf) != 1) {
                fprintf(stderr, "icejam-bench-dem: %s: short file\n", load);
                return 1;
            }
            dem_add_floe(d, 2.6, 0.6, v3(b[0], b[1], b[2]), v3(b[3], b[4], b[5]), q4(b[6], b[7], b[8], b[9]),
                         v3(b[10], b[11], b[12]));
        }
        fclose(lf);
    }
    printf("jam: %d floes, channel %.0f m x 46.8 m, dt %.4f s; settling %d steps...\n", dem_nfloes(d), L,
           dem_dt(d), settle);
    fflush(stdout);
    dem_set_threads(d, 2);
    for (int s = 0; s < settle; s++)
        if (dem_step(d) != 0) return 1;
    if (save && save_floes(d, save) != 0) return 1;
    printf("settled: %d floe-floe contacts touching (%.2f contacts a floe, each counted for both of its floes), %d pairs in the Verlet list\n",
           dem_ncontacts(d), 2.0 * dem_ncontacts(d) / dem_nfloes(d), dem_npairs(d));
    char buf[256];
    snprintf(buf, sizeof buf, "%s", threads);
    double base = 0;
    for (char *tok = strtok(buf, " ,"); tok; tok = strtok(NULL, " ,")) {
        int nt = atoi(tok);
        if (nt < 1) continue;
        dem_set_threads(d, nt);
        double ph0[5], ph1[5];
        dem_phase_times(d, ph0);
        double t0 = ij_wtime(), c0 = cpu_seconds();
        CALLGRIND_START_INSTRUMENTATION;
        for (int s = 0; s < steps; s++)
            if (dem_step(d) != 0) return 1;
        CALLGRIND_STOP_INSTRUMENTATION;
        double el = ij_wtime() - t0, cpu = cpu_seconds() - c0;
        dem_phase_times(d, ph1);
        double rate = (double)dem_nfloes(d) * steps / el;
        if (base == 0) base = rate;
        printf("threads %d: %.3f s wall for %d steps: %.3g floe-steps/s (%.3g per thread), speed-up %.2f; "
               "per CPU-second %.3g floe-steps (robust to a loaded machine)\n", nt, el, steps, rate, rate / nt,
               rate / base, (double)dem_nfloes(d) * steps / cpu);
        /* the floes phase advances each floe right after its forces (gather,
         * bed/walls/piers, fluid, integration): phase 3 is empty */
        const char *names[5] = {"list", "pairs", "floes (forces + integration)", "-", "serial sums"};
        for (int k = 0; k < 5; k++)
            if (ph1[k] > ph0[k]) printf("    %-28s %5.1f %%\n", names[k], 100.0 * (ph1[k] - ph0[k]) / el);
        fflush(stdout);
    }
    if (save_end && save_floes(d, save_end) != 0) return 1;
    dem_free(d);
    return 0;
}
