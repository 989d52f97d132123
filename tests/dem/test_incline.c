/* A floe lying on an inclined bed triangle: sticks below tan(theta) = mu,
 * slides with a = g (sin(theta) - mu cos(theta)) above (Coulomb). The
 * contact law from the command line (ice.contact.law; default linear; the
 * Hertz-Mindlin run with E = 5 MPa: a static overlap of 2 cm at 25 deg, as
 * the linear law's k_n = 1e6 N/m gives). */
#include "dem_test_util.h"
#include "ij_test.h"

static char yaml[1024];
static const char *yaml_head =
    "name: incline\n"
    "time: {duration: 10, dt_couple: 0.1}\n"
    "channel: {shape: rectangular, length: 40, spacing: 4, slope: 0, z_downstream: 100,"
    " manning_n: 0.03, bottom_width: 40, bank_height: 20}\n"
    "ice:\n"
    "  contact: {mu_bed: 0.6, youngs_modulus: 5.0e6, law: ";
static const char *yaml_tail =
    "}\n"
    "  numerics: {dt: 0.001}\n"
    "prescribed_flow: {stage: -1000}\n";

/* Returns the displacement along the slope over [1, 3] s and the mean
 * acceleration over [1, 3] s. */
static void run(double theta, double *disp, double *acc)
{
    ij_scene s;
    if (ij_scene_load_string(&s, "incline.yaml", yaml, ".") != 0) exit(1);
    double c = cos(theta), sn = sin(theta), L = 40;
    /* plane z = -x tan(theta), two triangles, normal (sin, 0, cos) up */
    double p[4][3] = {{-L, -L, L * sn / c}, {L, -L, -L * sn / c}, {L, L, -L * sn / c}, {-L, L, L * sn / c}};
    double tri[18];
    int ord[6] = {0, 1, 2, 0, 2, 3};
    for (int k = 0; k < 6; k++)
        for (int j = 0; j < 3; j++) tri[3 * k + j] = p[ord[k]][j];
    double sx[1] = {0};
    dem_config cfg = {0};
    cfg.ice = &s.ice;
    cfg.tri = tri;
    cfg.ntri = 2;
    cfg.nsec = 1;
    cfg.sec_x = sx;
    cfg.subsections = 1;
    cfg.seed = 1;
    dem *d = dem_create_config(&cfg);
    if (!d) exit(1);
    dem_set_uniform_water(d, -1000, 0, 0, 0);
    ij_vec3 n = v3(sn, 0, c);
    /* centre R2 above the plane at x = 0 (zero overlap), lying flat on it */
    dem_add_floe(d, T1_D, T1_H, v3_scale(n, T1_R2), v3(0, 0, 0), q4_axis_angle(v3(0, 1, 0), theta),
                 v3(0, 0, 0));
    ij_vec3 t = v3(c, 0, -sn); /* downslope */
    ij_vec3 x1, v1, x2, v2;
    while (dem_time(d) < 1.0 - 1e-9) dem_step(d);
    dem_floe_state(d, 0, &x1, &v1, NULL, NULL);
    while (dem_time(d) < 3.0 - 1e-9) dem_step(d);
    dem_floe_state(d, 0, &x2, &v2, NULL, NULL);
    *disp = v3_dot(v3_sub(x2, x1), t);
    *acc = v3_dot(v3_sub(v2, v1), t) / 2.0;
    dem_free(d);
    ij_scene_free(&s);
}

int main(int argc, char **argv)
{
    ij_log_set_level(IJ_LOG_WARN);
    snprintf(yaml, sizeof yaml, "%s%s%s", yaml_head, argc > 1 ? argv[1] : "linear", yaml_tail);
    double g = 9.81, mu = 0.6, disp, acc;
    /* below the friction angle (31.0 deg): 25 deg sticks. The tangential spring
     * (k_t = k_n/2) deflects by m g sin / k_t ~ 2 cm and then holds: over 2 s
     * the floe may creep by less than 1 mm. */
    run(25 * M_PI / 180, &disp, &acc);
    printf("25 deg: displacement %.3e m, acceleration %.3e m/s^2\n", disp, acc);
    IJ_CHECK_ABS(disp, 0.0, 1e-3);
    IJ_CHECK_ABS(acc, 0.0, 1e-3);
    /* above: 40 deg slides with a = g (sin - mu cos). 1 %: the normal force
     * settles within 0.2 s (contact damping); the sliding floe tilts slightly
     * under the friction moment, which shifts the normal force by < 0.5 %. */
    double th = 40 * M_PI / 180;
    run(th, &disp, &acc);
    double a = g * (sin(th) - mu * cos(th));
    printf("40 deg: acceleration %.5f m/s^2 (Coulomb %.5f)\n", acc, a);
    IJ_CHECK_REL(acc, a, 0.01);
    /* 32 deg, just above tan(theta) = mu: slides, slowly */
    th = 32 * M_PI / 180;
    run(th, &disp, &acc);
    a = g * (sin(th) - mu * cos(th));
    printf("32 deg: acceleration %.5f m/s^2 (Coulomb %.5f)\n", acc, a);
    IJ_CHECK_REL(acc, a, 0.01);
    return ij_test_finish("dem_incline");
}
