/* The DEM's scene sections: `ice`, `structure` and `prescribed_flow`.
 * Every key, default and unit is listed in docs/scene-ice.md. Defaults are the
 * paper's Table 1 where it gives a value. */
#include "ij_scene.h"
#include "ij_seepage.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "ij_channel.h"

/* The prescribed water's ranges (the uniform stage and every table row). */
#define IJ_PF_STAGE_MIN -1e4
#define IJ_PF_STAGE_MAX 1e5
#define IJ_PF_VELOCITY_MAX 100.0

const char *const ij_contact_law_names[] = {"linear", "hertz_mindlin", NULL};

static void ice_defaults(ij_ice_scene *ice, const ij_scene *s)
{
    ice->density = 900.0;
    ice->water_density = 1000.0;
    ice->gravity = 9.81;
    ice->diameter = 2.6;
    ice->thickness = 0.6;
    ice->diameter_sd = 0.0;
    ice->thickness_sd = 0.0;
    ice->diameter_min = 0.0;
    ice->diameter_max = INFINITY;
    ice->kn = 1.0e6;
    ice->kt_ratio = 0.5;
    ice->restitution = 0.3;
    ice->mu_ice = 0.3;
    ice->mu_bed = 0.6;
    ice->mu_pier = 0.3;
    ice->mu_barrier = 0.3;
    ice->contact_law = IJ_LAW_LINEAR;
    ice->youngs_modulus = 1.0e6;
    ice->poisson_ratio = 0.33;
    ice->hertz_radius = 0.0;
    ice->cd_normal = 1.17;
    ice->cd_tangential = 0.1;
    ice->shadow_angle = 45.0;
    ice->shadow_distance = 1.25;
    ice->dt = 0.004;
    ice->dt_fraction = 0.3;
    ice->max_overlap = 0.5;
    ice->skin = 0.3;
    ice->threads = 0;
    ice->sleep = 0;
    ice->sleep_velocity = 0.002;
    ice->sleep_time = 1.0;
    ice->wake_stage = 0.005;
    ice->wake_velocity = 0.005;
    ice->buoyancy_azimuth = 8;
    ice->buoyancy_rim = 4;
    ice->pack_count = 0;
    ice->pack_x_min = 0.0;
    ice->pack_x_max = NAN; /* the channel's end, set by the DEM (survey lengths come later) */
    ice->pack_gap = 0.05;
    ice->pack_margin = 0.5;
    ice->pack_prepare = IJ_PACK_DRIFT;
    ice->feed_rate = 0.0;
    ice->feed_chainage = 5.0;
    ice->feed_start = 0.0;
    ice->feed_end = INFINITY;
    ice->feed_velocity = -1.0;
    ice->outflow_chainage = NAN; /* 1 m before the channel's end, set by the DEM */
    ice->max_floes = 0;
    ice->has_barrier = 0;
    ice->barrier_remove = -1.0;
    ice->barrier_release = IJ_RELEASE_NEVER;
    ice->release_flow_tol = 0.02;
    ice->release_force_tol = 0.02;
    ice->release_settle_time = 10.0;
    ice->release_max_wait = INFINITY;
    ice->release_at_max_wait = IJ_AT_MAX_WAIT_STOP;
}

const char *const ij_pack_columns[IJ_PACK_NCOL] = {
    "x", "y", "z", "qw", "qx", "qy", "qz", "vx", "vy", "vz", "wx", "wy", "wz",
    "diameter", "thickness"};

/* One comma-separated field of `line` from *pos, blanks trimmed, into out. */
static int csv_field(const char *line, size_t *pos, char *out, size_t outsize)
{
    size_t i = *pos, n = 0;
    while (line[i] == ' ' || line[i] == '\t') i++;
    while (line[i] && line[i] != ',') {
        if (n + 1 < outsize) out[n++] = line[i];
        i++;
    }
    while (n > 0 && (out[n - 1] == ' ' || out[n - 1] == '\t' || out[n - 1] == '\r')) n--;
    out[n] = 0;
    *pos = line[i] == ',' ? i + 1 : i;
    return line[i] == ',';
}

/* ice.pack.file: a CSV with a header naming its columns (ij_pack_columns;
 * x, y, diameter and thickness required, the rest default to 0, a floating
 * z and the identity orientation), one floe a row; '#' lines and blank lines
 * are skipped. Errors name the file, its line and column. The file's bytes
 * join the scene hash. */
static int parse_pack_file(ij_scene *s, const ij_node *p, const char *rel)
{
    ij_cfg *c = &s->cfg;
    ij_ice_scene *ice = &s->ice;
    char path[IJ_PATH_LEN];
    ij_scene_resolve(s, rel, path, sizeof path);
    snprintf(ice->pack_file, sizeof ice->pack_file, "%s", path);
    size_t len = 0;
    char *txt = ij_scene_read_file(path, &len);
    if (!txt) return ij_cfg_fail(c, p, "file", "cannot read '%s': %s", path, strerror(errno));
    s->hash = ij_fnv1a(s->hash, txt, len);
    s->files_hash = ij_fnv1a(s->files_hash, txt, len);
    int col_of[64], ncols = 0, have[IJ_PACK_NCOL] = {0}, nrows = 0, cap = 0, rc = 0;
    char field[256];
    char *save = NULL;
    int lineno = 0;
    for (char *line = txt; line && rc == 0; line = save) {
        char *nl = strchr(line, '\n');
        save = nl ? nl + 1 : NULL;
        if (nl) *nl = 0;
        lineno++;
        size_t k = 0;
        while (line[k] == ' ' || line[k] == '\t' || line[k] == '\r') k++;
        if (!line[k] || line[k] == '#') continue;
        size_t pos = 0;
        if (ncols == 0) { /* the header */
            int more = 1;
            while (more) {
                more = csv_field(line, &pos, field, sizeof field);
                int j = -1;
                for (int q = 0; q < IJ_PACK_NCOL; q++)
                    if (strcmp(field, ij_pack_columns[q]) == 0) j = q;
                if (ncols >= 64 || j < 0 || have[j]) {
                    rc = ij_cfg_fail(c, p, "file", "%s:%d: column %d: '%s' is %s (the columns: x, y, z, "
                                     "qw, qx, qy, qz, vx, vy, vz, wx, wy, wz, diameter, thickness)",
                                     path, lineno, ncols + 1, field,
                                     j >= 0 && ncols < 64 ? "named twice" : "not a column name");
                    break;
                }
                have[j] = 1;
                col_of[ncols++] = j;
            }
            static const int need[4] = {IJ_PACK_X, IJ_PACK_Y, IJ_PACK_DIAMETER, IJ_PACK_THICKNESS};
            for (int q = 0; q < 4 && rc == 0; q++)
                if (!have[need[q]])
                    rc = ij_cfg_fail(c, p, "file", "%s:%d: the header has no column '%s' (required: "
                                     "x, y, diameter, thickness)", path, lineno, ij_pack_columns[need[q]]);
            int nq = have[IJ_PACK_QW] + have[IJ_PACK_QX] + have[IJ_PACK_QY] + have[IJ_PACK_QZ];
            if (rc == 0 && nq != 0 && nq != 4)
                rc = ij_cfg_fail(c, p, "file", "%s:%d: the orientation needs all four columns qw, "
                                 "qx, qy, qz (or none)", path, lineno);
            continue;
        }
        if (nrows == cap) {
            cap = cap ? 2 * cap : 64;
            double *nf = realloc(ice->pack_floes, (size_t)cap * IJ_PACK_NCOL * sizeof(double));
            int *nlines = nf ? realloc(ice->pack_lines, (size_t)cap * sizeof(int)) : NULL;
            if (nf) ice->pack_floes = nf;
            if (nlines) ice->pack_lines = nlines;
            if (!nf || !nlines) {
                rc = ij_cfg_fail(c, p, "file", "%s: out of memory at line %d", path, lineno);
                break;
            }
        }
        double *r = ice->pack_floes + (size_t)nrows * IJ_PACK_NCOL;
        for (int q = 0; q < IJ_PACK_NCOL; q++) r[q] = 0.0;
        r[IJ_PACK_Z] = NAN;
        r[IJ_PACK_QW] = 1.0;
        int more = 1;
        for (int q = 0; q < ncols && rc == 0; q++) {
            if (!more) {
                rc = ij_cfg_fail(c, p, "file", "%s:%d: %d values, the header has %d columns", path,
                                 lineno, q, ncols);
                break;
            }
            more = csv_field(line, &pos, field, sizeof field);
            char *end;
            double v = strtod(field, &end);
            if (!field[0] || *end || !isfinite(v))
                rc = ij_cfg_fail(c, p, "file", "%s:%d: column %d (%s): '%s' is not a finite number",
                                 path, lineno, q + 1, ij_pack_columns[col_of[q]], field);
            r[col_of[q]] = v;
        }
        if (rc) break;
        if (more) {
            rc = ij_cfg_fail(c, p, "file", "%s:%d: more values than the header's %d columns", path,
                             lineno, ncols);
            break;
        }
        double dd = r[IJ_PACK_DIAMETER], h = r[IJ_PACK_THICKNESS];
        double qn = sqrt(r[IJ_PACK_QW] * r[IJ_PACK_QW] + r[IJ_PACK_QX] * r[IJ_PACK_QX] +
                         r[IJ_PACK_QY] * r[IJ_PACK_QY] + r[IJ_PACK_QZ] * r[IJ_PACK_QZ]);
        int cd = 0, ch = 0, cq = 0;
        for (int q = 0; q < ncols; q++) {
            if (col_of[q] == IJ_PACK_DIAMETER) cd = q + 1;
            if (col_of[q] == IJ_PACK_THICKNESS) ch = q + 1;
            if (col_of[q] == IJ_PACK_QW) cq = q + 1;
        }
        if (!(h > 0))
            rc = ij_cfg_fail(c, p, "file", "%s:%d: column %d (thickness): %g m must be positive",
                             path, lineno, ch, h);
        else if (!(dd > h))
            rc = ij_cfg_fail(c, p, "file", "%s:%d: column %d (diameter): %g m must exceed the "
                             "thickness %g m (a floe is a disk, d = 2 (R1 + R2), h = 2 R2)",
                             path, lineno, cd, dd, h);
        else if (fabs(qn - 1.0) > 1e-6)
            rc = ij_cfg_fail(c, p, "file", "%s:%d: column %d (qw..qz): the quaternion's norm is "
                             "%.9g, not 1 (to 1e-6): normalise it", path, lineno, cq, qn);
        ice->pack_lines[nrows++] = lineno;
    }
    free(txt);
    if (rc == 0 && ncols == 0)
        rc = ij_cfg_fail(c, p, "file", "%s: no header line (column names)", path);
    if (rc == 0 && nrows == 0)
        rc = ij_cfg_fail(c, p, "file", "%s: no floes (a header and no rows)", path);
    ice->pack_count = nrows;
    return rc;
}

static int parse_ice(ij_scene *s, const ij_node *ice_node)
{
    ij_cfg *c = &s->cfg;
    ij_ice_scene *ice = &s->ice;
    ij_cfg_double(c, ice_node, "density", 0, 1.0, 2000.0, &ice->density);
    ij_cfg_double(c, ice_node, "water_density", 0, 1.0, 2000.0, &ice->water_density);
    ij_cfg_double(c, ice_node, "gravity", 0, 0.0, 100.0, &ice->gravity);
    ij_cfg_double(c, ice_node, "outflow_chainage", 0, -INFINITY, INFINITY, &ice->outflow_chainage);
    ij_cfg_int(c, ice_node, "max_floes", 0, 0, IJ_MAX_FLOES, &ice->max_floes);
    if (!c->failed && !(ice->density < ice->water_density))
        ij_cfg_fail(c, ice_node, ij_cfg_has(ice_node, "density") ? "density" : "water_density",
                    "ice of %g kg/m^3 in water of %g kg/m^3 does not float: ice.density must be "
                    "below ice.water_density", ice->density, ice->water_density);

    const ij_node *f = ij_cfg_map(c, ice_node, "floe", 0);
    if (f) {
        ij_cfg_double(c, f, "diameter", 0, 1e-3, 1e3, &ice->diameter);
        ij_cfg_double(c, f, "thickness", 0, 1e-3, 1e2, &ice->thickness);
        ij_cfg_double(c, f, "diameter_sd", 0, 0.0, 1e3, &ice->diameter_sd);
        ij_cfg_double(c, f, "thickness_sd", 0, 0.0, 1e2, &ice->thickness_sd);
        ij_cfg_double(c, f, "diameter_min", 0, 0.0, 1e3, &ice->diameter_min);
        ij_cfg_double(c, f, "diameter_max", 0, 0.0, 1e3, &ice->diameter_max);
        if (!c->failed && ice->thickness >= ice->diameter)
            ij_cfg_fail(c, f, "thickness", "thickness %g m must be below the diameter %g m "
                        "(R1 = (d - h)/2 > 0)", ice->thickness, ice->diameter);
        if (!c->failed && !(ice->diameter_min <= ice->diameter_max))
            ij_cfg_fail(c, f, "diameter_max", "%g m is below diameter_min %g m: no floe size is "
                        "left", ice->diameter_max, ice->diameter_min);
        /* Sizes are drawn around the mean and redrawn outside [min, max]
         * (dem_place.c, draw_size_rng): the mean itself must be a size allowed. */
        if (!c->failed && !(ice->diameter >= ice->diameter_min && ice->diameter <= ice->diameter_max))
            ij_cfg_fail(c, f, ice->diameter < ice->diameter_min ? "diameter_min" : "diameter_max",
                        "the mean diameter %g m is outside [diameter_min, diameter_max] = "
                        "[%g, %g] m", ice->diameter, ice->diameter_min, ice->diameter_max);
        if (!c->failed && !(ice->diameter_max > ice->thickness))
            ij_cfg_fail(c, f, "diameter_max", "%g m must exceed the thickness %g m",
                        ice->diameter_max, ice->thickness);
    }
    const ij_node *k = ij_cfg_map(c, ice_node, "contact", 0);
    if (k) {
        ij_cfg_double(c, k, "kn", 0, 1.0, 1e12, &ice->kn);
        ij_cfg_double(c, k, "kt_ratio", 0, 0.0, 10.0, &ice->kt_ratio);
        ij_cfg_double(c, k, "restitution", 0, 1e-3, 1.0, &ice->restitution);
        ij_cfg_double(c, k, "mu_ice", 0, 0.0, 10.0, &ice->mu_ice);
        ij_cfg_double(c, k, "mu_bed", 0, 0.0, 10.0, &ice->mu_bed);
        ij_cfg_double(c, k, "mu_pier", 0, 0.0, 10.0, &ice->mu_pier);
        ij_cfg_double(c, k, "mu_barrier", 0, 0.0, 10.0, &ice->mu_barrier);
        ij_cfg_choice(c, k, "law", 0, ij_contact_law_names, &ice->contact_law);
        ij_cfg_double(c, k, "youngs_modulus", 0, 1e3, 1e12, &ice->youngs_modulus);
        ij_cfg_double(c, k, "poisson_ratio", 0, 0.0, 0.49, &ice->poisson_ratio);
        ij_cfg_double(c, k, "hertz_radius", 0, 0.0, 1e3, &ice->hertz_radius);
    }
    const ij_node *d = ij_cfg_map(c, ice_node, "drag", 0);
    if (d) {
        ij_cfg_double(c, d, "cd_normal", 0, 0.0, 100.0, &ice->cd_normal);
        ij_cfg_double(c, d, "cd_tangential", 0, 0.0, 100.0, &ice->cd_tangential);
        ij_cfg_double(c, d, "shadow_angle", 0, 0.0, 90.0, &ice->shadow_angle);
        ij_cfg_double(c, d, "shadow_distance", 0, 0.0, 10.0, &ice->shadow_distance);
    }
    const ij_node *n = ij_cfg_map(c, ice_node, "numerics", 0);
    if (n) {
        ij_cfg_double(c, n, "dt", 0, 1e-7, 1.0, &ice->dt);
        ij_cfg_double(c, n, "dt_fraction", 0, 1e-3, 1.0, &ice->dt_fraction);
        ij_cfg_double(c, n, "max_overlap", 0, 1e-3, 1.0, &ice->max_overlap);
        ij_cfg_double(c, n, "skin", 0, 0.0, 10.0, &ice->skin);
        ij_cfg_int(c, n, "threads", 0, 0, 1024, &ice->threads);
        ij_cfg_int(c, n, "buoyancy_azimuth", 0, 4, 256, &ice->buoyancy_azimuth);
        ij_cfg_int(c, n, "buoyancy_rim", 0, 1, 64, &ice->buoyancy_rim);
        const ij_node *sl = ij_cfg_map(c, n, "sleep", 0);
        if (sl) {
            ij_cfg_bool(c, sl, "enabled", 0, &ice->sleep);
            ij_cfg_double(c, sl, "velocity", 0, 0.0, 1.0, &ice->sleep_velocity);
            ij_cfg_double(c, sl, "time", 0, 0.0, 1e6, &ice->sleep_time);
            ij_cfg_double(c, sl, "wake_stage", 0, 0.0, 10.0, &ice->wake_stage);
            ij_cfg_double(c, sl, "wake_velocity", 0, 0.0, 10.0, &ice->wake_velocity);
        }
    }
    const ij_node *p = ij_cfg_map(c, ice_node, "pack", 0);
    if (p && ij_cfg_has(p, "file")) {
        static const char *const placing[] = {"count", "x_min", "x_max", "prepare", NULL};
        for (int j = 0; placing[j]; j++)
            if (ij_cfg_has(p, placing[j]))
                return ij_cfg_fail(c, p, placing[j], "the pack comes from ice.pack.file (every "
                                   "floe's position, size and velocity): '%s' does not apply",
                                   placing[j]);
        char rel[IJ_PATH_LEN];
        ij_cfg_string(c, p, "file", 1, rel, sizeof rel);
        ij_cfg_double(c, p, "gap", 0, 0.0, 100.0, &ice->pack_gap);
        ij_cfg_double(c, p, "margin", 0, 0.0, 100.0, &ice->pack_margin);
        if (c->failed || parse_pack_file(s, p, rel) != 0) return -1;
    } else if (p) {
        ij_cfg_int(c, p, "count", 1, 0, IJ_MAX_FLOES, &ice->pack_count);
        ij_cfg_double(c, p, "x_min", 0, -INFINITY, INFINITY, &ice->pack_x_min);
        ij_cfg_double(c, p, "x_max", 0, -INFINITY, INFINITY, &ice->pack_x_max);
        ij_cfg_double(c, p, "gap", 0, 0.0, 100.0, &ice->pack_gap);
        ij_cfg_double(c, p, "margin", 0, 0.0, 100.0, &ice->pack_margin);
        static const char *const prepare[] = {"drift", "rest", "feed", NULL};
        ij_cfg_choice(c, p, "prepare", 0, prepare, &ice->pack_prepare);
        if (!c->failed && !isnan(ice->pack_x_max) && ice->pack_x_max <= ice->pack_x_min)
            ij_cfg_fail(c, p, "x_max", "x_max %g must exceed x_min %g", ice->pack_x_max,
                        ice->pack_x_min);
    }
    const ij_node *fd = ij_cfg_map(c, ice_node, "feed", 0);
    if (fd) {
        ij_cfg_double(c, fd, "rate", 1, 0.0, 1e4, &ice->feed_rate);
        ij_cfg_double(c, fd, "chainage", 0, -INFINITY, INFINITY, &ice->feed_chainage);
        ij_cfg_double(c, fd, "start", 0, 0.0, INFINITY, &ice->feed_start);
        ij_cfg_double(c, fd, "end", 0, 0.0, INFINITY, &ice->feed_end);
        ij_cfg_double(c, fd, "velocity", 0, -1.0, 100.0, &ice->feed_velocity);
        if (!c->failed && !(ice->feed_end > ice->feed_start))
            ij_cfg_fail(c, fd, "end", "%g s is not after feed.start %g s: nothing would be fed",
                        ice->feed_end, ice->feed_start);
        /* feed() places at most one floe per DEM step */
        if (!c->failed && ice->feed_rate > 1.0 / ice->dt)
            ij_cfg_fail(c, fd, "rate", "%g floes/s: the feed places at most one floe per DEM step, "
                        "1/ice.numerics.dt = %g floes/s", ice->feed_rate, 1.0 / ice->dt);
    }
    return c->failed ? -1 : 0;
}

static int parse_structure(ij_scene *s, const ij_node *st)
{
    ij_cfg *c = &s->cfg;
    ij_ice_scene *ice = &s->ice;
    const ij_node *piers = ij_cfg_seq(c, st, "piers", 0);
    const ij_node *row = ij_cfg_map(c, st, "pier_row", 0);
    if (c->failed) return -1;
    if (piers && row)
        return ij_cfg_fail(c, st, "pier_row", "give either 'piers' or 'pier_row', not both");
    if (piers) {
        ice->npiers = piers->n;
        ice->piers = calloc((size_t)(piers->n ? piers->n : 1), sizeof *ice->piers);
        for (int i = 0; i < piers->n; i++) {
            const ij_node *it = piers->items[i];
            if (it->kind != IJ_NODE_MAP)
                return ij_cfg_fail(c, it, NULL, "a pier is a map {chainage, y, diameter, height}");
            ij_pier *pp = &ice->piers[i];
            pp->y = 0.0;
            pp->height = 10.0;
            ij_cfg_double(c, it, "chainage", 1, -INFINITY, INFINITY, &pp->chainage);
            ij_cfg_double(c, it, "y", 0, -INFINITY, INFINITY, &pp->y);
            ij_cfg_double(c, it, "diameter", 1, 1e-3, 100.0, &pp->diameter);
            ij_cfg_double(c, it, "height", 0, 1e-3, 1000.0, &pp->height);
        }
    }
    if (row) {
        ice->pier_row = 1;
        int count = 0;
        double chainage = 0, spacing = 0, diameter = 0, height = 10.0, yc = 0.0;
        ij_cfg_int(c, row, "count", 1, 1, 10000, &count);
        ij_cfg_double(c, row, "chainage", 1, -INFINITY, INFINITY, &chainage);
        ij_cfg_double(c, row, "spacing", 1, 1e-3, 1e4, &spacing);
        ij_cfg_double(c, row, "diameter", 1, 1e-3, 100.0, &diameter);
        ij_cfg_double(c, row, "height", 0, 1e-3, 1000.0, &height);
        ij_cfg_double(c, row, "y_center", 0, -INFINITY, INFINITY, &yc);
        if (c->failed) return -1;
        if (diameter >= spacing)
            return ij_cfg_fail(c, row, "diameter", "pier diameter %g m must be below the spacing %g m",
                               diameter, spacing);
        ice->npiers = count;
        ice->piers = calloc((size_t)count, sizeof *ice->piers);
        for (int i = 0; i < count; i++) {
            ice->piers[i].chainage = chainage;
            ice->piers[i].y = yc + (i - 0.5 * (count - 1)) * spacing;
            ice->piers[i].diameter = diameter;
            ice->piers[i].height = height;
        }
    }
    const ij_node *b = ij_cfg_map(c, st, "barrier", 0);
    if (b) {
        ice->has_barrier = 1;
        ij_cfg_double(c, b, "chainage", 1, -INFINITY, INFINITY, &ice->barrier_chainage);
        ij_cfg_double(c, b, "remove_at", 0, -1.0, INFINITY, &ice->barrier_remove);
        static const char *const release[] = {"never", "clock", "equilibrium", NULL};
        int rel = ice->barrier_remove >= 0 ? IJ_RELEASE_CLOCK : IJ_RELEASE_NEVER;
        int has_rel = ij_cfg_has(b, "release");
        ij_cfg_choice(c, b, "release", 0, release, &rel);
        ij_cfg_double(c, b, "flow_tolerance", 0, 1e-6, 1.0, &ice->release_flow_tol);
        ij_cfg_double(c, b, "force_tolerance", 0, 1e-6, 10.0, &ice->release_force_tol);
        ij_cfg_double(c, b, "settle_time", 0, 0.0, 1e6, &ice->release_settle_time);
        ij_cfg_double(c, b, "max_wait", 0, 0.0, INFINITY, &ice->release_max_wait);
        static const char *const at_max[] = {"stop", "release", NULL};
        ij_cfg_choice(c, b, "at_max_wait", 0, at_max, &ice->release_at_max_wait);
        if (c->failed) return -1;
        ice->barrier_release = rel;
        if (has_rel && rel == IJ_RELEASE_CLOCK && ice->barrier_remove < 0)
            return ij_cfg_fail(c, b, "release", "'clock' needs remove_at (the removal time, s)");
        if (has_rel && rel != IJ_RELEASE_CLOCK && ice->barrier_remove >= 0)
            return ij_cfg_fail(c, b, "remove_at", "remove_at is the clock release; with release: "
                               "%s leave it out", release[rel]);
        static const char *const eq_keys[] = {"flow_tolerance", "force_tolerance", "settle_time",
                                              "max_wait", "at_max_wait", NULL};
        for (int k = 0; eq_keys[k] && rel != IJ_RELEASE_EQUILIBRIUM; k++)
            if (ij_cfg_has(b, eq_keys[k]))
                return ij_cfg_fail(c, b, eq_keys[k], "applies only with release: equilibrium");
    }
    return c->failed ? -1 : 0;
}

static int parse_prescribed(ij_scene *s, const ij_node *pf)
{
    ij_cfg *c = &s->cfg;
    ij_ice_scene *ice = &s->ice;
    int has_table = ij_cfg_has(pf, "table");
    int has_stage = ij_cfg_has(pf, "stage");
    if (has_table == has_stage)
        return ij_cfg_fail(c, pf, has_table ? "table" : "stage",
                           "give either 'stage' (uniform still or moving water) or 'table' "
                           "([[chainage, stage, velocity], ...])");
    /* Without porous_force the pore water moves with the water (v_p = the
     * velocity): a floe drifting with the current feels no seepage force,
     * one lagging behind it is pushed (ij_seepage.h). Given, it is the
     * force on ice at rest, c v_p |v_p|, everywhere. */
    double porous = 0.0;
    const int porous_given = ij_cfg_has(pf, "porous_force");
    ij_cfg_double(c, pf, "porous_force", 0, -1e6, 1e6, &porous);
    const double pc = ij_porous_coef(s->flow.rho_w, s->flow.k_p, s->flow.d_s);
    if (has_stage) {
        double H = 0, U = 0;
        ij_cfg_double(c, pf, "stage", 1, IJ_PF_STAGE_MIN, IJ_PF_STAGE_MAX, &H);
        ij_cfg_double(c, pf, "velocity", 0, -IJ_PF_VELOCITY_MAX, IJ_PF_VELOCITY_MAX, &U);
        ice->pf_n = 1;
        ice->pf_x = malloc(sizeof(double));
        ice->pf_stage = malloc(sizeof(double));
        ice->pf_velocity = malloc(sizeof(double));
        ice->pf_porous = malloc(sizeof(double));
        ice->pf_x[0] = 0.0;
        ice->pf_stage[0] = H;
        ice->pf_velocity[0] = U;
        ice->pf_porous[0] = porous_given ? porous : ij_porous_force(pc, U, 0);
        return c->failed ? -1 : 0;
    }
    double *t = NULL;
    int nr = 0;
    if (ij_cfg_table(c, pf, "table", 1, 3, &t, &nr) != 0) return -1;
    const ij_node *tn = ij_cfg_get(c, pf, "table");
    for (int i = 0; i < nr; i++) {
        const double x = t[3 * i], H = t[3 * i + 1], U = t[3 * i + 2];
        char what[96] = "";
        if (!(fabs(x) <= 1e7))
            snprintf(what, sizeof what, "chainage %g m is not in [-1e7, 1e7]", x);
        else if (!(H >= IJ_PF_STAGE_MIN && H <= IJ_PF_STAGE_MAX))
            snprintf(what, sizeof what, "stage %g m is not in [%g, %g]", H, IJ_PF_STAGE_MIN,
                     IJ_PF_STAGE_MAX);
        else if (!(fabs(U) <= IJ_PF_VELOCITY_MAX))
            snprintf(what, sizeof what, "velocity %g m/s is not in [%g, %g]", U,
                     -IJ_PF_VELOCITY_MAX, IJ_PF_VELOCITY_MAX);
        if (what[0]) {
            free(t);
            return ij_cfg_fail(c, tn->items[i], NULL, "row %d: %s", i + 1, what);
        }
        if (i > 0 && !(x > t[3 * (i - 1)])) {
            double b = t[3 * (i - 1)];
            free(t);
            return ij_cfg_fail(c, tn->items[i], NULL, "row %d: chainage must increase (%g after %g)",
                               i + 1, x, b);
        }
    }
    ice->pf_n = nr;
    ice->pf_x = malloc((size_t)nr * sizeof(double));
    ice->pf_stage = malloc((size_t)nr * sizeof(double));
    ice->pf_velocity = malloc((size_t)nr * sizeof(double));
    ice->pf_porous = malloc((size_t)nr * sizeof(double));
    for (int i = 0; i < nr; i++) {
        ice->pf_x[i] = t[3 * i];
        ice->pf_stage[i] = t[3 * i + 1];
        ice->pf_velocity[i] = t[3 * i + 2];
        ice->pf_porous[i] = porous_given ? porous : ij_porous_force(pc, t[3 * i + 2], 0);
    }
    free(t);
    return c->failed ? -1 : 0;
}

int ij_scene_ice_parse(ij_scene *s, const ij_node *root)
{
    ij_cfg *c = &s->cfg;
    ij_ice_scene *ice = &s->ice;
    memset(ice, 0, sizeof *ice);
    ice_defaults(ice, s);
    const ij_node *ice_node = ij_cfg_map(c, root, "ice", 0);
    const ij_node *st = ij_cfg_map(c, root, "structure", 0);
    const ij_node *pf = ij_cfg_map(c, root, "prescribed_flow", 0);
    if (c->failed) return -1;
    ice->present = ice_node != NULL;
    s->has_ice = ice->present;
    s->has_prescribed_flow = pf != NULL;
    if (ice_node && parse_ice(s, ice_node) != 0) return -1;
    if (st && parse_structure(s, st) != 0) return -1;
    if (pf && parse_prescribed(s, pf) != 0) return -1;
    if (pf && !ice_node)
        return ij_cfg_fail(c, pf, NULL, "prescribed_flow needs an 'ice' section (it drives the DEM alone)");
    if (pf && ice->barrier_release == IJ_RELEASE_EQUILIBRIUM)
        return ij_cfg_fail(c, ij_cfg_map(c, st, "barrier", 0), "release",
                           "'equilibrium' compares the flow through the toe with the inflow, "
                           "which a prescribed_flow does not give: run coupled to the flow, or "
                           "use remove_at");
    if (ice_node && ice->pack_prepare == IJ_PACK_FEED) {
        const ij_node *p = ij_cfg_map(c, ice_node, "pack", 0);
        if (!(ice->feed_rate > 0))
            return ij_cfg_fail(c, p, "prepare", "'feed' brings the pack's count floes in through "
                               "ice.feed: give ice.feed.rate");
        if (ij_cfg_has(p, "x_min") || ij_cfg_has(p, "x_max"))
            return ij_cfg_fail(c, p, ij_cfg_has(p, "x_min") ? "x_min" : "x_max",
                               "with prepare: feed the floes enter at ice.feed.chainage; "
                               "x_min/x_max place a pack and do not apply");
    }
    if (ice_node && s->flow.present) {
        /* One ice, one water: the two models must float the same floes. */
        const struct { const char *ice, *flow; double a, b; const char *unit; } same[] = {
            {"density", "ice_density", ice->density, s->flow.rho_i, "kg/m^3"},
            {"water_density", "water_density", ice->water_density, s->flow.rho_w, "kg/m^3"},
            {"gravity", "gravity", ice->gravity, s->flow.gravity, "m/s^2"},
        };
        const ij_node *fl = ij_cfg_map(c, root, "flow", 0);
        for (size_t k = 0; k < sizeof same / sizeof same[0]; k++) {
            if (same[k].a == same[k].b) continue;
            /* named where it was given (both defaults cannot differ) */
            const int at_ice = ij_cfg_has(ice_node, same[k].ice);
            return ij_cfg_fail(c, at_ice ? ice_node : fl, at_ice ? same[k].ice : same[k].flow,
                               "ice.%s is %g %s, flow.%s %g %s: the DEM and the flow model "
                               "would not describe the same ice; give both the same value",
                               same[k].ice, same[k].a, same[k].unit, same[k].flow, same[k].b,
                               same[k].unit);
        }
    }
    if (ice_node && !c->failed) {
        /* The overlap guard must be able to fire: a floe's overlap with
         * another floe is at most 2 R2 = h, with a pier of diameter D at most
         * R2 + D/2 (its core on the pier's axis); past that it shrinks again
         * as the floe crosses (dem.c step_reach_bound). */
        double bound = 1.0, dp = INFINITY;
        for (int k = 0; k < ice->npiers; k++) dp = fmin(dp, ice->piers[k].diameter);
        if (ice->npiers > 0) bound = fmin(bound, 0.5 + 0.5 * dp / ice->thickness);
        if (ice->max_overlap >= bound)
            return ij_cfg_fail(c, ij_cfg_map(c, ice_node, "numerics", 0), "max_overlap",
                               "%g x the thickness %g m is not below the deepest overlap a floe can "
                               "reach (%s %g m): the guard would never fire; give a value below %.4g",
                               ice->max_overlap, ice->thickness,
                               bound < 1.0 ? "R2 + pier radius =" : "against a floe, 2 R2 =",
                               bound * ice->thickness, bound);
    }
    if (ice_node) {
        /* The snapshot capacity (ids): given, or the pack and the floes the
         * feed brings over the run (counted in double: no overflow). */
        double cap = ice->max_floes;
        if (ice->max_floes <= 0) {
            double fe = fmin(ice->feed_end, s->duration) - ice->feed_start;
            double nfeed = ice->feed_rate > 0 && fe > 0 ? ceil(ice->feed_rate * fe) + 1 : 0;
            cap = ice->pack_prepare == IJ_PACK_FEED ? ice->pack_count : ice->pack_count + nfeed;
            if (cap > IJ_MAX_FLOES)
                return ij_cfg_fail(c, ij_cfg_map(c, ice_node, "feed", 0), "rate",
                                   "%g floes/s from %g s to %g s feed %.3g floes (at most %d "
                                   "with the pack): shorten the feed or give ice.max_floes",
                                   ice->feed_rate, ice->feed_start, fmin(ice->feed_end, s->duration),
                                   nfeed, IJ_MAX_FLOES);
        }
        ice->capacity = (int)cap;
    }
    return c->failed ? -1 : 0;
}

void ij_scene_ice_free(ij_ice_scene *ice)
{
    free(ice->piers);
    free(ice->pf_x);
    free(ice->pf_stage);
    free(ice->pf_velocity);
    free(ice->pf_porous);
    free(ice->pack_floes);
    free(ice->pack_lines);
    ice->pack_floes = NULL;
    ice->pack_lines = NULL;
    ice->piers = NULL;
    ice->pf_x = ice->pf_stage = ice->pf_velocity = ice->pf_porous = NULL;
    ice->npiers = ice->pf_n = 0;
}

/* The bank-top extent [y_right, y_left] of the channel at chainage x
 * (profile points run from the right bank top to the left one). */
static void bank_tops(const ij_channel *ch, double x, double *yr, double *yl)
{
    int i;
    double w;
    ij_channel_locate(ch, x, &i, &w);
    const double *a = ch->py + (size_t)i * ch->np, *b = ch->py + (size_t)(i + 1) * ch->np;
    *yr = (1 - w) * a[0] + w * b[0];
    *yl = (1 - w) * a[ch->np - 1] + w * b[ch->np - 1];
}

/* The largest feed rate the feed can deliver, floes/s (Inf when the speed of
 * the fed floes is not known before the run): one floe per DEM step, and no
 * more floes crossing the feed chainage than a hexagonal layer of the
 * smallest floes moving at speed v over the channel's width W can carry,
 * 2 W v / (sqrt(3) (d_min + gap)^2). */
static double feed_rate_max(const ij_scene *s, const ij_channel *ch, char *why, size_t whysize)
{
    const ij_ice_scene *ice = &s->ice;
    double v = ice->feed_velocity;
    if (v < 0 && s->has_prescribed_flow) {
        v = 0;
        for (int i = 0; i < ice->pf_n; i++) v = fmax(v, fabs(ice->pf_velocity[i]));
    }
    double yr, yl;
    bank_tops(ch, ice->feed_chainage, &yr, &yl);
    const double W = fmax(0.0, yl - yr - 2 * ice->pack_margin);
    double dmin = fmax(ice->diameter_min, ice->diameter - 3 * ice->diameter_sd);
    dmin = fmax(dmin, 1.2 * ice->thickness); /* dem_place.c draw_size_rng: d > 1.2 h */
    const double pitch = dmin + ice->pack_gap;
    const double by_step = 1.0 / ice->dt;
    const double by_room = v >= 0 ? 2 * W * v / (sqrt(3.0) * pitch * pitch) : INFINITY;
    if (by_room < by_step)
        snprintf(why, whysize, "floes of %g m or more (with the %g m gap) moving at %g m/s across "
                 "%g m of channel: 2 W v / (sqrt(3) (d + gap)^2) = %.3g floes/s", dmin,
                 ice->pack_gap, v, W, by_room);
    else
        snprintf(why, whysize, "one floe per DEM step: 1/ice.numerics.dt = %g floes/s", by_step);
    return fmin(by_room, by_step);
}

int ij_scene_ice_check_channel(const ij_scene *s, const ij_channel *ch)
{
    if (!s->has_ice) return 0;
    const ij_ice_scene *ice = &s->ice;
    const double L = ch->x[ch->n - 1];
    const int fed = ice->feed_rate > 0;
    const double outflow = isnan(ice->outflow_chainage) ? L - 1.0 : ice->outflow_chainage;
    if (!isnan(ice->outflow_chainage) && !(outflow > 0 && outflow <= L))
        return ij_scene_refuse(s, "ice.outflow_chainage", "%g m is outside the channel (0, %g] m",
                               outflow, L);
    if (ice->pack_count > 0 && ice->pack_prepare != IJ_PACK_FEED) {
        const double xmax = isnan(ice->pack_x_max) ? L : ice->pack_x_max;
        if (!(ice->pack_x_min >= 0 && ice->pack_x_min < L))
            return ij_scene_refuse(s, "ice.pack.x_min", "%g m is outside the channel [0, %g] m",
                                   ice->pack_x_min, L);
        if (!(xmax <= L))
            return ij_scene_refuse(s, "ice.pack.x_max", "%g m is beyond the channel end (%g m)",
                                   xmax, L);
        if (!(ice->pack_x_min < outflow))
            return ij_scene_refuse(s, "ice.pack.x_min", "the pack from %g m starts downstream of "
                                   "ice.outflow_chainage %g m: every floe would leave at once",
                                   ice->pack_x_min, outflow);
    }
    if (fed) {
        if (!(ice->feed_chainage >= 0 && ice->feed_chainage < outflow))
            return ij_scene_refuse(s, "ice.feed.chainage", "%g m is outside [0, %g) m, the "
                                   "channel upstream of ice.outflow_chainage", ice->feed_chainage,
                                   outflow);
        char why[256];
        const double rmax = feed_rate_max(s, ch, why, sizeof why);
        if (ice->feed_rate > rmax)
            return ij_scene_refuse(s, "ice.feed.rate", "%g floes/s cannot be delivered: the feed "
                                   "places at most %.3g floes/s (%s); lower the rate",
                                   ice->feed_rate, rmax, why);
    }
    for (int k = 0; k < ice->npiers; k++) {
        const ij_pier *p = &ice->piers[k];
        char key[80];
        if (!(p->chainage >= 0 && p->chainage <= L)) {
            if (ice->pier_row) snprintf(key, sizeof key, "structure.pier_row.chainage");
            else snprintf(key, sizeof key, "structure.piers[%d].chainage", k);
            return ij_scene_refuse(s, key, "%g m is outside the channel [0, %g] m", p->chainage, L);
        }
        double yr, yl;
        bank_tops(ch, p->chainage, &yr, &yl);
        if (!(p->y >= yr && p->y <= yl)) {
            if (ice->pier_row) snprintf(key, sizeof key, "structure.pier_row");
            else snprintf(key, sizeof key, "structure.piers[%d].y", k);
            return ij_scene_refuse(s, key, "pier %d at y = %g m is outside the channel, whose "
                                   "banks at chainage %g m are at y = %g and %g m", k + 1, p->y,
                                   p->chainage, yr, yl);
        }
    }
    if (ice->has_barrier && !(ice->barrier_chainage > 0 && ice->barrier_chainage <= L))
        return ij_scene_refuse(s, "structure.barrier.chainage", "%g m is outside the channel "
                               "(0, %g] m", ice->barrier_chainage, L);
    return 0;
}
