/* IQN-ILS (see ij_iqn.h and docs/model.md, "Implicit coupling"). */
#include "ij_iqn.h"

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "ij_ckpt.h"
#include "ij_log.h"

struct ij_iqn {
    ij_iqn_opts o;
    int n, maxcol;
    int ncol;               /* columns held, newest first */
    double *V, *W;          /* [maxcol][n]: residual and output differences */
    long *win;              /* [maxcol]: the window each column came from */
    long window;            /* windows started so far */
    int have_prev;          /* this window has an earlier evaluation */
    double *r_prev, *hx_prev, *r; /* [n] */
    double *Q, *R, *b, *c;  /* [maxcol][n], [maxcol][maxcol], [maxcol], [maxcol] */
    int *keep, *col;        /* [maxcol]: column kept by the filter; the kept ones in QR order */
};

ij_iqn *ij_iqn_create(const ij_iqn_opts *o)
{
    if (!o || o->n < 1 || o->reuse < 0 || !(o->omega > 0 && o->omega <= 1) ||
        !(o->filter >= 0 && o->filter < 1) || o->max_columns < 0) {
        ij_error("iqn: bad options (n %d, reuse %d, omega %g, filter %g, max_columns %d)",
                 o ? o->n : 0, o ? o->reuse : 0, o ? o->omega : 0.0, o ? o->filter : 0.0,
                 o ? o->max_columns : 0);
        return NULL;
    }
    ij_iqn *q = calloc(1, sizeof *q);
    if (!q) return NULL;
    q->o = *o;
    q->n = o->n;
    q->maxcol = o->max_columns > 0 && o->max_columns < o->n ? o->max_columns : o->n;
    const size_t n = (size_t)q->n, m = (size_t)q->maxcol;
    q->V = malloc(sizeof(double) * m * n);
    q->W = malloc(sizeof(double) * m * n);
    q->Q = malloc(sizeof(double) * m * n);
    q->R = malloc(sizeof(double) * m * m);
    q->win = malloc(sizeof(long) * m);
    q->b = malloc(sizeof(double) * m);
    q->c = malloc(sizeof(double) * m);
    q->keep = malloc(sizeof(int) * m);
    q->col = malloc(sizeof(int) * m);
    q->r_prev = malloc(sizeof(double) * n);
    q->hx_prev = malloc(sizeof(double) * n);
    q->r = malloc(sizeof(double) * n);
    if (!q->V || !q->W || !q->Q || !q->R || !q->win || !q->b || !q->c || !q->keep || !q->col ||
        !q->r_prev || !q->hx_prev || !q->r) {
        ij_error("iqn: out of memory for %d unknowns and %d columns", q->n, q->maxcol);
        ij_iqn_free(q);
        return NULL;
    }
    return q;
}

void ij_iqn_free(ij_iqn *q)
{
    if (!q) return;
    free(q->V);
    free(q->W);
    free(q->Q);
    free(q->R);
    free(q->win);
    free(q->b);
    free(q->c);
    free(q->keep);
    free(q->col);
    free(q->r_prev);
    free(q->hx_prev);
    free(q->r);
    free(q);
}

int ij_iqn_columns(const ij_iqn *q) { return q->ncol; }

/* Keep the columns with keep[k] set, in their order. */
static void compact(ij_iqn *q)
{
    const size_t n = (size_t)q->n;
    int m = 0;
    for (int k = 0; k < q->ncol; k++) {
        if (!q->keep[k]) continue;
        if (m != k) {
            memmove(q->V + m * n, q->V + k * n, sizeof(double) * n);
            memmove(q->W + m * n, q->W + k * n, sizeof(double) * n);
            q->win[m] = q->win[k];
        }
        m++;
    }
    q->ncol = m;
}

void ij_iqn_new_window(ij_iqn *q)
{
    q->window++;
    q->have_prev = 0;
    for (int k = 0; k < q->ncol; k++)
        q->keep[k] = q->window - q->win[k] <= q->o.reuse;
    compact(q);
}

/* The newest column first: the others move back, the oldest falls off when full. */
static void push_column(ij_iqn *q, const double *r, const double *hx)
{
    const size_t n = (size_t)q->n;
    int keep = q->ncol < q->maxcol ? q->ncol : q->maxcol - 1;
    memmove(q->V + n, q->V, sizeof(double) * n * (size_t)keep);
    memmove(q->W + n, q->W, sizeof(double) * n * (size_t)keep);
    memmove(q->win + 1, q->win, sizeof(long) * (size_t)keep);
    for (size_t i = 0; i < n; i++) {
        q->V[i] = r[i] - q->r_prev[i];
        q->W[i] = hx[i] - q->hx_prev[i];
    }
    q->win[0] = q->window;
    q->ncol = keep + 1;
}

int ij_iqn_update(ij_iqn *q, const double *x, const double *hx, const double *w, double *xnext)
{
    const int n = q->n;
    double *r = q->r;
    for (int i = 0; i < n; i++)
        r[i] = hx[i] - x[i];
    if (q->have_prev)
        push_column(q, r, hx);
    memcpy(q->r_prev, r, sizeof(double) * (size_t)n);
    memcpy(q->hx_prev, hx, sizeof(double) * (size_t)n);
    q->have_prev = 1;
    if (q->ncol == 0) {
        for (int i = 0; i < n; i++)
            xnext[i] = x[i] + q->o.omega * r[i];
        return 0;
    }
    /* QR of D V, column by column (newest first), classical Gram-Schmidt
     * applied twice; the filtered columns are left out and deleted. */
    int m = 0;
    const int mc = q->maxcol;
    for (int k = 0; k < q->ncol; k++) {
        double *v = q->Q + (size_t)m * n;
        const double *vk = q->V + (size_t)k * n;
        double norm0 = 0;
        for (int i = 0; i < n; i++) {
            v[i] = w[i] * vk[i];
            norm0 += v[i] * v[i];
        }
        norm0 = sqrt(norm0);
        for (int j = 0; j < m; j++)
            q->R[j * mc + m] = 0;
        for (int pass = 0; pass < 2; pass++)
            for (int j = 0; j < m; j++) {
                const double *qj = q->Q + (size_t)j * n;
                double h = 0;
                for (int i = 0; i < n; i++)
                    h += qj[i] * v[i];
                q->R[j * mc + m] += h;
                for (int i = 0; i < n; i++)
                    v[i] -= h * qj[i];
            }
        double rho = 0;
        for (int i = 0; i < n; i++)
            rho += v[i] * v[i];
        rho = sqrt(rho);
        q->keep[k] = norm0 > 0 && rho > q->o.filter * norm0;
        if (!q->keep[k]) continue;
        for (int i = 0; i < n; i++)
            v[i] /= rho;
        q->R[m * mc + m] = rho;
        q->col[m++] = k;
    }
    if (m == 0) { /* every column filtered out */
        compact(q);
        for (int i = 0; i < n; i++)
            xnext[i] = x[i] + q->o.omega * r[i];
        return 0;
    }
    /* c = -R^-1 Q^T D r */
    for (int j = 0; j < m; j++) {
        const double *qj = q->Q + (size_t)j * n;
        double h = 0;
        for (int i = 0; i < n; i++)
            h += qj[i] * w[i] * r[i];
        q->b[j] = -h;
    }
    for (int j = m - 1; j >= 0; j--) {
        double s = q->b[j];
        for (int l = j + 1; l < m; l++)
            s -= q->R[j * mc + l] * q->c[l];
        q->c[j] = s / q->R[j * mc + j];
    }
    for (int i = 0; i < n; i++)
        xnext[i] = hx[i];
    for (int j = 0; j < m; j++) {
        const double *wk = q->W + (size_t)q->col[j] * n;
        for (int i = 0; i < n; i++)
            xnext[i] += q->c[j] * wk[i];
    }
    compact(q);
    return m;
}

int ij_iqn_save(const ij_iqn *q, ij_ckpt *c, const char *prefix)
{
    char nm[200];
    int rc = 0;
    const size_t n = (size_t)q->n, m = (size_t)q->ncol;
    snprintf(nm, sizeof nm, "%s.columns", prefix);
    rc |= ij_ckpt_put_i64(c, nm, q->ncol);
    snprintf(nm, sizeof nm, "%s.window", prefix);
    rc |= ij_ckpt_put_i64(c, nm, q->window);
    if (m > 0) {
        int64_t *win = malloc(sizeof(int64_t) * m);
        if (!win) return -1;
        for (size_t k = 0; k < m; k++) win[k] = q->win[k];
        snprintf(nm, sizeof nm, "%s/V", prefix);
        rc |= ij_ckpt_put(c, nm, IJ_CKPT_F64, q->V, m, n);
        snprintf(nm, sizeof nm, "%s/W", prefix);
        rc |= ij_ckpt_put(c, nm, IJ_CKPT_F64, q->W, m, n);
        snprintf(nm, sizeof nm, "%s/column_window", prefix);
        rc |= ij_ckpt_put(c, nm, IJ_CKPT_I64, win, m, 1);
        free(win);
    }
    return rc ? -1 : 0;
}

int ij_iqn_load(ij_iqn *q, ij_ckpt *c, const char *prefix)
{
    char nm[200];
    int64_t m = 0, w = 0;
    snprintf(nm, sizeof nm, "%s.columns", prefix);
    if (ij_ckpt_get_i64(c, nm, &m) != 0) return -1;
    snprintf(nm, sizeof nm, "%s.window", prefix);
    if (ij_ckpt_get_i64(c, nm, &w) != 0) return -1;
    if (m < 0 || m > q->maxcol || w < 0) {
        ij_error("checkpoint: %s: %lld quasi-Newton columns (at most %d) of window %lld: a "
                 "damaged checkpoint, or coupling.implicit changed",
                 ij_ckpt_path(c), (long long)m, q->maxcol, (long long)w);
        return -1;
    }
    const size_t n = (size_t)q->n;
    if (m > 0) {
        int64_t *win = malloc(sizeof(int64_t) * (size_t)m);
        if (!win) return -1;
        int rc = 0;
        snprintf(nm, sizeof nm, "%s/V", prefix);
        rc |= ij_ckpt_get(c, nm, IJ_CKPT_F64, q->V, (size_t)m, n);
        snprintf(nm, sizeof nm, "%s/W", prefix);
        rc |= ij_ckpt_get(c, nm, IJ_CKPT_F64, q->W, (size_t)m, n);
        snprintf(nm, sizeof nm, "%s/column_window", prefix);
        rc |= ij_ckpt_get(c, nm, IJ_CKPT_I64, win, (size_t)m, 1);
        for (int64_t k = 0; k < m && !rc; k++) q->win[k] = (long)win[k];
        free(win);
        if (rc) return -1;
    }
    q->ncol = (int)m;
    q->window = (long)w;
    q->have_prev = 0;
    return 0;
}
