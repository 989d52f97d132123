/* The flow side of the implicit coupling (see implicit.h). */
#include "implicit.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "ij_iqn.h"
#include "ij_log.h"

const char *const flow_implicit_names[FLOW_IMPLICIT_NQ] = {"stage", "velocity", "porous_force",
                                                           "shear_force", "slope"};
/* the floors of the scales, in the order above (implicit.h) */
static const double scale_floor[FLOW_IMPLICIT_NQ] = {0.01, 0.01, 1.0, 0.1, 1e-5};

struct flow_implicit {
    int n;
    const double *z_bed;
    double tol;
    ij_iqn *q;
    double *x, *hx, *xn, *w; /* [NQ * n] */
    double scale[FLOW_IMPLICIT_NQ];
    int j;                   /* evaluations of this window so far */
};

/* The five interface quantities of a flow state, one after the other. */
static void pack(const ij_flow_sections *f, int n, double *x)
{
    const double *src[FLOW_IMPLICIT_NQ] = {f->stage, f->velocity, f->porous_force, f->shear_force,
                                           f->slope};
    for (int q = 0; q < FLOW_IMPLICIT_NQ; q++)
        memcpy(x + (size_t)q * n, src[q], sizeof(double) * (size_t)n);
}

flow_implicit *flow_implicit_create(const ij_scene *s, const ij_channel *ch)
{
    flow_implicit *fi = calloc(1, sizeof *fi);
    if (!fi) return NULL;
    fi->n = ch->n;
    fi->z_bed = ch->z_bed;
    fi->tol = s->implicit.tolerance;
    const size_t m = (size_t)FLOW_IMPLICIT_NQ * (size_t)ch->n;
    ij_iqn_opts o = {(int)m, s->implicit.reuse, s->implicit.relaxation, 1e-10, 0};
    fi->q = ij_iqn_create(&o);
    fi->x = malloc(sizeof(double) * m);
    fi->hx = malloc(sizeof(double) * m);
    fi->xn = malloc(sizeof(double) * m);
    fi->w = malloc(sizeof(double) * m);
    if (!fi->q || !fi->x || !fi->hx || !fi->xn || !fi->w) {
        flow_implicit_free(fi);
        return NULL;
    }
    return fi;
}

void flow_implicit_free(flow_implicit *fi)
{
    if (!fi) return;
    ij_iqn_free(fi->q);
    free(fi->x);
    free(fi->hx);
    free(fi->xn);
    free(fi->w);
    free(fi);
}

void flow_implicit_start(flow_implicit *fi, const ij_flow_sections *fk)
{
    pack(fk, fi->n, fi->x);
    ij_iqn_new_window(fi->q);
    fi->j = 0;
}

int flow_implicit_evaluate(flow_implicit *fi, const ij_flow_sections *out, ij_flow_sections *water,
                           double *residual, int *worst_section, int *worst_quantity)
{
    const int n = fi->n;
    pack(out, n, fi->hx);
    if (fi->j == 0) /* the scales of this window, from H(x_0) */
        for (int q = 0; q < FLOW_IMPLICIT_NQ; q++) {
            double ss = 0;
            for (int i = 0; i < n; i++) {
                double v = fi->hx[(size_t)q * n + i] - (q == 0 ? fi->z_bed[i] : 0.0);
                ss += v * v;
            }
            fi->scale[q] = fmax(sqrt(ss / n), scale_floor[q]);
            for (int i = 0; i < n; i++) fi->w[(size_t)q * n + i] = 1.0 / fi->scale[q];
        }
    fi->j++;
    double R = 0, big = -1;
    *worst_section = 0;
    *worst_quantity = 0;
    for (int q = 0; q < FLOW_IMPLICIT_NQ; q++) {
        double ss = 0;
        for (int i = 0; i < n; i++) {
            const size_t k = (size_t)q * n + i;
            const double r = (fi->hx[k] - fi->x[k]) / fi->scale[q];
            ss += r * r;
            if (fabs(r) > big) {
                big = fabs(r);
                *worst_section = i;
                *worst_quantity = q;
            }
        }
        R = fmax(R, sqrt(ss / n));
    }
    *residual = R;
    if (R <= fi->tol) return 0;
    ij_iqn_update(fi->q, fi->x, fi->hx, fi->w, fi->xn);
    memcpy(fi->x, fi->xn, sizeof(double) * (size_t)FLOW_IMPLICIT_NQ * n);
    double *dst[FLOW_IMPLICIT_NQ] = {water->stage, water->velocity, water->porous_force,
                                     water->shear_force, water->slope};
    for (int q = 0; q < FLOW_IMPLICIT_NQ; q++)
        memcpy(dst[q], fi->x + (size_t)q * n, sizeof(double) * (size_t)n);
    memcpy(water->discharge, out->discharge, sizeof(double) * (size_t)n);
    return 1;
}

int flow_implicit_save(const flow_implicit *fi, ij_ckpt *c) { return ij_iqn_save(fi->q, c, "implicit"); }
int flow_implicit_load(flow_implicit *fi, ij_ckpt *c) { return ij_iqn_load(fi->q, c, "implicit"); }
