/* Exposure rule (docs/model.md part 3, "Exposure rule"): whether a floe feels
 * water drag must not depend on the Verlet skin or on when the list was last
 * rebuilt. A one-layer pack in a current is run with two skins, 0.002 m and
 * 0.8 m. The pack's lattice puts neighbours 3.0 m apart, inside the shadow
 * distance 1.25 (R_out,i + R_out,j) = 3.25 m of Table 1 floes; a Verlet list
 * reaches R_out,i + R_out,j + skin = 2.602 m with the thin skin and 3.4 m with
 * the thick one, so a rule read off that list would shadow floes in one run
 * and not in the other (an exposure read off the contact list fails here).
 *
 * The floes start at rest in still water; the current is then switched on,
 * so every floe starts with the same relative velocity -U. For the 200 steps
 * of the run no two floes touch (0.4 m gaps, no barrier within reach), and
 * the thin-skin list is rebuilt many times (the fastest floe drifts ~30 mm,
 * skin/2 = 1 mm), each time with its own renumbering. With
 * no contacts, nothing a floe computes depends on the order of the floes,
 * so the two runs must agree BIT FOR BIT: the drag of every floe (zero
 * when shadowed) at every checkpoint. (Once floes touch, a renumbering
 * changes the order in which a floe's contact forces are summed and which
 * floe of a pair is "a" in dem_pair_contact, and the runs then drift apart
 * from round-off upwards; that is why the comparison is made before any
 * contact.) */
#include <string.h>

#include "dem_test_util.h"
#include "ij_test.h"

#define YAML_FMT \
    "name: exposure\nseed: 3\n"                                                                 \
    "time: {duration: 20, dt_couple: 0.1}\n" \
    "channel: {shape: trapezoidal, length: 120, spacing: 3, slope: 0.001, z_downstream: 100," \
    " manning_n: 0.03, bottom_width: 20, side_slope: 2, bank_height: 4}\n" \
    "ice:\n" \
    "  floe: {diameter: 2.6, thickness: 0.6}\n" \
    "  pack: {count: 110, x_min: 20, x_max: 75, gap: 0.4, margin: 0.3}\n" \
    "  numerics: {skin: %s, threads: 1}\n" \
    "prescribed_flow: {stage: 101.3, velocity: 0.8, porous_force: 20}\n"

#define CAP 110
#define NCHK 10 /* checkpoints, every 20 steps */

typedef struct {
    double drag[NCHK][CAP][3];
    int exposed[NCHK];
    int contacts;   /* largest number of touching pairs seen */
    double moved;   /* largest displacement of a floe over the run, m */
} result;

static void run(const char *skin, result *r)
{
    char yaml[2048];
    snprintf(yaml, sizeof yaml, YAML_FMT, skin);
    dem_fixture f;
    if (fixture_open(&f, yaml) != 0) exit(1);
    dem_set_uniform_water(f.d, 101.3, 0.0, 0.0, 0.0);
    if (dem_prepare(f.d) != 0) exit(1);
    ij_flow_sections fl;
    dem_prescribed_flow(&f.s, &f.ch, &fl);
    dem_set_flow(f.d, &fl);
    static double x0[CAP * 3], q0[CAP * 4], x1[CAP * 3], q1[CAP * 4];
    dem_snapshot(f.d, CAP, x0, q0);
    r->contacts = 0;
    for (int c = 0; c < NCHK; c++) {
        for (int s = 0; s < 20; s++) {
            if (dem_step(f.d) != 0) exit(1);
            if (dem_ncontacts(f.d) > r->contacts) r->contacts = dem_ncontacts(f.d);
        }
        r->exposed[c] = 0;
        for (int id = 0; id < CAP; id++) {
            int i = dem_find(f.d, id);
            ij_vec3 F = i >= 0 ? dem_floe_force(f.d, i, DEM_F_DRAG) : v3(NAN, NAN, NAN);
            r->drag[c][id][0] = F.x, r->drag[c][id][1] = F.y, r->drag[c][id][2] = F.z;
            if (F.x != 0 || F.y != 0 || F.z != 0) r->exposed[c]++;
        }
    }
    dem_snapshot(f.d, CAP, x1, q1);
    r->moved = 0;
    for (int k = 0; k < CAP; k++) {
        double dx = x1[3 * k] - x0[3 * k], dy = x1[3 * k + 1] - x0[3 * k + 1], dz = x1[3 * k + 2] - x0[3 * k + 2];
        double m = sqrt(dx * dx + dy * dy + dz * dz);
        if (m > r->moved) r->moved = m;
    }
    printf("skin %s m: %d floes, %d listed pairs; exposed at the checkpoints:", skin, dem_nfloes(f.d),
           dem_npairs(f.d));
    for (int c = 0; c < NCHK; c++) printf(" %d", r->exposed[c]);
    printf("; largest move %.3f m, contacts %d\n", r->moved, r->contacts);
    ij_flow_sections_free(&fl);
    fixture_close(&f);
}

int main(void)
{
    ij_log_set_level(IJ_LOG_WARN);
    static result a, b;
    run("0.002", &a);
    run("0.8", &b);
    /* the case is what it should be: no contacts, the thin list rebuilt
     * (moves far beyond skin/2), some floes shadowed and some exposed */
    IJ_CHECK(a.contacts == 0 && b.contacts == 0);
    IJ_CHECK(a.moved > 10 * 0.001);
    IJ_CHECK(a.exposed[0] > 0 && a.exposed[0] < CAP);
    IJ_CHECK(a.exposed[NCHK - 1] > 0 && a.exposed[NCHK - 1] < CAP);
    /* bit for bit, every floe at every checkpoint */
    int nbad = 0;
    for (int c = 0; c < NCHK; c++)
        for (int id = 0; id < CAP; id++)
            if (memcmp(a.drag[c][id], b.drag[c][id], 3 * sizeof(double)) != 0) nbad++;
    printf("floe drags that differ between the skins: %d of %d\n", nbad, NCHK * CAP);
    IJ_CHECK(nbad == 0);
    IJ_CHECK(memcmp(a.exposed, b.exposed, sizeof a.exposed) == 0);
    return ij_test_finish("dem_exposure");
}
