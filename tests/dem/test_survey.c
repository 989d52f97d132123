/* A surveyed channel (CSV): the defaults that depend on the channel's end
 * (outflow chainage, pack front) come from the built sections, not from the
 * prismatic `channel.length` (which a survey does not have). Regression test:
 * a pack in a surveyed reach keeps its floes; a floe past the end leaves. */
#include <stdio.h>

#include "dem_test_util.h"
#include "ij_test.h"

int main(void)
{
    ij_log_set_level(IJ_LOG_WARN);
    /* a V-shaped surveyed section at chainage 0, 30 and 60 m (the test's own file) */
    FILE *fp = fopen("dem_test_survey.csv", "w");
    if (!fp) return 1;
    fprintf(fp, "chainage,y,z\n");
    for (int s = 0; s < 3; s++)
        for (int k = 0; k < 5; k++) {
            double y = -12 + 6 * k;
            fprintf(fp, "%g,%g,%g\n", 30.0 * s, y, 100.0 + 0.03 * y * y - 0.001 * 30 * s);
        }
    fclose(fp);
    const char *yaml =
        "name: survey\nseed: 4\n"
        "time: {duration: 10, dt_couple: 0.1}\n"
        "channel: {shape: survey, survey: dem_test_survey.csv, spacing: 3, manning_n: 0.03,"
        " profile_points: 9}\n"
        "ice:\n"
        "  pack: {count: 20, x_min: 5}\n"
        "prescribed_flow: {stage: 102.5}\n";
    dem_fixture f;
    if (fixture_open(&f, yaml) != 0) return 1;
    ij_flow_sections fl;
    dem_prescribed_flow(&f.s, &f.ch, &fl);
    dem_set_flow(f.d, &fl);
    IJ_CHECK(dem_prepare(f.d) == 0);
    IJ_CHECK(dem_nfloes(f.d) == 20);
    for (int w = 0; w < 5; w++) dem_advance(f.d, dem_time(f.d) + 0.1);
    /* still water, floes placed inside the reach: nobody leaves */
    IJ_CHECK(dem_nfloes(f.d) == 20);
    IJ_CHECK(dem_get_diag(f.d)->left == 0);
    /* a floe past the default outflow (last section 60 m - 1 m) leaves */
    dem_add_floe(f.d, T1_D, T1_H, v3(59.5, 0, 101.8), v3(0, 0, 0), q4(1, 0, 0, 0), v3(0, 0, 0));
    dem_advance(f.d, dem_time(f.d) + 0.1);
    IJ_CHECK(dem_get_diag(f.d)->left == 1);
    ij_flow_sections_free(&fl);
    fixture_close(&f);
    remove("dem_test_survey.csv");
    return ij_test_finish("dem_survey");
}
