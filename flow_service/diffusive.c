/* A second, simpler flow model: the diffusive-wave approximation (local and
 * convective acceleration dropped from the momentum equation, so
 * dH/dx = -Sf), same section hydraulics, same storage, same conservative
 * continuity. Both equations are fully implicit (backward Euler: the system
 * is parabolic and needs an L-stable scheme; pm_core.c explains why), so it
 * is first order in time whatever flow.theta says. Useful as a cheaper,
 * more robust model for slow floods and as the second member of the
 * conformance suite. Not valid for fast waves (no dynamic wave celerity). */
#include "pm_core.h"

static int df_create(const ij_scene *s, const ij_channel *ch, void **m)
{
    flow_pm *pm;
    int rc = flow_pm_create(s, ch, 0.0, &pm);
    *m = pm;
    return rc;
}
static int df_init(void *m, double t0, const ij_ice_sections *ice) { return flow_pm_init(m, t0, ice); }
static int df_set_ice(void *m, const ij_ice_sections *ice) { return flow_pm_set_ice(m, ice); }
static int df_step(void *m, double t, double dt) { return flow_pm_step(m, t, dt); }
static int df_state(const void *m, ij_flow_sections *o) { return flow_pm_state(m, o); }
static int df_totals(const void *m, flow_totals *o) { return flow_pm_totals(m, o); }
static int df_diag(const void *m, flow_diag *o) { return flow_pm_diag(m, o); }
static const char *df_message(const void *m) { return flow_pm_message(m); }
static void df_destroy(void *m) { flow_pm_destroy(m); }

const flow_model_ops flow_diffusive_ops = {
    .name = "diffusive",
    .summary = "diffusive wave (no inertia terms), implicit, Newton + KLU",
    .create = df_create,
    .init = df_init,
    .set_ice = df_set_ice,
    .step = df_step,
    .state = df_state,
    .totals = df_totals,
    .diag = df_diag,
    .message = df_message,
    .destroy = df_destroy,
};
