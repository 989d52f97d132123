/* The default flow model: full 1-D Saint-Venant equations (continuity and
 * momentum with local and convective acceleration) on the two-layer section,
 * four-point implicit Preissmann scheme (Cunge et al. 1980, ch. 3), Newton
 * with KLU. The solver is pm_core.c; this file is its ops table. */
#include "pm_core.h"

static int pm_create(const ij_scene *s, const ij_channel *ch, void **m)
{
    flow_pm *pm;
    int rc = flow_pm_create(s, ch, 1.0, &pm);
    *m = pm;
    return rc;
}
static int pm_init(void *m, double t0, const ij_ice_sections *ice) { return flow_pm_init(m, t0, ice); }
static int pm_set_ice(void *m, const ij_ice_sections *ice) { return flow_pm_set_ice(m, ice); }
static int pm_step(void *m, double t, double dt) { return flow_pm_step(m, t, dt); }
static int pm_state(const void *m, ij_flow_sections *o) { return flow_pm_state(m, o); }
static int pm_totals(const void *m, flow_totals *o) { return flow_pm_totals(m, o); }
static int pm_diag(const void *m, flow_diag *o) { return flow_pm_diag(m, o); }
static const char *pm_message(const void *m) { return flow_pm_message(m); }
static void pm_destroy(void *m) { flow_pm_destroy(m); }

const flow_model_ops flow_preissmann_ops = {
    .name = "preissmann",
    .summary = "full Saint-Venant, four-point implicit Preissmann scheme, Newton + KLU",
    .create = pm_create,
    .init = pm_init,
    .set_ice = pm_set_ice,
    .step = pm_step,
    .state = pm_state,
    .totals = pm_totals,
    .diag = pm_diag,
    .message = pm_message,
    .destroy = pm_destroy,
};
