/* The same bits in every build: the DEM's lanes (dem_service/dem_v4.h) do
 * the same IEEE operations whether a dem_v4 is one AVX register or its
 * plain-C form (GCC's lowering to SSE2 or scalars), so two builds give the
 * same floes after the same scene. Two scenes, each run and hashed (FNV-1a
 * over every floe's x, v, q, w and the forces of each kind, the energy
 * book, the contact and pair counts):
 *   jam:      700 floes packed in a trapezoidal channel (banks) with a
 *             porous force and flowing water, a barrier and a pier
 *             downstream: stacked, edge and tilted pairs, the banks, drag,
 *             buoyancy (the barrier and the pier are not reached in 2 s:
 *             launch/same_bits.sh's bench jam stands on its barrier);
 *   grounded: 160 floes on a surveyed parabolic bed (the triangle search
 *             and the planar bed), water 0.45 m deep at the centre line
 *             and shallower toward the banks, a pier: grounded and partly
 *             submerged floes, the pier.
 * Each scene must also have done what it is for (contacts, a bed force, a
 * pier force, dissipation), so that the hash covers those paths.
 *   test_dem_samebits --write FILE   the hashes into FILE
 *   test_dem_samebits --expect FILE  fails unless they equal FILE's
 *   test_dem_samebits                prints them
 * ctest: dem_samebits_plain (this test linked with the DEM library built
 * with -mno-avx, the plain-C forms) writes, dem_samebits (the native
 * build) expects; launch/test.sh compares the baseline build's hashes with
 * the native build's. Bit for bit: no tolerance. */
#include <stdint.h>
#include <string.h>

#include "dem_test_util.h"
#include "ij_test.h"

typedef struct {
    uint64_t h;
} fnv;
static void fnv_add(fnv *f, const void *p, size_t n)
{
    const unsigned char *b = p;
    for (size_t k = 0; k < n; k++) f->h = (f->h ^ b[k]) * 1099511628211ull;
}
static void fnv_vec(fnv *f, ij_vec3 v) { fnv_add(f, &v, sizeof v); }

/* the state of every floe, its forces of each kind, the energies and counts */
static uint64_t state_hash(dem *d, double fsum[DEM_F_NKIND])
{
    fnv f = {1469598103934665603ull};
    const int n = dem_nfloes(d);
    for (int k = 0; k < DEM_F_NKIND; k++) fsum[k] = 0;
    for (int i = 0; i < n; i++) {
        ij_vec3 x, v, w;
        ij_quat q;
        dem_floe_state(d, i, &x, &v, &q, &w);
        fnv_vec(&f, x);
        fnv_vec(&f, v);
        fnv_add(&f, &q, sizeof q);
        fnv_vec(&f, w);
        for (int k = 0; k < DEM_F_NKIND; k++) {
            const ij_vec3 F = dem_floe_force(d, i, k);
            fnv_vec(&f, F);
            fsum[k] += v3_norm(F);
        }
    }
    dem_energy e;
    dem_energy_now(d, &e);
    fnv_add(&f, &e, sizeof e);
    const int c[3] = {n, dem_ncontacts(d), dem_npairs(d)};
    fnv_add(&f, c, sizeof c);
    return f.h;
}

typedef struct {
    const char *name;
    uint64_t hash;
    int ncontacts;
    double fsum[DEM_F_NKIND];
    double dissipated;
} scene_run;

static int run_scene(const char *name, const char *yaml, double t_end, scene_run *r)
{
    dem_fixture f;
    if (fixture_open(&f, yaml) != 0) return -1;
    dem_set_threads(f.d, 1);
    ij_flow_sections fl;
    if (dem_prescribed_flow(&f.s, &f.ch, &fl) != 0) return -1;
    dem_set_flow(f.d, &fl);
    int rc = 0;
    for (double t = 0.1; t < t_end + 1e-9 && rc == 0; t += 0.1) rc = dem_advance(f.d, t);
    if (rc == 0) {
        r->name = name;
        r->ncontacts = dem_ncontacts(f.d);
        r->hash = state_hash(f.d, r->fsum);
        dem_energy e;
        dem_energy_now(f.d, &e);
        r->dissipated = e.dissipated_normal + e.dissipated_friction;
    }
    ij_flow_sections_free(&fl);
    fixture_close(&f);
    return rc;
}

static const char *jam_yaml =
    "name: samebits_jam\nseed: 11\n"
    "time: {duration: 20, dt_couple: 0.1}\n"
    "channel: {shape: trapezoidal, length: 90, spacing: 3, slope: 0.001, z_downstream: 100,"
    " manning_n: 0.03, bottom_width: 20, side_slope: 2, bank_height: 4}\n"
    "ice:\n"
    "  floe: {diameter: 2.6, thickness: 0.6}\n"
    "  pack: {count: 700, x_min: 3, x_max: 80, gap: 0.05, margin: 0.3}\n"
    "structure: {barrier: {chainage: 81.4}, piers: [{chainage: 60, y: 0.0, diameter: 1.5, height: 20}]}\n"
    "prescribed_flow: {stage: 101.3, velocity: 0.5, porous_force: 60}\n";

/* a parabolic section z = 100 + 0.004 y^2 - 0.001 x (the centre line at
 * 100 - 0.001 x), 7 cross-sections 10 m apart */
static const char *survey_csv = "dem_samebits_survey.csv";
static int write_survey(void)
{
    FILE *fp = fopen(survey_csv, "w");
    if (!fp) return -1;
    fprintf(fp, "chainage,y,z\n");
    for (int s = 0; s <= 6; s++)
        for (int k = -10; k <= 10; k++) {
            const double y = 1.2 * k;
            fprintf(fp, "%g,%g,%g\n", 10.0 * s, y, 100.0 + 0.004 * y * y - 0.001 * 10 * s);
        }
    return fclose(fp);
}
static const char *grounded_yaml =
    "name: samebits_grounded\nseed: 4\n"
    "time: {duration: 10, dt_couple: 0.1}\n"
    "channel: {shape: survey, survey: dem_samebits_survey.csv, spacing: 2, manning_n: 0.03,"
    " profile_points: 9}\n"
    "ice:\n"
    "  floe: {diameter: 2.6, thickness: 0.6}\n"
    "  pack: {count: 160, x_min: 3, x_max: 38, gap: 0.05}\n"
    "structure: {piers: [{chainage: 20, y: 0.0, diameter: 1.5, height: 20}]}\n"
    "prescribed_flow: {stage: 100.55, velocity: 0.8}\n";

int main(int argc, char **argv)
{
    ij_log_set_level(IJ_LOG_WARN);
    const char *wfile = NULL, *efile = NULL;
    if (argc == 3 && strcmp(argv[1], "--write") == 0) wfile = argv[2];
    else if (argc == 3 && strcmp(argv[1], "--expect") == 0) efile = argv[2];
    else if (argc != 1) {
        fprintf(stderr, "usage: test_dem_samebits [--write FILE | --expect FILE]\n");
        return 2;
    }
    scene_run r[2];
    memset(r, 0, sizeof r);
    IJ_CHECK(run_scene("jam", jam_yaml, 2.0, &r[0]) == 0);
    IJ_CHECK(write_survey() == 0);
    IJ_CHECK(run_scene("grounded", grounded_yaml, 3.0, &r[1]) == 0);
    remove(survey_csv);
    /* the paths the hashes are meant to cover did run */
    IJ_CHECK(r[0].ncontacts > 300);           /* a jam: most floes touch */
    IJ_CHECK(r[0].fsum[DEM_F_BED] > 0);       /* the banks */
    IJ_CHECK(r[0].fsum[DEM_F_DRAG] > 0);
    IJ_CHECK(r[0].dissipated > 0);
    IJ_CHECK(r[1].fsum[DEM_F_BED] > 0);       /* grounded floes */
    IJ_CHECK(r[1].fsum[DEM_F_BUOYANCY] > 0);
    IJ_CHECK(r[1].ncontacts > 0);
    char line[2][128];
    for (int k = 0; k < 2; k++) {
        snprintf(line[k], sizeof line[k], "%s %016llx contacts %d", r[k].name, (unsigned long long)r[k].hash,
                 r[k].ncontacts);
        printf("%s; the floes' |force| summed by kind:", line[k]);
        for (int j = 0; j < DEM_F_NKIND; j++) printf(" %s %.4g N", dem_force_names[j], r[k].fsum[j]);
        printf("\n");
    }
    if (wfile) {
        FILE *fp = fopen(wfile, "w");
        IJ_CHECK(fp != NULL);
        if (fp) {
            for (int k = 0; k < 2; k++) fprintf(fp, "%s\n", line[k]);
            fclose(fp);
        }
    }
    if (efile) {
        FILE *fp = fopen(efile, "r");
        IJ_CHECK(fp != NULL);
        if (fp) {
            for (int k = 0; k < 2; k++) {
                char want[128] = "";
                if (!fgets(want, sizeof want, fp)) want[0] = 0;
                want[strcspn(want, "\n")] = 0;
                if (strcmp(want, line[k]) != 0)
                    fprintf(stderr, "dem_samebits: scene %s: this build gives '%s', %s has '%s'\n", r[k].name,
                            line[k], efile, want);
                IJ_CHECK(strcmp(want, line[k]) == 0);
            }
            fclose(fp);
        }
    }
    return ij_test_finish("dem_samebits");
}
