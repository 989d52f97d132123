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
/* exp((0, h/2)): the rotation by the vector h (rad, body frame), exact. */
static inline ij_quat q4_exp_half(ij_vec3 h)
{
    double a = v3_norm(h);
    if (a < 1e-300) return q4(1, 0, 0, 0);
    double s = sin(0.5 * a) / a;
    return q4(cos(0.5 * a), h.x * s, h.y * s, h.z * s);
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
    double w = q.w, x = q.x, y = q.y, z = q.z;
    *ex = v3(1 - 2 * (y * y + z * z), 2 * (x * y + w * z), 2 * (x * z - w * y));
    *ey = v3(2 * (x * y - w * z), 1 - 2 * (x * x + z * z), 2 * (y * z + w * x));
    *ez = v3(2 * (x * z + w * y), 2 * (y * z - w * x), 1 - 2 * (x * x + y * y));
}

#endif
