/* The floe pass (docs/model.md part 3): each floe's forces gathered from
 * its pair records (CSR order), bed, walls, piers and water, then the
 * integration: v += F/m dt, x += v dt, the implicit-midpoint Euler equations
 * in the body frame and q <- q exp(w dt); one floe a call or four floes a
 * call, one a lane, with the same operations per lane. */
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
#include "ij_seepage.h"

/* ---- the step ---------------------------------------------------------------- */

/* The water at floe i's centre and what the pair loop's exposure test needs
 * of it (rel, c2r2 in dem_geo); after the floe moves or the flow changes. */
static void floe_water(dem *d, int i)
{
    if (d->held[i] & DEM_ASLEEP) return; /* (its water is frozen: dem_sleep.c) */
    dem_water *w = &d->wat[i];
    dem_water_at(d, d->x[i].x, &w->H, &w->U, &w->vp, &w->S, &w->sh);
    dem_geo *g = &d->geo[i];
    g->rel = v3_sub(d->v[i], v3(w->U, 0, 0)); /* the water comes from direction rel */
    double relm2 = v3_norm2(g->rel);
    g->c2r2 = relm2 > 1e-18 ? d->shadow_cos * d->shadow_cos * relm2 : INFINITY; /* |rel| > 1e-9 m/s */
}

void dem_floe_water(dem *d, int i) { floe_water(d, i); }

/* The pair records' forces (f_el, f_damp, f_t) and torques (t_el, t_damp,
 * t_t; tb_el, tb_damp, tb_t) are each 9 consecutive doubles: the gather
 * sums them as two 4-lane vectors and a scalar (the same additions, in the
 * same order, as per vec3). */
_Static_assert(offsetof(dem_pair_rec, f_damp) == offsetof(dem_pair_rec, f_el) + 3 * sizeof(double) &&
                   offsetof(dem_pair_rec, f_t) == offsetof(dem_pair_rec, f_el) + 6 * sizeof(double) &&
                   offsetof(dem_pair_rec, t_damp) == offsetof(dem_pair_rec, t_el) + 3 * sizeof(double) &&
                   offsetof(dem_pair_rec, t_t) == offsetof(dem_pair_rec, t_el) + 6 * sizeof(double) &&
                   offsetof(dem_pair_rec, tb_damp) == offsetof(dem_pair_rec, tb_el) + 3 * sizeof(double) &&
                   offsetof(dem_pair_rec, tb_t) == offsetof(dem_pair_rec, tb_el) + 6 * sizeof(double),
               "dem_pair_rec: force and torque triples must be consecutive");


/* The forces on floe i into a: its pair records (in the order of its
 * CSR list), bed, walls, piers, water. Returns the number of touching
 * pairs with i as first floe (each touching pair is counted by one floe).
 * Inlined into the pass (a call would cost 34 instructions a floe-step in
 * stack realignment and spills). The records' halves of the stored energies
 * are summed whole and halved once (the same bits: halving is exact). */
_Static_assert(sizeof(dem_pair_rec) % sizeof(double) == 0 && offsetof(dem_pair_rec, e_t) ==
                   offsetof(dem_pair_rec, e_el) + sizeof(double),
               "dem_pair_rec: doubles, e_el and e_t consecutive");
_Static_assert(sizeof(dem_water) == 5 * sizeof(double) && offsetof(dem_water, U) == sizeof(double) &&
                   offsetof(dem_water, vp) == 2 * sizeof(double) && offsetof(dem_water, S) == 3 * sizeof(double) &&
                   offsetof(dem_water, sh) == 4 * sizeof(double),
               "dem_water: H, U, vp, S, sh as 5 consecutive doubles, as water0");
static inline __attribute__((always_inline)) int gather_floe(dem *d, int i, dem_floe_acc *a)
{
    int touch = 0;
    /* (the exposure flag d->exposed[i] is set in the pair loop of dem_step) */
    const int k0 = d->adj_start[i], k1 = d->adj_start[i + 1];
    const dem_v4 z4 = DEM_B4(0.0);
    dem_v4 f0 = z4, f1 = z4, t0 = z4, t1 = z4; /* (fe, fd.x), (fd.yz, ft.xy); (te, td.x), (td.yz, tt.xy) */
    double f8 = 0, t8 = 0, ovl = 0;           /* ft.z, tt.z */
    dem_v2 e2 = {0, 0};                       /* e_el, e_t */
    /* (dem_pair_rec: i second floe reads doubles TB .. O, 0 .. 20, the
     * record's cache lines 0-2; first floe F .. T + 8, 9 .. 29, lines 1-3) */
    enum { F = DEM_PR_AT(f_el), T = DEM_PR_AT(t_el), TB = DEM_PR_AT(tb_el), E = DEM_PR_AT(e_el) };
    enum { O = DEM_PR_AT(overlap) };
    /* one touching record: entry with record r (i second floe: minus the
     * force, the torque on b; first floe: the force, the torque on a) */
#define GATHER_REC(r, SGN, TOFF)                                                                   \
    do {                                                                                           \
        const double *o_ = (r);                                                                    \
        f0 SGN## = v4_load(o_ + F);                                                                \
        f1 SGN## = v4_load(o_ + F + 4);                                                            \
        f8 SGN## = o_[F + 8];                                                                      \
        t0 += v4_load(o_ + (TOFF));                                                                \
        t1 += v4_load(o_ + (TOFF) + 4);                                                            \
        t8 += o_[(TOFF) + 8];                                                                      \
        e2 += v2_load(o_ + E);                                                                     \
        ovl = ovl > o_[O] ? ovl : o_[O]; /* (one instruction; a NaN overlap: NaN until the next) */ \
    } while (0)
    /* 16 list entries at a time (most floes' whole list): their touch
     * flags and, of the touching ones, which have i as first floe
     * (dem_list16). i's list holds its pairs as second floe (first floe
     * k < i, so smaller p) before those as first floe, each in ascending p:
     * in list order the touching entries are the others' (mask mt & ~mm),
     * then i's own (mm), each in bit order. The sums in list order, without
     * a branch on the side. */
    _Static_assert(DEM_PAIR_TOUCH == 1, "the touch flag is bit 0");
    const int *ad = &d->adj[k0];
    for (int nleft = k1 - k0; nleft > 0; nleft -= 16, ad += 16) { /* (entries k1 - nleft ..) */
        unsigned mt, mm;
        int pk[16];
        dem_list16(ad, nleft, d->ptouch, d->pi, i, &mt, &mm, pk);
        if (!mt) continue;
        touch += __builtin_popcount(mm);
        for (unsigned m = mt & ~mm; m; m &= m - 1) GATHER_REC(&d->pout[pk[__builtin_ctz(m)]].f_el.x - F, -, TB);
        for (unsigned m = mm; m; m &= m - 1) GATHER_REC(&d->pout[pk[__builtin_ctz(m)]].f_el.x - F, +, T);
    }
#undef GATHER_REC
    /* fe .. ft and te .. tt are 9 consecutive doubles each, as in the record */
    v4_store(&a->fe.x, f0);
    v4_store(&a->fe.x + 4, f1);
    a->ft.z = f8;
    v4_store(&a->te.x, t0);
    v4_store(&a->te.x + 4, t1);
    a->tt.z = t8;
    /* fe + fd + ft in lanes 0-2: fd = (f0[3], f1[0], f1[1]), ft = (f1[2], f1[3], f8) */
    const dem_v4 fc = (f0 + v4_win3(f0, f1)) + v4_win2(f1, (dem_v4){f8, 0.0, 0.0, 0.0});
    a->eel = 0.5 * e2[0];
    a->eelt = 0.5 * e2[1];
    a->ovl = ovl;
    ij_vec3 *fk = a->fk = &d->fk[(size_t)i * DEM_F_NKIND];
    _Static_assert(DEM_F_CONTACTS == DEM_F_NKIND - 1 && DEM_F_CONTACTS * 3 % 4 == 0,
                   "the contacts are the last kind, after a whole number of 4 doubles");
    for (int k = 0; k < DEM_F_CONTACTS * 3; k += 4) v4_store(&fk->x + k, z4);
    v4_store2(&fk[DEM_F_CONTACTS].x, fc);
    fk[DEM_F_CONTACTS].z = fc[2];
    dem_floe_walls(d, i, a);
    /* (dem_floe_walls does not change the water at the centre; uniform
     * water: every floe's d->wat holds water0, read from there: one cache
     * line for all instead of one a floe) */
    const double *w = d->water_uniform ? d->water0 : &d->wat[i].H;
    dem_fluid(d, i, w[0], w[1], w[2], w[3], a);
    return touch;
}

int dem_gather_floe(dem *d, int i, dem_floe_acc *a) { return gather_floe(d, i, a); }

/* Floe i's rotation from its forces a, and the works (vm: its mid-step
 * velocity, from the translation done already); the works go to the block
 * sums b. */
static void rotate_floe(dem *d, int i, const dem_floe_acc *a, dem_block *b, ij_vec3 vm)
{
    const double dt = d->dt;
    const ij_vec3 tf = d->tf[i];
    const ij_vec3 tq = v3_add(v3_add(a->te, a->td), v3_add(a->tt, tf));
    /* Euler's equations in the body frame, implicit midpoint (it keeps the
     * kinetic energy and |L| of a torque-free body exactly):
     *   w1 = w0 + dt I^-1 (tau_b - wm x I wm),  wm = (w0 + w1)/2.
     * The floe is axisymmetric (I = diag(I1, I1, I3)): the z row has no
     * gyroscopic term, so w1z comes first, and with wmz known the x, y rows
     * are linear in wm; solved exactly (docs/model.md part 3, "Rotation"):
     *   h = dt (I3 - I1) wmz / (2 I1),  p = w0_xy + dt tau_xy / (2 I1),
     *   wm_xy = p + e,  e = h / (1 + h^2) (-(py + h px), px - h py),
     * and w1 = 2 wm - w0 = w0 + dt tau / I + 2 e written as w0 plus its
     * (small) change, so that the rounding is that of the change */
    ij_quat q = d->q[i];
    /* world -> body with the cached axes (the rotation matrix of q) */
    const ij_vec3 ax = d->ex[i], ay = d->ey[i], az = d->ez[i];
    const ij_vec3 tb = v3(v3_dot(ax, tq), v3_dot(ay, tq), v3_dot(az, tq));
    const double I1 = d->i1[i], I3 = d->i3[i];
    const ij_vec3 w0 = d->wb[i];
    const double dtI1 = dt / I1, hdtI1 = 0.5 * dtI1;
    const double w1z = w0.z + dt / I3 * tb.z, wmz = 0.5 * (w0.z + w1z);
    const double h = hdtI1 * (I3 - I1) * wmz, hc = h / (1.0 + h * h);
    const double px = w0.x + hdtI1 * tb.x, py = w0.y + hdtI1 * tb.y;
    const double e_x = -hc * (py + h * px), e_y = hc * (px - h * py);
    const ij_vec3 w1 = v3(w0.x + (dtI1 * tb.x + 2 * e_x), w0.y + (dtI1 * tb.y + 2 * e_y), w1z);
    const ij_vec3 wmb = v3(px + e_x, py + e_y, wmz);
    ij_vec3 wmw = v3_axpy(v3_axpy(v3_scale(ax, wmb.x), wmb.y, ay), wmb.z, az);
    /* work of each force family with the mid-step velocities (docs: energy) */
    b->w_damp += dt * (v3_dot(a->fd, vm) + v3_dot(a->td, wmw));
    b->w_tan += dt * (v3_dot(a->ft, vm) + v3_dot(a->tt, wmw));
    b->w_fluid += dt * (v3_dot(a->ff, vm) + v3_dot(tf, wmw));
    d->wb[i] = w1;
    /* q stays unit to round-off: the cheap renormalisation (ij_vec.h) */
    d->q[i] = q4_renormalize(q4_mul(q, q4_exp_half(v3_scale(w1, dt))));
    refresh_axes(d, i);
}

/* Floe i's step from its forces a: central differences for the centre
 * (v at half steps), then rotate_floe; its works go to the block sums b. */
static void integrate_floe(dem *d, int i, const dem_floe_acc *a, dem_block *b)
{
    const double dt = d->dt;
    /* (the sums of the forces of each kind, the stored energies and the
     * largest overlap: in pass_block) */
    if (d->held[i]) {
        d->v[i] = d->wb[i] = d->ww[i] = v3(0, 0, 0);
        return;
    }
    const ij_vec3 f = v3_add(v3_add(v3_add(a->fe, a->fd), v3_add(a->ft, a->ff)), a->fk[DEM_F_GRAVITY]);
    const ij_vec3 v0 = d->v[i];
    const ij_vec3 v1 = v3_axpy(v0, dt * d->inv_m[i], f);
    const ij_vec3 vm = v3_scale(v3_add(v0, v1), 0.5);
    d->v[i] = v1;
    d->x[i] = v3_axpy(d->x[i], dt, v1);
    rotate_floe(d, i, a, b, vm);
}


/* What the pass's per-floe checks need, once a block */
typedef struct {
    double lim, skin2;  /* m: largest overlap allowed; (skin/2)^2, m^2 */
    double reach;       /* m, the farthest a floe's point may move in a step (step_reach_bound) */
    int xcheck;         /* integrate4 tests the list age itself (else moved_block does) */
    double sx0, sdx;    /* m: first section, section spacing (nsec > 1) */
    int nsec, piers;
} pass_ctx;

/* After floe i's step (a: its forces), its checks, list age and piers, and
 * the sections' drag noted (summed in floe order by dem_step) */
static void floe_post(dem *d, int i, const dem_floe_acc *a, dem_block *b, const pass_ctx *c)
{
    const ij_vec3 x = d->x[i];
    /* moved since the list build; a non-finite x gives r2 NaN or inf, so
     * the finiteness test is only needed when r2 <= skin2 fails */
    const double r2 = v3_norm2(v3_sub(x, d->xbuild[i]));
    b->rebuild |= r2 > c->skin2;
    if (b->fail < 0 &&
        (a->ovl > c->lim || (!(r2 <= c->skin2) && !(isfinite(x.x) && isfinite(x.y) && isfinite(x.z))))) {
        b->fail = i;
        b->fail_ovl = a->ovl;
        b->fail_disp = 0;
    }
    /* the step's reach of the floe's farthest point (its centre moved dt v) */
    const double reach = d->dt * (v3_norm(d->v[i]) + v3_norm(d->wb[i]) * d->rout[i]);
    if (b->fail < 0 && reach > c->reach) {
        b->fail = i;
        b->fail_ovl = a->ovl;
        b->fail_disp = reach;
    }
    if (c->piers)
        for (int s = 0; s < DEM_NPSLOT; s++) b->pier |= d->pslot_k[(size_t)i * DEM_NPSLOT + s] >= 0;
    /* the sections' drag: the floes with one, in order (the others add zero) */
    const double fx = a->fk[DEM_F_DRAG].x;
    if (fx != 0) {
        int sec = c->nsec > 1 ? (int)floor((x.x - c->sx0) / c->sdx + 0.5) : 0;
        if (sec < 0) sec = 0;
        if (sec >= c->nsec) sec = c->nsec - 1;
        const int m = b->ndrag++;
        d->drag_sec[(size_t)(i - i % DEM_BLOCK) + m] = sec;
        d->drag_x[(size_t)(i - i % DEM_BLOCK) + m] = fx;
    }
}

/* Four consecutive floes' integrate_floe at once, one floe a lane (dem_v4.h):
 * per lane exactly the operations of integrate_floe, in the same order
 * (-ffp-contract=off: no fusing), so the same bits; then floe_water and
 * floe_post, also four at a time. A quad with a held floe goes floe by floe
 * (integrate_floe); the translation has no branch, so it is exact in every
 * lane, and the lanes of a turn of 0.1 rad or more in a step (not the
 * series branch of q4_exp_half) or of a product farther than 1e-8 from unit
 * length (q4_renormalize's exact branch) have their rotation redone by
 * rotate_floe. The works go to the lanes' sums W (added to the block's at
 * its end: docs/model.md part 3 section 5). */
typedef dem_v4 v4d;
typedef struct {
    v4d x, y, z;
} v4d3;
static inline v4d bc4(double s) { return DEM_B4(s); }
static inline v4d ld4(const double *p) { return v4_load(p); }
/* 4 consecutive vec3 (12 doubles) to x, y, z lanes and back */
static inline v4d3 ld43(const ij_vec3 *p)
{
    v4d3 r;
    v4_load43(&p[0].x, &r.x, &r.y, &r.z);
    return r;
}
static inline void st43(ij_vec3 *p, v4d3 a) { v4_store43(&p[0].x, a.x, a.y, a.z); }
/* 4 x 4 transpose of the 4 doubles at p[l] (rows) to lanes o[k] */
static inline void ld44(const double *p0, const double *p1, const double *p2, const double *p3, v4d o[4])
{
    v4_tr4(v4_load(p0), v4_load(p1), v4_load(p2), v4_load(p3), o);
}
/* lanes a, b, c, e (4 doubles each) to the 4 consecutive doubles at p + l stride */
static inline void st44(double *p, size_t stride, v4d a, v4d b, v4d c, v4d e)
{
    v4d o[4];
    v4_tr4(a, b, c, e, o);
    for (int l = 0; l < 4; l++) v4_store(p + l * stride, o[l]);
}
_Static_assert(offsetof(dem_floe_acc, fd) == offsetof(dem_floe_acc, fe) + 3 * sizeof(double) &&
                   offsetof(dem_floe_acc, ft) == offsetof(dem_floe_acc, fe) + 6 * sizeof(double) &&
                   offsetof(dem_floe_acc, te) == offsetof(dem_floe_acc, fe) + 9 * sizeof(double) &&
                   offsetof(dem_floe_acc, td) == offsetof(dem_floe_acc, fe) + 12 * sizeof(double) &&
                   offsetof(dem_floe_acc, tt) == offsetof(dem_floe_acc, fe) + 15 * sizeof(double) &&
                   offsetof(dem_floe_acc, ff) == offsetof(dem_floe_acc, fe) + 18 * sizeof(double) &&
                   sizeof(ij_quat) == 4 * sizeof(double) && sizeof(dem_water) == 5 * sizeof(double) &&
                   offsetof(dem_geo, n) == offsetof(dem_geo, x) + 3 * sizeof(double) &&
                   offsetof(dem_geo, c2r2) == offsetof(dem_geo, rel) + 3 * sizeof(double) &&
                   sizeof(dem_floe_acc) % sizeof(double) == 0,
               "dem_floe_acc: fe .. ff as 21 consecutive doubles; dem_geo: x n and rel c2r2 consecutive");
static inline v4d3 add43(v4d3 a, v4d3 b) { return (v4d3){a.x + b.x, a.y + b.y, a.z + b.z}; }
static inline v4d3 scale43(v4d3 a, v4d s) { return (v4d3){a.x * s, a.y * s, a.z * s}; }
static inline v4d3 axpy43(v4d3 a, v4d s, v4d3 b) { return (v4d3){a.x + s * b.x, a.y + s * b.y, a.z + s * b.z}; }
static inline v4d dot43(v4d3 a, v4d3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
static inline ij_vec3 lane3(v4d3 a, int l) { return v3(a.x[l], a.y[l], a.z[l]); }
/* the doubles at p, p + s, p + 2 s, p + 3 s (s in doubles) */
static inline v4d gat4(const double *p, int s) { return v4_gather(p, (dem_i4){0, s, 2 * s, 3 * s}); }

/* integrate4's parts. 1. the translation (exact in every lane): fe .. ft.y
 * of the 4 accumulators by two 4 x 4 transposes, ft.z and ff by gathers;
 * the list age and the checks (floe_post's), the sections' drag, the
 * piers; the mid-step velocities vm and the powers fd.vm, ft.vm, ff.vm */
enum { I4_SA = (int)(sizeof(dem_floe_acc) / sizeof(double)), I4_SK = 3 * DEM_F_NKIND, I4_SG = DEM_GEO_STRIDE };
static inline __attribute__((always_inline)) void translate4(dem *d, int i, const dem_floe_acc *a, dem_block *b,
                                                             const pass_ctx *c, v4d3 *vmp, v4d pw[3])
{
    const v4d dt = bc4(d->dt), half = bc4(0.5);
    double *G = &d->geo[i].x.x;
    const double *fk = &d->fk[(size_t)i * DEM_F_NKIND].x; /* (a[l].fk is the floe's entry of d->fk) */
    v4d E[8];
    for (int k = 0; k < 2; k++)
        ld44(&a[0].fe.x + 4 * k, &a[1].fe.x + 4 * k, &a[2].fe.x + 4 * k, &a[3].fe.x + 4 * k, &E[4 * k]);
    const v4d3 fe = {E[0], E[1], E[2]}, fd = {E[3], E[4], E[5]}, ft = {E[6], E[7], gat4(&a[0].ft.z, I4_SA)};
    const v4d3 ff = {gat4(&a[0].ff.x, I4_SA), gat4(&a[0].ff.y, I4_SA), gat4(&a[0].ff.z, I4_SA)};
    const v4d3 fg = {gat4(fk + 3 * DEM_F_GRAVITY, I4_SK), gat4(fk + 3 * DEM_F_GRAVITY + 1, I4_SK),
                     gat4(fk + 3 * DEM_F_GRAVITY + 2, I4_SK)};
    const v4d3 f = add43(add43(add43(fe, fd), add43(ft, ff)), fg);
    const v4d3 v0 = ld43(&d->v[i]);
    const v4d3 v1 = axpy43(v0, dt * ld4(&d->inv_m[i]), f);
    const v4d3 vm = scale43(add43(v0, v1), half);
    pw[0] = dot43(fd, vm);
    pw[1] = dot43(ft, vm);
    pw[2] = dot43(ff, vm);
    *vmp = vm;
    const v4d3 x1 = axpy43(ld43(&d->x[i]), dt, v1);
    st43(&d->v[i], v1);
    st43(&d->x[i], x1);
    /* the pair loop's record: x (its 4th double, n.x, is written below) */
    st44(G, I4_SG, x1.x, x1.y, x1.z, x1.x);
    /* list age (moved_block tests it, from its copy of x_build, when it
     * runs: c->xcheck) and checks (x - x is 0 for finite x, NaN else) */
    if (__builtin_expect(c->xcheck, 0)) {
        const v4d3 xb = ld43(&d->xbuild[i]);
        const v4d dx = x1.x - xb.x, dy = x1.y - xb.y, dz = x1.z - xb.z;
        const v4d r2 = dx * dx + dy * dy + dz * dz;
        b->rebuild |= m4_any(r2 > bc4(c->skin2));
    }
    const v4d fin = (x1.x - x1.x) + (x1.y - x1.y) + (x1.z - x1.z);
    const v4d ov = gat4(&a[0].ovl, I4_SA);
    const int bad = m4_bits((ov > bc4(c->lim)) | (fin != fin)); /* (fin != fin: NaN) */
    if (__builtin_expect(bad != 0, 0) && b->fail < 0) {
        const int l = __builtin_ctz((unsigned)bad);
        b->fail = i + l;
        b->fail_ovl = ov[l];
        b->fail_disp = 0;
    }
    /* the sections' drag: the floes with one, in order */
    const v4d fx = gat4(fk + 3 * DEM_F_DRAG, I4_SK);
    const unsigned mdr = (unsigned)m4_bits(fx != bc4(0.0)); /* (NaN too, as floe_post) */
    if (mdr) {
        const int s0 = c->nsec > 0 ? 0 : c->nsec - 1; /* (as floe_post's clamp) */
        int sec[4] = {s0, s0, s0, s0};
        if (c->nsec > 1) {
            const v4d s = v4_floor((x1.x - bc4(c->sx0)) / bc4(c->sdx) + half);
            /* as (int): out of range INT_MIN, then 0 */
            const dem_i4 si = i4_clamp(i4_cvtt(s), 0, c->nsec - 1);
            memcpy(sec, &si, sizeof sec);
        }
        int *dsec = &d->drag_sec[(size_t)(i - i % DEM_BLOCK)];
        double *dxs = &d->drag_x[(size_t)(i - i % DEM_BLOCK)];
        if (__builtin_expect(mdr == 15, 1)) { /* (the usual case: the four in order, one store each) */
            const int m0 = b->ndrag;
            memcpy(&dsec[m0], sec, sizeof sec);
            v4_store(&dxs[m0], fx);
            b->ndrag = m0 + 4;
        } else
            for (unsigned m = mdr; m; m &= m - 1) {
                const int l = __builtin_ctz(m);
                dsec[b->ndrag] = sec[l];
                dxs[b->ndrag++] = fx[l];
            }
    }
    if (c->piers)
        for (int s = 0; s < 4 * DEM_NPSLOT; s++) b->pier |= d->pslot_k[(size_t)i * DEM_NPSLOT + s] >= 0;
}

/* 2. the rotation: te .. tt by two transposes (te.x from a gather), the
 * implicit midpoint of rotate_floe lane-wise, q4_exp_half's series and
 * q4_renormalize's short branch; the works into W; a lane out of those
 * branches by rotate_floe */
static inline __attribute__((always_inline)) void rotate4(dem *d, int i, const dem_floe_acc *a, dem_block *b,
                                                          const pass_ctx *c, v4d W[3], v4d3 vm, const v4d pw[3])
{
    const v4d dt = bc4(d->dt), half = bc4(0.5);
    double *G = &d->geo[i].x.x;
    const v4d one = bc4(1.0), two = bc4(2.0);
    v4d E[8]; /* doubles 12 .. 19: td, tt, (ff.x, ff.y) */
    ld44(&a[0].fe.x + 12, &a[1].fe.x + 12, &a[2].fe.x + 12, &a[3].fe.x + 12, &E[0]);
    const v4d3 td = {E[0], E[1], E[2]}, tt = {E[3], gat4(&a[0].tt.y, I4_SA), gat4(&a[0].tt.z, I4_SA)};
    const v4d3 te = {gat4(&a[0].te.x, I4_SA), gat4(&a[0].te.y, I4_SA), gat4(&a[0].te.z, I4_SA)};
    const v4d3 tf = ld43(&d->tf[i]);
    const v4d3 tq = add43(add43(te, td), add43(tt, tf));
    const v4d3 ax = ld43(&d->ex[i]), ay = ld43(&d->ey[i]), az = ld43(&d->ez[i]);
    const v4d3 tb = {dot43(ax, tq), dot43(ay, tq), dot43(az, tq)};
    const v4d I1 = ld4(&d->i1[i]), I3 = ld4(&d->i3[i]);
    const v4d3 w0 = ld43(&d->wb[i]);
    const v4d dtI1 = dt / I1, hdtI1 = half * dtI1;
    const v4d w1z = w0.z + dt / I3 * tb.z, wmz = half * (w0.z + w1z);
    const v4d h = hdtI1 * (I3 - I1) * wmz, hc = h / (one + h * h);
    const v4d px = w0.x + hdtI1 * tb.x, py = w0.y + hdtI1 * tb.y;
    const v4d e_x = -hc * (py + h * px), e_y = hc * (px - h * py);
    const v4d3 w1 = {w0.x + (dtI1 * tb.x + two * e_x), w0.y + (dtI1 * tb.y + two * e_y), w1z};
    const v4d3 wmb = {px + e_x, py + e_y, wmz};
    const v4d3 wmw = axpy43(axpy43(scale43(ax, wmb.x), wmb.y, ay), wmb.z, az);
    const v4d wd = dt * (pw[0] + dot43(td, wmw));
    const v4d wt = dt * (pw[1] + dot43(tt, wmw));
    const v4d wf = dt * (pw[2] + dot43(tf, wmw));
    /* q4_exp_half(w1 dt), its series branch */
    const v4d3 hv = scale43(w1, dt);
    const v4d a2 = dot43(hv, hv), x2 = bc4(0.25) * a2;
    { /* the step's reach of each floe's farthest point (floe_post's) */
        const v4d3 v1 = ld43(&d->v[i]);
        const v4d reach = v4_sqrt(dot43(v1, v1)) * dt + v4_sqrt(a2) * ld4(&d->rout[i]);
        const int far = m4_bits(reach > bc4(c->reach));
        if (__builtin_expect(far != 0, 0) && b->fail < 0) {
            const int l = __builtin_ctz((unsigned)far);
            b->fail = i + l;
            b->fail_ovl = 0;
            b->fail_disp = reach[l];
        }
    }
    v4d sn = bc4(1.0 / 362880.0);
    sn = bc4(-1.0 / 5040.0) + x2 * sn;
    sn = bc4(1.0 / 120.0) + x2 * sn;
    sn = bc4(-1.0 / 6.0) + x2 * sn;
    const v4d sh = half + half * (x2 * sn);
    v4d cs = bc4(1.0 / 40320.0);
    cs = bc4(-1.0 / 720.0) + x2 * cs;
    cs = bc4(1.0 / 24.0) + x2 * cs;
    cs = bc4(-0.5) + x2 * cs;
    const v4d bw = one + x2 * cs, bx = hv.x * sh, by = hv.y * sh, bz = hv.z * sh;
    /* q4_mul(q, exp), then q4_renormalize's short branch */
    v4d Q[4];
    {
        const double *qp = &d->q[i].w;
        ld44(qp, qp + 4, qp + 8, qp + 12, Q);
    }
    const v4d qw = Q[0], qx = Q[1], qy = Q[2], qz = Q[3];
    const v4d mw = qw * bw - qx * bx - qy * by - qz * bz, mx = qw * bx + qx * bw + qy * bz - qz * by;
    const v4d my = qw * by - qx * bz + qy * bw + qz * bx, mz = qw * bz + qx * by - qy * bx + qz * bw;
    const v4d en = (mw * mw + mx * mx + my * my + mz * mz) - one;
    /* all four lanes: a2 < 0.01, |en| < 1e-8 (ordered compares: false for NaN) */
    const int okm = m4_bits((a2 < bc4(0.01)) & (DEM_ABS4(en) < bc4(1e-8)));
    const v4d fn = one - half * en;
    const v4d w = mw * fn, x = mx * fn, y = my * fn, z = mz * fn;
    /* q4_axes and refresh_axes */
    const v4d x2q = x + x, y2q = y + y, z2q = z + z;
    const v4d xx = x * x2q, yy = y * y2q, zz = z * z2q, xy = x * y2q, xz = x * z2q, yz = y * z2q;
    const v4d wx = w * x2q, wy = w * y2q, wz = w * z2q;
    const v4d3 ex = {one - (yy + zz), xy + wz, xz - wy};
    const v4d3 ey = {xy - wz, one - (xx + zz), yz + wx};
    const v4d3 ez = {xz + wy, yz - wx, one - (xx + yy)};
    const v4d3 ww = axpy43(axpy43(scale43(ex, w1.x), w1.y, ey), w1.z, ez);
    if (__builtin_expect(okm == 15, 1)) { /* (the usual case) */
        W[0] += wd;
        W[1] += wt;
        W[2] += wf;
        st43(&d->wb[i], w1);
        st43(&d->ex[i], ex);
        st43(&d->ey[i], ey);
        st43(&d->ez[i], ez);
        st43(&d->ww[i], ww);
        st44(&d->q[i].w, 4, w, x, y, z);
        /* the pair loop's record: n (and r1 again, its 4th double) */
        st44(G + 3, I4_SG, ez.x, ez.y, ez.z, gat4(&d->geo[i].r1, I4_SG));
    } else
        for (int l = 0; l < 4; l++) {
            const int k = i + l;
            if (okm >> l & 1) {
                b->w_damp += wd[l];
                b->w_tan += wt[l];
                b->w_fluid += wf[l];
                d->wb[k] = lane3(w1, l);
                d->q[k] = q4(w[l], x[l], y[l], z[l]);
                const ij_vec3 ezl = lane3(ez, l);
                d->ex[k] = lane3(ex, l);
                d->ey[k] = lane3(ey, l);
                d->ez[k] = ezl;
                d->ww[k] = lane3(ww, l);
                d->geo[k].n = ezl;
            } else
                rotate_floe(d, k, &a[l], b, lane3(vm, l));
        }
}

/* 3. floe_water: the water at the new centres, rel and c2r2; uniform
 * water (d->water_uniform): dem_water_at's values are section 0's for
 * every x (d->water0), which every floe's d->wat holds already (the
 * refresh of dem_step after any change of the flow or the floes,
 * water_stale, wrote them, and nothing changes them in between): not
 * stored again, and gather_floe reads water0 */
static inline __attribute__((always_inline)) void water4(dem *d, int i)
{
    _Static_assert(sizeof(dem_water) == 5 * sizeof(double) && offsetof(dem_water, U) == sizeof(double) &&
                       offsetof(dem_water, vp) == 2 * sizeof(double) && offsetof(dem_water, S) == 3 * sizeof(double),
                   "dem_water: H, U, vp, S, sh as 5 consecutive doubles (gather stride 5)");
    v4d U;
    if (d->water_uniform) /* (water0: H, U, vp, S, sh, as dem_water_at returns them) */
        U = bc4(d->water0[1]);
    else {
        for (int l = 0; l < 4; l++) {
            dem_water *wa = &d->wat[i + l];
            dem_water_at(d, d->x[i + l].x, &wa->H, &wa->U, &wa->vp, &wa->S, &wa->sh);
        }
        U = gat4(&d->wat[i].U, 5);
    }
    {
        const v4d3 v1 = ld43(&d->v[i]);
        const v4d rx = v1.x - U;
        const v4d relm2 = rx * rx + v1.y * v1.y + v1.z * v1.z;
        const v4d sc2 = bc4(d->shadow_cos * d->shadow_cos);
        const v4d c2r2 = v4_sel(relm2 > bc4(1e-18), sc2 * relm2, bc4(INFINITY));
        st44(&d->geo[i].rel.x, I4_SG, rx, v1.y, v1.z, c2r2);
    }
}

static inline __attribute__((always_inline)) void integrate4(dem *d, int i, const dem_floe_acc *a, dem_block *b,
                                                           const pass_ctx *c, v4d W[3])
{
    uint32_t held4;
    memcpy(&held4, &d->held[i], sizeof held4);
    if (__builtin_expect(held4 != 0, 0)) {
        for (int l = 0; l < 4; l++) {
            integrate_floe(d, i + l, &a[l], b);
            floe_water(d, i + l);
            floe_post(d, i + l, &a[l], b, c);
        }
        return;
    }
    v4d3 vm;
    v4d pw[3]; /* fd.vm, ft.vm, ff.vm */
    translate4(d, i, a, b, c, &vm, pw);
    rotate4(d, i, a, b, c, W, vm, pw);
    water4(d, i);

}

/* What a pass over a block needs, xcheck: integrate4 tests the list age */
static pass_ctx pass_ctx_of(const dem *d, int xcheck)
{
    const int nsec = d->nsec;
    return (pass_ctx){.lim = d->P.max_overlap * d->P.thickness,
                      .reach = d->step_reach,
                      .skin2 = 0.25 * d->P.skin * d->P.skin,
                      .xcheck = xcheck,
                      .sx0 = d->sx[0],
                      .sdx = nsec > 1 ? (d->sx[nsec - 1] - d->sx[0]) / (nsec - 1) : 1.0,
                      .nsec = nsec,
                      .piers = d->P.npiers > 0};
}

/* The sums of the forces of each kind over block b's floes i0 .. i1-1 */
static inline void block_kind_sums(const dem *d, dem_block *b, int i0, int i1)
{
    /* the sums of the forces of each kind over the block, floe by floe in
     * index order (fk is not changed after the floe's gather): in local
     * accumulators, which stay in registers */
    enum { NF = 3 * DEM_F_NKIND };
    const double *fa = &d->fk[(size_t)i0 * DEM_F_NKIND].x;
    /* (27 doubles a floe: 6 vectors of 4, 2 and 1; the same sums) */
    _Static_assert(NF == 27, "the kinds' sums as 6 x 4 + 2 + 1 doubles");
    /* (six named accumulators: as an array, one stayed in memory) */
    v4d s40 = bc4(0), s41 = bc4(0), s42 = bc4(0), s43 = bc4(0), s44 = bc4(0), s45 = bc4(0);
    dem_v2 s2 = {0, 0};
    double s1 = 0;
    for (int i = i0; i < i1; i++, fa += NF) {
        s40 += ld4(fa);
        s41 += ld4(fa + 4);
        s42 += ld4(fa + 8);
        s43 += ld4(fa + 12);
        s44 += ld4(fa + 16);
        s45 += ld4(fa + 20);
        s2 += v2_load(fa + 24);
        s1 += fa[26];
    }
    v4_store(b->imp, s40);
    v4_store(b->imp + 4, s41);
    v4_store(b->imp + 8, s42);
    v4_store(b->imp + 12, s43);
    v4_store(b->imp + 16, s44);
    v4_store(b->imp + 20, s45);
    v2_store(b->imp + 24, s2);
    b->imp[26] = s1;
}

/* Forces on the floes of block b, then their integration (pre: their
 * forces, evaluated already, or NULL), and each floe's checks and list
 * age (floe_post; piers and the sections' drag
 * are only noted here, and summed in order by dem_step): the pair records
 * were all made from the state before the step, and the rest reads floe i
 * only, so floes can be advanced one by one, in any order (docs/model.md
 * part 3, section 8). */
void pass_block(dem *d, int bi, const dem_floe_acc *pre)
{
    dem_block *b = &d->blk[bi];
    memset(b, 0, sizeof *b);
    b->fail = -1;
    const int i0 = bi * DEM_BLOCK, i1 = i0 + DEM_BLOCK < d->n ? i0 + DEM_BLOCK : d->n;
    const pass_ctx c = pass_ctx_of(d, d->np == 0 || d->nbuild_n != d->n); /* (moved_block's early return) */
    v4d W[3] = {bc4(0), bc4(0), bc4(0)}; /* the works of the lanes of integrate4 */
    double e_el = 0, e_t = 0, ovl = 0;
    for (int i4 = i0; i4 < i1;) {
        dem_floe_acc acc[4];
        const dem_floe_acc *a4 = acc;
        const int nl = i4 + 4 <= i1 ? 4 : 1;
        if (pre) a4 = &pre[i4];
        else
            for (int l = 0; l < nl; l++) {
                const int tc = gather_floe(d, i4 + l, &acc[l]);
                b->touch += tc;
                d->slp[i4 + l].touch = tc;
            }
        for (int l = 0; l < nl; l++) { /* (floe by floe, in index order) */
            e_el += a4[l].eel;
            e_t += a4[l].eelt;
            if (a4[l].ovl > ovl) ovl = a4[l].ovl;
            dem_sleep_rec *r = &d->slp[i4 + l]; /* (what a closed block sums: dem_sleep.c) */
            r->eel = a4[l].eel;
            r->eelt = a4[l].eelt;
            r->ovl = a4[l].ovl;
        }
        if (nl == 4) integrate4(d, i4, a4, b, &c, W);
        else
        {
            integrate_floe(d, i4, a4, b);
            floe_water(d, i4);
            floe_post(d, i4, a4, b, &c);
        }
        i4 += nl;
    }
    b->e_el = e_el;
    b->e_t = e_t;
    b->ovl = ovl;
    b->w_damp += (W[0][0] + W[0][1]) + (W[0][2] + W[0][3]);
    b->w_tan += (W[1][0] + W[1][1]) + (W[1][2] + W[1][3]);
    b->w_fluid += (W[2][0] + W[2][1]) + (W[2][2] + W[2][3]);
    block_kind_sums(d, b, i0, i1);
}

/* A closed block's pass (dem_sleep.c): its floes all sleep and no pair links
 * them to an awake floe, so evaluating them again would give what their last
 * evaluation gave: the sums are made from those values (the floes' fk and
 * dem_sleep_rec) in the order of pass_block, and nothing moves (no work, no
 * list age). floe_post notes the piers and the sections' drag as for an
 * awake floe. */
void closed_block(dem *d, int bi)
{
    dem_block *b = &d->blk[bi];
    memset(b, 0, sizeof *b);
    b->fail = -1;
    const int i0 = bi * DEM_BLOCK, i1 = i0 + DEM_BLOCK < d->n ? i0 + DEM_BLOCK : d->n;
    const pass_ctx c = pass_ctx_of(d, 0);
    double e_el = 0, e_t = 0, ovl = 0;
    for (int i = i0; i < i1; i++) {
        const dem_sleep_rec *r = &d->slp[i];
        b->touch += (int)r->touch;
        e_el += r->eel;
        e_t += r->eelt;
        if (r->ovl > ovl) ovl = r->ovl;
        dem_floe_acc a;
        memset(&a, 0, sizeof a);
        a.fk = &d->fk[(size_t)i * DEM_F_NKIND];
        a.ovl = r->ovl;
        floe_post(d, i, &a, b, &c);
    }
    b->e_el = e_el;
    b->e_t = e_t;
    b->ovl = ovl;
    block_kind_sums(d, b, i0, i1);
}
