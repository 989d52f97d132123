/* Checkpoint files (see ij_ckpt.h). */
#include "ij_ckpt.h"

#include <errno.h>
#include <fcntl.h>
#include <hdf5.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "ij_log.h"
#include "ij_scene.h"

struct ij_ckpt {
    hid_t file;
    int writing;
    char path[4200];          /* the final name */
    char tmp[4210];           /* writing: the temporary name */
    unsigned long long seed;
};

void ij_ckpt_folder(const char *dir, int step, char *out, size_t outsize)
{
    snprintf(out, outsize, "%s/step_%06d", dir, step);
}

static hid_t h5type(ij_ckpt_type t)
{
    switch (t) {
    case IJ_CKPT_F64: return H5T_NATIVE_DOUBLE;
    case IJ_CKPT_I32: return H5T_NATIVE_INT32;
    case IJ_CKPT_I64: return H5T_NATIVE_INT64;
    default: return H5T_NATIVE_UINT8;
    }
}

static const char *type_name(ij_ckpt_type t)
{
    static const char *const n[] = {"float64", "int32", "int64", "uint8"};
    return n[t];
}

static int put_string(ij_ckpt *c, const char *name, const char *v)
{
    hid_t ty = H5Tcopy(H5T_C_S1);
    H5Tset_size(ty, strlen(v) + 1);
    H5Tset_strpad(ty, H5T_STR_NULLTERM);
    hid_t sp = H5Screate(H5S_SCALAR);
    hid_t a = H5Acreate2(c->file, name, ty, sp, H5P_DEFAULT, H5P_DEFAULT);
    herr_t st = a >= 0 ? H5Awrite(a, ty, v) : -1;
    if (a >= 0) H5Aclose(a);
    H5Sclose(sp);
    H5Tclose(ty);
    if (st < 0) {
        ij_error("%s: cannot write attribute '%s'", c->tmp, name);
        return -1;
    }
    return 0;
}

/* A string attribute of at most outsize - 1 bytes ("" when absent). */
static int get_string(ij_ckpt *c, const char *name, char *out, size_t outsize)
{
    out[0] = 0;
    if (H5Aexists(c->file, name) <= 0) return -1;
    hid_t a = H5Aopen(c->file, name, H5P_DEFAULT);
    hid_t ty = a >= 0 ? H5Aget_type(a) : -1;
    int rc = -1;
    if (ty >= 0 && H5Tget_class(ty) == H5T_STRING && !H5Tis_variable_str(ty)) {
        size_t n = H5Tget_size(ty);
        char *buf = calloc(n + 1, 1);
        if (buf && H5Aread(a, ty, buf) >= 0) {
            snprintf(out, outsize, "%s", buf);
            rc = 0;
        }
        free(buf);
    }
    if (ty >= 0) H5Tclose(ty);
    if (a >= 0) H5Aclose(a);
    return rc;
}

int ij_mkdir_p(const char *dir)
{
    char buf[4200];
    snprintf(buf, sizeof buf, "%s", dir);
    for (char *p = buf + 1; *p; p++) {
        if (*p != '/') continue;
        *p = 0;
        if (mkdir(buf, 0777) != 0 && errno != EEXIST) return -1;
        *p = '/';
    }
    return mkdir(buf, 0777) != 0 && errno != EEXIST ? -1 : 0;
}

ij_ckpt *ij_ckpt_create(const char *folder, const char *service, const ij_scene *s, int nsections,
                        int step, double time)
{
    H5Eset_auto2(H5E_DEFAULT, NULL, NULL); /* our messages, not HDF5's stack dumps */
    if (ij_mkdir_p(folder) != 0) {
        ij_error("checkpoint: cannot create the folder '%s': %s", folder, strerror(errno));
        return NULL;
    }
    ij_ckpt *c = calloc(1, sizeof *c);
    if (!c) return NULL;
    c->writing = 1;
    snprintf(c->path, sizeof c->path, "%s/%s.h5", folder, service);
    snprintf(c->tmp, sizeof c->tmp, "%s.tmp", c->path);
    c->file = H5Fcreate(c->tmp, H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
    if (c->file < 0) {
        ij_error("checkpoint: cannot create '%s'", c->tmp);
        free(c);
        return NULL;
    }
    int rc = put_string(c, "service", service) || put_string(c, "scene", s->text) ||
             put_string(c, "scene_path", s->path) || ij_ckpt_put_i64(c, "step", step) ||
             ij_ckpt_put_f64(c, "time", time) || ij_ckpt_put_i64(c, "scene_hash", (int64_t)s->hash) ||
             ij_ckpt_put_i64(c, "restart_hash", (int64_t)s->restart_hash) ||
             ij_ckpt_put_i64(c, "seed", (int64_t)s->seed) || ij_ckpt_put_i64(c, "scheme", s->scheme) ||
             ij_ckpt_put_i64(c, "nsections", nsections);
    if (rc) {
        ij_ckpt_abort(c);
        return NULL;
    }
    return c;
}

/* Close, flush the bytes to the disk, then rename: a reader sees the whole
 * file or none (a crash before the rename leaves only SERVICE.h5.tmp). */
int ij_ckpt_commit(ij_ckpt *c)
{
    if (!c) return -1;
    int rc = H5Fclose(c->file) < 0 ? -1 : 0;
    c->file = -1;
    if (rc == 0) {
        int fd = open(c->tmp, O_RDONLY);
        if (fd < 0 || fsync(fd) != 0) rc = -1;
        if (fd >= 0) close(fd);
    }
    if (rc == 0 && rename(c->tmp, c->path) != 0) rc = -1;
    if (rc != 0) {
        ij_error("checkpoint: cannot complete '%s': %s", c->path, strerror(errno));
        unlink(c->tmp);
    }
    free(c);
    return rc;
}

void ij_ckpt_abort(ij_ckpt *c)
{
    if (!c) return;
    if (c->file >= 0) H5Fclose(c->file);
    unlink(c->tmp);
    free(c);
}

ij_ckpt *ij_ckpt_open(const char *folder, const char *service, const ij_scene *s, int nsections,
                      int *step, double *time)
{
    H5Eset_auto2(H5E_DEFAULT, NULL, NULL);
    ij_ckpt *c = calloc(1, sizeof *c);
    if (!c) return NULL;
    snprintf(c->path, sizeof c->path, "%s/%s.h5", folder, service);
    struct stat st;
    if (stat(c->path, &st) != 0) {
        char tmp[4300];
        snprintf(tmp, sizeof tmp, "%s.tmp", c->path);
        if (stat(tmp, &st) == 0)
            ij_error("checkpoint: '%s' is missing, only its temporary '%s' is there: the %s "
                     "service stopped while writing it; restart from an earlier checkpoint",
                     c->path, tmp, service);
        else
            ij_error("checkpoint: cannot read '%s': %s (a checkpoint is a folder step_KKKKKK "
                     "holding dem.h5 and flow.h5)",
                     c->path, strerror(errno));
        free(c);
        return NULL;
    }
    c->file = H5Fopen(c->path, H5F_ACC_RDONLY, H5P_DEFAULT);
    if (c->file < 0) {
        ij_error("checkpoint: '%s' (%lld bytes) is not a readable HDF5 file: truncated or "
                 "damaged; restart from another checkpoint",
                 c->path, (long long)st.st_size);
        free(c);
        return NULL;
    }
    char sv[64];
    int64_t k = -1, rh = 0, seed = 0, scheme = -1, ns = -1;
    double t = 0;
    if (get_string(c, "service", sv, sizeof sv) != 0 || ij_ckpt_get_i64(c, "step", &k) ||
        ij_ckpt_get_f64(c, "time", &t) || ij_ckpt_get_i64(c, "restart_hash", &rh) ||
        ij_ckpt_get_i64(c, "seed", &seed) || ij_ckpt_get_i64(c, "scheme", &scheme) ||
        ij_ckpt_get_i64(c, "nsections", &ns)) {
        ij_error("checkpoint: '%s' lacks its header (service, step, time, restart_hash, seed, "
                 "scheme, nsections): not an icejam checkpoint",
                 c->path);
        ij_ckpt_close(c);
        return NULL;
    }
    const char *why = NULL;
    char what[1200];
    if (strcmp(sv, service) != 0) {
        snprintf(what, sizeof what, "it holds the state of service '%s', not '%s'", sv, service);
        why = what;
    } else if ((uint64_t)rh != s->restart_hash) {
        char spath[300] = "";
        get_string(c, "scene_path", spath, sizeof spath);
        snprintf(what, sizeof what,
                 "it was written by another scene (%s; restart hash %016llx, this scene's "
                 "%016llx): a restart may change only %s",
                 spath, (unsigned long long)rh, (unsigned long long)s->restart_hash,
                 ij_scene_restart_keys());
        why = what;
    } else if (ns != nsections) {
        snprintf(what, sizeof what, "it has %lld sections, the channel %d", (long long)ns, nsections);
        why = what;
    } else if (scheme != s->scheme) {
        snprintf(what, sizeof what, "it was written with coupling.scheme %lld, the scene has %d",
                 (long long)scheme, s->scheme);
        why = what;
    } else if (k < 1 || t < 0 || !(t < s->duration)) {
        snprintf(what, sizeof what, "it resumes at window %lld, t = %g s, outside this run (0 .. %g s)",
                 (long long)k, t, s->duration);
        why = what;
    }
    if (why) {
        ij_error("checkpoint: %s cannot restart %s: %s", c->path, s->path, why);
        ij_ckpt_close(c);
        return NULL;
    }
    c->seed = (unsigned long long)seed;
    *step = (int)k;
    *time = t;
    return c;
}

void ij_ckpt_close(ij_ckpt *c)
{
    if (!c) return;
    if (c->file >= 0) H5Fclose(c->file);
    free(c);
}

ij_ckpt *ij_ckpt_mem(const char *label)
{
    static unsigned long serial; /* a name of its own per file: HDF5 refuses two open files of one name */
    H5Eset_auto2(H5E_DEFAULT, NULL, NULL);
    ij_ckpt *c = calloc(1, sizeof *c);
    if (!c) return NULL;
    c->writing = 1;
    snprintf(c->path, sizeof c->path, "memory:%s#%lu", label, ++serial);
    snprintf(c->tmp, sizeof c->tmp, "%s", c->path);
    hid_t fapl = H5Pcreate(H5P_FILE_ACCESS);
    c->file = fapl >= 0 && H5Pset_fapl_core(fapl, 1 << 20, 0) >= 0
                  ? H5Fcreate(c->path, H5F_ACC_TRUNC, H5P_DEFAULT, fapl)
                  : -1;
    if (fapl >= 0) H5Pclose(fapl);
    if (c->file < 0) {
        ij_error("checkpoint: cannot create the in-memory file '%s'", c->path);
        free(c);
        return NULL;
    }
    return c;
}

const char *ij_ckpt_path(const ij_ckpt *c) { return c->path; }
unsigned long long ij_ckpt_seed(const ij_ckpt *c) { return c->seed; }

int ij_ckpt_put(ij_ckpt *c, const char *name, ij_ckpt_type type, const void *data, size_t rows,
                size_t cols)
{
    hsize_t d[2] = {rows, cols};
    const int rank = cols == 1 ? 1 : 2;
    hid_t sp = H5Screate_simple(rank, d, NULL);
    hid_t lcpl = H5Pcreate(H5P_LINK_CREATE);
    H5Pset_create_intermediate_group(lcpl, 1);
    hid_t ds = H5Dcreate2(c->file, name, h5type(type), sp, lcpl, H5P_DEFAULT, H5P_DEFAULT);
    herr_t st = ds >= 0 && rows * cols > 0 ? H5Dwrite(ds, h5type(type), H5S_ALL, H5S_ALL, H5P_DEFAULT, data)
                                           : (ds >= 0 ? 0 : -1);
    if (ds >= 0) H5Dclose(ds);
    H5Pclose(lcpl);
    H5Sclose(sp);
    if (st < 0) {
        ij_error("checkpoint: %s: cannot write dataset '%s'", c->tmp, name);
        return -1;
    }
    return 0;
}

/* The dataset, its rank and dims (1 for absent dims); -1 after a message. */
static hid_t open_ds(ij_ckpt *c, const char *name, int *rank, hsize_t d[2])
{
    /* (a missing group on the way is an error of H5Lexists: absent too) */
    if (H5Lexists(c->file, name, H5P_DEFAULT) <= 0) {
        ij_error("checkpoint: %s: dataset '%s' is missing", c->path, name);
        return -1;
    }
    hid_t ds = H5Dopen2(c->file, name, H5P_DEFAULT);
    if (ds < 0) {
        ij_error("checkpoint: %s: dataset '%s' cannot be opened (damaged file)", c->path, name);
        return -1;
    }
    hid_t sp = H5Dget_space(ds);
    *rank = H5Sget_simple_extent_ndims(sp);
    d[0] = d[1] = 1;
    if (*rank >= 1 && *rank <= 2) H5Sget_simple_extent_dims(sp, d, NULL);
    H5Sclose(sp);
    return ds;
}

long ij_ckpt_rows(ij_ckpt *c, const char *name, size_t *cols)
{
    int rank;
    hsize_t d[2];
    hid_t ds = open_ds(c, name, &rank, d);
    if (ds < 0) return -1;
    H5Dclose(ds);
    if (rank < 1 || rank > 2) {
        ij_error("checkpoint: %s: dataset '%s' has rank %d (1 or 2 expected)", c->path, name, rank);
        return -1;
    }
    if (cols) *cols = rank == 2 ? (size_t)d[1] : 1;
    return (long)d[0];
}

int ij_ckpt_get(ij_ckpt *c, const char *name, ij_ckpt_type type, void *data, size_t rows,
                size_t cols)
{
    int rank;
    hsize_t d[2];
    hid_t ds = open_ds(c, name, &rank, d);
    if (ds < 0) return -1;
    hid_t ft = H5Dget_type(ds), want = h5type(type);
    const int same_class = H5Tget_class(ft) == H5Tget_class(want) && H5Tget_size(ft) == H5Tget_size(want);
    H5Tclose(ft);
    const int same_shape = (rank == 1 && cols == 1 && d[0] == rows) ||
                           (rank == 2 && cols != 1 && d[0] == rows && d[1] == cols);
    if (!same_class || !same_shape) {
        ij_error("checkpoint: %s: dataset '%s' is not %zu x %zu %s (it has rank %d, %llu x %llu%s): "
                 "written for another state or by another build",
                 c->path, name, rows, cols, type_name(type), rank, (unsigned long long)d[0],
                 (unsigned long long)(rank == 2 ? d[1] : 1), same_class ? "" : ", another type");
        H5Dclose(ds);
        return -1;
    }
    herr_t st = rows * cols > 0 ? H5Dread(ds, want, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) : 0;
    H5Dclose(ds);
    if (st < 0) {
        ij_error("checkpoint: %s: dataset '%s' cannot be read (truncated or damaged file)", c->path,
                 name);
        return -1;
    }
    return 0;
}

static int put_attr(ij_ckpt *c, const char *name, hid_t type, const void *v)
{
    hid_t sp = H5Screate(H5S_SCALAR);
    hid_t a = H5Acreate2(c->file, name, type, sp, H5P_DEFAULT, H5P_DEFAULT);
    herr_t st = a >= 0 ? H5Awrite(a, type, v) : -1;
    if (a >= 0) H5Aclose(a);
    H5Sclose(sp);
    if (st < 0) {
        ij_error("checkpoint: %s: cannot write attribute '%s'", c->tmp, name);
        return -1;
    }
    return 0;
}

static int get_attr(ij_ckpt *c, const char *name, hid_t type, void *v)
{
    if (H5Aexists(c->file, name) <= 0) {
        ij_error("checkpoint: %s: attribute '%s' is missing", c->path, name);
        return -1;
    }
    hid_t a = H5Aopen(c->file, name, H5P_DEFAULT);
    hid_t sp = a >= 0 ? H5Aget_space(a) : -1;
    int ok = sp >= 0 && H5Sget_simple_extent_npoints(sp) == 1 && H5Aread(a, type, v) >= 0;
    if (sp >= 0) H5Sclose(sp);
    if (a >= 0) H5Aclose(a);
    if (!ok) {
        ij_error("checkpoint: %s: attribute '%s' cannot be read as one number", c->path, name);
        return -1;
    }
    return 0;
}

int ij_ckpt_put_f64(ij_ckpt *c, const char *name, double v) { return put_attr(c, name, H5T_NATIVE_DOUBLE, &v); }
int ij_ckpt_put_i64(ij_ckpt *c, const char *name, int64_t v) { return put_attr(c, name, H5T_NATIVE_INT64, &v); }
int ij_ckpt_get_f64(ij_ckpt *c, const char *name, double *v) { return get_attr(c, name, H5T_NATIVE_DOUBLE, v); }
int ij_ckpt_get_i64(ij_ckpt *c, const char *name, int64_t *v) { return get_attr(c, name, H5T_NATIVE_INT64, v); }
