/* The DEM's wide arithmetic, the only place of its intrinsics and vector
 * types. dem_v4 holds 4 doubles, lane l belonging to the l-th item of a
 * block of four (pairs, floes, samples); dem_m4 its lane masks (all ones or
 * zero); dem_i4 four 32-bit offsets (in doubles) for gathers; dem_v2 two
 * doubles (the two rims of edge_newton). Every operation is lane-wise or an
 * exact data movement and gives each lane the bits of the scalar operation
 * (IEEE add, mul, div, sqrt; selects, loads, stores and transposes exact),
 * so a lane's result does not depend on its block or on the build.
 *
 * The types are GCC vectors: with AVX a dem_v4 is one register, without it
 * GCC lowers each operation to SSE2 halves or scalars. An operation that is
 * not a plain vector expression has its intrinsic (AVX, AVX2 for gathers
 * and index permutes) beside its plain-C form; the plain-C form is what
 * the baseline build runs, and DEM_V4_PLAIN selects it in any build (the
 * test dem_v4_ops compares the two forms lane by lane). What it holds:
 *   lanes:      v4_sel, v4_sqrt, v4_max, v4_min, v4_clamp1, DEM_ABS4,
 *               DEM_B4 (broadcast), v4_yzx, v4_zxy (the lane rotations of
 *               a cross product), v4_hsum, v4_pos
 *   masks:      v4_nge, v4_ngt, m4_bits, m4_any, m4_first, DEM_M4B
 *   memory:     v4_load, v4_store, v4_load3 (3 doubles, lane 3 zero),
 *               v4_store3, v4_store2, v4_store2hi, dem_copy32, dem_copy16
 *   gathers:    v4_gather (base[idx[l]]), i4_load, i4_fill (lanes
 *               outside a mask to its first lane)
 *   transposes: v4_tr4 (4x4), v4_cols2 (doubles 0, 1 of four records),
 *               v4_cols02 (doubles 0, 2), v4_store_cols (4 rows into four
 *               records of 4 doubles), v4_store_cols2, v4_store_cols3,
 *               v4_load43, v4_store43 (four consecutive vec3 as x, y, z
 *               lanes), v4_win2, v4_win3 (windows of two vectors)
 *   rounding:   v4_floor, i4_cvtt (truncation to int), i4_clamp
 *   2 lanes:    v2_load, v2_store
 *   pair list:  dem_list16 (16 entries of a floe's list: which touch,
 *               which the floe owns) */
#ifndef DEM_V4_H
#define DEM_V4_H

#include <math.h>
#include <string.h>

#if defined(__AVX__) && !defined(DEM_V4_PLAIN)
#define DEM_V4_AVX 1
#include <immintrin.h>
#endif
#if defined(__AVX2__) && !defined(DEM_V4_PLAIN)
#define DEM_V4_AVX2 1
#endif

/* Without AVX GCC warns that a 32-byte vector returned by value has another
 * ABI than with it; every function taking or returning one is static inline
 * (none crosses a translation unit), so the ABI never matters. */
#pragma GCC diagnostic ignored "-Wpsabi"

typedef double dem_v4 __attribute__((vector_size(32)));
typedef long long dem_m4 __attribute__((vector_size(32))); /* lane masks: all ones or zero */
typedef int dem_i4 __attribute__((vector_size(16)));       /* gather offsets, in doubles */
typedef double dem_v2 __attribute__((vector_size(16)));
#define DEM_B4(x) ((dem_v4){(x), (x), (x), (x)})
#define DEM_IL static inline __attribute__((always_inline))

/* m ? a : b, lane-wise (exact) */
static inline __attribute__((always_inline)) dem_v4 v4_sel(dem_m4 m, dem_v4 a, dem_v4 b)
{
    return (dem_v4)(((dem_m4)a & m) | ((dem_m4)b & ~m));
}
/* lane-wise square root (the correctly rounded IEEE sqrt of each lane) */
static inline __attribute__((always_inline)) dem_v4 v4_sqrt(dem_v4 a)
{
#ifdef DEM_V4_AVX
    return (dem_v4)_mm256_sqrt_pd((__m256d)a);
#else
    return (dem_v4){sqrt(a[0]), sqrt(a[1]), sqrt(a[2]), sqrt(a[3])};
#endif
}
/* a > b ? a : b lane-wise (vmaxpd: equal or NaN gives b) */
static inline __attribute__((always_inline)) dem_v4 v4_max(dem_v4 a, dem_v4 b)
{
#ifdef DEM_V4_AVX
    return (dem_v4)_mm256_max_pd((__m256d)a, (__m256d)b);
#else
    return v4_sel(a > b, a, b);
#endif
}

/* a < b ? a : b lane-wise (vminpd: equal or NaN gives b) */
static inline __attribute__((always_inline)) dem_v4 v4_min(dem_v4 a, dem_v4 b)
{
#ifdef DEM_V4_AVX
    return (dem_v4)_mm256_min_pd((__m256d)a, (__m256d)b);
#else
    return v4_sel(a < b, a, b);
#endif
}
/* c clamped to [-1, 1]: c > 1 ? 1 : (c < -1 ? -1 : c) (for c not NaN) */
static inline __attribute__((always_inline)) dem_v4 v4_clamp1(dem_v4 c)
{
    return v4_max(v4_min(c, DEM_B4(1.0)), DEM_B4(-1.0));
}
/* the unordered comparisons !(a >= b), !(a > b) (true where a lane is NaN) */
static inline __attribute__((always_inline)) dem_m4 v4_nge(dem_v4 a, dem_v4 b)
{
#ifdef DEM_V4_AVX
    return (dem_m4)_mm256_cmp_pd((__m256d)a, (__m256d)b, _CMP_NGE_UQ);
#else
    return ~(a >= b);
#endif
}
static inline __attribute__((always_inline)) dem_m4 v4_ngt(dem_v4 a, dem_v4 b)
{
#ifdef DEM_V4_AVX
    return (dem_m4)_mm256_cmp_pd((__m256d)a, (__m256d)b, _CMP_NGT_UQ);
#else
    return ~(a > b);
#endif
}
/* the sign bits of the lanes of m as bits 0-3 (lanes all-ones or zero) */
static inline __attribute__((always_inline)) int m4_bits(dem_m4 m)
{
#ifdef DEM_V4_AVX
    return _mm256_movemask_pd((__m256d)m);
#else
    return (int)((m[0] < 0) | (m[1] < 0) << 1 | (m[2] < 0) << 2 | (m[3] < 0) << 3);
#endif
}
static inline __attribute__((always_inline)) int m4_any(dem_m4 m) { return m4_bits(m) != 0; }
#define DEM_M4B(x) ((dem_m4){(x), (x), (x), (x)})
#define DEM_ABS4(v) ((dem_v4)((dem_m4)(v) & DEM_M4B(0x7fffffffffffffffLL)))


/* ---- lanes ---- */
/* max(x, 0) lane-wise (+0 for NaN and for -0) */
DEM_IL dem_v4 v4_pos(dem_v4 x) { return (dem_v4)((dem_m4)x & (x > DEM_B4(0.0))); }
/* the sum of the lanes, (l0 + l2) + (l1 + l3) */
DEM_IL double v4_hsum(dem_v4 x) { return (x[0] + x[2]) + (x[1] + x[3]); }
/* the lanes (1, 2, 0, 3) and (2, 0, 1, 3): a x b = yzx(a) zxy(b) - zxy(a) yzx(b)
 * for vectors (x, y, z, .) (GCC and clang spell the builtin differently) */
#if defined(__clang__)
DEM_IL dem_v4 v4_yzx(dem_v4 v) { return __builtin_shufflevector(v, v, 1, 2, 0, 3); }
DEM_IL dem_v4 v4_zxy(dem_v4 v) { return __builtin_shufflevector(v, v, 2, 0, 1, 3); }
#else
DEM_IL dem_v4 v4_yzx(dem_v4 v) { return __builtin_shuffle(v, (dem_m4){1, 2, 0, 3}); }
DEM_IL dem_v4 v4_zxy(dem_v4 v) { return __builtin_shuffle(v, (dem_m4){2, 0, 1, 3}); }
#endif

/* ---- masks ---- */
/* lanes 0 .. n-1 set (0 <= n <= 4) */
DEM_IL dem_m4 m4_first(int n) { return (dem_m4){-(n > 0), -(n > 1), -(n > 2), -(n > 3)}; }

/* ---- memory (unaligned; p need not be 32-byte aligned) ---- */
DEM_IL dem_v4 v4_load(const double *p)
{
#ifdef DEM_V4_AVX
    return (dem_v4)_mm256_loadu_pd(p);
#else
    dem_v4 v;
    memcpy(&v, p, sizeof v);
    return v;
#endif
}
DEM_IL void v4_store(double *p, dem_v4 v)
{
#ifdef DEM_V4_AVX
    _mm256_storeu_pd(p, (__m256d)v);
#else
    memcpy(p, &v, sizeof v);
#endif
}
/* p[0 .. 2] into lanes 0-2, lane 3 zero (nothing read past p[2]) */
DEM_IL dem_v4 v4_load3(const double *p)
{
#ifdef DEM_V4_AVX
    return (dem_v4)_mm256_maskload_pd(p, (__m256i)(dem_m4){-1, -1, -1, 0});
#else
    return (dem_v4){p[0], p[1], p[2], 0.0};
#endif
}
/* lanes 0-2 into p[0 .. 2] (p[3] untouched) */
DEM_IL void v4_store3(double *p, dem_v4 v)
{
#ifdef DEM_V4_AVX
    _mm256_maskstore_pd(p, (__m256i)(dem_m4){-1, -1, -1, 0}, (__m256d)v);
#else
    p[0] = v[0], p[1] = v[1], p[2] = v[2];
#endif
}
/* lanes 0, 1 into p[0], p[1]; lanes 2, 3 (v4_store2hi) */
DEM_IL void v4_store2(double *p, dem_v4 v)
{
#ifdef DEM_V4_AVX
    _mm_storeu_pd(p, _mm256_castpd256_pd128((__m256d)v));
#else
    p[0] = v[0], p[1] = v[1];
#endif
}
DEM_IL void v4_store2hi(double *p, dem_v4 v)
{
#ifdef DEM_V4_AVX
    _mm_storeu_pd(p, _mm256_extractf128_pd((__m256d)v, 1));
#else
    p[0] = v[2], p[1] = v[3];
#endif
}
/* 32 and 16 bytes from s to d (any types: a copy of the bits) */
DEM_IL void dem_copy32(void *d, const void *s)
{
#ifdef DEM_V4_AVX
    _mm256_storeu_si256((__m256i *)d, _mm256_loadu_si256((const __m256i *)s));
#else
    memcpy(d, s, 32);
#endif
}
DEM_IL void dem_copy16(void *d, const void *s)
{
#ifdef DEM_V4_AVX
    _mm_storeu_si128((__m128i *)d, _mm_loadu_si128((const __m128i *)s));
#else
    memcpy(d, s, 16);
#endif
}

/* ---- gathers ---- */
/* p[0 .. 3] as offsets */
DEM_IL dem_i4 i4_load(const int *p)
{
    dem_i4 v;
    memcpy(&v, p, sizeof v);
    return v;
}
/* lane l: base[idx[l]] */
DEM_IL dem_v4 v4_gather(const double *base, dem_i4 idx)
{
#ifdef DEM_V4_AVX2
    return (dem_v4)_mm256_i32gather_pd(base, (__m128i)idx, 8);
#else
    return (dem_v4){base[idx[0]], base[idx[1]], base[idx[2]], base[idx[3]]};
#endif
}
/* v with the lanes outside the mask lm (bits 0-3, not 0) set to the first
 * lane of lm */
DEM_IL dem_i4 i4_fill(dem_i4 v, unsigned lm)
{
    if (__builtin_expect(lm == 15u, 1)) return v;
#ifdef DEM_V4_AVX2
    static const int ctl[16][4] __attribute__((aligned(16))) = {
        {0, 1, 2, 3}, {0, 0, 0, 0}, {1, 1, 1, 1}, {0, 1, 0, 0}, {2, 2, 2, 2}, {0, 0, 2, 0}, {1, 1, 2, 1}, {0, 1, 2, 0},
        {3, 3, 3, 3}, {0, 0, 0, 3}, {1, 1, 1, 3}, {0, 1, 0, 3}, {2, 2, 2, 3}, {0, 0, 2, 3}, {1, 1, 2, 3}, {0, 1, 2, 3}};
    return (dem_i4)_mm_castps_si128(
        _mm_permutevar_ps(_mm_castsi128_ps((__m128i)v), _mm_load_si128((const __m128i *)(const void *)ctl[lm])));
#else
    const int l0 = __builtin_ctz(lm);
    return (dem_i4){v[lm & 1u ? 0 : l0], v[lm >> 1 & 1u ? 1 : l0], v[lm >> 2 & 1u ? 2 : l0], v[lm >> 3 & 1u ? 3 : l0]};
#endif
}

/* ---- transposes ---- */
/* rows r0 .. r3 as columns: c[l] = (r0[l], r1[l], r2[l], r3[l]) */
DEM_IL void v4_tr4(dem_v4 r0, dem_v4 r1, dem_v4 r2, dem_v4 r3, dem_v4 c[4])
{
#ifdef DEM_V4_AVX
    const __m256d t0 = _mm256_unpacklo_pd((__m256d)r0, (__m256d)r1), t1 = _mm256_unpackhi_pd((__m256d)r0, (__m256d)r1);
    const __m256d t2 = _mm256_unpacklo_pd((__m256d)r2, (__m256d)r3), t3 = _mm256_unpackhi_pd((__m256d)r2, (__m256d)r3);
    c[0] = (dem_v4)_mm256_permute2f128_pd(t0, t2, 0x20);
    c[1] = (dem_v4)_mm256_permute2f128_pd(t1, t3, 0x20);
    c[2] = (dem_v4)_mm256_permute2f128_pd(t0, t2, 0x31);
    c[3] = (dem_v4)_mm256_permute2f128_pd(t1, t3, 0x31);
#else
    for (int l = 0; l < 4; l++) c[l] = (dem_v4){r0[l], r1[l], r2[l], r3[l]};
#endif
}
/* lane l of *c0, *c1: p_l[0], p_l[1] (16 bytes read at each p_l) */
DEM_IL void v4_cols2(const double *p0, const double *p1, const double *p2, const double *p3, dem_v4 *c0, dem_v4 *c1)
{
#ifdef DEM_V4_AVX
    const __m256d a = _mm256_insertf128_pd(_mm256_castpd128_pd256(_mm_loadu_pd(p0)), _mm_loadu_pd(p2), 1);
    const __m256d b = _mm256_insertf128_pd(_mm256_castpd128_pd256(_mm_loadu_pd(p1)), _mm_loadu_pd(p3), 1);
    *c0 = (dem_v4)_mm256_unpacklo_pd(a, b);
    *c1 = (dem_v4)_mm256_unpackhi_pd(a, b);
#else
    *c0 = (dem_v4){p0[0], p1[0], p2[0], p3[0]};
    *c1 = (dem_v4){p0[1], p1[1], p2[1], p3[1]};
#endif
}
/* lane l of *c0, *c2: p_l[0], p_l[2] (32 bytes read at each p_l) */
DEM_IL void v4_cols02(const double *p0, const double *p1, const double *p2, const double *p3, dem_v4 *c0, dem_v4 *c2)
{
#ifdef DEM_V4_AVX
    const __m256d t0 = _mm256_unpacklo_pd(_mm256_loadu_pd(p0), _mm256_loadu_pd(p1));
    const __m256d t2 = _mm256_unpacklo_pd(_mm256_loadu_pd(p2), _mm256_loadu_pd(p3));
    *c0 = (dem_v4)_mm256_permute2f128_pd(t0, t2, 0x20);
    *c2 = (dem_v4)_mm256_permute2f128_pd(t0, t2, 0x31);
#else
    *c0 = (dem_v4){p0[0], p1[0], p2[0], p3[0]};
    *c2 = (dem_v4){p0[2], p1[2], p2[2], p3[2]};
#endif
}
/* o[l][0 .. 3] = (r0[l], r1[l], r2[l], r3[l]): half a transpose (the
 * in-lane unpacks), each record's four doubles stored as two 16-byte
 * halves, the high ones straight from the upper half of the register
 * (no cross-lane shuffle) */
DEM_IL void v4_store_cols(double *const o[4], dem_v4 r0, dem_v4 r1, dem_v4 r2, dem_v4 r3)
{
#ifdef DEM_V4_AVX
    const __m256d t0 = _mm256_unpacklo_pd((__m256d)r0, (__m256d)r1), t1 = _mm256_unpackhi_pd((__m256d)r0, (__m256d)r1);
    const __m256d t2 = _mm256_unpacklo_pd((__m256d)r2, (__m256d)r3), t3 = _mm256_unpackhi_pd((__m256d)r2, (__m256d)r3);
    _mm_storeu_pd(o[0], _mm256_castpd256_pd128(t0));
    _mm_storeu_pd(o[0] + 2, _mm256_castpd256_pd128(t2));
    _mm_storeu_pd(o[1], _mm256_castpd256_pd128(t1));
    _mm_storeu_pd(o[1] + 2, _mm256_castpd256_pd128(t3));
    _mm_storeu_pd(o[2], _mm256_extractf128_pd(t0, 1));
    _mm_storeu_pd(o[2] + 2, _mm256_extractf128_pd(t2, 1));
    _mm_storeu_pd(o[3], _mm256_extractf128_pd(t1, 1));
    _mm_storeu_pd(o[3] + 2, _mm256_extractf128_pd(t3, 1));
#else
    for (int l = 0; l < 4; l++) o[l][0] = r0[l], o[l][1] = r1[l], o[l][2] = r2[l], o[l][3] = r3[l];
#endif
}
/* o[l][0 .. 1] = (r0[l], r1[l]) */
DEM_IL void v4_store_cols2(double *const o[4], dem_v4 r0, dem_v4 r1)
{
#ifdef DEM_V4_AVX
    const __m256d t0 = _mm256_unpacklo_pd((__m256d)r0, (__m256d)r1), t1 = _mm256_unpackhi_pd((__m256d)r0, (__m256d)r1);
    _mm_storeu_pd(o[0], _mm256_castpd256_pd128(t0));
    _mm_storeu_pd(o[1], _mm256_castpd256_pd128(t1));
    _mm_storeu_pd(o[2], _mm256_extractf128_pd(t0, 1));
    _mm_storeu_pd(o[3], _mm256_extractf128_pd(t1, 1));
#else
    for (int l = 0; l < 4; l++) o[l][0] = r0[l], o[l][1] = r1[l];
#endif
}
/* o[l][0 .. 2] = (r0[l], r1[l], r2[l]) (o[l][3] untouched) */
DEM_IL void v4_store_cols3(double *const o[4], dem_v4 r0, dem_v4 r1, dem_v4 r2)
{
    dem_v4 c[4];
    v4_tr4(r0, r1, r2, r2, c);
    for (int l = 0; l < 4; l++) v4_store3(o[l], c[l]);
}


/* ---- more lanes ---- */
/* floor of each lane */
DEM_IL dem_v4 v4_floor(dem_v4 a)
{
#ifdef DEM_V4_AVX
    return (dem_v4)_mm256_floor_pd((__m256d)a);
#else
    return (dem_v4){floor(a[0]), floor(a[1]), floor(a[2]), floor(a[3])};
#endif
}
/* each lane truncated to int (vcvttpd2dq): INT_MIN for NaN and out of range */
DEM_IL dem_i4 i4_cvtt(dem_v4 a)
{
#ifdef DEM_V4_AVX
    return (dem_i4)_mm256_cvttpd_epi32((__m256d)a);
#else
    dem_i4 r;
    for (int l = 0; l < 4; l++) r[l] = a[l] > -2147483649.0 && a[l] < 2147483648.0 ? (int)a[l] : (-2147483647 - 1);
    return r;
#endif
}
/* lo <= v <= hi lane-wise (lo <= hi) */
DEM_IL dem_i4 i4_clamp(dem_i4 v, int lo, int hi)
{
    const dem_i4 L = {lo, lo, lo, lo}, H = {hi, hi, hi, hi};
    const dem_i4 a = v < L, b = v > H;
    return (v & ~(a | b)) | (L & a) | (H & b);
}
/* windows of the 8 lanes of (a, b): (a3, b0, b1, b2) and (a2, a3, b0, b1) */
DEM_IL dem_v4 v4_win3(dem_v4 a, dem_v4 b)
{
#ifdef DEM_V4_AVX
    const __m256d m = _mm256_permute2f128_pd((__m256d)a, (__m256d)b, 0x21); /* a2 a3 b0 b1 */
    return (dem_v4)_mm256_shuffle_pd(m, (__m256d)b, 0x5);                     /* a3 b0 b1 b2 */
#else
    return (dem_v4){a[3], b[0], b[1], b[2]};
#endif
}
DEM_IL dem_v4 v4_win2(dem_v4 a, dem_v4 b)
{
#ifdef DEM_V4_AVX
    return (dem_v4)_mm256_permute2f128_pd((__m256d)a, (__m256d)b, 0x21);
#else
    return (dem_v4){a[2], a[3], b[0], b[1]};
#endif
}
/* two doubles from and to memory (unaligned) */
DEM_IL dem_v2 v2_load(const double *p)
{
    dem_v2 v;
    memcpy(&v, p, sizeof v);
    return v;
}
DEM_IL void v2_store(double *p, dem_v2 v) { memcpy(p, &v, sizeof v); }

/* four consecutive (x, y, z) triples at p (12 doubles) as the lanes x, y, z,
 * and back */
DEM_IL void v4_load43(const double *p, dem_v4 *x, dem_v4 *y, dem_v4 *z)
{
#ifdef DEM_V4_AVX
    const __m256d r0 = _mm256_loadu_pd(p), r1 = _mm256_loadu_pd(p + 4), r2 = _mm256_loadu_pd(p + 8);
    const __m256d u0 = _mm256_permute2f128_pd(r0, r1, 0x30); /* x0 y0 x2 y2 */
    const __m256d u1 = _mm256_permute2f128_pd(r0, r2, 0x21); /* z0 x1 z2 x3 */
    const __m256d u2 = _mm256_permute2f128_pd(r1, r2, 0x30); /* y1 z1 y3 z3 */
    *x = (dem_v4)_mm256_shuffle_pd(u0, u1, 0xA);
    *y = (dem_v4)_mm256_shuffle_pd(u0, u2, 0x5);
    *z = (dem_v4)_mm256_shuffle_pd(u1, u2, 0xA);
#else
    *x = (dem_v4){p[0], p[3], p[6], p[9]};
    *y = (dem_v4){p[1], p[4], p[7], p[10]};
    *z = (dem_v4){p[2], p[5], p[8], p[11]};
#endif
}
DEM_IL void v4_store43(double *p, dem_v4 x, dem_v4 y, dem_v4 z)
{
#ifdef DEM_V4_AVX
    const __m256d X = (__m256d)x, Y = (__m256d)y, Z = (__m256d)z;
    const __m256d u0 = _mm256_shuffle_pd(X, Y, 0x0); /* x0 y0 x2 y2 */
    const __m256d u1 = _mm256_shuffle_pd(Z, X, 0xA); /* z0 x1 z2 x3 */
    const __m256d u2 = _mm256_shuffle_pd(Y, Z, 0xF); /* y1 z1 y3 z3 */
    _mm256_storeu_pd(p, _mm256_permute2f128_pd(u0, u1, 0x20));
    _mm256_storeu_pd(p + 4, _mm256_permute2f128_pd(u2, u0, 0x30));
    _mm256_storeu_pd(p + 8, _mm256_permute2f128_pd(u1, u2, 0x31));
#else
    for (int l = 0; l < 4; l++) p[3 * l] = x[l], p[3 * l + 1] = y[l], p[3 * l + 2] = z[l];
#endif
}

/* ---- a floe's pair list, 16 entries at a time ---- */
/* The entries ad[0 .. n-1] (at most 16 read; n >= 1) of a floe's list of
 * pairs: bit k of *mt set when entry k's pair touches (bit 0 of flags[ad[k]];
 * flags has 3 readable bytes past its last pair), bit k of *mm when besides
 * its first floe pi[ad[k]] is i; pk[k] = ad[k] for those (the others
 * unspecified). With AVX2: two vectors of 8 entries, the flags and first
 * floes by gathers. */
DEM_IL void dem_list16(const int *ad, int n, const unsigned char *flags, const int *pi, int i, unsigned *mt,
                       unsigned *mm, int pk[16])
{
#ifdef DEM_V4_AVX2
    const __m256i lane = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7), vi = _mm256_set1_epi32(i);
    const int *tf = (const int *)(const void *)flags;
    const __m256i left = _mm256_set1_epi32(n);
    const __m256i live0 = _mm256_cmpgt_epi32(left, lane);
    const __m256i live1 = _mm256_cmpgt_epi32(left, _mm256_add_epi32(lane, _mm256_set1_epi32(8)));
    const __m256i vp0 = _mm256_maskload_epi32(ad, live0);
    const __m256i vp1 = _mm256_maskload_epi32(ad + 8, live1);
    const __m256i tm0 = _mm256_slli_epi32(_mm256_mask_i32gather_epi32(_mm256_setzero_si256(), tf, vp0, live0, 1), 31);
    const __m256i tm1 = _mm256_slli_epi32(_mm256_mask_i32gather_epi32(_mm256_setzero_si256(), tf, vp1, live1, 1), 31);
    *mt = (unsigned)_mm256_movemask_ps(_mm256_castsi256_ps(tm0)) |
          (unsigned)_mm256_movemask_ps(_mm256_castsi256_ps(tm1)) << 8;
    /* (the first floes of all the live entries: this gather does not wait
     * for the flags' one) */
    const __m256i own0 = _mm256_mask_i32gather_epi32(_mm256_setzero_si256(), pi, vp0, live0, 4);
    const __m256i own1 = _mm256_mask_i32gather_epi32(_mm256_setzero_si256(), pi, vp1, live1, 4);
    *mm = *mt & ((unsigned)_mm256_movemask_ps(_mm256_castsi256_ps(_mm256_cmpeq_epi32(own0, vi))) |
                 (unsigned)_mm256_movemask_ps(_mm256_castsi256_ps(_mm256_cmpeq_epi32(own1, vi))) << 8);
    _mm256_storeu_si256((__m256i *)(void *)pk, vp0);
    _mm256_storeu_si256((__m256i *)(void *)(pk + 8), vp1);
#else
    unsigned t = 0, m = 0;
    const int nk = n < 16 ? n : 16;
    for (int k = 0; k < nk; k++) {
        const int p = ad[k];
        pk[k] = p;
        if (flags[p] & 1) {
            t |= 1u << k;
            if (pi[p] == i) m |= 1u << k;
        }
    }
    *mt = t;
    *mm = m;
#endif
}

#undef DEM_IL
#endif
