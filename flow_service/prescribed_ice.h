/* Ice prescribed by the scene's flow.ice section, for standalone runs and
 * tests (docs/scene-flow.md): none, a floating cover of given thickness and
 * porosity over a chainage extent, or a jam given as a table of bottom, top
 * and porosity along the chainage. The pattern moves downstream at
 * flow.ice.velocity, so ice can enter and leave the reach. */
#ifndef FLOW_PRESCRIBED_ICE_H
#define FLOW_PRESCRIBED_ICE_H

#include "ij_channel.h"
#include "ij_scene.h"
#include "ij_state.h"

/* Fill `out` (n sections) with the ice at time t. A floating cover is placed
 * on `stage` (m, [n]): bottom = H - (rho_i/rho_w) T, top = bottom + T, with T
 * scaled by the fraction of the section [x - dx/2, x + dx/2] it covers. */
void flow_prescribed_ice(const ij_scene *s, const ij_channel *ch, const double *stage, double t,
                         ij_ice_sections *out);


#include "flow_model.h"

/* Initial steady state with the prescribed ice: floating ice is placed on
 * the stage, and the stage depends on the ice, so place the ice on the
 * model's present stage, init, and repeat until the placement (draft, and
 * floating or grounded) stops changing (at most 6 passes). On return `ice`
 * and `fl` hold the initial ice and flow state. */
int flow_init_prescribed(const flow_model_ops *ops, void *m, const ij_scene *s,
                         const ij_channel *ch, double t0, ij_ice_sections *ice,
                         ij_flow_sections *fl);

#endif
