/* CSV tables from a results file (tools/tables.h, docs/outputs.md "Tables"). */
#include "tables.h"

#include <errno.h>
#include <hdf5.h>
#include <hdf5_hl.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "ij_ckpt.h"
#include "ij_log.h"

/* A dataset of doubles read whole: data[rows * cols], NULL if absent. */
typedef struct {
    double *data;
    size_t rows, cols; /* cols: the product of the dimensions after the first */
} arr;

static int read_arr(hid_t f, const char *name, arr *a)
{
    memset(a, 0, sizeof *a);
    if (H5LTpath_valid(f, name, 1) <= 0) return 0;
    int rank = 0;
    if (H5LTget_dataset_ndims(f, name, &rank) < 0 || rank < 1 || rank > 4) return -1;
    hsize_t d[4] = {0, 1, 1, 1};
    if (H5LTget_dataset_info(f, name, d, NULL, NULL) < 0) return -1;
    a->rows = d[0];
    a->cols = 1;
    for (int k = 1; k < rank; k++) a->cols *= d[k];
    a->data = malloc(sizeof(double) * (a->rows * a->cols + 1));
    if (!a->data || H5LTread_dataset_double(f, name, a->data) < 0) {
        free(a->data);
        a->data = NULL;
        return -1;
    }
    return 1;
}

static FILE *open_csv(const char *dir, const char *name, char *path, size_t n)
{
    snprintf(path, n, "%s/%s", dir, name);
    FILE *fp = fopen(path, "w");
    if (!fp) ij_error("%s: cannot write: %s", path, strerror(errno));
    return fp;
}

static int close_csv(FILE *fp, const char *path)
{
    int bad = ferror(fp);
    if (fclose(fp) != 0 || bad) {
        ij_error("%s: write failed (disk full?)", path);
        return -1;
    }
    return 0;
}

/* The gauges' names in /gauges (H5Literate). */
typedef struct {
    char names[64][128];
    int n;
} gauge_list;

static herr_t add_gauge(hid_t g, const char *name, const H5L_info_t *info, void *data)
{
    (void)g, (void)info;
    gauge_list *l = data;
    if (l->n < 64) snprintf(l->names[l->n++], sizeof l->names[0], "%s", name);
    return 0;
}

/* gauges.csv: time, then the stage and discharge of every gauge (wide). */
static int gauges_csv(hid_t f, const char *dir)
{
    gauge_list gl = {.n = 0};
    if (H5Lexists(f, "/gauges", H5P_DEFAULT) <= 0) return 0;
    hid_t g = H5Gopen2(f, "/gauges", H5P_DEFAULT);
    H5Literate(g, H5_INDEX_NAME, H5_ITER_NATIVE, NULL, add_gauge, &gl);
    H5Gclose(g);
    arr t;
    if (read_arr(f, "/flow/time", &t) <= 0) return 0;
    arr st[64], q[64];
    int rc = 0;
    for (int k = 0; k < gl.n; k++) {
        char name[300];
        snprintf(name, sizeof name, "/gauges/%s/stage", gl.names[k]);
        if (read_arr(f, name, &st[k]) <= 0 || st[k].rows != t.rows) rc = -1;
        snprintf(name, sizeof name, "/gauges/%s/discharge", gl.names[k]);
        if (read_arr(f, name, &q[k]) <= 0 || q[k].rows != t.rows) rc = -1;
    }
    char path[4200];
    FILE *fp = NULL;
    if (rc)
        ij_error("a gauge's stage or discharge is missing or not one row per /flow/time");
    else
        fp = open_csv(dir, "gauges.csv", path, sizeof path);
    if (fp) {
        fprintf(fp, "time_s");
        for (int k = 0; k < gl.n; k++)
            fprintf(fp, ",%s.stage_m,%s.discharge_m3/s", gl.names[k], gl.names[k]);
        fprintf(fp, "\n");
        for (size_t r = 0; r < t.rows; r++) {
            fprintf(fp, "%.17g", t.data[r]);
            for (int k = 0; k < gl.n; k++) fprintf(fp, ",%.17g,%.17g", st[k].data[r], q[k].data[r]);
            fprintf(fp, "\n");
        }
        rc = close_csv(fp, path);
    } else
        rc = -1;
    for (int k = 0; k < gl.n; k++) {
        free(st[k].data);
        free(q[k].data);
    }
    free(t.data);
    return rc;
}

/* piers.csv: one row per time and pier (long): the force of the ice on the
 * pier, its magnitude, the overturning moment. */
static int piers_csv(hid_t f, const char *dir)
{
    arr t, fp3, mom, pos;
    if (read_arr(f, "/forces/time", &t) <= 0) return 0;
    int rc = 0;
    if (read_arr(f, "/forces/piers", &fp3) <= 0) {
        free(t.data);
        return 0;
    }
    if (read_arr(f, "/forces/pier_moment", &mom) <= 0 || read_arr(f, "/structure/pier_position", &pos) <= 0 ||
        fp3.rows != t.rows || mom.rows != t.rows || fp3.cols != 3 * mom.cols || pos.rows != mom.cols) {
        ij_error("/forces/piers, /forces/pier_moment and /structure/pier_position disagree in shape");
        rc = -1;
    }
    char path[4200];
    FILE *fp = rc ? NULL : open_csv(dir, "piers.csv", path, sizeof path);
    if (fp) {
        const size_t np = mom.cols;
        fprintf(fp, "time_s,pier,x_m,y_m,fx_N,fy_N,fz_N,force_N,moment_Nm\n");
        for (size_t r = 0; r < t.rows; r++)
            for (size_t p = 0; p < np; p++) {
                const double *F = fp3.data + (r * np + p) * 3;
                fprintf(fp, "%.17g,%zu,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n", t.data[r], p,
                        pos.data[3 * p], pos.data[3 * p + 1], F[0], F[1], F[2],
                        sqrt(F[0] * F[0] + F[1] * F[1] + F[2] * F[2]), mom.data[r * np + p]);
            }
        rc = close_csv(fp, path);
    } else if (!rc)
        rc = -1;
    free(t.data);
    free(fp3.data);
    free(mom.data);
    free(pos.data);
    return rc;
}

/* The row of times[0..n-1] nearest t; -1 (message) if t lies outside them
 * by more than half a row. */
static long nearest_row(const arr *times, double t, const char *what)
{
    if (times->rows == 0) return -1;
    size_t best = 0;
    for (size_t r = 1; r < times->rows; r++)
        if (fabs(times->data[r] - t) < fabs(times->data[best] - t)) best = r;
    double half = times->rows > 1 ? 0.5 * (times->data[1] - times->data[0]) : 0;
    if (t < times->data[0] - half - 1e-9 || t > times->data[times->rows - 1] + half + 1e-9) {
        ij_error("--profile-times: %g s is outside the %s rows (%g to %g s)", t, what,
                 times->data[0], times->data[times->rows - 1]);
        return -1;
    }
    return (long)best;
}

/* profiles.csv: along the channel at each chosen time (long): bed, stage,
 * ice bottom and top, discharge. */
static int profiles_csv(hid_t f, const char *dir, const double *times, int ntimes)
{
    arr x, zb, ft, st, q, it, ib, itop;
    if (read_arr(f, "/flow/time", &ft) <= 0) return 0;
    int rc = 0;
    if (read_arr(f, "/sections/chainage", &x) <= 0 || read_arr(f, "/sections/z_bed", &zb) <= 0 ||
        read_arr(f, "/flow/stage", &st) <= 0 || read_arr(f, "/flow/discharge", &q) <= 0) {
        ij_error("profiles: /sections/chainage, /sections/z_bed, /flow/stage or /flow/discharge missing");
        rc = -1;
    }
    int ice = read_arr(f, "/ice/time", &it) > 0 && read_arr(f, "/ice/bottom", &ib) > 0 &&
              read_arr(f, "/ice/top", &itop) > 0;
    double deflt[2];
    if (ntimes == 0 && ft.rows > 0) { /* the first and the last state */
        deflt[0] = ft.data[0];
        deflt[1] = ft.data[ft.rows - 1];
        times = deflt;
        ntimes = ft.rows > 1 ? 2 : 1;
    }
    long *rows = calloc((size_t)ntimes + 1, sizeof(long)), *irows = calloc((size_t)ntimes + 1, sizeof(long));
    for (int k = 0; k < ntimes && rc == 0; k++) {
        rows[k] = nearest_row(&ft, times[k], "flow");
        irows[k] = ice ? nearest_row(&it, ft.data[rows[k] < 0 ? 0 : rows[k]], "ice") : -1;
        if (rows[k] < 0 || (ice && irows[k] < 0)) rc = -1;
    }
    char path[4200];
    FILE *fp = rc ? NULL : open_csv(dir, "profiles.csv", path, sizeof path);
    if (fp) {
        const size_t n = x.rows;
        fprintf(fp, "time_s,chainage_m,z_bed_m,stage_m,ice_bottom_m,ice_top_m,discharge_m3/s\n");
        for (int k = 0; k < ntimes; k++)
            for (size_t i = 0; i < n; i++) {
                size_t r = (size_t)rows[k], o = r * n + i, oi = (size_t)irows[k] * n + i;
                fprintf(fp, "%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n", ft.data[r], x.data[i],
                        zb.data[i], st.data[o], ice ? ib.data[oi] : NAN, ice ? itop.data[oi] : NAN,
                        q.data[o]);
            }
        rc = close_csv(fp, path);
    } else if (!rc)
        rc = -1;
    free(rows);
    free(irows);
    free(x.data), free(zb.data), free(ft.data), free(st.data), free(q.data);
    if (ice) free(it.data), free(ib.data), free(itop.data);
    return rc;
}

/* windows.csv: one row per coupling window (/coupling): its start, end,
 * length and error estimate. */
static int windows_csv(hid_t f, const char *dir)
{
    arr t, w, e;
    if (read_arr(f, "/coupling/time", &t) <= 0) return 0;
    int rc = 0;
    if (read_arr(f, "/coupling/window", &w) <= 0 || read_arr(f, "/coupling/error", &e) <= 0 ||
        w.rows != t.rows || e.rows != t.rows) {
        ij_error("/coupling/window or /coupling/error missing or not one row per /coupling/time");
        rc = -1;
    }
    char path[4200];
    FILE *fp = rc ? NULL : open_csv(dir, "windows.csv", path, sizeof path);
    if (fp) {
        fprintf(fp, "start_s,end_s,window_s,error\n");
        for (size_t r = 0; r < t.rows; r++)
            fprintf(fp, "%.17g,%.17g,%.17g,%.17g\n", t.data[r] - w.data[r], t.data[r], w.data[r],
                    e.data[r]);
        rc = close_csv(fp, path);
    } else if (!rc)
        rc = -1;
    free(t.data), free(w.data), free(e.data);
    return rc;
}

int tables_write_csv(const char *h5path, const char *dir, const double *times, int ntimes)
{
    if (ij_mkdir_p(dir) != 0) {
        ij_error("--csv %s: cannot create the folder: %s", dir, strerror(errno));
        return -1;
    }
    hid_t f = H5Fopen(h5path, H5F_ACC_RDONLY, H5P_DEFAULT);
    if (f < 0) {
        ij_error("%s: cannot open the results file", h5path);
        return -1;
    }
    int rc = gauges_csv(f, dir) | piers_csv(f, dir) | profiles_csv(f, dir, times, ntimes) |
             windows_csv(f, dir);
    H5Fclose(f);
    return rc ? -1 : 0;
}
