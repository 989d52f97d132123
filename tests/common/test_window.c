/* The coupling window's rules (common/couple_window.c; docs/model.md, part
 * 4, "The coupling window") on a scene of 40 base windows of 0.5 s, outputs
 * every 2 s (4 base windows), snapshots every 6 s (12), the barrier's clock
 * release at 3.3 s and hydrograph breakpoints at 7.2 and 9 s (events at base
 * steps 6, 14 and 18), min 0.5 s, max 3 s: the
 * longest window from each step against the landings counted by hand; what
 * the DEM refuses; the law's factors in closed form (safety tol / e within
 * [shrink, grow]); the restart state round trip. */
#include <math.h>
#include <string.h>

#include "ij_couple_window.h"
#include "ij_scene.h"
#include "ij_test.h"

static const char *scene =
    "name: w\n"
    "time: {duration: 20, dt_couple: 0.5, output_interval: 2.0, snapshot_interval: 6.0}\n"
    "coupling:\n"
    "  window: {adaptive: true, tolerance: 0.1, min: 0.5, max: 3.0}\n"
    "channel: {shape: rectangular, length: 30, spacing: 3, slope: 0.001, manning_n: 0.03,\n"
    "          bottom_width: 10, bank_height: 3}\n"
    "flow:\n"
    "  upstream: {hydrograph: [[0, 5], [7.2, 5], [9, 10]]}\n"
    "  downstream: {type: normal_depth}\n"
    "ice:\n"
    "  floe: {diameter: 2.6, thickness: 0.6}\n"
    "  pack: {count: 2, x_min: 5, x_max: 20}\n"
    "  numerics: {dt: 0.005}\n"
    "structure:\n"
    "  barrier: {chainage: 25, release: clock, remove_at: 3.3}\n";

int main(void)
{
    ij_scene s;
    IJ_CHECK(ij_scene_load_string(&s, "w.yaml", scene, NULL) == 0);
    ij_window w;
    IJ_CHECK(ij_window_init(&w, &s) == 0);
    IJ_CHECK(w.nsteps == 40 && w.m_min == 1 && w.m_max == 6);
    /* events: the release at 3.3 s -> step 6, 7.2 s -> 14, 9 s -> 18 (the
       breakpoint at 0 is none) */
    IJ_CHECK(w.nevents == 3 && w.events[0] == 6 && w.events[1] == 14 && w.events[2] == 18);
    /* landings: outputs at 4, 8, 12, ...; snapshots at 12, 24, 36; events 6, 14, 18 */
    const int from[] = {0, 3, 4, 9, 12, 13, 14, 17, 36, 39};
    const int lim[] = {4, 1, 2, 3, 2, 1, 2, 1, 4, 1};
    for (int j = 0; j < 10; j++) {
        IJ_CHECK(ij_window_limit(&w, from[j]) == lim[j]);
        if (ij_window_limit(&w, from[j]) != lim[j])
            fprintf(stderr, "  from step %d: %d, want %d\n", from[j], ij_window_limit(&w, from[j]),
                    lim[j]);
    }
    char why[600];
    IJ_CHECK(ij_window_check(&w, 0, 4, why, sizeof why) == 0);
    IJ_CHECK(ij_window_check(&w, 0, 5, why, sizeof why) != 0 && strstr(why, "step 0") &&
             strstr(why, "1 to 4"));
    IJ_CHECK(ij_window_check(&w, 4, 0, why, sizeof why) != 0);
    /* the law: first = min; e = 0 grows by `grow` (2); e = tol shrinks to
       floor(0.9 m); e above 2 tol restarts from min; landings cut */
    IJ_CHECK(ij_window_first(&w, 0) == 1);
    IJ_CHECK(ij_window_next(&w, 0.0) == 2);         /* from 1: 1 x 2 */
    IJ_CHECK(w.k == 1 && w.m_prev == 1);
    IJ_CHECK(ij_window_next(&w, 0.0) == 1);         /* from 3: 4 cut at the output (4) */
    IJ_CHECK(ij_window_next(&w, 0.01) == 2);        /* from 4: 1 x min(9, 2), to the release */
    IJ_CHECK(ij_window_next(&w, 0.0) == 1);         /* from 6, the release: min whatever e */
    IJ_CHECK(ij_window_next(&w, 0.1 * 0.9 / 1.5) == 1); /* from 7: f = 1.5: floor(1.5), cut at 8 */
    w.k = 19, w.m = 5;                               /* (a window of 5 from 19, as if allowed) */
    IJ_CHECK(ij_window_next(&w, 0.1) == 4);         /* from 24: floor(5 x 0.9) = 4, no cut (28) */
    IJ_CHECK(ij_window_next(&w, 0.3) == 1);         /* from 28: e > 2 tol: min */
    w.k = 10, w.m = 4;
    IJ_CHECK(ij_window_next(&w, 0.0) == 1);         /* from 14, an event: min whatever e */
    IJ_CHECK(ij_window_next(&w, 0.0) == 1);         /* from 15: 1 x 2, cut at the output at 16 */
    IJ_CHECK(ij_window_next(&w, 0.0) == 2);         /* from 16: 1 x 2 */
    double st[IJ_WINDOW_NSTATE];
    ij_window_state(&w, st);
    ij_window w2;
    IJ_CHECK(ij_window_init(&w2, &s) == 0);
    IJ_CHECK(ij_window_set_state(&w2, st) == 0 && w2.k == w.k && w2.m == w.m &&
             w2.m_prev == w.m_prev && w2.err == w.err);
    st[1] = 0;
    IJ_CHECK(ij_window_set_state(&w2, st) != 0);
    ij_window_free(&w);
    ij_window_free(&w2);
    /* fixed windows: every one is 1, and 2 is refused naming the scene's rule */
    ij_scene_free(&s);
    IJ_CHECK(ij_scene_load_string(&s, "f.yaml",
                                  "name: f\ntime: {duration: 2, dt_couple: 0.5}\n"
                                  "channel: {shape: rectangular, length: 30, spacing: 3, slope: 0.001,\n"
                                  "          manning_n: 0.03, bottom_width: 10, bank_height: 3}\n",
                                  NULL) == 0);
    IJ_CHECK(ij_window_init(&w, &s) == 0);
    IJ_CHECK(ij_window_first(&w, 0) == 1 && ij_window_next(&w, 0.0) == 1);
    IJ_CHECK(ij_window_check(&w, 0, 2, why, sizeof why) != 0 && strstr(why, "fixed"));
    ij_window_free(&w);
    ij_scene_free(&s);
    return ij_test_finish("test_window");
}
