/* IQN-ILS: the interface quasi-Newton method with an inverse Jacobian from
 * a least-squares model (Degroote, Bathe and Vierendeels 2009, "Performance
 * of a new partitioned procedure versus a monolithic procedure in
 * fluid-structure interaction", Computers & Structures 87, 793-801), as
 * preCICE codes it (Uekermann 2016, "Partitioned fluid-structure interaction
 * on massively parallel systems", PhD thesis, TU Munich: reused time windows,
 * QR1 filter). docs/model.md, "Implicit coupling", has the equations.
 *
 * The problem: a fixed point x = H(x) of n unknowns (the implicit coupling's
 * per-section interface values of one window). The caller evaluates H at the
 * x this module proposes and gives back the pair (x, H(x)); the module
 * proposes the next x:
 *   - the first evaluation of a window with no column to use: the
 *     under-relaxed step x + omega (H(x) - x);
 *   - afterwards x_next = H(x) + W c, c = argmin || D (V c + r) ||_2, where
 *     r = H(x) - x, the columns of V and W are the differences of
 *     consecutive residuals and outputs of this window's evaluations (newest
 *     first) followed by those of the last `reuse` windows, and D = diag(w)
 *     the caller's per-entry weights (1 / scale of each quantity). The
 *     least-squares problem is solved by a QR decomposition (classical
 *     Gram-Schmidt, twice) built column by column, newest first; a column
 *     whose part orthogonal to those before it is below `filter` times its
 *     norm is left out (preCICE's QR1 filter), and deleted.
 * Everything is in a fixed order of floating-point operations: the same
 * calls give the same bits.
 *
 * For an affine H (n unknowns, H - I invertible) the proposal after n + 1
 * evaluations whose differences span R^n is the exact fixed point
 * (tests/common/test_iqn.c checks it). */
#ifndef IJ_IQN_H
#define IJ_IQN_H

typedef struct {
    int n;              /* unknowns */
    int reuse;          /* earlier windows whose columns are kept (0: none) */
    double omega;       /* under-relaxation of the first step, 0 < omega <= 1 */
    double filter;      /* QR1 filter, e.g. 1e-10; 0: only exactly dependent columns */
    int max_columns;    /* columns kept at most (0: n) */
} ij_iqn_opts;

typedef struct ij_iqn ij_iqn;

/* NULL after a message when out of memory or opts are out of range. */
ij_iqn *ij_iqn_create(const ij_iqn_opts *o);
void ij_iqn_free(ij_iqn *q);

/* A new window: this window's columns join the reused ones (the oldest
 * window's dropped beyond `reuse`), and the next update is a first one. */
void ij_iqn_new_window(ij_iqn *q);

/* One evaluation: x the input, hx = H(x), w the weights (n entries > 0);
 * writes the next input into xnext (n entries, may not alias x or hx).
 * Returns the number of columns the update used (0: a relaxation step). */
int ij_iqn_update(ij_iqn *q, const double *x, const double *hx, const double *w, double *xnext);

/* Columns held now (this window's and the reused ones). */
int ij_iqn_columns(const ij_iqn *q);

/* What a later window reads (the columns, their windows, the window count)
 * into a checkpoint under the names PREFIX/..., and back into a method
 * created with the same options; between windows only. */
struct ij_ckpt;
int ij_iqn_save(const ij_iqn *q, struct ij_ckpt *c, const char *prefix);
int ij_iqn_load(ij_iqn *q, struct ij_ckpt *c, const char *prefix);

#endif
