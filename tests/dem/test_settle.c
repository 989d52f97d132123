/* A pack of 300 floes in three layers dropped into shallow still water: the
 * upper layers fall, collide, rest on the lower ones or ground on the bed.
 * Checks: the energy balance (kinetic + potential + elastic = initial + fluid
 * work - dissipation) closes within 1 %, and no floe passes through the bed
 * or leaves the channel (upstream wall, side walls; the downstream end
 * removes floes past 58.5 m, which the balance books as outflow). The
 * contact law from the command line (ice.contact.law; default linear). */
#include <string.h>

#include "dem_test_util.h"
#include "ij_test.h"

static char yaml[2048];
static const char *yaml_head =
    "name: settle\nseed: 7\n"
    "time: {duration: 20, dt_couple: 0.1}\n"
    "channel: {shape: trapezoidal, length: 60, spacing: 3, slope: 0.001, z_downstream: 100,"
    " manning_n: 0.03, bottom_width: 16, side_slope: 2, bank_height: 4}\n"
    "ice:\n"
    "  floe: {diameter: 2.6, thickness: 0.6, diameter_sd: 0.2, diameter_min: 2.0, diameter_max: 3.2}\n"
    "  pack: {count: 300, x_min: 3, x_max: 57, gap: 0.05, margin: 0.3}\n"
    "  outflow_chainage: 58.5\n"
    "  contact: {law: ";
static const char *yaml_tail =
    "}\n"
    "  numerics: {dt: 0.003}\n"
    "prescribed_flow: {stage: 101.2}\n";
/* (Hertz-Mindlin: E = 5 MPa, whose largest overlap in the fall stays
 * below max_overlap, and the step its stable-step check allows) */
static const char *yaml_tail_hertz =
    ", youngs_modulus: 5.0e6}\n"
    "  numerics: {dt: 0.00125}\n"
    "prescribed_flow: {stage: 101.2}\n";

int main(int argc, char **argv)
{
    ij_log_set_level(IJ_LOG_WARN);
    const char *law = argc > 1 ? argv[1] : "linear";
    snprintf(yaml, sizeof yaml, "%s%s%s", yaml_head, law, strcmp(law, "linear") ? yaml_tail_hertz : yaml_tail);
    dem_fixture f;
    if (fixture_open(&f, yaml) != 0) return 1;
    ij_flow_sections fl;
    dem_prescribed_flow(&f.s, &f.ch, &fl);
    dem_set_flow(f.d, &fl);
    if (dem_prepare(f.d) != 0) return 1;
    IJ_CHECK(dem_nfloes(f.d) == 300);
    int fell = 0, out = 0;
    double tmax = 15.0;
    while (dem_time(f.d) < tmax - 1e-9) {
        if (dem_advance(f.d, dem_time(f.d) + 0.1) != 0) return 1;
        for (int i = 0; i < dem_nfloes(f.d); i++) {
            ij_vec3 x;
            ij_quat q;
            dem_floe_state(f.d, i, &x, NULL, &q, NULL);
            double zb = ij_channel_bed_z(&f.ch, x.x, x.y);
            /* the core disk's centre may never be below the bed surface */
            if (x.z < zb) fell++;
            if (x.x < 0 || x.x > 60 || fabs(x.y) > 0.5 * 16 + 2 * 4 + 0.5) out++;
        }
    }
    const dem_diag *g = dem_get_diag(f.d);
    const dem_energy *e = &g->energy;
    printf("after %.0f s: %d contacts, K %.3g J, dissipated normal %.4g J, friction %.4g J, "
           "fluid work %.4g J, energy error %.3e\n", tmax, dem_ncontacts(f.d), e->kinetic,
           e->dissipated_normal, e->dissipated_friction, e->fluid_work, e->error);
    IJ_CHECK(fell == 0);
    IJ_CHECK(out == 0);
    /* the paper reports < 2 %; the brief asks 1 %. The dissipations are
     * positive by construction (dashpot, Coulomb slip). */
    IJ_CHECK(e->error < 0.01);
    IJ_CHECK(e->dissipated_normal > 0);
    IJ_CHECK(e->dissipated_friction > 0);
    IJ_CHECK(dem_ncontacts(f.d) > 100);
    ij_flow_sections_free(&fl);
    fixture_close(&f);
    return ij_test_finish("dem_settle");
}
