/* Standalone run: the scene's prescribed_flow drives the DEM; results go to
 * HDF5 (common/ij_h5.h, docs/outputs.md) with an XDMF file beside it.
 * Every output row is flushed, so a failing run keeps what it wrote. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dem.h"
#include "dem_service.h"
#include "ij_couple.h"
#include "ij_h5.h"
#include "ij_log.h"

/* Piecewise-linear table value at x, constant beyond the table's ends */
static double table_at(const double *tx, const double *ty, int n, double x)
{
    if (n == 1 || x <= tx[0]) return ty[0];
    if (x >= tx[n - 1]) return ty[n - 1];
    int k = 0;
    while (k < n - 2 && tx[k + 1] <= x) k++;
    const double w = (x - tx[k]) / (tx[k + 1] - tx[k]);
    return (1 - w) * ty[k] + w * ty[k + 1];
}

void dem_prescribed_flow_at(const ij_scene *s, const ij_channel *ch, ij_flow_sections *f)
{
    const ij_ice_scene *ice = &s->ice;
    const int n = ch->n;
    for (int i = 0; i < n; i++) {
        const double H = table_at(ice->pf_x, ice->pf_stage, ice->pf_n, ch->x[i]);
        const double U = table_at(ice->pf_x, ice->pf_velocity, ice->pf_n, ch->x[i]);
        ij_wet w;
        ij_section_wet(ch, i, H, &w);
        f->stage[i] = H;
        f->velocity[i] = U;
        f->porous_force[i] = table_at(ice->pf_x, ice->pf_porous, ice->pf_n, ch->x[i]);
        f->shear_force[i] = 0;
        f->discharge[i] = U * w.area;
    }
    /* the water surface's slope at the sections: central differences of the
     * sections' stages, one-sided at the channel's two ends */
    for (int i = 0; i < n; i++) {
        const int a = i > 0 ? i - 1 : i, b = i + 1 < n ? i + 1 : i;
        f->slope[i] = b > a ? (f->stage[b] - f->stage[a]) / (ch->x[b] - ch->x[a]) : 0.0;
    }
}

int dem_prescribed_flow(const ij_scene *s, const ij_channel *ch, ij_flow_sections *f)
{
    if (ij_flow_sections_alloc(f, ch->n) != 0) return -1;
    dem_prescribed_flow_at(s, ch, f);
    return 0;
}

void dem_ice_momentum(const dem *d, double P[3])
{
    P[0] = P[1] = P[2] = 0;
    int nf = dem_nfloes(d);
    for (int i = 0; i < nf; i++) {
        ij_vec3 x, v, w;
        ij_quat q;
        double mass, vol, I1, I3;
        dem_floe_state(d, i, &x, &v, &q, &w);
        dem_floe_props(d, i, &mass, &vol, &I1, &I3);
        P[0] += mass * v.x;
        P[1] += mass * v.y;
        P[2] += mass * v.z;
    }
}

void dem_diag_forces(const double force[DEM_F_NKIND][3], const double momentum_rate[3],
                     const double residual[3], double out[IJ_H5_NFORCE][3])
{
    for (int c = 0; c < 3; c++) {
        out[IJ_H5_F_PIERS][c] = force[DEM_F_PIERS][c];
        out[IJ_H5_F_BED][c] = force[DEM_F_BED][c];
        out[IJ_H5_F_BARRIER][c] = force[DEM_F_BARRIER][c];
        out[IJ_H5_F_DRAG][c] = force[DEM_F_DRAG][c];
        out[IJ_H5_F_POROUS][c] = force[DEM_F_POROUS][c];
        out[IJ_H5_F_PRESSURE][c] = force[DEM_F_PRESSURE][c];
        out[IJ_H5_F_GRAVITY_BUOYANCY][c] = force[DEM_F_BUOYANCY][c] + force[DEM_F_GRAVITY][c];
        out[IJ_H5_F_MOMENTUM_RATE][c] = momentum_rate[c];
        out[IJ_H5_F_RESIDUAL][c] = residual[c];
    }
}

int dem_snap_fill(const dem *d, dem_snap *b, double t, ij_h5_floes_row *row)
{
    int cap = dem_capacity(d);
    if (cap > b->cap) {
        size_t c = (size_t)cap + 1;
        b->pos = realloc(b->pos, sizeof(double) * 3 * c);
        b->quat = realloc(b->quat, sizeof(double) * 4 * c);
        b->r1 = realloc(b->r1, sizeof(double) * c);
        b->r2 = realloc(b->r2, sizeof(double) * c);
        b->vel = realloc(b->vel, sizeof(double) * 3 * c);
        b->omega = realloc(b->omega, sizeof(double) * 3 * c);
        b->fc = realloc(b->fc, sizeof(double) * 3 * c);
        b->nc = realloc(b->nc, sizeof(int) * c);
        if (!b->pos || !b->quat || !b->r1 || !b->r2 || !b->vel || !b->omega || !b->fc || !b->nc)
            return -1;
        b->cap = cap;
    }
    dem_snapshot(d, cap, b->pos, b->quat);
    dem_snapshot_dynamics(d, cap, b->vel, b->omega, b->fc, b->nc);
    /* the sizes of the ids: diameter 2 (R1 + R2), thickness 2 R2 */
    dem_id_sizes(d, cap, b->r1, b->r2);
    for (int k = 0; k < cap; k++) {
        int present = isfinite(b->pos[3 * k]);
        double R2 = b->r2[k] / 2;
        b->r1[k] = present ? b->r1[k] / 2 - R2 : NAN;
        b->r2[k] = present ? R2 : NAN;
    }
    memset(row, 0, sizeof *row);
    row->time = t;
    row->nf = cap;
    row->pos = b->pos;
    row->quat = b->quat;
    row->r1 = b->r1;
    row->r2 = b->r2;
    row->vel = b->vel;
    row->omega = b->omega;
    row->fcontact = b->fc;
    row->ncontact = b->nc;
    return 0;
}

void dem_snap_free(dem_snap *b)
{
    free(b->pos);
    free(b->quat);
    free(b->r1);
    free(b->r2);
    free(b->vel);
    free(b->omega);
    free(b->fc);
    free(b->nc);
    memset(b, 0, sizeof *b);
}

/* Means over the windows since the last row of the diagnostics. */
typedef struct {
    double force[DEM_F_NKIND][3], mr[3], res[3];
    double *pf, *pm;
    int npier, n;
} diag_acc;

static void acc_add(diag_acc *a, const dem_diag *g)
{
    for (int k = 0; k < DEM_F_NKIND; k++)
        for (int c = 0; c < 3; c++) a->force[k][c] += g->force[k][c];
    for (int c = 0; c < 3; c++) {
        a->mr[c] += g->momentum_rate[c];
        a->res[c] += g->residual[c];
    }
    for (int k = 0; k < 3 * a->npier; k++) a->pf[k] += g->pier_force[k];
    for (int k = 0; k < a->npier; k++) a->pm[k] += g->pier_moment[k];
    a->n++;
}

/* The row of the window means since the last row, then start again. */
static int acc_row(diag_acc *a, dem *d, double t, double dtc, ij_h5 *h)
{
    double inv = a->n > 0 ? 1.0 / a->n : 0.0;
    for (int k = 0; k < DEM_F_NKIND; k++)
        for (int c = 0; c < 3; c++) a->force[k][c] *= inv;
    for (int c = 0; c < 3; c++) {
        a->mr[c] *= inv;
        a->res[c] *= inv;
    }
    for (int k = 0; k < 3 * a->npier; k++) a->pf[k] *= inv;
    for (int k = 0; k < a->npier; k++) a->pm[k] *= inv;
    ij_h5_diag_row r;
    memset(&r, 0, sizeof r);
    r.time = t;
    dem_diag_forces((const double(*)[3])a->force, a->mr, a->res, r.force);
    dem_ice_momentum(d, r.momentum);
    r.npier = a->npier;
    r.pier_force = a->pf;
    r.pier_moment = a->pm;
    dem_energy e;
    dem_energy_now(d, &e);
    const double ev[IJ_H5_NENERGY] = {e.kinetic, e.potential, e.elastic, e.dissipated_normal,
                                      e.dissipated_friction, e.fluid_work, e.inflow, e.outflow,
                                      e.error};
    memcpy(r.energy, ev, sizeof ev);
    const dem_diag *g = dem_get_diag(d);
    r.nfloes = dem_nfloes(d);
    r.ncontacts = dem_ncontacts(d);
    r.entered = g->entered;
    r.left = g->left;
    r.substeps = (int64_t)floor(dtc / dem_dt(d) + 0.5);
    r.max_overlap = g->max_overlap;
    int rc = ij_h5_append_diag(h, &r);
    memset(a->force, 0, sizeof a->force);
    memset(a->mr, 0, sizeof a->mr);
    memset(a->res, 0, sizeof a->res);
    memset(a->pf, 0, sizeof(double) * 3 * (size_t)(a->npier + 1));
    memset(a->pm, 0, sizeof(double) * (size_t)(a->npier + 1));
    a->n = 0;
    ij_info("t = %7.2f s: %d floes, %d contacts, energy error %.2e", t, dem_nfloes(d),
            dem_ncontacts(d), e.error);
    return rc;
}

/* The prescribed flow's rows: the state, no books (NaN), the gauges. */
static int flow_rows(ij_h5 *h, const ij_scene *s, const ij_channel *ch, double t,
                     const ij_flow_sections *flow)
{
    ij_flow_book b = {NAN, NAN, NAN, NAN, NAN};
    int rc = ij_h5_append_flow(h, t, flow, &b);
    const int ng = s->ngauges;
    const char **names = calloc((size_t)ng + 1, sizeof *names);
    double *gx = calloc((size_t)ng + 1, sizeof *gx);
    if (!names || !gx) rc = -1;
    for (int k = 0; k < ng && rc == 0; k++) {
        names[k] = s->gauges[k].name;
        gx[k] = s->gauges[k].chainage;
    }
    if (rc == 0)
        rc = ij_h5_append_gauges(h, ch->x, ch->n, ng, names, gx, flow->stage, flow->discharge);
    free(names);
    free(gx);
    return rc ? -1 : 0;
}

int dem_run_standalone(const ij_scene *s, const ij_channel *ch, const char *out)
{
    if (!s->has_prescribed_flow) {
        ij_error("%s: --standalone needs a 'prescribed_flow' section in the scene", s->path);
        return 2;
    }
    ij_flow_sections flow = {0};
    if (dem_prescribed_flow(s, ch, &flow) != 0) return 1;
    dem *d = dem_create(s, ch);
    if (!d) {
        ij_flow_sections_free(&flow);
        return 1;
    }
    dem_set_flow(d, &flow);
    if (dem_prepare(d) != 0) {
        dem_free(d);
        ij_flow_sections_free(&flow);
        return 1;
    }
    ij_h5 *h = ij_h5_create(out, s->text);
    ij_provenance pv = {"icejam-dem --standalone", "prescribed_flow", s->path, s->hash, s->seed,
                        NULL};
    ij_provenance_log(&pv);
    if (!h || ij_h5_provenance(h, &pv) != 0 || ij_h5_write_sections(h, ch) != 0 ||
        ij_h5_write_structure(h, s, ch) != 0) {
        if (h) ij_h5_close(h);
        dem_free(d);
        ij_flow_sections_free(&flow);
        return 1;
    }
    const int n = ch->n, npier = s->ice.npiers;
    ij_ice_sections ice = {0};
    ij_ice_sections_alloc(&ice, n);
    dem_snap snap = {0};
    diag_acc acc;
    memset(&acc, 0, sizeof acc);
    acc.npier = npier;
    acc.pf = calloc((size_t)(npier + 1) * 3, sizeof(double));
    acc.pm = calloc((size_t)(npier + 1), sizeof(double));

    double dtc = s->dt_couple > 0 ? s->dt_couple : 0.1;
    long nwin = (long)ceil(s->duration / dtc - 1e-9);
    long out_every = (long)llround(s->output_interval / dtc);
    /* snapshot_interval 0: no snapshots (docs/scene.md) */
    long snap_every = s->snapshot_interval > 0 ? (long)llround(s->snapshot_interval / dtc) : 0;
    if (out_every < 1) out_every = 1;
    if (s->snapshot_interval > 0 && snap_every < 1) snap_every = 1;
    int rc = !acc.pf || !acc.pm;

    for (long w = 0; w <= nwin && rc == 0; w++) {
        double t = w * dtc;
        if (w > 0) {
            if (dem_advance(d, t) != 0) {
                rc = 1;
                break;
            }
            acc_add(&acc, dem_get_diag(d));
        }
        if (w % out_every == 0) {
            dem_get_ice(d, &ice);
            rc |= ij_h5_append_ice(h, t, &ice) != 0;
            rc |= flow_rows(h, s, ch, t, &flow) != 0;
            /* the diagnostics average windows: their first row ends one (docs/outputs.md) */
            if (w > 0) rc |= acc_row(&acc, d, t, dtc, h) != 0;
        }
        if (snap_every > 0 && w % snap_every == 0) {
            ij_h5_floes_row fr;
            rc |= dem_snap_fill(d, &snap, t, &fr) != 0 || ij_h5_append_floes(h, &fr) != 0;
        }
        /* a failed flush (a full disk) ends the run: what was flushed before stays */
        if (ij_h5_flush(h) != 0) {
            ij_error("standalone: results can no longer be written to %s at t = %g s: the run "
                     "stops (the rows flushed before are kept)", out, t);
            rc = 1;
            break;
        }
    }
    if (rc == 0 && ij_h5_flush(h) != 0) rc = 1;
    if (ij_h5_close(h) != 0) rc = 1;
    const dem_diag *g = dem_get_diag(d);
    ij_info("done: %d floes placed or fed, %d left downstream", g->entered, g->left);
    free(acc.pf);
    free(acc.pm);
    dem_snap_free(&snap);
    ij_ice_sections_free(&ice);
    ij_flow_sections_free(&flow);
    dem_free(d);
    return rc;
}
