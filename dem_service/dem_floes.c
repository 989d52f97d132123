/* The floes: their shape (Table 1's core disk and rim torus), storage
 * (struct-of-arrays growth, adding and removing floes), and the views the
 * services read (snapshots, state, properties). */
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

const char *const dem_force_names[DEM_F_NKIND] = {"piers", "bed", "barrier", "drag", "porous",
                                                  "pressure", "buoyancy", "gravity", "contacts"};

/* ---- shape ------------------------------------------------------------------ */

double dem_shape_volume(double R1, double R2)
{
    return 2 * M_PI * R1 * R1 * R2 + M_PI * M_PI * R1 * R2 * R2 + 4.0 / 3.0 * M_PI * R2 * R2 * R2;
}

double dem_shape_surface(double R1, double R2)
{
    return 2 * M_PI * R1 * R1 + 2 * M_PI * M_PI * R1 * R2 + 4 * M_PI * R2 * R2;
}

/* Cylinder r <= R1, |z| <= R2 plus the rim: the half disk s = r - R1 in
 * [0, sqrt(R2^2 - z^2)] revolved about the axis. With the half-disk moments
 * int s dA = 2R2^3/3, int s^2 dA = int z^2 dA = pi R2^4/8, int s^3 dA = 4R2^5/15,
 * int s z^2 dA = 2R2^5/15 (derived in docs/model.md (part 3)):
 *   I3 = rho [pi R1^4 R2 + 2 pi (pi R1^3 R2^2/2 + 2 R1^2 R2^3 + 3 pi R1 R2^4/8 + 4 R2^5/15)]
 *   Z  = int rho z^2 dV = rho [2 pi R1^2 R2^3/3 + 2 pi (pi R1 R2^4/8 + 2 R2^5/15)]
 *   I1 = I3/2 + Z. */
void dem_shape_inertia(double R1, double R2, double *I1, double *I3)
{
    double r2 = R2 * R2, r3 = r2 * R2, r4 = r3 * R2, r5 = r4 * R2;
    double i3 = M_PI * R1 * R1 * R1 * R1 * R2 +
                2 * M_PI * (M_PI * R1 * R1 * R1 * r2 / 2 + 2 * R1 * R1 * r3 + 3 * M_PI * R1 * r4 / 8 +
                            4 * r5 / 15);
    double z = 2 * M_PI * R1 * R1 * r3 / 3 + 2 * M_PI * (M_PI * R1 * r4 / 8 + 2 * r5 / 15);
    *I3 = i3;
    *I1 = 0.5 * i3 + z;
}

/* ---- storage ------------------------------------------------------------------ */

static int floes_reserve(dem *d, int cap)
{
    if (cap <= d->cap) return 0;
    int nc = d->cap ? d->cap : 64;
    while (nc < cap) nc *= 2;
    int ok = 1;
#define R(p) ok &= GROW(d->p, nc) != NULL
#define RK(p, k) ok &= ((d->p = realloc(d->p, (size_t)nc * (k) * sizeof *d->p)) != NULL)
    DEM_FLOE_ARRAYS(R, RK)
#undef R
#undef RK
    if (!ok) {
        ij_error("dem: out of memory for %d floes", nc);
        return -1;
    }
    d->cap = nc;
    return 0;
}

int dem_floes_reserve(dem *d, int cap) { return floes_reserve(d, cap); }

/* The pose-dependent caches of floe i: body axes, world angular velocity
 * and the pair loop's record (its sizes and mass are set once, in add_floe_raw). */

static double floe_energy(const dem *d, int i) { return dem_floe_kinetic(d, i) + dem_floe_potential(d, i); }

int add_floe_raw(dem *d, double R1, double R2, ij_vec3 x, ij_vec3 v, ij_quat q, ij_vec3 wb)
{
    if (floes_reserve(d, d->n + 1) != 0) return -1;
    int i = d->n++;
    d->id[i] = d->next_id++;
    d->r1[i] = R1;
    d->r2[i] = R2;
    d->vol[i] = dem_shape_volume(R1, R2);
    d->mass[i] = d->rho_i * d->vol[i];
    d->inv_m[i] = 1.0 / d->mass[i];
    double I1, I3;
    dem_shape_inertia(R1, R2, &I1, &I3);
    d->i1[i] = d->rho_i * I1;
    d->i3[i] = d->rho_i * I3;
    d->rout[i] = R1 + R2;
    d->x[i] = x;
    d->v[i] = v;
    d->q[i] = q4_normalize(q);
    d->wb[i] = wb;
    d->water_stale = 1;
    dem_geo *g = &d->geo[i];
    g->r1 = R1;
    g->r2 = R2;
    g->rout = d->rout[i];
    g->mass = d->mass[i];
    refresh_axes(d, i);
    const ij_vec3 z = v3(0, 0, 0);
    d->tf[i] = z;
    for (int k = 0; k < DEM_F_NKIND; k++) d->fk[(size_t)i * DEM_F_NKIND + k] = z;
    d->hbed[i] = d->hbar[i] = d->hwl[i] = d->hwr[i] = d->hup[i] = z;
    d->wnear[i] = 0;
    for (int s = 0; s < DEM_NPSLOT; s++) {
        d->pslot_k[(size_t)i * DEM_NPSLOT + s] = -1;
        d->pslot_h[(size_t)i * DEM_NPSLOT + s] = d->pslot_f[(size_t)i * DEM_NPSLOT + s] = z;
        d->pslot_x[(size_t)i * DEM_NPSLOT + s] = z;
    }
    d->xbuild[i] = x;
    d->held[i] = 0;
    d->slp[i] = (dem_sleep_rec){0};
    d->exposed[i] = 1;
    d->entered++;
    d->need_rebuild = 1;
    if (d->e0_set) {
        d->e_in += floe_energy(d, i);
        d->win_pflux = v3_axpy(d->win_pflux, -d->mass[i], v);
    }
    return d->id[i];
}

int dem_add_floe(dem *d, double diameter, double thickness, ij_vec3 x, ij_vec3 v, ij_quat q,
                 ij_vec3 w_body)
{
    double R2 = 0.5 * thickness, R1 = 0.5 * diameter - R2;
    if (!(R1 > 0) || !(R2 > 0)) {
        ij_error("dem: floe diameter %g m must exceed its thickness %g m", diameter, thickness);
        return -1;
    }
    return add_floe_raw(d, R1, R2, x, v, q, w_body);
}

/* Floe leaves: its energy and momentum are booked, arrays compacted (order
 * kept). Its share of the works and impulses is in the running sums already. */
void remove_floes(dem *d, const unsigned char *gone)
{
    int *map = malloc((size_t)(d->n ? d->n : 1) * sizeof(int));
    int m = 0;
    for (int i = 0; i < d->n; i++) {
        if (gone[i]) {
            map[i] = -1;
            d->e_out += floe_energy(d, i);
            d->win_pflux = v3_axpy(d->win_pflux, d->mass[i], d->v[i]);
            d->left++;
            continue;
        }
        map[i] = m;
        if (m != i) {
#define MV(p) d->p[m] = d->p[i]
#define MVK(p, k) memcpy(&d->p[(size_t)m * (k)], &d->p[(size_t)i * (k)], (k) * sizeof *d->p)
            DEM_FLOE_ARRAYS(MV, MVK)
#undef MV
#undef MVK
        }
        m++;
    }
    /* pair list: drop pairs of gone floes, renumber (monotone: stays sorted) */
    int np = 0;
    for (int p = 0; p < d->np; p++) {
        int a = map[d->pi[p]], b = map[d->pj[p]];
        if (a < 0 || b < 0) continue;
        d->pi[np] = a;
        d->pj[np] = b;
        d->ph[np] = d->ph[p];
        np++;
    }
    d->np = np;
    d->n = m;
    d->need_rebuild = 1;
    d->water_stale = 1;
    free(map);
}

/* ---- snapshot and introspection ------------------------------------------------- */

int dem_capacity(const dem *d)
{
    return d->P.max_floes > d->next_id ? d->P.max_floes : d->next_id;
}

int dem_snapshot(const dem *d, int cap, double *pos, double *quat)
{
    for (int k = 0; k < cap; k++) {
        for (int c = 0; c < 3; c++) pos[3 * k + c] = NAN;
        for (int c = 0; c < 4; c++) quat[4 * k + c] = NAN;
    }
    int m = 0;
    for (int i = 0; i < d->n; i++) {
        int k = d->id[i];
        if (k < 0 || k >= cap) continue;
        pos[3 * k] = d->x[i].x;
        pos[3 * k + 1] = d->x[i].y;
        pos[3 * k + 2] = d->x[i].z;
        quat[4 * k] = d->q[i].w;
        quat[4 * k + 1] = d->q[i].x;
        quat[4 * k + 2] = d->q[i].y;
        quat[4 * k + 3] = d->q[i].z;
        m++;
    }
    return m;
}

void dem_snapshot_dynamics(const dem *d, int cap, double *vel, double *omega, double *fcontact,
                           int *ncontact)
{
    int *slot = malloc(sizeof(int) * ((size_t)d->n + 1));
    for (int k = 0; k < cap; k++) {
        for (int c = 0; c < 3; c++) vel[3 * k + c] = omega[3 * k + c] = fcontact[3 * k + c] = NAN;
        ncontact[k] = 0;
    }
    for (int i = 0; i < d->n; i++) {
        int k = d->id[i];
        if (slot) slot[i] = k >= 0 && k < cap ? k : -1;
        if (k < 0 || k >= cap) continue;
        const ij_vec3 v = d->v[i], w = d->ww[i];
        const ij_vec3 f = d->fk[(size_t)i * DEM_F_NKIND + DEM_F_CONTACTS];
        vel[3 * k] = v.x, vel[3 * k + 1] = v.y, vel[3 * k + 2] = v.z;
        omega[3 * k] = w.x, omega[3 * k + 1] = w.y, omega[3 * k + 2] = w.z;
        fcontact[3 * k] = f.x, fcontact[3 * k + 1] = f.y, fcontact[3 * k + 2] = f.z;
    }
    /* the pairs that touched at their last evaluation, counted at both floes */
    for (int p = 0; slot && p < d->np; p++) {
        if (!(d->ptouch[p] & DEM_PAIR_TOUCH)) continue;
        int a = slot[d->pi[p]], b = slot[d->pj[p]];
        if (a >= 0) ncontact[a]++;
        if (b >= 0) ncontact[b]++;
    }
    free(slot);
}

double dem_time(const dem *d) { return d->t; }
double dem_dt(const dem *d) { return d->dt; }
int dem_nfloes(const dem *d) { return d->n; }
int dem_ncontacts(const dem *d) { return d->ntouch; }
int dem_npairs(const dem *d) { return d->np; }
int dem_barrier_on(const dem *d) { return d->barrier_on; }
int dem_find(const dem *d, int id)
{
    for (int i = 0; i < d->n; i++)
        if (d->id[i] == id) return i;
    return -1;
}
void dem_floe_state(const dem *d, int i, ij_vec3 *x, ij_vec3 *v, ij_quat *q, ij_vec3 *w)
{
    if (x) *x = d->x[i];
    if (v) *v = d->v[i];
    if (q) *q = d->q[i];
    if (w) *w = d->wb[i];
}
void dem_floe_props(const dem *d, int i, double *m, double *V, double *I1, double *I3)
{
    if (m) *m = d->mass[i];
    if (V) *V = d->vol[i];
    if (I1) *I1 = d->i1[i];
    if (I3) *I3 = d->i3[i];
}
ij_vec3 dem_floe_force(const dem *d, int i, int kind) { return d->fk[(size_t)i * DEM_F_NKIND + kind]; }
ij_vec3 dem_floe_fluid_torque(const dem *d, int i) { return d->tf[i]; }
void dem_set_threads(dem *d, int nt) { d->nthreads = nt; }
void dem_hold_floe(dem *d, int i, int hold)
{
    d->held[i] = (unsigned char)((d->held[i] & DEM_ASLEEP) | (hold ? DEM_HELD : 0));
    d->water_stale = 1; /* a held floe's rel changes at its next integration only */
}
void dem_phase_times(const dem *d, double t[5])
{
    for (int k = 0; k < 5; k++) t[k] = d->tph[k];
}
