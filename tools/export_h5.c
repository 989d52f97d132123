/* icejam-export: the results file (docs/outputs.md): sections, flow and ice
 * rows, diagnostics, windows, provenance and the verdict as attributes. */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "export.h"


/* The scene of the run (--scene, checked against the hello's hash by main)
 * and its channel: the channel's whole geometry when it builds to the run's
 * section count; -1 otherwise (the hello's sections are written). */
static int build_run_channel(const icejam_hello_t *hh, const ij_scene *sc, ij_channel *ch)
{
    if (!sc) {
        ij_warn("no --scene: /sections from the hello only (no profiles), /structure from the "
                "snapshots (no heights)");
        return -1;
    }
    if (ij_channel_build(sc, ch) != 0)
        return -1;
    if (ch->n != hh->nsections) {
        ij_channel_free(ch);
        return -1;
    }
    return 0;
}

/* --scene: the run's scene file, refused when its hash is not the one the
 * run's hello carries (the hello carries the hash, not the text). */
int load_run_scene(const char *path, const icejam_hello_t *hh, ij_scene *sc)
{
    if (ij_scene_load(sc, path) != 0) {
        ij_scene_free(sc);
        ij_error("--scene '%s': cannot load it (above)", path);
        return -1;
    }
    if ((int64_t)sc->hash != hh->scene_hash) {
        ij_error("--scene '%s': hash %016llx, the run's scene has %016llx: not the scene of "
                 "this run",
                 path, (unsigned long long)sc->hash, (unsigned long long)hh->scene_hash);
        ij_scene_free(sc);
        return -1;
    }
    return 0;
}

static int write_sections(ij_h5 *h, const icejam_hello_t *hh, const ij_channel *ch)
{
    if (ch)
        return ij_h5_write_sections(h, ch);
    size_t dn = (size_t)hh->nsections;
    return ij_h5_write(h, "/sections/chainage", hh->chainage, 1, &dn) ||
                   ij_h5_write(h, "/sections/z_bed", hh->z_bed, 1, &dn) ||
                   ij_h5_write(h, "/sections/width", hh->width, 1, &dn) ||
                   ij_h5_write(h, "/sections/y_left", hh->y_left, 1, &dn) ||
                   ij_h5_write(h, "/sections/y_right", hh->y_right, 1, &dn)
               ? -1
               : 0;
}

static int write_flow(ij_h5 *h, const run_info *r, series *fl)
{
    const int n = r->n;
    const icejam_hello_t *hh = r->hello;
    int rc = 0;
    for (int row = 0; row < fl->rows && rc == 0; row++) {
        if (!fl->have[row])
            continue;
        size_t o = (size_t)row * n;
        ij_flow_sections v = {n,          fl->a[0] + o, fl->a[1] + o, fl->a[2] + o,
                              fl->a[3] + o, fl->a[5] + o, fl->a[4] + o};
        ij_flow_book b = {fl->b[0][row], fl->b[1][row], fl->b[2][row], fl->b[3][row],
                          fl->b[4][row]};
        rc = ij_h5_append_flow(h, fl->time[row], &v, &b) ||
             ij_h5_append_gauges(h, hh->chainage, n, hh->ngauges,
                                 (const char *const *)hh->gauge_name, hh->gauge_chainage,
                                 v.stage, v.discharge);
    }
    return rc ? -1 : 0;
}

static int write_ice(ij_h5 *h, const run_info *r, series *ic)
{
    ij_ice_sections v;
    if (ij_ice_sections_alloc(&v, r->n) != 0)
        return -1;
    double *dst[IJ_ICE_NFIELDS];
    ij_ice_sections_fields(&v, dst);
    int rc = 0;
    for (int row = 0; row < ic->rows && rc == 0; row++) {
        if (!ic->have[row])
            continue;
        for (int f = 0; f < IJ_ICE_NFIELDS; f++)
            memcpy(dst[f], ic->a[f] + (size_t)row * r->n, sizeof(double) * r->n);
        rc = ij_h5_append_ice(h, ic->time[row], &v);
    }
    ij_ice_sections_free(&v);
    return rc;
}

static int write_diag(ij_h5 *h, const run_info *r, tables *t, const ij_scene *sc,
                      const ij_channel *ch)
{
    int rc = 0;
    for (int row = 0; row < r->nrows && rc == 0 && t->npier >= 0; row++) {
        if (!t->dg_have[row])
            continue;
        ij_h5_diag_row *d = &t->dg[row];
        d->npier = t->npier;
        d->pier_force = t->pforce + (size_t)row * t->npier * 3;
        d->pier_moment = t->pmom + (size_t)row * t->npier;
        rc = ij_h5_append_diag(h, d);
    }
    if (rc == 0 && sc) /* the piers of the scene, with their heights */
        rc = ij_h5_write_structure(h, sc, ch);
    else if (rc == 0 && t->snap_npier > 0 && t->pier_pos && t->pier_r) {
        size_t d2[2] = {(size_t)t->snap_npier, 3}, d1 = (size_t)t->snap_npier;
        rc = ij_h5_write(h, "/structure/pier_position", t->pier_pos, 2, d2) ||
             ij_h5_write(h, "/structure/pier_radius", t->pier_r, 1, &d1);
    }
    return rc ? -1 : 0;
}

/* /coupling: one row per window the flow announced (F(k).window), with the
 * estimate F(k + W) carried for it. */
/* /coupling: one row per window of the run (the chain of windows the flow
 * announced): its end, its length, the error estimate of the adaptive
 * window (docs/model.md), and, for the implicit scheme (one base window
 * each), the evaluations it took and its final residual (1 and NaN for the
 * explicit schemes) */
static int write_windows(ij_h5 *h, const run_info *r, const tables *t)
{
    const int implicit = r->hello->scheme == IJ_SCHEME_IMPLICIT;
    const int k0 = restart_of(r);
    int rc = 0;
    for (int k = k0; k < r->nsteps && rc == 0 && r->win_len[k] > 0; k += r->win_len[k]) {
        const int e = k + r->win_len[k];
        const int64_t n = implicit ? t->it_n[e - 1] : 1;
        const double res = implicit ? t->it_res[e - 1] : NAN;
        rc = ij_h5_append_window(h, e * r->dt, r->win_len[k] * r->dt,
                                 r->seen_flow[e + 1] ? r->win_err[e] : NAN) ||
             ij_h5_append_int(h, "/coupling/iterations", &n, 0, NULL) ||
             ij_h5_append(h, "/coupling/residual", &res, 0, NULL);
    }
    return rc ? -1 : 0;
}

/* The verdict and the services' end messages, as attributes. */
static int write_run_attrs(ij_h5 *h, const run_info *r, const tables *t, const char *rep,
                           int complete)
{
    char idbuf[32];
    snprintf(idbuf, sizeof idbuf, "%lld", (long long)r->run_id);
    int rc = ij_h5_attr_string(h, "/", "run_id", idbuf);
    rc |= ij_h5_attr_string(h, "/", "log_report", rep);
    rc |= ij_h5_attr_int(h, "/", "log_complete", complete);
    rc |= ij_h5_attr_int(h, "/", "log_authentic", r->nfail == 0);
    rc |= ij_h5_attr_double(h, "/", "dt_couple", r->dt);
    rc |= ij_h5_attr_int(h, "/", "nsteps", r->nsteps);
    if (r->present[SV_DEM]) {
        static const char *const why[4] = {"none", "equilibrium", "remove_at", "max_wait"};
        rc |= ij_h5_attr_double(h, "/", "barrier_removed_at", t->barrier_off);
        rc |= ij_h5_attr_string(h, "/", "barrier_release",
                                t->barrier_why >= 0 && t->barrier_why < 4 ? why[t->barrier_why]
                                                                          : "unknown");
    }
    for (int s = 0; s < SV_N; s++) {
        if (!r->present[s])
            continue;
        char grp[64];
        snprintf(grp, sizeof grp, "/run/%s", sv_name[s]);
        const icejam_end_t *e = r->end[s];
        rc |= ij_h5_attr_int(h, grp, "ended", e != NULL);
        if (!e)
            continue;
        rc |= ij_h5_attr_int(h, grp, "ok", e->ok);
        rc |= ij_h5_attr_string(h, grp, "text", e->text);
        rc |= ij_h5_attr_int(h, grp, "last_step", e->step);
        rc |= ij_h5_attr_double(h, grp, "wall_seconds", e->wall_seconds);
        rc |= ij_h5_attr_double(h, grp, "wait_seconds", e->wait_seconds);
        rc |= ij_h5_attr_double(h, grp, "couple_seconds", e->couple_seconds);
        rc |= ij_h5_attr_int(h, grp, "resends", e->resends);
        rc |= ij_h5_attr_int(h, grp, "duplicates", e->duplicates);
        for (int i = 0; i < e->nchannels; i++) {
            char an[96];
            snprintf(an, sizeof an, "published_%s", e->channel[i]);
            rc |= ij_h5_attr_int(h, grp, an, e->count[i]);
        }
    }
    return rc ? -1 : 0;
}

/* The flow model the run's flow service said it ran (its hello). */
static const char *flow_model_of(const run_info *r)
{
    if (!r->present[SV_FLOW])
        return "";
    return r->flow_model[0] ? r->flow_model : "unknown: the flow's hello names none";
}

/* Writes OUT.h5 from the tables; 0, or -1 when the file is not whole. */
int write_results(ij_h5 *h, run_info *r, tables *t, const ij_scene *sc, char *rep,
                         size_t repsize, int *complete)
{
    ij_channel ch;
    int have_ch = build_run_channel(r->hello, sc, &ch) == 0;
    ij_provenance pv = {"icejam-export", flow_model_of(r), r->hello->scene_path,
                        (uint64_t)r->hello->scene_hash, sc ? sc->seed : 0, NULL};
    ij_provenance_log(&pv);
    int rc = ij_h5_provenance(h, &pv);
    if (!sc)
        rc |= ij_h5_attr_string(h, "/", "seed", "unknown: no --scene");
    rc |= write_sections(h, r->hello, have_ch ? &ch : NULL);
    if (r->present[SV_FLOW])
        rc |= write_flow(h, r, &t->fl);
    if (r->present[SV_DEM])
        rc |= write_ice(h, r, &t->ic) ||
              write_diag(h, r, t, have_ch ? sc : NULL, have_ch ? &ch : NULL);
    due_steps(r);
    if (r->present[SV_FLOW] && r->present[SV_DEM])
        rc |= write_windows(h, r, t);
    *complete = report(r, rep, repsize);
    rc |= write_run_attrs(h, r, t, rep, *complete);
    if (have_ch)
        ij_channel_free(&ch);
    return rc ? -1 : 0;
}
