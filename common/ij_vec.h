/* Small 3-vectors and unit quaternions, all inline (the DEM's inner loops).
 *
 * Quaternion convention: q = (w, x, y, z), |q| = 1, rotates body-frame vectors
 * into the world frame: v_world = q v_body q*. A body-frame angular velocity
 * w_b integrates as dq/dt = (1/2) q (0, w_b) (Evans 1977; Walton & Braun 1993). */
#ifndef IJ_VEC_H
#define IJ_VEC_H

#include <math.h>

typedef struct { double x, y, z; } ij_vec3;
typedef struct { double w, x, y, z; } ij_quat;

static inline ij_vec3 v3(double x, double y, double z) { ij_vec3 r = {x, y, z}; return r; }
static inline ij_vec3 v3_add(ij_vec3 a, ij_vec3 b) { return v3(a.x + b.x, a.y + b.y, a.z + b.z); }
static inline ij_vec3 v3_sub(ij_vec3 a, ij_vec3 b) { return v3(a.x - b.x, a.y - b.y, a.z - b.z); }
static inline ij_vec3 v3_scale(ij_vec3 a, double s) { return v3(a.x * s, a.y * s, a.z * s); }
static inline ij_vec3 v3_neg(ij_vec3 a) { return v3(-a.x, -a.y, -a.z); }
/* a + s b */
static inline ij_vec3 v3_axpy(ij_vec3 a, double s, ij_vec3 b) { return v3(a.x + s * b.x, a.y + s * b.y, a.z + s * b.z); }
static inline double v3_dot(ij_vec3 a, ij_vec3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
static inline ij_vec3 v3_cross(ij_vec3 a, ij_vec3 b)
{
    return v3(a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x);
}
static inline double v3_norm2(ij_vec3 a) { return v3_dot(a, a); }
static inline double v3_norm(ij_vec3 a) { return sqrt(v3_dot(a, a)); }
/* a / |a|, or `fallback` when |a| <= eps. */
static inline ij_vec3 v3_unit_or(ij_vec3 a, double eps, ij_vec3 fallback)
{
    double n = v3_norm(a);
    return n > eps ? v3_scale(a, 1.0 / n) : fallback;
}
/* Component of a perpendicular to unit n. */
static inline ij_vec3 v3_perp(ij_vec3 a, ij_vec3 n) { return v3_axpy(a, -v3_dot(a, n), n); }

/* sin and cos of x, inline: Taylor series to x^21 / x^22 for |x| <= pi/2
 * (first omitted terms 1.2e-18 and 8e-20 at pi/2, far below an ulp of
 * the result), libm outside. The DEM's buoyancy quadrature and rotation call
 * this ~12 times per floe-step with arguments in [0, pi/2]; the libm call
 * cost ~110 instructions, this ~50. tests/dem/test_numerics.c checks it
 * against libm (|error| < 4e-16). */
static inline void ij_sincos(double x, double *s, double *c)
{
    if (!(fabs(x) <= 1.5707963267948966)) {
        *s = sin(x);
        *c = cos(x);
        return;
    }
    double x2 = x * x;
    /* sin x = x + x x2 Q(x2), cos x = 1 + x2 R(x2); Horner with the
     * coefficients (-1)^k / (2k+1)! and (-1)^k / (2k)! */
    double q = 1.0 / 51090942171709440000.0;                  /* 1/21! */
    q = -1.0 / 121645100408832000.0 + x2 * q;                 /* 1/19! */
    q = 1.0 / 355687428096000.0 + x2 * q;                     /* 1/17! */
    q = -1.0 / 1307674368000.0 + x2 * q;                      /* 1/15! */
    q = 1.0 / 6227020800.0 + x2 * q;                          /* 1/13! */
    q = -1.0 / 39916800.0 + x2 * q;                           /* 1/11! */
    q = 1.0 / 362880.0 + x2 * q;                              /* 1/9! */
    q = -1.0 / 5040.0 + x2 * q;                               /* 1/7! */
    q = 1.0 / 120.0 + x2 * q;
    q = -1.0 / 6.0 + x2 * q;
    double r = -1.0 / 1124000727777607680000.0;               /* 1/22! */
    r = 1.0 / 2432902008176640000.0 + x2 * r;                 /* 1/20! */
    r = -1.0 / 6402373705728000.0 + x2 * r;                   /* 1/18! */
    r = 1.0 / 20922789888000.0 + x2 * r;                      /* 1/16! */
    r = -1.0 / 87178291200.0 + x2 * r;                        /* 1/14! */
    r = 1.0 / 479001600.0 + x2 * r;                           /* 1/12! */
    r = -1.0 / 3628800.0 + x2 * r;                            /* 1/10! */
    r = 1.0 / 40320.0 + x2 * r;                               /* 1/8! */
    r = -1.0 / 720.0 + x2 * r;
    r = 1.0 / 24.0 + x2 * r;
    r = -0.5 + x2 * r;
    *s = x + x * (x2 * q);
    *c = 1.0 + x2 * r;
}

static inline ij_quat q4(double w, double x, double y, double z) { ij_quat q = {w, x, y, z}; return q; }
static inline ij_quat q4_mul(ij_quat a, ij_quat b)
{
    return q4(a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z,
              a.w * b.x + a.x * b.w + a.y * b.z - a.z * b.y,
              a.w * b.y - a.x * b.z + a.y * b.w + a.z * b.x,
              a.w * b.z + a.x * b.y - a.y * b.x + a.z * b.w);
}
static inline ij_quat q4_normalize(ij_quat q)
{
    double n = sqrt(q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z);
    return q4(q.w / n, q.x / n, q.y / n, q.z / n);
}
/* Rotation by angle `a` (rad) about unit axis u. */
static inline ij_quat q4_axis_angle(ij_vec3 u, double a)
{
    double s = sin(0.5 * a);
    return q4(cos(0.5 * a), u.x * s, u.y * s, u.z * s);
}
/* exp((0, h/2)): the rotation by the vector h (rad, body frame), exact.
 * For |h| < 0.1 rad (a floe turns ~0.004 rad a step) cos(a/2) and
 * sin(a/2)/a are even series in a, so neither the norm's square root nor a
 * division is needed: with x2 = (a/2)^2 <= 2.5e-3 the first omitted terms,
 * x2^5/10! <= 2.7e-20 and x2^5/11! <= 2.4e-21 relative, are far below an ulp
 * (tests/dem/test_numerics.c checks both branches against libm). */
static inline ij_quat q4_exp_half(ij_vec3 h)
{
    double a2 = v3_norm2(h);
    if (a2 < 0.01) {
        double x2 = 0.25 * a2;
        /* sin(x)/x = 1 - x2/3! + x2^2/5! - x2^3/7! + x2^4/9!; s = sin(x)/(2x) */
        double sn = 1.0 / 362880.0;
        sn = -1.0 / 5040.0 + x2 * sn;
        sn = 1.0 / 120.0 + x2 * sn;
        sn = -1.0 / 6.0 + x2 * sn;
        double s = 0.5 + 0.5 * (x2 * sn);
        double cs = 1.0 / 40320.0;
        cs = -1.0 / 720.0 + x2 * cs;
        cs = 1.0 / 24.0 + x2 * cs;
        cs = -0.5 + x2 * cs;
        return q4(1.0 + x2 * cs, h.x * s, h.y * s, h.z * s);
    }
    double a = sqrt(a2);
    double sh, ch;
    ij_sincos(0.5 * a, &sh, &ch);
    double s = sh / a;
    return q4(ch, h.x * s, h.y * s, h.z * s);
}
/* q / |q| for a q within round-off of unit length (the product of two unit
 * quaternions): 1/sqrt(n2) = 1 - (n2 - 1)/2 + 3 (n2 - 1)^2/8 - ..., and for
 * |n2 - 1| < 1e-8 the terms from the square on are < 4e-17, below an ulp:
 * one multiplication per component, no square root or division. Farther
 * from unit length, the exact q4_normalize. */
static inline ij_quat q4_renormalize(ij_quat q)
{
    double n2 = q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z;
    double e = n2 - 1.0;
    if (!(fabs(e) < 1e-8)) return q4_normalize(q);
    double f = 1.0 - 0.5 * e;
    return q4(q.w * f, q.x * f, q.y * f, q.z * f);
}
/* Body -> world. */
static inline ij_vec3 q4_rotate(ij_quat q, ij_vec3 v)
{
    /* v' = v + 2 w (u x v) + 2 u x (u x v), u = (x, y, z) */
    ij_vec3 u = v3(q.x, q.y, q.z);
    ij_vec3 t = v3_scale(v3_cross(u, v), 2.0);
    return v3_add(v3_axpy(v, q.w, t), v3_cross(u, t));
}
/* World -> body. */
static inline ij_vec3 q4_rotate_inv(ij_quat q, ij_vec3 v)
{
    return q4_rotate(q4(q.w, -q.x, -q.y, -q.z), v);
}
/* Columns of the rotation matrix: body axes in the world frame. */
static inline void q4_axes(ij_quat q, ij_vec3 *ex, ij_vec3 *ey, ij_vec3 *ez)
{
    /* 1 - 2 (y^2 + z^2), 2 (x y + w z), ... with the doubled components
     * x2 = 2 x etc.: the same bits (doubling is exact and commutes with the
     * rounding of products and sums, barring overflow/underflow), 24
     * operations instead of 30 */
    const double w = q.w, x = q.x, y = q.y, z = q.z;
    const double x2 = x + x, y2 = y + y, z2 = z + z;
    const double xx = x * x2, yy = y * y2, zz = z * z2, xy = x * y2, xz = x * z2, yz = y * z2;
    const double wx = w * x2, wy = w * y2, wz = w * z2;
    *ex = v3(1 - (yy + zz), xy + wz, xz - wy);
    *ey = v3(xy - wz, 1 - (xx + zz), yz + wx);
    *ez = v3(xz + wy, yz - wx, 1 - (xx + yy));
}

#endif
