/* The scene's `ice`, `structure` and `prescribed_flow` sections (scene_ice.c).
 * Owned by the DEM service; every key and unit is in docs/scene-ice.md. */
#ifndef IJ_SCENE_ICE_H
#define IJ_SCENE_ICE_H

/* ice.contact.law: the contact force law (names in ij_contact_law_names) */
enum { IJ_LAW_LINEAR = 0, IJ_LAW_HERTZ_MINDLIN = 1 };
extern const char *const ij_contact_law_names[];

typedef struct {
    double chainage;      /* m, axis position along x */
    double y;             /* m, axis position across (left positive) */
    double diameter;      /* m */
    double height;        /* m, above the bed under the axis */
} ij_pier;

/* ice.pack.prepare: the initial velocity of the placed pack, or the pack fed */
enum { IJ_PACK_DRIFT = 0, IJ_PACK_REST = 1, IJ_PACK_FEED = 2 };
/* Columns of an ice.pack.file row (docs/scene-ice.md): position x y z (m; z
 * NaN: floating), orientation quaternion qw qx qy qz, velocity vx vy vz
 * (m/s), angular velocity wx wy wz (rad/s, world axes), diameter and
 * thickness (m). */
enum { IJ_PACK_X, IJ_PACK_Y, IJ_PACK_Z, IJ_PACK_QW, IJ_PACK_QX, IJ_PACK_QY, IJ_PACK_QZ,
       IJ_PACK_VX, IJ_PACK_VY, IJ_PACK_VZ, IJ_PACK_WX, IJ_PACK_WY, IJ_PACK_WZ,
       IJ_PACK_DIAMETER, IJ_PACK_THICKNESS, IJ_PACK_NCOL };
extern const char *const ij_pack_columns[IJ_PACK_NCOL];
/* structure.barrier.release */
enum { IJ_RELEASE_NEVER = 0, IJ_RELEASE_CLOCK = 1, IJ_RELEASE_EQUILIBRIUM = 2 };
/* structure.barrier.at_max_wait */
enum { IJ_AT_MAX_WAIT_STOP = 0, IJ_AT_MAX_WAIT_RELEASE = 1 };

typedef struct {
    int present;          /* an `ice` section exists */

    /* material and fluid */
    double density;       /* kg/m^3, ice (900) */
    double water_density; /* kg/m^3 (1000) */
    double gravity;       /* m/s^2 */

    /* floe size: diameter d = 2(R1+R2), thickness h = 2 R2 */
    double diameter;      /* m, mean */
    double diameter_sd;   /* m, standard deviation (0: all equal) */
    double diameter_min, diameter_max; /* m, truncation of the distribution */
    double thickness;     /* m */
    double thickness_sd;  /* m */

    /* contacts */
    double kn;            /* N/m, normal stiffness */
    double kt_ratio;      /* k_t / k_n */
    double restitution;   /* normal coefficient of restitution, (0, 1] */
    double mu_ice;        /* ice/ice friction */
    double mu_bed;        /* ice/bed friction */
    double mu_pier;       /* ice/pier friction */
    double mu_barrier;    /* ice/barrier friction */
    int contact_law;      /* IJ_LAW_LINEAR | IJ_LAW_HERTZ_MINDLIN (dem_service/dem_law.h) */
    double youngs_modulus; /* E of the ice, Pa (Hertz-Mindlin) */
    double poisson_ratio;  /* nu of the ice (Hertz-Mindlin) */
    double hertz_radius;   /* R of a floe's contact curvature, m (Hertz-Mindlin; 0: diameter / 2) */

    /* water drag (eq 6) and exposure rule */
    double cd_normal, cd_tangential;
    double shadow_angle;      /* deg, half angle of the upstream cone */
    double shadow_distance;   /* x (outer radius_i + outer radius_j) */

    /* heave of a floating floe (dem_fluid.c heave_water) */
    double heave_added_mass;  /* C_a: added mass C_a (4/3) rho_w a^3 */
    double heave_radiation;   /* C_r: radiation damping C_r x the Haskind / Froude-Krylov estimate */

    /* numerics */
    double dt;            /* s, DEM step */
    double dt_fraction;   /* dt must be <= dt_fraction sqrt(m_eff/k_n) */
    double max_overlap;   /* fraction of the thickness that stops the run */
    double skin;          /* m, Verlet list skin */
    int threads;          /* OpenMP threads, 0 = default */
    int buoyancy_azimuth, buoyancy_rim; /* buoyancy quadrature nodes */
    /* sleeping floes (dem_service/dem_sleep.c, docs/scene-ice.md) */
    int sleep;              /* 0: every floe is integrated every step */
    double sleep_velocity;  /* m/s, a floe is still below this speed |v| + |w| R_out */
    double sleep_time;      /* s, ... and sleeps when it and its touching neighbours were
                               still this long */
    double wake_stage;      /* m, a sleeper wakes when the stage at it changes this much */
    double wake_velocity;   /* m/s, ... or the water or pore velocity at it this much */

    /* initial pack */
    int pack_count;       /* floes placed at t = 0 */
    double pack_x_min, pack_x_max; /* m, chainage range of the pack (x_max: front) */
    double pack_gap;      /* m, clearance between placed floes */
    double pack_margin;   /* m, clearance from the banks */
    int pack_prepare;     /* IJ_PACK_*: how the accumulation is prepared */
    /* ice.pack.file: the pack's floes one by one (pack_count rows), else NULL */
    char pack_file[4096]; /* the file, resolved against the scene folder ("" = none) */
    double *pack_floes;   /* [pack_count * IJ_PACK_NCOL], the columns of ij_pack_columns */
    int *pack_lines;      /* [pack_count] line of each floe in the file */

    /* feed at the upstream end */
    double feed_rate;     /* floes/s, 0 = no feed */
    double feed_chainage; /* m */
    double feed_start, feed_end; /* s */
    double feed_velocity; /* m/s, along x, initial velocity of fed floes (<0: water velocity) */

    double outflow_chainage; /* m, floes whose centre passes it leave (counted) */
    int max_floes;        /* snapshot capacity (ids) as given, 0 = pack + expected feed */
    int capacity;         /* the capacity used: max_floes, or the pack and the expected feed */

    /* structure */
    int npiers;
    ij_pier *piers;
    int pier_row;         /* the piers were given as structure.pier_row */
    int has_barrier;
    double barrier_chainage; /* m, plane x = const, ice on the upstream side */
    double barrier_remove;   /* s, removal time (< 0: never) */
    int barrier_release;     /* IJ_RELEASE_*: what removes the barrier */
    double release_flow_tol;   /* |Q_toe - Q_in| <= this x Q_in (equilibrium release) */
    double release_force_tol;  /* barrier force drift over settle_time <= this x its mean */
    double release_settle_time; /* s, window of the force criterion */
    double release_max_wait;   /* s, latest release time (inf: the run's duration) */
    int release_at_max_wait;   /* IJ_AT_MAX_WAIT_*: stop the run or release anyway */

    /* prescribed flow (DEM-only run) */
    int pf_n;             /* table rows (1 = uniform) */
    double *pf_x;         /* m, chainage [pf_n] */
    double *pf_stage;     /* m, water surface elevation [pf_n] */
    double *pf_velocity;  /* m/s [pf_n] */
    double *pf_porous;    /* N/m^3 of solid ice [pf_n] */
} ij_ice_scene;

#endif
