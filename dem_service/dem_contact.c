/* Contact geometry and force laws (docs/model.md (part 3) "Contacts").
 *
 * Every contact is a small manifold: a few sample points on the core disk of
 * floe a, each with a signed gap (core-to-surface distance minus the swept
 * radii) and a normal pointing from the other body towards a. A single
 * closest point jumps when two flat faces touch (stacked floes, a floe lying
 * on the bed); several samples whose forces are weighted by their share of
 * the overlap give a continuous force with the right limits: one touching
 * sample -> k_n delta, n equal samples -> k_n delta in total. */
#include "dem_force.h"
#include "dem_v4.h"

#include <math.h>
#include <stddef.h>
#include <limits.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

void dem_combine(const dem *d, int ns, const ij_vec3 *pt, const ij_vec3 *nrm, const double *gap,
                 ij_vec3 ca, ij_vec3 va, ij_vec3 wa, double ma, ij_vec3 cb, ij_vec3 vb, ij_vec3 wb,
                 double mb, double mu, ij_vec3 *hist, dem_contact_out *o)
{
    combine_impl(d, ns, pt, nrm, gap, ca, va, wa, ma, cb, vb, wb, mb, mu, hist, o, 0, DEM_REC_POINT | DEM_REC_TB);
}

/* One sample of a stacked (lens) contact: the point P of one disk against
 * its closest point Q of the other disk Y (centre cy, unit normal ny, radius
 * Ry). When P projects inside Y's disk, Q is that projection, the distance
 * is |h|, h = (P - cy).ny (one dot product, no square root), and the normal
 * is +-ny: the sample goes to the axis group X of ny. sgn = +1 when P is on
 * a (the normal points from Q to P), -1 when P is on b. |h| >= R2a + R2b:
 * apart (the distance is at least |h|). Returns 0, adding nothing, when P
 * projects outside Y's disk and might touch (the caller decides). */
static inline __attribute__((always_inline)) int lens_add(dem_acc *A, dem_axis *X, ij_vec3 P, ij_vec3 ca, ij_vec3 cy, ij_vec3 ny, double Ry,
                           double sgn, double ssum, double hds, ij_vec3 dab, ij_vec3 nb)
{
    ij_vec3 e = v3_sub(P, cy);
    double h = v3_dot(e, ny), ah = fabs(h);
    if (ah >= ssum) return 1; /* apart */
    ij_vec3 q = v3_axpy(e, -h, ny);
    if (v3_norm2(q) > Ry * Ry) return 0;
    if (ah > 1e-12) {
        double sig = h * sgn > 0 ? 1.0 : -1.0;
        /* midpoint of the overlap: (P + Q)/2 + (R2b - R2a)/2 n, Q = P - h ny */
        axis_add(A, X, ssum - ah, v3_axpy(v3_sub(P, ca), hds * sig - 0.5 * h, ny), sig);
    } else { /* P on Y's face: no normal from the pair (cores intersect) */
        ij_vec3 n = v3_unit_or(v3_neg(dab), 1e-12, nb);
        acc_add(A, ssum, v3_axpy(v3_sub(P, ca), hds, n), n);
    }
    return 1;
}

/* Samples with general normals of the stacked fast path (rare: rim points
 * projecting outside the other disk), kept aside and added to the sums at
 * the end, so that the fast path carries no general sums */
typedef struct {
    int n;
    double del[6];
    ij_vec3 r[6], nrm[6];
} gen_buf;

/* Sample of a refined pair (pa on a, pb on b), general normal: into A, or
 * (A == NULL) into G */
static inline __attribute__((always_inline)) void pair_add_to(dem_acc *A, gen_buf *G, ij_vec3 pa, ij_vec3 pb,
                                                              ij_vec3 ca, double ssum, double hds, ij_vec3 dab,
                                                              ij_vec3 nb)
{
    ij_vec3 r = v3_sub(pa, pb);
    double dist = v3_norm(r);
    if (!(dist < ssum)) return;
    ij_vec3 n = dist > 1e-12 ? v3_scale(r, 1.0 / dist) : v3_unit_or(v3_neg(dab), 1e-12, nb);
    ij_vec3 x = v3_axpy(v3_sub(v3_scale(v3_add(pa, pb), 0.5), ca), hds, n);
    if (A) {
        acc_add(A, ssum - dist, x, n);
    } else {
        G->del[G->n] = ssum - dist;
        G->r[G->n] = x;
        G->nrm[G->n] = n;
        G->n++;
    }
}

static inline __attribute__((always_inline)) void pair_add(dem_acc *A, ij_vec3 pa, ij_vec3 pb, ij_vec3 ca, double ssum, double hds,
                            ij_vec3 dab, ij_vec3 nb)
{
    pair_add_to(A, NULL, pa, pb, ca, ssum, hds, dab, nb);
}

/* P on a (sgn > 0) or b, projecting outside the other disk Y: against Y's
 * nearest rim point, into G */
static inline __attribute__((always_inline)) void rim_buf(gen_buf *G, ij_vec3 P, ij_vec3 cy, ij_vec3 ny, double Ry,
                                                          double sgn, ij_vec3 ca, double ssum, double hds, ij_vec3 dab,
                                                          ij_vec3 nb)
{
    ij_vec3 Q = disk_closest(cy, ny, Ry, P);
    if (sgn > 0)
        pair_add_to(NULL, G, P, Q, ca, ssum, hds, dab, nb);
    else
        pair_add_to(NULL, G, Q, P, ca, ssum, hds, dab, nb);
}

/* P on a (sgn > 0) or b, projecting outside the other disk Y: against Y's
 * nearest rim point */
static inline __attribute__((always_inline)) void rim_add(dem_acc *A, ij_vec3 P, ij_vec3 cy, ij_vec3 ny, double Ry, double sgn, ij_vec3 ca,
                           double ssum, double hds, ij_vec3 dab, ij_vec3 nb)
{
    ij_vec3 Q = disk_closest(cy, ny, Ry, P);
    if (sgn > 0)
        pair_add(A, P, Q, ca, ssum, hds, dab, nb);
    else
        pair_add(A, Q, P, ca, ssum, hds, dab, nb);
}

/* Alternating projections from (pa, pb), at most DEM_PROJ_ITERS, stopped
 * when pa moved less than 1 um; returns 1 when stopped that way. */
static inline __attribute__((always_inline)) int refine_pair(ij_vec3 ca, ij_vec3 na, double Ra, ij_vec3 cb, ij_vec3 nb, double Rb, int iters,
                              ij_vec3 *pa, ij_vec3 *pb)
{
    for (int it = 0; it < iters; it++) {
        ij_vec3 qa = disk_closest(ca, na, Ra, *pb);
        double mv = v3_norm2(v3_sub(qa, *pa));
        *pa = qa;
        if (mv < 1e-12) return 1;
        *pb = disk_closest(cb, nb, Rb, *pa);
    }
    return 0;
}

static int pair_general(const dem *d, int i, int j, ij_vec3 *hist, dem_contact_out *o);
static inline __attribute__((always_inline)) int edge_tail(const dem *d, int i, int j, ij_vec3 pa, ij_vec3 pb,
                                                            ij_vec3 *hist, dem_contact_out *o);
/* pair_general into a pair record: the scalar writers fill a
 * dem_contact_out on the stack, copied into the record when the pair
 * touches (an apart pair's record is not written; its flag says so) */
static __attribute__((noinline)) int pair_general_rec(const dem *d, int i, int j, ij_vec3 *hist, dem_pair_rec *r)
{
    dem_contact_out o;
    const int t = pair_general(d, i, j, hist, &o);
    if (t) dem_pair_rec_put(r, &o);
    return t;
}

/* Start of the closest-pair refinement of pair_general: one Newton step on
 * F(s, t) = |pa(s) - pb(t)|^2 / 2 over the two rim angles,
 * pa(s) = ca + Ra (cos s ua + sin s va), va = na x ua, and
 * pb(t) = cb + Rb (cos t ub + sin t vb), vb = nb x ub, from the rim points
 * towards the other centre, s = t = 0 (ua given, ub = unit perp(-dab, nb)):
 * (s, t) = -H^-1 grad F. *pa = pa(s) when H is positive definite and
 * |s| < 0.25, else unchanged. Only a start: the refinement after it (the
 * same test, the same cap) decides the pair, also when the closest pair is
 * not rim against rim (docs/model.md part 3, "Closest points of two disks"). */
static inline __attribute__((always_inline)) void rim_newton(ij_vec3 ca, ij_vec3 na, double Ra, ij_vec3 cb, ij_vec3 nb,
                                                             double Rb, ij_vec3 dab, ij_vec3 ua, ij_vec3 *pa)
{
    const ij_vec3 w = v3_perp(v3_neg(dab), nb);
    const double wm2 = v3_norm2(w);
    if (!(wm2 > 1e-18 * Rb * Rb)) return;
    const ij_vec3 ub = v3_scale(w, 1.0 / sqrt(wm2));
    const ij_vec3 va = v3_cross(na, ua), vb = v3_cross(nb, ub);
    const ij_vec3 r = v3_sub(v3_axpy(ca, Ra, ua), v3_axpy(cb, Rb, ub));
    const double g1 = Ra * v3_dot(r, va), g2 = -Rb * v3_dot(r, vb);
    const double h11 = Ra * (Ra - v3_dot(r, ua)), h22 = Rb * (Rb + v3_dot(r, ub));
    const double h12 = -Ra * Rb * v3_dot(va, vb);
    const double det = h11 * h22 - h12 * h12;
    if (!(h11 > 0) || !(det > 1e-12 * h11 * h22)) return;
    const double s = (h12 * g2 - h22 * g1) / det;
    if (!(fabs(s) < 0.25)) return;
    /* cos, sin to |s|^6 / 720 (< 3.4e-7 at 0.25: a start only) */
    const double s2 = s * s, cs = 1 - s2 * (0.5 - s2 * (1.0 / 24)), ss = s * (1 - s2 * (1.0 / 6 - s2 * (1.0 / 120)));
    *pa = v3_axpy(v3_axpy(ca, Ra * cs, ua), Ra * ss, va);
}

/* (the lane code writes the pair records by their offsets in doubles:
 * dem_pair_rec's layout, asserted in dem_internal.h) */

/* A queued stacked pair (from the entry): floes, its records, dab = cb - ca,
 * D2 = |dab|^2, hn = dab.na, cab = na.nb */
typedef struct {
    int i, j, p; /* p: its index in the pair arrays */
    ij_vec3 *hist;
    dem_pair_rec *o;
    double dx, dy, dz, D2, hn, cab;
} dem_qpair;

/* A sample of the stacked fast path whose point P = c0 + c p1 + s p2 (on
 * a when ona, else on b; c0 its centre) projects outside the other disk
 * (rare): against its nearest rim point of the other disk, or (refine: the
 * rim points nearest the other plane) the closest pair by projections from
 * there, into G. Not inlined, so that the lane code keeps its registers. */
static __attribute__((noinline)) void stacked_rare(const dem *d, int i, int j, gen_buf *G, int ona, int refine,
                                                   ij_vec3 p1, ij_vec3 p2, double c, double s)
{
    const dem_geo *gi = &d->geo[i], *gj = &d->geo[j];
    const ij_vec3 ca = gi->x, cb = gj->x, na = gi->n, nb = gj->n, dab = v3_sub(cb, ca);
    const double Ra = gi->r1, Rb = gj->r1, ssum = gi->r2 + gj->r2, hds = 0.5 * (gj->r2 - gi->r2);
    const ij_vec3 P = v3_axpy(v3_axpy(ona ? ca : cb, c, p1), s, p2);
    if (!refine) {
        if (ona)
            rim_buf(G, P, cb, nb, Rb, 1.0, ca, ssum, hds, dab, nb);
        else
            rim_buf(G, P, ca, na, Ra, -1.0, ca, ssum, hds, dab, nb);
        return;
    }
    ij_vec3 pa = P, pb = P;
    if (ona)
        pb = disk_closest(cb, nb, Rb, pa);
    else
        pa = disk_closest(ca, na, Ra, pb);
    refine_pair(ca, na, Ra, cb, nb, Rb, DEM_PROJ_ITERS, &pa, &pb);
    pair_add_to(NULL, G, pa, pb, ca, ssum, hds, dab, nb);
}

/* ---- the stacked fast path, four pairs in the four lanes ------------------- */

/* Lane vectors across pairs (structure of arrays): lane l of every dem_v4
 * below belongs to the l-th pair of a block of four. Every operation is
 * lane-wise (no lane permutations), so a pair's result does not depend on
 * its lane or on the other pairs of the block; branches of the scalar
 * formulas are lane selects (both sides computed, the scalar's side kept
 * bit for bit). Every build runs these lanes (the lane type and its
 * operations: dem_v4.h). */

/* 3-D vectors of four pairs: each component a lane vector; the operations
 * those of ij_vec.h in the same order (dot: (x x' + y y') + z z') */
typedef struct {
    dem_v4 x, y, z;
} w3;
static inline __attribute__((always_inline)) w3 w3_add(w3 a, w3 b) { return (w3){a.x + b.x, a.y + b.y, a.z + b.z}; }
static inline __attribute__((always_inline)) w3 w3_sub(w3 a, w3 b) { return (w3){a.x - b.x, a.y - b.y, a.z - b.z}; }
static inline __attribute__((always_inline)) w3 w3_neg(w3 a) { return (w3){-a.x, -a.y, -a.z}; }
static inline __attribute__((always_inline)) w3 w3_scale(w3 a, dem_v4 s) { return (w3){a.x * s, a.y * s, a.z * s}; }
/* a - s b: the same IEEE result as v3_axpy(a, -s, b) */
static inline __attribute__((always_inline)) w3 w3_subs(w3 a, dem_v4 s, w3 b)
{
    return (w3){a.x - s * b.x, a.y - s * b.y, a.z - s * b.z};
}
static inline __attribute__((always_inline)) dem_v4 w3_dot(w3 a, w3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
static inline __attribute__((always_inline)) w3 w3_cross(w3 a, w3 b)
{
    return (w3){a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
static inline __attribute__((always_inline)) w3 w3_sel(dem_m4 m, w3 a, w3 b)
{
    return (w3){v4_sel(m, a.x, b.x), v4_sel(m, a.y, b.y), v4_sel(m, a.z, b.z)};
}
static inline __attribute__((always_inline)) ij_vec3 w3_lane(w3 a, int l) { return v3(a.x[l], a.y[l], a.z[l]); }


/* One disk of a stacked pair in its own 2-D frame (docs/model.md (part 3)
 * "Stacked floes"): points P = c0 + c p1 + s p2 (p1, p2 orthogonal, length
 * R, in the disk's plane; rim points have c^2 + s^2 = 1) lie at the height
 * h = h0 + h1 c + h2 s above the other disk's plane (along its normal), and
 * project inside the other disk (radius Ro) iff Q - T c - h^2 <= Ro^2 (the
 * squared in-plane distance of the projection from the other centre, for
 * rim points); the approach speed of a sample is -sig (k0 + g1 c + g2 s). */
typedef struct {
    dem_v4 h0, h1, h2, Q, T, Ro2;
    dem_v4 k0, g1, g2;
} side4;

/* What one face sample gives (normal sig e, e the other disk's axis):
 * overlap del (0 in lanes not touching), ue = sig fe', ud = sig fd',
 * weight wt' and sw = sig wt', the offset ce of the overlap midpoint along
 * e; and the pair's totals it adds to: sums of delta, kn delta^3, F' = fe'
 * + fd', wt'; the largest delta */
typedef struct {
    dem_v4 del, ue, ud, wt, sw, ce, h;
} samp4;

typedef struct {
    dem_v4 S, e3, N, wtot, dmax;
} tot4;

/* One sample (c, s) on side L of each lane in m: a face sample when its
 * point projects inside the other disk (res = Q - T c - h^2 <= lim) and is
 * not apart by its height |h| >= ssum; *off gets the lanes of m that project
 * outside and might touch (or lie on the other face: |h| <= 1e-12), which
 * the caller sends to their nearest rim points. Each lane the operations of
 * the scalar sample (side_sample): overlap del = ssum - |h|, normal sig e
 * (sig the sign of sgn h), offset ce = hds sig - h/2 of the overlap
 * midpoint along e, fe = kn del^2, fd = cn del vapp (no tension: fe + fd >=
 * 0), F' = fe + fd, wt' = F' (1e-30 del when F' = 0); into the totals T
 * (first: T set, not added to). A lane not sampled has del = +0 and adds +0
 * to each total, which leaves it unchanged (the totals are >= +0). rim0:
 * the point (1, 0), whose terms in s are +-0. */
static inline __attribute__((always_inline)) samp4 side4_add(const dem *d, const side4 *L, tot4 *T, dem_m4 *off, dem_m4 m,
                                                             dem_v4 c, dem_v4 s, dem_v4 lim, dem_v4 ssum,
                                                             dem_v4 hds, dem_v4 kn, dem_v4 cn, const double sgn,
                                                             const int rim0, const int first, const int pre,
                                                             dem_v4 hpre, dem_v4 rpre)
{
    /* pre: h and res - Ro2 (for lim - Ro2) given (the corners' last Newton evaluation) */
    const dem_m4 sgnbit = DEM_M4B((long long)0x8000000000000000ULL);
    const dem_v4 h = pre ? hpre : rim0 ? L->h0 + L->h1 : L->h0 + L->h1 * c + L->h2 * s, ah = DEM_ABS4(h);
    const dem_v4 res = pre ? rpre : rim0 ? L->Q - L->T - h * h : L->Q - L->T * c - h * h;
    /* m and not apart: !(|h| >= ssum); inside: !(res > lim) and |h| > 1e-12 */
    const dem_m4 near = m & v4_nge(ah, ssum);
    const dem_m4 inside = v4_ngt(res, lim) & (ah > DEM_B4(1e-12));
    const dem_m4 on = near & inside;
    *off = near & ~inside;
    samp4 r;
    /* sig: the sign of sgn h, +-1; a product by sig (or -sig) is exact, its
     * operand with the sign bit sb (nsb) flipped: done so */
    const dem_m4 sb = (dem_m4)(h * DEM_B4(sgn)) & sgnbit, nsb = sb ^ sgnbit;
#define STK_SIG(sbit, v) ((dem_v4)((dem_m4)(v) ^ (sbit)))
    const dem_v4 del = (dem_v4)((dem_m4)(ssum - ah) & on); /* +0 in lanes not touching */
    r.del = del;
    r.ce = STK_SIG(sb, hds) - DEM_B4(0.5) * h;
    r.h = h;
    const dem_v4 vapp = rim0 ? STK_SIG(nsb, L->k0 + L->g1) : STK_SIG(nsb, L->k0 + L->g1 * c + L->g2 * s);
    dem_v4 fe, fd;
    law_w4(d, kn, cn, del, vapp, &fe, &fd); /* (clipped: no tension) */
    /* F' = fe + fd: +0 when clipped (fe - fe), else fe + fd (never -0: fe >= +0) */
    const dem_v4 Ft = v4_max(fe + fd, DEM_B4(0.0)); /* F' > 0 ? F' : +0 */
    r.wt = v4_sel(Ft > DEM_B4(0.0), Ft, DEM_B4(1e-30) * del);
    r.ue = STK_SIG(sb, fe);
    r.ud = STK_SIG(sb, fd);
    r.sw = STK_SIG(sb, r.wt);
#undef STK_SIG
    if (first) {
        T->S = del;
        T->e3 = fe * del;
        T->N = Ft;
        T->wtot = r.wt;
        T->dmax = del;
    } else {
        T->S += del;
        T->e3 += fe * del;
        T->N += Ft;
        T->wtot += r.wt;
        T->dmax = v4_max(del, T->dmax); /* del > dmax ? del : dmax */
    }
    return r;
}

/* The face sums of the samples on a (normal sig nb): sums of ue, ud, sw;
 * their c moments (and of wt'), their s moments; sum of wt' h (ax) */
typedef struct {
    dem_v4 s0e, s0d, s0n, sce, scd, scw, sse, ssd, ssw, ax;
} face4;

/* The 3-D totals of the pair: sums of fe' n, fd' n, wt' n, (x - ca) x fe' n,
 * (x - ca) x fd' n, wt' (x - ca) */
typedef struct {
    w3 Fel, Fd, nw, Tel, Td, xw;
} sum4;

/* A face sample u at r = x - ca with normal sig e (lever arm r x e given
 * as rxe) into the 3-D totals, in the lanes of m only (the others exactly
 * unchanged) */
static inline __attribute__((always_inline)) void sum4_add(sum4 *Z, dem_m4 m, const samp4 *u, w3 r, w3 rxe, w3 e)
{
    Z->Fel = w3_sel(m, w3_add(Z->Fel, w3_scale(e, u->ue)), Z->Fel);
    Z->Fd = w3_sel(m, w3_add(Z->Fd, w3_scale(e, u->ud)), Z->Fd);
    Z->nw = w3_sel(m, w3_add(Z->nw, w3_scale(e, u->sw)), Z->nw);
    Z->Tel = w3_sel(m, w3_add(Z->Tel, w3_scale(rxe, u->ue)), Z->Tel);
    Z->Td = w3_sel(m, w3_add(Z->Td, w3_scale(rxe, u->ud)), Z->Td);
    Z->xw = w3_sel(m, w3_add(Z->xw, w3_add(w3_scale(r, u->wt), w3_scale(e, u->wt * u->ce))), Z->xw);
}

/* the lanes of off (of a block whose frames are p1, p2) to stacked_rare;
 * G[0].n < 0: G not yet cleared (the block's first rare sample clears it) */
static __attribute__((noinline)) void stacked_rare4(const dem *d, const dem_qpair *const q[4], gen_buf G[4],
                                                    dem_m4 off, int ona, int refine, w3 p1, w3 p2, dem_v4 c,
                                                    dem_v4 s)
{
    if (G[0].n < 0)
        for (int l = 0; l < 4; l++) G[l].n = 0;
    const int bits = m4_bits(off);
    for (int l = 0; l < 4; l++)
        if (bits >> l & 1) stacked_rare(d, q[l]->i, q[l]->j, &G[l], ona, refine, w3_lane(p1, l), w3_lane(p2, l), c[l], s[l]);
}

/* The sums of the general samples in G (rare) for the fast path: into the
 * totals of lane l (Z: fe, fd, nw, te, td, xw; T: S, e3, N, wtot, dmax).
 * Not inlined. */
static __attribute__((noinline)) void stacked_gen_sums(const dem *d, int i, int j, const gen_buf *G, int l, sum4 *Z,
                                                       tot4 *T)
{
    const dem_geo *gi = &d->geo[i], *gj = &d->geo[j];
    dem_acc A;
    acc_init(&A, d, gi->x, d->v[i], d->ww[i], gi->mass, gj->x, d->v[j], d->ww[j], gj->mass, 0);
    for (int k = 0; k < G->n; k++) acc_add(&A, G->del[k], G->r[k], G->nrm[k]);
#define DEM_LANE_ADD(W, v)                                                                                        \
    do {                                                                                                         \
        (W).x[l] += (v).x;                                                                                       \
        (W).y[l] += (v).y;                                                                                       \
        (W).z[l] += (v).z;                                                                                       \
    } while (0)
    DEM_LANE_ADD(Z->Fel, A.fe);
    DEM_LANE_ADD(Z->Fd, A.fd);
    DEM_LANE_ADD(Z->nw, A.nw);
    DEM_LANE_ADD(Z->Tel, A.te);
    DEM_LANE_ADD(Z->Td, A.td);
    DEM_LANE_ADD(Z->xw, A.xw);
#undef DEM_LANE_ADD
    T->S[l] += A.S;
    T->e3[l] += A.e3;
    T->N[l] += A.N;
    T->wtot[l] += A.wtot;
    if (A.dmax > T->dmax[l]) T->dmax[l] = A.dmax;
}

/* The rim point of side L (of a when ona, else b) nearest the other plane,
 * direction -+(h1, h2), in the lanes of tilt (the others sample (1, 0)
 * with nothing added): a face sample into the totals Z (lanes of tilt);
 * projecting outside the other disk: refined, into G */
static inline __attribute__((always_inline)) void tilt_add(const dem *d, const dem_qpair *const q[4], gen_buf G[4],
                                                           const side4 *L, tot4 *T, sum4 *Z, dem_m4 tilt,
                                                           dem_v4 ssum, dem_v4 hds, dem_v4 kn, dem_v4 cn,
                                                           const int ona, w3 p1, w3 p2, w3 e, w3 dab)
{
    const dem_v4 one = DEM_B4(1.0), zero = DEM_B4(0.0);
    const dem_v4 ih = v4_sel(L->h0 > zero, -one, one) / v4_sqrt(L->h1 * L->h1 + L->h2 * L->h2);
    const dem_v4 c = v4_sel(tilt, L->h1 * ih, one), s = v4_sel(tilt, L->h2 * ih, zero);
    dem_m4 off;
    const samp4 u =
        side4_add(d, L, T, &off, tilt, c, s, L->Ro2 + zero, ssum, hds, kn, cn, ona ? 1.0 : -1.0, 0, 0, 0, zero, zero);
    w3 r = w3_add(w3_scale(p1, c), w3_scale(p2, s));
    if (!ona) r = w3_add(dab, r);
    sum4_add(Z, tilt, &u, r, w3_cross(r, e), e);
    if (m4_any(off)) stacked_rare4(d, q, G, off, ona, 1, p1, p2, c, s);
}

/* Lane vectors of three consecutive doubles at p[0..3] (the x, y, z of an
 * ij_vec3 of each lane) */
static inline __attribute__((always_inline)) w3 gather3(const double *p0, const double *p1, const double *p2,
                                                        const double *p3)
{
    w3 r;
    v4_cols2(p0, p1, p2, p3, &r.x, &r.y);
    r.z = (dem_v4){p0[2], p1[2], p2[2], p3[2]};
    return r;
}

/* Lane vectors of four consecutive doubles at p[0..3]: a 4x4 transpose */
static inline __attribute__((always_inline)) void gather4(const double *p0, const double *p1, const double *p2,
                                                          const double *p3, dem_v4 v[4])
{
    v4_tr4(v4_load(p0), v4_load(p1), v4_load(p2), v4_load(p3), v);
}

/* Where the lanes' records go: lane l's own record and spring when bit l
 * of bits is set, else a scratch record (junk, on the caller's stack):
 * the stores need no test per lane */
typedef struct {
    double *o[4];
    double *h[4];
} rec4;
static inline __attribute__((always_inline)) rec4 rec4_dst(const dem_qpair *const q[4], unsigned bits,
                                                           dem_pair_rec *junk)
{
    rec4 R;
    if (bits == 15) { /* the common block */
        for (int l = 0; l < 4; l++) {
            R.o[l] = (double *)q[l]->o;
            R.h[l] = &q[l]->hist->x;
        }
        return R;
    }
    for (int l = 0; l < 4; l++) {
        const int w = bits >> l & 1;
        R.o[l] = (double *)(w ? q[l]->o : junk);
        R.h[l] = w ? &q[l]->hist->x : &junk->tb_el.x;
    }
    return R;
}
/* doubles 4 g ... 4 g + 3 of the records: the rows r0 ... r3 (lane
 * vectors) transposed (16-byte stores, never across a cache line: the
 * records are 256 bytes from a 128-byte aligned array; junk on the stack
 * need not be aligned) */
static inline __attribute__((always_inline)) void rec4_grp(const rec4 *R, int g, dem_v4 r0, dem_v4 r1, dem_v4 r2,
                                                           dem_v4 r3)
{
    double *const o[4] = {R->o[0] + 4 * g, R->o[1] + 4 * g, R->o[2] + 4 * g, R->o[3] + 4 * g};
    v4_store_cols(o, r0, r1, r2, r3);
}
/* the spring h (three doubles each) */
static inline __attribute__((always_inline)) void rec4_tail(const rec4 *R, w3 h)
{
    v4_store_cols3(R->h, h.x, h.y, h.z);
}

/* dem_tangential (dem_force.h) in the lanes, each branch a lane select:
 * lane l's stored spring q[l]->hist rotated into the plane of n keeping its
 * length, advanced by the sliding velocity of vrel, capped by Coulomb (cap)
 * with the damping ct; the new spring, the tangential force and its stored
 * energy. Shared by stacked_fast4 and the edge lanes (edge_tail4). */
static inline __attribute__((always_inline)) void tangential4(const dem_qpair *const q[4], dem_v4 kt, double dt, w3 n,
                                                              w3 vrel, dem_v4 cap, dem_v4 ct, w3 *hout, w3 *Ftout,
                                                              dem_v4 *e_t)
{
    const dem_v4 zero = DEM_B4(0.0);
#define GQ(f) ((dem_v4){q[0]->f, q[1]->f, q[2]->f, q[3]->f})
    const w3 vt = w3_subs(vrel, w3_dot(vrel, n), n);
    const w3 h0 = gather3(&q[0]->hist->x, &q[1]->hist->x, &q[2]->hist->x, &q[3]->hist->x);
    const dem_v4 hm2 = w3_dot(h0, h0);
    const w3 hp = w3_subs(h0, w3_dot(h0, n), n);
    const dem_v4 hpm2 = w3_dot(hp, hp);
    /* rotate the stored spring into the current tangent plane, keeping its length */
    w3 h = w3_sel(hpm2 > DEM_B4(1e-300), w3_scale(hp, v4_sqrt(hm2 / hpm2)), (w3){zero, zero, zero});
    h = w3_subs(h, kt * DEM_B4(dt), vt);
    const dem_v4 h2 = w3_dot(h, h);
    const dem_v4 cap2 = cap * cap;
    const dem_m4 slide = h2 > cap2; /* sliding: Coulomb */
    w3 Ft = w3_subs(h, ct, vt);
    const dem_v4 F2 = w3_dot(Ft, Ft);
    /* the Coulomb rescalings (a square root and a division each) only when
     * a lane needs them: the lanes' results are those of the selects */
    const dem_m4 over = (F2 > cap2) & (F2 > zero);
    if (__builtin_expect(m4_any(over), 0)) Ft = w3_sel(over, w3_scale(Ft, cap / v4_sqrt(F2)), Ft);
    if (__builtin_expect(m4_any(slide), 0)) {
        const w3 hs = w3_scale(h, cap / v4_sqrt(h2));
        h = w3_sel(slide, hs, h);
        Ft = w3_sel(slide, hs, Ft);
    }
    *e_t = v4_sel(kt > zero, DEM_B4(0.5) * w3_dot(h, h) / kt, zero);
    *hout = h;
    *Ftout = Ft;
#undef GQ
}

/* What stacked_fast4 reads of its four pairs, one a lane: the queue's dab,
 * D2, hn = dab.na, cab = na.nb; the floes' normals, radii R1 (Ra, Rb),
 * R2 (sa, sb) and masses */
typedef struct {
    w3 dab, na, nb;
    dem_v4 D2, hn, cab, Ra, Rb, sa, sb, ma, mb;
} stk_in4;
static inline __attribute__((always_inline)) void stk_fields4(const dem *d, const dem_qpair *const q[4], stk_in4 *P)
{
    const int i0 = q[0]->i, i1 = q[1]->i, i2 = q[2]->i, i3 = q[3]->i;
    const int j0 = q[0]->j, j1 = q[1]->j, j2 = q[2]->j, j3 = q[3]->j;
    const dem_geo *a0 = &d->geo[i0], *a1 = &d->geo[i1], *a2 = &d->geo[i2], *a3 = &d->geo[i3];
    const dem_geo *b0 = &d->geo[j0], *b1 = &d->geo[j1], *b2 = &d->geo[j2], *b3 = &d->geo[j3];
    /* the fields by 4x4 transposes of consecutive doubles: (dx, dy, dz, D2)
     * and (hn, cab) of the queue, (n, r1) and (r2, rout, mass) of the floes */
    _Static_assert(offsetof(dem_qpair, dy) == offsetof(dem_qpair, dx) + 8 &&
                       offsetof(dem_qpair, dz) == offsetof(dem_qpair, dx) + 16 &&
                       offsetof(dem_qpair, D2) == offsetof(dem_qpair, dx) + 24 &&
                       offsetof(dem_qpair, cab) == offsetof(dem_qpair, hn) + 8,
                   "dem_qpair: dx, dy, dz, D2 and hn, cab consecutive");
    _Static_assert(offsetof(dem_geo, r1) == offsetof(dem_geo, n) + 24 &&
                       offsetof(dem_geo, mass) == offsetof(dem_geo, r2) + 16,
                   "dem_geo: n, r1 and r2, rout, mass consecutive");
#define DEM_QF(l, f) ((const double *)(const void *)((const char *)q[l] + offsetof(dem_qpair, f)))
#define DEM_GF(g, f) ((const double *)(const void *)((const char *)(g) + offsetof(dem_geo, f)))
    dem_v4 t4[4];
    gather4(DEM_QF(0, dx), DEM_QF(1, dx), DEM_QF(2, dx), DEM_QF(3, dx), t4);
    P->dab = (w3){t4[0], t4[1], t4[2]};
    P->D2 = t4[3];
    v4_cols2(DEM_QF(0, hn), DEM_QF(1, hn), DEM_QF(2, hn), DEM_QF(3, hn), &P->hn, &P->cab);
    gather4(DEM_GF(a0, n), DEM_GF(a1, n), DEM_GF(a2, n), DEM_GF(a3, n), t4);
    P->na = (w3){t4[0], t4[1], t4[2]};
    P->Ra = t4[3];
    gather4(DEM_GF(b0, n), DEM_GF(b1, n), DEM_GF(b2, n), DEM_GF(b3, n), t4);
    P->nb = (w3){t4[0], t4[1], t4[2]};
    P->Rb = t4[3];
    /* (r2, mass) of a and b: half transposes */
    v4_cols02(DEM_GF(a0, r2), DEM_GF(a1, r2), DEM_GF(a2, r2), DEM_GF(a3, r2), &P->sa, &P->ma);
    v4_cols02(DEM_GF(b0, r2), DEM_GF(b1, r2), DEM_GF(b2, r2), DEM_GF(b3, r2), &P->sb, &P->mb);
#undef DEM_QF
#undef DEM_GF
}

/* The velocities of stacked_fast4's pairs: om = wa - wb and v0 = va - vb +
 * wb x dab (the relative velocity of a's point x is v0 + om x (x - ca)).
 * The floes' ww and v as rows (x, y, z, 0: nothing read past a vector),
 * wa - wb and va - vb taken on the rows (the same subtractions), then
 * transposed into lane vectors. */
static inline __attribute__((always_inline)) void stk_velocities4(const dem *d, const dem_qpair *const q[4], w3 dab,
                                                                  w3 *om, w3 *v0)
{
    const int i0 = q[0]->i, i1 = q[1]->i, i2 = q[2]->i, i3 = q[3]->i;
    const int j0 = q[0]->j, j1 = q[1]->j, j2 = q[2]->j, j3 = q[3]->j;
#define DEM_ROW(arr, k) v4_load3(&d->arr[k].x)
    dem_v4 c[4];
    const dem_v4 wr0 = DEM_ROW(ww, j0), wr1 = DEM_ROW(ww, j1), wr2 = DEM_ROW(ww, j2), wr3 = DEM_ROW(ww, j3);
    v4_tr4(wr0, wr1, wr2, wr3, c);
    const w3 wb = {c[0], c[1], c[2]};
    v4_tr4(DEM_ROW(ww, i0) - wr0, DEM_ROW(ww, i1) - wr1, DEM_ROW(ww, i2) - wr2, DEM_ROW(ww, i3) - wr3, c);
    *om = (w3){c[0], c[1], c[2]};
    v4_tr4(DEM_ROW(v, i0) - DEM_ROW(v, j0), DEM_ROW(v, i1) - DEM_ROW(v, j1), DEM_ROW(v, i2) - DEM_ROW(v, j2),
           DEM_ROW(v, i3) - DEM_ROW(v, j3), c);
    *v0 = w3_add((w3){c[0], c[1], c[2]}, w3_cross(wb, dab));
#undef DEM_ROW
}

/* The two corners of a stacked pair's face region (stacked_fast4): where
 * a's rim crosses the cylinder over b's rim, res(c) = Q - T c - h(c, s)^2 -
 * Rb^2 = 0 with s = +-sqrt(1 - c^2) (res: squared in-plane distance of the
 * projection from cb, minus Rb^2), by Newton's method in c from the
 * crossing at the centre height h0 (one start for both corners: the same
 * c, s of either sign). Converged (|res| < 1e-9 m^2) the projection is off
 * b's rim by at most 5e-10 / Rb m and the point is taken as on it: the
 * distance |h| is then exact to (5e-10 / Rb)^2 / (2 |h|) (~1e-18 m); not
 * converged in 8 steps (no crossing: c stays clamped at +-1): that rim
 * point, tested exactly. Each lane and corner the steps of the scalar
 * iteration, a converged one frozen; the loop runs until all have
 * converged. Corner 0 has s = -sqrt(1 - c^2) (below the line of centres),
 * corner 1 s = +sqrt(1 - c^2). */
typedef struct {
    dem_v4 C[2], Sn[2]; /* c, s */
    dem_v4 Hc[2], Rc[2]; /* h and the residual there (the corner samples') */
    dem_v4 TOL[2];      /* 1e-9 in the lanes that converged, else 0 */
    dem_m4 act[2];      /* the lanes still iterating */
    dem_v4 QR;          /* Q - Rb^2 */
} stk_corners;
/* corner k's h and residual at its c, s; the converged lanes leave act */
static inline __attribute__((always_inline)) void stk_corner_eval(const side4 *LA, stk_corners *K, int k)
{
    K->Hc[k] = LA->h0 + LA->h1 * K->C[k] + LA->h2 * K->Sn[k];
    K->Rc[k] = K->QR - LA->T * K->C[k] - K->Hc[k] * K->Hc[k];
    K->act[k] &= ~(DEM_ABS4(K->Rc[k]) < DEM_B4(1e-9)); /* converged */
}
/* the start (from a's frame only; issued early: its latency chain, a
 * division and square roots, overlaps the work that does not depend on it) */
static inline __attribute__((always_inline)) void stk_corners_start(const side4 *LA, dem_m4 live, stk_corners *K)
{
    const dem_v4 one = DEM_B4(1.0);
    K->QR = LA->Q - LA->Ro2;
    K->act[0] = K->act[1] = live;
    const dem_v4 iT = one / LA->T;
    const dem_v4 c00 = v4_clamp1((K->QR - LA->h0 * LA->h0) * iT); /* on a's rim */
    const dem_v4 s00 = v4_sqrt(one - c00 * c00);
    K->C[0] = K->C[1] = c00;
    K->Sn[0] = -s00;
    K->Sn[1] = s00;
    stk_corner_eval(LA, K, 0);
    stk_corner_eval(LA, K, 1);
}
/* the Newton steps, then TOL */
static inline __attribute__((always_inline)) void stk_corners_iterate(const side4 *LA, dem_m4 live, stk_corners *K)
{
    const dem_v4 one = DEM_B4(1.0);
    for (int it = 1; it <= 8 && m4_any(K->act[0] | K->act[1]); it++) {
        for (int k = 0; k < 2; k++) {
            /* dh/dc = h1 - h2 c / s (s != 0) */
            const dem_v4 dh =
                v4_sel(DEM_ABS4(K->Sn[k]) > DEM_B4(1e-9), LA->h1 - LA->h2 * K->C[k] / K->Sn[k], LA->h1);
            K->C[k] = v4_sel(K->act[k], K->C[k] + K->Rc[k] / (LA->T + DEM_B4(2.0) * K->Hc[k] * dh), K->C[k]);
            /* (a converged lane: c already clamped, c and s unchanged by this) */
            K->C[k] = v4_clamp1(K->C[k]); /* on a's rim */
            const dem_v4 sk = v4_sqrt(one - K->C[k] * K->C[k]);
            K->Sn[k] = k ? sk : -sk;
        }
        stk_corner_eval(LA, K, 0);
        stk_corner_eval(LA, K, 1);
    }
    /* the lanes that converged: on b's rim to 1e-9 m^2 */
    for (int k = 0; k < 2; k++) K->TOL[k] = (dem_v4)(live & ~K->act[k] & (dem_m4)DEM_B4(1e-9));
}

/* The end of stacked_fast4: from the totals T and sums Z of its samples the
 * forces, torques and energies of each lane, the tangential spring
 * (dem_tangential, each branch a lane select), the records of the touching
 * lanes (the others into a scratch record) and res; a lane of okb apart
 * gets its spring reset. */
static inline __attribute__((always_inline)) void stk_record4(const dem *d, const dem_qpair *const q[4], int nl,
                                                              int okb, dem_m4 live, const tot4 *T, const sum4 *Z,
                                                              w3 dab, w3 nb, dem_v4 hnb, w3 v0, w3 om, dem_v4 kn,
                                                              dem_v4 cn, int res[4])
{
    const dem_v4 one = DEM_B4(1.0), zero = DEM_B4(0.0);
    const dem_v4 S = T->S, e3 = T->e3, N = T->N, wtot = T->wtot, dmax = T->dmax;
    w3 Fel = Z->Fel, Fd = Z->Fd, Tel = Z->Tel, Td = Z->Td;
    const w3 nw = Z->nw, xw = Z->xw;
    const dem_m4 touch = live & (S > zero);
    const dem_v4 iS = one / S;
    Fel = w3_scale(Fel, iS);
    Fd = w3_scale(Fd, iS);
    Tel = w3_scale(Tel, iS);
    Td = w3_scale(Td, iS);
    /* the record per lane (the touching lanes; the others into junk): the
     * lane vectors of its components in groups of four, transposed, each
     * group as soon as it is known (dem_pair_rec: [tb | f | e_el e_t
     * overlap | t | spare], groups 0 and 5 before the spring). Torques on
     * b: -(t + (ca - cb) x f) = dab x f - t for each family */
    const int touchb = m4_bits(touch), wbits = okb & touchb & ((1 << nl) - 1);
    dem_pair_rec junk;
    const rec4 R = rec4_dst(q, (unsigned)wbits, &junk);
    rec4_grp(&R, 5, dmax, Tel.x, Tel.y, Tel.z);
    const w3 Bel = w3_sub(w3_cross(dab, Fel), Tel);
    const w3 Bd = w3_sub(w3_cross(dab, Fd), Td);
    rec4_grp(&R, 0, Bel.x, Bel.y, Bel.z, Bd.x);
    /* tangential spring at the force-weighted point, normal nw / |nw| (the
     * normal of b's face when the weighted normals cancel) */
    const dem_v4 nwm = v4_sqrt(w3_dot(nw, nw));
    const w3 n = w3_sel(nwm > DEM_B4(1e-300), w3_scale(nw, one / nwm), w3_scale(nb, v4_sel(hnb > zero, DEM_B4(-1.0), one)));
    const w3 ra = w3_scale(xw, one / wtot);
    const w3 vrel = w3_add(v0, w3_cross(om, ra));
    /* dem_tangential (dem_force.h), each branch a lane select */
    const dem_v4 kt = law_kt4(d, kn, dmax), ct = law_ct4(d, cn, dmax);
    const dem_v4 cap = DEM_B4(d->P.mu_ice) * N * iS;
    w3 h, Ft;
    dem_v4 e_t;
    tangential4(q, kt, d->dt, n, vrel, cap, ct, &h, &Ft, &e_t);
    const w3 Tt = w3_cross(ra, Ft);
    const w3 Bt = w3_sub(w3_cross(dab, Ft), Tt);
    rec4_grp(&R, 1, Bd.y, Bd.z, Bt.x, Bt.y);
    rec4_grp(&R, 2, Bt.z, Fel.x, Fel.y, Fel.z);
    rec4_grp(&R, 3, Fd.x, Fd.y, Fd.z, Ft.x);
    rec4_grp(&R, 4, Ft.y, Ft.z, DEM_B4(law_efac(d)) * e3 * iS, e_t);
    rec4_grp(&R, 6, Td.x, Td.y, Td.z, Tt.x);
    rec4_grp(&R, 7, Tt.y, Tt.z, zero, zero);
    rec4_tail(&R, h);
    if (wbits == 15) {
        res[0] = res[1] = res[2] = res[3] = 1;
    } else {
        for (int l = 0; l < nl; l++) {
            if (!(okb >> l & 1)) continue;
            res[l] = touchb >> l & 1;
            if (!res[l]) *q[l]->hist = v3(0, 0, 0); /* apart (the record is not written) */
        }
    }
}

/* The stacked fast path (the common pair in a jam: near-parallel floes whose
 * projections overlap, |na.nb| > 0.9) for the four pairs q[0..3], one a
 * lane; q[nl..3] repeat a real pair (their results are discarded). Each disk
 * in its own 2-D frame: p1 towards the other centre, p2 = n x p1
 * (docs/model.md (part 3) "Stacked floes"). The samples: each rim point
 * towards the other centre, each rim point nearest the other plane (tilted
 * pairs), the two corners of the face region on a's rim; a's face summed
 * in 2-D and folded once, b's rim point (and the tilt points) straight into
 * the 3-D sums, the record written group by group (docs/model.md (part 3)
 * "Force laws"). The baseline build's stacked_fast is one lane of this, in
 * scalars. Pairs with one projection
 * inside the other, with centres on one axis or projections apart go to
 * pair_general (the same tests as there). res[l]: touching. */
static __attribute__((noinline)) void stacked_fast4(const dem *d, const dem_qpair *const q[4], int nl, int res[4])
{
    stk_in4 P;
    stk_fields4(d, q, &P);
    const w3 dab = P.dab, na = P.na, nb = P.nb;
    const dem_v4 D2 = P.D2, hn = P.hn, cab = P.cab, Ra = P.Ra, Rb = P.Rb;
    const dem_v4 one = DEM_B4(1.0), zero = DEM_B4(0.0);
    /* centre offsets in each plane: dab = hn na + uA = hnb nb + uB */
    const dem_v4 hnb = w3_dot(dab, nb);
    const w3 uA = w3_subs(dab, hn, na), uB = w3_subs(dab, hnb, nb);
    const dem_v4 um2 = w3_dot(uA, uA), umb2 = w3_dot(uB, uB);
    const dem_v4 dmin = DEM_ABS4(Ra - Rb) + DEM_B4(1e-6) * Ra;
    /* the projections overlap (in a's plane), neither inside the other, the
     * centres not on one axis: else pair_general (the same tests) */
    const dem_m4 ok = (um2 < (Ra + Rb) * (Ra + Rb)) & (um2 > dmin * dmin) & (umb2 > DEM_B4(1e-12) * Rb * Rb);
    const dem_m4 live = ok & m4_first(nl);
    const int okb = m4_bits(ok);
    if ((okb & ((1 << nl) - 1)) != (1 << nl) - 1)
        for (int l = 0; l < nl; l++)
            if (!(okb >> l & 1)) res[l] = pair_general_rec(d, q[l]->i, q[l]->j, q[l]->hist, q[l]->o);
    if (!m4_any(live)) return;
    const dem_v4 ssum = P.sa + P.sb, hds = DEM_B4(0.5) * (P.sb - P.sa);
    const dem_v4 um = v4_sqrt(um2), umb = v4_sqrt(umb2);
    const w3 p1a = w3_scale(uA, Ra / um), p2a = w3_cross(na, p1a);
    const w3 p1b = w3_scale(uB, -Rb / umb); /* (p2b = nb x p1b: only for b's tilt sample) */
    side4 LA, LB; /* samples on a (normal +-nb), on b (normal +-na) */
    LA.h0 = -hnb;
    LA.h1 = w3_dot(p1a, nb);
    LA.h2 = w3_dot(p2a, nb);
    LA.Q = D2 + Ra * Ra;
    LA.T = DEM_B4(2.0) * Ra * um;
    LA.Ro2 = Rb * Rb;
    LB.h0 = hn;
    LB.h1 = w3_dot(p1b, na);
    LB.Q = D2 + Rb * Rb;
    LB.T = DEM_B4(2.0) * Rb * umb;
    LB.Ro2 = Ra * Ra;
    /* the normal law's constants (the masses die here) */
    dem_v4 kn, cn;
    law_pair4(d, P.ma * P.mb / (P.ma + P.mb), &kn, &cn);
    /* the two corners of the face region (stk_corners; first: they need
     * only a's frame; their samples are taken after the rim samples, the
     * sums in the same order) */
    stk_corners K;
    stk_corners_start(&LA, live, &K);
    /* (the start of the iteration is issued above, its latency chain, a
     * division and square roots, overlapped with the velocities and the rim
     * samples below, which do not depend on it; the loop follows them) */
    /* the force law: relative velocity v0 + om x (x - ca) of a's point x,
     * v0 = va - vb + wb x dab, om = wa - wb; damping c_n */
    /* the floes' ww and v as rows (x, y, z, +0: masked loads, nothing read
     * past a vector), wa - wb and va - vb taken on the rows (the same
     * subtractions), then transposed into lane vectors */
    w3 om, v0;
    stk_velocities4(d, q, dab, &om, &v0);
    {
        const w3 gb = w3_cross(nb, om);
        LA.k0 = w3_dot(v0, nb);
        LA.g1 = w3_dot(p1a, gb);
        LA.g2 = w3_dot(p2a, gb);
    }
    /* b's rim sample at rB = dab + p1b (lever arm about ca; xB = rB x na):
     * its approach speed -sig (v0 + om x rB).na = -sig (v0.na + om.xB) */
    const w3 rB = w3_add(dab, p1b), xB = w3_cross(rB, na);
    LB.k0 = w3_dot(v0, na) + w3_dot(om, xB);
    LB.g1 = zero; /* (k0 + g1: the rim sample's; b's tilt sample sets its own) */
    gen_buf G[4];
    G[0].n = -1; /* (no general samples: stacked_rare4 clears G before the first) */
    dem_m4 off;
    tot4 T;  /* the totals of all samples */
    face4 F; /* the face sums of the samples on a */
    /* each rim point towards the other centre, (c, s) = (1, 0) */
    {
        const samp4 u = side4_add(d, &LA, &T, &off, live, one, zero, LA.Ro2, ssum, hds, kn, cn, 1.0, 1, 1, 0, zero, zero);
        F.s0e = F.sce = u.ue;
        F.s0d = F.scd = u.ud;
        F.s0n = u.sw;
        F.scw = u.wt;
        F.ax = u.wt * u.h;
    }
    if (m4_any(off)) stacked_rare4(d, q, G, off, 1, 0, p1a, p2a, one, zero);
    const samp4 sB = side4_add(d, &LB, &T, &off, live, one, zero, LB.Ro2, ssum, hds, kn, cn, -1.0, 1, 0, 0, zero, zero);
    if (m4_any(off)) stacked_rare4(d, q, G, off, 0, 0, p1b, w3_cross(nb, p1b), one, zero);
    stk_corners_iterate(&LA, live, &K);
    const dem_v4 *const C = K.C, *const Sn = K.Sn;
    for (int k = 0; k < 2; k++) {
        const samp4 u =
            side4_add(d, &LA, &T, &off, live, C[k], Sn[k], K.TOL[k], ssum, hds, kn, cn, 1.0, 0, 0, 1, K.Hc[k], K.Rc[k]);
        F.s0e += u.ue;
        F.s0d += u.ud;
        F.s0n += u.sw;
        F.sce += u.ue * C[k];
        F.scd += u.ud * C[k];
        F.scw += u.wt * C[k];
        if (k == 0) {
            F.sse = u.ue * Sn[k];
            F.ssd = u.ud * Sn[k];
            F.ssw = u.wt * Sn[k];
        } else {
            F.sse += u.ue * Sn[k];
            F.ssd += u.ud * Sn[k];
            F.ssw += u.wt * Sn[k];
        }
        F.ax += u.wt * u.h;
        if (m4_any(off)) stacked_rare4(d, q, G, off, 1, 0, p1a, p2a, C[k], Sn[k]);
    }
    /* The sums into 3-D totals: a's face (forces along nb: s0 nb, lever
     * arms R = sc p1a + ss p2a, torques R x nb, weighted point R + ax nb)
     * and b's rim sample (at rB = dab + p1b, normal sig na) */
    sum4 Z;
    {
        const w3 RAe = w3_add(w3_scale(p1a, F.sce), w3_scale(p2a, F.sse));
        const w3 RAd = w3_add(w3_scale(p1a, F.scd), w3_scale(p2a, F.ssd));
        const w3 RAw = w3_add(w3_scale(p1a, F.scw), w3_scale(p2a, F.ssw));
        Z.Fel = w3_add(w3_scale(nb, F.s0e), w3_scale(na, sB.ue));
        Z.Fd = w3_add(w3_scale(nb, F.s0d), w3_scale(na, sB.ud));
        Z.nw = w3_add(w3_scale(nb, F.s0n), w3_scale(na, sB.sw));
        Z.Tel = w3_add(w3_cross(RAe, nb), w3_scale(xB, sB.ue));
        Z.Td = w3_add(w3_cross(RAd, nb), w3_scale(xB, sB.ud));
        /* sum wt' ce over a's samples = hds sum sw - sum wt' h / 2 */
        const dem_v4 axA = hds * F.s0n - DEM_B4(0.5) * F.ax;
        Z.xw = w3_add(w3_add(RAw, w3_scale(nb, axA)), w3_add(w3_scale(rB, sB.wt), w3_scale(na, sB.wt * sB.ce)));
    }
    /* tilted by more than ~2.9 deg: each rim point nearest the other plane,
     * direction -+(h1, h2); projecting inside the other disk it is the
     * closest pair (a fixed point of the projections), else refined. Into
     * the totals of the tilted lanes only. */
    const dem_m4 tilt = live & (one - cab * cab > DEM_B4(0.0025));
    if (m4_any(tilt)) {
        tilt_add(d, q, G, &LA, &T, &Z, tilt, ssum, hds, kn, cn, 1, p1a, p2a, nb, dab);
        /* b's frame in full: p2b = nb x p1b, h2 and the approach speed
         * k0 + g1 c + g2 s (g = na x om) */
        const w3 p2b = w3_cross(nb, p1b), ga = w3_cross(na, om);
        LB.h2 = w3_dot(p2b, na);
        LB.k0 = w3_dot(v0, na) + w3_dot(dab, ga);
        LB.g1 = w3_dot(p1b, ga);
        LB.g2 = w3_dot(p2b, ga);
        tilt_add(d, q, G, &LB, &T, &Z, tilt, ssum, hds, kn, cn, 0, p1b, p2b, na, dab);
    }
    if (G[0].n >= 0 && (G[0].n | G[1].n | G[2].n | G[3].n)) { /* samples with general normals (rare) */
        sum4 z = Z; /* (copies: Z and T stay in registers) */
        tot4 t = T;
        for (int l = 0; l < 4; l++)
            if (G[l].n) stacked_gen_sums(d, q[l]->i, q[l]->j, &G[l], l, &z, &t);
        Z = z;
        T = t;
    }
    stk_record4(d, q, nl, okb, live, &T, &Z, dab, nb, hnb, v0, om, kn, cn, res);
}



/* The closest pair of two disks rim against rim by Newton's method on the
 * two rim angles: rim_newton's step (docs/model.md part 3, "Closest points
 * of two disks"), iterated, each time from the rim frames turned to the new
 * angles (ua' = cos s ua + sin s va, va' = cos s va - sin s ua, the same on
 * b with t; cos, sin to s^8: 4e-10 at 0.25), from the rim points towards
 * the other centre; at most 4 steps, stopped after a step of less than
 * 0.1 mm on both rims (Newton converges quadratically: the next step would
 * be ~(0.1 mm)^2 / R, far below the test); the two rims side by side in
 * two-lane vectors (SSE2, both builds). Then refine_pair's test: the round trip pb = P_b(pa),
 * pa' = P_a(pb) must move pa less than 1 um (a near fixed point of the
 * alternating projections is a closest pair of the convex disks, however it
 * was found); returns 1 with (pa', pb) then, 0 when a step fails (H not
 * positive definite, a step of 0.25 rad or more) or the test does (the
 * closest pair is not rim against rim, or not reached). */
static int edge_newton(ij_vec3 ca, ij_vec3 na, double Ra, ij_vec3 cb, ij_vec3 nb, double Rb, ij_vec3 dab,
                       ij_vec3 *pap, ij_vec3 *pbp)
{
    const ij_vec3 u = v3_perp(dab, na), w = v3_perp(v3_neg(dab), nb);
    const double um = v3_norm(u), wm = v3_norm(w);
    if (!(um > 1e-9 * Ra) || !(wm > 1e-9 * Rb)) return 0;
    const ij_vec3 ua0 = v3_scale(u, 1.0 / um), ub0 = v3_scale(w, 1.0 / wm);
    const ij_vec3 va0 = v3_cross(na, ua0), vb0 = v3_cross(nb, ub0);
    /* the two rims side by side in two-lane vectors (lane 0 a's, lane 1
     * b's): frames U, V, radii, centres */
    typedef dem_v2 v2;
    v2 Ux = {ua0.x, ub0.x}, Uy = {ua0.y, ub0.y}, Uz = {ua0.z, ub0.z};
    v2 Vx = {va0.x, vb0.x}, Vy = {va0.y, vb0.y}, Vz = {va0.z, vb0.z};
    const v2 Rv = {Ra, Rb}, sg = {1.0, -1.0};
    const v2 Cx = {ca.x, cb.x}, Cy = {ca.y, cb.y}, Cz = {ca.z, cb.z};
    for (int it = 0; it < 4; it++) {
        const v2 Px = Cx + Rv * Ux, Py = Cy + Rv * Uy, Pz = Cz + Rv * Uz; /* pa, pb */
        const double rx = Px[0] - Px[1], ry = Py[0] - Py[1], rz = Pz[0] - Pz[1];
        const v2 Rx = {rx, rx}, Ry = {ry, ry}, Rz = {rz, rz};
        const v2 rV = Rx * Vx + Ry * Vy + Rz * Vz, rU = Rx * Ux + Ry * Uy + Rz * Uz; /* r.va, r.vb; r.ua, r.ub */
        const v2 g = sg * Rv * rV;                                                 /* g1, g2 */
        const v2 h = Rv * (Rv - sg * rU);                                          /* h11, h22 */
        const double h12 = -Ra * Rb * (Vx[0] * Vx[1] + Vy[0] * Vy[1] + Vz[0] * Vz[1]);
        const double det = h[0] * h[1] - h12 * h12;
        if (!(h[0] > 0) || !(det > 1e-12 * h[0] * h[1])) return 0;
        const double s = (h12 * g[1] - h[1] * g[0]) / det, t = (h12 * g[0] - h[0] * g[1]) / det;
        if (!(fabs(s) < 0.25) || !(fabs(t) < 0.25)) return 0;
        const v2 st = {s, t}, st2 = st * st;
        const v2 c = 1 - st2 * (0.5 - st2 * (1.0 / 24 - st2 * (1.0 / 720)));
        const v2 sn = st * (1 - st2 * (1.0 / 6 - st2 * (1.0 / 120 - st2 * (1.0 / 5040))));
        const v2 Ux1 = Ux * c + Vx * sn, Uy1 = Uy * c + Vy * sn, Uz1 = Uz * c + Vz * sn;
        Vx = Vx * c - Ux * sn;
        Vy = Vy * c - Uy * sn;
        Vz = Vz * c - Uz * sn;
        Ux = Ux1;
        Uy = Uy1;
        Uz = Uz1;
        if (fabs(s) * Ra < 1e-4 && fabs(t) * Rb < 1e-4) break; /* the next one ~(1e-4)^2 / R */
    }
    const ij_vec3 ua = v3(Ux[0], Uy[0], Uz[0]);
    const ij_vec3 pa = v3_axpy(ca, Ra, ua), pb = disk_closest(cb, nb, Rb, pa), qa = disk_closest(ca, na, Ra, pb);
    if (!(v3_norm2(v3_sub(qa, pa)) < 1e-12)) return 0;
    *pap = qa;
    *pbp = pb;
    return 1;
}

/* Every pair that is not a stacked fast-path pair: the rare stacked cases
 * (one projection inside the other, centres on one axis) and the closest
 * pair of the general path. Not inlined (see stacked_fast). */
static __attribute__((noinline)) int pair_general(const dem *d, int i, int j, ij_vec3 *hist, dem_contact_out *o)
{
    const dem_geo *gi = &d->geo[i], *gj = &d->geo[j];
    ij_vec3 ca = gi->x, cb = gj->x, na = gi->n, nb = gj->n;
    double Ra = gi->r1, Rb = gj->r1, sa = gi->r2, sb = gj->r2;
    ij_vec3 dab = v3_sub(cb, ca);
    const double ssum = sa + sb, hds = 0.5 * (sb - sa);
    ij_vec3 pt[DEM_MAXS], nr[DEM_MAXS];
    double gp[DEM_MAXS];
    int ns = 0;
    const double hn = v3_dot(dab, na), cab = v3_dot(na, nb);
    /* stacked (|na.nb| > 0.9) with overlapping projections: the cases that
     * stacked_fast leaves (one projection inside the other, centres on one
     * axis; the same tests), the samples in 3-D */
    if (fabs(cab) > 0.9) {
        /* centre offset in a's plane: dab = hn na + uA */
        const ij_vec3 uA = v3_axpy(dab, -hn, na);
        const double um2 = v3_norm2(uA);
        if (um2 < (Ra + Rb) * (Ra + Rb)) { /* the projections overlap (in a's plane) */
            /* rare cases (one projection inside the other, centres on one
             * axis): the samples in 3-D, the lens from the projection along
             * the mean normal m */
            const double sg = cab > 0 ? 1.0 : -1.0;
            const ij_vec3 m = v3_unit_or(v3_axpy(na, sg, nb), 1e-12, na); /* mean normal */
            const ij_vec3 d2 = v3_perp(dab, m);                             /* dab across it */
            const double dd2 = v3_norm2(d2);
            dem_acc A;
            dem_axis X[2]; /* samples on a (normal +-nb), on b (normal +-na) */
            acc_init(&A, d, ca, d->v[i], d->ww[i], gi->mass, cb, d->v[j], d->ww[j], gj->mass, 0);
            axis_init(&X[0], &A, nb);
            axis_init(&X[1], &A, na);
            /* rim point of a towards b's centre */
            ij_vec3 u = v3_perp(dab, na);
            double um = v3_norm(u);
            ij_vec3 P = um > 1e-9 * Ra ? v3_axpy(ca, Ra / um, u) : ca;
            if (!lens_add(&A, &X[0], P, ca, cb, nb, Rb, 1.0, ssum, hds, dab, nb))
                rim_add(&A, P, cb, nb, Rb, 1.0, ca, ssum, hds, dab, nb);
            /* rim point of b towards a's centre */
            u = v3_perp(dab, nb);
            um = v3_norm(u);
            if (um > 1e-9 * Rb) {
                P = v3_axpy(cb, -Rb / um, u);
                if (!lens_add(&A, &X[1], P, ca, ca, na, Ra, -1.0, ssum, hds, dab, nb))
                    rim_add(&A, P, ca, na, Ra, -1.0, ca, ssum, hds, dab, nb);
            }
            /* tilted by more than ~2.9 deg (|na x nb| > 0.05): each rim point
             * nearest the other plane. Projecting inside the other disk it is
             * the closest pair already (a fixed point of the projections);
             * otherwise it is refined by the alternating projections. */
            if (1.0 - cab * cab > 0.0025) {
                ij_vec3 w = v3_perp(nb, na);
                double wm = v3_norm(w);
                double ha = v3_dot(dab, nb); /* = -(ca - cb).nb */
                ij_vec3 pa = v3_axpy(ca, (ha < 0 ? -Ra : Ra) / wm, w), pb;
                if (!lens_add(&A, &X[0], pa, ca, cb, nb, Rb, 1.0, ssum, hds, dab, nb)) {
                    pb = disk_closest(cb, nb, Rb, pa);
                    refine_pair(ca, na, Ra, cb, nb, Rb, DEM_PROJ_ITERS, &pa, &pb);
                    pair_add(&A, pa, pb, ca, ssum, hds, dab, nb);
                }
                ij_vec3 w2 = v3_perp(na, nb);
                double hb = v3_dot(dab, na);
                pb = v3_axpy(cb, (hb > 0 ? -Rb : Rb) / wm, w2);
                if (!lens_add(&A, &X[1], pb, ca, ca, na, Ra, -1.0, ssum, hds, dab, nb)) {
                    pa = disk_closest(ca, na, Ra, pb);
                    refine_pair(ca, na, Ra, cb, nb, Rb, DEM_PROJ_ITERS, &pa, &pb);
                    pair_add(&A, pa, pb, ca, ssum, hds, dab, nb);
                }
            }
            /* the lens vertices (projected circles intersect), on a's rim */
            double dd = sqrt(dd2);
            if (dd > fabs(Ra - Rb) + 1e-6 * Ra) {
                ij_vec3 uu = v3_scale(d2, 1.0 / dd), vv = v3_cross(m, uu);
                double aa = (dd2 + Ra * Ra - Rb * Rb) / (2 * dd);
                double q = Ra * Ra - aa * aa;
                double hh = sqrt(q > 0 ? q : 0.0);
                /* lens vertex ca + aa uu +- hh vv, moved along m into a's plane */
                double imna = 1.0 / v3_dot(m, na), una = v3_dot(uu, na), vna = v3_dot(vv, na);
                for (int sgn = -1; sgn <= 1; sgn += 2) {
                    double t = -(aa * una + sgn * hh * vna) * imna;
                    ij_vec3 Xv = v3_axpy(v3_axpy(v3_axpy(ca, aa, uu), sgn * hh, vv), t, m);
                    P = disk_closest(ca, na, Ra, Xv);
                    if (!lens_add(&A, &X[0], P, ca, cb, nb, Rb, 1.0, ssum, hds, dab, nb))
                        rim_add(&A, P, cb, nb, Rb, 1.0, ca, ssum, hds, dab, nb);
                }
            } else {
                /* one projected disk inside the other: two rim points of the
                 * smaller one across the line of centres */
                ij_vec3 vv = v3_unit_or(dd > 1e-9 ? v3_cross(m, d2) : v3_perp(d->ex[i], m), 1e-12, d->ey[i]);
                for (int sgn = -1; sgn <= 1; sgn += 2) {
                    if (Ra <= Rb) {
                        P = disk_closest(ca, na, Ra, v3_axpy(ca, sgn * Ra, vv));
                        if (!lens_add(&A, &X[0], P, ca, cb, nb, Rb, 1.0, ssum, hds, dab, nb))
                            rim_add(&A, P, cb, nb, Rb, 1.0, ca, ssum, hds, dab, nb);
                    } else {
                        P = disk_closest(cb, nb, Rb, v3_axpy(cb, sgn * Rb, vv));
                        if (!lens_add(&A, &X[1], P, ca, ca, na, Ra, -1.0, ssum, hds, dab, nb))
                            rim_add(&A, P, ca, na, Ra, -1.0, ca, ssum, hds, dab, nb);
                    }
                }
            }
            acc_finish_axes(d, &A, &X[0], &X[1], ca, cb, d->P.mu_ice,
                            v3_scale(nb, v3_dot(dab, nb) > 0 ? -1.0 : 1.0), hist, o);
            return o->touching;
        }
    }
    {
        /* The closest pair of the two core disks, by alternating projections
         * (convex sets: converges to the closest points) started from A's rim
         * point of one Newton step on the two rim angles from the rim points
         * towards the other centre (rim_newton; near-parallel neighbours edge
         * to edge converge there in one iteration instead of stopping at the
         * cap millimetres short).
         * At the closest pair the force k delta n is the exact gradient of the
         * contact energy (envelope theorem), so the contact is conservative;
         * a rim point only "towards the other centre" is not, once floes tilt
         * or raft (it would dominate the energy-balance error). */
        /* Stacked with the projections apart (0.9 < |na.nb| < 0.999: the
         * near-coplanar ones are pair_edge's): tilted neighbours edge to
         * edge. The cores are disjoint convex disks, their closest pair is
         * unique: when Newton's method on the rim angles reaches it (the
         * 1 um test), that pair is the contact's one sample (edge_tail: the
         * edge pairs' law), else the samples below. (With AVX the entry
         * sends these pairs to the lanes of pair_tilt4, the same
         * operations; only the lanes whose edge_newton fails come here,
         * and fail it again the same way.) */
        if (fabs(cab) > 0.9) {
            ij_vec3 qa, qb;
            if (edge_newton(ca, na, Ra, cb, nb, Rb, dab, &qa, &qb)) return edge_tail(d, i, j, qa, qb, hist, o);
        }
        ij_vec3 pa[DEM_MAXS], pb[DEM_MAXS];
        ij_vec3 u = v3_perp(dab, na);
        double um = v3_norm(u);
        pa[0] = um > 1e-9 * Ra ? v3_axpy(ca, Ra / um, u) : ca;
        if (um > 1e-9 * Ra) rim_newton(ca, na, Ra, cb, nb, Rb, dab, v3_scale(u, 1.0 / um), &pa[0]);
        pb[0] = disk_closest(cb, nb, Rb, pa[0]);
        refine_pair(ca, na, Ra, cb, nb, Rb, DEM_PROJ_ITERS, &pa[0], &pb[0]);
        ns = 1;
        const ij_vec3 r0 = v3_sub(pa[0], pb[0]);
        const double dist0 = v3_norm(r0), gap0 = dist0 - ssum;
        /* Apart: the refined pair bounds the distance from above and is the
         * minimum once converged (or after DEM_PROJ_ITERS iterations) */
        if (gap0 > 0) {
            *hist = v3(0, 0, 0); /* apart: no further samples needed */
            return 0;
        }
        /* Near-coplanar (|na.nb| >= 0.999, so |na x nb| < 0.045 <= 0.05):
         * no more starts below, the contact is this one sample. Its force
         * law in closed form (combine_one: the same force as combine_impl
         * with one sample, to rounding), the sample's distance and normal
         * from the test above. (The entry sends these pairs to pair_edge;
         * here only when edge_newton failed for one.) */
        if (!(fabs(cab) < 0.999)) {
            ij_vec3 w = v3_perp(nb, na);
            if (!(v3_norm(w) > 0.05)) {
                if (!(gap0 < 0)) { /* exactly touching: apart, as combine_impl */
                    dem_contact_apart(hist, o);
                    return 0;
                }
                const ij_vec3 n = dist0 > 1e-12 ? v3_scale(r0, 1.0 / dist0) : v3_unit_or(v3_neg(dab), 1e-12, nb);
                const ij_vec3 x = v3_axpy(v3_scale(v3_add(pa[0], pb[0]), 0.5), hds, n);
                combine_one(d, -gap0, v3_sub(x, ca), n, ca, d->v[i], d->ww[i], gi->mass, cb, d->v[j], d->ww[j],
                            gj->mass, d->P.mu_ice, hist, o);
                return 1;
            }
        }
        /* Touching: more starts, each refined the same way. For non-parallel
         * disks they land on the same closest pair (duplicates do not change
         * the overlap-weighted force); for tilted floes they give the other
         * points of the manifold. */
        u = v3_perp(v3_neg(dab), nb);
        um = v3_norm(u);
        if (um > 1e-9 * Rb && fabs(cab) < 0.999) { /* else it lands on pair 0 */
            pb[ns] = v3_axpy(cb, Rb / um, u);
            pa[ns] = disk_closest(ca, na, Ra, pb[ns]);
            ns++;
        }
        ij_vec3 w = v3_perp(nb, na);
        double wm = v3_norm(w);
        if (wm > 0.05) { /* rim points nearest the other floe's plane */
            double ha = v3_dot(v3_sub(ca, cb), nb);
            pa[ns] = v3_axpy(ca, (ha > 0 ? -Ra : Ra) / wm, w);
            pb[ns] = disk_closest(cb, nb, Rb, pa[ns]);
            ns++;
            ij_vec3 w2 = v3_perp(na, nb);
            double wm2 = v3_norm(w2);
            double hb = v3_dot(v3_sub(cb, ca), na);
            pb[ns] = v3_axpy(cb, (hb > 0 ? -Rb : Rb) / wm2, w2);
            pa[ns] = disk_closest(ca, na, Ra, pb[ns]);
            ns++;
        }
        for (int s = 1; s < ns; s++) refine_pair(ca, na, Ra, cb, nb, Rb, DEM_PROJ_ITERS, &pa[s], &pb[s]);
        const ij_vec3 nfb = v3_unit_or(v3_neg(dab), 1e-12, nb);
        for (int s = 0; s < ns; s++) {
            ij_vec3 r = v3_sub(pa[s], pb[s]);
            double dist = v3_norm(r);
            ij_vec3 n = dist > 1e-12 ? v3_scale(r, 1.0 / dist) : nfb;
            gp[s] = dist - ssum;
            nr[s] = n;
            /* midpoint of the overlap between the two surfaces */
            pt[s] = v3_axpy(v3_scale(v3_add(pa[s], pb[s]), 0.5), hds, n);
        }
    }
    /* the force law inlined here (the hottest caller) */
    combine_impl(d, ns, pt, nr, gp, ca, d->v[i], d->ww[i], gi->mass, cb, d->v[j], d->ww[j],
                 gj->mass, d->P.mu_ice, hist, o, 0, DEM_REC_TB);
    return o->touching;
}

/* Near-coplanar in-layer neighbours edge to edge, straight from the entry:
 * |na.nb| >= 0.999 and the projections apart in a's plane (|uA| >= Ra + Rb,
 * uA = dab in a's plane (a pointer: by value it would be copied on the stack),
 * um2 = |uA|^2). The closest pair of the two disks (the first round trip
 * of the refinement from the rim point towards b's centre; when it moved
 * the point 1 um or more, rim_newton's start and refine_pair, as
 * pair_general's), and no more starts (|na x nb|^2 = 1 - (na.nb)^2 <= 0.002,
 * below the 0.05^2 of the tilted starts; the start from b's rim needs
 * |na.nb| < 0.999), so the contact is that one sample, its force law
 * edge_law (combine_one's, to rounding). What is saved against
 * pair_general: the entry's geometry again, the stacked test, the tilt
 * test, the Newton step for most pairs. */
/* The one-sample law of the edge pairs: combine_one's law (dem_force.h,
 * docs/model.md part 3 "One sample") written with both arms of the sample
 * x, ra = x - ca and rb = x - cb: the relative velocity
 * (va - vb) + wa x ra - wb x rb, the torques on a ra x F, on b F x rb
 * (= -(ra + (ca - cb)) x F, combine_one's form). The same law to rounding,
 * two cross products fewer; the edge lanes (edge_law4, edge_tail4) do
 * these operations lane-wise. */
static inline __attribute__((always_inline)) void edge_law(const dem *d, double del, ij_vec3 x, ij_vec3 n,
                                                           ij_vec3 ca, ij_vec3 va, ij_vec3 wa, double ma,
                                                           ij_vec3 cb, ij_vec3 vb, ij_vec3 wb, double mb,
                                                           ij_vec3 *hist, dem_contact_out *o)
{
    double kn, cn;
    law_pair(d, ma * mb / (ma + mb), 0, &kn, &cn);
    const ij_vec3 ra = v3_sub(x, ca), rb = v3_sub(x, cb);
    const ij_vec3 vrel = v3_sub(v3_add(v3_sub(va, vb), v3_cross(wa, ra)), v3_cross(wb, rb));
    const double vapp = -v3_dot(vrel, n);
    double fe, fd;
    law_1(d, kn, cn, del, vapp, &fe, &fd);
    const ij_vec3 rn = v3_cross(ra, n), rbn = v3_cross(rb, n);
    o->touching = 1;
    o->overlap = del;
    o->f_el = v3_scale(n, fe);
    o->f_damp = v3_scale(n, fd);
    o->t_el = v3_scale(rn, fe);
    o->t_damp = v3_scale(rn, fd);
    o->e_el = law_efac(d) * fe * del;
    o->tb_el = v3_scale(rbn, -fe);
    o->tb_damp = v3_scale(rbn, -fd);
    const double kt = law_kt(d, kn, del), ct = law_ct(d, cn, del);
    const ij_vec3 F = dem_tangential(d, vrel, n, d->P.mu_ice * (fe + fd), kt, ct, hist, &o->e_t);
    o->f_t = F;
    o->t_t = v3_cross(ra, F);
    o->tb_t = v3_cross(F, rb);
}

/* pair_edge after the closest pair (pa, pb): the gap, the sample, the law */
static inline __attribute__((always_inline)) int edge_tail(const dem *d, int i, int j, ij_vec3 pa, ij_vec3 pb,
                                                            ij_vec3 *hist, dem_contact_out *o)
{
    const dem_geo *gi = &d->geo[i], *gj = &d->geo[j];
    const ij_vec3 ca = gi->x, cb = gj->x, nb = gj->n, dab = v3_sub(cb, ca);
    const double ssum = gi->r2 + gj->r2, hds = 0.5 * (gj->r2 - gi->r2);
    const ij_vec3 r0 = v3_sub(pa, pb);
    const double dist0 = v3_norm(r0), gap0 = dist0 - ssum;
    if (gap0 > 0) {
        *hist = v3(0, 0, 0); /* apart */
        return 0;
    }
    if (!(gap0 < 0)) { /* exactly touching: apart, as combine_impl */
        dem_contact_apart(hist, o);
        return 0;
    }
    const ij_vec3 n = dist0 > 1e-12 ? v3_scale(r0, 1.0 / dist0) : v3_unit_or(v3_neg(dab), 1e-12, nb);
    const ij_vec3 x = v3_axpy(v3_scale(v3_add(pa, pb), 0.5), hds, n);
    edge_law(d, -gap0, x, n, ca, d->v[i], d->ww[i], gi->mass, cb, d->v[j], d->ww[j], gj->mass, hist, o);
    return 1;
}

/* disk_closest in the lanes (the same operations) */
static inline __attribute__((always_inline)) w3 disk_closest4(w3 c, w3 n, dem_v4 R, w3 p)
{
    const w3 q = w3_sub(p, c);
    w3 dd = w3_subs(q, w3_dot(q, n), n);
    const dem_v4 r2 = w3_dot(dd, dd);
    const dem_m4 big = r2 > R * R;
    dd = w3_sel(big, w3_scale(dd, R / v4_sqrt(r2)), dd); /* no branch: rim points project outside */
    return w3_add(c, dd);
}

/* The lane code's records: four rows of lanes (r0 .. r3, lane l the l-th
 * pair's) transposed into four doubles of each pair, stored at o[l] + off
 * (edge_rows4), two (edge_rows2) or three (edge_rows3: a masked store, the
 * fourth double left; the spring): the whole pair record (dem_pair_rec)
 * and the spring, each group stored as soon as it is made and no branch
 * per lane (the stacked lanes' form, rec4_grp, stores aligned groups of
 * four). */
static inline __attribute__((always_inline)) void edge_rows4(double *const o[4], int off, dem_v4 r0, dem_v4 r1,
                                                             dem_v4 r2, dem_v4 r3)
{
    double *const p[4] = {o[0] + off, o[1] + off, o[2] + off, o[3] + off};
    v4_store_cols(p, r0, r1, r2, r3);
}
static inline __attribute__((always_inline)) void edge_rows3(double *const o[4], int off, dem_v4 r0, dem_v4 r1,
                                                             dem_v4 r2)
{
    double *const p[4] = {o[0] + off, o[1] + off, o[2] + off, o[3] + off};
    v4_store_cols3(p, r0, r1, r2);
}
static inline __attribute__((always_inline)) void edge_rows2(double *const o[4], int off, dem_v4 r0, dem_v4 r1)
{
    double *const p[4] = {o[0] + off, o[1] + off, o[2] + off, o[3] + off};
    v4_store_cols2(p, r0, r1);
}

/* The floes of four queued pairs for the gathers of the edge lanes: the
 * offsets in doubles of their dem_geo records and of their ij_vec3 (v, ww) */
typedef struct {
    dem_i4 gai, gbi, vai, vbi; /* dem_geo offsets of a, b; ij_vec3 offsets of a, b */
} edge_idx;
static inline __attribute__((always_inline)) edge_idx edge_idx_set(const dem *d, const dem_qpair *const q[4])
{
    (void)d;
    edge_idx X;
    const dem_i4 ia = {q[0]->i, q[1]->i, q[2]->i, q[3]->i}, jb = {q[0]->j, q[1]->j, q[2]->j, q[3]->j};
    X.gai = ia * DEM_GEO_STRIDE;
    X.gbi = jb * DEM_GEO_STRIDE;
    X.vai = ia * 3;
    X.vbi = jb * 3;
    return X;
}
#define EG_OFF(f) ((int)(offsetof(dem_geo, f) / sizeof(double)))
#define EGA(X, f) v4_gather((const double *)(const void *)d->geo + EG_OFF(f), (X).gai)
#define EGB(X, f) v4_gather((const double *)(const void *)d->geo + EG_OFF(f), (X).gbi)
#define EGV(arr, ix, k) v4_gather((const double *)(const void *)d->arr + (k), (ix))
#define EGV3(X, arr, ab) ((w3){EGV(arr, (X).v##ab##i, 0), EGV(arr, (X).v##ab##i, 1), EGV(arr, (X).v##ab##i, 2)})

/* edge_tail in the lanes of the queued pairs q, in three parts (so that
 * pair_edgen can take the gaps of its blocks of four one after the other,
 * their chains of square roots and divisions in flight together; the same
 * operations in each lane whichever the order).
 * edge_gap4 (the lanes of bits used; the closest pairs (pa, pb)): the gap;
 * a touching lane whose closest points coincide (the fallback normal, rare)
 * goes through the scalar edge_tail, the lanes apart get their springs
 * reset; res[l] set for all four lanes (0 for those not in used); returns
 * the lanes that touch (those edge_law4 and edge_tail4 then do). edge_law4:
 * the sample and edge_law's normal law. edge_tail4: the records and
 * dem_tangential (dem_force.h); each branch a lane select. */
typedef struct {
    int tb;                   /* the lanes that touch */
    w3 r0, n, ra, rb, vrel;   /* pa - pb, the normal, the sample's arms, the relative velocity */
    dem_v4 dist0, gap0, hds;  /* |r0|, the gap, (r2_b - r2_a) / 2 */
    dem_v4 del, fe, fd, kn, cn; /* the overlap, the normal forces, the law's pair constants */
} edge_smp4;
static inline __attribute__((always_inline)) int edge_gap4(const dem *d, const dem_qpair *const q[4],
                                                           const edge_idx *X, int used, w3 pa, w3 pb, int res[4],
                                                           edge_smp4 *S)
{
    const dem_v4 zero = DEM_B4(0);
    const dem_v4 sa = EGA(*X, r2), sb = EGB(*X, r2), ssum = sa + sb;
    S->hds = DEM_B4(0.5) * (sb - sa);
    const w3 r0 = w3_sub(pa, pb);
    const dem_v4 dist0 = v4_sqrt(w3_dot(r0, r0)), gap0 = dist0 - ssum;
    S->r0 = r0, S->dist0 = dist0, S->gap0 = gap0;
    const dem_m4 tch = gap0 < zero, far = dist0 > DEM_B4(1e-12);
    const int tb = m4_bits(tch & far) & used, rareb = m4_bits(tch & ~far) & used;
    S->tb = tb;
    for (int l = 0; l < 4; l++) res[l] = tb >> l & 1; /* the other used lanes' below */
    if (tb != used) {
        for (unsigned m = (unsigned)(used & ~tb); m; m &= m - 1) {
            const int l = __builtin_ctz(m);
            if (rareb >> l & 1) {
                dem_contact_out o1;
                res[l] = edge_tail(d, q[l]->i, q[l]->j, w3_lane(pa, l), w3_lane(pb, l), q[l]->hist, &o1);
                if (res[l]) dem_pair_rec_put(q[l]->o, &o1);
                continue;
            }
            *q[l]->hist = v3(0, 0, 0); /* apart (also exactly touching, as combine_impl; the record is not written) */
        }
    }
    return tb;
}
static inline __attribute__((always_inline)) void edge_law4(const dem *d, const edge_idx *X, w3 ca, w3 cb, w3 pa,
                                                            w3 pb, edge_smp4 *S)
{
    const dem_v4 one = DEM_B4(1);
    const w3 n = w3_scale(S->r0, one / S->dist0);
    const w3 pm = w3_add(pa, pb);
    const dem_v4 hds = S->hds;
    const w3 x = {DEM_B4(0.5) * pm.x + hds * n.x, DEM_B4(0.5) * pm.y + hds * n.y, DEM_B4(0.5) * pm.z + hds * n.z};
    /* edge_law */
    const dem_v4 del = -S->gap0;
    const w3 ra = w3_sub(x, ca), rb = w3_sub(x, cb);
    const dem_v4 ma = EGA(*X, mass), mb = EGB(*X, mass);
    dem_v4 kn, cn;
    law_pair4(d, ma * mb / (ma + mb), &kn, &cn);
    const w3 va = EGV3(*X, v, a), wa = EGV3(*X, ww, a), vb = EGV3(*X, v, b), wb = EGV3(*X, ww, b);
    const w3 vrel = w3_sub(w3_add(w3_sub(va, vb), w3_cross(wa, ra)), w3_cross(wb, rb));
    const dem_v4 vapp = -w3_dot(vrel, n);
    dem_v4 fe, fd;
    law_1_4(d, kn, cn, del, vapp, &fe, &fd); /* (clipped: no tension) */
    S->n = n, S->ra = ra, S->rb = rb, S->vrel = vrel;
    S->del = del, S->fe = fe, S->fd = fd, S->kn = kn, S->cn = cn;
}
static inline __attribute__((always_inline)) void edge_tail4(const dem *d, const dem_qpair *const q[4],
                                                             const edge_smp4 *S)
{
    const int tb = S->tb;
    const w3 n = S->n, ra = S->ra, rb = S->rb, vrel = S->vrel;
    const dem_v4 del = S->del, fe = S->fe, fd = S->fd, cn = S->cn;
    /* the records (dem_pair_rec: [tb | f | e_el e_t overlap | t | spare]):
     * each group of doubles transposed and stored as soon as it is made
     * (the normal parts before dem_tangential, so that they do not wait in
     * spill slots; double 9 (f_el.x)
     * stored twice, the same value; spare double 30 gets t_t.z); lanes that
     * do not touch (and the lanes not used) write into a scratch record
     * instead (no branch per lane) */
    dem_pair_rec scratch;
    ij_vec3 scratch_h;
    double *o[4], *hp[4];
    for (int l = 0; l < 4; l++) {
        const int t = tb >> l & 1;
        o[l] = (double *)(void *)(t ? q[l]->o : &scratch);
        hp[l] = (double *)(void *)(t ? q[l]->hist : &scratch_h);
    }
    const w3 Fel = w3_scale(n, fe), Fd = w3_scale(n, fd);
    edge_rows4(o, 9, Fel.x, Fel.y, Fel.z, Fd.x);
    edge_rows2(o, 13, Fd.y, Fd.z);
    const w3 rn = w3_cross(ra, n), Tel = w3_scale(rn, fe), Td = w3_scale(rn, fd);
    edge_rows4(o, 21, Tel.x, Tel.y, Tel.z, Td.x);
    edge_rows2(o, 25, Td.y, Td.z);
    const w3 rbn = w3_cross(rb, n), Bel = w3_scale(rbn, -fe), Bd = w3_scale(rbn, -fd);
    edge_rows4(o, 0, Bel.x, Bel.y, Bel.z, Bd.x);
    edge_rows2(o, 4, Bd.y, Bd.z);
    const dem_v4 fel_x = Fel.x;
    const dem_v4 e_el = DEM_B4(law_efac(d)) * fe * del;
    const dem_v4 kt = law_kt4(d, S->kn, del), ct = law_ct4(d, cn, del), cap = DEM_B4(d->P.mu_ice) * (fe + fd);
    /* dem_tangential */
    w3 h, Ft;
    dem_v4 e_t;
    tangential4(q, kt, d->dt, n, vrel, cap, ct, &h, &Ft, &e_t);
    const w3 Tt = w3_cross(ra, Ft);
    const w3 Bt = w3_cross(Ft, rb);
    edge_rows4(o, 6, Bt.x, Bt.y, Bt.z, fel_x);
    edge_rows4(o, 15, Ft.x, Ft.y, Ft.z, e_el);
    edge_rows2(o, 19, e_t, del);
    edge_rows4(o, 27, Tt.x, Tt.y, Tt.z, Tt.z);
    edge_rows3(hp, 0, h.x, h.y, h.z);
}

/* pair_edge's geometry for four queued pairs in the lanes, in steps (so
 * that pair_edgen can interleave its blocks: edge_geo4, edge_trip_b4,
 * edge_trip_a4, edge_refine4 each of one block then of the next): the
 * first round trip; for the lanes it moved 1 um or more the Newton start
 * (rim_newton's tests as lane masks) and the refinement (refine_pair: a
 * lane that stopped on the 1 um test frozen, the loop until all have
 * stopped or DEM_PROJ_ITERS). Every operation that of the scalar pair_edge
 * lane-wise, so a pair's result does not depend on its lane or block, nor
 * on the block beside it (docs/model.md part 3, "Evaluation of the edge
 * pairs"). */
typedef struct {
    edge_idx X;
    w3 ca, cb, na, nb, dab, uA; /* the centres, the normals, cb - ca, dab in a's plane */
    dem_v4 Ra, Rb, um;          /* the core radii, |uA| */
    w3 pa0, pa, pb;             /* the rim point towards b's centre; the closest pair */
    dem_m4 act;                 /* the lanes the round trip moved 1 um or more */
} edge_blk4;
static inline __attribute__((always_inline)) void edge_geo4(const dem *d, const dem_qpair *const q[4], edge_blk4 *B)
{
    const edge_idx X = edge_idx_set(d, q);
    B->X = X;
    const w3 ca = {EGA(X, x.x), EGA(X, x.y), EGA(X, x.z)}, cb = {EGB(X, x.x), EGB(X, x.y), EGB(X, x.z)};
    B->ca = ca, B->cb = cb;
    B->na = (w3){EGA(X, n.x), EGA(X, n.y), EGA(X, n.z)}, B->nb = (w3){EGB(X, n.x), EGB(X, n.y), EGB(X, n.z)};
    const dem_v4 Ra = EGA(X, r1);
    B->Ra = Ra, B->Rb = EGB(X, r1);
    /* dab and hn as the entry made them (the same operations, the same bits) */
    const w3 dab = w3_sub(cb, ca);
    const dem_v4 hn = w3_dot(dab, B->na);
    const w3 uA = w3_subs(dab, hn, B->na);
    const dem_v4 um = v4_sqrt(w3_dot(uA, uA));
    B->dab = dab, B->uA = uA, B->um = um;
    /* The rim point towards b's centre, its closest point on b and back:
     * when that round trip moved the point less than 1 um (nearly every
     * lane of the jam: there the closest pair is within nm of the line of
     * centres), the pair is taken, with refine_pair's stopping test
     * (docs/model.md part 3, "Evaluation of the edge pairs"). The lanes
     * still moving start again from rim_newton's point and go on with
     * refine_pair, the frozen lanes kept. */
    B->pa0 = (w3){ca.x + (Ra / um) * uA.x, ca.y + (Ra / um) * uA.y, ca.z + (Ra / um) * uA.z};
}
static inline __attribute__((always_inline)) void edge_trip_b4(edge_blk4 *B)
{
    B->pb = disk_closest4(B->cb, B->nb, B->Rb, B->pa0);
}
static inline __attribute__((always_inline)) void edge_trip_a4(edge_blk4 *B)
{
    B->pa = disk_closest4(B->ca, B->na, B->Ra, B->pb);
    const w3 dq = w3_sub(B->pa, B->pa0);
    B->act = ~(dem_m4)(w3_dot(dq, dq) < DEM_B4(1e-12));
}
/* Newton's system for |r|^2 / 2 over the two rim angles, lane-wise, at the
 * rim points ca + Ra ua, cb + Rb ub (va = na x ua, vb = nb x ub, r their
 * difference): the gradient (g1, g2), the Hessian (h11 h12; h12 h22) and its
 * determinant, as rim_newton computes them (docs/model.md part 3, "Closest
 * points of two disks" and "Tilted neighbours edge to edge"); shared by the
 * edge lanes' start and the tilted pairs' iteration. */
typedef struct {
    dem_v4 g1, g2, h11, h22, h12, det;
} rim_sys4;
static inline __attribute__((always_inline)) rim_sys4 rim_system4(w3 ca, w3 cb, dem_v4 Ra, dem_v4 Rb, w3 ua, w3 ub,
                                                                  w3 va, w3 vb)
{
    const w3 r = w3_sub((w3){ca.x + Ra * ua.x, ca.y + Ra * ua.y, ca.z + Ra * ua.z},
                        (w3){cb.x + Rb * ub.x, cb.y + Rb * ub.y, cb.z + Rb * ub.z});
    rim_sys4 S;
    S.g1 = Ra * w3_dot(r, va);
    S.g2 = -Rb * w3_dot(r, vb);
    S.h11 = Ra * (Ra - w3_dot(r, ua));
    S.h22 = Rb * (Rb + w3_dot(r, ub));
    S.h12 = -Ra * Rb * w3_dot(va, vb);
    S.det = S.h11 * S.h22 - S.h12 * S.h12;
    return S;
}
static __attribute__((noinline)) void edge_refine_lanes(edge_blk4 *B)
{
    dem_m4 act = B->act;
    const w3 ca = B->ca, cb = B->cb, na = B->na, nb = B->nb, dab = B->dab, uA = B->uA;
    const dem_v4 Ra = B->Ra, Rb = B->Rb, um = B->um;
    w3 pa = w3_sel(act, B->pa0, B->pa), pb;
    {   /* rim_newton */
        const w3 ua = w3_scale(uA, DEM_B4(1.0) / um);
        const w3 mdab = w3_neg(dab);
        const w3 w = w3_subs(mdab, w3_dot(mdab, nb), nb);
        const dem_v4 wm2 = w3_dot(w, w);
        const dem_m4 ok1 = wm2 > DEM_B4(1e-18) * Rb * Rb;
        const w3 ub = w3_scale(w, DEM_B4(1.0) / v4_sqrt(wm2));
        const w3 va = w3_cross(na, ua), vb = w3_cross(nb, ub);
        const rim_sys4 R = rim_system4(ca, cb, Ra, Rb, ua, ub, va, vb);
        const dem_v4 g1 = R.g1, g2 = R.g2, h11 = R.h11, h22 = R.h22, h12 = R.h12, det = R.det;
        const dem_m4 ok2 = ok1 & (h11 > DEM_B4(0)) & (det > DEM_B4(1e-12) * h11 * h22);
        const dem_v4 s = (h12 * g2 - h22 * g1) / det;
        const dem_m4 ok = ok2 & (DEM_ABS4(s) < DEM_B4(0.25));
        const dem_v4 s2 = s * s, cs = DEM_B4(1) - s2 * (DEM_B4(0.5) - s2 * DEM_B4(1.0 / 24)),
                     ss = s * (DEM_B4(1) - s2 * (DEM_B4(1.0 / 6) - s2 * DEM_B4(1.0 / 120)));
        const dem_v4 rc = Ra * cs, rs = Ra * ss;
        const w3 pn = {(ca.x + rc * ua.x) + rs * va.x, (ca.y + rc * ua.y) + rs * va.y, (ca.z + rc * ua.z) + rs * va.z};
        pa = w3_sel(act & ok, pn, pa);
    }
    pb = w3_sel(act, disk_closest4(cb, nb, Rb, pa), B->pb);
    /* refine_pair: lanes still moving */
    for (int it = 0; it < DEM_PROJ_ITERS; it++) {
        const w3 qa = disk_closest4(ca, na, Ra, pb);
        const w3 dq = w3_sub(qa, pa);
        const dem_v4 mv = w3_dot(dq, dq);
        pa = w3_sel(act, qa, pa);
        act &= ~(dem_m4)(mv < DEM_B4(1e-12));
        if (!m4_any(act)) break;
        pb = w3_sel(act, disk_closest4(cb, nb, Rb, pa), pb);
    }
    B->pa = pa, B->pb = pb;
}
/* (a call: about a quarter of the blocks take it) */
static inline __attribute__((always_inline)) void edge_refine4(edge_blk4 *B)
{
    if (m4_any(B->act)) edge_refine_lanes(B);
}

/* edge_law4 and edge_tail4 of block B (its X, ca, cb, pa, pb; after
 * edge_gap4 found lanes that touch): one code (a call) for the blocks of
 * pair_edgen and for pair_tilt4 */
static __attribute__((noinline)) void edge_finish4(const dem *d, const dem_qpair *const q[4], const edge_blk4 *B,
                                                   edge_smp4 *S)
{
    edge_law4(d, &B->X, B->ca, B->cb, B->pa, B->pb, S);
    edge_tail4(d, q, S);
}

/* pair_edge for EDGE_NB blocks of four queued pairs, q[0 .. 3], q[4 .. 7],
 * ... (the first nl of them used, 1 <= nl <= 4 EDGE_NB; the others repeat
 * a used pair, their results discarded): the steps above and edge_gap4,
 * each step of every block before the next step, so that the blocks'
 * chains of dependent square roots and divisions are in flight together
 * (one block alone waits on them: these lanes are latency-bound). The
 * loops over the blocks stay loops (not unrolled: the blocks' state is in
 * memory anyway, and one copy of each step keeps the code small; unrolled
 * they were no faster). Each block does the same operations in the
 * same order, so a pair's results are the same bits in any block, whatever
 * the other blocks hold; then edge_law4 and edge_tail4 (edge_tail with
 * branches as lane selects) of each block that touches. */
#define EDGE_NB 4
static __attribute__((noinline)) void pair_edgen(const dem *d, const dem_qpair *const q[4 * EDGE_NB], int nl,
                                                 int res[4 * EDGE_NB])
{
    edge_blk4 E[EDGE_NB];
    edge_smp4 S[EDGE_NB];
    int t[EDGE_NB];
#pragma GCC unroll 1
    for (int b = 0; b < EDGE_NB; b++) edge_geo4(d, q + 4 * b, &E[b]);
#pragma GCC unroll 1
    for (int b = 0; b < EDGE_NB; b++) edge_trip_b4(&E[b]);
#pragma GCC unroll 1
    for (int b = 0; b < EDGE_NB; b++) edge_trip_a4(&E[b]);
#pragma GCC unroll 1
    for (int b = 0; b < EDGE_NB; b++) edge_refine4(&E[b]);
#pragma GCC unroll 1
    for (int b = 0; b < EDGE_NB; b++) {
        const int u = nl >= 4 * b + 4 ? 15 : nl > 4 * b ? (1 << (nl - 4 * b)) - 1 : 0;
        t[b] = edge_gap4(d, q + 4 * b, &E[b].X, u, E[b].pa, E[b].pb, res + 4 * b, &S[b]);
    }
    for (int b = 0; b < EDGE_NB; b++)
        if (t[b]) edge_finish4(d, q + 4 * b, &E[b], &S[b]);
}

/* pair_edge for four queued pairs (a partial block padded with repeats of
 * its first pair; the first nl used): pair_edgen with the other blocks
 * unused (one code for both: the same bits) */
static __attribute__((noinline)) void pair_edge4(const dem *d, const dem_qpair *const q[4], int nl, int res[4])
{
    const dem_qpair *qn[4 * EDGE_NB];
    for (int l = 0; l < 4 * EDGE_NB; l++) qn[l] = q[l < 4 ? l : 0];
    int rn[4 * EDGE_NB];
    pair_edgen(d, qn, nl, rn);
    for (int l = 0; l < 4; l++) res[l] = rn[l];
}

/* The tilted neighbours edge to edge (0.9 < |na.nb| < 0.999, the
 * projections apart in a's plane; pair_general's edge_newton path) for four
 * queued pairs in the lanes (a partial block padded with repeats of its
 * first pair; the first nl lanes used): edge_newton lane-wise (the same
 * operations in the same order as its two-lane form, a lane that stopped
 * or failed frozen, the loop until none iterates or 4 steps), the 1 um
 * test, then edge_tail4 at the pair found. A lane that fails (a step
 * failed or the test did) goes to the scalar pair_general, which fails
 * edge_newton the same way and takes the samples there: a pair's result is
 * that of pair_general whatever its lane or block (docs/model.md part 3,
 * "Tilted neighbours edge to edge"). */
static __attribute__((noinline)) void pair_tilt4(const dem *d, const dem_qpair *const q[4], int nl, int res[4])
{
    const edge_idx X = edge_idx_set(d, q);
    const w3 ca = {EGA(X, x.x), EGA(X, x.y), EGA(X, x.z)}, cb = {EGB(X, x.x), EGB(X, x.y), EGB(X, x.z)};
    const w3 na = {EGA(X, n.x), EGA(X, n.y), EGA(X, n.z)}, nb = {EGB(X, n.x), EGB(X, n.y), EGB(X, n.z)};
    const dem_v4 Ra = EGA(X, r1), Rb = EGB(X, r1);
    const w3 dab = w3_sub(cb, ca), mdab = w3_neg(dab);
    /* edge_newton: the rim frames towards the other centre */
    const w3 u = w3_subs(dab, w3_dot(dab, na), na), w = w3_subs(mdab, w3_dot(mdab, nb), nb);
    const dem_v4 um = v4_sqrt(w3_dot(u, u)), wm = v4_sqrt(w3_dot(w, w));
    dem_m4 ok = (um > DEM_B4(1e-9) * Ra) & (wm > DEM_B4(1e-9) * Rb);
    const dem_v4 one = DEM_B4(1.0);
    w3 Ua = w3_scale(u, one / um), Ub = w3_scale(w, one / wm);
    w3 Va = w3_cross(na, Ua), Vb = w3_cross(nb, Ub);
    dem_m4 act = ok; /* lanes still iterating */
    for (int it = 0; it < 4 && m4_any(act); it++) {
        const rim_sys4 R = rim_system4(ca, cb, Ra, Rb, Ua, Ub, Va, Vb);
        const dem_v4 ga = R.g1, gb = R.g2, ha = R.h11, hb = R.h22, h12 = R.h12, det = R.det;
        const dem_v4 s = (h12 * gb - hb * ga) / det, t = (h12 * ga - ha * gb) / det;
        const dem_m4 good = act & (ha > DEM_B4(0)) & (det > DEM_B4(1e-12) * ha * hb) & (DEM_ABS4(s) < DEM_B4(0.25)) &
                            (DEM_ABS4(t) < DEM_B4(0.25));
        ok &= ~act | good;
        act = good;
        const dem_v4 s2 = s * s, t2 = t * t;
        const dem_v4 cs = one - s2 * (DEM_B4(0.5) - s2 * (DEM_B4(1.0 / 24) - s2 * DEM_B4(1.0 / 720)));
        const dem_v4 ss = s * (one - s2 * (DEM_B4(1.0 / 6) - s2 * (DEM_B4(1.0 / 120) - s2 * DEM_B4(1.0 / 5040))));
        const dem_v4 ct = one - t2 * (DEM_B4(0.5) - t2 * (DEM_B4(1.0 / 24) - t2 * DEM_B4(1.0 / 720)));
        const dem_v4 st = t * (one - t2 * (DEM_B4(1.0 / 6) - t2 * (DEM_B4(1.0 / 120) - t2 * DEM_B4(1.0 / 5040))));
        const w3 Ua1 = {Ua.x * cs + Va.x * ss, Ua.y * cs + Va.y * ss, Ua.z * cs + Va.z * ss};
        const w3 Va1 = {Va.x * cs - Ua.x * ss, Va.y * cs - Ua.y * ss, Va.z * cs - Ua.z * ss};
        const w3 Ub1 = {Ub.x * ct + Vb.x * st, Ub.y * ct + Vb.y * st, Ub.z * ct + Vb.z * st};
        const w3 Vb1 = {Vb.x * ct - Ub.x * st, Vb.y * ct - Ub.y * st, Vb.z * ct - Ub.z * st};
        Ua = w3_sel(act, Ua1, Ua);
        Va = w3_sel(act, Va1, Va);
        Ub = w3_sel(act, Ub1, Ub);
        Vb = w3_sel(act, Vb1, Vb);
        act &= ~((DEM_ABS4(s) * Ra < DEM_B4(1e-4)) & (DEM_ABS4(t) * Rb < DEM_B4(1e-4))); /* the next ~(1e-4)^2 / R */
    }
    /* refine_pair's test at the pair found */
    const w3 pa = {ca.x + Ra * Ua.x, ca.y + Ra * Ua.y, ca.z + Ra * Ua.z};
    const w3 pb = disk_closest4(cb, nb, Rb, pa), qa = disk_closest4(ca, na, Ra, pb);
    const w3 dq = w3_sub(qa, pa);
    const int used = (1 << nl) - 1, conv = m4_bits(ok & (w3_dot(dq, dq) < DEM_B4(1e-12))) & used;
    if (conv) {
        edge_smp4 S;
        edge_blk4 T; /* (the fields edge_finish4 reads) */
        T.X = X, T.ca = ca, T.cb = cb, T.pa = qa, T.pb = pb;
        if (edge_gap4(d, q, &X, conv, qa, pb, res, &S)) edge_finish4(d, q, &T, &S);
    }
    for (int l = 0; l < nl; l++)
        if (!(conv >> l & 1)) res[l] = pair_general_rec(d, q[l]->i, q[l]->j, q[l]->hist, q[l]->o);
}

/* nq (1-4) queued pairs in the lanes of eval (stacked_fast4 or pair_edge4;
 * a partial block padded with repeats of its first pair, whose results are
 * discarded). */
typedef void lane_eval(const dem *d, const dem_qpair *const q[4], int nl, int res[4]);
static inline __attribute__((always_inline)) void lane_block(const dem *d, const dem_qpair *qb, int nq,
                                                             unsigned char *touch, lane_eval *eval)
{
    const dem_qpair *q[4] = {&qb[0], &qb[nq > 1 ? 1 : 0], &qb[nq > 2 ? 2 : 0], &qb[nq > 3 ? 3 : 0]};
    int res[4];
    eval(d, q, nq, res);
    for (int l = 0; l < nq; l++)
        if (res[l]) touch[qb[l].p] |= DEM_PAIR_TOUCH;
}

/* a queued pair of the batch (the fields both lane paths read) */
static inline dem_qpair *qpair_set(dem_qpair *e, int i, int j, int p, ij_vec3 *ph, dem_pair_rec *pout, ij_vec3 dab,
                                   double hn)
{
    e->i = i;
    e->j = j;
    e->p = p;
    e->hist = &ph[p];
    e->o = &pout[p];
    e->dx = dab.x;
    e->dy = dab.y;
    e->dz = dab.z;
    e->hn = hn;
    return e;
}

/* Floe-floe pairs, n at a time (see the top and dem_internal.h): pair k is
 * p = pidx[k] (k itself when pidx is NULL), floes pi[p], pj[p], records
 * ph[p], pout[p]; touch[p] |= DEM_PAIR_TOUCH when it touches (its other bits
 * are left). The pairs are those that passed the bounding-sphere test (the
 * caller's; a pair apart by it is found apart here too, by the bound). The
 * entry test per pair (the disk lower bound), the stacked fast-path pairs
 * queued and evaluated four at a time in the lanes of stacked_fast4 (AVX),
 * the others one at a time. A pair's result does not depend on the batch or
 * the lane it lands in. Pairs found apart before the force law leave
 * pout[p] as it was (only ph[p] = 0 is written: most listed pairs are apart,
 * and their 256-byte records then stay out of the cache); so do pairs found
 * apart at the force law (their flag says so). */
void dem_pair_contact_batch(const dem *d, int n, const int *pi, const int *pj, const int *pidx, ij_vec3 *ph,
                            dem_pair_rec *pout, unsigned char *touch)
{
    dem_qpair qb[4], eb[4], tb[4];
    int nq = 0, ne = 0, nt = 0;
    for (int k = 0; k < n; k++) {
        const int p = pidx ? pidx[k] : k, i = pi[p], j = pj[p];
        const dem_geo *gi = &d->geo[i], *gj = &d->geo[j];
        const ij_vec3 na = gi->n, nb = gj->n, dab = v3_sub(gj->x, gi->x);
        const double D2 = v3_norm2(dab);
        /* Pairs that pass the sphere test but are apart by an exact lower
         * bound of the core-disk distance (dem_disk_dist2_lower): the
         * projections would reach the same verdict, at several times the
         * cost. In the jam this rejects half the pairs that pass the sphere
         * test (floes a layer apart, in-layer neighbours just out of reach).
         * The 1e-9 margin (far above round-off) leaves borderline pairs to
         * the full test. */
        const double ssum = gi->r2 + gj->r2;
        if (dem_disk_dist2_lower(dab, na, nb, gi->r1, gj->r1) > ssum * ssum * (1.0 + 1e-9)) {
            ph[p] = v3(0, 0, 0);
            continue;
        }
        /* the same dot products as in the bound (the compiler shares them) */
        const double hn = v3_dot(dab, na), cab = v3_dot(na, nb);
        /* dab in a's plane (the first of stacked_fast4's tests, the same
         * operations) */
        const ij_vec3 uA = v3_axpy(dab, -hn, na);
        const double Rs = gi->r1 + gj->r1, um2 = v3_norm2(uA);
        /* near-coplanar, the projections apart (in-layer neighbours edge to
         * edge; most touching pairs of the dense jam): pair_edge */
        if (fabs(cab) >= 0.999 && um2 >= Rs * Rs) {
            /* queued, four at a time in the lanes of pair_edge4 */
            qpair_set(&eb[ne++], i, j, p, ph, pout, dab, hn);
            if (ne == 4) {
                lane_block(d, eb, 4, touch, pair_edge4);
                ne = 0;
            }
            continue;
        }
        /* tilted (0.9 < |cab| < 0.999), the projections apart (in-layer
         * neighbours edge to edge): queued for the lanes of pair_tilt4
         * (pair_general's edge_newton path; the others to pair_general) */
        if (fabs(cab) > 0.9 && um2 >= Rs * Rs) {
            qpair_set(&tb[nt++], i, j, p, ph, pout, dab, hn);
            if (nt == 4) {
                lane_block(d, tb, 4, touch, pair_tilt4);
                nt = 0;
            }
            continue;
        }
        /* not stacked, or stacked with um2 NaN: pair_general, not a lane */
        if (!(fabs(cab) > 0.9) || !(um2 < Rs * Rs)) {
            if (pair_general_rec(d, i, j, &ph[p], &pout[p])) touch[p] |= DEM_PAIR_TOUCH;
            continue;
        }
        dem_qpair *e = qpair_set(&qb[nq++], i, j, p, ph, pout, dab, hn);
        e->D2 = D2;
        e->cab = cab;
        if (nq == 4) {
            lane_block(d, qb, 4, touch, stacked_fast4);
            nq = 0;
        }
    }
    if (nq) lane_block(d, qb, nq, touch, stacked_fast4);
    if (ne) lane_block(d, eb, ne, touch, pair_edge4);
    if (nt) lane_block(d, tb, nt, touch, pair_tilt4);
}

/* byte l of dem_lane_bytes[m] is 0xff when bit l of m is set */
static const uint32_t dem_lane_bytes[16] = {
    0x00000000u, 0x000000ffu, 0x0000ff00u, 0x0000ffffu, 0x00ff0000u, 0x00ff00ffu, 0x00ffff00u, 0x00ffffffu,
    0xff000000u, 0xff0000ffu, 0xff00ff00u, 0xff00ffffu, 0xffff0000u, 0xffff00ffu, 0xffffff00u, 0xffffffffu};

/* field f (an offset in doubles) of the four dem_geo records at the offsets
 * (in doubles) of the lanes of idx */
#define GEO4(G, f, idx) v4_gather((G) + (f), (idx))
#define GEO_OFF(f) ((int)(offsetof(dem_geo, f) / sizeof(double)))

/* What the entry computed for four list pairs, by lane: lane l's fields
 * dx, dy, dz, D2, hn, cab of dem_qpair in w[l], in the order of the struct
 * (the four lane vectors transposed once a block: each queue entry then
 * takes its six fields in two copies) */
typedef struct {
    double w[4][8] __attribute__((aligned(32))); /* (w[l][6], w[l][7]: padding) */
} lane_geo;

#define DEM_LIST_SUB 32 /* blocks of four pairs between two evaluations of the queues */

/* The index vector of four list pairs (p[0 .. 3]) with the lanes outside the
 * mask lm set to the first lane of lm (a block at a bound of a range of
 * dem_pair_ranges: the floes of the lanes outside are not read, they may be
 * another thread's) */
static inline __attribute__((always_inline)) dem_i4 idx_fill(const int *p, unsigned lm)
{
    return i4_fill(i4_load(p), lm);
}

/* four queued pairs q[0 .. 3] in the lanes of eval */
static inline __attribute__((always_inline)) void lane_group(const dem *d, const dem_qpair *const *q,
                                                             unsigned char *touch, lane_eval *eval)
{
    int res[4];
    eval(d, q, 4, res);
    /* (a plain store: dem_pair_list has cleared the flags of its queued pairs) */
    for (int l = 0; l < 4; l++) touch[q[l]->p] = res[l] ? DEM_PAIR_TOUCH : 0;
}
/* nq (1 .. 4 EDGE_NB - 1) queued edge pairs at qb in the lanes of
 * pair_edgen (padded with repeats of the first) */
static inline __attribute__((always_inline)) void lane_restn(const dem *d, const dem_qpair *qb, int nq,
                                                             unsigned char *touch)
{
    const dem_qpair *q[4 * EDGE_NB];
    for (int l = 0; l < 4 * EDGE_NB; l++) q[l] = &qb[l < nq ? l : 0];
    int res[4 * EDGE_NB];
    pair_edgen(d, q, nq, res);
    for (int l = 0; l < nq; l++)
        if (res[l]) touch[qb[l].p] |= DEM_PAIR_TOUCH;
}
/* 4 EDGE_NB queued edge pairs q[0 ..] in the lanes of pair_edgen */
static inline __attribute__((always_inline)) void lane_groupn(const dem *d, const dem_qpair *const *q,
                                                              unsigned char *touch)
{
    int res[4 * EDGE_NB];
    pair_edgen(d, q, 4 * EDGE_NB, res);
    for (int l = 0; l < 4 * EDGE_NB; l++) touch[q[l]->p] = res[l] ? DEM_PAIR_TOUCH : 0;
}
/* the pair list's arrays (in locals: the loop's char stores of the flags
 * would make the compiler load them from struct dem again) */
typedef struct {
    const int *pi, *pj;
    ij_vec3 *ph;
    dem_pair_rec *pout;
} list_ptrs;
_Static_assert(offsetof(dem_qpair, i) == offsetof(dem_qhead, i) && offsetof(dem_qpair, j) == offsetof(dem_qhead, j) &&
                   offsetof(dem_qpair, p) == offsetof(dem_qhead, p) &&
                   offsetof(dem_qpair, hist) == offsetof(dem_qhead, hist) &&
                   offsetof(dem_qpair, o) == offsetof(dem_qhead, o) && sizeof(dem_qhead) == 32 &&
                   offsetof(dem_qpair, dx) == sizeof(dem_qhead),
               "dem_qpair starts with a dem_qhead");
/* the head of list pair p (from the build) into the queue entry e: all
 * that pair_edge4 reads of it (it gathers the geometry itself) */
static inline __attribute__((always_inline)) void qpair_head(const dem_qhead *qh, dem_qpair *e, int p)
{
    dem_copy32(e, &qh[p]);
}
/* lane l of g into the queue entry e of list pair p (its head from the build) */
static inline __attribute__((always_inline)) void qpair_lane(const dem_qhead *qh, dem_qpair *e, int p,
                                                             const lane_geo *g, int l)
{
    /* (explicit 32- and 16-byte moves: gcc copies with 16-byte ones) */
    dem_copy32(e, &qh[p]);
    dem_copy32(&e->dx, g->w[l]);
    dem_copy16(&e->hn, g->w[l] + 4);
}

/* The pairs lo0 .. hi0-1 of the list, then lo1 .. hi1-1, each with the same
 * result as dem_pair_contact: ph, pout and ptouch of d written for those
 * pairs only (calls on disjoint ranges may run in parallel, also when they
 * share a block of four: the lanes outside the ranges are masked, their
 * floes not read (a lane of the range in their place), their flags neither
 * read nor written; dem_step's fused pipeline integrates the floes of the
 * ranges before it and after it). With AVX the entry's tests for four pairs at
 * a time in the lanes, the fields of the records gathered once (the same
 * operations per pair as the scalar entry of dem_pair_contact_batch, so
 * the same verdicts): the disk lower bound (no bounding-sphere test first:
 * a pair apart by the spheres and not by the bound is found apart by its
 * evaluation), the classes; the edge and stacked pairs queued for their
 * lanes, the others to pair_general. A block of far pairs (p >= pnear) none
 * of which touched is skipped while their floes' hmove sum stays below the
 * gap at the build (docs/model.md part 3, "Neighbour search"). A pair apart
 * by the bound only gets its spring reset if it touched (an untouched
 * pair's spring is zero: every evaluation that finds a pair apart zeroes
 * it). */
void dem_pair_ranges(const dem *d, int lo0, int hi0, int lo1, int hi1)
{
    unsigned char *touch = d->ptouch;
    const double *G = (const double *)d->geo;
    const list_ptrs L = {d->pi, d->pj, d->ph, d->pout};
    const int *const pgi = d->pgi, *const pgj = d->pgj;
    const double *const pconst = d->pconst, *const hmv = d->hmove;
    const dem_qhead *const qh = d->qhead;
    const int cfar = d->far_awake ? INT_MAX : (d->pnear + 3) / 4; /* the blocks from cfar on hold far pairs only */
    /* the queues of DEM_LIST_SUB blocks (no call in the loop over the
     * blocks), then their full groups of four in the lanes; what is left
     * waits for the next blocks or the end */
    dem_qpair qb[4 * DEM_LIST_SUB + 4], eb[4 * DEM_LIST_SUB + 4 * EDGE_NB], tb[4];
    int gb[4 * DEM_LIST_SUB];
    int nq = 0, ne = 0, nt = 0;
    lane_geo g;
    const dem_qpair *ep[4 * DEM_LIST_SUB + 4 * EDGE_NB], *qp[4 * DEM_LIST_SUB + 4]; /* &eb[k], &qb[k] */
    for (int k = 0; k < 4 * DEM_LIST_SUB + 4 * EDGE_NB; k++) ep[k] = &eb[k];
    for (int k = 0; k < 4 * DEM_LIST_SUB + 4; k++) qp[k] = &qb[k];
    for (int seg = 0; seg < 2; seg++) {
        const int s0 = seg ? lo1 : lo0, s1 = seg ? hi1 : hi0;
        if (s0 >= s1) continue;
        const int c0 = s0 >> 2, c1 = (s1 + 3) >> 2;
        const unsigned lmf = 15u << (s0 & 3) & 15u, lml = 15u >> ((4 - (s1 & 3)) & 3); /* its first, last block */
        for (int cs = c0; cs < c1; cs += DEM_LIST_SUB) {
            const int ce = cs + DEM_LIST_SUB < c1 ? cs + DEM_LIST_SUB : c1;
            int ng = 0;
            for (int c = cs; c < ce; c++) {
                const int p0 = 4 * c;
                const double *pc = &pconst[(size_t)c * (4 * DEM_PC_N)];
                unsigned char *pt = &touch[p0];
                /* the lanes of the range (lm: all four but at its ends) */
                unsigned lm = 15u;
                if (__builtin_expect(c == c0 || c == c1 - 1, 0)) lm = (c == c0 ? lmf : 15u) & (c == c1 - 1 ? lml : 15u);
                uint32_t t4;
                if (__builtin_expect(lm == 15u, 1))
                    memcpy(&t4, pt, 4); /* (ptouch has 4 spare bytes past the last block) */
                else /* (the flags of the range's lanes only: the others may be another call's) */
                    for (int l = 0; l < 4; l++) ((unsigned char *)&t4)[l] = lm >> l & 1u ? pt[l] : 0;
                if (c >= cfar && !t4) {
                    /* four far pairs, none touching at its last evaluation: still
                     * apart if their floes' core disks have not moved since the
                     * build by as much as the gap there, hmove_i + hmove_j < gap */
                    const dem_i4 fi = idx_fill(&L.pi[p0], lm), fj = idx_fill(&L.pj[p0], lm);
                    const dem_v4 hm = GEO4(hmv, 0, fi) + GEO4(hmv, 0, fj);
                    const dem_m4 below = hm < v4_load(&pc[4 * DEM_PC_GAP]);
                    if (((unsigned)m4_bits(below) | (~lm & 15u)) == 15u) continue;
                }
                const dem_i4 vi = idx_fill(&pgi[p0], lm), vj = idx_fill(&pgj[p0], lm);
                const w3 dab = {GEO4(G, GEO_OFF(x.x), vj) - GEO4(G, GEO_OFF(x.x), vi),
                                GEO4(G, GEO_OFF(x.y), vj) - GEO4(G, GEO_OFF(x.y), vi),
                                GEO4(G, GEO_OFF(x.z), vj) - GEO4(G, GEO_OFF(x.z), vi)};
                const dem_v4 Rs = v4_load(&pc[4 * DEM_PC_RS]), Rb = v4_load(&pc[4 * DEM_PC_RB]);
                /* dem_disk_dist2_lower, lane-wise (the same operations); no
                 * bounding-sphere test first (pairs apart by the spheres are
                 * apart by the bound too, or else by the evaluation) */
                const w3 na = {GEO4(G, GEO_OFF(n.x), vi), GEO4(G, GEO_OFF(n.y), vi), GEO4(G, GEO_OFF(n.z), vi)};
                const w3 nb = {GEO4(G, GEO_OFF(n.x), vj), GEO4(G, GEO_OFF(n.y), vj), GEO4(G, GEO_OFF(n.z), vj)};
                const dem_v4 zero = DEM_B4(0.0);
                const dem_v4 D2 = w3_dot(dab, dab);
                const dem_v4 hn = w3_dot(dab, na), cab = w3_dot(na, nb);
                const dem_v4 u2 = D2 - hn * hn, sab2 = DEM_B4(1.0) - cab * cab;
                const dem_v4 lv = DEM_ABS4(hn) - Rb * v4_sqrt(v4_sel(sab2 > zero, sab2, zero));
                const dem_v4 lh = v4_sqrt(v4_sel(u2 > zero, u2, zero)) - Rs;
                const dem_v4 lb = v4_sel(lv > zero, lv * lv, zero) + v4_sel(lh > zero, lh * lh, zero);
                /* not (lb > ssum^2 (1 + 1e-9)): on to the evaluation */
                /* (lanes past np: floe 0 with itself, lb = 0, threshold -INFINITY) */
                const unsigned near = lm & (unsigned)m4_bits(v4_ngt(lb, v4_load(&pc[4 * DEM_PC_THR])));
                unsigned edge = 0, stk = 0;
                if (near) {
                    /* the classes of dem_pair_contact_batch (the same tests) */
                    const w3 uA = w3_subs(dab, hn, na);
                    const dem_v4 um2 = w3_dot(uA, uA), acab = DEM_ABS4(cab);
                    edge = near & (unsigned)m4_bits((acab >= DEM_B4(0.999)) & (um2 >= Rs * Rs));
                    stk = near & ~edge & (unsigned)m4_bits((acab > DEM_B4(0.9)) & (um2 < Rs * Rs));
                    if (stk) {
                        /* (the stacked entries' fields; the edge entries take
                         * their heads only) (dx, dy, dz, D2) of each lane: a 4 x 4 transpose;
                         * (hn, cab): unpacked in pairs */
                        double *const w0[4] = {g.w[0], g.w[1], g.w[2], g.w[3]};
                        double *const w4[4] = {g.w[0] + 4, g.w[1] + 4, g.w[2] + 4, g.w[3] + 4};
                        v4_store_cols(w0, dab.x, dab.y, dab.z, D2);
                        v4_store_cols2(w4, hn, cab);
                    }
                }
                if (t4) { /* (the flags past np and outside the range are zero) */
                    if (t4 & dem_lane_bytes[~near & lm]) /* apart now, touching before: reset */
                        for (unsigned m = ~near & lm; m; m &= m - 1) {
                            const int l = __builtin_ctz(m);
                            if (pt[l]) L.ph[p0 + l] = v3(0, 0, 0);
                        }
                    if (lm == 15u) memset(pt, 0, 4); /* the evaluation sets the flag again */
                    else
                        for (unsigned m = lm; m; m &= m - 1) pt[__builtin_ctz(m)] = 0;
                }
                for (unsigned m = edge; m; m &= m - 1) {
                    const int l = __builtin_ctz(m);
                    qpair_head(qh, &eb[ne++], p0 + l);
                }
                for (unsigned m = stk; m; m &= m - 1) {
                    const int l = __builtin_ctz(m);
                    qpair_lane(qh, &qb[nq++], p0 + l, &g, l);
                }
                for (unsigned m = near & ~edge & ~stk; m; m &= m - 1) gb[ng++] = p0 + __builtin_ctz(m);
            }
            int k = 0;
            /* (4 EDGE_NB at a time: the rest waits) */
            for (; k + 4 * EDGE_NB <= ne; k += 4 * EDGE_NB) lane_groupn(d, &ep[k], touch);
            const int ne_left = ne - k;
            for (int r = 0; k < ne; k++, r++) eb[r] = eb[k];
            ne = ne_left;
            for (k = 0; k + 4 <= nq; k += 4) lane_group(d, &qp[k], touch, stacked_fast4);
            for (int r = 0; k < nq; k++, r++) qb[r] = qb[k];
            nq &= 3;
            for (k = 0; k < ng; k++) {
                const int p = gb[k];
                /* the rest of dem_pair_contact_batch's classes (the same test,
                 * on the entry's operations, after edge and stacked): tilted
                 * edge pairs queued for pair_tilt4, the others to pair_general */
                const dem_geo *gi = &d->geo[L.pi[p]], *gj = &d->geo[L.pj[p]];
                const ij_vec3 na = gi->n, dab = v3_sub(gj->x, gi->x);
                const double hn = v3_dot(dab, na), cab = v3_dot(na, gj->n);
                const double Rs = pconst[(size_t)(p >> 2) * (4 * DEM_PC_N) + 4 * DEM_PC_RS + (p & 3)];
                if (fabs(cab) > 0.9 && v3_norm2(v3_axpy(dab, -hn, na)) >= Rs * Rs) {
                    memcpy(&tb[nt++], &qh[p], sizeof(dem_qhead));
                    if (nt == 4) {
                        lane_block(d, tb, 4, touch, pair_tilt4);
                        nt = 0;
                    }
                    continue;
                }
                if (pair_general_rec(d, L.pi[p], L.pj[p], &L.ph[p], &L.pout[p])) touch[p] |= DEM_PAIR_TOUCH;
            }
        }
    }
    if (nq) lane_block(d, qb, nq, touch, stacked_fast4);
    if (ne) lane_restn(d, eb, ne, touch);
    if (nt) lane_block(d, tb, nt, touch, pair_tilt4);
}

/* The list's pairs in its blocks of four c0 .. c1-1 (pairs 4 c0 ..
 * min(4 c1, np) - 1) */
void dem_pair_list(const dem *d, int c0, int c1)
{
    const int np = d->np, p1 = 4 * c1 < np ? 4 * c1 : np;
    dem_pair_ranges(d, 4 * c0, p1, 0, 0);
}

/* One pair: the bounding spheres, then the batch of one (the same result
 * as in any batch) */
int dem_pair_contact(const dem *d, int i, int j, ij_vec3 *hist, dem_contact_out *o)
{
    const dem_geo *gi = &d->geo[i], *gj = &d->geo[j];
    const double reach = gi->rout + gj->rout;
    if (v3_norm2(v3_sub(gj->x, gi->x)) >= reach * reach) { /* bounding spheres apart */
        *hist = v3(0, 0, 0);
        return 0; /* apart: the record is not touched (readers check the flag) */
    }
    unsigned char t = 0;
    dem_pair_rec r;
    dem_pair_contact_batch(d, 1, &i, &j, NULL, hist, &r, &t);
    if (t) {
        dem_pair_rec_get(o, &r);
        return 1;
    }
    o->touching = 0; /* (as dem_contact_apart: the rest of *o is left) */
    o->overlap = 0;
    o->e_el = o->e_t = 0;
    return 0;
}

/* ---- bed: triangles binned once in a static grid ---------------------------- */
