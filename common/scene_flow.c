/* The scene's `flow:` section: keys of the hydraulic model (docs/scene-flow.md).
 * Every key is read with a range-checked getter so a bad value is reported as
 * "FILE:LINE: key 'flow.x': problem"; unknown keys are caught afterwards by
 * ij_cfg_check_unused in scene.c. */
#include "ij_scene.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* Table rows must have strictly increasing first column. */
static int check_increasing(ij_cfg *c, const ij_node *map, const char *key, const double *t,
                            int nrows, int ncols)
{
    for (int i = 1; i < nrows; i++)
        if (!(t[i * ncols] > t[(i - 1) * ncols]))
            return ij_cfg_fail(c, map, key, "row %d: first column must increase (%g after %g)",
                               i + 1, t[i * ncols], t[(i - 1) * ncols]);
    return 0;
}

static int parse_upstream(ij_scene *s, const ij_node *f)
{
    ij_cfg *c = &s->cfg;
    ij_flow_scene *fl = &s->flow;
    const ij_node *u = ij_cfg_map(c, f, "upstream", 1);
    if (!u) return -1;
    int hasq = ij_cfg_has(u, "discharge"), hash = ij_cfg_has(u, "hydrograph");
    if (hasq == hash)
        return ij_cfg_fail(c, u, NULL, "give exactly one of 'discharge' (m^3/s) or "
                                       "'hydrograph' ([[t, Q], ...])");
    if (hasq) {
        double q = 0;
        if (ij_cfg_double(c, u, "discharge", 1, 1e-6, 1e6, &q)) return -1;
        fl->up_table = malloc(2 * sizeof(double));
        if (!fl->up_table) return ij_cfg_fail(c, u, "discharge", "out of memory");
        fl->up_table[0] = 0;
        fl->up_table[1] = q;
        fl->up_n = 1;
        return 0;
    }
    if (ij_cfg_table(c, u, "hydrograph", 1, 2, &fl->up_table, &fl->up_n)) return -1;
    for (int i = 0; i < fl->up_n; i++)
        if (!(fl->up_table[2 * i + 1] > 0 && fl->up_table[2 * i + 1] <= 1e6))
            return ij_cfg_fail(c, u, "hydrograph", "row %d: discharge %g m^3/s is not in (0, 1e6]",
                               i + 1, fl->up_table[2 * i + 1]);
    return check_increasing(c, u, "hydrograph", fl->up_table, fl->up_n, 2);
}

static int parse_downstream(ij_scene *s, const ij_node *f)
{
    ij_cfg *c = &s->cfg;
    ij_flow_scene *fl = &s->flow;
    const ij_node *d = ij_cfg_map(c, f, "downstream", 0);
    fl->down_type = IJ_FLOW_DOWN_NORMAL;
    fl->down_slope = s->channel.slope;
    if (!d) return c->failed ? -1 : 0;
    static const char *const types[] = {"normal_depth", "stage", NULL};
    if (ij_cfg_choice(c, d, "type", 1, types, &fl->down_type)) return -1;
    if (fl->down_type == IJ_FLOW_DOWN_NORMAL) {
        if (ij_cfg_double(c, d, "slope", 0, 1e-7, 0.5, &fl->down_slope)) return -1;
        if (!(fl->down_slope > 0))
            return ij_cfg_fail(c, d, "slope", "normal depth needs a positive slope "
                                              "(the channel slope is %g)", fl->down_slope);
        return 0;
    }
    int hasv = ij_cfg_has(d, "stage"), hash = ij_cfg_has(d, "hydrograph");
    if (hasv == hash)
        return ij_cfg_fail(c, d, NULL, "type stage: give exactly one of 'stage' (m) or "
                                       "'hydrograph' ([[t, H], ...])");
    if (hasv) {
        double h = 0;
        if (ij_cfg_double(c, d, "stage", 1, -1e5, 1e5, &h)) return -1;
        fl->down_table = malloc(2 * sizeof(double));
        if (!fl->down_table) return ij_cfg_fail(c, d, "stage", "out of memory");
        fl->down_table[0] = 0;
        fl->down_table[1] = h;
        fl->down_n = 1;
        return 0;
    }
    if (ij_cfg_table(c, d, "hydrograph", 1, 2, &fl->down_table, &fl->down_n)) return -1;
    return check_increasing(c, d, "hydrograph", fl->down_table, fl->down_n, 2);
}

static int parse_ice(ij_scene *s, const ij_node *f)
{
    ij_cfg *c = &s->cfg;
    ij_flow_scene *fl = &s->flow;
    const ij_node *ic = ij_cfg_map(c, f, "ice", 0);
    fl->ice_type = IJ_FLOW_ICE_NONE;
    if (!ic) return c->failed ? -1 : 0;
    static const char *const types[] = {"none", "cover", "jam", NULL};
    if (ij_cfg_choice(c, ic, "type", 1, types, &fl->ice_type)) return -1;
    ij_cfg_double(c, ic, "velocity", 0, -20, 20, &fl->ice_velocity);
    if (fl->ice_type == IJ_FLOW_ICE_COVER) {
        fl->cover_porosity = 0;
        fl->cover_coverage = 1;
        fl->cover_from = -1e9;
        fl->cover_to = 1e9;
        ij_cfg_double(c, ic, "thickness", 1, 1e-3, 50, &fl->cover_thickness);
        ij_cfg_double(c, ic, "porosity", 0, 0, 0.99, &fl->cover_porosity);
        ij_cfg_double(c, ic, "coverage", 0, 1e-3, 1, &fl->cover_coverage);
        ij_cfg_double(c, ic, "from", 0, -1e9, 1e9, &fl->cover_from);
        ij_cfg_double(c, ic, "to", 0, -1e9, 1e9, &fl->cover_to);
        if (c->failed) return -1;
        if (!(fl->cover_to > fl->cover_from))
            return ij_cfg_fail(c, ic, "to", "%g m must be above 'from' (%g m)", fl->cover_to,
                               fl->cover_from);
    } else if (fl->ice_type == IJ_FLOW_ICE_JAM) {
        static const char *const el[] = {"absolute", "bed", NULL};
        int rel = 0;
        if (ij_cfg_choice(c, ic, "elevation", 0, el, &rel)) return -1;
        fl->jam_relative = rel;
        if (ij_cfg_table(c, ic, "table", 1, 4, &fl->jam_table, &fl->jam_n)) return -1;
        if (check_increasing(c, ic, "table", fl->jam_table, fl->jam_n, 4)) return -1;
        for (int i = 0; i < fl->jam_n; i++) {
            const double *r = fl->jam_table + 4 * i;
            if (!(r[2] >= r[1]))
                return ij_cfg_fail(c, ic, "table", "row %d: top %g m is below bottom %g m", i + 1,
                                   r[2], r[1]);
            if (!(r[3] >= 0 && r[3] <= 0.99))
                return ij_cfg_fail(c, ic, "table", "row %d: porosity %g is not in [0, 0.99]",
                                   i + 1, r[3]);
        }
    }
    return c->failed ? -1 : 0;
}

int ij_scene_flow_parse(ij_scene *s, const ij_node *root)
{
    ij_cfg *c = &s->cfg;
    ij_flow_scene *fl = &s->flow;
    memset(fl, 0, sizeof *fl);
    strcpy(fl->model, "preissmann");
    fl->theta = 0.6;
    fl->dt = s->dt_couple;
    fl->newton_tol = 1e-10;
    fl->newton_max_iter = 20;
    fl->newton_max_halvings = 6;
    fl->down_type = IJ_FLOW_DOWN_NORMAL;
    fl->down_slope = s->channel.slope;
    fl->gravity = 9.81;
    fl->rho_w = 1000;
    fl->rho_i = 900;
    fl->ice_n = s->channel.manning_n > 0 ? s->channel.manning_n : 0.03;
    fl->k_p = 0.7;
    /* Table 1 floe, 2.6 m by 0.6 m: R2 = 0.3, R1 = 1.0; d_s = 6 V / S (DESIGN.md). */
    {
        const double r1 = 1.0, r2 = 0.3, pi = 3.14159265358979323846;
        double v = 2 * pi * r1 * r1 * r2 + pi * pi * r1 * r2 * r2 + 4.0 / 3.0 * pi * r2 * r2 * r2;
        double a = 2 * pi * r1 * r1 + 2 * pi * pi * r1 * r2 + 4 * pi * r2 * r2;
        fl->d_s = 6 * v / a;
    }
    fl->porosity_max = 0.95;
    fl->composite_du = 0.05;
    fl->contact_depth = 0.02;
    fl->ice_drag_source = 1;
    fl->floating_ice = 1;
    fl->ice_type = IJ_FLOW_ICE_NONE;

    const ij_node *f = ij_cfg_map(c, root, "flow", 0);
    if (!f) return c->failed ? -1 : 0;
    fl->present = 1;
    ij_cfg_string(c, f, "model", 0, fl->model, sizeof fl->model);
    ij_cfg_double(c, f, "theta", 0, 0.5, 1.0, &fl->theta);
    ij_cfg_double(c, f, "dt", 0, 1e-6, 3600, &fl->dt);
    if (c->failed) return -1;
    if (s->dt_couple > 0) {
        double r = s->dt_couple / fl->dt;
        if (fl->dt > s->dt_couple * (1 + 1e-12) || fabs(r - floor(r + 0.5)) > 1e-9 * r)
            return ij_cfg_fail(c, f, "dt", "%g s must divide time.dt_couple (%g s) a whole "
                                           "number of times", fl->dt, s->dt_couple);
    }
    const ij_node *nw = ij_cfg_map(c, f, "newton", 0);
    if (nw) {
        ij_cfg_double(c, nw, "tol", 0, 1e-14, 1e-2, &fl->newton_tol);
        ij_cfg_int(c, nw, "max_iter", 0, 1, 1000, &fl->newton_max_iter);
        ij_cfg_int(c, nw, "max_halvings", 0, 0, 30, &fl->newton_max_halvings);
    }
    if (c->failed) return -1;
    if (parse_upstream(s, f) || parse_downstream(s, f)) return -1;
    /* The initial state is the steady state for the initial ice; the key
     * exists so that a scene can say so (and a future option has a place). */
    static const char *const inits[] = {"steady", NULL};
    int init = 0;
    ij_cfg_choice(c, f, "initial", 0, inits, &init);
    ij_cfg_double(c, f, "gravity", 0, 0.1, 100, &fl->gravity);
    ij_cfg_double(c, f, "water_density", 0, 500, 2000, &fl->rho_w);
    ij_cfg_double(c, f, "ice_density", 0, 100, 2000, &fl->rho_i);
    ij_cfg_double(c, f, "ice_manning_n", 0, 1e-4, 1.0, &fl->ice_n);
    ij_cfg_double(c, f, "k_p", 0, 1e-3, 100, &fl->k_p);
    const ij_node *fl_floe = ij_cfg_map(c, f, "floe", 0);
    if (fl_floe) {
        double d = 2.6, h = 0.6;
        ij_cfg_double(c, fl_floe, "diameter", 0, 1e-3, 1e3, &d);
        ij_cfg_double(c, fl_floe, "thickness", 0, 1e-3, 1e2, &h);
        if (c->failed) return -1;
        if (!(d > h))
            return ij_cfg_fail(c, fl_floe, "diameter", "%g m must exceed the thickness %g m", d, h);
        const double r2 = h / 2, r1 = d / 2 - r2, pi = 3.14159265358979323846;
        double v = 2 * pi * r1 * r1 * r2 + pi * pi * r1 * r2 * r2 + 4.0 / 3.0 * pi * r2 * r2 * r2;
        double a = 2 * pi * r1 * r1 + 2 * pi * pi * r1 * r2 + 4 * pi * r2 * r2;
        fl->d_s = 6 * v / a;
    }
    ij_cfg_double(c, f, "d_s", 0, 1e-4, 1e3, &fl->d_s);
    ij_cfg_double(c, f, "porosity_max", 0, 0.1, 0.999, &fl->porosity_max);
    ij_cfg_double(c, f, "composite_du", 0, 1e-4, 10, &fl->composite_du);
    ij_cfg_double(c, f, "contact_depth", 0, 1e-4, 1, &fl->contact_depth);
    ij_cfg_bool(c, f, "ice_drag_source", 0, &fl->ice_drag_source);
    ij_cfg_bool(c, f, "floating_ice", 0, &fl->floating_ice);
    if (c->failed) return -1;
    if (fl->rho_i >= fl->rho_w)
        return ij_cfg_fail(c, f, "ice_density", "%g kg/m^3 must be below water_density %g "
                                                "(ice floats)", fl->rho_i, fl->rho_w);
    if (parse_ice(s, f)) return -1;
    /* A prescribed jam gives absolute elevations: it stays where it is unless
     * the scene asks for floating ice explicitly (a floating jam would be
     * re-anchored to the table every step, a spurious forcing). */
    if (fl->ice_type == IJ_FLOW_ICE_JAM && !ij_cfg_has(f, "floating_ice")) fl->floating_ice = 0;
    return c->failed ? -1 : 0;
}

void ij_scene_flow_free(ij_flow_scene *f)
{
    free(f->up_table);
    free(f->down_table);
    free(f->jam_table);
    f->up_table = f->down_table = f->jam_table = NULL;
}
