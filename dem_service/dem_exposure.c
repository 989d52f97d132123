/* The exposure rule (docs/model.md part 3): is a floe in the lee of a
 * neighbour, with the water coming from rel? */
#include "dem_internal.h"
#include "dem_law.h"
#include "dem_v4.h"

#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <stdio.h>
#include <string.h>
#ifdef _OPENMP
#include <omp.h>
#endif

#include "ij_log.h"

/* The shadow lists' arrays, copied into locals by the loop over the floes
 * (its stores of exposed[] are char stores: the arrays' pointers in struct
 * dem would be loaded again after each) */
typedef struct {
    const dem_geo *geo;
    const int *start, *g;
    const double *lim2;
    int *hint;
} shadow_lists;

/* Does a neighbour in the block k .. k+3 of i's list shadow it? Four
 * neighbours in the lanes (dem_v4.h), each lane the operations of the rule
 * below (floe_shadowed) */
typedef struct {
    dem_v4 xx, xy, xz, rx, ry, rz, cc;
} shadow_ctx;
static inline int shadow_block(const shadow_lists *S, const shadow_ctx *c, int k)
{
    const double *G = (const double *)S->geo + DEM_GEO_X;
    /* the four neighbours' x: a row load each (x and the next double of
     * the record, n.x) and a transpose, instead of three gathers */
    _Static_assert(DEM_GEO_X + 4 <= DEM_GEO_STRIDE, "dem_geo: 4 doubles from x");
    const int *g = &S->g[k];
    dem_v4 r[4];
    v4_tr4(v4_load(G + g[0]), v4_load(G + g[1]), v4_load(G + g[2]), v4_load(G + g[3]), r);
    const dem_v4 dx = r[0] - c->xx, dy = r[1] - c->xy, dz = r[2] - c->xz;
    const dem_v4 dr = dx * c->rx + dy * c->ry + dz * c->rz;
    const dem_v4 dm2 = dx * dx + dy * dy + dz * dz;
    return m4_any((dr > DEM_B4(0.0)) & (dm2 < v4_load(&S->lim2[k])) & (dr * dr > c->cc * dm2));
}

/* Exposure rule (docs/model.md part 3): floe i is shadowed when another floe
 * j lies within L_ij = shadow_distance (R_out,i + R_out,j) of it and in the
 * cone of half angle shadow_angle around rel_i (the direction the water comes
 * from): with dab = x_j - x_i and dr = dab.rel_i, dr > 0, |dab|^2 < L_ij^2
 * and dr^2 > cos^2 |dab|^2 |rel_i|^2 (c2r2; no square root). Every such j is
 * in i's shadow list (build_list), so the answer does not depend on the skin
 * or on the age of the list. The last shadower is tried first (a floe's
 * neighbours and flow direction change slowly); the answer is the same
 * whatever the order. */
static inline int floe_shadowed(const shadow_lists *S, int i)
{
    const dem_geo *gi = &S->geo[i];
    const double c2r2 = gi->c2r2;
    const int k0 = S->start[i], k1 = S->start[i + 1];
    /* (|rel| <= 1e-9 m/s: c2r2 = INFINITY, dr^2 > c2r2 dm2 never holds, and
     * the list has a block at least) */
    const shadow_ctx c = {DEM_B4(gi->x.x),   DEM_B4(gi->x.y),   DEM_B4(gi->x.z), DEM_B4(gi->rel.x),
                          DEM_B4(gi->rel.y), DEM_B4(gi->rel.z), DEM_B4(c2r2)};
    int h = k0 + S->hint[i]; /* the block of the last shadower first */
    if (h >= k1) h = k0;
    if (shadow_block(S, &c, h)) return 1;
    for (int k = k0; k < k1; k += 4)
        if (k != h && shadow_block(S, &c, k)) {
            S->hint[i] = k - k0;
            return 1;
        }
    return 0;
}

void dem_exposure_range(dem *d, int i0, int i1)
{
    const shadow_lists S = {d->geo, d->nbr_start, d->nbr_g, d->nbr_lim2, d->nbr_hint};
    unsigned char *const ex = d->exposed;
    for (int i = i0; i < i1; i++) ex[i] = !floe_shadowed(&S, i);
}
