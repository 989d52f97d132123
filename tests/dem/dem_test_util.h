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

/* Table 1 floe: d = 2.6 m, h = 0.6 m -> R1 = 1.0 m, R2 = 0.3 m. */
#define T1_D 2.6
#define T1_H 0.6
#define T1_R1 1.0
#define T1_R2 0.3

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

#endif
