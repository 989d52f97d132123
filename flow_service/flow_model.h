/* The flow-model interface: every hydraulic model is an ops table chosen by
 * name (flow_models.c holds the registry; a new model is one file plus one
 * line there). Callers (the standalone driver, coupled.c, the tests) use only
 * this header and common/ij_state.h.
 *
 * Call sequence, one coupling window after another:
 *
 *     const flow_model_ops *ops = flow_model_find(name);
 *     void *m; ops->create(scene, channel, &m);    // channel must outlive m
 *     ops->init(m, t0, &ice);                      // steady state for this ice
 *     loop: ops->set_ice(m, &ice_at_t_plus_dt);    // ice at the END of the step
 *           ops->step(m, t, dt);                   // advance [t, t+dt]
 *           ops->state(m, &flow_out);              // what the DEM needs
 *     ops->destroy(m);
 *
 * Ice semantics (ij_ice_sections, common/ij_state.h): bottom/top are the ice
 * elevations, porosity e, velocity the ice speed, drag the force of the ice on
 * the water (N per section, +x downstream). Where top <= bottom + 1e-6 m there
 * is no ice. With flow.floating_ice (default) ice whose bottom is above the
 * bed floats: it is placed in hydrostatic equilibrium on the model's stage
 * (draft rho_i/rho_w of its thickness top - bottom) and moves with the stage
 * inside a step, so it does not matter on which stage the DEM positioned it
 * (jacobi lags by a window). Grounded ice (bottom at or below the bed) stays
 * put. Before init, state() returns an open-water normal-depth guess; for ice
 * prescribed relative to the water, flow_init_prescribed (prescribed_ice.h)
 * repeats init until the placement is consistent.
 * The ice set by set_ice applies at t+dt; the storage at t uses the ice of the
 * previous step, so the water volume is conserved exactly while ice arrives.
 * The composite roughness applies where the ice is slower than the water; the
 * switch is a smooth function of Q/Aw - ice velocity inside the Newton solve.
 *
 * Return codes (CVODE style): 0 ok; > 0 recoverable failure (Newton did not
 * converge, a section ran dry or the matrix was singular even after halving
 * the step flow.newton.max_halvings times; step() leaves the model at t, so
 * the caller may retry with shorter steps or other input); < 0 fatal (bad
 * input, NaN). Every failure prints what failed, where (section, chainage),
 * when (time) and what to change with ij_error and keeps the text for
 * ops->message(). */
#ifndef FLOW_MODEL_H
#define FLOW_MODEL_H

#include "ij_channel.h"
#include "ij_ckpt.h"
#include "ij_scene.h"
#include "ij_state.h"

/* Balances, for the conservation tests and the coupling's books. */
typedef struct {
    double time;          /* s, model time */
    double water_volume;  /* m^3, sum over reaches of dx (Aw_i + Aw_i+1)/2 */
    double inflow;        /* m^3, time integral of Q upstream since init (theta rule) */
    double outflow;       /* m^3, same at the downstream end */
    double momentum;      /* kg m/s, rho_w sum over reaches of dx (Q_i + Q_i+1)/2 */
    long steps;           /* accepted (sub)steps */
    long newton_iters;    /* Newton iterations over all steps */
    long halvings;        /* step halvings after Newton failures */
} flow_totals;

/* Optional per-section diagnostics (arrays of n, caller-allocated; any may be NULL). */
typedef struct {
    double *water_area;   /* m^2, Aw: water in the section (open + under ice + voids) */
    double *seepage_q;    /* m^3/s, discharge through the ice voids (Q Ks / K) */
    double *conveyance;   /* m^3/s, K total */
    double *friction_slope; /* m/m, Q|Q|/K^2 */
    double *ice_bottom;   /* m, ice bottom at the current stage (no ice: stage) */
    double *ice_top;      /* m */
} flow_diag;

typedef struct flow_model_ops {
    const char *name;
    const char *summary;
    /* 0: the model solves the full equations. > 0: an approximation of them
     * (the diffusive wave), whose stage is within this fraction of the
     * depth wherever it answers (it stops where its own estimate of the
     * error is larger); a comparison with an exact answer allows it that. */
    double stage_accuracy;
    /* Build from the scene's flow section; ch is kept by pointer. */
    int (*create)(const ij_scene *s, const ij_channel *ch, void **model);
    /* Steady state at time t0 for the given ice (NULL: no ice). */
    int (*init)(void *model, double t0, const ij_ice_sections *ice);
    /* Ice at the end of the next step (NULL: no ice). */
    int (*set_ice)(void *model, const ij_ice_sections *ice);
    /* Advance from t (must equal the model time) to t + dt. */
    int (*step)(void *model, double t, double dt);
    /* Flow -> DEM state at the model time (out allocated with n sections). */
    int (*state)(const void *model, ij_flow_sections *out);
    int (*totals)(const void *model, flow_totals *out);
    /* Optional (NULL allowed). */
    int (*diag)(const void *model, flow_diag *out);
    const char *(*message)(const void *model);
    void (*destroy)(void *model);
    /* Optional: checkpoint and restart (docs/outputs.md, "Checkpoints"). save
     * writes everything a later step reads that earlier steps wrote, between
     * steps; load, into a model just created from the same scene (instead of
     * init), makes it the model that saved, so that its next steps give the
     * same bits. A model without them refuses a scene with
     * checkpoint section and a restart (flow_service/coupled.c). */
    int (*save)(const void *model, ij_ckpt *c);
    int (*load)(void *model, ij_ckpt *c);
} flow_model_ops;

/* The implicit coupling's rollback of a window (flow_models.c): the model's
 * state into an in-memory file (ij_ckpt_mem) at the window's start, and a
 * model made from it again (*m destroyed, created from the scene, loaded):
 * its next steps give the bits the saved model's would. A model without
 * save/load cannot: flow_model_snapshot returns NULL after a message naming
 * it. */
ij_ckpt *flow_model_snapshot(const flow_model_ops *ops, const void *m);
int flow_model_rollback(const flow_model_ops *ops, const ij_scene *s, const ij_channel *ch,
                        void **m, ij_ckpt *c);

/* Registry (flow_models.c). */
const flow_model_ops *flow_model_find(const char *name);
int flow_model_count(void);
const flow_model_ops *flow_model_get(int k);

#endif
