/* Normal impact floe-floe and floe-wall against the linear spring-dashpot
 * solution with the no-tension cut-off (spring_dashpot_exit, dem_test_util.h:
 * derived there, independent of the code; Table 1 k_n, e = 0.3). */
#include <string.h>

#include "dem_test_util.h"
#include "ij_test.h"

static const char *yaml =
    "name: impact\n"
    "time: {duration: 10, dt_couple: 0.1}\n"
    "channel: {shape: rectangular, length: 40, spacing: 4, slope: 0, z_downstream: 100,"
    " manning_n: 0.03, bottom_width: 40, bank_height: 20}\n"
    "ice:\n"
    "  gravity: 0\n"
    "  contact: {kn: 1.0e6, restitution: 0.3}\n"
    "  numerics: {dt: 1.0e-4}\n"
    "structure: {barrier: {chainage: 30}}\n"
    "prescribed_flow: {stage: 90}\n";

static void run(int wall, double *tc, double *e, double *dmax)
{
    impact_run(yaml, wall, tc, e, dmax);
}

int main(void)
{
    ij_log_set_level(IJ_LOG_WARN);
    double m = 900 * dem_shape_volume(T1_R1, T1_R2);
    for (int wall = 0; wall <= 1; wall++) {
        double tc, e, dm, tca, ea, dma;
        run(wall, &tc, &e, &dm);
        spring_dashpot_exit(1e6, 0.3, wall ? m : 0.5 * m, 1.0, &tca, &ea, &dma);
        printf("%s: duration %.5f s (analytic %.5f), restitution %.5f (%.5f), max overlap %.6f m (%.6f)\n",
               wall ? "floe-wall" : "floe-floe", tc, tca, e, ea, dm, dma);
        /* dt = 1e-4 s, w0 dt < 4e-3: the leapfrog with the half-step damping
         * velocity is first order in the damping term; its error is ~ zeta w0 dt
         * < 0.2 %. Duration is resolved to one step (dt/t* < 1e-3). Tolerance 1 %. */
        IJ_CHECK_REL(tc, tca, 0.01);
        IJ_CHECK_REL(e, ea, 0.01);
        IJ_CHECK_REL(dm, dma, 0.01);
    }
    return ij_test_finish("dem_impact");
}
