/* Determinism: the same scene on 1 and 2 OpenMP threads gives bit-identical
 * floe states and energies (no order-dependent float reductions). */
#include <string.h>

#include "dem_test_util.h"
#include "ij_test.h"

static const char *yaml =
    "name: threads\nseed: 11\n"
    "time: {duration: 20, dt_couple: 0.1}\n"
    "channel: {shape: trapezoidal, length: 90, spacing: 3, slope: 0.001, z_downstream: 100,"
    " manning_n: 0.03, bottom_width: 20, side_slope: 2, bank_height: 4}\n"
    "ice:\n"
    "  floe: {diameter: 2.6, thickness: 0.6}\n"
    "  pack: {count: 700, x_min: 3, x_max: 80, gap: 0.05, margin: 0.3}\n"
    "structure: {barrier: {chainage: 82}}\n"
    "prescribed_flow: {stage: 101.3, velocity: 0.5, porous_force: 20}\n";

static void run(int nt, double *pos, double *quat, int cap, double *E)
{
    dem_fixture f;
    if (fixture_open(&f, yaml) != 0) exit(1);
    dem_set_threads(f.d, nt);
    ij_flow_sections fl;
    dem_prescribed_flow(&f.s, &f.ch, &fl);
    dem_set_flow(f.d, &fl);
    for (int w = 0; w < 15; w++)
        if (dem_advance(f.d, dem_time(f.d) + 0.1) != 0) exit(1);
    dem_snapshot(f.d, cap, pos, quat);
    dem_energy e;
    dem_energy_now(f.d, &e);
    E[0] = e.kinetic, E[1] = e.elastic, E[2] = e.dissipated_normal, E[3] = e.fluid_work;
    printf("%d thread(s): %d floes, %d contacts\n", nt, dem_nfloes(f.d), dem_ncontacts(f.d));
    ij_flow_sections_free(&fl);
    fixture_close(&f);
}

int main(void)
{
    ij_log_set_level(IJ_LOG_WARN);
    int cap = 700;
    double *p1 = malloc(cap * 3 * sizeof(double)), *p2 = malloc(cap * 3 * sizeof(double));
    double *q1 = malloc(cap * 4 * sizeof(double)), *q2 = malloc(cap * 4 * sizeof(double));
    double E1[4], E2[4];
    run(1, p1, q1, cap, E1);
    run(2, p2, q2, cap, E2);
    /* bit for bit: memcmp, no tolerance */
    IJ_CHECK(memcmp(p1, p2, cap * 3 * sizeof(double)) == 0);
    IJ_CHECK(memcmp(q1, q2, cap * 4 * sizeof(double)) == 0);
    IJ_CHECK(memcmp(E1, E2, sizeof E1) == 0);
    /* and the run did something: floes moved, contacts formed */
    IJ_CHECK(E1[2] > 0);
    free(p1), free(p2), free(q1), free(q2);
    return ij_test_finish("dem_threads");
}
