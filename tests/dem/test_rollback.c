/* The implicit coupling's rollback of a window, in one process: the DEM
 * (dem_checkpoint_save into ij_ckpt_mem, dem_checkpoint_restore) and the
 * flow models (flow_model_snapshot, flow_model_rollback).
 *
 * 200 floes jamming at 5 piers (tests/coupling/jam_short.yaml's reach, the
 * fv model) run coupled window by window (gauss-seidel: the DEM with F(k),
 * the flow with I(k)). A reference run goes straight through 14 windows. A
 * second run, at window 8 (floes in contact: checked), saves both states,
 * advances the window with wrong interface values (the DEM with the water
 * 5 % faster and 2 cm higher, the flow with twice the ice drag), which must
 * change what comes out (checked: else the test could not fail), rolls both
 * back, redoes the window with the right values and goes on. Every window
 * of the two runs must give the same bits: the ice and flow states, the
 * floes' positions, orientations, velocities and contact forces, the DEM's
 * energies and forces, the flow's totals. A state the rollback forgets
 * (contact springs, the random stream, counters, the energy books, the
 * flow's fluxes) shows as a difference in the window redone or a later one.
 * The same with the four-point model (preissmann). A model without
 * save/load is refused naming it. */
#include <string.h>

#include "dem_checkpoint.h"
#include "dem_test_util.h"
#include "flow_model.h"
#include "ij_ckpt.h"
#include "ij_scene.h"

#define YAML                                                                                     \
    "name: rollback\nseed: 5\ntime: {duration: 2, dt_couple: 0.1}\n"                            \
    "channel: {shape: rectangular, length: 120, spacing: 3.0, slope: 0.001, z_downstream: 100.0, " \
    "manning_n: 0.03, bottom_width: 20.0, bank_height: 4.0}\n"                                   \
    "flow: {model: %s, upstream: {hydrograph: [[0, 25]]}, downstream: {type: normal_depth}}\n"   \
    "ice: {floe: {diameter: 2.6, thickness: 0.6}, pack: {count: 200, x_min: 55, x_max: 90}, "   \
    "numerics: {dt: 0.002}}\n"                                                                   \
    "structure: {pier_row: {count: 5, chainage: 100, spacing: 4.0, diameter: 1.5}}\n"

enum { NWIN = 14, KROLL = 8 };

typedef struct {
    ij_scene s;
    ij_channel ch;
    dem *d;
    const flow_model_ops *ops;
    void *m;
    ij_ice_sections ice;
    ij_flow_sections fl;
} pair;

static int pair_open(pair *p, const char *model)
{
    memset(p, 0, sizeof *p);
    char text[2048];
    snprintf(text, sizeof text, YAML, model);
    if (ij_scene_load_string(&p->s, "rollback.yaml", text, ".") || ij_channel_build(&p->s, &p->ch))
        return -1;
    p->d = dem_create(&p->s, &p->ch);
    p->ops = flow_model_find(model);
    if (!p->d || !p->ops || ij_ice_sections_alloc(&p->ice, p->ch.n) ||
        ij_flow_sections_alloc(&p->fl, p->ch.n) || p->ops->create(&p->s, &p->ch, &p->m))
        return -1;
    /* as the services start: open water, the pack on it, the water under the pack */
    if (p->ops->init(p->m, 0, NULL) || p->ops->state(p->m, &p->fl) || dem_set_flow(p->d, &p->fl) ||
        dem_prepare(p->d) || dem_get_ice(p->d, &p->ice))
        return -1;
    for (int i = 0; i < p->ch.n; i++) p->ice.drag[i] = 0;
    return p->ops->init(p->m, 0, &p->ice) || p->ops->state(p->m, &p->fl);
}

static void pair_close(pair *p)
{
    if (p->m) p->ops->destroy(p->m);
    dem_free(p->d);
    ij_ice_sections_free(&p->ice);
    ij_flow_sections_free(&p->fl);
    ij_channel_free(&p->ch);
    ij_scene_free(&p->s);
}

/* Window k: the DEM with the water `w`, the flow with the ice the DEM gives
 * (its drag times drag_factor); the new flow state into p->fl. */
static int window(pair *p, int k, const ij_flow_sections *w, double drag_factor)
{
    const double dtc = p->s.dt_couple;
    if (dem_set_flow(p->d, w) || dem_advance(p->d, (k + 1) * dtc) || dem_get_ice(p->d, &p->ice))
        return -1;
    for (int i = 0; i < p->ch.n; i++) p->ice.drag[i] *= drag_factor;
    if (p->ops->set_ice(p->m, &p->ice) || p->ops->step(p->m, k * dtc, dtc)) return -1;
    for (int i = 0; i < p->ch.n; i++) p->ice.drag[i] /= drag_factor;
    return p->ops->state(p->m, &p->fl);
}

/* FNV-1a of everything a window gives. */
static uint64_t window_hash(pair *p)
{
    uint64_t h = IJ_FNV_OFFSET;
    const int n = p->ch.n;
    double *f[IJ_ICE_NFIELDS];
    ij_ice_sections_fields(&p->ice, f);
    for (int k = 0; k < IJ_ICE_NFIELDS; k++) h = ij_fnv1a(h, f[k], sizeof(double) * n);
    const double *g[6] = {p->fl.stage, p->fl.discharge, p->fl.velocity, p->fl.porous_force,
                          p->fl.shear_force, p->fl.slope};
    for (int k = 0; k < 6; k++) h = ij_fnv1a(h, g[k], sizeof(double) * n);
    const int cap = dem_capacity(p->d);
    double *a = malloc(sizeof(double) * 16 * (size_t)cap);
    int *nc = malloc(sizeof(int) * (size_t)cap);
    if (!a || !nc) {
        free(a);
        free(nc);
        return 0;
    }
    dem_snapshot(p->d, cap, a, a + 3 * cap);
    dem_snapshot_dynamics(p->d, cap, a + 7 * cap, a + 10 * cap, a + 13 * cap, nc);
    h = ij_fnv1a(h, a, sizeof(double) * 16 * (size_t)cap);
    h = ij_fnv1a(h, nc, sizeof(int) * (size_t)cap);
    free(a);
    free(nc);
    const dem_diag *dg = dem_get_diag(p->d);
    h = ij_fnv1a(h, dg->force, sizeof dg->force);
    h = ij_fnv1a(h, &dg->energy, sizeof dg->energy);
    flow_totals t;
    p->ops->totals(p->m, &t);
    return ij_fnv1a(h, &t, sizeof t);
}

static void run_model(const char *model)
{
    pair ref, run;
    uint64_t href[NWIN], hrun[NWIN];
    IJ_CHECK(pair_open(&ref, model) == 0);
    IJ_CHECK(pair_open(&run, model) == 0);
    ij_flow_sections w, wrong;
    IJ_CHECK(ij_flow_sections_alloc(&w, ref.ch.n) == 0 && ij_flow_sections_alloc(&wrong, ref.ch.n) == 0);
    const size_t fb = sizeof(double) * (size_t)ref.ch.n;
    for (int k = 0; k < NWIN && !ij_test_failures; k++) {
        IJ_CHECK(window(&ref, k, &ref.fl, 1.0) == 0);
        href[k] = window_hash(&ref);
    }
    int contacts = 0;
    uint64_t hwrong = 0;
    for (int k = 0; k < NWIN && !ij_test_failures; k++) {
        if (k == KROLL) {
            contacts = dem_ncontacts(run.d);
            ij_ckpt *cd = ij_ckpt_mem("dem"), *cf = flow_model_snapshot(run.ops, run.m);
            IJ_CHECK(cd && cf && dem_checkpoint_save(run.d, cd) == 0);
            /* the right interface values (F(k)), kept, and wrong ones */
            memcpy(w.stage, run.fl.stage, fb);
            memcpy(w.discharge, run.fl.discharge, fb);
            memcpy(w.velocity, run.fl.velocity, fb);
            memcpy(w.porous_force, run.fl.porous_force, fb);
            memcpy(w.shear_force, run.fl.shear_force, fb);
            memcpy(w.slope, run.fl.slope, fb);
            memcpy(wrong.discharge, w.discharge, fb);
            memcpy(wrong.porous_force, w.porous_force, fb);
            memcpy(wrong.shear_force, w.shear_force, fb);
            memcpy(wrong.slope, w.slope, fb);
            for (int i = 0; i < run.ch.n; i++) {
                wrong.stage[i] = w.stage[i] + 0.02;
                wrong.velocity[i] = 1.05 * w.velocity[i];
            }
            IJ_CHECK(window(&run, k, &wrong, 2.0) == 0);
            hwrong = window_hash(&run);
            dem *d2 = cd ? dem_checkpoint_restore(&run.s, &run.ch, cd) : NULL;
            IJ_CHECK(d2 != NULL);
            if (d2) {
                dem_free(run.d);
                run.d = d2;
            }
            IJ_CHECK(cf && flow_model_rollback(run.ops, &run.s, &run.ch, &run.m, cf) == 0);
            ij_ckpt_close(cd);
            ij_ckpt_close(cf);
            IJ_CHECK(window(&run, k, &w, 1.0) == 0);
        } else {
            IJ_CHECK(window(&run, k, &run.fl, 1.0) == 0);
        }
        hrun[k] = window_hash(&run);
    }
    printf("%s: rollback at window %d (t = %g s, %d floe-floe contacts): the window with wrong "
           "interface values %s the reference; windows identical to the reference:",
           model, KROLL, KROLL * ref.s.dt_couple, contacts, hwrong != href[KROLL] ? "differs from" : "EQUALS");
    int same = 0;
    for (int k = 0; k < NWIN; k++) {
        printf(" %d%s", k, hrun[k] == href[k] ? "" : "(DIFFERS)");
        same += hrun[k] == href[k];
    }
    printf("\n");
    IJ_CHECK(contacts > 0);
    IJ_CHECK(hwrong != href[KROLL]);
    IJ_CHECK(same == NWIN);
    ij_flow_sections_free(&w);
    ij_flow_sections_free(&wrong);
    pair_close(&ref);
    pair_close(&run);
}

int main(void)
{
    ij_log_set_level(IJ_LOG_WARN);
    run_model("fv");
    run_model("preissmann");
    /* a model that cannot save its state is refused, naming it */
    flow_model_ops nosave = *flow_model_find("fv");
    nosave.name = "nosave";
    nosave.save = NULL;
    IJ_CHECK(flow_model_snapshot(&nosave, NULL) == NULL);
    IJ_CHECK(strstr(ij_log_last_error(), "'nosave'") != NULL);
    return ij_test_finish("dem.rollback");
}
