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

#include <math.h>
#include <stdlib.h>
#ifdef __AVX__
#include <immintrin.h>
#endif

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

/* 4-lane masks and shuffle indices (with dem_v4 of dem_force.h) */
typedef long long dem_m4 __attribute__((vector_size(32)));
typedef long long dem_i4 __attribute__((vector_size(32)));
#define DEM_M4B(x) ((dem_m4){(x), (x), (x), (x)})
/* lane permutations: lanes i0..i3 of a (0-3) and b (4-7) */
#ifdef __clang__
#define DEM_SHUF1(a, i0, i1, i2, i3) __builtin_shufflevector((a), (a), i0, i1, i2, i3)
#define DEM_SHUF2(a, b, i0, i1, i2, i3) __builtin_shufflevector((a), (b), i0, i1, i2, i3)
#else
#define DEM_SHUF1(a, i0, i1, i2, i3) __builtin_shuffle((a), (dem_i4){i0, i1, i2, i3})
#define DEM_SHUF2(a, b, i0, i1, i2, i3) __builtin_shuffle((a), (b), (dem_i4){i0, i1, i2, i3})
#endif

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

/* One disk of a stacked pair in its own 2-D frame (fast path): points
 * P = c0 + c p1 + s p2 (p1, p2 orthogonal, length R, in the disk's plane;
 * rim points have c^2 + s^2 = 1) lie at the height h = h0 + h1 c + h2 s
 * above the other disk's plane (along its normal ny), and project inside
 * the other disk (radius Ro) iff Q - T c - h^2 <= Ro^2 (the squared in-plane
 * distance of the projection from the other centre, for rim points). */
typedef struct {
    double h0, h1, h2, Q, T, Ro2, sgn; /* sgn: +1 disk a, -1 disk b */
} lens_side;

/* rim point (c, s) of side L: a face sample when it projects inside the
 * other disk (Q - T c - h^2 <= Ro^2 + tol) or is
 * apart by its height; returns 0 (nothing added) otherwise */
static inline __attribute__((always_inline)) int side_add(double kn, double cn, double *dmax, dem_face *F,
                                                          const lens_side *L, double c,
                                                          double s, double tol, double ssum, double hds,
                                                          const int rim0)
{
    /* rim0: the point (1, 0), whose terms in s are +-0 */
    double h = rim0 ? L->h0 + L->h1 : L->h0 + L->h1 * c + L->h2 * s, ah = fabs(h);
    if (ah >= ssum) return 1; /* apart: the distance is at least |h| */
    if (L->Q - L->T * c - h * h > (rim0 ? L->Ro2 : L->Ro2 + tol) || !(ah > 1e-12)) return 0;
    double sig = h * L->sgn > 0 ? 1.0 : -1.0;
    /* overlap midpoint (P + Q)/2 + (R2b - R2a)/2 n: offset along the axis */
    face_add(kn, cn, dmax, F, ssum - ah, sig, c, s, hds * sig - 0.5 * h, rim0);
    return 1;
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

#ifdef __AVX__
/* The stacked fast path on lane vectors (AVX: a dem_v4 is one register).
 * Without AVX (the baseline build) a dem_v4 is two SSE2 registers and the
 * lane permutations are several instructions each: the scalar fast path
 * further below (the same samples and force law) is faster there. */

/* 3-D vectors in lanes 0-2 of a dem_v4 (one register with AVX), for the
 * stacked fast path: each operation the same IEEE operations, in the same
 * order, as its ij_vec3 counterpart. Lane 3 holds a copy of z (no zero to
 * insert) and never enters lanes 0-2: the products, sums and cross products
 * are lane-wise or permute lanes 0-2 only, the dot products and stores read
 * lanes 0-2. */
static inline __attribute__((always_inline)) dem_v4 v4_of(const ij_vec3 *p)
{
    return (dem_v4){p->x, p->y, p->z, p->z};
}
static inline __attribute__((always_inline)) ij_vec3 v3_of4(dem_v4 a) { return v3(a[0], a[1], a[2]); }
static inline __attribute__((always_inline)) dem_v4 v4_bc(double x) { return (dem_v4){x, x, x, x}; }
static inline __attribute__((always_inline)) double v4_dot(dem_v4 a, dem_v4 b)
{
    const dem_v4 m = a * b;
    return (m[0] + m[1]) + m[2];
}
static inline __attribute__((always_inline)) dem_v4 v4_cross(dem_v4 a, dem_v4 b)
{
    return DEM_SHUF1(a, 1, 2, 0, 3) * DEM_SHUF1(b, 2, 0, 1, 3) - DEM_SHUF1(a, 2, 0, 1, 3) * DEM_SHUF1(b, 1, 2, 0, 3);
}
static inline __attribute__((always_inline)) void v4_store3(ij_vec3 *p, dem_v4 a)
{
    p->x = a[0];
    p->y = a[1];
    p->z = a[2];
}
/* lane-wise square root (the same correctly rounded IEEE sqrt per lane) */
static inline __attribute__((always_inline)) dem_v4 v4_sqrt(dem_v4 a)
{
    return (dem_v4)_mm256_sqrt_pd((__m256d)a);
}
/* lane k of v in every lane */
#define V4_LANE(v, k) DEM_SHUF1((v), k, k, k, k)

/* dem_tangential (dem_force.h) on lane vectors, the same operations */
static inline __attribute__((always_inline)) dem_v4 pair_tangential(const dem *d, dem_v4 vrel, dem_v4 n, double cap,
                                                                    double ct, ij_vec3 *hist, double *e_t)
{
    const double kt = d->P.kn * d->P.kt_ratio, dt = d->dt;
    const dem_v4 vt = vrel - v4_bc(v4_dot(vrel, n)) * n;
    dem_v4 h = v4_of(hist);
    const double hm2 = v4_dot(h, h);
    const dem_v4 hp = h - v4_bc(v4_dot(h, n)) * n;
    const double hpm2 = v4_dot(hp, hp);
    /* rotate the stored spring into the current tangent plane, keeping its length */
    h = hpm2 > 1e-300 ? hp * v4_bc(sqrt(hm2 / hpm2)) : v4_bc(0.0);
    h = h + v4_bc(-kt * dt) * vt;
    dem_v4 F;
    const double h2 = v4_dot(h, h);
    if (h2 > cap * cap) { /* sliding: Coulomb */
        h = h * v4_bc(cap / sqrt(h2));
        F = h;
    } else {
        F = h + v4_bc(-ct) * vt;
        const double F2 = v4_dot(F, F);
        if (F2 > cap * cap && F2 > 0) F = F * v4_bc(cap / sqrt(F2));
    }
    v4_store3(hist, h);
    *e_t = kt > 0 ? 0.5 * v4_dot(h, h) / kt : 0.0;
    return F;
}

/* A sample of the stacked fast path whose point P = c0 + c p1 + s p2 (on
 * a when ona, else on b; c0 its centre) projects outside the other disk
 * (rare): against its nearest rim point of the other disk, or (refine: the
 * rim points nearest the other plane) the closest pair by projections from
 * there, into G. Not inlined, so that the fast path keeps its registers. */
static __attribute__((noinline)) void stacked_rare(const dem *d, int i, int j, gen_buf *G, int ona, int refine,
                                                   const dem_v4 *p1, const dem_v4 *p2, double c, double s)
{
    const dem_geo *gi = &d->geo[i], *gj = &d->geo[j];
    const ij_vec3 ca = gi->x, cb = gj->x, na = gi->n, nb = gj->n, dab = v3_sub(cb, ca);
    const double Ra = gi->r1, Rb = gj->r1, ssum = gi->r2 + gj->r2, hds = 0.5 * (gj->r2 - gi->r2);
    const ij_vec3 P = v3_axpy(v3_axpy(ona ? ca : cb, c, v3_of4(*p1)), s, v3_of4(*p2));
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

/* The sums of the general samples in G (rare) for the fast path: v = fe,
 * fd, nw, te, td, xw; sc = S, e3, N, wtot, dmax (dem_acc). Not inlined. */
static __attribute__((noinline)) void stacked_gen_sums(const dem *d, int i, int j, const gen_buf *G, dem_v4 v[6],
                                                       double sc[5])
{
    const dem_geo *gi = &d->geo[i], *gj = &d->geo[j];
    dem_acc A;
    acc_init(&A, d, gi->x, d->v[i], d->ww[i], gi->mass, gj->x, d->v[j], d->ww[j], gj->mass, 0);
    for (int k = 0; k < G->n; k++) acc_add(&A, G->del[k], G->r[k], G->nrm[k]);
    v[0] = v4_of(&A.fe);
    v[1] = v4_of(&A.fd);
    v[2] = v4_of(&A.nw);
    v[3] = v4_of(&A.te);
    v[4] = v4_of(&A.td);
    v[5] = v4_of(&A.xw);
    sc[0] = A.S;
    sc[1] = A.e3;
    sc[2] = A.N;
    sc[3] = A.wtot;
    sc[4] = A.dmax;
}

/* The stacked fast path (the common pair in a jam: near-parallel floes whose
 * projections overlap, |na.nb| > 0.9), each disk in its own 2-D frame: p1
 * towards the other centre, p2 = n x p1 (docs/model.md (part 3) "Stacked
 * floes"). A function of its own (not inlined into dem_pair_contact), so
 * that the entry, which rejects half the pairs it sees, keeps few values
 * live; the other stacked cases go on to pair_general. dab = cb - ca,
 * D2 = |dab|^2, hn = dab.na, cab = na.nb (from the entry). The 3-D vectors
 * are lane vectors (x, y, z, z), the sums of the force law the face sums of
 * dem_force.h folded straight into the record. */
static __attribute__((noinline)) int stacked_fast(const dem *d, int i, int j, double dx, double dy, double dz,
                                                  double D2, double hn, double cab, ij_vec3 *hist,
                                                  dem_contact_out *o)
{
    const dem_geo *gi = &d->geo[i], *gj = &d->geo[j];
    const dem_v4 dab = {dx, dy, dz, dz}, na = v4_of(&gi->n), nb = v4_of(&gj->n);
    const double Ra = gi->r1, Rb = gj->r1;
    /* centre offsets in each plane: dab = hn na + uA = hnb nb + uB */
    const double hnb = v4_dot(dab, nb);
    const dem_v4 uA = dab - v4_bc(hn) * na, uB = dab - v4_bc(hnb) * nb;
    const double um2 = v4_dot(uA, uA), umb2 = v4_dot(uB, uB);
    const double dmin = fabs(Ra - Rb) + 1e-6 * Ra;
    /* the projections overlap (in a's plane), neither inside the other, the
     * centres not on one axis: else pair_general (the same tests) */
    if (!(um2 < (Ra + Rb) * (Ra + Rb) && um2 > dmin * dmin && umb2 > 1e-12 * Rb * Rb))
        return pair_general(d, i, j, hist, o);
    const double sa = gi->r2, sb = gj->r2, ssum = sa + sb, hds = 0.5 * (sb - sa);
    const double um = sqrt(um2), umb = sqrt(umb2);
    const dem_v4 p1a = uA * v4_bc(Ra / um), p2a = v4_cross(na, p1a);
    const dem_v4 p1b = uB * v4_bc(-Rb / umb), p2b = v4_cross(nb, p1b);
    lens_side LA, LB;
    LA.h0 = -hnb;
    LA.h1 = v4_dot(p1a, nb);
    LA.h2 = v4_dot(p2a, nb);
    LA.Q = D2 + Ra * Ra;
    LA.T = 2 * Ra * um;
    LA.Ro2 = Rb * Rb;
    LA.sgn = 1.0;
    LB.h0 = hn;
    LB.h1 = v4_dot(p1b, na);
    LB.h2 = v4_dot(p2b, na);
    LB.Q = D2 + Rb * Rb;
    LB.T = 2 * Rb * umb;
    LB.Ro2 = Ra * Ra;
    LB.sgn = -1.0;
    /* the force law: relative velocity v0 + om x (x - ca) of a's point x,
     * v0 = va - vb + wb x dab, om = wa - wb; damping c_n */
    const double kn = d->P.kn, cn = 2.0 * d->zeta * sqrt(gi->mass * gj->mass / (gi->mass + gj->mass) * kn);
    const dem_v4 wb = v4_of(&d->ww[j]), om = v4_of(&d->ww[i]) - wb;
    const dem_v4 v0 = (v4_of(&d->v[i]) - v4_of(&d->v[j])) + v4_cross(wb, dab);
    double dmax = 0;
    gen_buf G;
    G.n = 0;
    dem_face FA, FB; /* samples on a (normal +-nb), on b (normal +-na) */
    {
        const dem_v4 gb = v4_cross(nb, om), ga = v4_cross(na, om);
        face_init(&FA, v4_dot(v0, nb), v4_dot(p1a, gb), v4_dot(p2a, gb));
        face_init(&FB, v4_dot(v0, na) + v4_dot(dab, ga), v4_dot(p1b, ga), v4_dot(p2b, ga));
    }
    /* tilted by more than ~2.9 deg: each rim point nearest the other plane,
     * direction -+(h1, h2); projecting inside the other disk it is the
     * closest pair (a fixed point of the projections), else refined */
    if (1.0 - cab * cab > 0.0025) {
        double ih = (LA.h0 > 0 ? -1.0 : 1.0) / sqrt(LA.h1 * LA.h1 + LA.h2 * LA.h2);
        double c = LA.h1 * ih, sn = LA.h2 * ih;
        if (!side_add(kn, cn, &dmax, &FA, &LA, c, sn, 0.0, ssum, hds, 0))
            stacked_rare(d, i, j, &G, 1, 1, &p1a, &p2a, c, sn);
        ih = (LB.h0 > 0 ? -1.0 : 1.0) / sqrt(LB.h1 * LB.h1 + LB.h2 * LB.h2);
        c = LB.h1 * ih;
        sn = LB.h2 * ih;
        if (!side_add(kn, cn, &dmax, &FB, &LB, c, sn, 0.0, ssum, hds, 0))
            stacked_rare(d, i, j, &G, 0, 1, &p1b, &p2b, c, sn);
    }
    /* the two corners of the face region: where a's rim crosses the
     * cylinder over b's rim, res(c) = Q - T c - h(c, s)^2 - Rb^2 = 0 with
     * s = +-sqrt(1 - c^2) (res: squared in-plane distance of the projection
     * from cb, minus Rb^2), by Newton's method in c from the crossing at the
     * centre height h0 (one start for both corners: the same c, s of either
     * sign). Converged (|res| < 1e-9 m^2) the projection is off b's rim by at
     * most 5e-10 / Rb m and the point is taken as on it: the distance |h| is
     * then exact to (5e-10 / Rb)^2 / (2 |h|) (~1e-18 m); not converged in 8
     * steps (no crossing: c stays clamped at +-1): that rim point, tested
     * exactly */
    /* Both corners at once, in lanes 1 and 2 of the sample vectors below
     * (lanes 0 and 3: the rim points (1, 0), fixed): each lane the same
     * IEEE operations as the scalar iteration, a converged lane frozen */
    dem_v4 C, Sv, TOL = DEM_B4(0.0);
    {
        const double iT = 1.0 / LA.T, QR = LA.Q - LA.Ro2;
        double c00 = (QR - LA.h0 * LA.h0) * iT;
        c00 = c00 > 1.0 ? 1.0 : (c00 < -1.0 ? -1.0 : c00); /* on a's rim */
        const double s00 = sqrt(1.0 - c00 * c00);
        const dem_v4 sgs = {0.0, -1.0, 1.0, 0.0}, h0 = DEM_B4(LA.h0), h1 = DEM_B4(LA.h1), h2 = DEM_B4(LA.h2);
        const dem_v4 qr = DEM_B4(QR), tt = DEM_B4(LA.T), one = DEM_B4(1.0);
        const dem_m4 absm = DEM_M4B(0x7fffffffffffffffLL);
        C = (dem_v4){1.0, c00, c00, 1.0};
        Sv = (dem_v4){0.0, -s00, s00, 0.0};
        dem_m4 act = {0, -1, -1, 0}; /* lanes still iterating */
        for (int it = 0;; it++) {
            if (it) {
                const dem_m4 hi = C > one, lo = C < -one;
                const dem_v4 cl = (dem_v4)(((dem_m4)one & hi) | ((dem_m4)(-one) & lo) | ((dem_m4)C & ~(hi | lo)));
                const dem_v4 sl = sgs * v4_sqrt(one - cl * cl);
                C = (dem_v4)(((dem_m4)cl & act) | ((dem_m4)C & ~act)); /* on a's rim */
                Sv = (dem_v4)(((dem_m4)sl & act) | ((dem_m4)Sv & ~act));
            }
            if (it == 8) break;
            const dem_v4 h = h0 + h1 * C + h2 * Sv;
            const dem_v4 res = qr - tt * C - h * h;
            const dem_m4 conv = act & ((dem_v4)((dem_m4)res & absm) < DEM_B4(1e-9));
            TOL = (dem_v4)((dem_m4)TOL | (conv & (dem_m4)DEM_B4(1e-9)));
            act &= ~conv;
            if (!(act[1] | act[2])) break;
            /* dh/dc = h1 - h2 c / s (s != 0) */
            const dem_m4 sok = (dem_v4)((dem_m4)Sv & absm) > DEM_B4(1e-9);
            const dem_v4 dh = (dem_v4)(((dem_m4)(h1 - h2 * C / Sv) & sok) | ((dem_m4)h1 & ~sok));
            const dem_v4 cn1 = C + res / (tt + DEM_B4(2.0) * h * dh);
            C = (dem_v4)(((dem_m4)cn1 & act) | ((dem_m4)C & ~act));
        }
    }
    /* The four samples every stacked pair has, in the lanes of one vector
     * (each lane the same IEEE operations as side_add and face_add on one
     * sample): a's rim point towards b (c, s) = (1, 0), the two corners (on
     * a), b's rim point towards a (1, 0) in b's frame. A lane is a face
     * sample when its point projects inside the other disk (or on its rim,
     * for a converged corner) and is not apart by its height; a lane that
     * projects outside and might touch goes to its nearest rim point of the
     * other disk (rare, below). */
    {
        const dem_v4 h = (dem_v4){LA.h0, LA.h0, LA.h0, LB.h0} + (dem_v4){LA.h1, LA.h1, LA.h1, LB.h1} * C +
                         (dem_v4){LA.h2, LA.h2, LA.h2, LB.h2} * Sv;
        const dem_v4 ah = (dem_v4)((dem_m4)h & DEM_M4B(0x7fffffffffffffffLL));
        const dem_v4 res = (dem_v4){LA.Q, LA.Q, LA.Q, LB.Q} - (dem_v4){LA.T, LA.T, LA.T, LB.T} * C - h * h;
        const dem_m4 apart = ah >= DEM_B4(ssum);
        const dem_m4 inside = ~(res > (dem_v4){LA.Ro2, LA.Ro2, LA.Ro2, LB.Ro2} + TOL) &
                              (ah > DEM_B4(1e-12));
        const dem_m4 on = ~apart & inside, off = ~apart & ~inside;
        /* sig: the sign of h (of -h on b), +-1 */
        const dem_v4 sig = (dem_v4)(((dem_m4)(h * (dem_v4){1.0, 1.0, 1.0, -1.0}) & DEM_M4B((long long)0x8000000000000000ULL)) |
                                    (dem_m4)DEM_B4(1.0));
        const dem_v4 del = (dem_v4)((dem_m4)(DEM_B4(ssum) - ah) & on); /* 0 in lanes not touching */
        const dem_v4 ce = DEM_B4(hds) * sig - DEM_B4(0.5) * h;
        const dem_v4 vapp = -sig * ((dem_v4){FA.k0, FA.k0, FA.k0, FB.k0} + (dem_v4){FA.g1, FA.g1, FA.g1, FB.g1} * C +
                                    (dem_v4){FA.g2, FA.g2, FA.g2, FB.g2} * Sv);
        const dem_v4 fe = DEM_B4(kn) * del * del;
        dem_v4 fd = DEM_B4(cn) * del * vapp;
        const dem_m4 tens = fe + fd < DEM_B4(0.0); /* no tension */
        fd = (dem_v4)(((dem_m4)(-fe) & tens) | ((dem_m4)fd & ~tens));
        const dem_v4 Ft = fe + fd;
        const dem_m4 pos = Ft > DEM_B4(0.0);
        const dem_v4 wt = (dem_v4)(((dem_m4)Ft & pos) | ((dem_m4)(DEM_B4(1e-30) * del) & ~pos));
        /* per-sample rows (sig fe, sig fd, wt, sig wt) and (del, fe del, Ft,
         * wt ce) by a 4 x 4 transposition; a's samples are lanes 0-2 */
        const dem_v4 sfe = sig * fe, sfd = sig * fd, swt = sig * wt, fed = fe * del, wce = wt * ce;
        dem_v4 t0 = DEM_SHUF2(sfe, sfd, 0, 4, 2, 6), t1 = DEM_SHUF2(sfe, sfd, 1, 5, 3, 7);
        dem_v4 t2 = DEM_SHUF2(wt, swt, 0, 4, 2, 6), t3 = DEM_SHUF2(wt, swt, 1, 5, 3, 7);
        const dem_v4 u0 = DEM_SHUF2(t0, t2, 0, 1, 4, 5), u1 = DEM_SHUF2(t1, t3, 0, 1, 4, 5);
        const dem_v4 u2 = DEM_SHUF2(t0, t2, 2, 3, 6, 7), u3 = DEM_SHUF2(t1, t3, 2, 3, 6, 7);
        FA.s0 += u0 + u1 + u2;
        FA.sc += u0 + u1 * V4_LANE(C, 1) + u2 * V4_LANE(C, 2);
        FA.ss += u1 * V4_LANE(Sv, 1) + u2 * V4_LANE(Sv, 2);
        FB.s0 += u3;
        FB.sc += u3;
        t0 = DEM_SHUF2(del, fed, 0, 4, 2, 6);
        t1 = DEM_SHUF2(del, fed, 1, 5, 3, 7);
        t2 = DEM_SHUF2(Ft, wce, 0, 4, 2, 6);
        t3 = DEM_SHUF2(Ft, wce, 1, 5, 3, 7);
        const dem_v4 a012 = DEM_SHUF2(t0, t2, 0, 1, 4, 5) + DEM_SHUF2(t1, t3, 0, 1, 4, 5) + DEM_SHUF2(t0, t2, 2, 3, 6, 7);
        const dem_v4 a3 = DEM_SHUF2(t1, t3, 2, 3, 6, 7);
        FA.a += a012; /* lane 3: a's wt ce (lanes 0-2 of the faces are summed) */
        FB.a += a3;
        const dem_v4 m = DEM_SHUF1(del, 2, 3, 0, 1);
        const dem_m4 gt = m > del;
        const dem_v4 mx = (dem_v4)(((dem_m4)m & gt) | ((dem_m4)del & ~gt));
        const double dm = mx[0] > mx[1] ? mx[0] : mx[1];
        if (dm > dmax) dmax = dm;
        /* lanes projecting outside the other disk (rare) */
        dem_m4 any = off | DEM_SHUF1(off, 2, 3, 0, 1);
        if (any[0] | any[1]) {
            for (int q = 0; q < 3; q++)
                if (off[q]) stacked_rare(d, i, j, &G, 1, 0, &p1a, &p2a, C[q], Sv[q]);
            if (off[3]) stacked_rare(d, i, j, &G, 0, 0, &p1b, &p2b, 1.0, 0.0);
        }
    }
    /* The face sums into the record (the sums of faces_fold, in lane
     * vectors per family): forces along the axes, torques
     * sum sig f (x - ca) x e = sc (p1 x e) + ss (p2 x e) (+ s0 (dab x na) on
     * b), the force-weighted point and normal */
    double S = FA.a[0] + FB.a[0], e3 = FA.a[1] + FB.a[1], N = FA.a[2] + FB.a[2], wtot = FA.s0[2] + FB.s0[2];
    const dem_v4 XA1 = v4_cross(p1a, nb), XA2 = v4_cross(p2a, nb);
    const dem_v4 XB1 = v4_cross(p1b, na), XB2 = v4_cross(p2b, na), XD = v4_cross(dab, na);
    dem_v4 Fel = V4_LANE(FA.s0, 0) * nb + V4_LANE(FB.s0, 0) * na;
    dem_v4 Fd = V4_LANE(FA.s0, 1) * nb + V4_LANE(FB.s0, 1) * na;
    dem_v4 nw = V4_LANE(FA.s0, 3) * nb + V4_LANE(FB.s0, 3) * na;
    dem_v4 Tel = V4_LANE(FA.sc, 0) * XA1 + V4_LANE(FA.ss, 0) * XA2 +
                 (V4_LANE(FB.sc, 0) * XB1 + V4_LANE(FB.ss, 0) * XB2 + V4_LANE(FB.s0, 0) * XD);
    dem_v4 Td = V4_LANE(FA.sc, 1) * XA1 + V4_LANE(FA.ss, 1) * XA2 +
                (V4_LANE(FB.sc, 1) * XB1 + V4_LANE(FB.ss, 1) * XB2 + V4_LANE(FB.s0, 1) * XD);
    dem_v4 xw = V4_LANE(FA.sc, 2) * p1a + V4_LANE(FA.ss, 2) * p2a + v4_bc(FA.a[3]) * nb +
                (V4_LANE(FB.sc, 2) * p1b + V4_LANE(FB.ss, 2) * p2b + V4_LANE(FB.s0, 2) * dab + v4_bc(FB.a[3]) * na);
    if (G.n) { /* samples with general normals (rare) */
        dem_v4 gv[6];
        double gs[5];
        stacked_gen_sums(d, i, j, &G, gv, gs);
        S += gs[0];
        e3 += gs[1];
        N += gs[2];
        wtot += gs[3];
        if (gs[4] > dmax) dmax = gs[4];
        Fel += gv[0];
        Fd += gv[1];
        nw += gv[2];
        Tel += gv[3];
        Td += gv[4];
        xw += gv[5];
    }
    if (!(S > 0)) { /* apart */
        dem_contact_apart(hist, o);
        return 0;
    }
    const double iS = 1.0 / S;
    Fel *= v4_bc(iS);
    Fd *= v4_bc(iS);
    Tel *= v4_bc(iS);
    Td *= v4_bc(iS);
    /* tangential spring at the force-weighted point, normal nw / |nw| (the
     * normal of b's face when the weighted normals cancel) */
    const double nwm = sqrt(v4_dot(nw, nw));
    const dem_v4 n = nwm > 1e-300 ? nw * v4_bc(1.0 / nwm) : nb * v4_bc(hnb > 0 ? -1.0 : 1.0);
    const dem_v4 ra = xw * v4_bc(1.0 / wtot);
    const dem_v4 vrel = v0 + v4_cross(om, ra);
    const dem_v4 Ft = pair_tangential(d, vrel, n, d->P.mu_ice * N * iS, cn * d->sqrt_kt_ratio, hist, &o->e_t);
    const dem_v4 Tt = v4_cross(ra, Ft);
    /* the record: forces on a, torques on a about ca and on b about cb,
     * t_b = -(t + (ca - cb) x f) = dab x f - t for each family */
    v4_store3(&o->f_el, Fel);
    v4_store3(&o->f_damp, Fd);
    v4_store3(&o->f_t, Ft);
    v4_store3(&o->t_el, Tel);
    v4_store3(&o->t_damp, Td);
    v4_store3(&o->t_t, Tt);
    v4_store3(&o->tb_el, v4_cross(dab, Fel) - Tel);
    v4_store3(&o->tb_damp, v4_cross(dab, Fd) - Td);
    v4_store3(&o->tb_t, v4_cross(dab, Ft) - Tt);
    o->e_el = 0.5 * e3 * iS;
    o->overlap = dmax;
    o->touching = 1;
    return 1;
}

#else /* !__AVX__ */

/* The stacked fast path without AVX: the same samples and sums as the
 * lane version above, one sample at a time (side_add, face_add), the faces
 * folded by faces_fold and written by acc_finish_faces (dem_force.h). */
static __attribute__((noinline)) int stacked_fast(const dem *d, int i, int j, double dx, double dy, double dz,
                                                  double D2, double hn, double cab, ij_vec3 *hist,
                                                  dem_contact_out *o)
{
    const dem_geo *gi = &d->geo[i], *gj = &d->geo[j];
    const ij_vec3 dab = v3(dx, dy, dz), na = gi->n, nb = gj->n;
    const double Ra = gi->r1, Rb = gj->r1;
    /* centre offsets in each plane: dab = hn na + uA = hnb nb + uB */
    const double hnb = v3_dot(dab, nb);
    const ij_vec3 uA = v3_axpy(dab, -hn, na), uB = v3_axpy(dab, -hnb, nb);
    const double um2 = v3_norm2(uA), umb2 = v3_norm2(uB);
    const double dmin = fabs(Ra - Rb) + 1e-6 * Ra;
    /* the projections overlap (in a's plane), neither inside the other, the
     * centres not on one axis: else pair_general (the same tests) */
    if (!(um2 < (Ra + Rb) * (Ra + Rb) && um2 > dmin * dmin && umb2 > 1e-12 * Rb * Rb))
        return pair_general(d, i, j, hist, o);
    const double sa = gi->r2, sb = gj->r2, ssum = sa + sb, hds = 0.5 * (sb - sa);
    const double um = sqrt(um2), umb = sqrt(umb2);
    const ij_vec3 p1a = v3_scale(uA, Ra / um), p2a = v3_cross(na, p1a);
    const ij_vec3 p1b = v3_scale(uB, -Rb / umb), p2b = v3_cross(nb, p1b);
    lens_side LA, LB;
    LA.h0 = -hnb;
    LA.h1 = v3_dot(p1a, nb);
    LA.h2 = v3_dot(p2a, nb);
    LA.Q = D2 + Ra * Ra;
    LA.T = 2 * Ra * um;
    LA.Ro2 = Rb * Rb;
    LA.sgn = 1.0;
    LB.h0 = hn;
    LB.h1 = v3_dot(p1b, na);
    LB.h2 = v3_dot(p2b, na);
    LB.Q = D2 + Rb * Rb;
    LB.T = 2 * Rb * umb;
    LB.Ro2 = Ra * Ra;
    LB.sgn = -1.0;
    /* the sums of the force law: only the scalars and the relative velocity
     * v0 + om x (x - ca), v0 = va - vb + wb x dab, om = wa - wb; the vector
     * sums of general samples are set up only when there are some */
    dem_acc A;
    {
        const double ma = gi->mass, mb = gj->mass;
        const ij_vec3 wb = d->ww[j];
        A.kn = d->P.kn;
        A.cn = 2.0 * d->zeta * sqrt(ma * mb / (ma + mb) * A.kn);
        A.v0 = v3_add(v3_sub(d->v[i], d->v[j]), v3_cross(wb, dab));
        A.om = v3_sub(d->ww[i], wb);
        A.S = A.dmax = A.e3 = A.N = A.wtot = 0;
    }
    gen_buf G;
    G.n = 0;
    dem_face FA, FB; /* samples on a (normal +-nb), on b (normal +-na) */
    {
        ij_vec3 gb = v3_cross(nb, A.om), ga = v3_cross(na, A.om);
        face_init(&FA, v3_dot(A.v0, nb), v3_dot(p1a, gb), v3_dot(p2a, gb));
        face_init(&FB, v3_dot(A.v0, na) + v3_dot(dab, ga), v3_dot(p1b, ga), v3_dot(p2b, ga));
    }
    /* each rim point towards the other centre */
    if (!side_add(A.kn, A.cn, &A.dmax, &FA, &LA, 1.0, 0.0, 0.0, ssum, hds, 1))
        rim_buf(&G, v3_add(gi->x, p1a), gj->x, nb, Rb, 1.0, gi->x, ssum, hds, dab, nb);
    if (!side_add(A.kn, A.cn, &A.dmax, &FB, &LB, 1.0, 0.0, 0.0, ssum, hds, 1))
        rim_buf(&G, v3_add(gj->x, p1b), gi->x, na, Ra, -1.0, gi->x, ssum, hds, dab, nb);
    /* tilted by more than ~2.9 deg: each rim point nearest the other plane,
     * direction -+(h1, h2); projecting inside the other disk it is the
     * closest pair (a fixed point of the projections), else refined */
    if (1.0 - cab * cab > 0.0025) {
        const ij_vec3 ca = gi->x, cb = gj->x;
        double ih = (LA.h0 > 0 ? -1.0 : 1.0) / sqrt(LA.h1 * LA.h1 + LA.h2 * LA.h2);
        double c = LA.h1 * ih, sn = LA.h2 * ih;
        if (!side_add(A.kn, A.cn, &A.dmax, &FA, &LA, c, sn, 0.0, ssum, hds, 0)) {
            ij_vec3 pa = v3_axpy(v3_axpy(ca, c, p1a), sn, p2a), pb = disk_closest(cb, nb, Rb, pa);
            refine_pair(ca, na, Ra, cb, nb, Rb, DEM_PROJ_ITERS, &pa, &pb);
            pair_add_to(NULL, &G, pa, pb, ca, ssum, hds, dab, nb);
        }
        ih = (LB.h0 > 0 ? -1.0 : 1.0) / sqrt(LB.h1 * LB.h1 + LB.h2 * LB.h2);
        c = LB.h1 * ih;
        sn = LB.h2 * ih;
        if (!side_add(A.kn, A.cn, &A.dmax, &FB, &LB, c, sn, 0.0, ssum, hds, 0)) {
            ij_vec3 pb = v3_axpy(v3_axpy(cb, c, p1b), sn, p2b), pa = disk_closest(ca, na, Ra, pb);
            refine_pair(ca, na, Ra, cb, nb, Rb, DEM_PROJ_ITERS, &pa, &pb);
            pair_add_to(NULL, &G, pa, pb, ca, ssum, hds, dab, nb);
        }
    }
    /* the two corners of the face region: where a's rim crosses the
     * cylinder over b's rim, res(c) = Q - T c - h(c, s)^2 - Rb^2 = 0 with
     * s = +-sqrt(1 - c^2) (res: squared in-plane distance of the projection
     * from cb, minus Rb^2), by Newton's method in c from the crossing at the
     * centre height h0 (one start for both corners: the same c, s of either
     * sign). Converged (|res| < 1e-9 m^2) the projection is off b's rim by at
     * most 5e-10 / Rb m and the point is taken as on it: the distance |h| is
     * then exact to (5e-10 / Rb)^2 / (2 |h|) (~1e-18 m); not converged in 8
     * steps (no crossing: c stays clamped at +-1): that rim point, tested
     * exactly */
    {
        const double iT = 1.0 / LA.T, QR = LA.Q - LA.Ro2;
        double c00 = (QR - LA.h0 * LA.h0) * iT;
        c00 = c00 > 1.0 ? 1.0 : (c00 < -1.0 ? -1.0 : c00); /* on a's rim */
        const double s00 = sqrt(1.0 - c00 * c00);
        for (int sgs = -1; sgs <= 1; sgs += 2) {
            double c = c00, sn = sgs * s00, tol = 0.0;
            for (int it = 0;; it++) {
                if (it) {
                    c = c > 1.0 ? 1.0 : (c < -1.0 ? -1.0 : c); /* on a's rim */
                    sn = sgs * sqrt(1.0 - c * c);
                }
                if (it == 8) break;
                double h = LA.h0 + LA.h1 * c + LA.h2 * sn;
                double res = QR - LA.T * c - h * h;
                if (fabs(res) < 1e-9) {
                    tol = 1e-9;
                    break;
                }
                /* dh/dc = h1 - h2 c / s (s != 0) */
                double dh = fabs(sn) > 1e-9 ? LA.h1 - LA.h2 * c / sn : LA.h1;
                c += res / (LA.T + 2.0 * h * dh);
            }
            if (!side_add(A.kn, A.cn, &A.dmax, &FA, &LA, c, sn, tol, ssum, hds, 0))
                rim_buf(&G, v3_axpy(v3_axpy(gi->x, c, p1a), sn, p2a), gj->x, nb, Rb, 1.0, gi->x, ssum, hds, dab,
                        nb);
        }
    }
    dem_v4 F[3], T[3];
    ij_vec3 xw;
    double wtot = 0;
    faces_fold(&A, &FA, nb, p1a, p2a, &FB, na, p1b, p2b, dab, F, T, &xw, &wtot);
    if (G.n) { /* samples with general normals (rare) */
        const ij_vec3 zero = v3(0, 0, 0);
        A.wtot = 0;
        A.fe = A.fd = A.te = A.td = A.xw = A.nw = zero;
        for (int k = 0; k < G.n; k++) acc_add(&A, G.del[k], G.r[k], G.nrm[k]);
        wtot += A.wtot;
        xw = v3_add(xw, A.xw);
        F[0] += (dem_v4){A.fe.x, A.fd.x, 0, A.nw.x};
        F[1] += (dem_v4){A.fe.y, A.fd.y, 0, A.nw.y};
        F[2] += (dem_v4){A.fe.z, A.fd.z, 0, A.nw.z};
        T[0] += (dem_v4){A.te.x, A.td.x, 0, 0};
        T[1] += (dem_v4){A.te.y, A.td.y, 0, 0};
        T[2] += (dem_v4){A.te.z, A.td.z, 0, 0};
    }
    acc_finish_faces(d, &A, F, T, xw, wtot, dab, d->P.mu_ice, v3_scale(nb, hnb > 0 ? -1.0 : 1.0), hist, o);
    return o->touching;
}
#endif /* __AVX__ */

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
             * otherwise it is refined as before. */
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
         * point towards B's centre, where edge-to-edge contacts already are.
         * At the closest pair the force k delta n is the exact gradient of the
         * contact energy (envelope theorem), so the contact is conservative;
         * a rim point only "towards the other centre" is not, once floes tilt
         * or raft (this was the dominant energy-balance error). */
        ij_vec3 pa[DEM_MAXS], pb[DEM_MAXS];
        ij_vec3 u = v3_perp(dab, na);
        double um = v3_norm(u);
        pa[0] = um > 1e-9 * Ra ? v3_axpy(ca, Ra / um, u) : ca;
        pb[0] = disk_closest(cb, nb, Rb, pa[0]);
        refine_pair(ca, na, Ra, cb, nb, Rb, DEM_PROJ_ITERS, &pa[0], &pb[0]);
        ns = 1;
        double gap0 = v3_norm(v3_sub(pa[0], pb[0])) - ssum;
        /* Apart: the refined pair bounds the distance from above and is the
         * minimum once converged (or after DEM_PROJ_ITERS, as before) */
        if (gap0 > 0) {
            *hist = v3(0, 0, 0); /* apart: no further samples needed */
            return 0;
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

/* Floe-floe: core disk to core disk minus (R2a + R2b), sampled (see top).
 * Returns o->touching; pairs found apart before the force law leave *o as it
 * was (only the flag returned and *hist = 0 are written: most listed pairs
 * are apart, and their 270-byte records then stay out of the cache). */
int dem_pair_contact(const dem *d, int i, int j, ij_vec3 *hist, dem_contact_out *o)
{
    const dem_geo *gi = &d->geo[i], *gj = &d->geo[j];
    const ij_vec3 na = gi->n, nb = gj->n, dab = v3_sub(gj->x, gi->x);
    const double reach = gi->rout + gj->rout, D2 = v3_norm2(dab);
    if (D2 >= reach * reach) { /* bounding spheres apart */
        *hist = v3(0, 0, 0);
        return 0; /* apart: the record is not touched (readers check the flag) */
    }
    /* Pairs that pass the sphere test but are apart by an exact lower bound
     * of the core-disk distance (dem_disk_dist2_lower): the projections
     * below would reach the same verdict, at several times the cost. In the
     * jam this rejects half the pairs that pass the sphere test (floes a
     * layer apart, in-layer neighbours just out of reach). The 1e-9 margin
     * (far above round-off) leaves borderline pairs to the full test. */
    const double ssum = gi->r2 + gj->r2;
    if (dem_disk_dist2_lower(dab, na, nb, gi->r1, gj->r1) > ssum * ssum * (1.0 + 1e-9)) {
        *hist = v3(0, 0, 0);
        return 0; /* apart: the record is not touched (readers check the flag) */
    }
    /* the same dot products as in the bound (the compiler shares them) */
    const double hn = v3_dot(dab, na), cab = v3_dot(na, nb);
    if (fabs(cab) > 0.9) return stacked_fast(d, i, j, dab.x, dab.y, dab.z, D2, hn, cab, hist, o);
    return pair_general(d, i, j, hist, o);
}

/* ---- bed: triangles binned once in a static grid ---------------------------- */
