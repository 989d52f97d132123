/* The section aggregation, eqs 7-10: the ice of each flow section
 * (thickness, concentration, velocity, the forces on the water) from the
 * floes that lie in it. */
#include "dem_internal.h"
#include "dem_law.h"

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

/* ---- section aggregation, eqs 7-10 -------------------------------------------- */

/* Section aggregation (eqs 7-10), evaluated on a cloud-in-cell assignment.
 *
 * Eq 8 puts a floe in the section that holds its centre. With 3 m sections
 * and 2.6 m floes that makes every section's ice volume jump by a whole floe
 * as a centre crosses a section boundary, and a drifting pack (whose rows
 * cross together) then pumps the water: the displaced volume jumps, and so
 * does the discharge. So each floe is shared between the two sections around
 * its centre with the linear (cloud-in-cell) weights w = 1 - |x - x_s|/dx:
 * the volume per section is then continuous in the floe positions, and the
 * sum over sections is still exactly the ice volume.
 *
 * Pass 1 (eqs 7-9 as in the paper, centres): per section s and transverse
 * subsection j, the envelope Zmax_j - Zmin_j of the floes centred there and
 * their volume give the porosity e_sj of that bin (eq 9 per bin).
 * Pass 2 (weights): floe k, in bin (s0, j), adds w V_k to the solid volume,
 * w V_k/(1 - e_s0j) to the gross volume V' (its share of the bin's envelope),
 * w to the count n_j and w (Zmin_s0j - Zbed_j) to the sum of eq 10 of each of
 * its two sections. Then e_s = 1 - V_s/V'_s (eq 9), ibp_s by eq 10, and the
 * equivalent layer for the hydraulic model: top = ibp + V'_s/(dx T), T the
 * water-surface width, and the covered fraction of T (subsections holding at
 * least one floe's weight). */
/* 3 s^2 - 2 s^3 on [0, 1], 0 below, 1 above (ds: its derivative). */
static double smoothstep01(double x, double *ds)
{
    if (x <= 0) return *ds = 0, 0.0;
    if (x >= 1) return *ds = 0, 1.0;
    *ds = 6 * x * (1 - x);
    return x * x * (3 - 2 * x);
}

/* The top t of a layer from z0 holding the area a in section s:
 * A(t) - A(z0) = a (A of ij_section_wet, glass walls above the banks;
 * increasing in t: bracket, then bisection to 1e-12 m). */
static double layer_top(const ij_channel *ch, int s, double z0, double a)
{
    ij_wet w;
    ij_section_wet(ch, s, z0, &w);
    const double target = w.area + a;
    double lo = z0, hi = z0 + 1;
    for (int k = 0; k < 60; k++) {
        ij_section_wet(ch, s, hi, &w);
        if (w.area >= target) break;
        lo = hi;
        hi = z0 + 2 * (hi - z0);
    }
    for (int k = 0; k < 100 && hi - lo > 1e-12; k++) {
        double m = 0.5 * (lo + hi);
        ij_section_wet(ch, s, m, &w);
        if (w.area < target) lo = m;
        else hi = m;
    }
    return 0.5 * (lo + hi);
}

/* The aggregation's work arrays: per bin (section s, strip j: s J + j),
 * per section and per floe. */
typedef struct {
    int n, J;                          /* sections, strips a section */
    size_t nb;                         /* bins, n J */
    double sdx;                        /* m, section spacing */
    int *cnt;                          /* floes binned by centre */
    double *vol, *zmax, *zmin;         /* their volume; the bin's top and bottom (eq 7) */
    double *zbj;                       /* the bed at the strip's centre */
    double *clr;                       /* eq 10: lowest floe bottom above its own bed */
    double *wcnt;                      /* pass 2: CIC weight per bin */
    double *sv, *sg, *sw, *sb, *smv;   /* per section: eq 8, eq 7 share, n_j and eq 10's sums, momentum */
    double *yr_s, *dy_s;               /* per section: right bank, strip width */
    int *bin;                          /* per floe: its bin (-1: outside) */
    double *fhz, *fcl;                 /* per floe: half height, clearance above its bed */
} sec_work;

/* The sections' strips: right bank, width and the bed at each strip's
 * centre. */
static void sec_strips(const dem *d, sec_work *W)
{
    const int n = W->n, J = W->J;
    double *const yr_s = W->yr_s, *const dy_s = W->dy_s, *const zbj = W->zbj;
#pragma omp parallel for schedule(static) if (n > 64)
    for (int s = 0; s < n; s++) {
        double yr, yl, zb_sec;
        if (d->ch) {
            yr = d->ch->py[(size_t)s * d->ch->np];
            yl = d->ch->py[(size_t)s * d->ch->np + d->ch->np - 1];
            zb_sec = d->ch->z_bed[s];
        } else {
            yr = d->wall_ymin;
            yl = d->wall_ymax;
            zb_sec = 0;
            dem_bed_height(d, d->sx[s], 0.5 * (yr + yl), &zb_sec);
        }
        yr_s[s] = yr;
        dy_s[s] = (yl - yr) / J;
        for (int j = 0; j < J; j++) {
            double yc = yr + (j + 0.5) * dy_s[s], z = zb_sec;
            if (d->ch) z = ij_channel_bed_z(d->ch, d->sx[s], yc);
            else dem_bed_height(d, d->sx[s], yc, &z);
            zbj[(size_t)s * J + j] = z;
        }
    }
}

/* Pass 1: bins by centre (eqs 7-9 per bin); each floe's half height and
 * clearance first (fcl: the floe's own), then the bins' sums */
static void sec_bin_floes(const dem *d, sec_work *W)
{
    const int n = W->n, J = W->J;
    const double sdx = W->sdx;
    const double *const yr_s = W->yr_s, *const dy_s = W->dy_s, *const zbj = W->zbj;
    int *const bin = W->bin, *const cnt = W->cnt;
    double *const fhz = W->fhz, *const fcl = W->fcl;
    double *const vol = W->vol, *const zmax = W->zmax, *const zmin = W->zmin, *const clr = W->clr;
    const int nf = d->n;
#pragma omp parallel for schedule(static) if (nf > 512)
    for (int i = 0; i < nf; i++) {
        ij_vec3 c = d->x[i];
        bin[i] = -1;
        int s = n > 1 ? (int)floor((c.x - d->sx[0]) / sdx + 0.5) : 0;
        if (s < 0 || s >= n) continue;
        double span = dy_s[s] * J;
        int j = span > 0 ? (int)floor((c.y - yr_s[s]) / span * J) : 0;
        if (j < 0) j = 0;
        if (j >= J) j = J - 1;
        double hz = d->r1[i] * sqrt(fmax(0.0, 1 - d->ez[i].z * d->ez[i].z)) + d->r2[i];
        size_t b = (size_t)s * J + j;
        bin[i] = (int)b;
        fhz[i] = hz;
        /* eq 10 against the bed under the floe: the floe's underside on the
         * vertical through its centre (R2/|n_z|, at most its half height:
         * 0 for a floe lying on a plane bed of any slope) above the bed
         * there (ij_channel_bed_z), not against the subsection's centre */
        double zbk = zbj[b];
        if (d->ch) zbk = ij_channel_bed_z(d->ch, c.x, c.y);
        else dem_bed_height(d, c.x, c.y, &zbk);
        double nz = fabs(d->ez[i].z), under = nz * hz > d->r2[i] ? d->r2[i] / nz : hz;
        fcl[i] = c.z - under - zbk;
    }
    for (int i = 0; i < nf; i++) {
        if (bin[i] < 0) continue;
        const size_t b = (size_t)bin[i];
        const double cz = d->x[i].z, hz = fhz[i];
        cnt[b]++;
        vol[b] += d->vol[i];
        zmax[b] = fmax(zmax[b], cz + hz);
        zmin[b] = fmin(zmin[b], cz - hz);
        clr[b] = fmin(clr[b], fcl[i]);
    }
}

/* Eq 7's mean top and bottom surfaces of each bin: the mean of the floe
 * tops weighted by how little of each floe is covered by higher floes
 * of the bin, and of the bottoms by how little lies under lower ones.
 * Floe q covers floe k by P(d) Z(z_q - z_k): P = 1 when q's centre is
 * within half of k's outer radius R of k's (plan distance d), 0 beyond
 * R; Z = 0 when q is not higher, 1 when it is higher by k's thickness h
 * (smoothsteps between, so the surfaces move continuously with the
 * floes); k's top weight is the product of (1 - P Z) over the bin.
 * Exact for one layer of floes at any heights (no plan overlap: weights
 * 1) and for stacks (the covered floes weigh 0), where the envelope
 * (highest top, lowest bottom) counts every step of the surface as ice
 * thickness. */
static int sec_mean_surfaces(const dem *d, sec_work *W)
{
    const size_t nb = W->nb;
    int *const cnt = W->cnt;
    const int *const bin = W->bin;
    double *const zmax = W->zmax, *const zmin = W->zmin;
    int *off = calloc(nb + 1, sizeof(int)), *lst = malloc((size_t)(d->n > 0 ? d->n : 1) * sizeof(int));
    if (!off || !lst) {
        free(off), free(lst);
        ij_error("dem_get_ice: out of memory");
        return -1;
    }
    for (size_t b = 0; b < nb; b++) off[b + 1] = off[b] + cnt[b];
    for (int i = 0; i < d->n; i++) /* (in floe order: deterministic) */
        if (bin[i] >= 0) lst[off[bin[i]] + --cnt[bin[i]]] = i;
    for (size_t b = 0; b < nb; b++) cnt[b] = off[b + 1] - off[b];
#pragma omp parallel for schedule(dynamic, 16) if (nb > 256)
    for (size_t b = 0; b < nb; b++) {
        const int m = off[b + 1] - off[b];
        if (m < 2 || !d->mean_surfaces) continue; /* one floe: its own top and bottom */
        const int *L = lst + off[b];
        double st = 0, swt = 0, sbt = 0, swb = 0;
        for (int p = 0; p < m; p++) {
            const int k = L[p];
            const ij_vec3 ck = d->x[k];
            const double R = d->rout[k], ih = 0.5 / d->r2[k];
            double wt = 1, wb = 1;
            for (int q = 0; q < m; q++) {
                if (q == p) continue;
                const ij_vec3 cq = d->x[L[q]];
                double dxh = cq.x - ck.x, dyh = cq.y - ck.y, d2 = dxh * dxh + dyh * dyh;
                if (d2 >= R * R) continue;
                double ds, P = smoothstep01(2 * (R - sqrt(d2)) / R, &ds);
                double dz = (cq.z - ck.z) * ih;
                if (dz > 0) wt *= 1 - P * smoothstep01(dz, &ds);
                else wb *= 1 - P * smoothstep01(-dz, &ds);
            }
            double hz = d->r1[k] * sqrt(fmax(0.0, 1 - d->ez[k].z * d->ez[k].z)) + d->r2[k];
            st += wt * (ck.z + hz), swt += wt;
            sbt += wb * (ck.z - hz), swb += wb;
        }
        /* (the highest floe has top weight 1, the lowest bottom weight 1) */
        zmax[b] = st / swt;
        zmin[b] = sbt / swb;
    }
    free(off), free(lst);
    return 0;
}

/* Pass 2: the cloud-in-cell shares of every floe in the sections
 * (eqs 7-10 sums; floe order: deterministic). */
static void sec_shares(const dem *d, sec_work *W)
{
    const int n = W->n, J = W->J;
    const double sdx = W->sdx;
    const int *const bin = W->bin;
    const double *const yr_s = W->yr_s, *const dy_s = W->dy_s;
    const double *const zmax = W->zmax, *const zmin = W->zmin, *const vol = W->vol, *const clr = W->clr;
    double *const sv = W->sv, *const sg = W->sg, *const sw = W->sw, *const sb = W->sb, *const smv = W->smv;
    double *const wcnt = W->wcnt;
    for (int i = 0; i < d->n; i++) {
        if (bin[i] < 0) continue;
        const size_t b = (size_t)bin[i];
        const int j = (int)(b % (size_t)J);
        double Vp_bin = sdx * dy_s[b / (size_t)J] * (zmax[b] - zmin[b]);       /* eq 7 */
        double e_bin = Vp_bin > 0 ? (Vp_bin - vol[b]) / Vp_bin : 0;             /* eq 9 */
        ij_seepage_cap(&e_bin, d->porosity_max); /* the seepage law's one cap (flow.porosity_max):
                                                    the bin's gross volume V/(1 - e_max) at most */
        double xi = n > 1 ? (d->x[i].x - d->sx[0]) / sdx : 0;
        int s0 = (int)floor(xi);
        double f = xi - s0;
        for (int k = 0; k < 2; k++) {
            int s = s0 + k;
            double w = k ? f : 1 - f;
            if (n == 1) { s = 0; w = k ? 0 : 1; }
            if (s < 0) { s = 0; }
            if (s >= n) { s = n - 1; }
            if (w <= 0) continue;
            double V = d->vol[i];
            sv[s] += w * V;                                        /* eq 8 */
            sg[s] += w * V / (1 - e_bin);                          /* eq 7 share */
            sw[s] += w;                                            /* n_j of eq 10 */
            sb[s] += w * clr[b];                                   /* eq 10 numerator */
            smv[s] += w * V * d->v[i].x;
            /* the floe's subsection in section s (same y, that section's strips) */
            double span = dy_s[s] * J;
            int jj = span > 0 ? (int)floor((d->x[i].y - yr_s[s]) / span * J) : j;
            if (jj < 0) jj = 0;
            if (jj >= J) jj = J - 1;
            wcnt[(size_t)s * J + jj] += w;
        }
    }
#ifdef ICEJAM_VALIDATE
    { /* eq 8: the cloud-in-cell shares carry every binned floe's volume whole */
        double vs = 0, vf = 0;
        for (int s = 0; s < n; s++) vs += sv[s];
        for (int i = 0; i < d->n; i++) vf += bin[i] >= 0 ? d->vol[i] : 0;
        DEM_ASSERT(fabs(vs - vf) <= 1e-12 * vf, "t = %.6f s: the sections' solid volume %.12g m^3, the "
                   "floes' %.12g m^3 (eq 8)", d->t, vs, vf);
    }
#endif
}

/* Each section's ice from its sums: porosity (eq 9), bottom (eq 10), the
 * equivalent layer's top over the water-surface width, coverage, volume,
 * velocity; drag is the window's impulse. */
static void sec_layer(const dem *d, const sec_work *W, ij_ice_sections *out)
{
    const int n = W->n, J = W->J;
    const double sdx = W->sdx;
    const double *const zbj = W->zbj, *const yr_s = W->yr_s, *const dy_s = W->dy_s, *const wcnt = W->wcnt;
    const double *const sv = W->sv, *const sg = W->sg, *const sw = W->sw, *const sb = W->sb, *const smv = W->smv;
#pragma omp parallel for schedule(dynamic, 4) if (n > 64)
    for (int s = 0; s < n; s++) {
        out->drag[s] = d->sec_drag[s];
        if (!(sw[s] > 0) || !(sv[s] > 0)) {
            out->porosity[s] = 1.0;
            out->bottom[s] = out->top[s] = d->flow.stage[s];
            out->coverage[s] = 0;
            out->volume[s] = 0;
            out->velocity[s] = 0;
            continue;
        }
        double zb_sec = d->ch ? d->ch->z_bed[s] : zbj[(size_t)s * J];
        if (!d->ch) dem_bed_height(d, d->sx[s], yr_s[s] + 0.5 * dy_s[s] * J, &zb_sec);
        double e = (sg[s] - sv[s]) / sg[s];                        /* eq 9 */
        out->porosity[s] = fmax(e, 0.0); /* (<= porosity_max: a mean of capped bins) */
        out->bottom[s] = zb_sec + sb[s] / sw[s];                   /* eq 10 */
        /* the equivalent layer over the water-surface width T */
        double T = dy_s[s] * J;
        if (d->ch) {
            ij_wet w;
            ij_section_wet(d->ch, s, d->flow.stage[s], &w);
            if (w.top_width > 0) T = w.top_width;
        }
        double wcov = 0;
        for (int j = 0; j < J; j++) wcov += dy_s[s] * fmin(1.0, wcnt[(size_t)s * J + j]);
        double span = fmax(T, wcov);
        /* the layer holds the gross volume in the section's own shape:
         * A(top) - A(bottom) = V'/dx (the flow's stage tables are the same
         * polylines, so the flow holds the DEM's ice on sloping banks too) */
        out->top[s] = d->ch ? layer_top(d->ch, s, out->bottom[s], sg[s] / sdx)
                            : out->bottom[s] + sg[s] / (sdx * span);
        out->coverage[s] = wcov / span;
        out->volume[s] = sv[s];
        out->velocity[s] = smv[s] / sv[s];
    }
}

int dem_get_ice(dem *d, ij_ice_sections *out)
{
    int n = d->nsec, J = d->nsub;
    if (out->n != n) {
        ij_error("dem_get_ice: output has %d sections, the DEM %d", out->n, n);
        return -1;
    }
    size_t nb = (size_t)n * J;
    int *cnt = calloc(nb, sizeof(int));
    double *vol = calloc(nb, sizeof(double)), *zmax = malloc(nb * sizeof(double));
    double *zmin = malloc(nb * sizeof(double)), *zbj = malloc(nb * sizeof(double));
    double *clr = malloc(nb * sizeof(double)); /* eq 10: lowest floe bottom above its own bed */
    double *wcnt = calloc(nb, sizeof(double));     /* pass 2: CIC weight per bin */
    double *sv = calloc((size_t)n, sizeof(double)), *sg = calloc((size_t)n, sizeof(double));
    double *sw = calloc((size_t)n, sizeof(double)), *sb = calloc((size_t)n, sizeof(double));
    double *smv = calloc((size_t)n, sizeof(double));
    int *bin = malloc((size_t)(d->n > 0 ? d->n : 1) * sizeof(int));
    double *fhz = malloc((size_t)(d->n > 0 ? d->n : 1) * sizeof(double));
    double *fcl = malloc((size_t)(d->n > 0 ? d->n : 1) * sizeof(double));
    double *yr_s = malloc((size_t)n * sizeof(double)), *dy_s = malloc((size_t)n * sizeof(double));
    int rc = 0;
    if (!cnt || !vol || !zmax || !zmin || !zbj || !clr || !wcnt || !sv || !sg || !sw || !sb || !smv ||
        !bin || !fhz || !fcl || !yr_s || !dy_s) {
        ij_error("dem_get_ice: out of memory");
        rc = -1;
        goto done;
    }
    for (size_t b = 0; b < nb; b++) {
        zmax[b] = -INFINITY;
        zmin[b] = INFINITY;
        clr[b] = INFINITY;
    }
    const double sdx = n > 1 ? (d->sx[n - 1] - d->sx[0]) / (n - 1) : 1.0;
    /* (the loops over sections, bins and floes that write only their own
     * entries run on the DEM's threads; every sum and extreme over floes is
     * taken serially in floe order: the same bits on any thread count) */
    sec_work W = {n, J, nb, sdx, cnt, vol, zmax, zmin, zbj, clr, wcnt, sv, sg, sw, sb, smv, yr_s, dy_s, bin, fhz, fcl};
    sec_strips(d, &W);
    sec_bin_floes(d, &W);
    if (sec_mean_surfaces(d, &W) != 0) {
        rc = -1;
        goto done;
    }
    sec_shares(d, &W);
    sec_layer(d, &W, out);
done:
    free(cnt), free(vol), free(zmax), free(zmin), free(zbj), free(clr), free(wcnt);
    free(sv), free(sg), free(sw), free(sb), free(smv), free(bin), free(fhz), free(fcl), free(yr_s), free(dy_s);
    return rc;
}
