/* IQN-ILS (common/iqn.c) against fixed points known independently:
 *   - affine maps H(x) = A x + b: the fixed point solved here by Gaussian
 *     elimination; IQN-ILS must give it at the (n+2)-th evaluation, the first
 *     after n + 1 evaluations whose differences span R^n (an exact property
 *     of the method: the least-squares model of an affine residual is the
 *     residual itself), and not one evaluation earlier;
 *   - the same A in later windows with reuse: the old columns already span
 *     R^n, so the second evaluation of every later window is at the fixed
 *     point;
 *   - a nonlinear map with a fixed point set by construction, on which the
 *     plain fixed-point iteration diverges (checked): IQN-ILS converges;
 *   - a repeated evaluation (a zero column) is filtered, never a NaN;
 *   - the same calls give the same bits.
 * Tolerances: 1e-9 relative, for dimensions up to 12 with matrices whose
 * condition numbers are below 1e3 (round-off of the QR is ~1e-13). */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "ij_iqn.h"
#include "ij_test.h"

enum { NMAX = 12 };

static double norm(const double *a, int n)
{
    double s = 0;
    for (int i = 0; i < n; i++) s += a[i] * a[i];
    return sqrt(s);
}

static double dist(const double *a, const double *b, int n)
{
    double s = 0;
    for (int i = 0; i < n; i++) s += (a[i] - b[i]) * (a[i] - b[i]);
    return sqrt(s);
}

/* (I - A) x = b by Gaussian elimination with partial pivoting. */
static void solve_fixed_point(int n, const double *A, const double *b, double *x)
{
    double M[NMAX][NMAX + 1];
    for (int i = 0; i < n; i++) {
        for (int j = 0; j < n; j++) M[i][j] = (i == j) - A[i * n + j];
        M[i][n] = b[i];
    }
    for (int k = 0; k < n; k++) {
        int p = k;
        for (int i = k + 1; i < n; i++)
            if (fabs(M[i][k]) > fabs(M[p][k])) p = i;
        for (int j = 0; j <= n; j++) {
            double t = M[k][j];
            M[k][j] = M[p][j];
            M[p][j] = t;
        }
        for (int i = k + 1; i < n; i++) {
            double f = M[i][k] / M[k][k];
            for (int j = k; j <= n; j++) M[i][j] -= f * M[k][j];
        }
    }
    for (int i = n - 1; i >= 0; i--) {
        double s = M[i][n];
        for (int j = i + 1; j < n; j++) s -= M[i][j] * x[j];
        x[i] = s / M[i][i];
    }
}

static void affine(int n, const double *A, const double *b, const double *x, double *hx)
{
    for (int i = 0; i < n; i++) {
        double s = b[i];
        for (int j = 0; j < n; j++) s += A[i * n + j] * x[j];
        hx[i] = s;
    }
}

/* A random A whose plain iteration diverges: diagonal -30 .. -1.2 plus noise. */
static void random_case(int n, double *A, double *b, double *w)
{
    for (int i = 0; i < n; i++)
        for (int j = 0; j < n; j++) A[i * n + j] = 0.6 * (urand() - 0.5);
    for (int i = 0; i < n; i++) {
        A[i * n + i] -= 1.2 * pow(25.0, urand()); /* eigenvalues spread over -30 .. -1.2 */
        b[i] = 10 * (urand() - 0.5);
        w[i] = pow(10.0, 2 * urand() - 1); /* weights 0.1 .. 10: the result must not care */
    }
}

static void test_affine(int n)
{
    double A[NMAX * NMAX], b[NMAX], w[NMAX], xs[NMAX], x[NMAX], hx[NMAX], xn[NMAX];
    random_case(n, A, b, w);
    solve_fixed_point(n, A, b, xs);
    ij_iqn_opts o = {n, 0, 0.5, 1e-12, 0};
    ij_iqn *q = ij_iqn_create(&o);
    IJ_CHECK(q != NULL);
    if (!q) return;
    for (int i = 0; i < n; i++) x[i] = 0;
    double res[NMAX + 3];
    for (int j = 0; j < n + 3; j++) {
        affine(n, A, b, x, hx);
        for (int i = 0; i < n; i++) xn[i] = hx[i] - x[i];
        res[j] = norm(xn, n) / norm(xs, n);
        int used = ij_iqn_update(q, x, hx, w, xn);
        if (j <= n) IJ_CHECK(used == j); /* one column per earlier evaluation */
        (void)used;
        memcpy(x, xn, sizeof x);
    }
    printf("affine n=%d: residuals at evaluations n, n+1: %.3g %.3g\n", n, res[n], res[n + 1]);
    IJ_CHECK(res[n] > 1e-6);     /* not before the basis is complete */
    IJ_CHECK(res[n + 1] < 1e-9); /* evaluation n+2, at the proposal after n+1 evaluations */
    ij_iqn_free(q);
}

/* Six windows of one A, b moving: returns the evaluations of each window. */
static void run_windows(int reuse, int *evals)
{
    const int n = 6;
    double A[NMAX * NMAX], b[NMAX], w[NMAX], xs[NMAX], x[NMAX], hx[NMAX], xn[NMAX];
    ij_test_seed(7);
    random_case(n, A, b, w);
    ij_iqn_opts o = {n, reuse, 0.5, 1e-12, 0};
    ij_iqn *q = ij_iqn_create(&o);
    if (!q) { IJ_CHECK(q != NULL); return; }
    for (int i = 0; i < n; i++) x[i] = 0;
    for (int win = 0; win < 6; win++) {
        if (win > 0) ij_iqn_new_window(q);
        for (int i = 0; i < n; i++) b[i] += 0.3; /* the next window's map */
        solve_fixed_point(n, A, b, xs);
        int e = 0;
        for (;; e++) {
            affine(n, A, b, x, hx);
            for (int i = 0; i < n; i++) xn[i] = hx[i] - x[i];
            if (norm(xn, n) <= 1e-9 * norm(xs, n) || e > 3 * n) break;
            ij_iqn_update(q, x, hx, w, xn);
            memcpy(x, xn, sizeof x);
        }
        IJ_CHECK_ABS(dist(x, xs, n) / norm(xs, n), 0, 1e-9);
        evals[win] = e + 1;
    }
    ij_iqn_free(q);
}

static void test_reuse(void)
{
    int e[6];
    /* every column kept: the first window's n columns span R^6, so every
     * later window's first proposal is its fixed point (2 evaluations) */
    run_windows(8, e);
    printf("reuse 8: evaluations per window %d %d %d %d %d %d\n", e[0], e[1], e[2], e[3], e[4], e[5]);
    IJ_CHECK(e[0] == 8);
    for (int k = 1; k < 6; k++) IJ_CHECK(e[k] == 2);
    /* reuse 2: the columns of window 0 are dropped in window 3 (windows 1 and
     * 2 added none): it starts again from a relaxation step (8 evaluations) */
    run_windows(2, e);
    printf("reuse 2: evaluations per window %d %d %d %d %d %d\n", e[0], e[1], e[2], e[3], e[4], e[5]);
    IJ_CHECK(e[1] == 2 && e[2] == 2 && e[3] == 8 && e[4] == 2 && e[5] == 2);
    /* no reuse: every window from a relaxation step */
    run_windows(0, e);
    for (int k = 0; k < 6; k++) IJ_CHECK(e[k] == 8);
}

/* H(x) = xs + A (x - xs) + 0.3 (x - xs)^2 + 0.2 sin(x - xs), componentwise terms. */
static void nonlinear(int n, const double *A, const double *xs, const double *x, double *hx)
{
    for (int i = 0; i < n; i++) {
        double s = 0, e = x[i] - xs[i];
        for (int j = 0; j < n; j++) s += A[i * n + j] * (x[j] - xs[j]);
        hx[i] = xs[i] + s + 0.3 * e * e + 0.2 * sin(e);
    }
}

static int run_nonlinear(int n, const double *A, const double *xs, const double *w, double *x,
                         double *hist)
{
    double hx[NMAX], xn[NMAX];
    ij_iqn_opts o = {n, 0, 0.4, 1e-10, 0};
    ij_iqn *q = ij_iqn_create(&o);
    if (!q) return -1;
    int e = 0;
    for (; e < 40; e++) {
        nonlinear(n, A, xs, x, hx);
        memcpy(hist + e * n, x, sizeof(double) * n);
        for (int i = 0; i < n; i++) xn[i] = hx[i] - x[i];
        if (norm(xn, n) <= 1e-11 * norm(xs, n)) break;
        ij_iqn_update(q, x, hx, w, xn);
        memcpy(x, xn, sizeof(double) * n);
    }
    ij_iqn_free(q);
    return e;
}

static void test_nonlinear(void)
{
    const int n = 8;
    double A[NMAX * NMAX], b[NMAX], w[NMAX], xs[NMAX], x[NMAX], x0[NMAX], hx[NMAX];
    random_case(n, A, b, w);
    for (int i = 0; i < n; i++) {
        xs[i] = b[i];
        x0[i] = xs[i] + 0.2 * (urand() - 0.5);
    }
    /* the plain iteration x <- H(x) moves away from xs */
    memcpy(x, x0, sizeof x);
    for (int k = 0; k < 10; k++) {
        nonlinear(n, A, xs, x, hx);
        memcpy(x, hx, sizeof x);
    }
    IJ_CHECK(dist(x, xs, n) > 10 * dist(x0, xs, n));
    static double h1[40 * NMAX], h2[40 * NMAX];
    memcpy(x, x0, sizeof x);
    int e1 = run_nonlinear(n, A, xs, w, x, h1);
    printf("nonlinear n=%d: %d evaluations to 1e-11, error %.3g\n", n, e1 + 1,
           dist(x, xs, n) / norm(xs, n));
    IJ_CHECK(e1 >= 0 && e1 < 40);
    IJ_CHECK_ABS(dist(x, xs, n) / norm(xs, n), 0, 1e-9);
    /* the same calls, the same bits */
    memcpy(x, x0, sizeof x);
    int e2 = run_nonlinear(n, A, xs, w, x, h2);
    IJ_CHECK(e2 == e1 && memcmp(h1, h2, sizeof(double) * (size_t)(e1 + 1) * n) == 0);
}

static void test_filter(void)
{
    const int n = 4;
    double x[4] = {1, 2, 3, 4}, hx[4] = {2, 1, 0, 5}, w[4] = {1, 1, 1, 1}, xn[4];
    ij_iqn_opts o = {n, 0, 0.5, 1e-10, 0};
    ij_iqn *q = ij_iqn_create(&o);
    if (!q) { IJ_CHECK(q != NULL); return; }
    ij_iqn_update(q, x, hx, w, xn);
    /* the same evaluation again: a zero column, filtered: a relaxation step */
    int used = ij_iqn_update(q, x, hx, w, xn);
    IJ_CHECK(used == 0 && ij_iqn_columns(q) == 0);
    for (int i = 0; i < n; i++) IJ_CHECK_ABS(xn[i], x[i] + 0.5 * (hx[i] - x[i]), 1e-15);
    ij_iqn_free(q);
    /* bad options are refused */
    ij_iqn_opts bad = {n, 0, 1.5, 1e-10, 0};
    IJ_CHECK(ij_iqn_create(&bad) == NULL);
}

int main(void)
{
    ij_test_seed(20090415);
    test_affine(1);
    test_affine(3);
    test_affine(6);
    test_affine(12);
    test_reuse();
    test_nonlinear();
    test_filter();
    return ij_test_finish("test_iqn");
}
