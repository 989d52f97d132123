/* icejam DEM: ice floes as disks swept by spheres (paper sections 3-4).
 *
 * One context (`dem`) holds everything; no globals. The coupling code drives it
 * through: dem_set_flow() -> dem_advance(t_end) -> dem_get_ice()/dem_get_diag().
 * The world only changes between steps (feeding, outflow, barrier removal).
 * Units SI. Axes as common/ij_channel.h: x downstream, y left, z up.
 * docs/model.md (part 3) documents every equation. */
#ifndef DEM_H
#define DEM_H

#include "ij_channel.h"
#include "ij_scene.h"
#include "ij_state.h"
#include "ij_vec.h"

typedef struct dem dem;

/* Force kinds acting on the ice mass (diagnostics, window means, N). */
enum {
    DEM_F_PIERS = 0,     /* piers on ice */
    DEM_F_BED,           /* bed triangles and side walls on ice */
    DEM_F_BARRIER,       /* temporary barrier on ice */
    DEM_F_DRAG,          /* water drag, eq 6 */
    DEM_F_POROUS,        /* seepage force (flow's porous_force x submerged volume) */
    DEM_F_PRESSURE,      /* -rho_w g V_sub dH/dx along x */
    DEM_F_BUOYANCY,      /* rho_w g V_sub, up */
    DEM_F_GRAVITY,       /* -m g, up */
    DEM_F_CONTACTS,      /* floe-floe (sums to ~0: internal) */
    DEM_F_NKIND
};
extern const char *const dem_force_names[DEM_F_NKIND];

/* Energies (J), cumulative since the start. */
typedef struct {
    double kinetic, potential, elastic;
    double dissipated_normal, dissipated_friction, fluid_work;
    double inflow, outflow;   /* kinetic+potential brought in by fed floes / carried out */
    double error;             /* relative balance error, see docs/model.md (part 3) */
} dem_energy;

/* Window diagnostics (means over the last completed window). */
typedef struct {
    double t0, t1;                 /* s */
    double force[DEM_F_NKIND][3];  /* N */
    double momentum_rate[3];       /* N, d(momentum of the ice)/dt, outflow counted */
    double residual[3];            /* N, sum of all forces - momentum_rate */
    int npier;
    double *pier_force;            /* [npier*3] N, force of the ice ON each pier */
    double *pier_moment;           /* [npier] N m, overturning moment about the pier base
                                      from the streamwise force: sum F_x (z - z_base) */
    dem_energy energy;
    int nfloes, entered, left;     /* now, total fed/placed, total left */
    double max_overlap;            /* m, largest overlap seen in the window */
} dem_diag;

/* Tests: the bed's sample grid rebuilt with at most g sub-cells a cell
 * (g = 1: each sample searches its cell's list; docs/model.md part 3,
 * "Contacts"). Returns the mean number of triangles a sub-cell lists
 * (over those listing any), -1 without a bed. */
double dem_bed_sample_grid(dem *d, int g);

/* Physics and geometry for dem_create_config (tests, benchmark). */
typedef struct {
    const ij_ice_scene *ice;   /* parameters (required) */
    const double *tri;         /* bed triangles, 9 doubles each (may be NULL) */
    int ntri;
    const ij_channel *ch;      /* for pack/feed placement, side walls, eqs 7-10 (may be NULL) */
    int nsec;                  /* sections of the flow/ice arrays (>= 1) */
    const double *sec_x;       /* [nsec] chainage, increasing */
    int subsections;           /* transverse subsections (eqs 7-10) */
    int mean_surfaces;         /* eq 7 on the floes' mean surfaces (1) or their envelope (0) */
    unsigned long long seed;
    double y_min, y_max;       /* m, side walls when ch == NULL (y_min >= y_max: none) */
    double porous_coef;        /* N s^2/m^5 per m^3 of solid ice, c of the seepage law
                                  (ij_porous_coef; 0: no seepage force) */
    double porosity_max;       /* the seepage law's porosity cap (flow.porosity_max; 0: 0.95) */
} dem_config;

/* Create from the scene + channel (triangles from ij_channel_triangles). NULL
 * after an error message. */
dem *dem_create(const ij_scene *s, const ij_channel *ch);
dem *dem_create_config(const dem_config *cfg);
void dem_free(dem *d);

/* Add one floe (tests, custom set-ups). Diameter d = 2(R1+R2), thickness h = 2 R2.
 * Returns the floe id (>= 0) or -1. Between steps only. */
int dem_add_floe(dem *d, double diameter, double thickness, ij_vec3 x, ij_vec3 v, ij_quat q,
                 ij_vec3 w_body);

/* Set the water for the next window (copied). n must equal the DEM's nsec. */
int dem_set_flow(dem *d, const ij_flow_sections *f);
/* Uniform water everywhere (tests); porous_force is the seepage force on ice
 * at rest, c v_p|v_p| (ij_seepage.h). */
void dem_set_uniform_water(dem *d, double stage, double velocity, double porous_force, double slope);

/* Place the initial pack (needs the flow: call after dem_set_flow). dem_advance
 * calls it when still pending. Returns 0 or -1. */
int dem_prepare(dem *d);

/* The temporary barrier (structure.barrier). dem_remove_barrier takes it away
 * now (between windows; the clock release, remove_at, does the same inside
 * dem_advance) and logs why; dem_barrier_removed_at is the removal time, NaN
 * while it stands or when the scene has none. */
int dem_barrier_standing(const dem *d);
void dem_remove_barrier(dem *d, const char *why);
double dem_barrier_removed_at(const dem *d);
/* Why the barrier went (a DEM_RELEASE_* of dem_release.h; 0 while it stands):
 * recorded by the caller that removed it, kept across checkpoints. */
int dem_barrier_reason(const dem *d);
void dem_set_barrier_reason(dem *d, int reason);

/* Advance to t_end (sub-cycling with the DEM step), accumulating window means.
 * Returns 0, or -1 after a numerical failure was reported (floe, time, remedy). */
int dem_advance(dem *d, double t_end);
/* Single step (tests). */
int dem_step(dem *d);

/* Ice per section (eqs 7-10 on a cloud-in-cell share of each floe, see
 * dem_sections.c) at the end of the last window, with the equivalent layer (top) and
 * the covered fraction; drag is the window mean of the ice on the water (minus
 * the eq 6 drag on the floes). out must be allocated with nsec. */
int dem_get_ice(dem *d, ij_ice_sections *out);
/* Diagnostics of the last window (pointers inside stay owned by d). */
const dem_diag *dem_get_diag(const dem *d);
/* Current energies (also outside windows). */
void dem_energy_now(dem *d, dem_energy *e);

/* Floe snapshot by id slot: pos[cap*3], quat[cap*4] (w,x,y,z); NaN where a slot
 * holds no floe. Returns the number of floes present. */
int dem_snapshot(const dem *d, int cap, double *pos, double *quat);
/* The same slots' velocity vel[cap*3] (m/s, the last half step), world
 * angular velocity omega[cap*3] (rad/s), the sum of the floe-floe contact
 * forces on it at the last step fcontact[cap*3] (N) and the number of its
 * touching contacts ncontact[cap]; NaN (0) in empty slots. */
void dem_snapshot_dynamics(const dem *d, int cap, double *vel, double *omega, double *fcontact,
                           int *ncontact);
int dem_capacity(const dem *d);   /* ids handed out so far + planned (max_floes) */
/* Diameter / thickness (m) of every id slot < cap (NaN beyond the drawn ones);
 * either pointer may be NULL. */
void dem_id_sizes(const dem *d, int cap, double *diameter, double *thickness);

/* The scene's prescribed_flow at the sections of ch, for the standalone and
 * the coupled runs alike (dem_output.c): the table's stage, velocity and
 * seepage force linear in chainage (constant beyond its ends), the discharge
 * U A, the slope by central differences of the sections' stages (one-sided
 * at the channel's ends). dem_prescribed_flow allocates f first. */
void dem_prescribed_flow_at(const ij_scene *s, const ij_channel *ch, ij_flow_sections *f);
int dem_prescribed_flow(const ij_scene *s, const ij_channel *ch, ij_flow_sections *f);

/* Introspection (tests, benchmark). Floe indices (idx) are positions in the
 * arrays and change when the list is rebuilt (floes are kept in spatial order)
 * or floes leave: look them up by id with dem_find() after stepping. */
double dem_time(const dem *d);
double dem_dt(const dem *d);
int dem_nfloes(const dem *d);
int dem_ncontacts(const dem *d);          /* floe-floe pairs touching */
int dem_npairs(const dem *d);             /* pairs in the Verlet list */
int dem_barrier_on(const dem *d);         /* 1 while the temporary barrier stands */
int dem_find(const dem *d, int id);       /* index of floe id, or -1 */
void dem_floe_state(const dem *d, int idx, ij_vec3 *x, ij_vec3 *v, ij_quat *q, ij_vec3 *w_body);
void dem_floe_props(const dem *d, int idx, double *mass, double *volume, double *I1, double *I3);
ij_vec3 dem_floe_force(const dem *d, int idx, int kind); /* last step's force of a kind */
/* Last step's torque of the fluid forces (buoyancy, slope pressure, seepage) about the centre. */
ij_vec3 dem_floe_fluid_torque(const dem *d, int idx);
void dem_set_threads(dem *d, int nthreads);
void dem_hold_floe(dem *d, int idx, int hold);  /* held floes do not move (tests) */
/* Wall-clock seconds spent per phase since creation: list, pairs, floes, integrate, other. */
void dem_phase_times(const dem *d, double t[5]);
/* sleeping floes (ice.numerics.sleep): asleep now; put to sleep and woken since the start */
void dem_sleep_counts(const dem *d, int *asleep, long long *slept, long long *woken);
/* give floe idx the velocity v (m/s), waking it if it sleeps (tests: a floe thrown) */
void dem_throw_floe(dem *d, int idx, ij_vec3 v);

/* Exact shape properties (docs/model.md (part 3)): volume, surface, principal moments
 * of inertia per unit density about the centre (I1 = I2 in-plane, I3 axis). */
double dem_shape_volume(double R1, double R2);
double dem_shape_surface(double R1, double R2);
void dem_shape_inertia(double R1, double R2, double *I1_per_rho, double *I3_per_rho);
/* The largest stable DEM step of a contact mode of mass m_mode whose dashpot
 * is set from the pair mass m_trans, damping ratio zeta (docs/model.md
 * part 3, "Time step"). */
double dem_stable_step(double kn, double zeta, double m_trans, double m_mode);

/* Add to every floe's velocity a perturbation, each component uniform in
 * [-amplitude, amplitude] m/s, drawn from the random stream in floe order (an
 * ensemble's members restarted from one checkpoint with their own seeds);
 * the kinetic energy it adds (J, returned) is booked as energy brought in. */
double dem_perturb_velocities(dem *d, double amplitude);

#endif
