/* The DEM's 4-lane double vector: lane l of every dem_v4 belongs to the l-th
 * item of a block of four (pairs, floes). Every operation here is lane-wise
 * and gives each lane the bits of the scalar operation (IEEE add, mul, div,
 * sqrt; selects exact), so a lane's result does not depend on its block. The
 * type is a GCC vector: with AVX it is one register, without it GCC splits
 * it into SSE2 halves or scalars. Where a lane operation is not a vector
 * expression (sqrt, max, min, unordered compares, movemask) its intrinsic is
 * here beside its plain-C form, which every build compiles. (The lanes'
 * transposes, gathers and masked stores in dem_contact.c, the integrator's
 * lanes in dem_integrate.c, the bed's bed_v4 in dem_walls.c and dem_fluid.c's lanes
 * still use their own intrinsics and vector typedefs.) */
#ifndef DEM_V4_H
#define DEM_V4_H

#include <math.h>

#ifdef __AVX__
#include <immintrin.h>
#endif

/* Without AVX GCC warns that a 32-byte vector returned by value has another
 * ABI than with it; every function taking or returning one is static inline
 * (none crosses a translation unit), so the ABI never matters. */
#pragma GCC diagnostic ignored "-Wpsabi"

typedef double dem_v4 __attribute__((vector_size(32)));
typedef long long dem_m4 __attribute__((vector_size(32))); /* lane masks: all ones or zero */
#define DEM_B4(x) ((dem_v4){(x), (x), (x), (x)})

/* m ? a : b, lane-wise (exact) */
static inline __attribute__((always_inline)) dem_v4 v4_sel(dem_m4 m, dem_v4 a, dem_v4 b)
{
    return (dem_v4)(((dem_m4)a & m) | ((dem_m4)b & ~m));
}
/* lane-wise square root (the correctly rounded IEEE sqrt of each lane) */
static inline __attribute__((always_inline)) dem_v4 v4_sqrt(dem_v4 a)
{
#ifdef __AVX__
    return (dem_v4)_mm256_sqrt_pd((__m256d)a);
#else
    return (dem_v4){sqrt(a[0]), sqrt(a[1]), sqrt(a[2]), sqrt(a[3])};
#endif
}
/* a > b ? a : b lane-wise (vmaxpd: equal or NaN gives b) */
static inline __attribute__((always_inline)) dem_v4 v4_max(dem_v4 a, dem_v4 b)
{
#ifdef __AVX__
    return (dem_v4)_mm256_max_pd((__m256d)a, (__m256d)b);
#else
    return v4_sel(a > b, a, b);
#endif
}

/* a < b ? a : b lane-wise (vminpd: equal or NaN gives b) */
static inline __attribute__((always_inline)) dem_v4 v4_min(dem_v4 a, dem_v4 b)
{
#ifdef __AVX__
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
#ifdef __AVX__
    return (dem_m4)_mm256_cmp_pd((__m256d)a, (__m256d)b, _CMP_NGE_UQ);
#else
    return ~(a >= b);
#endif
}
static inline __attribute__((always_inline)) dem_m4 v4_ngt(dem_v4 a, dem_v4 b)
{
#ifdef __AVX__
    return (dem_m4)_mm256_cmp_pd((__m256d)a, (__m256d)b, _CMP_NGT_UQ);
#else
    return ~(a > b);
#endif
}
/* the sign bits of the lanes of m as bits 0-3 (lanes all-ones or zero) */
static inline __attribute__((always_inline)) int m4_bits(dem_m4 m)
{
#ifdef __AVX__
    return _mm256_movemask_pd((__m256d)m);
#else
    return (int)((m[0] < 0) | (m[1] < 0) << 1 | (m[2] < 0) << 2 | (m[3] < 0) << 3);
#endif
}
static inline __attribute__((always_inline)) int m4_any(dem_m4 m) { return m4_bits(m) != 0; }
#define DEM_M4B(x) ((dem_m4){(x), (x), (x), (x)})
#define DEM_ABS4(v) ((dem_v4)((dem_m4)(v) & DEM_M4B(0x7fffffffffffffffLL)))

#endif
