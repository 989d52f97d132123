/* The scene's `flow` section (parsed in scene_flow.c). Owned by the flow service.
 * docs/scene-flow.md documents every key, its unit, default and range. */
#ifndef IJ_SCENE_FLOW_H
#define IJ_SCENE_FLOW_H

enum { IJ_FLOW_DOWN_NORMAL = 0, IJ_FLOW_DOWN_STAGE = 1 };
enum { IJ_FLOW_ICE_NONE = 0, IJ_FLOW_ICE_COVER = 1, IJ_FLOW_ICE_JAM = 2 };

typedef struct {
    int present;          /* a `flow` section exists */
    char model[64];       /* flow model name, "preissmann" by default */

    /* numerics */
    double theta;         /* Preissmann weight, 0.5..1 */
    double dt;            /* s, flow step (divides time.dt_couple) */
    double newton_tol;    /* m (stage) and relative (discharge) Newton correction */
    int newton_max_iter;
    int newton_max_halvings;

    /* upstream: discharge table [t, Q] rows (one row = constant) */
    int up_n;
    double *up_table;     /* s, m^3/s */

    /* downstream */
    int down_type;        /* IJ_FLOW_DOWN_* */
    double down_slope;    /* m/m, energy slope for normal depth (default channel slope) */
    int down_n;
    double *down_table;   /* [t, H] rows, s, m */

    /* physics */
    double gravity;       /* m/s^2 */
    double rho_w, rho_i;  /* kg/m^3 */
    double ice_n;         /* Manning n of the ice underside, s m^-1/3 */
    double k_p;           /* porous flow coefficient (eq 5), - */
    double d_s;           /* m, 6 V / S of the floes (eq 5) */
    double porosity_max;  /* porosity cap in eq 5 (e^3/(1-e) diverges at 1) */
    double composite_du;  /* m/s, water-ice speed over which the ice friction engages */
    double contact_depth; /* m, ice friction fades in over this immersion */
    int ice_drag_source;  /* add ij_ice_sections.drag to the momentum equation */
    int floating_ice;     /* ice above the bed moves with the stage inside a step */

    /* prescribed ice (standalone runs) */
    int ice_type;         /* IJ_FLOW_ICE_* */
    double ice_velocity;  /* m/s, the prescribed ice pattern moves downstream at this speed */
    double cover_thickness, cover_porosity; /* m, - */
    double cover_coverage;  /* -, fraction of the width the cover spans (its
                               thickness spread over the whole width) */
    double cover_from, cover_to;            /* m, chainage extent at t = 0 */
    int jam_n;
    double *jam_table;    /* rows [x, bottom, top, porosity]; elevations absolute m */
    int jam_relative;     /* bottom/top were given above the local bed (converted on use) */
} ij_flow_scene;

#endif
