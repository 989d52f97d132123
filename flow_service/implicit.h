/* The flow side of the implicit coupling (coupling.scheme implicit;
 * docs/model.md, "Implicit coupling"; docs/protocol.md, "Implicit windows").
 *
 * Window k is the fixed point x = H(x) of the water the DEM advances the
 * window with: x, the interface values, are five per-section quantities of
 * a flow state (stage, velocity, porous_force, shear_force, slope: what the
 * DEM reads); H(x) is the flow's state at t_k+1 after the window advanced
 * with the ice the DEM computed under x. Iteration 0 takes x = F(k), the
 * state at t_k (so its ice is the gauss-seidel scheme's). The flow decides:
 * the residual of iteration j is
 *     R_j = max over the quantities q of rms_i(H(x)_q,i - x_q,i) / s_q,
 * with the scales s_q fixed at iteration 0 of the window from its H(x_0):
 *     s_stage = max(rms(H - z_bed), 0.01 m)        (the depth)
 *     s_velocity = max(rms(U), 0.01 m/s)
 *     s_porous = max(rms(porous_force), 1 N/m^3)
 *     s_shear = max(rms(shear_force), 0.1 N/m^3)
 *     s_slope = max(rms(slope), 1e-5)
 * (the floors keep a quantity that is nearly zero everywhere from asking
 * for digits it does not have); R_j <= coupling.implicit.tolerance accepts
 * x_j, else IQN-ILS (common/ij_iqn.h, weights 1/s_q) gives x_j+1. */
#ifndef FLOW_IMPLICIT_H
#define FLOW_IMPLICIT_H

#include "ij_channel.h"
#include "ij_ckpt.h"
#include "ij_scene.h"
#include "ij_state.h"

enum { FLOW_IMPLICIT_NQ = 5 };
extern const char *const flow_implicit_names[FLOW_IMPLICIT_NQ];

typedef struct flow_implicit flow_implicit;

flow_implicit *flow_implicit_create(const ij_scene *s, const ij_channel *ch);
void flow_implicit_free(flow_implicit *fi);

/* Window k starts: x_0 = the interface values of F(k). */
void flow_implicit_start(flow_implicit *fi, const ij_flow_sections *fk);
/* The water the DEM advances iteration 0 with is F(k) itself; for j > 0 it
 * is `water` after flow_implicit_evaluate answered 1. */

/* Evaluation j: out = H(x_j), the model's state at t_k+1. Sets the residual
 * R_j, the section and quantity where the scaled residual is largest; returns
 * 0 when x_j is accepted, 1 when `water` (all six fields: the IQN-ILS update
 * of the five, discharge from out) holds x_j+1 for the next iteration. */
int flow_implicit_evaluate(flow_implicit *fi, const ij_flow_sections *out, ij_flow_sections *water,
                           double *residual, int *worst_section, int *worst_quantity);

/* The IQN-ILS columns kept for the next windows (coupling.implicit.reuse),
 * in a checkpoint and back, so a restart goes on with the same iterates. */
int flow_implicit_save(const flow_implicit *fi, ij_ckpt *c);
int flow_implicit_load(flow_implicit *fi, ij_ckpt *c);

#endif
