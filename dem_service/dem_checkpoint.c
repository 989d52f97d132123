/* The DEM's whole state in a checkpoint file and back (docs/outputs.md,
 * "Checkpoints"), so that a run resumed at a window boundary continues bit
 * for bit as the run that never stopped.
 *
 * What is saved: every per-floe array of struct dem (DEM_FLOE_ARRAYS: the
 * one list of them, so a new per-floe array is saved without a change here),
 * the pair list as it is (its order, springs, touch flags, the far pairs'
 * gap bounds, the shadow lists, the positions and normals at the build and
 * the derived index arrays) and the scalars that carry state from one step
 * to the next (time, energies and works, counters, barrier, feeding and its
 * random generator, the sizes drawn up front). The list is not rebuilt on
 * load: a rebuild renumbers the floes (sort_floes) and reclassifies far
 * pairs, which changes the order of the sums and so the bits. What is not
 * saved is recomputed before it is read: the water at the floes (the next
 * window's dem_set_flow marks it stale), the window sums (dem_advance resets
 * them), the pair records (written for every touching pair before the floe
 * pass reads them), the block sums and the queue heads (pointers, rebuilt).
 * The bed, the piers and the parameters come from the scene, which must be
 * the checkpoint's up to the keys a restart may change (ij_ckpt_open).
 *
 * A scalar added to struct dem that carries state between steps must be
 * added to SCALARS below; tests/coupling/test_restart.sh fails when one is
 * missing and the short scenes exercise it. */
#include "dem_checkpoint.h"

#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dem_internal.h"
#include "ij_log.h"

/* Scalars: F (double) or I (an integer type) fields of struct dem. */
#define SCALARS(F, I)                                                                              \
    F(t); F(dt); I(step); F(e_el); F(e_t); F(w_damp); F(w_tan); F(w_fluid); F(e_in); F(e_out);     \
    F(e_tan0); F(e0); I(e0_set); I(next_id); I(entered); I(left); I(need_rebuild); I(ntouch);      \
    I(water_stale); I(barrier_on); F(wall_xbar); F(barrier_off_t); I(barrier_reason); I(pack_pending); F(feed_credit); \
    I(rng);                                                                                        \
    I(np); I(pcap); I(pnear); I(nbuild_n);

/* The type of an array element's base values and their size. */
#define BASE_TYPE(x) _Generic((x), int: IJ_CKPT_I32, unsigned char: IJ_CKPT_U8, default: IJ_CKPT_F64)
#define BASE_SIZE(x) _Generic((x), int: sizeof(int), unsigned char: (size_t)1, default: sizeof(double))

/* One array of the list: its field, the values kept (rows x cols of the base
 * type) and the base values allocated (build_list's lengths, with the
 * padding the pair and floe loops may read; zeroed past what is kept). */
typedef struct {
    const char *name;
    void **p;
    ij_ckpt_type type;
    size_t base, rows, cols, alloc;
} list_array;

/* The list's arrays (at most NLIST), for nb floes at the build, np pairs in
 * pcap places and nnb shadow entries (build_list allocates these lengths). */
enum { NLIST = 32 };
static int list_arrays(dem *d, size_t nb, size_t np, size_t pcap, size_t nnb, list_array *a)
{
    const size_t np4 = (np + 3) / 4 * 4, nb4 = (nb + 3) / 4 * 4;
    int k = 0;
#define LA(f, r, c, al)                                                                            \
    if (k < NLIST) a[k++] = (list_array){#f, (void **)&d->f, BASE_TYPE(*d->f), BASE_SIZE(*d->f), (r),             \
                          (c) * (sizeof *d->f / BASE_SIZE(*d->f)), (al) * (sizeof *d->f / BASE_SIZE(*d->f))}
    LA(pi, np + 4, 1, pcap);
    LA(pj, np + 4, 1, pcap);
    LA(ph, np + 4, 1, pcap);
    LA(ptouch, pcap + 4, 1, pcap + 4);
    LA(pconst, np4 / 4 * DEM_PC_N * 4, 1, np4 / 4 * DEM_PC_N * 4 + 4);
    LA(adj_start, nb + 1, 1, nb + 1);
    LA(adj, 2 * np, 1, 2 * np + 1);
    LA(pgi, np4 + 4, 1, np4 + 4);
    LA(pgj, np4 + 4, 1, np4 + 4);
    LA(nbr_start, nb + 1, 1, nb + 1);
    LA(nbr_g, nnb, 1, nnb + 4);
    LA(nbr_lim2, nnb, 1, nnb + 4);
    LA(nbr_hint, nb, 1, nb ? nb : 1);
    LA(nbuild, nb4 / 4 * 32, 1, nb4 / 4 * 32 + 1);
    LA(hmove, nb4 + 4, 1, nb4 + 4);
    LA(pa_near, nb + 1, 1, nb + 1);
    LA(pa_far, nb + 1, 1, nb + 1);
    LA(pa_low, nb + 1, 1, nb + 1);
#undef LA
    return k;
}

/* The list is consistent with the floes between steps (a step that adds or
 * removes floes builds it again before its pairs), so it is saved whole. */
static int list_saved(const dem *d) { return d->pi && d->nbuild && d->nbuild_n == d->n; }

int dem_checkpoint_save(const dem *d, ij_ckpt *c)
{
    int rc = 0;
    char nm[128];
#define PF(f) rc |= ij_ckpt_put_f64(c, "dem." #f, (double)d->f)
#define PI(f) rc |= ij_ckpt_put_i64(c, "dem." #f, (int64_t)d->f)
    SCALARS(PF, PI)
    PI(n);
    PI(nsize);
#undef PF
#undef PI
    const size_t n = (size_t)d->n;
#define FA(p)                                                                                      \
    do {                                                                                           \
        snprintf(nm, sizeof nm, "floes/%s", #p);                                                   \
        rc |= ij_ckpt_put(c, nm, BASE_TYPE(*d->p), d->p, n, sizeof *d->p / BASE_SIZE(*d->p));      \
    } while (0)
#define FAK(p, k)                                                                                  \
    do {                                                                                           \
        snprintf(nm, sizeof nm, "floes/%s", #p);                                                   \
        rc |= ij_ckpt_put(c, nm, BASE_TYPE(*d->p), d->p, n, (k) * sizeof *d->p / BASE_SIZE(*d->p)); \
    } while (0)
    if (n > 0) {
        DEM_FLOE_ARRAYS(FA, FAK)
    }
#undef FA
#undef FAK
    if (d->nsize > 0) {
        rc |= ij_ckpt_put(c, "sizes/r1", IJ_CKPT_F64, d->size_r1, (size_t)d->nsize, 1);
        rc |= ij_ckpt_put(c, "sizes/r2", IJ_CKPT_F64, d->size_r2, (size_t)d->nsize, 1);
    }
    const int have_list = list_saved(d);
    if (d->np > 0 && !have_list) {
        ij_error("dem: a checkpoint between a change of the floes and the rebuild of the pair "
                 "list (t = %g s): only at window boundaries",
                 d->t);
        return -1;
    }
    rc |= ij_ckpt_put_i64(c, "dem.list", have_list);
    if (have_list) {
        list_array a[NLIST];
        const size_t nnb = (size_t)d->nbr_start[d->nbuild_n];
        rc |= ij_ckpt_put_i64(c, "dem.nnb", (int64_t)nnb);
        int na = list_arrays((dem *)d, n, (size_t)d->np, (size_t)d->pcap, nnb, a);
        for (int k = 0; k < na; k++) {
            snprintf(nm, sizeof nm, "list/%s", a[k].name);
            rc |= ij_ckpt_put(c, nm, a[k].type, *a[k].p, a[k].rows, a[k].cols);
        }
    }
    return rc ? -1 : 0;
}

/* An integer scalar within [lo, hi], else a message naming it. */
static int get_count(ij_ckpt *c, const char *name, int64_t lo, int64_t hi, int64_t *v)
{
    if (ij_ckpt_get_i64(c, name, v) != 0) return -1;
    if (*v < lo || *v > hi) {
        ij_error("checkpoint: %s: '%s' = %lld is outside %lld .. %lld: a damaged checkpoint",
                 ij_ckpt_path(c), name, (long long)*v, (long long)lo, (long long)hi);
        return -1;
    }
    return 0;
}

int dem_checkpoint_load(dem *d, ij_ckpt *c, int reseed, unsigned long long seed)
{
    char nm[128];
    int64_t n = 0, nsize = 0, np = 0, pcap = 0, have_list = 0, nnb = 0;
    if (d->n != 0 || d->next_id != 0) {
        ij_error("dem: a checkpoint is loaded into a DEM without floes (this one has %d)", d->n);
        return -1;
    }
    if (get_count(c, "dem.list", 0, 1, &have_list) || get_count(c, "dem.n", 0, 1 << 28, &n) ||
        get_count(c, "dem.nsize", 0, 1 << 28, &nsize) || get_count(c, "dem.np", 0, (1LL << 31) - 8, &np) ||
        get_count(c, "dem.pcap", have_list ? np + 4 : 0, (1LL << 31) - 8, &pcap))
        return -1;
    int rc = 0;
    double fv;
    int64_t iv;
#define GF(f) (rc |= ij_ckpt_get_f64(c, "dem." #f, &fv), d->f = fv)
#define GI(f) (rc |= ij_ckpt_get_i64(c, "dem." #f, &iv), d->f = (__typeof__(d->f))iv)
    SCALARS(GF, GI)
#undef GF
#undef GI
    if (rc) return -1;
    if (dem_floes_reserve(d, (int)n) != 0) return -1;
    d->n = (int)n;
#define FA(p)                                                                                      \
    do {                                                                                           \
        snprintf(nm, sizeof nm, "floes/%s", #p);                                                   \
        rc |= ij_ckpt_get(c, nm, BASE_TYPE(*d->p), d->p, (size_t)n, sizeof *d->p / BASE_SIZE(*d->p)); \
    } while (0)
#define FAK(p, k)                                                                                  \
    do {                                                                                           \
        snprintf(nm, sizeof nm, "floes/%s", #p);                                                   \
        rc |= ij_ckpt_get(c, nm, BASE_TYPE(*d->p), d->p, (size_t)n,                                \
                          (k) * sizeof *d->p / BASE_SIZE(*d->p));                                  \
    } while (0)
    if (n > 0) {
        DEM_FLOE_ARRAYS(FA, FAK)
    }
#undef FA
#undef FAK
    if (rc) return -1;
    free(d->size_r1);
    free(d->size_r2);
    d->size_r1 = d->size_r2 = NULL;
    d->nsize = 0;
    if (nsize > 0) {
        d->size_r1 = malloc((size_t)nsize * sizeof(double));
        d->size_r2 = malloc((size_t)nsize * sizeof(double));
        if (!d->size_r1 || !d->size_r2) {
            ij_error("dem: out of memory for %lld floe sizes", (long long)nsize);
            return -1;
        }
        if (ij_ckpt_get(c, "sizes/r1", IJ_CKPT_F64, d->size_r1, (size_t)nsize, 1) ||
            ij_ckpt_get(c, "sizes/r2", IJ_CKPT_F64, d->size_r2, (size_t)nsize, 1))
            return -1;
        d->nsize = (int)nsize;
    }
    if (d->next_id < d->n || (d->np > 0 && !have_list) || d->pnear > d->np) {
        ij_error("checkpoint: %s: inconsistent counts (floes %d, ids %d, pairs %d, near pairs %d)",
                 ij_ckpt_path(c), d->n, d->next_id, d->np, d->pnear);
        return -1;
    }
    if (have_list) {
        if (d->nbuild_n != d->n || get_count(c, "dem.nnb", 0, 1LL << 31, &nnb)) {
            if (d->nbuild_n != d->n)
                ij_error("checkpoint: %s: the pair list was built for %d floes, it holds %d",
                         ij_ckpt_path(c), d->nbuild_n, d->n);
            return -1;
        }
        list_array a[NLIST];
        int na = list_arrays(d, (size_t)n, (size_t)np, (size_t)pcap, (size_t)nnb, a);
        for (int k = 0; k < na; k++) {
            free(*a[k].p);
            *a[k].p = calloc(a[k].alloc ? a[k].alloc : 1, a[k].base);
            if (!*a[k].p) {
                ij_error("dem: out of memory for the pair list (%lld pairs)", (long long)np);
                return -1;
            }
            snprintf(nm, sizeof nm, "list/%s", a[k].name);
            if (ij_ckpt_get(c, nm, a[k].type, *a[k].p, a[k].rows, a[k].cols) != 0) return -1;
        }
        /* indices read without checks by the loops: within range, or a damaged file */
        for (int64_t p = 0; p < np; p++)
            if (d->pi[p] < 0 || d->pj[p] <= d->pi[p] || d->pj[p] >= d->n) {
                ij_error("checkpoint: %s: pair %lld (%d, %d) is not a pair of the %d floes",
                         ij_ckpt_path(c), (long long)p, d->pi[p], d->pj[p], d->n);
                return -1;
            }
        for (int64_t i = 0; i < n; i++)
            if (d->nbr_start[i + 1] < d->nbr_start[i] || d->nbr_start[i + 1] > nnb) {
                ij_error("checkpoint: %s: the shadow lists are out of range", ij_ckpt_path(c));
                return -1;
            }
        free(d->pout);
        d->pout = aligned_alloc(128, (size_t)(pcap ? pcap : 1) * sizeof *d->pout);
        free(d->qhead);
        d->qhead = malloc((size_t)(np ? np : 1) * sizeof *d->qhead);
        if (!d->pout || !d->qhead) {
            ij_error("dem: out of memory for the pair list (%lld pairs)", (long long)np);
            return -1;
        }
        for (int p = 0; p < d->np; p++)
            d->qhead[p] = (dem_qhead){d->pi[p], d->pj[p], p, &d->ph[p], &d->pout[p]};
    } else {
        d->need_rebuild = 1;
    }
    if (reseed) dem_reseed(d, seed);
    return 0;
}

dem *dem_checkpoint_restore(const ij_scene *s, const ij_channel *ch, ij_ckpt *c)
{
    dem *d = dem_create(s, ch);
    if (!d || dem_checkpoint_load(d, c, 0, 0) != 0) {
        ij_error("dem: the window's start could not be restored from %s: %s", ij_ckpt_path(c),
                 ij_log_last_error());
        dem_free(d);
        return NULL;
    }
    return d;
}
