/* The planar-bed shortcut (docs/model.md part 3, "Planar bed") against the
 * triangle search, from outside: the same drops onto a flat bed of
 * triangles (planar cells: projection on the plane) and onto the same bed
 * with its vertices moved by < 1e-9 m in z (not coplanar within 1e-12 L:
 * every sample searched) end within 1e-6 m of each other; and a floe over
 * a hole in the mesh falls freely (no plane is assumed where no triangle
 * covers the bed; below the level of the triangles around the hole the bed
 * model counts a point as inside the bed, so only the first 0.2 s, with the
 * floe's face still above that level, are looked at), while one beside the
 * hole rests. */
#include "dem_test_util.h"
#include "ij_test.h"

static const char *yaml =
    "name: bedplane\n"
    "time: {duration: 10, dt_couple: 0.1}\n"
    "channel: {shape: rectangular, length: 40, spacing: 4, slope: 0, z_downstream: 100,"
    " manning_n: 0.03, bottom_width: 40, bank_height: 20}\n"
    "ice:\n"
    "  contact: {mu_bed: 0.6}\n"
    "  numerics: {dt: 0.001}\n"
    "prescribed_flow: {stage: -1000}\n";

#define NQ 10   /* squares per side */
#define QS 4.0  /* m, square side */

/* flat bed z = 0 of NQ x NQ squares (2 triangles each) centred on 0;
 * jitter: vertex heights +- jitter (a fixed pattern); hole: square (hx, hy)
 * left out (hx < 0: none). Returns the number of triangles. */
static int make_bed(double *tri, double jitter, int hx, int hy)
{
    int nt = 0;
    for (int i = 0; i < NQ; i++)
        for (int j = 0; j < NQ; j++) {
            if (i == hx && j == hy) continue;
            double x0 = (i - NQ / 2) * QS, y0 = (j - NQ / 2) * QS;
            double p[4][3];
            for (int k = 0; k < 4; k++) {
                int a = i + (k == 1 || k == 2), b = j + (k >= 2);
                p[k][0] = x0 + QS * (k == 1 || k == 2);
                p[k][1] = y0 + QS * (k >= 2);
                p[k][2] = jitter * (((a * 7 + b * 13) % 5) - 2) / 2.0; /* shared vertices: same z */
            }
            int ord[6] = {0, 1, 2, 0, 2, 3};
            for (int k = 0; k < 6; k++)
                for (int c = 0; c < 3; c++) tri[9 * nt + 3 * k + c] = p[ord[k]][c];
            nt += 2;
        }
    return nt;
}

static dem *make(const ij_scene *s, const double *tri, int nt)
{
    double sx[1] = {0};
    dem_config cfg = {0};
    cfg.ice = &s->ice;
    cfg.tri = tri;
    cfg.ntri = nt;
    cfg.nsec = 1;
    cfg.sec_x = sx;
    cfg.subsections = 1;
    cfg.seed = 1;
    dem *d = dem_create_config(&cfg);
    if (!d) exit(1);
    dem_set_uniform_water(d, -1000, 0, 0, 0);
    return d;
}

int main(void)
{
    ij_log_set_level(IJ_LOG_WARN);
    ij_scene s;
    if (ij_scene_load_string(&s, "bedplane.yaml", yaml, ".") != 0) exit(1);
    static double tri[NQ * NQ * 18];

    /* 1. drops: tilted 20 deg (edge first, then it rocks down flat), with a
     * sideways velocity and spin (friction), at two places; 1.5 s */
    double dmax = 0, zmin = 1e9;
    for (int bed = 0; bed < 2; bed++) {
        int nt = make_bed(tri, bed ? 4e-10 : 0.0, -1, -1);
        dem *d = make(&s, tri, nt);
        dem_add_floe(d, T1_D, T1_H, v3(0.3, 0.2, 0.8), v3(0.5, -0.2, 0), q4_axis_angle(v3(M_SQRT1_2, M_SQRT1_2, 0), 0.35),
                     v3(0, 0, 1.0));
        dem_add_floe(d, T1_D, T1_H, v3(-7.9, 6.1, 1.2), v3(-0.3, 0, 0), q4_axis_angle(v3(0, 1, 0), -0.3),
                     v3(0.5, 0, 0));
        while (dem_time(d) < 1.5 - 1e-9)
            if (dem_step(d) != 0) exit(1);
        static ij_vec3 x0[2];
        for (int i = 0; i < 2; i++) {
            ij_vec3 x;
            dem_floe_state(d, i, &x, NULL, NULL, NULL);
            int k = x.x < -4; /* the second floe (floes are renumbered in space) */
            if (bed == 0) x0[k] = x;
            else dmax = fmax(dmax, v3_norm(v3_sub(x, x0[k])));
            zmin = fmin(zmin, x.z);
        }
        dem_free(d);
    }
    printf("drops: planar vs searched bed differ by %.3e m after 1.5 s; lowest centre %.4f m\n", dmax, zmin);
    IJ_CHECK_ABS(dmax, 0.0, 1e-6);
    /* resting on the bed: centre about R2 - m g / k_n above it */
    IJ_CHECK(zmin > 0.2 && zmin < 0.31);

    /* 2. a hole: the square (5, 5) = [0, 4] x [0, 4] is left out */
    {
        int nt = make_bed(tri, 0.0, NQ / 2, NQ / 2);
        dem *d = make(&s, tri, nt);
        dem_add_floe(d, T1_D, T1_H, v3(2.0, 2.0, T1_R2), v3(0, 0, 0), q4(1, 0, 0, 0), v3(0, 0, 0));
        dem_add_floe(d, T1_D, T1_H, v3(-6.0, 2.0, T1_R2), v3(0, 0, 0), q4(1, 0, 0, 0), v3(0, 0, 0));
        while (dem_time(d) < 0.2 - 1e-9)
            if (dem_step(d) != 0) exit(1);
        ij_vec3 xh, xs;
        dem_floe_state(d, 0, &xh, NULL, NULL, NULL);
        dem_floe_state(d, 1, &xs, NULL, NULL, NULL);
        if (xh.x < xs.x) { /* floes are renumbered in space: xh is the one at x = 2 */
            ij_vec3 t = xh;
            xh = xs;
            xs = t;
        }
        double zf = T1_R2 - 0.5 * 9.81 * 0.2 * 0.2; /* free fall over 0.2 s: 0.196 m */
        printf("hole: floe over it at z = %.4f m (free fall %.4f m), beside it at z = %.4f m\n", xh.z, zf, xs.z);
        /* 5 mm: the integrator's first half step lags free fall by g dt t / 2
         * (1 mm); resting would leave it 0.16 m higher */
        IJ_CHECK_ABS(xh.z, zf, 5e-3);
        IJ_CHECK(xs.z > 0.2 && xs.z < 0.31);
        dem_free(d);
    }
    ij_scene_free(&s);
    return ij_test_finish("dem_bedplane");
}
