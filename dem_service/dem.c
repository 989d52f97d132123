/* The DEM context: creation from the scene (parameters, checks, the
 * stable and reach bounds), freeing, and the water the floes sit in. */
#include "dem_internal.h"
#include "dem_law.h"

#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <stdio.h>
#include <string.h>
#ifdef _OPENMP
#include <omp.h>
#endif

#include "ij_log.h"
#include "ij_seepage.h"

/* ---- creation ---------------------------------------------------------------- */

/* The largest stable step of one contact, the linear spring-dashpot on a
 * mode of mass m_mode whose dashpot c = 2 zeta sqrt(m_trans k_n) is set
 * from the translational pair mass m_trans (lin_pair, called by acc_init in dem_force.h): the
 * mode's damping ratio is z = zeta sqrt(m_trans / m_mode). The DEM's step
 * (integrate_floe) is central differences with the dashpot on the velocity
 * of the half step before, v+ = v- + dt (-k x - c v-)/m, x+ = x + dt v+;
 * its amplification matrix has trace 2 - W^2 - 2 z W and determinant
 * 1 - 2 z W (W = w0 dt, w0 = sqrt(k_n / m_mode)), and the Jury conditions
 * give W < 2 (sqrt(1 + z^2) - z) (Belytschko, Liu & Moran 2000, Nonlinear
 * Finite Elements for Continua and Structures, sec. 6.3, the central
 * difference method with damping): 2/w0 without damping, less with it. */
double dem_stable_step(double kn, double zeta, double m_trans, double m_mode)
{
    const double z = zeta * sqrt(m_trans / m_mode);
    return 2.0 / sqrt(kn / m_mode) * (sqrt(1.0 + z * z) - z);
}

/* The tunnelling guard. The overlap of a floe with a pier of radius r_p is
 * R2 + r_p - |core - axis| and with a floe j R2 + R2_j - |core - core_j|: it
 * grows from 0 to its largest value, R2 + r_p (R2 + R2_j), as the cores
 * cross, and changes by no more than the floes' points move. If a floe's
 * point moves at most s in one step, two samples astride a crossing differ
 * from that largest value by at most s together, so one of them is within
 * s/2 of it: while s <= (largest - limit), with the limit L =
 * max_overlap x thickness, no floe crosses a pier or a floe between two
 * steps without an overlap above L, which stops the run. Floe pairs share
 * the bound (both move): s <= (2 R2 - L)/2 each. The thinnest floe (R2,
 * the time-step check's) and the thinnest pier set the bound; the barrier,
 * the banks and the bed are half-spaces, whose overlap only grows. */
static int step_reach_bound(dem *d, double R2)
{
    const double L = d->P.max_overlap * d->P.thickness;
    double reach = 0.5 * (2 * R2 - L);
    const char *what = "floe against floe";
    int kp = -1;
    for (int k = 0; k < d->P.npiers; k++) {
        const double s = R2 + 0.5 * d->P.piers[k].diameter - L;
        if (s < reach) reach = s, kp = k, what = "floe against pier";
    }
    if (!(reach > 0)) {
        const double deep = kp >= 0 ? R2 + 0.5 * d->P.piers[kp].diameter : 2 * R2;
        char at[48] = "";
        if (kp >= 0) snprintf(at, sizeof at, ", pier %d at chainage %g m", kp + 1, d->P.piers[kp].chainage);
        ij_error("dem: the overlap limit ice.numerics.max_overlap x thickness = %.3g m is not below "
                 "the deepest overlap of the thinnest floe (thickness %.3g m) %s (%.3g m%s): a floe "
                 "could cross it unseen; lower ice.numerics.max_overlap below %.3g",
                 L, 2 * R2, what, deep, at, deep / d->P.thickness);
        return -1;
    }
    d->step_reach = reach;
    return 0;
}

static int setup_common(dem *d, const dem_config *c)
{
    d->P = *c->ice;
    d->rho_i = d->P.density;
    d->rho_w = d->P.water_density;
    d->g = d->P.gravity;
    d->dt = d->P.dt;
    double le = log(d->P.restitution);
    d->zeta = -le / sqrt(M_PI * M_PI + le * le);
    d->sqrt_kt_ratio = sqrt(d->P.kt_ratio);
    dem_law_setup(d);
    d->shadow_cos = cos(d->P.shadow_angle * (M_PI / 180.0));
    for (int k = 0; k < 6; k++) { /* bed samples: rim directions at 60 deg */
        d->rim6_cos[k] = cos(k * (M_PI / 3.0));
        d->rim6_sin[k] = sin(k * (M_PI / 3.0));
    }
    d->nthreads = d->P.threads;
    dem_reseed(d, c->seed); /* (no sizes drawn yet: the generator only) */
    d->nsec = c->nsec > 0 ? c->nsec : 1;
    d->nsub = c->subsections > 0 ? c->subsections : 1;
    d->sx = malloc((size_t)d->nsec * sizeof(double));
    for (int i = 0; i < d->nsec; i++) d->sx[i] = c->sec_x ? c->sec_x[i] : 0.0;
    d->sx_inv_dx = d->nsec > 1 ? (d->nsec - 1) / (d->sx[d->nsec - 1] - d->sx[0]) : 0.0;
    if (ij_flow_sections_alloc(&d->flow, d->nsec) != 0 || ij_ice_sections_alloc(&d->ice_out, d->nsec) != 0)
        return -1;
    d->sec_drag = calloc((size_t)d->nsec, sizeof(double));
    d->pore_v = calloc((size_t)d->nsec, sizeof(double));
    if (!d->sec_drag || !d->pore_v) return -1;
    d->porous_c = c->porous_coef > 0 ? c->porous_coef : 0;
    d->mean_surfaces = c->mean_surfaces;
    d->porosity_max = c->porosity_max > 0 ? c->porosity_max : 0.95;
    d->ch = c->ch;
    d->wall_ymin = c->y_min;
    d->wall_ymax = c->y_max;
    if (dem_bed_build(d, c->tri, c->ntri) != 0) {
        ij_error("dem: out of memory for the bed grid");
        return -1;
    }
    d->barrier_on = d->P.has_barrier;
    d->barrier_off_t = NAN;
    d->wall_xbar = d->barrier_on ? d->P.barrier_chainage : INFINITY; /* (dem_floe_walls) */
    int npier = d->P.npiers;
    d->pier_zbase = calloc((size_t)(npier ? npier : 1), sizeof(double));
    d->win_pier_imp = calloc((size_t)(npier ? npier : 1) * 3, sizeof(double));
    d->win_pier_mom = calloc((size_t)(npier ? npier : 1), sizeof(double));
    d->diag.npier = npier;
    d->diag.pier_force = calloc((size_t)(npier ? npier : 1) * 3, sizeof(double));
    d->diag.pier_moment = calloc((size_t)(npier ? npier : 1), sizeof(double));
    /* copy the piers: the scene may be freed before the DEM */
    if (npier) {
        d->P.piers = malloc((size_t)npier * sizeof(ij_pier));
        memcpy(d->P.piers, c->ice->piers, (size_t)npier * sizeof(ij_pier));
    }
    d->P.pf_x = d->P.pf_stage = d->P.pf_velocity = d->P.pf_porous = NULL; /* not used inside */
    for (int k = 0; k < npier; k++) {
        double z = 0;
        if (d->ch) z = ij_channel_bed_z(d->ch, d->P.piers[k].chainage, d->P.piers[k].y);
        else dem_bed_height(d, d->P.piers[k].chainage, d->P.piers[k].y, &z);
        d->pier_zbase[k] = z;
    }
    /* buoyancy quadrature */
    int naz = d->P.buoyancy_azimuth, nr = d->P.buoyancy_rim;
    d->qcos = malloc((size_t)naz * sizeof(double));
    d->qsin = malloc((size_t)naz * sizeof(double));
    for (int a = 0; a < naz; a++) {
        double phi = (a + 0.5) * 2 * M_PI / naz;
        d->qcos[a] = cos(phi);
        d->qsin[a] = sin(phi);
    }
    dem_gauss01(2, d->qcore_x, d->qcore_w);
    d->qrim_x = malloc((size_t)nr * sizeof(double));
    d->qrim_w = malloc((size_t)nr * sizeof(double));
    dem_gauss01(nr, d->qrim_x, d->qrim_w);
    /* still water at the lowest bed + 1 m until a flow is set */
    for (int i = 0; i < d->nsec; i++) d->flow.stage[i] = d->ch ? d->ch->z_bed[i] + 1.0 : 0.0;
    dem_water_prepare(d);
    d->pack_pending = d->P.pack_count > 0;
    d->need_rebuild = 1;

    /* Time-step check: central differences are stable for omega dt < 2; we ask
     * dt <= dt_fraction sqrt(m_eff/k_n) with m_eff the pair mass of two of the
     * lightest floes struck at the rim (rotation makes the rim lighter:
     * m / (1 + m r^2 / I1)). */
    double d_min = d->P.diameter - 3 * d->P.diameter_sd, h_min = d->P.thickness - 3 * d->P.thickness_sd;
    if (d_min < d->P.diameter_min) d_min = d->P.diameter_min;
    if (d_min <= h_min) d_min = d->P.diameter;
    if (h_min <= 0) h_min = d->P.thickness;
    double R2 = 0.5 * h_min, R1 = 0.5 * d_min - R2;
    if (R1 <= 0) R1 = 0.5 * (d->P.diameter - d->P.thickness), R2 = 0.5 * d->P.thickness;
    double m = d->rho_i * dem_shape_volume(R1, R2), I1, I3;
    dem_shape_inertia(R1, R2, &I1, &I3);
    I1 *= d->rho_i;
    double mr = m / (1 + m * (R1 + R2) * (R1 + R2) / I1);
    for (int k = 0; d->P.pack_floes && k < d->P.pack_count; k++) { /* a file's floes too */
        const double *r = d->P.pack_floes + (size_t)k * IJ_PACK_NCOL;
        double r2 = 0.5 * r[IJ_PACK_THICKNESS], r1 = 0.5 * r[IJ_PACK_DIAMETER] - r2, j1, j3;
        double mk = d->rho_i * dem_shape_volume(r1, r2);
        dem_shape_inertia(r1, r2, &j1, &j3);
        double mrk = mk / (1 + mk * (r1 + r2) * (r1 + r2) / (d->rho_i * j1));
        if (mrk < mr) m = mk, mr = mrk;
    }
    double R2_thin = R2;
    for (int k = 0; d->P.pack_floes && k < d->P.pack_count; k++)
        R2_thin = fmin(R2_thin, 0.5 * d->P.pack_floes[(size_t)k * IJ_PACK_NCOL + IJ_PACK_THICKNESS]);
    if (step_reach_bound(d, R2_thin) != 0) return -1;
    double dt_max = d->P.dt_fraction * sqrt(0.5 * mr / law_k_stable(d));
    if (d->dt > dt_max) {
        const int lin = DEM_LAW_IS_LINEAR(d);
        ij_error("dem: time step ice.numerics.dt = %g s is too large for the stiffness k_n = %g N/m%s "
                 "(lightest floe %.0f kg, rim-struck pair mass %.0f kg): use dt <= %.4g s "
                 "(= %.2f sqrt(m_eff/k_n)) or a softer %s",
                 d->dt, law_k_stable(d),
                 lin ? "" : " (Hertz-Mindlin against a rigid body at the overlap ice.numerics.max_overlap x "
                            "thickness)",
                 m, 0.5 * mr, dt_max, d->P.dt_fraction, lin ? "ice.contact.kn" : "ice.contact.youngs_modulus");
        return -1;
    }
    /* the step must be stable on the damped rim-struck pair (dem_stable_step) */
    const double dt_stab = dem_stable_step(law_k_stable(d), d->zeta, 0.5 * m, 0.5 * mr);
    if (!(d->dt < dt_stab)) {
        ij_error("dem: time step ice.numerics.dt = %g s is not below the stable step %.4g s of the damped "
                 "contact (k_n = %g N/m, lightest floe %.0f kg, rim-struck pair mass %.0f kg, damping ratio "
                 "%.3f of that mode from ice.contact.restitution = %g): use dt < %.4g s, a softer "
                 "ice.contact.kn or a higher restitution",
                 d->dt, dt_stab, law_k_stable(d), m, 0.5 * mr, d->zeta * sqrt(m / mr), d->P.restitution, dt_stab);
        return -1;
    }
    return 0;
}

dem *dem_create_config(const dem_config *c)
{
    dem *d = calloc(1, sizeof *d);
    if (!d) return NULL;
    d->sleep_dirty = 1;
    if (setup_common(d, c) != 0) {
        dem_free(d);
        return NULL;
    }
    return d;
}

dem *dem_create(const ij_scene *s, const ij_channel *ch)
{
    if (!s->has_ice) {
        ij_error("%s: the scene has no 'ice' section", s->path);
        return NULL;
    }
    double *tri = NULL;
    int ntri = 0;
    if (ij_channel_triangles(ch, &tri, &ntri) != 0) return NULL;
    dem_config c = {0};
    c.ice = &s->ice;
    c.tri = tri;
    c.ntri = ntri;
    c.ch = ch;
    c.nsec = ch->n;
    c.sec_x = ch->x;
    c.subsections = s->channel.subsections;
    c.mean_surfaces = s->channel.ice_surfaces == 1;
    c.seed = s->seed;
    c.porous_coef = ij_porous_coef(s->flow.rho_w, s->flow.k_p, s->flow.d_s);
    c.porosity_max = s->flow.porosity_max;
    dem *d = dem_create_config(&c);
    free(tri);
    if (d) { /* defaults that need the built channel (a survey's length is known only now) */
        double xend = ch->x[ch->n - 1];
        if (isnan(d->P.outflow_chainage)) d->P.outflow_chainage = xend - 1.0;
        if (isnan(d->P.pack_x_max)) d->P.pack_x_max = xend;
        if (d->P.pack_count > 0 && d->P.pack_prepare != IJ_PACK_FEED && d->P.pack_x_max <= d->P.pack_x_min) {
            ij_error("%s: ice.pack.x_max %g m must exceed ice.pack.x_min %g m", s->path, d->P.pack_x_max,
                     d->P.pack_x_min);
            dem_free(d);
            return NULL;
        }
    }
    /* the capacity the scene worked out (ice.max_floes or the pack and the feed) */
    if (d) d->P.max_floes = s->ice.capacity;
    return d;
}

void dem_free(dem *d)
{
    if (!d) return;
#define FR(p) free(d->p)
#define FRK(p, k) free(d->p)
    DEM_FLOE_ARRAYS(FR, FRK)
#undef FR
#undef FRK
    void *ptrs[] = {d->pi, d->pj, d->ph, d->pout, d->ptouch, d->adj_start, d->adj, d->pgi, d->pgj,
                    d->nbr_start, d->nbr_g, d->nbr_lim2, d->nbr_hint, d->pconst, d->nbuild, d->hmove, d->qhead,
                    d->pa_near, d->pa_far, d->pa_low, d->tri, d->gstart, d->gitem, d->gzmax, d->gzmax_s, d->gplane, d->bpl,
                    d->sstart, d->sitem, d->szmax_s,
                    d->sx, d->sec_drag, d->pore_v, d->pier_zbase, d->win_pier_imp, d->win_pier_mom,
                    d->diag.pier_force, d->diag.pier_moment, d->qcos, d->qsin, d->qrim_x, d->qrim_w,
                    d->P.piers, d->size_r1, d->size_r2, d->blk, d->drag_sec, d->drag_x,
                    d->blk_closed, d->bnd, d->blk_cost};
    for (size_t k = 0; k < sizeof ptrs / sizeof ptrs[0]; k++) free(ptrs[k]);
    ij_flow_sections_free(&d->flow);
    ij_ice_sections_free(&d->ice_out);
    free(d);
}

/* ---- water ------------------------------------------------------------------- */

int dem_set_flow(dem *d, const ij_flow_sections *f)
{
    if (f->n != d->nsec) {
        ij_error("dem: flow has %d sections, the DEM %d", f->n, d->nsec);
        return -1;
    }
    size_t b = (size_t)d->nsec * sizeof(double);
    memcpy(d->flow.stage, f->stage, b);
    memcpy(d->flow.discharge, f->discharge, b);
    memcpy(d->flow.velocity, f->velocity, b);
    memcpy(d->flow.porous_force, f->porous_force, b);
    memcpy(d->flow.shear_force, f->shear_force, b);
    memcpy(d->flow.slope, f->slope, b);
    dem_water_prepare(d);
    dem_sleep_water(d);
    d->water_stale = 1;
    return 0;
}

void dem_set_uniform_water(dem *d, double stage, double velocity, double porous_force, double slope)
{
    for (int i = 0; i < d->nsec; i++) {
        d->flow.stage[i] = stage + (d->nsec > 1 ? slope * (d->sx[i] - d->sx[0]) : 0.0);
        d->flow.velocity[i] = velocity;
        d->flow.porous_force[i] = porous_force;
        d->flow.shear_force[i] = 0;
        d->flow.slope[i] = slope;
        d->flow.discharge[i] = 0;
    }
    dem_water_prepare(d);
    dem_sleep_water(d);
    d->water_stale = 1;
}
