/* Preparation and feeding: the floes' sizes (seeded splitmix64), the
 * initial pack (placed in the wet extent, clear of the bed and each other),
 * the upstream feed, the barrier and the world's changes between steps. */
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

/* ---- random numbers (splitmix64: seeded, platform independent) ---------------- */

static unsigned long long rng_next(unsigned long long *s)
{
    unsigned long long z = (*s += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
}
static double rng_uniform(unsigned long long *s) { return (rng_next(s) >> 11) * (1.0 / 9007199254740992.0); }
static double rng_normal(unsigned long long *s)
{
    double u1 = rng_uniform(s), u2 = rng_uniform(s);
    if (u1 < 1e-300) u1 = 1e-300;
    return sqrt(-2 * log(u1)) * cos(2 * M_PI * u2);
}

/* ---- pack and feed --------------------------------------------------------------- */

static void draw_size_rng(dem *d, double *R1, double *R2)
{
    double dd = d->P.diameter, h = d->P.thickness;
    for (int it = 0; it < 1000; it++) {
        dd = d->P.diameter + (d->P.diameter_sd > 0 ? d->P.diameter_sd * rng_normal(&d->rng) : 0);
        h = d->P.thickness + (d->P.thickness_sd > 0 ? d->P.thickness_sd * rng_normal(&d->rng) : 0);
        if (dd >= d->P.diameter_min && dd <= d->P.diameter_max && h > 0.01 * d->P.thickness && dd > 1.2 * h)
            break;
        dd = d->P.diameter;
        h = d->P.thickness;
    }
    *R2 = 0.5 * h;
    *R1 = 0.5 * dd - *R2;
}

/* Size of the next id: drawn up front for ids < max_floes (reproducible by id). */
static void draw_size(dem *d, double *R1, double *R2)
{
    int id = d->next_id;
    if (id < d->nsize) {
        *R1 = d->size_r1[id];
        *R2 = d->size_r2[id];
    } else {
        draw_size_rng(d, R1, R2);
    }
}

static void draw_sizes(dem *d)
{
    if (d->nsize > 0 || d->P.max_floes <= 0) return;
    d->nsize = d->P.max_floes;
    d->size_r1 = malloc((size_t)d->nsize * sizeof(double));
    d->size_r2 = malloc((size_t)d->nsize * sizeof(double));
    for (int k = 0; k < d->nsize; k++) draw_size_rng(d, &d->size_r1[k], &d->size_r2[k]);
}

void dem_reseed(dem *d, unsigned long long seed)
{
    d->rng = seed ^ 0x1CE1CE1CE1CEULL;
    for (int k = d->next_id; k < d->nsize; k++) draw_size_rng(d, &d->size_r1[k], &d->size_r2[k]);
}

double dem_perturb_velocities(dem *d, double amplitude)
{
    /* in floe order, three draws a floe, from the generator's current state
     * (a restart's new seed): the same seed, the same perturbation */
    double dke = 0;
    for (int i = 0; i < d->n; i++) {
        ij_vec3 v0 = d->v[i], dv;
        dv.x = amplitude * (2 * rng_uniform(&d->rng) - 1);
        dv.y = amplitude * (2 * rng_uniform(&d->rng) - 1);
        dv.z = amplitude * (2 * rng_uniform(&d->rng) - 1);
        d->v[i] = v3(v0.x + dv.x, v0.y + dv.y, v0.z + dv.z);
        dke += 0.5 * d->mass[i] *
               (d->v[i].x * d->v[i].x + d->v[i].y * d->v[i].y + d->v[i].z * d->v[i].z -
                v0.x * v0.x - v0.y * v0.y - v0.z * v0.z);
    }
    d->e_in += dke; /* the energy budget books it as brought in */
    return dke;
}

void dem_id_sizes(const dem *d, int cap, double *diameter, double *thickness)
{
    for (int k = 0; k < cap; k++) {
        double R1 = NAN, R2 = NAN;
        if (k < d->nsize) {
            R1 = d->size_r1[k];
            R2 = d->size_r2[k];
        }
        if (diameter) diameter[k] = 2 * (R1 + R2);
        if (thickness) thickness[k] = 2 * R2;
    }
    for (int i = 0; i < d->n; i++) {
        int k = d->id[i];
        if (k < cap && k >= d->nsize) {
            if (diameter) diameter[k] = 2 * (d->r1[i] + d->r2[i]);
            if (thickness) thickness[k] = 2 * d->r2[i];
        }
    }
}

static void wet_extent(const dem *d, double x, double H, double *yr, double *yl)
{
    if (d->ch) {
        int k;
        double w;
        ij_channel_locate(d->ch, x, &k, &w);
        int kk = w < 0.5 ? k : k + 1;
        ij_wet wt;
        ij_section_wet(d->ch, kk, H, &wt);
        *yr = wt.y_right;
        *yl = wt.y_left;
    } else {
        *yr = d->wall_ymin;
        *yl = d->wall_ymax;
    }
}

/* Clear of the bed: the bottom of a flat floe at (x, y, z) is above the bed at
 * its centre and 6 rim points. */
static int clear_of_bed(const dem *d, double x, double y, double zc, double R, double R2, double gap)
{
    for (int k = -1; k < 6; k++) {
        double px = x, py = y;
        if (k >= 0) {
            px += R * cos(k * M_PI / 3);
            py += R * sin(k * M_PI / 3);
        }
        double zb;
        if (d->ch) zb = ij_channel_bed_z(d->ch, px, py);
        else if (!dem_bed_height(d, px, py, &zb)) continue;
        if (zc - R2 - gap < zb) return 0;
    }
    return 1;
}

static double float_z(const dem *d, double H, double R2)
{
    /* slab estimate of the draft; the floe settles to the exact one */
    return H - (2 * d->rho_i / d->rho_w - 1) * R2;
}

/* The initial pack (ice.pack): a lattice of flat floes filled from x_max
 * upstream, layer by layer, clear of the bed, barrier and piers. prepare:
 * drift starts every floe at the local water velocity (a pack caught in an
 * ice run), rest at zero (an accumulation placed against a barrier, which the
 * water then presses onto it: no pack-wide impact); feed places nothing here
 * (feed() brings the count in). */
/* The pack of ice.pack.file: each floe where and as the file gives it (a
 * missing z: floating, the slab estimate of its draft), its id its row's
 * order; refused, naming the file and line, outside the reach or with its
 * centre under the bed. The angular velocity is given on the world axes. */
static int place_file_pack(dem *d)
{
    const double *F = d->P.pack_floes;
    double x_end = d->ch ? d->ch->x[d->ch->n - 1] : INFINITY, x_start = d->ch ? d->ch->x[0] : -INFINITY;
    for (int k = 0; k < d->P.pack_count; k++) {
        const double *r = F + (size_t)k * IJ_PACK_NCOL;
        int line = d->P.pack_lines[k];
        double R2 = 0.5 * r[IJ_PACK_THICKNESS], R1 = 0.5 * r[IJ_PACK_DIAMETER] - R2;
        double x = r[IJ_PACK_X], y = r[IJ_PACK_Y], z = r[IJ_PACK_Z];
        if (!(x >= x_start && x <= x_end)) {
            ij_error("%s:%d: floe at chainage %g m is outside the reach (%g .. %g m) "
                     "(ice.pack.file)", d->P.pack_file, line, x, x_start, x_end);
            return -1;
        }
        if (isnan(z)) {
            double H, U, fp, S, sh;
            dem_water_at(d, x, &H, &U, &fp, &S, &sh);
            z = float_z(d, H, R2);
        }
        double zb = -INFINITY;
        if (d->ch)
            zb = ij_channel_bed_z(d->ch, x, y);
        else if (!dem_bed_height(d, x, y, &zb))
            zb = -INFINITY;
        if (z <= zb) {
            ij_error("%s:%d: floe centre at z = %g m is under the bed (%g m at x = %g, y = %g m) "
                     "(ice.pack.file)", d->P.pack_file, line, z, zb, x, y);
            return -1;
        }
        ij_quat q = q4_normalize(q4(r[IJ_PACK_QW], r[IJ_PACK_QX], r[IJ_PACK_QY], r[IJ_PACK_QZ]));
        ij_vec3 wb = q4_rotate_inv(q, v3(r[IJ_PACK_WX], r[IJ_PACK_WY], r[IJ_PACK_WZ]));
        int id = d->next_id;
        if (id < d->nsize) { /* the sizes reported by id are the file's */
            d->size_r1[id] = R1;
            d->size_r2[id] = R2;
        }
        if (add_floe_raw(d, R1, R2, v3(x, y, z), v3(r[IJ_PACK_VX], r[IJ_PACK_VY], r[IJ_PACK_VZ]), q,
                         wb) < 0)
            return -1;
    }
    d->pack_pending = 0;
    return 0;
}

int place_pack(dem *d)
{
    draw_sizes(d);
    if (d->P.pack_floes) return place_file_pack(d);
    if (d->P.pack_prepare == IJ_PACK_FEED) {
        d->pack_pending = 0;
        return 0;
    }
    int want = d->P.pack_count, placed = 0;
    double R1, R2;
    double dmax = d->P.diameter + 3 * d->P.diameter_sd;
    if (dmax > d->P.diameter_max) dmax = d->P.diameter_max;
    double a = dmax + d->P.pack_gap; /* lattice spacing */
    double layer_h = d->P.thickness + 3 * d->P.thickness_sd + d->P.pack_gap;
    for (int layer = 0; layer < 40 && placed < want; layer++) {
        double off = (layer % 2) * 0.5 * a;
        int row = 0;
        for (double x = d->P.pack_x_max - 0.5 * a - (layer % 2) * 0.25 * a; x >= d->P.pack_x_min + 0.5 * a && placed < want;
             x -= a * 0.8660254037844386, row++) {
            double H, U, fp, S, sh;
            dem_water_at(d, x, &H, &U, &fp, &S, &sh);
            double yr, yl;
            wet_extent(d, x, H, &yr, &yl);
            double y0 = yr + d->P.pack_margin + 0.5 * a + ((row % 2) ? 0.5 * a : 0) + off * 0.5;
            for (double y = y0; y <= yl - d->P.pack_margin - 0.5 * a && placed < want; y += a) {
                draw_size(d, &R1, &R2);
                double z = float_z(d, H, d->P.thickness * 0.5) + layer * layer_h;
                if (!clear_of_bed(d, x, y, z, R1 + R2, d->P.thickness * 0.5 + 1.5 * d->P.thickness_sd, d->P.pack_gap))
                    continue;
                if (d->barrier_on && x + R1 + R2 > d->P.barrier_chainage - d->P.pack_gap) continue;
                int ok = 1;
                for (int k = 0; k < d->P.npiers; k++) {
                    double dx = x - d->P.piers[k].chainage, dy = y - d->P.piers[k].y;
                    double r = R1 + R2 + 0.5 * d->P.piers[k].diameter + d->P.pack_gap;
                    if (dx * dx + dy * dy < r * r) ok = 0;
                }
                if (!ok) continue;
                double vx = d->P.pack_prepare == IJ_PACK_REST ? 0.0 : U;
                if (add_floe_raw(d, R1, R2, v3(x, y, z), v3(vx, 0, 0), q4(1, 0, 0, 0), v3(0, 0, 0)) < 0)
                    return -1;
                placed++;
            }
        }
    }
    if (placed < want) {
        ij_error("dem: ice.pack.count = %d floes do not fit between chainage %g and %g m "
                 "(placed %d in 40 layers): widen ice.pack.x_min/x_max or lower the count",
                 want, d->P.pack_x_min, d->P.pack_x_max, placed);
        return -1;
    }
    d->pack_pending = 0;
    return 0;
}

void feed(dem *d)
{
    draw_sizes(d);
    if (!(d->P.feed_rate > 0) || d->t < d->P.feed_start || d->t >= d->P.feed_end) return;
    if (d->P.max_floes > 0 && d->next_id >= d->P.max_floes) return;
    if (d->P.pack_prepare == IJ_PACK_FEED && d->next_id >= d->P.pack_count) return;
    d->feed_credit += d->P.feed_rate * d->dt;
    if (d->feed_credit < 1.0) return;
    double x = d->P.feed_chainage, H, U, fp, S, sh;
    dem_water_at(d, x, &H, &U, &fp, &S, &sh);
    double R1, R2;
    draw_size(d, &R1, &R2);
    double yr, yl;
    wet_extent(d, x, H, &yr, &yl);
    double lo = yr + d->P.pack_margin + R1 + R2, hi = yl - d->P.pack_margin - R1 - R2;
    if (hi <= lo) return;
    double y = lo + (hi - lo) * rng_uniform(&d->rng);
    double z = float_z(d, H, R2);
    if (!clear_of_bed(d, x, y, z, R1 + R2, R2, 0.0)) return;
    for (int j = 0; j < d->n; j++) { /* one try per step; the credit waits */
        double r = R1 + R2 + d->rout[j] + d->P.pack_gap;
        if (v3_norm2(v3_sub(d->x[j], v3(x, y, z))) < r * r) return;
    }
    double vx = d->P.feed_velocity >= 0 ? d->P.feed_velocity : U;
    if (add_floe_raw(d, R1, R2, v3(x, y, z), v3(vx, 0, 0), q4(1, 0, 0, 0), v3(0, 0, 0)) >= 0)
        d->feed_credit -= 1.0;
}

int dem_prepare(dem *d)
{
    draw_sizes(d);
    if (d->pack_pending) return place_pack(d);
    return 0;
}

int dem_barrier_standing(const dem *d) { return d->barrier_on; }
double dem_barrier_removed_at(const dem *d) { return d->barrier_off_t; }
int dem_barrier_reason(const dem *d) { return d->barrier_reason; }
void dem_set_barrier_reason(dem *d, int reason) { d->barrier_reason = reason; }

void dem_remove_barrier(dem *d, const char *why)
{
    if (!d->barrier_on) return;
    d->barrier_on = 0;
    d->wall_xbar = INFINITY;
    d->barrier_off_t = d->t;
    dem_wake_all(d);
    ij_info("dem: barrier at chainage %g m removed at t = %g s (%s)", d->P.barrier_chainage, d->t, why);
}

/* Changes of the world, only between steps. */
int world_changes(dem *d)
{
    if (d->pack_pending && place_pack(d) != 0) return -1;
    if (d->barrier_on && d->P.barrier_release != IJ_RELEASE_EQUILIBRIUM && d->P.barrier_remove >= 0 &&
        d->t >= d->P.barrier_remove - 1e-9 * d->dt)
        dem_remove_barrier(d, "structure.barrier.remove_at");
    unsigned char *gone = NULL;
    for (int i = 0; i < d->n; i++)
        if (d->x[i].x > d->P.outflow_chainage && !d->held[i]) {
            if (!gone) gone = calloc((size_t)d->n, 1);
            gone[i] = 1;
        }
    if (gone) {
        remove_floes(d, gone);
        free(gone);
    }
    feed(d);
    return 0;
}
