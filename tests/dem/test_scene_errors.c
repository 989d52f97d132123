/* Bad scene input is an error that names the key (and the file and line). */
#include <string.h>

#include "dem_test_util.h"
#include "ij_test.h"

static const char *base =
    "name: bad\n"
    "time: {duration: 10, dt_couple: 0.1}\n"
    "channel: {shape: rectangular, length: 40, spacing: 4, slope: 0, z_downstream: 100,"
    " manning_n: 0.03, bottom_width: 40, bank_height: 20}\n";

static void expect_error(const char *extra, const char *key)
{
    char yaml[4096];
    snprintf(yaml, sizeof yaml, "%s%s", base, extra);
    ij_scene s;
    int rc = ij_scene_load_string(&s, "bad.yaml", yaml, ".");
    IJ_CHECK(rc != 0);
    int named = strstr(s.cfg.msg, key) != NULL && strstr(s.cfg.msg, "bad.yaml:") != NULL;
    if (!named) fprintf(stderr, "message '%s' does not name '%s'\n", s.cfg.msg, key);
    IJ_CHECK(named);
    ij_scene_free(&s);
}

int main(void)
{
    ij_log_set_level(-1);
    expect_error("ice: {contact: {kn: -5}}\n", "ice.contact.kn");
    expect_error("ice: {contact: {law: hooke}}\n", "ice.contact.law"); /* not in the table of laws */
    expect_error("ice: {contact: {law: hertz_mindlin, poisson_ratio: 0.6}}\n", "ice.contact.poisson_ratio");
    expect_error("ice: {floe: {diamter: 2.6}}\n", "diamter");
    expect_error("ice: {floe: {diameter: 0.5, thickness: 0.6}}\n", "thickness");
    expect_error("ice: {numerics: {dt: zero}}\n", "ice.numerics.dt");
    expect_error("ice: {pack: {x_min: 3}}\n", "count");
    expect_error("ice: {}\nstructure: {pier_row: {count: 9, chainage: 20, spacing: 1, diameter: 1.5}}\n",
                 "diameter");
    expect_error("ice: {}\nstructure: {piers: [{chainage: 20, diameter: -1}]}\n", "diameter");
    expect_error("ice: {}\nstructure: {barrier: {remove_at: 5}}\n", "chainage");
    /* the preparation of the pack and the barrier's release */
    expect_error("ice: {pack: {count: 10, prepare: settle}}\n", "ice.pack.prepare");
    expect_error("ice: {pack: {count: 10, prepare: feed}}\n", "ice.pack.prepare");
    expect_error("ice: {pack: {count: 10, prepare: feed, x_min: 3}, feed: {rate: 1}}\n", "ice.pack.x_min");
    expect_error("ice: {}\nstructure: {barrier: {chainage: 20, release: soon}}\n",
                 "structure.barrier.release");
    expect_error("ice: {}\nstructure: {barrier: {chainage: 20, release: clock}}\n",
                 "structure.barrier.release");
    expect_error("ice: {}\nstructure: {barrier: {chainage: 20, release: equilibrium, remove_at: 5}}\n",
                 "structure.barrier.remove_at");
    expect_error("ice: {}\nstructure: {barrier: {chainage: 20, remove_at: 5, max_wait: 9}}\n",
                 "structure.barrier.max_wait");
    expect_error("ice: {}\nstructure: {barrier: {chainage: 20, release: equilibrium, flow_tolerance: 0}}\n",
                 "structure.barrier.flow_tolerance");
    expect_error("ice: {}\nstructure: {barrier: {chainage: 20, release: equilibrium, at_max_wait: go}}\n",
                 "structure.barrier.at_max_wait");
    expect_error("ice: {}\nstructure: {barrier: {chainage: 20, release: equilibrium}}\n"
                 "prescribed_flow: {stage: 101}\n", "structure.barrier.release");
    expect_error("ice: {}\nprescribed_flow: {velocity: 1}\n", "stage");
    expect_error("ice: {}\nprescribed_flow: {table: [[0, 101, 0.5], [0, 101, 0.5]]}\n", "table");
    expect_error("prescribed_flow: {stage: 101}\n", "prescribed_flow");

    /* a time step too large for the stiffness stops dem_create */
    ij_scene s;
    char yaml[4096];
    snprintf(yaml, sizeof yaml, "%sice: {numerics: {dt: 0.05}}\nprescribed_flow: {stage: 101}\n", base);
    IJ_CHECK(ij_scene_load_string(&s, "bad.yaml", yaml, ".") == 0);
    ij_channel ch;
    IJ_CHECK(ij_channel_build(&s, &ch) == 0);
    dem *d = dem_create(&s, &ch);
    IJ_CHECK(d == NULL);
    dem_free(d);
    ij_channel_free(&ch);
    ij_scene_free(&s);
    return ij_test_finish("dem_scene_errors");
}
