/* Stage tables and two-layer section hydraulics (see flow_section.h and
 * docs/model.md (part 2) sections 3-5). */
#include "flow_section.h"

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "ij_log.h"

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

void flow_geom_free(flow_geom *g)
{
    free(g->off);
    free(g->cnt);
    free(g->z);
    free(g->A);
    free(g->B);
    free(g->P);
    free(g->dB);
    free(g->dP);
    memset(g, 0, sizeof *g);
}

int flow_geom_build(flow_geom *g, const ij_channel *ch)
{
    memset(g, 0, sizeof *g);
    const int n = ch->n, np = ch->np;
    size_t rows = (size_t)n * (size_t)np;
    g->n = n;
    g->off = calloc((size_t)n, sizeof(int));
    g->cnt = calloc((size_t)n, sizeof(int));
    g->z = calloc(rows, sizeof(double));
    g->A = calloc(rows, sizeof(double));
    g->B = calloc(rows, sizeof(double));
    g->P = calloc(rows, sizeof(double));
    g->dB = calloc(rows, sizeof(double));
    g->dP = calloc(rows, sizeof(double));
    double *zs = malloc((size_t)np * sizeof(double));
    if (!g->off || !g->cnt || !g->z || !g->A || !g->B || !g->P || !g->dB || !g->dP || !zs) {
        free(zs);
        flow_geom_free(g);
        ij_error("flow: out of memory for the stage tables of %d sections", n);
        return -1;
    }
    int row = 0;
    for (int i = 0; i < n; i++) {
        memcpy(zs, ch->pz + (size_t)i * np, (size_t)np * sizeof(double));
        qsort(zs, (size_t)np, sizeof(double), cmp_double);
        int m = 0;
        for (int k = 0; k < np; k++) /* unique elevations; 1e-9 m merges float noise */
            if (m == 0 || zs[k] > zs[m - 1] + 1e-9) zs[m++] = zs[k];
        g->off[i] = row;
        g->cnt[i] = m;
        for (int k = 0; k < m; k++) {
            double z0 = zs[k];
            /* B and P are linear on [z_k, z_k+1): read their slopes at two
             * interior points, so values at the breakpoint itself (where a
             * flat segment is "just dry") do not matter. */
            double dz = (k + 1 < m) ? zs[k + 1] - z0 : 1.0;
            ij_wet w0, w1, w2;
            ij_section_wet(ch, i, z0, &w0);
            ij_section_wet(ch, i, z0 + 0.25 * dz, &w1);
            ij_section_wet(ch, i, z0 + 0.75 * dz, &w2);
            double sB = (w2.top_width - w1.top_width) / (0.5 * dz);
            double sP = (w2.perimeter - w1.perimeter) / (0.5 * dz);
            g->z[row] = z0;
            g->A[row] = k == 0 ? 0.0 : w0.area;
            g->B[row] = w1.top_width - sB * 0.25 * dz;
            g->P[row] = w1.perimeter - sP * 0.25 * dz;
            g->dB[row] = sB;
            g->dP[row] = sP;
            row++;
        }
    }
    free(zs);
    return 0;
}

void flow_geom_eval(const flow_geom *g, int i, double H, flow_wet *w)
{
    const int o = g->off[i], m = g->cnt[i];
    const double *z = g->z + o;
    if (!(H > z[0])) {
        w->A = 0;
        w->B = g->B[o];
        w->P = g->P[o];
        w->dB = g->dB[o];
        w->dP = g->dP[o];
        return;
    }
    int lo = 0, hi = m - 1; /* largest k with z[k] <= H */
    while (lo < hi) {
        int mid = (lo + hi + 1) / 2;
        if (z[mid] <= H) lo = mid;
        else hi = mid - 1;
    }
    const int r = o + lo;
    const double s = H - z[lo];
    w->B = g->B[r] + g->dB[r] * s;
    w->P = g->P[r] + g->dP[r] * s;
    w->A = g->A[r] + (g->B[r] + 0.5 * g->dB[r] * s) * s;
    w->dB = g->dB[r];
    w->dP = g->dP[r];
}

double flow_geom_level(const flow_geom *g, int i, double area)
{
    const int o = g->off[i], m = g->cnt[i];
    if (!(area > 0)) return g->z[o];
    int lo = 0, hi = m - 1; /* largest k with A[k] <= area (A increases with z) */
    while (lo < hi) {
        int mid = (lo + hi + 1) / 2;
        if (g->A[o + mid] <= area) lo = mid;
        else hi = mid - 1;
    }
    const int r = o + lo;
    /* A_k + B_k s + dB_k s^2/2 = area, the root without cancellation */
    double dA = area - g->A[r], B = g->B[r], disc = B * B + 2 * g->dB[r] * dA;
    double den = B + sqrt(disc > 0 ? disc : 0);
    return g->z[lo + o] + (den > 0 ? 2 * dA / den : 0);
}

double flow_composite_n(double n_b, double n_i, double w)
{
    double nb15 = n_b * sqrt(n_b), ni15 = n_i * sqrt(n_i);
    return pow((1 - 0.5 * w) * nb15 + 0.5 * w * ni15, 2.0 / 3.0);
}

/* Fractional powers: K = A^(5/3) P^(-2/3) / n is computed as
 * A (A / (P n^1.5))^(2/3), one cbrt, several times cheaper than two pow
 * calls (perf: two pow calls would be the largest single cost of a step). */

/* Cube root, correctly rounded in all but rare cases (error < 0.667 ulp):
 * the algorithm of FreeBSD/musl libm (s_cbrt.c, Bruce D. Evans; MIT/BSD
 * licence). An estimate to 5 bits from the exponent bits divided by 3, a
 * polynomial to 23 bits, rounding to 32 bits, then one Newton step in
 * double. glibc's cbrt goes through frexp and scalbn calls (perf: 15 % of a
 * step with it); this is inline and branch-light. Tested against libm's cbrt
 * and against t^3 = x (tests/flow/test_flow_section.c). */
static inline double fast_cbrt(double x)
{
    static const uint32_t B1 = 715094163, /* (1023 - 1023/3 - 0.03306235651) * 2^20 */
        B2 = 696219795;                   /* (1023 - 1023/3 - 54/3 - 0.03306235651) * 2^20 */
    static const double P0 = 1.87595182427177009643, P1 = -1.88497979543377169875,
                        P2 = 1.621429720105354466140, P3 = -0.758397934778766047437,
                        P4 = 0.145996192886612446982;
    union {
        double f;
        uint64_t i;
    } u = {x};
    double r, s, t, w;
    uint32_t hx = (uint32_t)(u.i >> 32) & 0x7fffffff;
    if (hx >= 0x7ff00000) return x + x; /* NaN, inf */
    if (hx < 0x00100000) {              /* zero or subnormal */
        u.f = x * 0x1p54;
        hx = (uint32_t)(u.i >> 32) & 0x7fffffff;
        if (hx == 0) return x;
        hx = hx / 3 + B2;
    } else {
        hx = hx / 3 + B1;
    }
    u.i &= (uint64_t)1 << 63;
    u.i |= (uint64_t)hx << 32;
    t = u.f;
    /* |1/cbrt(x) - p(t)| < 2^-23.5 with the polynomial p of the 5-bit t */
    r = (t * t) * (t / x);
    t = t * ((P0 + r * (P1 + r * P2)) + ((r * r) * r) * (P3 + r * P4));
    /* round t away from zero to 23 bits: t*t is then exact */
    u.f = t;
    u.i = (u.i + 0x80000000) & 0xffffffffc0000000ULL;
    t = u.f;
    /* one Newton step to 53 bits, error < 0.667 ulp */
    s = t * t;
    r = x / s;
    w = t + t;
    r = (r - t) / (w + r);
    t = t + t * r;
    return t;
}

double flow_cbrt(double x) { return fast_cbrt(x); }

/* Smoothstep 3s^2 - 2s^3 on s in [0,1] and its derivative. */
static double smoothstep(double s, double *ds)
{
    if (s <= 0) {
        *ds = 0;
        return 0;
    }
    if (s >= 1) {
        *ds = 0;
        return 1;
    }
    *ds = 6 * s * (1 - s);
    return s * s * (3 - 2 * s);
}

void flow_section_hyd(const flow_geom *g, int i, double z_bed, double n_b,
                      const flow_sec_par *par, const flow_sec_ice *ice, double H, double Q,
                      flow_hyd *h)
{
    flow_wet wh;
    flow_geom_eval(g, i, H, &wh);
    h->Atot = wh.A;
    if (!ice || !ice->present) {
        /* Eq 1: open water. K = A^(5/3) P^(-2/3) / n_b. */
        h->Aw = wh.A;
        h->dAw = wh.B;
        h->Ao = wh.A;
        h->Aig = 0;
        h->Ks = h->Kov = 0;
        h->Qc = h->dQc = 0;
        h->n_c15 = n_b * sqrt(n_b);
        h->bottom = h->top = H;
        if (wh.A > 0) {
            double r = wh.A / (wh.P * n_b * sqrt(n_b)); /* K = A (A / (P n^1.5))^(2/3) */
            h->Ko = wh.A * fast_cbrt(r * r);
            h->dK = h->Ko * (5.0 / 3.0 * wh.B / wh.A - 2.0 / 3.0 * wh.dP / wh.P);
        } else {
            h->Ko = h->dK = 0;
        }
        h->K = h->Ko;
        h->dKdQ = 0;
        h->w = 0;
        return;
    }
    /* Ice bottom and top at this stage, and their derivatives by H. */
    double b, t, db, dt;
    if (ice->floating) {
        b = H - ice->b;
        t = H + ice->t;
        db = dt = 1;
    } else {
        b = ice->b;
        t = ice->t;
        db = dt = 0;
    }
    h->bottom = b;
    h->top = t;
    /* y: top of the open under-ice layer; grounded ice (b <= z_bed) leaves
     * none: y = z_bed, A(y) = 0, so K_o = 0 smoothly (K_o ~ (b - z_bed)^(5/3)). */
    double y = H < b ? H : b, dy = H < b ? 1 : db;
    if (y <= z_bed) {
        y = z_bed;
        dy = 0;
    }
    /* u: top of the wet part of the ice layer. */
    double u = H < t ? H : t, du = H < t ? 1 : dt;
    if (u < y) {
        u = y;
        du = dy;
    }
    flow_wet wy, wu;
    flow_geom_eval(g, i, y, &wy);
    flow_geom_eval(g, i, u, &wu);
    /* Gross wet ice area and the water in the section (all of A(H) but the
     * solid ice below the surface). */
    double Aig = wu.A - wy.A;
    double dAig = wu.B * du - wy.B * dy;
    h->Aw = wh.A - (1 - ice->e) * Aig;
    h->dAw = wh.B - (1 - ice->e) * dAig;

    /* Ice friction weight ww = c * w: c fades the ice friction in over
     * contact_depth of immersion; w applies the composite n only where the ice
     * is slower than the water (paper, before eq 2), fading in over du of
     * excess speed. Water speed: the section mean Q/Aw, so that w does not
     * depend on the conveyance it modifies. Both are smoothsteps, so K is C1
     * and Newton sees the switch. */
    /* (reciprocals: a division is several multiplications' time, perf) */
    const double icd = 1 / par->contact_depth, idu = 1 / par->du;
    const double iAw = h->Aw > 0 ? 1 / h->Aw : 0;
    double dcs, c = smoothstep((H - b) * icd, &dcs);
    double dc = dcs * (1 - db) * icd;
    double Uw = Q * iAw;
    double sg = Uw >= 0 ? 1.0 : -1.0;
    /* Excess speed sign(U) (U - u_i) = |U| - sign(U) u_i. For ice moving
     * against the water (sign(U) u_i < 0) it is |U|: the friction fades in
     * over du of water speed, as at rest, not at once. Otherwise it jumps by
     * 2 u_i where the water reverses under moving ice (from "ice faster than
     * the water", weight 0, to "water against the ice", weight 1), and K
     * with it, which no Newton iteration converges across; this way the
     * weight goes continuously through 0 there. Ice moving with the water,
     * and water faster than du against the ice, take the weight of the
     * excess speed itself. */
    const double ui = sg * ice->ui < 0 ? 0 : ice->ui;
    double dws, w = smoothstep(sg * (Uw - ui) * idu, &dws);
    double dw_dQ = dws * sg * idu * iAw;
    double dw_dH = -dws * sg * idu * Q * h->dAw * (iAw * iAw);
    /* cov: the fraction of the width under ice (DEM subsections holding
     * floes). A few floes in a section are a thin equivalent layer (their
     * gross volume spread over the width) whose friction acts on the covered
     * fraction only, so ice arriving in a section changes K gradually. */
    const double cov = ice->cov;
    double ww = w * c * cov, dww = (w * dc + c * dw_dH) * cov, dww_dQ = c * dw_dQ * cov;
    h->w = ww;

    /* Eq 2-3: under-ice layer. Ice adds its width B(y) to the wetted perimeter;
     * Sabaneev's composite n (docs/model.md, eq 3) with the weight ww. */
    double nb15 = n_b * sqrt(n_b), ni15 = par->n_ice * sqrt(par->n_ice);
    double n3 = (1 - 0.5 * ww) * nb15 + 0.5 * ww * ni15; /* n_c^(3/2) */
    double Po = wy.P + ww * wy.B;
    double Ko = 0, dKo = 0, dKo_dQ = 0;
    if (wy.A > 0 && Po > 0) {
        const double iPo = 1 / Po, in3 = 1 / n3;
        double r = wy.A * iPo * in3; /* one cbrt: K = A (A / (P n_c^1.5))^(2/3) */
        Ko = wy.A * fast_cbrt(r * r);
        /* d ln K_o / d ww: the ice perimeter and the composite n */
        double dlnK_dww = -2.0 / 3.0 * wy.B * iPo - (2.0 / 3.0) * 0.5 * (ni15 - nb15) * in3;
        dKo = Ko * (5.0 / 3.0 * wy.B * dy / wy.A - 2.0 / 3.0 * (wy.dP + ww * wy.dB) * dy * iPo) +
              Ko * dlnK_dww * dww;
        dKo_dQ = Ko * dlnK_dww * dww_dQ;
    }
    /* Eq 4: seepage through the wet gross ice area. */
    double Ks = ice->lam * Aig, dKs = ice->lam * dAig;
    /* Water over the top of the ice (submerged or overtopped mass): a wide
     * open layer, R = A_ov / B(H), bed n. */
    double Kov = 0, dKov = 0;
    double Aov = wh.A - wu.A;
    if (Aov > 0 && wh.B > 0) {
        double dAov = wh.B - wu.B * du;
        double r = Aov / (wh.B * n_b * sqrt(n_b));
        Kov = Aov * fast_cbrt(r * r);
        dKov = Kov * (5.0 / 3.0 * dAov / Aov - 2.0 / 3.0 * wh.dB / wh.B);
    }
    h->Ko = Ko;
    h->Ks = Ks;
    h->Kov = Kov;
    h->K = Ko + Ks + Kov;
    h->dK = dKo + dKs + dKov;
    h->dKdQ = dKo_dQ;
    h->Ao = wy.A;
    h->Aig = Aig;
    h->n_c15 = n3;
    /* The paper's fourth regime: the water in the voids of moving ice moves
     * with it, e u_i A_ig; the seepage law (eq 4) conveys the rest relative
     * to the ice, so the layers share the friction slope of Q - Qc. */
    h->Qc = ice->e * ice->ui * Aig;
    h->dQc = ice->e * ice->ui * dAig;
}

int flow_section_normal_stage(const flow_geom *g, int i, double z_bed, double n_bed,
                              const flow_sec_par *par, const flow_sec_ice *ice, double Q,
                              double S, double *H)
{
    const double sS = sqrt(S);
    flow_hyd h;
    double lo = z_bed, hi = z_bed + 1.0;
    for (;;) {
        flow_section_hyd(g, i, z_bed, n_bed, par, ice, hi, Q, &h);
        if (h.K * sS + h.Qc >= Q) break; /* (Qc: carried in the voids) */
        lo = hi;
        hi = z_bed + 2 * (hi - z_bed);
        if (hi > z_bed + 1e4) return -1;
    }
    /* K(H) is increasing; bisection to 1e-13 m relative bracket, robust at the
     * kinks (ice bottom, ice top) where Newton could cycle. */
    for (int it = 0; it < 200 && hi - lo > 1e-13 * (1 + fabs(hi)); it++) {
        double mid = 0.5 * (lo + hi);
        flow_section_hyd(g, i, z_bed, n_bed, par, ice, mid, Q, &h);
        if (h.K * sS + h.Qc < Q) lo = mid;
        else hi = mid;
    }
    *H = 0.5 * (lo + hi);
    return 0;
}
