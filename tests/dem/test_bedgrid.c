/* The bed's sample grid (docs/model.md part 3, "Contacts"): a sample
 * searches the triangles of its 0.5 m sub-cell, a subset of its 2 m cell's
 * list that holds every triangle a touching sample can reach, so the
 * nearest bed points are the same and so is every bit of the run. A pack
 * in 1 m of water over a V-shaped surveyed bed, grounding on its sloping
 * sides (no planar cells: every sample searched), runs 2 s with the sample grid and with each sample
 * searching its cell's list (dem_bed_sample_grid(d, 1)); positions,
 * orientations and velocities must be equal bit for bit, the floes must be
 * on the bed (so the search was exercised), and a sub-cell must list fewer
 * triangles than a cell (what the grid is for). */
#include <stdio.h>
#include <string.h>

#include "dem_test_util.h"
#include "ij_test.h"

#define NF 120

static int run(int g, double *pos, double *quat, double *vel, double *om, double *mean_list, int *on_bed)
{
    const char *yaml =
        "name: bedgrid\nseed: 7\n"
        "time: {duration: 10, dt_couple: 0.1}\n"
        "channel: {shape: survey, survey: dem_test_bedgrid.csv, spacing: 3, manning_n: 0.03,"
        " profile_points: 13}\n"
        "ice:\n"
        "  pack: {count: 120, x_min: 8, x_max: 40}\n"
        "  numerics: {dt: 0.002}\n"
        "prescribed_flow: {stage: 101.0}\n";
    dem_fixture f;
    if (fixture_open(&f, yaml) != 0) return -1;
    ij_flow_sections fl;
    dem_prescribed_flow(&f.s, &f.ch, &fl);
    dem_set_flow(f.d, &fl);
    *mean_list = dem_bed_sample_grid(f.d, g);
    if (*mean_list < 0 || dem_prepare(f.d) != 0) return -1;
    for (int w = 0; w < 20; w++)
        if (dem_advance(f.d, dem_time(f.d) + 0.1) != 0) return -1;
    const int cap = dem_capacity(f.d);
    if (cap > NF) return -1;
    dem_snapshot(f.d, NF, pos, quat);
    static double fc[3 * NF];
    static int nc[NF];
    dem_snapshot_dynamics(f.d, NF, vel, om, fc, nc);
    *on_bed = 0;
    for (int k = 0; k < NF; k++) {
        double zb = ij_channel_bed_z(&f.ch, pos[3 * k], pos[3 * k + 1]);
        if (pos[3 * k + 2] - zb < 0.6) ++*on_bed;
    }
    ij_flow_sections_free(&fl);
    fixture_close(&f);
    return 0;
}

int main(void)
{
    ij_log_set_level(IJ_LOG_WARN);
    /* a V-shaped bed of 9 points a section at chainage 0, 25 and 50 m, with a
     * step on one side of the middle section (no two cells alike) */
    FILE *fp = fopen("dem_test_bedgrid.csv", "w");
    if (!fp) return 1;
    fprintf(fp, "chainage,y,z\n");
    for (int s = 0; s < 3; s++)
        for (int k = 0; k < 9; k++) {
            double y = -12 + 3 * k;
            fprintf(fp, "%g,%g,%.6f\n", 25.0 * s, y, 100.0 + 0.02 * y * y + 0.3 * (s == 1) * (y > 0) - 0.002 * 25 * s);
        }
    fclose(fp);
    static double p4[3 * NF], q4[4 * NF], v4[3 * NF], w4[3 * NF], p1[3 * NF], q1[4 * NF], v1[3 * NF], w1[3 * NF];
    double m4, m1;
    int b4, b1;
    IJ_CHECK(run(4, p4, q4, v4, w4, &m4, &b4) == 0);
    IJ_CHECK(run(1, p1, q1, v1, w1, &m1, &b1) == 0);
    printf("bedgrid: sub-cell lists %.2f triangles, cell lists %.2f; %d of %d floes within 0.6 m of the bed\n",
           m4, m1, b4, NF);
    IJ_CHECK(b4 >= NF / 4);
    IJ_CHECK(m4 < 0.7 * m1);
    IJ_CHECK(memcmp(p4, p1, sizeof p4) == 0);
    IJ_CHECK(memcmp(q4, q1, sizeof q4) == 0);
    IJ_CHECK(memcmp(v4, v1, sizeof v4) == 0);
    IJ_CHECK(memcmp(w4, w1, sizeof w4) == 0);
    remove("dem_test_bedgrid.csv");
    return ij_test_finish("dem_bedgrid");
}
