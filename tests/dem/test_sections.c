/* Section aggregation, eqs 7-10, and the ice drag on the water, for floes
 * held at known places; the expected values are worked out here by hand from
 * the equations. */
#include "dem_test_util.h"
#include "ij_test.h"

static const char *yaml =
    "name: sections\n"
    "time: {duration: 10, dt_couple: 0.1}\n"
    "channel: {shape: rectangular, length: 30, spacing: 3, slope: 0, z_downstream: 100,"
    " manning_n: 0.03, bottom_width: 20, bank_height: 10, subsections: 4}\n"
    "ice: {numerics: {dt: 0.002}}\n"
    "prescribed_flow: {stage: 105, velocity: 1.0, porous_force: 10}\n";

int main(void)
{
    ij_log_set_level(IJ_LOG_WARN);
    dem_fixture f;
    if (fixture_open(&f, yaml) != 0) return 1;
    double U = 1.0, fp = 10.0;
    dem_set_uniform_water(f.d, 105, U, fp, 0);
    /* section 3 (x = 9 m, length 3 m); subsections of 5 m from y = -10:
     * j = 1 is y in [-5, 0], j = 2 is y in [0, 5]. Flat floes. */
    ij_quat q = q4(1, 0, 0, 0);
    ij_vec3 z0 = v3(0, 0, 0);
    int ids[3];
    ids[0] = dem_add_floe(f.d, T1_D, T1_H, v3(9.0, -2.5, 101.0), z0, q, z0);
    ids[1] = dem_add_floe(f.d, T1_D, T1_H, v3(9.2, -2.5, 101.6), z0, q, z0);
    ids[2] = dem_add_floe(f.d, T1_D, T1_H, v3(8.9, 2.5, 101.2), z0, q, z0);
    for (int i = 0; i < 3; i++) dem_hold_floe(f.d, dem_find(f.d, ids[i]), 1);
    dem_advance(f.d, 0.1);
    ij_ice_sections ice;
    ij_ice_sections_alloc(&ice, f.ch.n);
    IJ_CHECK(dem_get_ice(f.d, &ice) == 0);
    double V = dem_shape_volume(T1_R1, T1_R2);
    /* Bins by centre (section 3): j = 1 holds floes 0 and 1 (top 101.6 + 0.3,
     * bottom 101.0 - 0.3), j = 2 floe 2 (101.5, 100.9): eq 7 and eq 9 per bin. */
    double Vp1 = 3 * 5 * (101.9 - 100.7), Vp2 = 3 * 5 * (101.5 - 100.9);
    double e1 = (Vp1 - 2 * V) / Vp1, e2 = (Vp2 - V) / Vp2;
    /* cloud-in-cell weights of section 3 (x_3 = 9 m, dx = 3 m): 1 - |x - 9|/3 */
    double w0 = 1, w1 = 1 - 0.2 / 3, w2 = 1 - 0.1 / 3;
    double Vi = (w0 + w1 + w2) * V;                                 /* eq 8 */
    double Vp = (w0 + w1) * V / (1 - e1) + w2 * V / (1 - e2);       /* eq 7 shares */
    double e = (Vp - Vi) / Vp;                                      /* eq 9 */
    double ibp = 100.0 + ((w0 + w1) * (100.7 - 100.0) + w2 * (100.9 - 100.0)) /
                             (w0 + w1 + w2);                        /* eq 10 */
    /* the equivalent layer: V' over the water-surface width (20 m, the
     * rectangle) and the section length; j = 1 holds more than a floe's
     * weight (covered), j = 2 the weight w2 */
    double top = ibp + Vp / (3 * 20.0);
    double cover = (5.0 + 5.0 * w2) / 20.0;
    /* geometry is exact (flat floes: half extent R2): round-off only */
    IJ_CHECK_REL(ice.volume[3], Vi, 1e-12);
    IJ_CHECK_REL(ice.porosity[3], e, 1e-12);
    IJ_CHECK_ABS(ice.bottom[3], ibp, 1e-9);
    IJ_CHECK_ABS(ice.top[3], top, 1e-9);
    IJ_CHECK_REL(ice.coverage[3], cover, 1e-12);
    IJ_CHECK_ABS(ice.velocity[3], 0.0, 1e-12);
    /* empty sections: no ice, bottom = top = stage */
    IJ_CHECK(ice.volume[5] == 0 && ice.porosity[5] == 1.0 && ice.coverage[5] == 0);
    IJ_CHECK_ABS(ice.bottom[5], 105.0, 1e-12);
    /* drag of the ice on the water = -(eq 6 drag on the floes); the porous
     * force (fp V on each) is the flow's own seepage friction and is not sent
     * back. Each floe is exposed (no neighbour upstream), submerged, flat:
     * eq 6 with the tangential coefficient, F = 1/2 rho_w A C_t U^2 along +x. */
    double A = M_PI * 1.3 * 1.3;
    double Fd = 0.5 * 1000 * A * 0.1 * U * U;
    double want = -3 * Fd;
    (void)fp;
    printf("section 3: volume %.4f porosity %.6f bottom %.4f top %.4f drag %.3f N (want %.3f)\n",
           ice.volume[3], ice.porosity[3], ice.bottom[3], ice.top[3], ice.drag[3], want);
    IJ_CHECK_REL(ice.drag[3], want, 1e-9);
    double other = 0;
    for (int i = 0; i < ice.n; i++)
        if (i != 3) other += fabs(ice.drag[i]);
    IJ_CHECK(other == 0);
    /* the neighbours hold the rest of floes 1 and 2: total volume exact */
    IJ_CHECK_REL(ice.volume[4], (1 - w1) * V, 1e-12);
    IJ_CHECK_REL(ice.volume[2], (1 - w2) * V, 1e-12);
    /* One free floe moved across the boundary between sections 3 and 4 in
     * 0.25 m steps: its volume is shared linearly (cloud in cell), so the
     * section volume is continuous in x and the sum is the floe volume. */
    double worst_lin = 0, worst_sum = 0;
    for (int k = 0; k <= 12; k++) {
        double x = 9.0 + 0.25 * k;
        dem_fixture g;
        if (fixture_open(&g, yaml) != 0) break;
        dem_set_uniform_water(g.d, 105, U, fp, 0);
        IJ_CHECK(dem_add_floe(g.d, T1_D, T1_H, v3(x, 0.5, 101.0), z0, q, z0) >= 0);
        IJ_CHECK(dem_get_ice(g.d, &ice) == 0);
        double w4 = (x - 9.0) / 3.0;
        worst_lin = fmax(worst_lin, fabs(ice.volume[4] - w4 * V));
        worst_sum = fmax(worst_sum, fabs(ice.volume[3] + ice.volume[4] - V));
        fixture_close(&g);
    }
    IJ_CHECK_ABS(worst_lin, 0, 1e-12 * V);
    IJ_CHECK_ABS(worst_sum, 0, 1e-12 * V);
    ij_ice_sections_free(&ice);
    fixture_close(&f);
    return ij_test_finish("dem_sections");
}
