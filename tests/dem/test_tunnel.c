/* A floe shot at 40 m/s at a 0.2 m pier (the tunnelling guard, dem.c
 * step_reach_bound): at every step and overlap limit the scene accepts, the
 * pier stops it or the run refuses; it never comes out on the far side of
 * the pier with every step reported good. The pier's overlap with the
 * floe's core is at most R2 + r_p = 0.4 m (Table 1 floe, R2 = 0.3 m), so a
 * limit max_overlap x h at or above it is refused as a scene key. A crossing
 * is the pier's axis passing through the floe's core disk (|y| < R1 = 1 m):
 * flat (the overlap stays at its largest while the axis is in the core) or
 * on edge, face first (the core is a plane the axis crosses in an instant:
 * without the bound on a step's reach, a fast floe passes between two
 * samples). */
#include <string.h>

#include "dem_test_util.h"
#include "ij_test.h"

#define XP 20.0 /* m, the pier's chainage */

/* 1: the floe crossed with every step good; 0: stopped or refused;
 * -1: the scene was refused (the limit beyond what the pier allows) */
static int shoot(double dt, double max_overlap, double y0, int edge, double gap)
{
    char yaml[1024];
    snprintf(yaml, sizeof yaml,
             "name: tunnel\n"
             "time: {duration: 10, dt_couple: 0.1}\n"
             "channel: {shape: rectangular, length: 40, spacing: 4, slope: 0, z_downstream: 100,"
             " manning_n: 0.03, bottom_width: 40, bank_height: 20}\n"
             "ice:\n"
             "  gravity: 0\n"
             "  contact: {kn: 1.0e6, restitution: 0.3}\n"
             "  numerics: {dt: %g, max_overlap: %g}\n"
             "structure: {piers: [{chainage: %g, y: 0, diameter: 0.2, height: 20}]}\n"
             "prescribed_flow: {stage: 90}\n",
             dt, max_overlap, XP);
    dem_fixture f;
    if (ij_scene_load_string(&f.s, "tunnel.yaml", yaml, ".") != 0) {
        ij_scene_free(&f.s); /* what the parse built before the refusal */
        return -1;
    }
    if (ij_channel_build(&f.s, &f.ch) != 0) exit(1);
    f.d = dem_create(&f.s, &f.ch);
    if (!f.d) exit(1);
    dem_set_uniform_water(f.d, 90, 0, 0, 0);
    /* 10 m above the bed, gap from the pier's face: flat (its rim first),
     * or on edge, its axis along x (its face first: the core is a plane
     * the pier's axis crosses in an instant) */
    const double half = edge ? T1_R2 : 0.5 * T1_D;
    const int id = dem_add_floe(f.d, T1_D, T1_H, v3(XP - 0.1 - half - gap, y0, 110), v3(40, 0, 0),
                                edge ? q4(sqrt(0.5), 0, sqrt(0.5), 0) : q4(1, 0, 0, 0), v3(0, 0, 0));
    int crossed = 0;
    for (int s = 0; s * dt < 0.5; s++) {
        if (dem_step(f.d) != 0) break; /* refused: the message names floe, place, time */
        ij_vec3 x;
        dem_floe_state(f.d, dem_find(f.d, id), &x, NULL, NULL, NULL);
        if (x.x > XP + 0.1 + half) { /* its trailing side past the pier's far face */
            crossed = 1;
            break;
        }
    }
    dem_free(f.d);
    ij_channel_free(&f.ch);
    ij_scene_free(&f.s);
    return crossed;
}

int main(void)
{
    ij_log_set_level(IJ_LOG_ERROR);
    /* the steps from well resolved to the largest the stiffness check
     * accepts (0.3 sqrt(m_eff/k_n) = 4.8 ms), the limits from the default
     * to just below the pier's bound 0.5 + r_p/h = 0.667, head-on and with
     * the pier's axis 0.1 m inside the core's edge */
    const double dts[] = {1e-4, 1e-3, 4e-3, 4.7e-3}, lims[] = {0.3, 0.5, 0.66}, ys[] = {0, 0.9};
    const double gaps[] = {0.01, 0.037, 0.071, 0.113};
    for (size_t a = 0; a < sizeof dts / sizeof dts[0]; a++)
        for (size_t b = 0; b < sizeof lims / sizeof lims[0]; b++)
            for (size_t c = 0; c < sizeof ys / sizeof ys[0]; c++)
                for (int edge = 0; edge <= 1; edge++)
                    for (size_t g = 0; g < sizeof gaps / sizeof gaps[0]; g++) {
                        const int r = shoot(dts[a], lims[b], ys[c], edge, gaps[g]);
                        if (r != 0)
                            printf("dt %g s, max_overlap %g, y %g m, %s, gap %g m: %s\n", dts[a], lims[b], ys[c],
                                   edge ? "on edge" : "flat", gaps[g], r > 0 ? "crossed the pier" : "scene refused");
                        IJ_CHECK(r == 0);
                    }
    /* limits the pier cannot reach are refused as scene keys */
    IJ_CHECK(shoot(1e-4, 0.7, 0, 0, 0.01) == -1);
    IJ_CHECK(shoot(1e-4, 0.9, 0, 1, 0.01) == -1);
    return ij_test_finish("dem_tunnel");
}
