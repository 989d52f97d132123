/* Standalone run of a flow model: the ice comes from the scene (flow.ice),
 * results go to HDF5 with the names of DESIGN.md "Outputs" plus extras
 * (docs/model.md (part 2), "Outputs"). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "flow_model.h"
#include "flow_service.h"
#include "ij_channel.h"
#include "ij_h5.h"
#include "ij_log.h"
#include "prescribed_ice.h"

typedef struct {
    const ij_scene *s;
    const ij_channel *ch;
    const flow_model_ops *ops;
    void *m;
    ij_h5 *h5;
    ij_ice_sections ice;
    ij_flow_sections fl;
    double *row, *wa, *sq;
    int *g_i;       /* gauge: section and weight */
    double *g_w;
    int gauges_attr_done;
} standalone_run;

static int write_rows(standalone_run *r, double t)
{
    const int n = r->ch->n;
    ij_h5 *h = r->h5;
    size_t dn[1] = {(size_t)n};
    flow_totals tot;
    flow_diag dg = {0};
    dg.water_area = r->wa;
    dg.seepage_q = r->sq;
    if (r->ops->state(r->m, &r->fl) || r->ops->totals(r->m, &tot)) return -1;
    if (r->ops->diag) r->ops->diag(r->m, &dg);
    int rc = 0;
    rc |= ij_h5_append(h, "/flow/time", &t, 0, NULL);
    rc |= ij_h5_append(h, "/flow/stage", r->fl.stage, 1, dn);
    rc |= ij_h5_append(h, "/flow/discharge", r->fl.discharge, 1, dn);
    rc |= ij_h5_append(h, "/flow/velocity", r->fl.velocity, 1, dn);
    rc |= ij_h5_append(h, "/flow/slope", r->fl.slope, 1, dn);
    rc |= ij_h5_append(h, "/flow/porous_force", r->fl.porous_force, 1, dn);
    if (r->ops->diag) {
        rc |= ij_h5_append(h, "/flow/water_area", r->wa, 1, dn);
        rc |= ij_h5_append(h, "/flow/seepage_discharge", r->sq, 1, dn);
    }
    rc |= ij_h5_append(h, "/flow/water_volume", &tot.water_volume, 0, NULL);
    rc |= ij_h5_append(h, "/flow/inflow_volume", &tot.inflow, 0, NULL);
    rc |= ij_h5_append(h, "/flow/outflow_volume", &tot.outflow, 0, NULL);
    rc |= ij_h5_append_ice(h, t, &r->ice);
    for (int k = 0; k < r->s->ngauges; k++) {
        char name[256];
        int i = r->g_i[k];
        double w = r->g_w[k];
        double st = (1 - w) * r->fl.stage[i] + w * r->fl.stage[i + 1];
        snprintf(name, sizeof name, "/gauges/%s/stage", r->s->gauges[k].name);
        rc |= ij_h5_append(h, name, &st, 0, NULL);
        if (!r->gauges_attr_done) {
            char grp[256];
            snprintf(grp, sizeof grp, "/gauges/%s", r->s->gauges[k].name);
            rc |= ij_h5_attr_double(h, name, "chainage", r->s->gauges[k].chainage);
            rc |= ij_h5_attr_double(h, grp, "chainage", r->s->gauges[k].chainage);
        }
    }
    r->gauges_attr_done = 1;
    rc |= ij_h5_flush(h);
    if (rc) ij_error("flow: writing results at t = %g s failed", t);
    return rc ? -1 : 0;
}

int flow_run_standalone(const ij_scene *s, const char *model_name, const char *out_path)
{
    standalone_run r;
    memset(&r, 0, sizeof r);
    r.s = s;
    ij_channel ch;
    if (ij_channel_build(s, &ch) != 0) return 1;
    r.ch = &ch;
    int code = 1;
    const int n = ch.n;
    r.ops = flow_model_find(model_name);
    if (!r.ops) {
        ij_error("%s: flow model '%s' is unknown", s->path, model_name);
        goto done;
    }
    if (ij_ice_sections_alloc(&r.ice, n) || ij_flow_sections_alloc(&r.fl, n)) goto done;
    r.wa = calloc((size_t)n, sizeof(double));
    r.sq = calloc((size_t)n, sizeof(double));
    r.g_i = calloc((size_t)(s->ngauges + 1), sizeof(int));
    r.g_w = calloc((size_t)(s->ngauges + 1), sizeof(double));
    if (!r.wa || !r.sq || !r.g_i || !r.g_w) goto done;
    for (int k = 0; k < s->ngauges; k++) ij_channel_locate(&ch, s->gauges[k].chainage, &r.g_i[k], &r.g_w[k]);
    if (r.ops->create(s, &ch, &r.m) != 0) goto done;

    /* Initial state: the model's first guess places floating ice; then the
     * steady state for that ice. */
    const double t0 = 0;
    if (flow_init_prescribed(r.ops, r.m, s, &ch, t0, &r.ice, &r.fl) != 0) goto done;

    r.h5 = ij_h5_create(out_path, s->text);
    if (!r.h5 || ij_h5_write_sections(r.h5, &ch) != 0) goto done;
    ij_h5_attr_string(r.h5, "/flow", "model", r.ops->name);
    if (write_rows(&r, t0)) goto done;

    const double dt = s->flow.dt;
    const long nsteps = lround(s->duration / dt);
    const long every = lround(s->output_interval / dt) > 0 ? lround(s->output_interval / dt) : 1;
    double w0 = ij_wtime(), next_report = w0 + 5;
    for (long k = 1; k <= nsteps; k++) {
        double t = t0 + (k - 1) * dt, t1 = t0 + k * dt;
        flow_prescribed_ice(s, &ch, r.fl.stage, t1, &r.ice);
        if (r.ops->set_ice(r.m, &r.ice)) goto done;
        int rc = r.ops->step(r.m, t, dt);
        if (rc != 0) {
            ij_error("flow: the run stops at t = %g s (%s)", t, rc > 0 ? "step failed" : "fatal");
            goto done;
        }
        if (r.ops->state(r.m, &r.fl)) goto done;
        if (k % every == 0 || k == nsteps) {
            flow_prescribed_ice(s, &ch, r.fl.stage, t1, &r.ice); /* on the new stage */
            if (write_rows(&r, t1)) goto done;
        }
        if (ij_wtime() > next_report) {
            ij_info("t = %.1f of %.1f s", t1, s->duration);
            next_report += 5;
        }
    }
    flow_totals tot;
    r.ops->totals(r.m, &tot);
    ij_info("done: %ld steps, %.2f Newton iterations per step, %ld halvings, %.1f us per step",
            tot.steps, tot.steps ? (double)tot.newton_iters / tot.steps : 0.0, tot.halvings,
            nsteps ? 1e6 * (ij_wtime() - w0) / nsteps : 0.0);
    code = 0;
done:
    if (r.h5 && ij_h5_close(r.h5) != 0) code = 1;
    if (r.m) r.ops->destroy(r.m);
    ij_ice_sections_free(&r.ice);
    ij_flow_sections_free(&r.fl);
    free(r.wa);
    free(r.sq);
    free(r.g_i);
    free(r.g_w);
    ij_channel_free(&ch);
    return code;
}
