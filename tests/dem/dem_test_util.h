/* Shared set-up for the DEM tests: a scene from a YAML string, its channel,
 * and a DEM built from them. Only the library's public API is used. */
#ifndef DEM_TEST_UTIL_H
#define DEM_TEST_UTIL_H

#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "dem.h"
#include "ij_log.h"
#include "ij_test.h"

/* A random unit vector, uniform on the sphere (rejection from the cube,
 * urand of ij_test.h). */
static inline ij_vec3 runit(void)
{
    for (;;) {
        ij_vec3 v = v3(2 * urand() - 1, 2 * urand() - 1, 2 * urand() - 1);
        double n = v3_norm(v);
        if (n > 0.1 && n <= 1) return v3_scale(v, 1.0 / n);
    }
}

typedef struct {
    ij_scene s;
    ij_channel ch;
    dem *d;
} dem_fixture;

static inline int fixture_open(dem_fixture *f, const char *yaml)
{
    if (ij_scene_load_string(&f->s, "test.yaml", yaml, ".") != 0) return -1;
    if (ij_channel_build(&f->s, &f->ch) != 0) return -1;
    f->d = dem_create(&f->s, &f->ch);
    return f->d ? 0 : -1;
}

static inline void fixture_close(dem_fixture *f)
{
    dem_free(f->d);
    ij_channel_free(&f->ch);
    ij_scene_free(&f->s);
}

/* A normal impact at v0 on the linear spring-dashpot (stiffness k, the
 * damping of restitution e, reduced mass m_eff) with the no-tension cut-off:
 *   delta(t) = (v0/b) e^{-a t} sin(b t),  a = zeta w0, b = w0 sqrt(1 - zeta^2),
 *   w0 = sqrt(k/m_eff), zeta = -ln e / sqrt(pi^2 + ln^2 e).
 * Maximum overlap at tan(b t_m) = b/a. The contact ends when the force
 * k delta + c delta' (c = 2 a m_eff) reaches zero: tan(b t*) = -2ab/(w0^2 - 2a^2),
 * b t* in (pi/2, pi); the exit speed is -delta'(t*). Gives the contact time
 * t*, the exit-speed ratio and the maximum overlap. */
static inline void spring_dashpot_exit(double k, double e_n, double meff, double v0, double *tc,
                                       double *e, double *dmax)
{
    double le = log(e_n);
    double zeta = -le / sqrt(M_PI * M_PI + le * le);
    double w0 = sqrt(k / meff), a = zeta * w0, b = w0 * sqrt(1 - zeta * zeta);
    double tm = atan(b / a) / b;
    *dmax = v0 / b * exp(-a * tm) * sin(b * tm);
    double ts = (M_PI - atan(2 * a * b / (w0 * w0 - 2 * a * a))) / b;
    *tc = ts;
    *e = -(v0 / b) * exp(-a * ts) * (b * cos(b * ts) - a * sin(b * ts)) / v0;
}

/* Table 1 floe: d = 2.6 m, h = 0.6 m -> R1 = 1.0 m, R2 = 0.3 m. */
#define T1_D 2.6
#define T1_H 0.6
#define T1_R1 1.0
#define T1_R2 0.3

/* A head-on impact of Table 1 floes in the scene `yaml` (no gravity, water
 * at stage 90, a barrier at chainage 30): wall = 0: floe A at 1 m/s hits
 * floe B at rest; wall = 1: floe A hits the barrier. The contact time (from
 * the first step with a contact force to the first without), the exit-speed
 * ratio and the largest overlap. */
static inline void impact_run(const char *yaml, int wall, double *tc, double *e, double *dmax)
{
    dem_fixture f;
    if (fixture_open(&f, yaml) != 0) exit(1);
    dem_set_uniform_water(f.d, 90, 0, 0, 0);
    double v0 = 1.0, xa = wall ? 30 - 1.3 - 1e-6 : 10.0;
    int ida = dem_add_floe(f.d, T1_D, T1_H, v3(xa, 0, 110), v3(v0, 0, 0), q4(1, 0, 0, 0), v3(0, 0, 0)), idb = -1;
    if (!wall)
        idb = dem_add_floe(f.d, T1_D, T1_H, v3(xa + 2.6 + 1e-6, 0, 110), v3(0, 0, 0), q4(1, 0, 0, 0), v3(0, 0, 0));
    double t_on = -1, t_off = -1, dm = 0;
    for (int s = 0; s < 400000 && t_off < 0; s++) {
        double t0 = dem_time(f.d);
        dem_step(f.d);
        ij_vec3 x0, x1;
        int ia = dem_find(f.d, ida), ib = wall ? -1 : dem_find(f.d, idb); /* indices may change */
        dem_floe_state(f.d, ia, &x0, NULL, NULL, NULL);
        double gap;
        if (wall) {
            gap = 30 - (x0.x + 1.3);
        } else {
            dem_floe_state(f.d, ib, &x1, NULL, NULL, NULL);
            gap = x1.x - x0.x - 2.6;
        }
        /* forces of step s act from positions at t0; contact while gap < 0 */
        ij_vec3 F = dem_floe_force(f.d, ia, wall ? DEM_F_BARRIER : DEM_F_CONTACTS);
        if (F.x != 0 && t_on < 0) t_on = t0;
        if (t_on >= 0 && F.x == 0 && t_off < 0) t_off = t0;
        if (-gap > dm) dm = -gap;
    }
    ij_vec3 va, vb = v3(0, 0, 0);
    dem_floe_state(f.d, dem_find(f.d, ida), NULL, &va, NULL, NULL);
    if (!wall) dem_floe_state(f.d, dem_find(f.d, idb), NULL, &vb, NULL, NULL);
    *tc = t_off - t_on;
    *e = (vb.x - va.x) / v0;
    *dmax = dm;
    fixture_close(&f);
}

/* Cross-section area of the floe (axis vertical) at height z from its centre:
 * a disk of radius R1 + sqrt(R2^2 - z^2). Independent of the code. */
static inline double floe_area_at(double R1, double R2, double z)
{
    double r = R1 + sqrt(fmax(R2 * R2 - z * z, 0.0));
    return M_PI * r * r;
}

/* Volume below height zw (from the centre) by composite Simpson in z. */
static inline double floe_vol_below(double R1, double R2, double zw)
{
    if (zw <= -R2) return 0;
    if (zw > R2) zw = R2;
    /* substitute z = -R2 cos(u) to resolve the sqrt ends */
    double u1 = acos(-zw / R2);
    int n = 20000;
    double h = u1 / n, s = 0;
    for (int k = 0; k <= n; k++) {
        double u = k * h, z = -R2 * cos(u);
        double f = floe_area_at(R1, R2, z) * R2 * sin(u);
        s += f * (k == 0 || k == n ? 1 : (k % 2 ? 4 : 2));
    }
    return s * h / 3;
}

/* The closest point of the disk (centre c, unit normal n, radius R) to p */
static inline ij_vec3 ref_disk_proj(ij_vec3 c, ij_vec3 n, double R, ij_vec3 p)
{
    ij_vec3 d = v3_perp(v3_sub(p, c), n);
    double r = v3_norm(d);
    if (r > R) d = v3_scale(d, R / r);
    return v3_add(c, d);
}

/* Squared distance of two disks by alternating projections (independent of
 * the code under test): four random starts, each run until the pair moves
 * less than 1e-15 m; the smallest. */
static inline double ref_disk_dist2(ij_vec3 ca, ij_vec3 na, double Ra, ij_vec3 cb, ij_vec3 nb, double Rb)
{
    double best = INFINITY;
    for (int start = 0; start < 4; start++) { /* a few starts: robust to slow convergence */
        ij_vec3 pa = ref_disk_proj(ca, na, Ra, v3_add(ca, v3_scale(runit(), 2 * Ra)));
        ij_vec3 pb = ref_disk_proj(cb, nb, Rb, pa);
        for (int it = 0; it < 20000; it++) {
            ij_vec3 qa = ref_disk_proj(ca, na, Ra, pb);
            ij_vec3 qb = ref_disk_proj(cb, nb, Rb, qa);
            double mv = v3_norm2(v3_sub(qa, pa)) + v3_norm2(v3_sub(qb, pb));
            pa = qa;
            pb = qb;
            if (mv < 1e-30) break;
        }
        double d2 = v3_norm2(v3_sub(pa, pb));
        if (d2 < best) best = d2;
    }
    return best;
}

#endif
