/* Scene loading: the top-level keys, time, coupling, channel and gauges.
 * The flow and ice sections are parsed by scene_flow.c and scene_ice.c. */
#include "ij_scene.h"

#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "ij_channel.h"
#include "ij_log.h"

uint64_t ij_fnv1a(uint64_t h, const void *data, size_t n)
{
    const unsigned char *p = data;
    for (size_t i = 0; i < n; i++) {
        h ^= p[i];
        h *= 1099511628211ULL;
    }
    return h;
}

void ij_scene_resolve(const ij_scene *s, const char *rel, char *out, size_t outsize)
{
    /* Built piecewise: too long a path is cut, and then fails to open. */
    size_t n = 0;
    const char *parts[3] = {rel[0] != '/' && s->dir[0] ? s->dir : "",
                            rel[0] != '/' && s->dir[0] ? "/" : "", rel};
    for (int k = 0; k < 3; k++) {
        size_t len = strlen(parts[k]);
        if (n + len >= outsize) len = outsize - 1 - n;
        memcpy(out + n, parts[k], len);
        n += len;
    }
    out[n] = 0;
}

char *ij_scene_read_file(const char *path, size_t *len)
{
    FILE *f = fopen(path, "rb");
    if (!f) return NULL;
    size_t cap = 4096, n = 0;
    char *buf = malloc(cap);
    size_t r;
    while (buf && (r = fread(buf + n, 1, cap - n - 1, f)) > 0) {
        n += r;
        if (cap - n < 2) {
            char *nb = realloc(buf, cap * 2);
            if (!nb) {
                free(buf);
                buf = NULL;
                break;
            }
            buf = nb;
            cap *= 2;
        }
    }
    fclose(f);
    if (buf) buf[n] = 0;
    if (len) *len = n;
    return buf;
}

static int is_multiple(double a, double b)
{
    double r = a / b;
    return fabs(r - nearbyint(r)) < 1e-9 * fmax(1.0, r);
}

static int parse_time(ij_scene *s, const ij_node *root)
{
    ij_cfg *c = &s->cfg;
    const ij_node *t = ij_cfg_map(c, root, "time", 1);
    ij_cfg_double(c, t, "duration", 1, 0.0, 1e9, &s->duration);
    ij_cfg_double(c, t, "dt_couple", 1, 1e-6, 3600.0, &s->dt_couple);
    s->output_interval = s->dt_couple;
    ij_cfg_double(c, t, "output_interval", 0, 1e-6, 1e9, &s->output_interval);
    s->snapshot_interval = 0.0;
    ij_cfg_double(c, t, "snapshot_interval", 0, 0.0, 1e9, &s->snapshot_interval);
    if (c->failed) return -1;
    if (s->duration <= 0.0) return ij_cfg_fail(c, t, "duration", "must be positive");
    if (s->duration / s->dt_couple > IJ_MAX_WINDOWS)
        return ij_cfg_fail(c, t, "dt_couple", "%g s windows over %g s make %.3g windows (at most "
                                              "%d): lengthen the window or shorten the run",
                           s->dt_couple, s->duration, s->duration / s->dt_couple,
                           IJ_MAX_WINDOWS);
    if (!is_multiple(s->duration, s->dt_couple))
        return ij_cfg_fail(c, t, "duration",
                           "%.9g s is not a whole number of coupling windows of %g s "
                           "(time.dt_couple; %.9g windows): make it %.9g s or %.9g s",
                           s->duration, s->dt_couple, s->duration / s->dt_couple,
                           floor(s->duration / s->dt_couple) * s->dt_couple,
                           ceil(s->duration / s->dt_couple) * s->dt_couple);
    if (!is_multiple(s->output_interval, s->dt_couple))
        return ij_cfg_fail(c, t, "output_interval", "%g s is not a whole multiple of dt_couple %g s",
                           s->output_interval, s->dt_couple);
    if (s->snapshot_interval > 0.0 && !is_multiple(s->snapshot_interval, s->dt_couple))
        return ij_cfg_fail(c, t, "snapshot_interval",
                           "%g s is not a whole multiple of dt_couple %g s",
                           s->snapshot_interval, s->dt_couple);
    return 0;
}

/* coupling.window (docs/scene.md; the controller: common/couple_window.c).
 * What needs the rest of the scene (both services, the barrier's release) is
 * checked by check_window once everything is read. */
static int parse_window(ij_scene *s, const ij_node *cp)
{
    ij_cfg *c = &s->cfg;
    s->window_adaptive = 0;
    s->window_tolerance = 0.0;
    s->window_min = s->dt_couple;
    s->window_max = s->dt_couple;
    s->window_safety = 0.9;
    s->window_shrink = 0.2;
    s->window_grow = 2.0;
    const ij_node *w = cp ? ij_cfg_map(c, cp, "window", 0) : NULL;
    if (!w) return c->failed ? -1 : 0;
    ij_cfg_bool(c, w, "adaptive", 1, &s->window_adaptive);
    ij_cfg_double(c, w, "tolerance", s->window_adaptive, 1e-9, 1.0, &s->window_tolerance);
    ij_cfg_double(c, w, "min", 0, 1e-6, 1e9, &s->window_min);
    ij_cfg_double(c, w, "max", s->window_adaptive, 1e-6, 1e9, &s->window_max);
    ij_cfg_double(c, w, "safety", 0, 0.1, 1.0, &s->window_safety);
    ij_cfg_double(c, w, "shrink", 0, 0.01, 1.0, &s->window_shrink);
    ij_cfg_double(c, w, "grow", 0, 1.0, 100.0, &s->window_grow);
    if (c->failed) return -1;
    if (!s->window_adaptive) {
        static const char *const keys[] = {"tolerance", "min", "max", "safety", "shrink", "grow",
                                           NULL};
        for (int k = 0; keys[k]; k++)
            if (ij_cfg_has(w, keys[k]))
                return ij_cfg_fail(c, w, keys[k], "is used only with adaptive: true (the "
                                   "windows are time.dt_couple = %g s)", s->dt_couple);
        return 0;
    }
    static const char *const lens[] = {"min", "max"};
    const double v[2] = {s->window_min, s->window_max};
    for (int k = 0; k < 2; k++)
        if (!is_multiple(v[k], s->dt_couple) || v[k] < s->dt_couple * (1 - 1e-9))
            return ij_cfg_fail(c, w, lens[k], "%g s is not a whole multiple of time.dt_couple "
                               "%g s (the adaptive windows are made of whole base windows)",
                               v[k], s->dt_couple);
    if (s->window_max < s->window_min * (1 - 1e-9))
        return ij_cfg_fail(c, w, "max", "%g s is shorter than min %g s", s->window_max,
                           s->window_min);
    if (s->scheme != IJ_SCHEME_GAUSS_SEIDEL)
        return ij_cfg_fail(c, w, "adaptive", "adaptive windows need coupling.scheme: "
                           "gauss-seidel (the flow decides each window before it advances it; "
                           "another scheme runs fixed windows of time.dt_couple)");
    return 0;
}

/* What adaptive windows need of the rest of the scene. */
static int check_window(ij_scene *s)
{
    ij_cfg *c = &s->cfg;
    if (!s->window_adaptive) return 0;
    const ij_node *cp = ij_cfg_map(c, c->root, "coupling", 0);
    const ij_node *w = cp ? ij_cfg_map(c, cp, "window", 0) : NULL;
    if (!s->has_ice || s->has_prescribed_flow)
        return ij_cfg_fail(c, w, "adaptive", "adaptive windows control the coupling of the "
                           "flow and the DEM: the scene needs an `ice` section and no "
                           "prescribed_flow");
    if (s->ice.has_barrier && s->ice.barrier_release == IJ_RELEASE_EQUILIBRIUM)
        return ij_cfg_fail(c, w, "adaptive", "the barrier's equilibrium release "
                           "(structure.barrier.release: equilibrium) judges a history of "
                           "equal windows: use fixed windows, or release: clock");
    return 0;
}

static int parse_coupling(ij_scene *s, const ij_node *root)
{
    ij_cfg *c = &s->cfg;
    static const char *const schemes[] = {"gauss-seidel", "jacobi", "implicit", NULL};
    s->scheme = IJ_SCHEME_GAUSS_SEIDEL;
    s->implicit = (ij_implicit){1e-3, 20, 0, 0.5};
    s->resend_timeout = 0.5;
    s->silent_limit = 20.0;
    const ij_node *cp = ij_cfg_map(c, root, "coupling", 0);
    if (!cp) return c->failed ? -1 : parse_window(s, NULL);
    ij_cfg_choice(c, cp, "scheme", 0, schemes, &s->scheme);
    ij_cfg_double(c, cp, "resend_timeout", 0, 0.001, 60.0, &s->resend_timeout);
    ij_cfg_double(c, cp, "silent_limit", 0, 0.01, 3600.0, &s->silent_limit);
    if (c->failed) return -1;
    const ij_node *im = ij_cfg_map(c, cp, "implicit", 0);
    if (im && s->scheme != IJ_SCHEME_IMPLICIT)
        return ij_cfg_fail(c, cp, "implicit",
                           "the iteration's settings need coupling.scheme: implicit (the scene "
                           "has %s): remove coupling.implicit or set the scheme",
                           schemes[s->scheme]);
    if (im) {
        ij_implicit *p = &s->implicit;
        ij_cfg_double(c, im, "tolerance", 0, 1e-12, 0.1, &p->tolerance);
        ij_cfg_int(c, im, "max_iterations", 0, 1, 1000, &p->max_iterations);
        ij_cfg_int(c, im, "reuse", 0, 0, 100, &p->reuse);
        ij_cfg_double(c, im, "relaxation", 0, 1e-3, 1.0, &p->relaxation);
        if (c->failed) return -1;
    }
    if (s->silent_limit <= s->resend_timeout)
        return ij_cfg_fail(c, cp, "silent_limit", "must exceed resend_timeout (%g s)",
                           s->resend_timeout);
    return parse_window(s, cp);
}

static int parse_channel(ij_scene *s, const ij_node *root)
{
    ij_cfg *c = &s->cfg;
    ij_channel_spec *ch = &s->channel;
    static const char *const shapes[] = {"rectangular", "trapezoidal", "survey", NULL};
    const ij_node *m = ij_cfg_map(c, root, "channel", 1);
    if (!m) return -1;
    ch->spacing = 3.0;
    ch->profile_points = 41;
    ch->subsections = 5;
    ch->z_downstream = 0.0;
    ij_cfg_choice(c, m, "shape", 1, shapes, &ch->shape);
    ij_cfg_double(c, m, "spacing", 0, 0.01, 1e4, &ch->spacing);
    ij_cfg_double(c, m, "manning_n", 1, 0.005, 0.3, &ch->manning_n);
    ij_cfg_int(c, m, "subsections", 0, 1, 200, &ch->subsections);
    static const char *const surfaces[] = {"envelope", "mean", NULL};
    ij_cfg_choice(c, m, "ice_surfaces", 0, surfaces, &ch->ice_surfaces);
    if (c->failed) return -1;
    if (ch->shape == IJ_SHAPE_SURVEY) {
        char rel[IJ_PATH_LEN];
        ij_cfg_string(c, m, "survey", 1, rel, sizeof rel);
        ij_cfg_int(c, m, "profile_points", 0, 3, 1000, &ch->profile_points);
        if (c->failed) return -1;
        ij_scene_resolve(s, rel, ch->survey_path, sizeof ch->survey_path);
        size_t len = 0;
        char *txt = ij_scene_read_file(ch->survey_path, &len);
        if (!txt)
            return ij_cfg_fail(c, m, "survey", "cannot read '%s': %s", ch->survey_path,
                               strerror(errno));
        s->hash = ij_fnv1a(s->hash, txt, len);
        s->files_hash = ij_fnv1a(s->files_hash, txt, len);
        free(txt);
        /* Keys of prismatic channels make no sense here: leave them unread,
         * so check_unused names them. */
        return 0;
    }
    ij_cfg_double(c, m, "length", 1, 0.0, 1e7, &ch->length);
    ij_cfg_double(c, m, "slope", 1, -0.1, 0.5, &ch->slope);
    ij_cfg_double(c, m, "z_downstream", 0, -1e4, 1e4, &ch->z_downstream);
    ij_cfg_double(c, m, "bottom_width", 1, 0.0, 1e5, &ch->bottom_width);
    ij_cfg_double(c, m, "bank_height", 1, 0.0, 1e4, &ch->bank_height);
    if (ch->shape == IJ_SHAPE_TRAPEZOIDAL)
        ij_cfg_double(c, m, "side_slope", 1, 0.0, 100.0, &ch->side_slope);
    if (c->failed) return -1;
    if (ch->bottom_width <= 0.0) return ij_cfg_fail(c, m, "bottom_width", "must be positive");
    if (ch->bank_height <= 0.0)
        return ij_cfg_fail(c, m, "bank_height", "must be positive (the bed is above the banks)");
    if (ch->length < ch->spacing)
        return ij_cfg_fail(c, m, "length",
                           "%g m gives fewer than two sections at spacing %g m", ch->length,
                           ch->spacing);
    if (ch->length / ch->spacing + 1 > IJ_MAX_SECTIONS)
        return ij_cfg_fail(c, m, "length", "%g m at spacing %g m makes %.3g sections (at most %d)",
                           ch->length, ch->spacing, ch->length / ch->spacing + 1,
                           IJ_MAX_SECTIONS);
    if (!is_multiple(ch->length, ch->spacing))
        return ij_cfg_fail(c, m, "length", "%g m is not a whole multiple of spacing %g m",
                           ch->length, ch->spacing);
    return 0;
}

static int parse_gauges(ij_scene *s, const ij_node *root)
{
    ij_cfg *c = &s->cfg;
    const ij_node *g = ij_cfg_seq(c, root, "gauges", 0);
    if (!g) return c->failed ? -1 : 0;
    s->gauges = calloc((size_t)(g->n ? g->n : 1), sizeof *s->gauges);
    if (!s->gauges) return ij_cfg_fail(c, g, NULL, "out of memory");
    s->ngauges = g->n;
    for (int i = 0; i < g->n; i++) {
        const ij_node *it = g->items[i];
        if (it->kind != IJ_NODE_MAP)
            return ij_cfg_fail(c, it, NULL, "each gauge is a map {name: ..., chainage: ...}");
        ij_cfg_string(c, it, "name", 1, s->gauges[i].name, sizeof s->gauges[i].name);
        ij_cfg_double(c, it, "chainage", 1, 0.0, 1e7, &s->gauges[i].chainage);
        if (c->failed) return -1;
        if (s->channel.shape != IJ_SHAPE_SURVEY && s->gauges[i].chainage > s->channel.length)
            return ij_cfg_fail(c, it, "chainage", "%g m is beyond the channel end (%g m)",
                               s->gauges[i].chainage, s->channel.length);
        for (const char *p = s->gauges[i].name; *p; p++)
            if (!((*p >= 'a' && *p <= 'z') || (*p >= 'A' && *p <= 'Z') || (*p >= '0' && *p <= '9') ||
                  *p == '_' || *p == '-' || *p == '+'))
                return ij_cfg_fail(c, it, "name",
                                   "'%s': use letters, digits, '_', '-' or '+' (it names an HDF5 group)",
                                   s->gauges[i].name);
        for (int j = 0; j < i; j++)
            if (strcmp(s->gauges[j].name, s->gauges[i].name) == 0)
                return ij_cfg_fail(c, it, "name", "gauge '%s' is given twice", s->gauges[i].name);
    }
    return 0;
}

static int parse_checkpoint(ij_scene *s, const ij_node *root)
{
    ij_cfg *c = &s->cfg;
    s->checkpoint_interval = 0.0;
    s->checkpoint_at_release = 0;
    s->restart_perturbation = 0.0;
    const ij_node *m = ij_cfg_map(c, root, "checkpoint", 0);
    if (!m) return c->failed ? -1 : 0;
    ij_cfg_double(c, m, "interval", 0, 0.0, 1e9, &s->checkpoint_interval);
    ij_cfg_bool(c, m, "at_release", 0, &s->checkpoint_at_release);
    ij_cfg_double(c, m, "restart_perturbation", 0, 0.0, 0.1, &s->restart_perturbation);
    if (c->failed) return -1;
    if (!ij_cfg_has(m, "interval") && !ij_cfg_has(m, "at_release") &&
        !ij_cfg_has(m, "restart_perturbation"))
        return ij_cfg_fail(c, m, NULL, "give checkpoint.interval (s) or checkpoint.at_release (true)");
    if (s->checkpoint_interval > 0.0 && !is_multiple(s->checkpoint_interval, s->dt_couple))
        return ij_cfg_fail(c, m, "interval", "%g s is not a whole multiple of time.dt_couple %g s",
                           s->checkpoint_interval, s->dt_couple);
    return 0;
}

/* The keys a restart may change (ij_scene_restart_hash): what the run is
 * called, how long it goes on, what it records, its random stream from the
 * checkpoint on, and what changes no bit of the computation (the thread
 * count: no sum depends on it; the coupling's wall-clock timeouts); and
 * whether floes may sleep (ice.numerics.sleep: the results stay within the
 * sleep tolerance of docs/scene-ice.md, and one prepared jam serves release
 * runs with and without it; the checkpoint carries the sleep state). */
static const char *const restart_keys[] = {"name", "seed", "time.duration", "time.output_interval",
                                           "time.snapshot_interval", "coupling.resend_timeout",
                                           "coupling.silent_limit", "ice.numerics.threads",
                                           "ice.numerics.sleep", "checkpoint", NULL};

const char *ij_scene_restart_keys(void)
{
    static char list[400];
    if (!list[0])
        for (int k = 0; restart_keys[k]; k++)
            snprintf(list + strlen(list), sizeof list - strlen(list), "%s%s%s", k ? ", " : "",
                     restart_keys[k], strcmp(restart_keys[k], "checkpoint") == 0 ? ".*" : "");
    return list;
}

static int restart_may_change(const char *path)
{
    for (int k = 0; restart_keys[k]; k++) {
        size_t n = strlen(restart_keys[k]);
        if (strncmp(path, restart_keys[k], n) == 0 && (path[n] == 0 || path[n] == '.')) return 1;
    }
    return 0;
}

/* keys whose value names a file: the restart hash takes the file's content
 * (files_hash), not the name, so a checkpoint restarts a scene that reaches
 * the same survey or pack by another path (an ensemble's members' absolute
 * paths, a moved run folder) */
static int names_a_file(const char *path)
{
    return strcmp(path, "channel.survey") == 0 || strcmp(path, "ice.pack.file") == 0;
}

static uint64_t hash_node(uint64_t h, const ij_node *nd)
{
    if (restart_may_change(nd->path)) return h;
    if (nd->kind == IJ_NODE_SCALAR) {
        h = ij_fnv1a(h, nd->path, strlen(nd->path));
        h = ij_fnv1a(h, "=", 1);
        if (nd->value && !names_a_file(nd->path)) h = ij_fnv1a(h, nd->value, strlen(nd->value));
        return ij_fnv1a(h, "\n", 1);
    }
    for (int i = 0; i < nd->n; i++) h = hash_node(h, nd->items[i]);
    return h;
}

uint64_t ij_scene_restart_hash(const ij_scene *s)
{
    uint64_t h = s->cfg.root ? hash_node(IJ_FNV_OFFSET, s->cfg.root) : IJ_FNV_OFFSET;
    return ij_fnv1a(h, &s->files_hash, sizeof s->files_hash);
}

static int load_common(ij_scene *s)
{
    ij_cfg *c = &s->cfg;
    const ij_node *root = c->root;
    s->hash = ij_fnv1a(IJ_FNV_OFFSET, s->text, strlen(s->text));
    s->files_hash = IJ_FNV_OFFSET;
    snprintf(s->name, sizeof s->name, "scene");
    ij_cfg_string(c, root, "name", 0, s->name, sizeof s->name);
    s->seed = 1;
    ij_cfg_u64(c, root, "seed", 0, &s->seed);
    if (c->failed) return -1;
    if (parse_time(s, root) || parse_checkpoint(s, root) || parse_coupling(s, root) ||
        parse_channel(s, root) || parse_gauges(s, root))
        return -1;
    if (ij_scene_flow_parse(s, root) != 0 || c->failed) return -1;
    if (ij_scene_ice_parse(s, root) != 0 || c->failed) return -1;
    if (ij_cfg_check_unused(c, root) != 0) return -1;
    if (check_window(s) != 0) return -1;
    if (s->checkpoint_at_release && !s->ice.has_barrier)
        return ij_cfg_fail(c, ij_cfg_map(c, root, "checkpoint", 0), "at_release",
                           "the scene has no structure.barrier to release");
    s->restart_hash = ij_scene_restart_hash(s);
    return 0;
}

static int finish(ij_scene *s, int rc)
{
    if (rc != 0) {
        ij_error("%s", s->cfg.msg[0] ? s->cfg.msg : "invalid scene");
        return -1;
    }
    /* Geometry that cannot work (survey files) is reported by
     * ij_channel_build, which the services call next. */
    return 0;
}

int ij_scene_load_string(ij_scene *s, const char *name, const char *text, const char *dir)
{
    memset(s, 0, sizeof *s);
    snprintf(s->path, sizeof s->path, "%s", name);
    snprintf(s->dir, sizeof s->dir, "%s", dir ? dir : "");
    s->text = strdup(text);
    if (!s->text) return -1;
    if (ij_cfg_load_string(&s->cfg, name, text) != 0) return finish(s, -1);
    return finish(s, load_common(s));
}

int ij_scene_load(ij_scene *s, const char *path)
{
    memset(s, 0, sizeof *s);
    snprintf(s->path, sizeof s->path, "%s", path);
    const char *slash = strrchr(path, '/');
    if (slash)
        snprintf(s->dir, sizeof s->dir, "%.*s", (int)(slash - path), path);
    else
        snprintf(s->dir, sizeof s->dir, ".");
    struct stat st;
    if (stat(path, &st) == 0 && !S_ISREG(st.st_mode)) {
        ij_error("%s: not a scene file (%s)", path,
                 S_ISDIR(st.st_mode) ? "a directory" : "not a regular file");
        return -1;
    }
    s->text = ij_scene_read_file(path, NULL);
    if (!s->text) {
        ij_error("%s: cannot read the scene file: %s", path, strerror(errno));
        return -1;
    }
    if (ij_cfg_load(&s->cfg, path) != 0) return finish(s, -1);
    return finish(s, load_common(s));
}

void ij_scene_free(ij_scene *s)
{
    ij_scene_flow_free(&s->flow);
    ij_scene_ice_free(&s->ice);
    free(s->gauges);
    free(s->text);
    ij_cfg_free(&s->cfg);
    memset(s, 0, sizeof *s);
}

int ij_scene_refuse(const ij_scene *s, const char *path, const char *fmt, ...)
{
    char what[1024];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(what, sizeof what, fmt, ap);
    va_end(ap);
    int line = ij_cfg_key_line(&s->cfg, path, NULL, 0);
    ij_error("%s:%d: key '%s': %s", s->path, line, path, what);
    return -1;
}

void ij_scene_output_bytes(const ij_scene *s, int nsections, double *results, double *log,
                           char *detail, size_t detailsize)
{
    /* per section and row, 8 bytes each: the flow's state (the group flow: at most
     * eight, stage, discharge, velocity, porous and shear force, slope, wet
     * area, seepage discharge), the ice group's (IJ_ICE_NFIELDS = 7), and one
     * for the rows' scalars and HDF5's chunks; per floe and snapshot:
     * position (3) and orientation (4) */
    const double row = 8.0 * 16 * nsections;
    const double floe = 8.0 * 7;
    const double rows = floor(s->duration / s->output_interval + 1e-9) + 1;
    const double windows = ceil(s->duration / s->dt_couple - 1e-9) + 1;
    const double snaps = s->has_ice && s->snapshot_interval > 0
                             ? floor(s->duration / s->snapshot_interval + 1e-9) + 1
                             : 0;
    const double cap = s->has_ice ? s->ice.capacity : 0;
    const int coupled = s->has_ice && !s->has_prescribed_flow;
    *results = rows * row + snaps * cap * floe;
    *log = coupled ? windows * row + snaps * cap * floe : 0;
    /* implicit windows: every iteration's two iterates (7 + 6 fields per
     * section), at most max_iterations a window */
    const int implicit = coupled && s->scheme == IJ_SCHEME_IMPLICIT;
    if (implicit)
        *log += windows * s->implicit.max_iterations * row;
    if (detail && detailsize)
        snprintf(detail, detailsize,
                 "%.3g state rows x %d sections x %.0f bytes + %.3g snapshots x %.0f floes x "
                 "%.0f bytes%s", rows, nsections, row / nsections, snaps, cap, floe,
                 implicit ? "; the log: every window's states, at most max_iterations "
                            "iterates per window and the snapshots"
                 : coupled ? "; the log: every window's states and the snapshots" : "");
}

/* `path` is a key of the file (not left at its default). */
static int given(const ij_scene *s, const char *path)
{
    char found[256];
    ij_cfg_key_line(&s->cfg, path, found, sizeof found);
    return strcmp(found, path) == 0;
}

int ij_scene_check_channel(const ij_scene *s, const ij_channel *ch)
{
    const double L = ch->x[ch->n - 1];
    for (int i = 0; i < s->ngauges; i++)
        if (!(s->gauges[i].chainage <= L + 1e-9)) {
            char key[64];
            snprintf(key, sizeof key, "gauges[%d].chainage", i);
            return ij_scene_refuse(s, key, "%g m is beyond the channel end (%g m)",
                                   s->gauges[i].chainage, L);
        }
    if (ij_scene_ice_check_channel(s, ch) != 0) return -1;
    double res, log;
    char detail[256];
    ij_scene_output_bytes(s, ch->n, &res, &log, detail, sizeof detail);
    if (res > IJ_MAX_OUTPUT_BYTES || log > IJ_MAX_OUTPUT_BYTES) {
        const double snap_bytes = res - (floor(s->duration / s->output_interval + 1e-9) + 1) *
                                            8.0 * 16 * ch->n;
        const char *key = res < log              ? "time.dt_couple"
                          : snap_bytes < 0.5 * res ? "time.output_interval"
                          : given(s, "ice.max_floes") ? "ice.max_floes"
                                                      : "time.snapshot_interval";
        return ij_scene_refuse(s, key, "the run would write %.3g GB of %s (%s): at most %.0f GB; "
                                       "write less often, or fewer floes or sections",
                               fmax(res, log) / 1e9, res >= log ? "results" : "message log",
                               detail, IJ_MAX_OUTPUT_BYTES / 1e9);
    }
    return 0;
}

void ij_scene_output_note(const ij_scene *s, const ij_channel *ch)
{
    double res, log;
    char detail[256];
    ij_scene_output_bytes(s, ch->n, &res, &log, detail, sizeof detail);
    if (log > 0)
        ij_info("%s: the run writes about %.3g MB of results and %.3g MB of message log (%s)",
                s->path, res / 1e6, log / 1e6, detail);
    else
        ij_info("%s: the run writes about %.3g MB of results (%s)", s->path, res / 1e6, detail);
}
