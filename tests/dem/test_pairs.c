/* Stacked floe-floe contacts (dem_pair_contact's closed-form face path)
 * against the same samples built in 3-D, independently of the 2-D frames
 * (docs/model.md (part 3) "Stacked floes"):
 *  - each rim point towards the other centre, each rim point nearest the
 *    other plane (tilt > 2.9 deg), against its closest point of the other
 *    disk (projection, clamped to the disk);
 *  - the two corners where a's rim crosses the cylinder over b's rim, found
 *    here by scanning a's rim and bisection (to 1e-13 rad);
 *  - the general force law (dem_combine: per-sample normals, no face sums)
 *    on those samples.
 * Random stacked pairs (tilts up to 20 deg, offsets across the lens range,
 * overlaps up to 5 cm, random velocities and spins; half of them within
 * 2.9 deg, the others up to 20 deg where the rim points nearest the other
 * plane project inside the other disk); the forces, torques (on both
 * floes) and elastic energy must agree to 1e-8 of their scale (the code's
 * corners: Newton to a residual of 1e-9 m^2).
 * The same bits, asserted by hashes (FNV-1a of the records):
 *  - each set of 8 pairs through dem_pair_contact_batch in 6 orders and
 *    splits: the hash of each equals the hash of the pairs one at a time;
 *  - the lanes' AVX forms against their plain-C forms (dem_v4.h): the
 *    hashes of all records, written by this test linked with the DEM
 *    library built with -mno-avx (--write FILE, ctest dem_pairs_scalar),
 *    must equal this build's (--expect FILE, ctest dem_pairs_lanes;
 *    tests/dem/CMakeLists.txt). */
#include <math.h>
#include <stddef.h>
#include <string.h>

#include "dem_force.h"
#include "dem_internal.h"
#include "dem_test_util.h"
#include "ij_test.h"

static const char *yaml =
    "name: pairs\n"
    "time: {duration: 10, dt_couple: 0.1}\n"
    "channel: {shape: rectangular, length: 40, spacing: 4, slope: 0, z_downstream: 100,"
    " manning_n: 0.03, bottom_width: 40, bank_height: 20}\n"
    "ice:\n"
    "  gravity: 0\n"
    "  contact: {kn: 1.0e6, restitution: 0.3}\n"
    "  numerics: {dt: 4.0e-3}\n"
    "prescribed_flow: {stage: 90}\n";


static ij_vec3 tilted(double maxdeg)
{
    double t = maxdeg * M_PI / 180 * urand(), p = 2 * M_PI * urand();
    return v3(sin(t) * cos(p), sin(t) * sin(p), cos(t));
}

/* closest point of disk (c, n, R) to p */
static ij_vec3 proj(ij_vec3 c, ij_vec3 n, double R, ij_vec3 p, int *inside)
{
    ij_vec3 d = v3_sub(p, c);
    d = v3_sub(d, v3_scale(n, v3_dot(d, n)));
    double r = v3_norm(d);
    *inside = r <= R;
    if (r > R) d = v3_scale(d, R / r);
    return v3_add(c, d);
}

/* sample of P (on a if ona, else on b) against the other disk */
static void sample(ij_vec3 P, int ona, ij_vec3 cy, ij_vec3 ny, double Ry, double sa, double sb, ij_vec3 *pt,
                   ij_vec3 *nr, double *gp, int *inside)
{
    ij_vec3 Q = proj(cy, ny, Ry, P, inside);
    ij_vec3 r = ona ? v3_sub(P, Q) : v3_sub(Q, P); /* from b's point to a's */
    double dist = v3_norm(r);
    *nr = v3_scale(r, 1.0 / dist);
    *gp = dist - (sa + sb);
    *pt = v3_add(v3_scale(v3_add(P, Q), 0.5), v3_scale(*nr, 0.5 * (sb - sa)));
}

/* floes 0 and 1 of d as two disks (centre, normal, R1, R2) with their
 * velocities and spins, for a direct call of the contact code */
static void set_pair(dem *d, ij_vec3 ca, ij_vec3 na, double Ra, double sa, ij_vec3 va, ij_vec3 wa, ij_vec3 cb,
                     ij_vec3 nb, double Rb, double sb, ij_vec3 vb, ij_vec3 wb)
{
    dem_geo *g = d->geo;
    g[0].x = ca;
    g[0].n = na;
    g[0].r1 = Ra;
    g[0].r2 = sa;
    g[0].rout = Ra + sa;
    g[1].x = cb;
    g[1].n = nb;
    g[1].r1 = Rb;
    g[1].r2 = sb;
    g[1].rout = Rb + sb;
    d->v[0] = va;
    d->v[1] = vb;
    d->ww[0] = wa;
    d->ww[1] = wb;
}

/* FNV-1a of n bytes (the records, to compare orders and builds) */
static unsigned long long fnv(unsigned long long h, const void *p, size_t n)
{
    const unsigned char *b = p;
    for (size_t k = 0; k < n; k++) h = (h ^ b[k]) * 1099511628211ULL;
    return h;
}

/* The batch entry (dem_pair_contact_batch) against one pair at a time: a
 * pair's record, spring and flag must be bit-identical whatever the batch
 * and the lane it lands in (OpenMP chunks, hence batches, differ between 1
 * and 2 threads). Sets of NBATCH pairs (copies on floes 2..), each
 * evaluated in NORDERS orders and splits into batches. */
#define NBATCH 8
#define NORDERS 6
typedef struct {
    int n, touch[NBATCH];
    ij_vec3 h[NBATCH];
    dem_contact_out o[NBATCH];
} batch_set;

/* pair (0, 1) of d as it is, with its result from dem_pair_contact */
static void batch_keep(dem *d, batch_set *bs, int t, const ij_vec3 *h, const dem_contact_out *o)
{
    const int m = bs->n;
    const dem_geo *g = d->geo;
    const double reach = g[0].rout + g[1].rout;
    if (!(v3_norm2(v3_sub(g[1].x, g[0].x)) < reach * reach)) return; /* the batch takes pairs past the spheres */
    for (int s = 0; s < 2; s++) {
        d->geo[2 + 2 * m + s] = d->geo[s];
        d->v[2 + 2 * m + s] = d->v[s];
        d->ww[2 + 2 * m + s] = d->ww[s];
    }
    bs->touch[m] = t;
    bs->h[m] = *h;
    bs->o[m] = *o;
    bs->n++;
}

/* FNV-1a of a pair's result in a batch: its touch flag, its spring and its
 * record (the 30 doubles before the spare; an apart pair's record is left
 * as it was: zero here, the buffers are cleared) */
static unsigned long long rec_hash(unsigned long long hv, int touching, const ij_vec3 *h, const dem_pair_rec *o)
{
    const unsigned char t = touching != 0;
    hv = fnv(hv, &t, 1);
    hv = fnv(hv, h, sizeof *h);
    return fnv(hv, o, offsetof(dem_pair_rec, spare));
}

/* The set bs through dem_pair_contact_batch in NORDERS orders and splits:
 * the hash of each order's results (pairs in the set's order) must equal
 * the hash of dem_pair_contact's, one pair at a time; the flags are also
 * checked pair by pair (to name the pair). Returns 1 (a set checked). */
static int batch_check(dem *d, const batch_set *bs)
{
    int pi[NBATCH], pj[NBATCH];
    for (int m = 0; m < NBATCH; m++) {
        pi[m] = 2 + 2 * m;
        pj[m] = 3 + 2 * m;
    }
    unsigned long long want = 14695981039346656037ULL;
    for (int m = 0; m < NBATCH; m++) {
        dem_pair_rec ref;
        memset(&ref, 0, sizeof ref);
        if (bs->touch[m]) dem_pair_rec_put(&ref, &bs->o[m]);
        want = rec_hash(want, bs->touch[m], &bs->h[m], &ref);
    }
    for (int r = 0; r < NORDERS; r++) {
        int idx[NBATCH];
        for (int k = 0; k < NBATCH; k++) /* rotations by r and reversed orders: every pair in every lane */
            idx[k] = r < 4 ? (k + r) % NBATCH : (NBATCH - 1 - k + 3 * (r - 4)) % NBATCH;
        ij_vec3 h[NBATCH];
        dem_pair_rec o[NBATCH];
        unsigned char t[NBATCH];
        memset(o, 0, sizeof o);
        memset(t, 0, sizeof t);
        for (int m = 0; m < NBATCH; m++) h[m] = v3(0, 0, 0);
        /* split into batches of 1 + r % 3 pairs and the rest */
        const int first = 1 + r % 3;
        dem_pair_contact_batch(d, first, pi, pj, idx, h, o, t);
        dem_pair_contact_batch(d, NBATCH - first, pi, pj, idx + first, h, o, t);
        unsigned long long got = 14695981039346656037ULL;
        for (int m = 0; m < NBATCH; m++) {
            IJ_CHECK(((t[m] & DEM_PAIR_TOUCH) != 0) == (bs->touch[m] != 0));
            got = rec_hash(got, t[m] & DEM_PAIR_TOUCH, &h[m], &o[m]);
        }
        IJ_CHECK(got == want);
    }
    return 1;
}

/* Near-coplanar in-layer neighbours edge to edge (|na.nb| >= 0.999, the
 * projections apart: dem_contact.c's pair_edge, one sample, force law
 * combine_one) against the general force law (dem_combine) on the
 * converged closest pair, found here by alternating projections from the
 * rim points towards the other centre until the point moves less than
 * 1e-13 m. Tolerance 1e-5 of the force scale kn 5 cm: the code's pair
 * stops when its point moves less than 1 um (on the first round trip from
 * the rim point towards the other centre, else after the Newton start), so it
 * is a few um off at most (the projections contract by ~0.4-0.6 an
 * iteration along the rims); the normal is then off by ~1e-5 rad at most
 * (distances of 0.4 m and more), the gap by far less (it is stationary at
 * the closest pair). The same sample through dem_combine once and three
 * times over (three equal samples: the same overlap-weighted force) must
 * agree with combine_one to rounding (1e-12). The pairs also go (from a
 * zero spring, with one stacked pair a set: shared batches) into batch sets
 * as in main (the lanes of pair_edge4 with AVX: a pair's result must not
 * depend on its lane or block), and their records with the loaded spring
 * into *hash (the same in the AVX and baseline builds). Returns the pairs
 * compared. */
/* A random edge-to-edge pair of core disks (tilts up to tmax deg each,
 * either side up), overlaps up to 5 cm (the jam's are mm to cm), heights up
 * to +-0.3 sa: the core gap in the plane from the core distance */
typedef struct {
    double Ra, Rb, sa, sb, cab;
    ij_vec3 na, nb, ca, cb, dab, uA;
} edge_case;
static edge_case edge_draw(double tmax)
{
    edge_case e;
    e.Ra = 0.7 + 0.6 * urand(), e.Rb = 0.7 + 0.6 * urand();
    e.sa = 0.2 + 0.2 * urand(), e.sb = 0.2 + 0.2 * urand();
    e.na = tilted(tmax), e.nb = tilted(tmax);
    if (urand() < 0.5) e.nb = v3_neg(e.nb); /* either side up */
    double ph = 2 * M_PI * urand();
    double hz = 0.3 * e.sa * (2 * urand() - 1), dc = e.sa + e.sb - 0.05 * urand();
    double off = e.Ra + e.Rb + sqrt(fmax(dc * dc - hz * hz, 1e-6));
    e.ca = v3(0, 0, 0), e.dab = v3(off * cos(ph), off * sin(ph), hz), e.cb = v3_add(e.ca, e.dab);
    e.cab = v3_dot(e.na, e.nb);
    e.uA = v3_sub(e.dab, v3_scale(e.na, v3_dot(e.dab, e.na)));
    return e;
}

/* The closest pair pa, pb of the two cores by alternating projections from
 * a's rim point towards b's centre, to 1e-13 m (at most iters rounds);
 * *in: the last projection landed inside b's disk. Returns whether the
 * first round trip moves a's point less than 1 um (the code's first test). */
static int edge_converge(const edge_case *e, int iters, ij_vec3 *pa, ij_vec3 *pb, int *in)
{
    *pa = v3_add(e->ca, v3_scale(e->uA, e->Ra / v3_norm(e->uA)));
    *pb = proj(e->cb, e->nb, e->Rb, *pa, in);
    const int trip = v3_norm(v3_sub(proj(e->ca, e->na, e->Ra, *pb, in), *pa)) < 1e-6;
    for (int it = 0; it < iters; it++) {
        ij_vec3 q = proj(e->ca, e->na, e->Ra, *pb, in);
        double mv = v3_norm(v3_sub(q, *pa));
        *pa = q;
        *pb = proj(e->cb, e->nb, e->Rb, *pa, in);
        if (mv < 1e-13) break;
    }
    return trip;
}

/* One sample at the closest pair pa, pb: point, normal (b towards a), gap */
static void edge_sample(ij_vec3 pa, ij_vec3 pb, double sa, double sb, ij_vec3 *pt, ij_vec3 *nr, double *gp)
{
    ij_vec3 r = v3_sub(pa, pb);
    double dist = v3_norm(r);
    *nr = v3_scale(r, 1.0 / dist);
    *gp = dist - (sa + sb);
    *pt = v3_add(v3_scale(v3_add(pa, pb), 0.5), v3_scale(*nr, 0.5 * (sb - sa)));
}

static int edge_trips[2]; /* pairs the code's round trip moves 1 um or more, less */
static int edge_check(dem *d, double *worst_f, double *worst_t, double *worst_e, double *worst_law, batch_set *bs,
                      int *nbatch, unsigned long long *hash)
{
    int used = 0;
    for (int k = 0; k < 20000 && used < 2000; k++) {
        /* tilts up to 1.2 deg each, every other pair up to 0.05 deg (as most
         * of the jam's: the code's first round trip stops there) */
        const edge_case e = edge_draw(k & 1 ? 0.05 : 1.2);
        const double Ra = e.Ra, Rb = e.Rb, sa = e.sa, sb = e.sb;
        const ij_vec3 na = e.na, nb = e.nb, ca = e.ca, cb = e.cb, uA = e.uA;
        if (!(fabs(e.cab) >= 0.999 && v3_norm2(uA) >= (Ra + Rb) * (Ra + Rb))) continue; /* pair_edge's domain */
        /* the converged closest pair; the code takes the first round trip
         * when it moves the point less than 1 um, else the Newton start:
         * both kinds are among the pairs */
        int in;
        ij_vec3 pa, pb;
        const int trip = edge_converge(&e, 100000, &pa, &pb, &in);
        ij_vec3 pt[3], nr[3];
        double gp[3];
        edge_sample(pa, pb, sa, sb, &pt[0], &nr[0], &gp[0]);
        if (!(gp[0] < -1e-4)) continue; /* touching by more than 0.1 mm */
        edge_trips[trip]++;
        ij_vec3 va = v3_scale(runit(), 0.2 * urand()), vb = v3_scale(runit(), 0.2 * urand());
        ij_vec3 wa = v3_scale(runit(), 0.2 * urand()), wb = v3_scale(runit(), 0.2 * urand());
        ij_vec3 hs = v3_scale(runit(), d->P.kn * 1e-3 * urand()); /* a loaded tangential spring */
        set_pair(d, ca, na, Ra, sa, va, wa, cb, nb, Rb, sb, vb, wb);
        dem_geo *g = d->geo;
        ij_vec3 h1 = hs, h2 = hs, h3 = hs, h4 = hs;
        dem_contact_out o1, o2, o3, o4;
        memset(&o1, 0, sizeof o1);
        memset(&o2, 0, sizeof o2);
        memset(&o3, 0, sizeof o3);
        memset(&o4, 0, sizeof o4);
        int t1 = dem_pair_contact(d, 0, 1, &h1, &o1);
        dem_combine(d, 1, pt, nr, gp, ca, va, wa, g[0].mass, cb, vb, wb, g[1].mass, d->P.mu_ice, &h2, &o2);
        IJ_CHECK(t1 == 1 && o2.touching == 1);
        *hash = fnv(*hash, &o1, offsetof(dem_contact_out, touching));
        *hash = fnv(*hash, &h1, sizeof h1);
        {
            ij_vec3 hb = v3(0, 0, 0);
            dem_contact_out ob;
            memset(&ob, 0, sizeof ob);
            int tb = dem_pair_contact(d, 0, 1, &hb, &ob);
            batch_keep(d, bs, tb, &hb, &ob);
            if (bs->n == NBATCH - 1) { /* a stacked pair (lanes of stacked_fast4) in the set */
                g[1].x = v3_add(v3_add(ca, v3_scale(na, sa + sb - 0.01)), v3_scale(uA, 0.3 / v3_norm(uA)));
                g[1].n = na;
                hb = v3(0, 0, 0);
                memset(&ob, 0, sizeof ob);
                tb = dem_pair_contact(d, 0, 1, &hb, &ob);
                batch_keep(d, bs, tb, &hb, &ob);
                g[1].x = cb;
                g[1].n = nb;
            }
            if (bs->n == NBATCH) {
                *nbatch += batch_check(d, bs);
                bs->n = 0;
            }
        }
        /* the law alone: combine_one against dem_combine on one sample and
         * on the same sample three times */
        combine_one(d, -gp[0], v3_sub(pt[0], ca), nr[0], ca, va, wa, g[0].mass, cb, vb, wb, g[1].mass,
                    d->P.mu_ice, &h3, &o3);
        pt[1] = pt[2] = pt[0];
        nr[1] = nr[2] = nr[0];
        gp[1] = gp[2] = gp[0];
        dem_combine(d, 3, pt, nr, gp, ca, va, wa, g[0].mass, cb, vb, wb, g[1].mass, d->P.mu_ice, &h4, &o4);
        used++;
        double fs = d->P.kn * 0.05, ts = fs * (Ra + Rb), es = fs * 0.05;
        const dem_contact_out *A[3] = {&o1, &o3, &o4};
        for (int c = 0; c < 3; c++) {
            const dem_contact_out *x = A[c];
            ij_vec3 df[] = {v3_sub(x->f_el, o2.f_el), v3_sub(x->f_damp, o2.f_damp), v3_sub(x->f_t, o2.f_t)};
            ij_vec3 dt[] = {v3_sub(x->t_el, o2.t_el),   v3_sub(x->t_damp, o2.t_damp), v3_sub(x->t_t, o2.t_t),
                            v3_sub(x->tb_el, o2.tb_el), v3_sub(x->tb_damp, o2.tb_damp), v3_sub(x->tb_t, o2.tb_t)};
            double wf = 0, wt = 0, we = fmax(fabs(x->e_el - o2.e_el), fabs(x->e_t - o2.e_t)) / es;
            for (int q = 0; q < 3; q++) wf = fmax(wf, v3_norm(df[q]) / fs);
            for (int q = 0; q < 6; q++) wt = fmax(wt, v3_norm(dt[q]) / ts);
            ij_vec3 hh = c == 0 ? h1 : c == 1 ? h3 : h4;
            wf = fmax(wf, v3_norm(v3_sub(hh, h2)) / fs);
            if (c == 0) {
                *worst_f = fmax(*worst_f, wf);
                *worst_t = fmax(*worst_t, wt);
                *worst_e = fmax(*worst_e, we);
            } else {
                *worst_law = fmax(*worst_law, fmax(wf, fmax(wt, we)));
            }
        }
    }
    return used;
}

/* A tilted edge pair e (from a zero spring) into the batch sets (the lanes
 * of pair_tilt4 with AVX, a lane whose Newton iteration fails falling back
 * to pair_general: a pair's result must not depend on its lane or block)
 * and its record into *hash (the same in the AVX and baseline builds) */
static void tilted_batch(dem *d, const edge_case *e, batch_set *bs, int *nbatch, unsigned long long *hash,
                         int *ntouch)
{
    ij_vec3 vz = v3(0, 0, 0), hb = vz;
    dem_contact_out ob;
    memset(&ob, 0, sizeof ob);
    set_pair(d, e->ca, e->na, e->Ra, e->sa, v3(0.1, 0, 0), v3(0, 0.1, 0.05), e->cb, e->nb, e->Rb, e->sb, vz,
             v3(0.02, 0, 0));
    const int tb = dem_pair_contact(d, 0, 1, &hb, &ob);
    *ntouch += tb;
    *hash = fnv(*hash, &tb, sizeof tb);
    if (tb) *hash = fnv(*hash, &ob, offsetof(dem_contact_out, touching));
    batch_keep(d, bs, tb, &hb, &ob);
    if (bs->n == NBATCH) {
        *nbatch += batch_check(d, bs);
        bs->n = 0;
    }
}

/* Tilted neighbours edge to edge (0.9 < |na.nb| < 0.999, the projections
 * apart: pair_general's Newton path, edge_newton): the cores are disjoint
 * convex disks with a unique closest pair, and the contact is one sample
 * there. Against dem_combine on the closest pair converged by alternating
 * projections (1e-13 m), for pairs whose closest pair lies within 0.1 rad
 * of the line of centres on both rims (where Newton's method from the rim
 * points towards the other centre converges): the same tolerance as the
 * near-coplanar pairs (the same 1 um test decides). Returns the pairs. */
static int tilted_edge_check(dem *d, double *worst, batch_set *bs, int *nbatch, unsigned long long *hash,
                             int *ntouch)
{
    int used = 0;
    for (int k = 0; k < 200000 && used < 1000; k++) {
        const edge_case e = edge_draw(12);
        const double Ra = e.Ra, Rb = e.Rb, sa = e.sa, sb = e.sb;
        const ij_vec3 na = e.na, nb = e.nb, ca = e.ca, cb = e.cb, dab = e.dab, uA = e.uA;
        if (!(fabs(e.cab) > 0.9 && fabs(e.cab) < 0.999 && v3_norm2(uA) >= (Ra + Rb) * (Ra + Rb))) continue;
        int in;
        ij_vec3 pa, pb;
        edge_converge(&e, 1000000, &pa, &pb, &in);
        tilted_batch(d, &e, bs, nbatch, hash, ntouch);
        /* the rim angles of the closest pair from the line of centres */
        ij_vec3 uB = v3_sub(v3_neg(dab), v3_scale(nb, v3_dot(v3_neg(dab), nb)));
        double ea = v3_dot(v3_sub(pa, ca), uA) / (v3_norm(v3_sub(pa, ca)) * v3_norm(uA));
        double eb = v3_dot(v3_sub(pb, cb), uB) / (v3_norm(v3_sub(pb, cb)) * v3_norm(uB));
        if (!(ea > cos(0.1) && eb > cos(0.1)) || in) continue;
        ij_vec3 pt[1], nr[1];
        double gp[1];
        edge_sample(pa, pb, sa, sb, &pt[0], &nr[0], &gp[0]);
        if (!(gp[0] < -1e-4)) continue;
        ij_vec3 va = v3_scale(runit(), 0.2 * urand()), vb = v3_scale(runit(), 0.2 * urand());
        ij_vec3 wa = v3_scale(runit(), 0.2 * urand()), wb = v3_scale(runit(), 0.2 * urand());
        ij_vec3 hs = v3_scale(runit(), d->P.kn * 1e-3 * urand());
        set_pair(d, ca, na, Ra, sa, va, wa, cb, nb, Rb, sb, vb, wb);
        ij_vec3 h1 = hs, h2 = hs;
        dem_contact_out o1, o2;
        memset(&o1, 0, sizeof o1);
        memset(&o2, 0, sizeof o2);
        int t1 = dem_pair_contact(d, 0, 1, &h1, &o1);
        dem_combine(d, 1, pt, nr, gp, ca, va, wa, d->geo[0].mass, cb, vb, wb, d->geo[1].mass, d->P.mu_ice, &h2, &o2);
        IJ_CHECK(t1 == 1 && o2.touching == 1);
        used++;
        double fs = d->P.kn * 0.05, ts = fs * (Ra + Rb);
        ij_vec3 df[] = {v3_sub(o1.f_el, o2.f_el), v3_sub(o1.f_damp, o2.f_damp), v3_sub(o1.f_t, o2.f_t),
                        v3_sub(h1, h2)};
        ij_vec3 dt[] = {v3_sub(o1.t_el, o2.t_el),   v3_sub(o1.t_damp, o2.t_damp), v3_sub(o1.t_t, o2.t_t),
                        v3_sub(o1.tb_el, o2.tb_el), v3_sub(o1.tb_damp, o2.tb_damp), v3_sub(o1.tb_t, o2.tb_t)};
        for (int q = 0; q < 4; q++) *worst = fmax(*worst, v3_norm(df[q]) / fs);
        for (int q = 0; q < 6; q++) *worst = fmax(*worst, v3_norm(dt[q]) / ts);
    }
    return used;
}

/* More tilted edge pairs for the batches, every other one (alternating) as those of
 * tilted_edge_check (Newton's method converges there) and the others with
 * centres at heights up to +-(sa + sb + 0.5) and offsets up to 0.5 m
 * inside the reach, b then moved along the converged closest pair to
 * overlap by up to 5 cm: mostly with the closest pair off the line of
 * centres or on a face (where Newton's method on the rim angles fails and
 * pair_general's samples decide; with AVX the lanes that fall back, mixed
 * in the blocks with lanes that converge). Returns the pairs with the
 * closest pair > 0.1 rad off the line of centres or on a face, *n the pairs. */
static int tilted_batch_far(dem *d, batch_set *bs, int *nbatch, unsigned long long *hash, int *ntouch, int *n)
{
    int nfar = 0, nmod = 0;
    for (int k = 0; k < 400000 && *n < 4000; k++) {
        edge_case e = edge_draw(12);
        int in;
        ij_vec3 pa, pb;
        const int mod = 2 * nmod <= *n; /* (alternating in the sets) */
        if (mod) {
            const double hz = (e.sa + e.sb + 0.5) * (2 * urand() - 1), ph = 2 * M_PI * urand();
            const double off = e.Ra + e.Rb - 0.5 * urand();
            e.dab = v3(off * cos(ph), off * sin(ph), hz);
            e.cb = v3_add(e.ca, e.dab);
            e.uA = v3_sub(e.dab, v3_scale(e.na, v3_dot(e.dab, e.na)));
            edge_converge(&e, 1000000, &pa, &pb, &in);
            const ij_vec3 r = v3_sub(pa, pb);
            const double dist = v3_norm(r), want = e.sa + e.sb - 0.05 * urand();
            if (!(dist > 1e-3)) continue;
            e.cb = v3_add(e.cb, v3_scale(r, 1.0 - want / dist));
            e.dab = v3_sub(e.cb, e.ca);
            e.uA = v3_sub(e.dab, v3_scale(e.na, v3_dot(e.dab, e.na)));
        }
        if (!(fabs(e.cab) > 0.9 && fabs(e.cab) < 0.999 && v3_norm2(e.uA) >= (e.Ra + e.Rb) * (e.Ra + e.Rb))) continue;
        edge_converge(&e, 1000000, &pa, &pb, &in);
        ij_vec3 uB = v3_sub(v3_neg(e.dab), v3_scale(e.nb, v3_dot(v3_neg(e.dab), e.nb)));
        double ea = v3_dot(v3_sub(pa, e.ca), e.uA) / (v3_norm(v3_sub(pa, e.ca)) * v3_norm(e.uA));
        double eb = v3_dot(v3_sub(pb, e.cb), uB) / (v3_norm(v3_sub(pb, e.cb)) * v3_norm(uB));
        nfar += !(ea > cos(0.1) && eb > cos(0.1)) || in;
        tilted_batch(d, &e, bs, nbatch, hash, ntouch);
        (*n)++;
        nmod += mod;
    }
    return nfar;
}

/* The records' hashes of the three families (stacked, edge-to-edge,
 * tilted edge-to-edge) and their pair counts as one line */
static void hash_line(char *buf, size_t n, int ns, unsigned long long hs, int ne, unsigned long long he, int nt,
                      unsigned long long ht)
{
    snprintf(buf, n, "stacked %d %016llx edge %d %016llx tilted %d %016llx", ns, hs, ne, he, nt, ht);
}

/* "--write FILE": the hash line into FILE (the scalar build's run, the
 * reference); "--expect FILE": the hash line must equal FILE's (the lane
 * build's run against the scalar reference's: the same pairs, the same
 * operations per pair, the same bits) */
static void hash_compare(int argc, char **argv, const char *line)
{
    printf("hashes of the records: %s\n", line);
    if (argc < 3) return;
    if (strcmp(argv[1], "--write") == 0) {
        FILE *fp = fopen(argv[2], "w");
        IJ_CHECK(fp != NULL);
        if (fp) {
            IJ_CHECK(fprintf(fp, "%s\n", line) > 0);
            IJ_CHECK(fclose(fp) == 0);
        }
    } else if (strcmp(argv[1], "--expect") == 0) {
        char want[256] = "";
        FILE *fp = fopen(argv[2], "r");
        IJ_CHECK(fp != NULL);
        if (fp) {
            if (!fgets(want, sizeof want, fp)) want[0] = 0;
            fclose(fp);
        }
        want[strcspn(want, "\n")] = 0;
        if (strcmp(want, line) != 0)
            fprintf(stderr, "dem_pairs: the lanes' records differ from the scalar reference's (%s):\n  lanes:  %s\n"
                            "  scalar: %s\n", argv[2], line, want);
        IJ_CHECK(strcmp(want, line) == 0);
    } else {
        fprintf(stderr, "dem_pairs: unknown option '%s' (--write FILE or --expect FILE)\n", argv[1]);
        IJ_CHECK(0);
    }
}

int main(int argc, char **argv)
{
    ij_test_seed(777);
    dem_fixture f;
    if (fixture_open(&f, yaml) != 0) return 1;
    dem *d = f.d;
    dem_set_uniform_water(d, 90, 0, 0, 0);
    dem_add_floe(d, T1_D, T1_H, v3(5, 0, 110), v3(0, 0, 0), q4(1, 0, 0, 0), v3(0, 0, 0));
    dem_add_floe(d, T1_D, T1_H, v3(15, 0, 110), v3(0, 0, 0), q4(1, 0, 0, 0), v3(0, 0, 0));
    /* floes 2.. hold copies of the pairs for the batch check below */
    for (int m = 0; m < 2 * NBATCH; m++)
        dem_add_floe(d, T1_D, T1_H, v3(25 + 10 * m, 0, 110), v3(0, 0, 0), q4(1, 0, 0, 0), v3(0, 0, 0));
    if (dem_prepare(d) != 0) return 1;
    batch_set bs;
    bs.n = 0;
    int nbatch = 0;
    unsigned long long hash = 14695981039346656037ULL;
    int used = 0, tried = 0, withtilt = 0;
    double worst_f = 0, worst_t = 0, worst_e = 0;
    for (int k = 0; k < 40000 && used < 3000; k++) {
        double Ra = 0.7 + 0.6 * urand(), Rb = 0.7 + 0.6 * urand();
        double sa = 0.2 + 0.2 * urand(), sb = 0.2 + 0.2 * urand();
        double tmax = k % 2 ? 20 : 1.4; /* half of them within 2.9 deg of each other */
        ij_vec3 na = tilted(tmax), nb = tilted(tmax);
        double off = (Ra + Rb) * urand(), ph = 2 * M_PI * urand();
        double ovl = 0.05 * urand();
        ij_vec3 ca = v3(0, 0, 0);
        ij_vec3 dab = v3(off * cos(ph), off * sin(ph), sa + sb - ovl);
        ij_vec3 cb = v3_add(ca, dab);
        /* the fast path's domain: stacked, lens corners exist */
        double cab = v3_dot(na, nb), hn = v3_dot(dab, na), hnb = v3_dot(dab, nb);
        ij_vec3 uA = v3_sub(dab, v3_scale(na, hn)), uB = v3_sub(dab, v3_scale(nb, hnb));
        double um = v3_norm(uA), umb = v3_norm(uB);
        /* (not within 5 cm of internal tangency, where the two crossings
         * merge and the code's Newton start may reach either) */
        if (!(fabs(cab) > 0.9 && um < Ra + Rb && um > fabs(Ra - Rb) + 0.05 && umb > 1e-3)) continue;
        tried++;
        ij_vec3 pt[8], nr[8];
        double gp[8];
        int ns = 0, ok = 1, in;
        ij_vec3 e1 = v3_scale(uA, 1.0 / um), e2 = v3_cross(na, e1);
        /* rim points towards the other centre */
        sample(v3_add(ca, v3_scale(e1, Ra)), 1, cb, nb, Rb, sa, sb, &pt[ns], &nr[ns], &gp[ns], &in);
        ns++;
        sample(v3_add(cb, v3_scale(uB, -Rb / umb)), 0, ca, na, Ra, sa, sb, &pt[ns], &nr[ns], &gp[ns], &in);
        ns++;
        if (1 - cab * cab > 0.0025) { /* rim points nearest the other plane */
            ij_vec3 w = v3_sub(nb, v3_scale(na, cab)), w2 = v3_sub(na, v3_scale(nb, cab));
            double ha = v3_dot(v3_sub(ca, cb), nb), hb = v3_dot(dab, na);
            ij_vec3 P = v3_add(ca, v3_scale(w, (ha > 0 ? -Ra : Ra) / v3_norm(w)));
            sample(P, 1, cb, nb, Rb, sa, sb, &pt[ns], &nr[ns], &gp[ns], &in);
            ok &= in; /* outside: refined by projections in the code, not compared */
            ns++;
            P = v3_add(cb, v3_scale(w2, (hb > 0 ? -Rb : Rb) / v3_norm(w2)));
            sample(P, 0, ca, na, Ra, sa, sb, &pt[ns], &nr[ns], &gp[ns], &in);
            ok &= in;
            ns++;
            withtilt++;
        }
        /* corners: g(phi) = (in-plane distance of the projection)^2 - Rb^2
         * along a's rim, sign changes bracketed on 3600 steps, bisected */
        int nc = 0;
        double roots[4];
        for (int m = 0; m < 3600 && nc < 4; m++) {
            double p0 = 2 * M_PI * m / 3600, p1 = 2 * M_PI * (m + 1) / 3600;
            double g0, g1;
            for (int q = 0; q < 2; q++) {
                double p = q ? p1 : p0;
                ij_vec3 P = v3_add(ca, v3_add(v3_scale(e1, Ra * cos(p)), v3_scale(e2, Ra * sin(p))));
                ij_vec3 r = v3_sub(P, cb);
                r = v3_sub(r, v3_scale(nb, v3_dot(r, nb)));
                *(q ? &g1 : &g0) = v3_norm2(r) - Rb * Rb;
            }
            if ((g0 > 0) != (g1 > 0)) {
                for (int it = 0; it < 60; it++) {
                    double pm = 0.5 * (p0 + p1);
                    ij_vec3 P = v3_add(ca, v3_add(v3_scale(e1, Ra * cos(pm)), v3_scale(e2, Ra * sin(pm))));
                    ij_vec3 r = v3_sub(P, cb);
                    r = v3_sub(r, v3_scale(nb, v3_dot(r, nb)));
                    double gm = v3_norm2(r) - Rb * Rb;
                    if ((gm > 0) == (g0 > 0)) {
                        p0 = pm;
                        g0 = gm;
                    } else {
                        p1 = pm;
                    }
                }
                roots[nc++] = 0.5 * (p0 + p1);
            }
        }
        if (nc != 2 || !ok) continue; /* tangent or degenerate crossings: not compared */
        for (int q = 0; q < 2; q++) {
            ij_vec3 P = v3_add(ca, v3_add(v3_scale(e1, Ra * cos(roots[q])), v3_scale(e2, Ra * sin(roots[q]))));
            /* on the cylinder: the projection is on b's rim, take it as inside */
            sample(P, 1, cb, nb, Rb, sa, sb, &pt[ns], &nr[ns], &gp[ns], &in);
            ns++;
        }
        /* the code under test */
        ij_vec3 va = v3_scale(runit(), 0.2 * urand()), vb = v3_scale(runit(), 0.2 * urand());
        ij_vec3 wa = v3_scale(runit(), 0.2 * urand()), wb = v3_scale(runit(), 0.2 * urand());
        set_pair(d, ca, na, Ra, sa, va, wa, cb, nb, Rb, sb, vb, wb);
        dem_geo *g = d->geo;
        ij_vec3 h1 = v3(0, 0, 0), h2 = v3(0, 0, 0);
        dem_contact_out o1, o2;
        memset(&o1, 0, sizeof o1);
        memset(&o2, 0, sizeof o2);
        int t1 = dem_pair_contact(d, 0, 1, &h1, &o1);
        dem_combine(d, ns, pt, nr, gp, ca, va, wa, g[0].mass, cb, vb, wb, g[1].mass, d->P.mu_ice, &h2, &o2);
        IJ_CHECK(t1 == o2.touching);
        hash = fnv(hash, &o1, offsetof(dem_contact_out, touching)); /* the fields, not the padding */
        hash = fnv(hash, &o1.touching, sizeof o1.touching);
        hash = fnv(hash, &h1, sizeof h1);
        /* the pair (and, once in a set, one with concentric projections,
         * which the lanes send to the general path) into the batch set */
        batch_keep(d, &bs, t1, &h1, &o1);
        if (bs.n == NBATCH - 1) {
            g[1].x = v3_add(ca, v3_scale(na, sa + sb - 0.01));
            ij_vec3 h3 = v3(0, 0, 0);
            dem_contact_out o3;
            memset(&o3, 0, sizeof o3);
            int t3 = dem_pair_contact(d, 0, 1, &h3, &o3);
            batch_keep(d, &bs, t3, &h3, &o3);
            g[1].x = cb;
        }
        if (bs.n == NBATCH) {
            nbatch += batch_check(d, &bs);
            bs.n = 0;
        }
        if (!o2.touching) continue;
        used++;
        double fs = d->P.kn * 0.05, ts = fs * (Ra + Rb), es = fs * 0.05;
        ij_vec3 df[] = {v3_sub(o1.f_el, o2.f_el), v3_sub(o1.f_damp, o2.f_damp), v3_sub(o1.f_t, o2.f_t)};
        ij_vec3 dt[] = {v3_sub(o1.t_el, o2.t_el),   v3_sub(o1.t_damp, o2.t_damp), v3_sub(o1.t_t, o2.t_t),
                        v3_sub(o1.tb_el, o2.tb_el), v3_sub(o1.tb_damp, o2.tb_damp), v3_sub(o1.tb_t, o2.tb_t)};
        for (int q = 0; q < 3; q++) worst_f = fmax(worst_f, v3_norm(df[q]) / fs);
        for (int q = 0; q < 6; q++) worst_t = fmax(worst_t, v3_norm(dt[q]) / ts);
        worst_e = fmax(worst_e, fabs(o1.e_el - o2.e_el) / es);
    }
    printf("stacked pairs: %d compared (%d in the domain, %d tilted > 2.9 deg); worst relative differences: "
           "force %.3g, torque %.3g, energy %.3g\n",
           used, tried, withtilt, worst_f, worst_t, worst_e);
    printf("batches: %d sets of %d pairs, each evaluated in %d orders and splits, bit-identical to one at a time\n",
           nbatch, NBATCH, NORDERS);
    IJ_CHECK(nbatch > 100);
    IJ_CHECK(used > 1000);
    IJ_CHECK(withtilt > 300);
    IJ_CHECK(worst_f < 1e-8);
    IJ_CHECK(worst_t < 1e-8);
    IJ_CHECK(worst_e < 1e-8);
    double ef = 0, et = 0, ee = 0, el = 0;
    int nebatch = 0;
    unsigned long long ehash = 14695981039346656037ULL;
    bs.n = 0;
    int nedge = edge_check(d, &ef, &et, &ee, &el, &bs, &nebatch, &ehash);
    printf("edge-to-edge pairs: %d compared; worst relative differences against the converged pair: force %.3g, "
           "torque %.3g, energy %.3g; combine_one against the general law (1 and 3 equal samples): %.3g\n",
           nedge, ef, et, ee, el);
    printf("edge-to-edge pairs stopped on the first round trip: %d, with the Newton start: %d\n", edge_trips[1],
           edge_trips[0]);
    printf("edge batches: %d sets of %d pairs (7 edge-to-edge, 1 stacked), each in %d orders and splits, "
           "bit-identical to one at a time\n",
           nebatch, NBATCH, NORDERS);
    IJ_CHECK(nebatch > 100);
    IJ_CHECK(nedge > 1000);
    IJ_CHECK(edge_trips[0] > 20 && edge_trips[1] > 20);
    IJ_CHECK(ef < 1e-5);
    IJ_CHECK(et < 1e-5);
    IJ_CHECK(ee < 1e-5);
    IJ_CHECK(el < 1e-12);
    double tw = 0;
    int ntbatch = 0, nttouch = 0, ntfar = 0;
    unsigned long long thash = 14695981039346656037ULL;
    bs.n = 0;
    int ntilt = tilted_edge_check(d, &tw, &bs, &ntbatch, &thash, &nttouch);
    int ntdrawn = 0;
    ntfar = tilted_batch_far(d, &bs, &ntbatch, &thash, &nttouch, &ntdrawn);
    printf("tilted edge-to-edge pairs (2.6-24 deg): %d compared; worst relative difference against one sample at "
           "the converged pair: %.3g\n", ntilt, tw);
    printf("tilted edge batches: %d sets of %d pairs (%d touching; of %d pairs, half with heights up to sa + sb + 0.5, "
           "%d with the closest pair > 0.1 rad off the line of centres or on a face), each in %d orders and splits, "
           "bit-identical to one at a time\n",
           ntbatch, NBATCH, nttouch, ntdrawn, ntfar, NORDERS);
    IJ_CHECK(ntbatch > 100);
    IJ_CHECK(ntfar > 500 && ntdrawn - ntfar > 500); /* lanes of both kinds, mixed in the blocks */
    IJ_CHECK(ntilt > 500);
    IJ_CHECK(tw < 1e-5);
    char line[256];
    hash_line(line, sizeof line, tried, hash, nedge, ehash, ntdrawn + ntilt, thash);
    hash_compare(argc, argv, line);
    fixture_close(&f);
    return ij_test_finish("dem_pairs");
}
