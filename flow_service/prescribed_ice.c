#include "prescribed_ice.h"

#include <math.h>

/* Section area between z0 and z1 (z1 >= z0), exact for the polyline. */
static double area_between(const ij_channel *ch, int i, double z0, double z1)
{
    ij_wet a, b;
    ij_section_wet(ch, i, z0, &a);
    ij_section_wet(ch, i, z1, &b);
    return b.area - a.area;
}

void flow_prescribed_ice(const ij_scene *s, const ij_channel *ch, const double *stage, double t,
                         ij_ice_sections *out)
{
    const ij_flow_scene *f = &s->flow;
    const double dx = ch->dx > 0 ? ch->dx : ch->length / (ch->n - 1);
    const double shift = f->ice_velocity * t;
    for (int i = 0; i < ch->n; i++) {
        double H = stage[i];
        out->bottom[i] = out->top[i] = H;
        out->porosity[i] = 0;
        out->volume[i] = 0;
        out->velocity[i] = 0;
        out->drag[i] = 0;
        out->coverage[i] = 0;
        if (f->ice_type == IJ_FLOW_ICE_COVER) {
            double a = fmax(ch->x[i] - 0.5 * dx, f->cover_from + shift);
            double b = fmin(ch->x[i] + 0.5 * dx, f->cover_to + shift);
            /* A section partly under the cover (its edge, or a cover over part
             * of the width) sees the equivalent layer: the ice volume spread
             * over the section, and ice friction on the covered fraction. */
            double frac = (b > a ? (b - a) / dx : 0) * f->cover_coverage;
            double T = frac * f->cover_thickness;
            if (T < 1e-6) continue;
            double bot = H - f->rho_i / f->rho_w * T;
            out->bottom[i] = bot;
            out->top[i] = bot + T;
            out->porosity[i] = f->cover_porosity;
            out->velocity[i] = f->ice_velocity;
            out->coverage[i] = frac;
        } else if (f->ice_type == IJ_FLOW_ICE_JAM) {
            double xs = ch->x[i] - shift;
            const double *tab = f->jam_table;
            int m = f->jam_n;
            if (m < 1 || xs < tab[0] || xs > tab[4 * (m - 1)]) continue;
            int k = 0;
            while (k + 1 < m && tab[4 * (k + 1)] < xs) k++;
            double w = 0;
            if (k + 1 < m) w = (xs - tab[4 * k]) / (tab[4 * (k + 1)] - tab[4 * k]);
            const double *r0 = tab + 4 * k, *r1 = tab + 4 * (k + 1 < m ? k + 1 : k);
            double bot = (1 - w) * r0[1] + w * r1[1], top = (1 - w) * r0[2] + w * r1[2];
            double e = (1 - w) * r0[3] + w * r1[3];
            if (f->jam_relative) {
                bot += ch->z_bed[i];
                top += ch->z_bed[i];
            }
            if (!(top > bot + 1e-6)) continue;
            out->bottom[i] = bot;
            out->top[i] = top;
            out->porosity[i] = e;
            out->velocity[i] = f->ice_velocity;
            out->coverage[i] = 1;
        } else {
            continue;
        }
        double zb = fmax(out->bottom[i], ch->z_bed[i]);
        double zt = fmax(out->top[i], zb);
        out->volume[i] = (1 - out->porosity[i]) * area_between(ch, i, zb, zt) * dx;
    }
}

#include <stdlib.h>

#include "ij_log.h"

int flow_init_prescribed(const flow_model_ops *ops, void *m, const ij_scene *s,
                         const ij_channel *ch, double t0, ij_ice_sections *ice,
                         ij_flow_sections *fl)
{
    const int n = ch->n;
    double *draft = malloc((size_t)n * sizeof(double));
    int *grounded = malloc((size_t)n * sizeof(int));
    if (!draft || !grounded) {
        free(draft);
        free(grounded);
        return -1;
    }
    int rc = ops->state(m, fl);
    for (int pass = 0; rc == 0 && pass < 6; pass++) {
        flow_prescribed_ice(s, ch, fl->stage, t0, ice);
        int same = pass > 0;
        for (int i = 0; i < n; i++) {
            double d = fl->stage[i] - ice->bottom[i];
            int gr = ice->bottom[i] <= ch->z_bed[i];
            if (pass > 0 && (gr != grounded[i] || fabs(d - draft[i]) > 1e-9)) same = 0;
            draft[i] = d;
            grounded[i] = gr;
        }
        if (same) break;
        if ((rc = ops->init(m, t0, ice)) != 0) break;
        rc = ops->state(m, fl);
    }
    free(draft);
    free(grounded);
    return rc;
}
