/* Per-section state exchanged between the ice (DEM) and the water (flow model)
 * every coupling window: the arrays the LCM messages carry, and what the
 * standalone modes prescribe from the scene. All arrays have n = number of
 * sections; index i is the section at chainage x_i. Forces are along x
 * (downstream positive), SI units. See docs/protocol.md. */
#ifndef IJ_STATE_H
#define IJ_STATE_H

/* DEM -> flow: the ice in each section (eqs 7-10), averaged over the window. */
typedef struct {
    int n;
    double *bottom;    /* m, ice bottom elevation ibp_i (eq 10); = top where no ice */
    double *top;       /* m, mean top of the ice mass */
    double *porosity;  /* -, e_i (eq 9), 0..1 */
    double *volume;    /* m^3, solid ice volume V_i whose centres lie in section i (eq 8) */
    double *velocity;  /* m/s, mean ice velocity along x, volume weighted */
    double *drag;      /* N, water drag of the floes of section i on the water, along x
                          (minus the drag the water exerts on the ice), window mean */
} ij_ice_sections;

/* flow -> DEM: the water in each section at the end of the window. */
typedef struct {
    int n;
    double *stage;        /* m, water surface elevation H */
    double *discharge;    /* m^3/s, total discharge Q */
    double *velocity;     /* m/s, mean velocity of the flow under the ice (open water: Q/A) */
    double *porous_force; /* N/m^3 of solid ice, seepage force on the ice mass along x */
    double *slope;        /* m/m, water-surface slope dH/dx */
} ij_flow_sections;

int ij_ice_sections_alloc(ij_ice_sections *s, int n);
void ij_ice_sections_free(ij_ice_sections *s);
int ij_flow_sections_alloc(ij_flow_sections *s, int n);
void ij_flow_sections_free(ij_flow_sections *s);

#endif
