/* (1) A floe pushed against a pier by a known load: the pier takes exactly
 * that load and the overturning moment load x lever arm. (2) The drag on a
 * floe held in a current is eq 6, split normal/tangential to its faces. */
#include "dem_test_util.h"
#include "ij_test.h"

static const char *yaml =
    "name: pier\n"
    "time: {duration: 10, dt_couple: 0.1}\n"
    "channel: {shape: rectangular, length: 40, spacing: 4, slope: 0, z_downstream: 100,"
    " manning_n: 0.03, bottom_width: 40, bank_height: 20}\n"
    "ice: {gravity: 0, numerics: {dt: 0.002}}\n"
    "structure: {piers: [{chainage: 20, y: 0.0, diameter: 1.5, height: 20}]}\n"
    "prescribed_flow: {stage: 115}\n";

int main(void)
{
    ij_log_set_level(IJ_LOG_WARN);
    dem_fixture f;
    if (fixture_open(&f, yaml) != 0) return 1;
    /* the load: seepage force fp per m^3 of (submerged) ice, along x. With
     * g = 0 there is no buoyancy or slope pressure; at rest no drag. */
    double fp = 1000.0, V = dem_shape_volume(T1_R1, T1_R2), load = fp * V;
    dem_set_uniform_water(f.d, 115, 0, fp, 0);
    double zc = 110.0;
    dem_add_floe(f.d, T1_D, T1_H, v3(20 - 0.75 - 1.3 - 0.01, 0, zc), v3(0, 0, 0), q4(1, 0, 0, 0),
                 v3(0, 0, 0));
    for (int w = 0; w < 300; w++) dem_advance(f.d, dem_time(f.d) + 0.1);
    const dem_diag *g = dem_get_diag(f.d);
    printf("pier force (%.3f, %.3f, %.3f) N, load %.3f N; moment %.3f N m\n", g->pier_force[0],
           g->pier_force[1], g->pier_force[2], load, g->pier_moment[0]);
    /* Pier on the floe's line of motion (an off-centre pier lets the free floe
     * roll round it, as it should). At rest the contact balances the load; the
     * contact dashpot damps the approach within ~1 s, so after 30 s the pier
     * carries the load to 1e-3. */
    ij_vec3 v;
    dem_floe_state(f.d, 0, NULL, &v, NULL, NULL);
    IJ_CHECK(v3_norm(v) < 1e-3);
    IJ_CHECK_REL(g->pier_force[0], load, 1e-3);
    /* moment about the pier base (bed at z = 100): load x (contact height - 100);
     * contact at the floe's mid-plane, z = zc, within the settled tilt (< 1 mm) */
    IJ_CHECK_REL(g->pier_moment[0], load * (zc - 100.0), 2e-3);
    /* the residual of the momentum balance of the ice closes (round-off) */
    IJ_CHECK_ABS(g->residual[0], 0.0, 1e-6 * load);
    fixture_close(&f);

    /* (2) drag, eq 6: F = -1/2 rho_w A (C_n |V_n| V_n + C_t |V_t| V_t),
     * A = pi (R1 + R2)^2, V = floe velocity - water velocity */
    double U = 1.5, A = M_PI * 1.3 * 1.3, tilt[3] = {0.0, M_PI / 2, M_PI / 4};
    for (int k = 0; k < 3; k++) {
        if (fixture_open(&f, yaml) != 0) return 1;
        dem_set_uniform_water(f.d, 115, U, 0, 0);
        dem_add_floe(f.d, T1_D, T1_H, v3(10, 0, 110), v3(0, 0, 0), q4_axis_angle(v3(0, 1, 0), tilt[k]),
                     v3(0, 0, 0));
        dem_hold_floe(f.d, 0, 1);
        dem_step(f.d);
        ij_vec3 F = dem_floe_force(f.d, 0, DEM_F_DRAG);
        /* face normal n = (sin t, 0, cos t); relative velocity (-U, 0, 0) */
        double nx = sin(tilt[k]), nz = cos(tilt[k]);
        double vn = -U * nx; /* V . n */
        double Vn[3] = {vn * nx, 0, vn * nz}, Vt[3] = {-U - Vn[0], 0, -Vn[2]};
        double vt = sqrt(Vt[0] * Vt[0] + Vt[2] * Vt[2]);
        double Fx = -0.5 * 1000 * A * (1.17 * fabs(vn) * Vn[0] + 0.1 * vt * Vt[0]);
        double Fz = -0.5 * 1000 * A * (1.17 * fabs(vn) * Vn[2] + 0.1 * vt * Vt[2]);
        printf("tilt %.0f deg: drag (%.4f, %.4f, %.4f) N, eq 6 (%.4f, 0, %.4f)\n", tilt[k] * 180 / M_PI, F.x,
               F.y, F.z, Fx, Fz);
        /* the same formula evaluated twice: round-off only */
        IJ_CHECK_REL(F.x, Fx, 1e-9);
        IJ_CHECK_ABS(F.z, Fz, 1e-9 * fabs(Fx));
        IJ_CHECK_ABS(F.y, 0.0, 1e-9 * fabs(Fx));
        fixture_close(&f);
    }
    return ij_test_finish("dem_pier_drag");
}
