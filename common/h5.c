/* HDF5 results writer (see ij_h5.h). */
#include "ij_h5.h"

#include <hdf5.h>
#include <fnmatch.h>
#include <hdf5_hl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/statvfs.h>

#include "ij_channel.h"
#include "ij_couple.h"
#include "ij_log.h"
#include "ij_scene.h"

struct ij_h5 {
    hid_t file;
    char path[4096];
    int failed; /* a flush failed: later flushes fail at once (one message) */
};

/* The unit of every dataset a results file may hold (UDUNITS-2 spelling,
 * "1" a pure number), and for the time datasets what their rows are. The
 * table is the one place a name gets its unit: ij_h5_write and ij_h5_append
 * refuse a name it lacks. docs/outputs.md lists the same names and units
 * (tests/coupling/check_names.py compares the two). */
static const struct {
    const char *pat, *unit, *rows;
} units[] = {
    {"/sections/chainage", "m", NULL},
    {"/sections/z_bed", "m", NULL},
    {"/sections/z_bank", "m", NULL},
    {"/sections/width", "m", NULL},
    {"/sections/y_left", "m", NULL},
    {"/sections/y_right", "m", NULL},
    {"/sections/profile_y", "m", NULL},
    {"/sections/profile_z", "m", NULL},
    {"/flow/time", "s", "t_k, the flow state at the start of window k: the first row is the "
                        "initial state at t = 0"},
    {"/flow/stage", "m", NULL},
    {"/flow/discharge", "m3/s", NULL},
    {"/flow/velocity", "m/s", NULL},
    {"/flow/shear_force", "N/m3", NULL},
    {"/flow/porous_force", "N/m3", NULL},
    {"/flow/slope", "m/m", NULL},
    {"/flow/water_volume", "m3", NULL},
    {"/flow/inflow_volume", "m3", NULL},
    {"/flow/outflow_volume", "m3", NULL},
    {"/flow/momentum", "kg m/s", NULL},
    {"/flow/ice_impulse", "N s", NULL},
    {"/flow/water_area", "m2", NULL},
    {"/flow/seepage_discharge", "m3/s", NULL},
    {"/gauges/*/stage", "m", NULL},
    {"/gauges/*/discharge", "m3/s", NULL},
    {"/ice/time", "s", "end of the window the ice state averages: the first row is the "
                       "initial ice state at t = 0"},
    {"/ice/bottom", "m", NULL},
    {"/ice/top", "m", NULL},
    {"/ice/porosity", "1", NULL},
    {"/ice/volume", "m3", NULL},
    {"/ice/velocity", "m/s", NULL},
    {"/ice/drag", "N", NULL},
    {"/ice/coverage", "1", NULL},
    {"/forces/time", "s", "end of the window the diagnostics average: no window ends at t = 0, "
                          "so the first row is at the first output time after it"},
    {"/forces/piers", "N", NULL},
    {"/forces/pier_moment", "N m", NULL},
    {"/forces/ice/*", "N", NULL},
    {"/forces/momentum", "N s", NULL},
    {"/energy/time", "s", "end of the window, as /forces/time"},
    {"/energy/error", "1", NULL},
    {"/energy/*", "J", NULL},
    {"/dem/max_overlap", "m", NULL},
    {"/dem/*", "1", NULL},
    {"/floes/time", "s", "the snapshot times"},
    {"/floes/position", "m", NULL},
    {"/floes/orientation", "1", NULL},
    {"/floes/radii", "m", NULL},
    {"/floes/velocity", "m/s", NULL},
    {"/floes/angular_velocity", "rad/s", NULL},
    {"/floes/contact_force", "N", NULL},
    {"/floes/contacts", "1", NULL},
    {"/coupling/time", "s", "end of each coupling window: no window ends at t = 0, so the "
                            "first row is the end of the first window"},
    {"/coupling/window", "s", NULL},
    {"/coupling/error", "1", NULL},
    {"/coupling/iterations", "1", NULL},
    {"/coupling/residual", "1", NULL},
    {"/structure/pier_position", "m", NULL},
    {"/structure/pier_radius", "m", NULL},
    {"/structure/pier_height", "m", NULL},
};

static int unit_index(const char *name)
{
    for (size_t k = 0; k < sizeof units / sizeof units[0]; k++)
        if (fnmatch(units[k].pat, name, FNM_PATHNAME) == 0) return (int)k;
    return -1;
}

const char *ij_h5_unit_of(const char *name)
{
    int k = unit_index(name);
    return k < 0 ? NULL : units[k].unit;
}

static int set_string_attr(hid_t o, const char *attr, const char *v);
static int attach_scales(ij_h5 *h);

/* The units (and rows) attributes of a dataset just created. */
static int label(ij_h5 *h, hid_t ds, const char *name)
{
    int k = unit_index(name);
    if (k < 0) {
        ij_error("%s: dataset %s has no unit in the table of common/h5.c: not written", h->path,
                 name);
        return -1;
    }
    if (set_string_attr(ds, "units", units[k].unit) != 0) return -1;
    if (units[k].rows && set_string_attr(ds, "rows", units[k].rows) != 0) return -1;
    return 0;
}

/* Create every missing group on the way to `name` ("/a/b/c" -> /a, /a/b). */
static int make_parents(hid_t file, const char *name)
{
    char buf[1024];
    snprintf(buf, sizeof buf, "%s", name);
    for (char *p = buf + 1; *p; p++) {
        if (*p != '/') continue;
        *p = 0;
        htri_t ex = H5Lexists(file, buf, H5P_DEFAULT);
        if (ex < 0) return -1;
        if (!ex) {
            hid_t g = H5Gcreate2(file, buf, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
            if (g < 0) return -1;
            H5Gclose(g);
        }
        *p = '/';
    }
    return 0;
}

ij_h5 *ij_h5_create(const char *path, const char *scene_text)
{
    /* No HDF5 clean-up at exit: after a failed close (a full disk) HDF5
     * 1.10's atexit handler closes the half-closed file again and crashes;
     * every file is closed by ij_h5_close, which reports the failure. Must
     * come before any other HDF5 call (no-op afterwards). */
    H5dont_atexit();
    H5Eset_auto2(H5E_DEFAULT, NULL, NULL); /* our messages, not HDF5's stack dumps */
    ij_h5 *h = calloc(1, sizeof *h);
    if (!h) return NULL;
    snprintf(h->path, sizeof h->path, "%s", path);
    h->file = H5Fcreate(path, H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
    if (h->file < 0) {
        ij_error("%s: cannot create the HDF5 results file", path);
        free(h);
        return NULL;
    }
    if (scene_text && ij_h5_attr_string(h, "/", "scene", scene_text) != 0) {
        ij_h5_close(h);
        return NULL;
    }
    return h;
}

/* Why a write may have failed: the free space of the file's disk. */
static void disk_note(const char *path, char *out, size_t n)
{
    char dir[4096];
    snprintf(dir, sizeof dir, "%s", path);
    char *slash = strrchr(dir, '/');
    if (slash) *slash = 0;
    else snprintf(dir, sizeof dir, ".");
    struct statvfs v;
    if (statvfs(dir[0] ? dir : "/", &v) != 0) {
        snprintf(out, n, "%s", "");
        return;
    }
    double free_b = (double)v.f_bavail * (double)v.f_frsize;
    snprintf(out, n, " (%.0f bytes free on its disk%s)", free_b,
             free_b < 1048576 ? ": the disk is full" : "");
}

int ij_h5_flush(ij_h5 *h)
{
    if (h->failed) return -1;
    if (H5Fflush(h->file, H5F_SCOPE_GLOBAL) < 0) {
        char note[128];
        disk_note(h->path, note, sizeof note);
        ij_error("%s: flush failed%s", h->path, note);
        h->failed = 1;
        return -1;
    }
    return 0;
}

int ij_h5_close(ij_h5 *h)
{
    if (!h) return 0;
    int rc = !h->failed && attach_scales(h) != 0 ? -1 : 0;
    if (H5Fclose(h->file) < 0) rc = -1;
    if (rc) {
        char note[128];
        disk_note(h->path, note, sizeof note);
        ij_error("%s: close failed%s", h->path, note);
    }
    free(h);
    return rc;
}

static int write_typed(ij_h5 *h, const char *name, hid_t type, const void *data, int rank,
                       const size_t *dims)
{
    hsize_t d[8];
    for (int i = 0; i < rank; i++) d[i] = dims[i];
    if (unit_index(name) < 0) return label(h, -1, name);
    if (make_parents(h->file, name) != 0) goto fail;
    hid_t sp = H5Screate_simple(rank, d, NULL);
    hid_t ds = H5Dcreate2(h->file, name, type, sp, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    herr_t st = ds >= 0 ? H5Dwrite(ds, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) : -1;
    if (st >= 0 && label(h, ds, name) != 0) st = -1;
    if (ds >= 0) H5Dclose(ds);
    H5Sclose(sp);
    if (st < 0) goto fail;
    return 0;
fail:
    ij_error("%s: cannot write dataset %s", h->path, name);
    return -1;
}

int ij_h5_write(ij_h5 *h, const char *name, const double *data, int rank, const size_t *dims)
{
    return write_typed(h, name, H5T_NATIVE_DOUBLE, data, rank, dims);
}

int ij_h5_write_int(ij_h5 *h, const char *name, const int *data, int rank, const size_t *dims)
{
    return write_typed(h, name, H5T_NATIVE_INT, data, rank, dims);
}

static int append_typed(ij_h5 *h, const char *name, hid_t type, size_t esize, const void *row,
                        int rowrank, const size_t *rowdims)
{
    int rank = rowrank + 1;
    hsize_t dims[8], maxd[8], chunk[8], start[8], count[8];
    size_t rowlen = 1;
    for (int i = 0; i < rowrank; i++) rowlen *= rowdims[i];
    hid_t ds;
    htri_t ex = H5Lexists(h->file, name, H5P_DEFAULT);
    if (ex > 0) {
        ds = H5Dopen2(h->file, name, H5P_DEFAULT);
        if (ds < 0) goto fail;
        hid_t sp = H5Dget_space(ds);
        int r = H5Sget_simple_extent_ndims(sp);
        H5Sget_simple_extent_dims(sp, dims, NULL);
        H5Sclose(sp);
        if (r != rank) {
            H5Dclose(ds);
            ij_error("%s: %s: row rank %d does not match the dataset", h->path, name, rowrank);
            return -1;
        }
        for (int i = 0; i < rowrank; i++)
            if (dims[i + 1] != rowdims[i]) {
                H5Dclose(ds);
                ij_error("%s: %s: row shape changed", h->path, name);
                return -1;
            }
    } else {
        if (unit_index(name) < 0) return label(h, -1, name);
        if (make_parents(h->file, name) != 0) goto fail;
        dims[0] = 0;
        maxd[0] = H5S_UNLIMITED;
        /* Chunks of ~64 KiB along time, whole rows. */
        size_t rows = 65536 / ((rowlen ? rowlen : 1) * esize);
        chunk[0] = rows < 1 ? 1 : rows > 1024 ? 1024 : rows;
        for (int i = 0; i < rowrank; i++) {
            dims[i + 1] = maxd[i + 1] = chunk[i + 1] = rowdims[i];
            if (chunk[i + 1] == 0) chunk[i + 1] = 1;
        }
        hid_t sp = H5Screate_simple(rank, dims, maxd);
        hid_t pl = H5Pcreate(H5P_DATASET_CREATE);
        H5Pset_chunk(pl, rank, chunk);
        ds = H5Dcreate2(h->file, name, type, sp, H5P_DEFAULT, pl, H5P_DEFAULT);
        H5Pclose(pl);
        H5Sclose(sp);
        if (ds < 0) goto fail;
        if (label(h, ds, name) != 0) {
            H5Dclose(ds);
            goto fail;
        }
    }
    hsize_t t = dims[0];
    dims[0] = t + 1;
    if (H5Dset_extent(ds, dims) < 0) {
        H5Dclose(ds);
        goto fail;
    }
    hid_t fs = H5Dget_space(ds);
    start[0] = t;
    count[0] = 1;
    for (int i = 0; i < rowrank; i++) {
        start[i + 1] = 0;
        count[i + 1] = rowdims[i];
    }
    H5Sselect_hyperslab(fs, H5S_SELECT_SET, start, NULL, count, NULL);
    hid_t ms = H5Screate_simple(rank, count, NULL);
    herr_t st = H5Dwrite(ds, type, ms, fs, H5P_DEFAULT, row);
    H5Sclose(ms);
    H5Sclose(fs);
    H5Dclose(ds);
    if (st < 0) goto fail;
    return 0;
fail:
    ij_error("%s: cannot append to %s", h->path, name);
    return -1;
}

int ij_h5_append(ij_h5 *h, const char *name, const double *row, int rowrank, const size_t *rowdims)
{
    return append_typed(h, name, H5T_NATIVE_DOUBLE, sizeof(double), row, rowrank, rowdims);
}

int ij_h5_append_int(ij_h5 *h, const char *name, const int64_t *row, int rowrank,
                     const size_t *rowdims)
{
    return append_typed(h, name, H5T_NATIVE_INT64, sizeof(int64_t), row, rowrank, rowdims);
}

static hid_t open_obj(ij_h5 *h, const char *obj)
{
    if (strcmp(obj, "/") != 0) {
        htri_t ex = H5Lexists(h->file, obj, H5P_DEFAULT);
        if (ex <= 0) {
            char probe[1024];
            snprintf(probe, sizeof probe, "%s/x", obj);
            if (make_parents(h->file, probe) != 0) return -1;
        }
    }
    return H5Oopen(h->file, obj, H5P_DEFAULT);
}

static int attr_scalar(ij_h5 *h, const char *obj, const char *attr, hid_t type, const void *v)
{
    hid_t o = open_obj(h, obj);
    if (o < 0) goto fail;
    if (H5Aexists(o, attr) > 0) H5Adelete(o, attr);
    hid_t sp = H5Screate(H5S_SCALAR);
    hid_t a = H5Acreate2(o, attr, type, sp, H5P_DEFAULT, H5P_DEFAULT);
    herr_t st = a >= 0 ? H5Awrite(a, type, v) : -1;
    if (a >= 0) H5Aclose(a);
    H5Sclose(sp);
    H5Oclose(o);
    if (st < 0) goto fail;
    return 0;
fail:
    ij_error("%s: cannot write attribute %s of %s", h->path, attr, obj);
    return -1;
}

int ij_h5_attr_double(ij_h5 *h, const char *obj, const char *attr, double v)
{
    return attr_scalar(h, obj, attr, H5T_NATIVE_DOUBLE, &v);
}

int ij_h5_attr_int(ij_h5 *h, const char *obj, const char *attr, int64_t v)
{
    return attr_scalar(h, obj, attr, H5T_NATIVE_INT64, &v);
}

static int set_string_attr(hid_t o, const char *attr, const char *v)
{
    if (H5Aexists(o, attr) > 0) H5Adelete(o, attr);
    hid_t ty = H5Tcopy(H5T_C_S1);
    H5Tset_size(ty, strlen(v) + 1);
    H5Tset_strpad(ty, H5T_STR_NULLTERM);
    hid_t sp = H5Screate(H5S_SCALAR);
    hid_t a = H5Acreate2(o, attr, ty, sp, H5P_DEFAULT, H5P_DEFAULT);
    herr_t st = a >= 0 ? H5Awrite(a, ty, v) : -1;
    if (a >= 0) H5Aclose(a);
    H5Sclose(sp);
    H5Tclose(ty);
    return st < 0 ? -1 : 0;
}

int ij_h5_attr_string(ij_h5 *h, const char *obj, const char *attr, const char *v)
{
    hid_t o = open_obj(h, obj);
    if (o < 0) goto fail;
    int st = set_string_attr(o, attr, v);
    H5Oclose(o);
    if (st < 0) goto fail;
    return 0;
fail:
    ij_error("%s: cannot write attribute %s of %s", h->path, attr, obj);
    return -1;
}

/* ---- time as dimension scales ---- */

/* Which time dataset times the datasets of which group ("*": every subgroup). */
static const struct {
    const char *group, *time;
} scale_of[] = {
    {"/flow", "/flow/time"},     {"/gauges/*", "/flow/time"},     {"/ice", "/ice/time"},
    {"/forces", "/forces/time"}, {"/forces/ice", "/forces/time"}, {"/energy", "/energy/time"},
    {"/dem", "/forces/time"},    {"/floes", "/floes/time"},       {"/coupling", "/coupling/time"},
};

typedef struct {
    ij_h5 *h;
    const char *group;
    hid_t scale;
    hsize_t nt;
    int rc;
} attach_ctx;

/* Attach the scale to dimension 0 of a dataset of the group with as many rows. */
static herr_t attach_one(hid_t g, const char *name, const H5L_info_t *info, void *data)
{
    attach_ctx *c = data;
    (void)info;
    H5O_info_t oi;
    if (H5Oget_info_by_name2(g, name, &oi, H5O_INFO_BASIC, H5P_DEFAULT) < 0) return 0;
    if (oi.type != H5O_TYPE_DATASET || strcmp(name, "time") == 0) return 0;
    hid_t ds = H5Dopen2(g, name, H5P_DEFAULT);
    if (ds < 0) return 0;
    hid_t sp = H5Dget_space(ds);
    hsize_t d[8] = {0};
    int r = H5Sget_simple_extent_ndims(sp);
    if (r >= 1 && r <= 8) H5Sget_simple_extent_dims(sp, d, NULL);
    H5Sclose(sp);
    if (r >= 1 && r <= 8 && d[0] == c->nt && H5DSis_attached(ds, c->scale, 0) == 0 &&
        H5DSattach_scale(ds, c->scale, 0) < 0) {
        ij_error("%s: cannot attach the time scale to %s/%s", c->h->path, c->group, name);
        c->rc = -1;
    }
    H5Dclose(ds);
    return 0;
}

static int attach_group(attach_ctx *c, const char *group)
{
    hid_t g = H5Gopen2(c->h->file, group, H5P_DEFAULT);
    if (g < 0) return 0;
    c->group = group;
    H5Literate(g, H5_INDEX_NAME, H5_ITER_NATIVE, NULL, attach_one, c);
    H5Gclose(g);
    return c->rc;
}

static herr_t attach_sub(hid_t g, const char *name, const H5L_info_t *info, void *data)
{
    attach_ctx *c = data;
    (void)info;
    H5O_info_t oi;
    if (H5Oget_info_by_name2(g, name, &oi, H5O_INFO_BASIC, H5P_DEFAULT) < 0 ||
        oi.type != H5O_TYPE_GROUP)
        return 0;
    char sub[512];
    snprintf(sub, sizeof sub, "%s/%s", c->group, name);
    attach_ctx cc = *c;
    attach_group(&cc, sub);
    c->rc |= cc.rc;
    return 0;
}

static int attach_scales(ij_h5 *h)
{
    int rc = 0;
    for (size_t k = 0; k < sizeof scale_of / sizeof scale_of[0]; k++) {
        char gname[64];
        snprintf(gname, sizeof gname, "%s", scale_of[k].group);
        char *star = strstr(gname, "/*");
        if (star) *star = 0;
        if (H5Lexists(h->file, scale_of[k].time, H5P_DEFAULT) <= 0 ||
            H5Lexists(h->file, gname, H5P_DEFAULT) <= 0)
            continue;
        hid_t ts = H5Dopen2(h->file, scale_of[k].time, H5P_DEFAULT);
        if (ts < 0) continue;
        if (H5DSis_scale(ts) <= 0 && H5DSset_scale(ts, "time") < 0) rc = -1;
        hid_t sp = H5Dget_space(ts);
        hsize_t nt = 0;
        if (H5Sget_simple_extent_ndims(sp) == 1) H5Sget_simple_extent_dims(sp, &nt, NULL);
        H5Sclose(sp);
        attach_ctx c = {h, gname, ts, nt, 0};
        if (star) {
            hid_t g = H5Gopen2(h->file, gname, H5P_DEFAULT);
            if (g >= 0) {
                H5Literate(g, H5_INDEX_NAME, H5_ITER_NATIVE, NULL, attach_sub, &c);
                H5Gclose(g);
            }
        } else {
            attach_group(&c, gname);
        }
        rc |= c.rc;
        H5Dclose(ts);
    }
    return rc;
}

int ij_h5_append_ice(ij_h5 *h, double t, const ij_ice_sections *ice)
{
    size_t n = (size_t)ice->n;
    double *f[IJ_ICE_NFIELDS];
    ij_ice_sections_fields(ice, f);
    int rc = ij_h5_append(h, "/ice/time", &t, 0, NULL);
    char name[64];
    for (int k = 0; k < IJ_ICE_NFIELDS && rc == 0; k++) {
        snprintf(name, sizeof name, "/ice/%s", ij_ice_field_names[k]);
        rc = ij_h5_append(h, name, f[k], 1, &n);
    }
    return rc;
}

int ij_h5_append_flow(ij_h5 *h, double t, const ij_flow_sections *fl, const ij_flow_book *b)
{
    size_t n = (size_t)fl->n;
    const double *f[6] = {fl->stage, fl->discharge, fl->velocity, fl->porous_force, fl->slope,
                          fl->shear_force};
    static const char *const fn[6] = {"stage", "discharge", "velocity", "porous_force", "slope",
                                      "shear_force"};
    const double bv[5] = {b->water_volume, b->inflow_volume, b->outflow_volume, b->momentum,
                          b->ice_impulse};
    static const char *const bn[5] = {"water_volume", "inflow_volume", "outflow_volume",
                                      "momentum", "ice_impulse"};
    int rc = ij_h5_append(h, "/flow/time", &t, 0, NULL);
    char name[64];
    for (int k = 0; k < 6 && rc == 0; k++) {
        snprintf(name, sizeof name, "/flow/%s", fn[k]);
        rc = ij_h5_append(h, name, f[k], 1, &n);
    }
    for (int k = 0; k < 5 && rc == 0; k++) {
        snprintf(name, sizeof name, "/flow/%s", bn[k]);
        rc = ij_h5_append(h, name, &bv[k], 0, NULL);
    }
    return rc;
}

int ij_h5_append_window(ij_h5 *h, double t_end, double length, double error)
{
    return ij_h5_append(h, "/coupling/time", &t_end, 0, NULL) ||
                   ij_h5_append(h, "/coupling/window", &length, 0, NULL) ||
                   ij_h5_append(h, "/coupling/error", &error, 0, NULL)
               ? -1
               : 0;
}

void ij_interp_weight(const double *x, int n, double xq, int *i, double *w)
{
    if (n < 2 || xq <= x[0]) {
        *i = 0;
        *w = 0;
        return;
    }
    if (xq >= x[n - 1]) {
        *i = n - 2;
        *w = 1;
        return;
    }
    int k = 0;
    while (k < n - 2 && x[k + 1] <= xq) k++;
    *i = k;
    *w = (xq - x[k]) / (x[k + 1] - x[k]);
}

int ij_h5_append_gauges(ij_h5 *h, const double *x, int n, int ng, const char *const *names,
                        const double *gx, const double *stage, const double *discharge)
{
    int rc = 0;
    for (int k = 0; k < ng && rc == 0; k++) {
        int i;
        double w;
        ij_interp_weight(x, n, gx[k], &i, &w);
        int i1 = n > 1 ? i + 1 : i;
        char grp[256], name[300];
        snprintf(grp, sizeof grp, "/gauges/%s", names[k]);
        snprintf(name, sizeof name, "%s/stage", grp);
        int first = H5Lexists(h->file, name, H5P_DEFAULT) <= 0;
        double st = (1 - w) * stage[i] + w * stage[i1];
        rc = ij_h5_append(h, name, &st, 0, NULL);
        if (rc == 0 && first) rc = ij_h5_attr_double(h, name, "chainage", gx[k]);
        if (rc == 0 && first) rc = ij_h5_attr_double(h, grp, "chainage", gx[k]);
        if (rc == 0 && discharge) {
            double q = (1 - w) * discharge[i] + w * discharge[i1];
            snprintf(name, sizeof name, "%s/discharge", grp);
            rc = ij_h5_append(h, name, &q, 0, NULL);
        }
    }
    return rc;
}

const char *const ij_h5_force_names[IJ_H5_NFORCE] = {
    "piers", "bed", "barrier", "drag", "porous", "pressure", "gravity_buoyancy", "momentum_rate",
    "residual"};
const char *const ij_h5_energy_names[IJ_H5_NENERGY] = {
    "kinetic", "potential", "elastic", "dissipated_normal", "dissipated_friction", "fluid_work",
    "inflow", "outflow", "error"};

int ij_h5_append_diag(ij_h5 *h, const ij_h5_diag_row *d)
{
    size_t d3 = 3, dp[2] = {(size_t)d->npier, 3}, dm = (size_t)d->npier;
    char name[96];
    int rc = ij_h5_append(h, "/forces/time", &d->time, 0, NULL);
    rc |= ij_h5_append(h, "/energy/time", &d->time, 0, NULL);
    if (d->npier > 0) {
        rc |= ij_h5_append(h, "/forces/piers", d->pier_force, 2, dp);
        rc |= ij_h5_append(h, "/forces/pier_moment", d->pier_moment, 1, &dm);
    }
    for (int k = 0; k < IJ_H5_NFORCE; k++) {
        snprintf(name, sizeof name, "/forces/ice/%s", ij_h5_force_names[k]);
        rc |= ij_h5_append(h, name, d->force[k], 1, &d3);
    }
    rc |= ij_h5_append(h, "/forces/momentum", d->momentum, 1, &d3);
    for (int k = 0; k < IJ_H5_NENERGY; k++) {
        snprintf(name, sizeof name, "/energy/%s", ij_h5_energy_names[k]);
        rc |= ij_h5_append(h, name, &d->energy[k], 0, NULL);
    }
    const int64_t cnt[5] = {d->nfloes, d->ncontacts, d->entered, d->left, d->substeps};
    static const char *const cn[5] = {"nfloes", "ncontacts", "entered", "left", "substeps"};
    for (int k = 0; k < 5; k++) {
        snprintf(name, sizeof name, "/dem/%s", cn[k]);
        rc |= ij_h5_append_int(h, name, &cnt[k], 0, NULL);
    }
    rc |= ij_h5_append(h, "/dem/max_overlap", &d->max_overlap, 0, NULL);
    return rc ? -1 : 0;
}

int ij_h5_append_floes(ij_h5 *h, const ij_h5_floes_row *f)
{
    size_t nf = (size_t)f->nf, d3[2] = {nf, 3}, d4[2] = {nf, 4}, d2[2] = {nf, 2};
    int rc = ij_h5_append(h, "/floes/time", &f->time, 0, NULL);
    rc |= ij_h5_append(h, "/floes/position", f->pos, 2, d3);
    if (f->quat) rc |= ij_h5_append(h, "/floes/orientation", f->quat, 2, d4);
    if (f->r1 && f->r2) {
        double *r = malloc(sizeof(double) * 2 * (nf + 1));
        if (!r) return -1;
        for (size_t k = 0; k < nf; k++) {
            r[2 * k] = f->r1[k];
            r[2 * k + 1] = f->r2[k];
        }
        rc |= ij_h5_append(h, "/floes/radii", r, 2, d2);
        free(r);
    }
    if (f->vel) rc |= ij_h5_append(h, "/floes/velocity", f->vel, 2, d3);
    if (f->omega) rc |= ij_h5_append(h, "/floes/angular_velocity", f->omega, 2, d3);
    if (f->fcontact) rc |= ij_h5_append(h, "/floes/contact_force", f->fcontact, 2, d3);
    if (f->ncontact) {
        int64_t *c = malloc(sizeof(int64_t) * (nf + 1));
        if (!c) return -1;
        for (size_t k = 0; k < nf; k++) c[k] = f->ncontact[k];
        rc |= ij_h5_append_int(h, "/floes/contacts", c, 1, &nf);
        free(c);
    }
    return rc ? -1 : 0;
}

int ij_h5_write_sections(ij_h5 *h, const ij_channel *ch)
{
    size_t n = (size_t)ch->n, np = (size_t)ch->np;
    size_t pd[2] = {n, np};
    double *yl = malloc(sizeof(double) * (n + 1)), *yr = malloc(sizeof(double) * (n + 1));
    if (!yl || !yr) {
        free(yl);
        free(yr);
        return -1;
    }
    /* profile points run in increasing y: first = right bank, last = left */
    for (size_t i = 0; i < n; i++) {
        yr[i] = ch->py[i * np];
        yl[i] = ch->py[i * np + np - 1];
    }
    int rc = ij_h5_write(h, "/sections/chainage", ch->x, 1, &n) ||
             ij_h5_write(h, "/sections/z_bed", ch->z_bed, 1, &n) ||
             ij_h5_write(h, "/sections/width", ch->width, 1, &n) ||
             ij_h5_write(h, "/sections/z_bank", ch->z_bank, 1, &n) ||
             ij_h5_write(h, "/sections/y_left", yl, 1, &n) ||
             ij_h5_write(h, "/sections/y_right", yr, 1, &n) ||
             ij_h5_write(h, "/sections/profile_y", ch->py, 2, pd) ||
             ij_h5_write(h, "/sections/profile_z", ch->pz, 2, pd);
    free(yl);
    free(yr);
    return rc ? -1 : ij_h5_flush(h);
}

void ij_pier_base(const ij_scene *s, const ij_channel *ch, int p, double pos[3], double *radius)
{
    const ij_pier *pr = &s->ice.piers[p];
    pos[0] = pr->chainage;
    pos[1] = pr->y;
    pos[2] = ij_channel_bed_z(ch, pr->chainage, pr->y);
    *radius = 0.5 * pr->diameter;
}

int ij_h5_write_structure(ij_h5 *h, const ij_scene *s, const ij_channel *ch)
{
    const int np = s->ice.npiers;
    if (np <= 0) return 0;
    double *pos = malloc(sizeof(double) * 3 * (size_t)np), *r = malloc(sizeof(double) * (size_t)np);
    double *ht = malloc(sizeof(double) * (size_t)np);
    int rc = !pos || !r || !ht;
    for (int p = 0; p < np && !rc; p++) {
        ij_pier_base(s, ch, p, pos + 3 * p, &r[p]);
        ht[p] = s->ice.piers[p].height;
    }
    size_t d2[2] = {(size_t)np, 3}, d1 = (size_t)np;
    if (!rc)
        rc = ij_h5_write(h, "/structure/pier_position", pos, 2, d2) ||
             ij_h5_write(h, "/structure/pier_radius", r, 1, &d1) ||
             ij_h5_write(h, "/structure/pier_height", ht, 1, &d1);
    free(pos);
    free(r);
    free(ht);
    return rc ? -1 : 0;
}

/* ---- provenance ---- */

#ifndef ICEJAM_VERSION
#define ICEJAM_VERSION "unknown"
#endif

const char *ij_version(void) { return ICEJAM_VERSION; }

void ij_command_line(int argc, char **argv, char *out, size_t n)
{
    size_t u = 0;
    out[0] = 0;
    for (int i = 0; i < argc && u + 1 < n; i++) {
        const char *a = argv[i];
        int quote = a[0] == 0 || strpbrk(a, " \t'\"$\\") != NULL;
        u += (size_t)snprintf(out + u, n - u, "%s%s%s%s", i ? " " : "", quote ? "'" : "", a,
                              quote ? "'" : "");
        if (u >= n) u = n - 1;
    }
}

static char command_line[4096];

void ij_set_command_line(int argc, char **argv)
{
    ij_command_line(argc, argv, command_line, sizeof command_line);
}

static const char *cmd_of(const ij_provenance *p)
{
    return p->command_line ? p->command_line : command_line;
}

int ij_h5_provenance(ij_h5 *h, const ij_provenance *p)
{
    char hash[32];
    snprintf(hash, sizeof hash, "%016llx", (unsigned long long)p->scene_hash);
    int rc = ij_h5_attr_string(h, "/", "program", p->program ? p->program : "");
    rc |= ij_h5_attr_string(h, "/", "version", ij_version());
    rc |= ij_h5_attr_string(h, "/", "flow_model", p->flow_model ? p->flow_model : "");
    rc |= ij_h5_attr_string(h, "/", "scene_path", p->scene_path ? p->scene_path : "");
    rc |= ij_h5_attr_string(h, "/", "scene_hash", hash);
    rc |= ij_h5_attr_int(h, "/", "seed", (int64_t)p->seed);
    rc |= ij_h5_attr_string(h, "/", "command_line", cmd_of(p));
    return rc ? -1 : 0;
}

void ij_provenance_log(const ij_provenance *p)
{
    ij_info("%s %s: flow model '%s', scene %s (hash %016llx), seed %llu; command: %s",
            p->program ? p->program : "", ij_version(), p->flow_model ? p->flow_model : "",
            p->scene_path ? p->scene_path : "", (unsigned long long)p->scene_hash, p->seed,
            cmd_of(p));
}
