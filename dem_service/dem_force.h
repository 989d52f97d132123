/* The sums of a contact's samples shared by the floe-floe pairs
 * (dem_contact.c) and the fixed bodies (dem_walls.c), the forces of each
 * sample from the scene's contact law (dem_law.h): docs/model.md (part 3)
 * "Force laws". */
#ifndef DEM_FORCE_H
#define DEM_FORCE_H

#include "dem_internal.h"
#include "dem_law.h"

#include <math.h>

static inline ij_vec3 disk_closest(ij_vec3 c, ij_vec3 n, double R, ij_vec3 p)
{
    ij_vec3 d = v3_perp(v3_sub(p, c), n);
    double r2 = v3_norm2(d);
    if (r2 > R * R) d = v3_scale(d, R / sqrt(r2));
    return v3_add(c, d);
}

/* Combine samples into one contact: the law's normal force per sample
 * (elastic + damping, dem_law.h), weighted by delta_s / sum(delta); one
 * tangential spring with history and a Coulomb cap at the force-weighted
 * contact point. b may be static (mb = INF).
 *
 * One pass: with w_s = delta_s / S the sample forces are
 *   fe_s = w_s f_e(delta_s) = (delta_s f_e) / S,  fd_s = (delta_s f_d) / S
 * (linear law: kn delta_s^2 / S, cn delta_s v_s / S), and the no-tension
 * test fe_s + fd_s < 0 does not depend on S (S > 0), so the sums are taken
 * over delta f_e, delta f_d (clipped: law_w) and divided by S once at the
 * end (docs/model.md (part 3) "Force laws"). The relative
 * velocity of a's point x against b's is linear in x:
 *   v(x) = v0 + om x (x - ca),  v0 = va - vb - wb x (ca - cb),  om = wa - wb.
 * Samples that share an axis e (face contacts: n = +-e for every sample on
 * one disk, e the other disk's normal) are summed as scalars along e, and
 * their torques as (sum sig f (x - ca)) x e: one cross product per axis
 * instead of one per sample. */
typedef struct {
    const dem *d;             /* (its contact law: dem_law.h) */
    ij_vec3 v0, om;           /* relative velocity of a's point x: v0 + om x (x - ca) */
    double kn, cn;            /* the law's pair constants K = {k, c} */
    double S, dmax, e3, N, wtot; /* sums of delta, delta fe' (kn delta^3), F' = S F_s, wt'; max delta */
    ij_vec3 fe, fd, te, td;   /* sums of fe' n, fd' n and (x - ca) x (fe' n), (x - ca) x (fd' n) */
    ij_vec3 xw, nw;           /* sums of wt' (x - ca), wt' n */
    int ngen;                 /* samples added by acc_add (general normals) */
} dem_acc;

/* samples whose normal is sig e (sig = +-1) for a fixed unit axis e */
typedef struct {
    ij_vec3 e, g;             /* axis; g = e x om: the approach speed is -sig (c0 + r.g) */
    double c0;                /* v0.e */
    double fe, fd, nw;        /* sums of sig fe', sig fd', sig wt' */
    ij_vec3 te, td;           /* sums of sig fe' r, sig fd' r (r = x - ca) */
} dem_axis;

static inline __attribute__((always_inline)) void acc_init(dem_acc *A, const dem *d, ij_vec3 ca, ij_vec3 va,
                                                           ij_vec3 wa, double ma, ij_vec3 cb, ij_vec3 vb,
                                                           ij_vec3 wb, double mb, const int bstatic)
{
    const ij_vec3 zero = v3(0, 0, 0);
    A->d = d;
    double meff = isinf(mb) ? ma : ma * mb / (ma + mb);
    law_pair(d, meff, bstatic, &A->kn, &A->cn);
    if (bstatic) {
        A->v0 = va;
        A->om = wa;
    } else {
        A->v0 = v3_sub(va, v3_add(vb, v3_cross(wb, v3_sub(ca, cb))));
        A->om = v3_sub(wa, wb);
    }
    A->S = A->dmax = A->e3 = A->N = A->wtot = 0;
    A->fe = A->fd = A->te = A->td = A->xw = A->nw = zero;
    A->ngen = 0;
}

static inline __attribute__((always_inline)) void axis_init(dem_axis *X, const dem_acc *A, ij_vec3 e)
{
    const ij_vec3 zero = v3(0, 0, 0);
    X->e = e;
    X->g = v3_cross(e, A->om);
    X->c0 = v3_dot(A->v0, e);
    X->fe = X->fd = X->nw = 0;
    X->te = X->td = zero;
}

/* what every touching sample adds to the pair's sums: stored energy x 3,
 * overlap, largest overlap, normal force, and the tangential point's weight
 * wt at r (acc_add, axis_add) */
static inline __attribute__((always_inline)) void acc_sums(dem_acc *A, double fe, double F, double del, double wt,
                                                           ij_vec3 r)
{
    A->e3 += fe * del;
    A->S += del;
    if (del > A->dmax) A->dmax = del;
    A->N += F;
    A->wtot += wt;
    A->xw = v3_axpy(A->xw, wt, r);
}

/* one touching sample (del > 0) at r = x - ca with normal n (from b towards a) */
static inline __attribute__((always_inline)) void acc_add(dem_acc *A, double del, ij_vec3 r, ij_vec3 n)
{
    ij_vec3 vrel = v3_add(A->v0, v3_cross(A->om, r));
    double vapp = -v3_dot(vrel, n);
    A->ngen = 1;
    double fe, fd;
    law_w(A->d, A->kn, A->cn, del, vapp, &fe, &fd);
    /* both forces act along n at x: one lever arm r x n for both torques */
    ij_vec3 rn = v3_cross(r, n);
    A->fe = v3_axpy(A->fe, fe, n);
    A->fd = v3_axpy(A->fd, fd, n);
    A->te = v3_axpy(A->te, fe, rn);
    A->td = v3_axpy(A->td, fd, rn);
    double F = fe + fd;
    /* weights of the tangential point: the sample's force share (its
     * overlap share, tiny, when every sample is unloading at F = 0) */
    double wt = F > 0 ? F : 1e-30 * del;
    acc_sums(A, fe, F, del, wt, r);
    A->nw = v3_axpy(A->nw, wt, n);
}

/* one touching sample (del > 0) at r = x - ca with normal sig X->e */
static inline __attribute__((always_inline)) void axis_add(dem_acc *A, dem_axis *X, double del, ij_vec3 r,
                                                           double sig)
{
    double vapp = -sig * (X->c0 + v3_dot(r, X->g));
    double fe, fd;
    law_w(A->d, A->kn, A->cn, del, vapp, &fe, &fd);
    double F = fe + fd;
    double wt = F > 0 ? F : 1e-30 * del;
    double sfe = sig * fe, sfd = sig * fd;
    X->fe += sfe;
    X->fd += sfd;
    X->te = v3_axpy(X->te, sfe, r);
    X->td = v3_axpy(X->td, sfd, r);
    X->nw += sig * wt;
    acc_sums(A, fe, F, del, wt, r);
}

/* Totals of the samples -> the contact record, with the tangential spring
 * at the force-weighted point. fe ... nw, wtot: the sums (of A's samples
 * and any face or axis groups); nfb: normal when the weighted normals
 * cancel. rec: which of the record's optional fields to write
 * (DEM_REC_POINT: the contact point, for fixed bodies; DEM_REC_TB: the
 * torques on b, for floe-floe pairs). */
enum { DEM_REC_POINT = 1, DEM_REC_TB = 2 };

/* A contact found apart: its spring history is reset, and its record says
 * only that (readers look at `touching` first; the rest is left as is). */
static inline void dem_contact_apart(ij_vec3 *hist, dem_contact_out *o)
{
    *hist = v3(0, 0, 0);
    o->touching = 0;
    o->overlap = 0;
    o->e_el = o->e_t = 0;
}

/* The tangential spring of one contact (docs/model.md part 3, "Force laws"):
 * the stored spring *hist is turned into the tangent plane of n keeping its
 * length, loaded by -k_t dt v_t (k_t = kt, the law's: dem_law.h), capped at
 * cap = mu N (sliding: Coulomb);
 * the force is the spring plus the dashpot -c_t v_t, capped the same way.
 * Returns the force on a; *e_t gets the stored energy |h|^2 / (2 k_t). Used by
 * the floe-floe pairs (acc_finish_t) and every static body through
 * combine_static. The same operations are written twice more for their
 * vectors: tangential4 (dem_contact.c, the stacked and edge lanes) and
 * plane_finish (dem_walls.c, the planar bed's 4-lane form). */
static inline __attribute__((always_inline)) ij_vec3 dem_tangential(const dem *d, ij_vec3 vrel, ij_vec3 n,
                                                                    double cap, double kt, double ct,
                                                                    ij_vec3 *hist, double *e_t)
{
    const double dt = d->dt;
    ij_vec3 vt = v3_perp(vrel, n);
    ij_vec3 h = *hist;
    double hm2 = v3_norm2(h);
    ij_vec3 hp = v3_perp(h, n);
    double hpm2 = v3_norm2(hp);
    /* rotate the stored spring into the current tangent plane, keeping its length */
    h = hpm2 > 1e-300 ? v3_scale(hp, sqrt(hm2 / hpm2)) : v3(0, 0, 0);
    h = v3_axpy(h, -kt * dt, vt);
    ij_vec3 F;
    double h2 = v3_norm2(h);
    if (h2 > cap * cap) { /* sliding: Coulomb */
        h = v3_scale(h, cap / sqrt(h2));
        F = h;
    } else {
        F = v3_axpy(h, -ct, vt);
        double F2 = v3_norm2(F);
        if (F2 > cap * cap && F2 > 0) F = v3_scale(F, cap / sqrt(F2));
    }
    *hist = h;
    *e_t = kt > 0 ? 0.5 * v3_norm2(h) / kt : 0.0;
    return F;
}
/* the tangential spring of acc_finish (and the record's point, tb_t) */
static inline __attribute__((always_inline)) void acc_finish_t(const dem *d, const dem_acc *A, double iS, ij_vec3 xw,
                                                               ij_vec3 nw, double wtot, ij_vec3 ca, ij_vec3 dcab,
                                                               double mu, ij_vec3 nfb, ij_vec3 *hist,
                                                               dem_contact_out *o, const int rec)
{
    ij_vec3 n = v3_unit_or(nw, 1e-300, nfb);
    ij_vec3 ra = v3_scale(xw, 1.0 / wtot);
    if (rec & DEM_REC_POINT) o->point = v3_add(ca, ra);

    /* tangential spring at x, normal n */
    const double kt = law_kt(d, A->kn, A->dmax), ct = law_ct(d, A->cn, A->dmax);
    ij_vec3 vrel = v3_add(A->v0, v3_cross(A->om, ra));
    ij_vec3 F = dem_tangential(d, vrel, n, mu * A->N * iS, kt, ct, hist, &o->e_t);
    o->f_t = F;
    o->t_t = v3_cross(ra, F);
    if (rec & DEM_REC_TB) o->tb_t = v3_neg(v3_add(o->t_t, v3_cross(dcab, F)));
}

static inline __attribute__((always_inline)) void
acc_finish(const dem *d, const dem_acc *A, ij_vec3 fe, ij_vec3 fd, ij_vec3 te, ij_vec3 td, ij_vec3 xw, ij_vec3 nw,
           double wtot, ij_vec3 ca, ij_vec3 cb, double mu, ij_vec3 nfb, ij_vec3 *hist, dem_contact_out *o,
           const int rec)
{
    if (!(A->S > 0)) { /* apart */
        dem_contact_apart(hist, o);
        return;
    }
    const double iS = 1.0 / A->S;
    const ij_vec3 f_el = v3_scale(fe, iS), f_damp = v3_scale(fd, iS);
    const ij_vec3 t_el = v3_scale(te, iS), t_damp = v3_scale(td, iS);
    o->touching = 1;
    o->overlap = A->dmax;
    o->f_el = f_el;
    o->f_damp = f_damp;
    o->t_el = t_el;
    o->t_damp = t_damp;
    o->e_el = law_efac(d) * A->e3 * iS;
    /* torques on b about cb from -F at the same points:
     * -sum (x - cb) x F = -(sum (x - ca) x F + (ca - cb) x sum F) */
    const ij_vec3 dcab = v3_sub(ca, cb);
    if (rec & DEM_REC_TB) {
        o->tb_el = v3_neg(v3_add(t_el, v3_cross(dcab, f_el)));
        o->tb_damp = v3_neg(v3_add(t_damp, v3_cross(dcab, f_damp)));
    }
    acc_finish_t(d, A, iS, xw, nw, wtot, ca, dcab, mu, nfb, hist, o, rec);
}

/* the sums of A plus two axis groups, into acc_finish */
static inline __attribute__((always_inline)) void acc_finish_axes(const dem *d, const dem_acc *A,
                                                                  const dem_axis *X0, const dem_axis *X1,
                                                                  ij_vec3 ca, ij_vec3 cb, double mu, ij_vec3 nfb,
                                                                  ij_vec3 *hist, dem_contact_out *o)
{
    ij_vec3 fe = A->fe, fd = A->fd, te = A->te, td = A->td, nw = A->nw;
    fe = v3_axpy(v3_axpy(fe, X0->fe, X0->e), X1->fe, X1->e);
    fd = v3_axpy(v3_axpy(fd, X0->fd, X0->e), X1->fd, X1->e);
    te = v3_add(v3_add(te, v3_cross(X0->te, X0->e)), v3_cross(X1->te, X1->e));
    td = v3_add(v3_add(td, v3_cross(X0->td, X0->e)), v3_cross(X1->td, X1->e));
    nw = v3_axpy(v3_axpy(nw, X0->nw, X0->e), X1->nw, X1->e);
    acc_finish(d, A, fe, fd, te, td, A->xw, nw, A->wtot, ca, cb, mu, nfb, hist, o, DEM_REC_TB);
}

/* The body, inlined into dem_combine (any b) and combine_static (b fixed:
 * vb = wb = 0, mb = INF: bed, walls, barrier, piers). */
static inline __attribute__((always_inline)) void
combine_impl(const dem *d, int ns, const ij_vec3 *pt, const ij_vec3 *nrm, const double *gap, ij_vec3 ca,
             ij_vec3 va, ij_vec3 wa, double ma, ij_vec3 cb, ij_vec3 vb, ij_vec3 wb, double mb, double mu,
             ij_vec3 *hist, dem_contact_out *o, const int bstatic, const int rec)
{
    int any = 0;
    for (int s = 0; s < ns; s++) any |= gap[s] < 0;
    if (!any) { /* apart */
        dem_contact_apart(hist, o);
        return;
    }
    dem_acc A;
    acc_init(&A, d, ca, va, wa, ma, cb, vb, wb, mb, bstatic);
    for (int s = 0; s < ns; s++)
        if (gap[s] < 0) acc_add(&A, -gap[s], v3_sub(pt[s], ca), nrm[s]);
    acc_finish(d, &A, A.fe, A.fd, A.te, A.td, A.xw, A.nw, A.wtot, ca, cb, mu, ns > 0 ? nrm[0] : v3(0, 0, 1), hist,
               o, rec);
}

/* combine_impl for ONE touching sample of a floe-floe pair (del > 0 at
 * r = x - ca, unit normal n; floe b, finite masses; record as DEM_REC_TB).
 * With a single sample the weights are 1 and the law reduces exactly:
 * S = del, so f_el = f_e n, f_damp = f_d n (law_1; linear: kn del, cn v_app;
 * no tension: clipped to -f_el, the same test since del > 0), e_el =
 * efac f_e del (linear: kn del^2 / 2), the tangential
 * point is x itself (xw / wtot = r), its normal n (nw / |nw| = n) and its cap
 * mu (f_el + f_damp).n (mu N / S). The same force as combine_impl to
 * rounding; no sums, no divisions by S, one relative velocity for both
 * the dashpot and the tangential spring (docs/model.md part 3, "Force laws"). */
static inline __attribute__((always_inline)) void
combine_one(const dem *d, double del, ij_vec3 r, ij_vec3 n, ij_vec3 ca, ij_vec3 va, ij_vec3 wa, double ma,
            ij_vec3 cb, ij_vec3 vb, ij_vec3 wb, double mb, double mu, ij_vec3 *hist, dem_contact_out *o)
{
    double kn, cn;
    law_pair(d, ma * mb / (ma + mb), 0, &kn, &cn);
    const ij_vec3 dcab = v3_sub(ca, cb);
    const ij_vec3 v0 = v3_sub(va, v3_add(vb, v3_cross(wb, dcab)));
    const ij_vec3 vrel = v3_add(v0, v3_cross(v3_sub(wa, wb), r));
    const double vapp = -v3_dot(vrel, n);
    double fe, fd;
    law_1(d, kn, cn, del, vapp, &fe, &fd);
    const ij_vec3 rn = v3_cross(r, n);
    const ij_vec3 f_el = v3_scale(n, fe), f_damp = v3_scale(n, fd);
    const ij_vec3 t_el = v3_scale(rn, fe), t_damp = v3_scale(rn, fd);
    o->touching = 1;
    o->overlap = del;
    o->f_el = f_el;
    o->f_damp = f_damp;
    o->t_el = t_el;
    o->t_damp = t_damp;
    o->e_el = law_efac(d) * fe * del;
    o->tb_el = v3_neg(v3_add(t_el, v3_cross(dcab, f_el)));
    o->tb_damp = v3_neg(v3_add(t_damp, v3_cross(dcab, f_damp)));
    const double kt = law_kt(d, kn, del), ct = law_ct(d, cn, del);
    const ij_vec3 F = dem_tangential(d, vrel, n, mu * (fe + fd), kt, ct, hist, &o->e_t);
    o->f_t = F;
    o->t_t = v3_cross(r, F);
    o->tb_t = v3_neg(v3_add(o->t_t, v3_cross(dcab, F)));
}

/* dem_combine against a fixed body b (zero velocity, infinite mass) */
static inline void combine_static(const dem *d, int ns, const ij_vec3 *pt, const ij_vec3 *nrm,
                                  const double *gap, ij_vec3 ca, ij_vec3 va, ij_vec3 wa, double ma,
                                  ij_vec3 cb, double mu, ij_vec3 *hist, dem_contact_out *o)
{
    const ij_vec3 z = v3(0, 0, 0);
    combine_impl(d, ns, pt, nrm, gap, ca, va, wa, ma, cb, z, z, INFINITY, mu, hist, o, 1, DEM_REC_POINT);
}

#endif
