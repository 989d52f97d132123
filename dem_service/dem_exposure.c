/* The exposure rule (docs/model.md part 3): is a floe in the lee of a
 * neighbour, with the water coming from rel? */
#include "dem_internal.h"
#include "dem_law.h"

#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <stdio.h>
#include <string.h>
#ifdef __AVX__
#include <immintrin.h>
#endif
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

/* Does a neighbour in the block k .. k+3 of i's list shadow it? */
#ifdef DEM_LIST_AVX2
typedef struct {
    __m256d xx, xy, xz, rx, ry, rz, cc;
} shadow_ctx;
static inline int shadow_block(const shadow_lists *S, const shadow_ctx *c, int k)
{
    /* 4 neighbours at a time: the same operations, in the same order, as
     * the scalar test below (so the same answer bit for bit) */
    const double *G = (const double *)S->geo + DEM_GEO_X;
    /* the four neighbours' x: a row load each (x and the next double of
     * the record, n.x) and a transpose, instead of three gathers */
    _Static_assert(DEM_GEO_X + 4 <= DEM_GEO_STRIDE, "dem_geo: 4 doubles from x");
    const int *g = &S->g[k];
    const __m256d r0 = _mm256_loadu_pd(G + g[0]), r1 = _mm256_loadu_pd(G + g[1]);
    const __m256d r2 = _mm256_loadu_pd(G + g[2]), r3 = _mm256_loadu_pd(G + g[3]);
    const __m256d t0 = _mm256_unpacklo_pd(r0, r1), t1 = _mm256_unpackhi_pd(r0, r1); /* x0 x1 z0 z1, y0 y1 . . */
    const __m256d t2 = _mm256_unpacklo_pd(r2, r3), t3 = _mm256_unpackhi_pd(r2, r3);
    const __m256d dx = _mm256_sub_pd(_mm256_permute2f128_pd(t0, t2, 0x20), c->xx);
    const __m256d dy = _mm256_sub_pd(_mm256_permute2f128_pd(t1, t3, 0x20), c->xy);
    const __m256d dz = _mm256_sub_pd(_mm256_permute2f128_pd(t0, t2, 0x31), c->xz);
    const __m256d dr = _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(dx, c->rx), _mm256_mul_pd(dy, c->ry)),
                                     _mm256_mul_pd(dz, c->rz));
    const __m256d dm2 = _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(dx, dx), _mm256_mul_pd(dy, dy)),
                                      _mm256_mul_pd(dz, dz));
    const __m256d in = _mm256_and_pd(_mm256_cmp_pd(dr, _mm256_setzero_pd(), _CMP_GT_OQ),
                                     _mm256_cmp_pd(dm2, _mm256_loadu_pd(&S->lim2[k]), _CMP_LT_OQ));
    return _mm256_movemask_pd(
        _mm256_and_pd(in, _mm256_cmp_pd(_mm256_mul_pd(dr, dr), _mm256_mul_pd(c->cc, dm2), _CMP_GT_OQ)));
}
#else
typedef struct {
    ij_vec3 x, rel;
    double c2r2;
} shadow_ctx;
static inline int shadow_block(const shadow_lists *S, const shadow_ctx *c, int k)
{
    const double *G = (const double *)S->geo + DEM_GEO_X;
    for (int l = k; l < k + 4; l++) {
        const double *gj = G + S->g[l];
        const ij_vec3 dab = v3(gj[0] - c->x.x, gj[1] - c->x.y, gj[2] - c->x.z);
        const double dr = v3_dot(dab, c->rel), dm2 = v3_norm2(dab);
        if (dr > 0 && dm2 < S->lim2[l] && dr * dr > c->c2r2 * dm2) return 1;
    }
    return 0;
}
#endif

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
#ifdef DEM_LIST_AVX2
    shadow_ctx c;
    c.xx = _mm256_set1_pd(gi->x.x), c.xy = _mm256_set1_pd(gi->x.y), c.xz = _mm256_set1_pd(gi->x.z);
    c.rx = _mm256_set1_pd(gi->rel.x), c.ry = _mm256_set1_pd(gi->rel.y), c.rz = _mm256_set1_pd(gi->rel.z);
    c.cc = _mm256_set1_pd(c2r2);
#else
    const shadow_ctx c = {gi->x, gi->rel, c2r2};
#endif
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
