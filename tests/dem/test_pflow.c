/* The prescribed flow at the sections (dem_output.c dem_prescribed_flow_at,
 * the one function of the standalone and the coupled runs): the water
 * surface's slope at every section, the two end sections included, against
 * the slope worked out by hand from the table. Sections every 3 m. */
#include "dem_test_util.h"
#include "ij_test.h"

static void check(const char *table, int n_expect, double (*slope)(double x), const char *what)
{
    char yaml[1024];
    snprintf(yaml, sizeof yaml,
             "name: pflow\n"
             "time: {duration: 1, dt_couple: 0.1}\n"
             "channel: {shape: rectangular, length: 300, spacing: 3, slope: 0.001, z_downstream: 100,"
             " manning_n: 0.03, bottom_width: 20, bank_height: 6}\n"
             "ice: {floe: {diameter: 2.6, thickness: 0.6}}\n"
             "prescribed_flow: {table: %s}\n",
             table);
    dem_fixture f;
    if (fixture_open(&f, yaml) != 0) exit(1);
    ij_flow_sections fl;
    IJ_CHECK(dem_prescribed_flow(&f.s, &f.ch, &fl) == 0);
    IJ_CHECK(f.ch.n == n_expect);
    double worst = 0;
    for (int i = 0; i < f.ch.n; i++) {
        const double want = slope(f.ch.x[i]);
        /* stages of ~100 m differenced over 3-6 m: rounding ~1e-14 */
        if (fabs(fl.slope[i] - want) > 1e-12)
            printf("%s: section %d at %g m: slope %.9g, by hand %.9g\n", what, i, f.ch.x[i], fl.slope[i], want);
        IJ_CHECK(fabs(fl.slope[i] - want) <= 1e-12);
        worst = fmax(worst, fabs(fl.slope[i] - want));
    }
    printf("%s: %d sections, largest slope error %.3g\n", what, f.ch.n, worst);
    ij_flow_sections_free(&fl);
    fixture_close(&f);
}

/* two rows, 0.3 m of fall over the 300 m: -0.001 everywhere, the ends too */
static double linear(double x)
{
    (void)x;
    return -0.3 / 300;
}

/* level to 150 m, then 0.3 m of fall to 300 m: 0 upstream, -0.002
 * downstream, at the kink (150 m) the central difference over 147-153 m
 * (-0.006 m / 6 m), at the ends one-sided: 0 at 0 m, -0.002 at 300 m */
static double kinked(double x)
{
    if (x < 149) return 0;
    if (x < 151) return -0.006 / 6;
    return -0.002;
}

/* the table from 30 m to 270 m, constant beyond: 0 outside, -0.3/240
 * inside, at its ends (30 m, 270 m) the central difference half of it */
static double inner(double x)
{
    const double s = -0.3 / 240;
    if (x < 29 || x > 271) return 0;
    if (x < 31 || x > 269) return 0.5 * s;
    return s;
}

int main(void)
{
    ij_log_set_level(IJ_LOG_WARN);
    check("[[0, 102.6, 1.2], [300, 102.3, 1.2]]", 101, linear, "two rows");
    check("[[0, 102.6, 1.2], [150, 102.6, 1.2], [300, 102.3, 1.2]]", 101, kinked, "kinked");
    check("[[30, 102.6, 1.2], [270, 102.3, 1.2]]", 101, inner, "inside the channel");
    return ij_test_finish("dem_pflow");
}
