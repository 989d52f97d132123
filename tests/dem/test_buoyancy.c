/* Buoyancy of partly submerged floes (dem_submerged, docs/model.md (part 3)
 * "Buoyancy"):
 *  - the closed forms along the rays against an independent brute-force
 *    integral over the planform (every prism clamped against the sloping
 *    water plane, midpoint rule in azimuth, radius and rim angle), for
 *    random floes of every tilt, drafts through the whole thickness, water
 *    slopes 0 and 0.002: volume and first moment;
 *  - the model's choice (nearly level floes: the series in the tilt; 4 rays
 *    within 2 deg of the water plane when it misses the faces, else
 *    buoyancy_azimuth = 8) against 2048 rays: the error bounds stated in
 *    docs/model.md. */
#include "dem_fluid.h"
#include "dem_test_util.h"
#include "ij_test.h"

#define SCENE                                                                                          \
    "name: buoyancy\nseed: 3\n"                                                                        \
    "time: {duration: 10, dt_couple: 0.1}\n"                                                           \
    "channel: {shape: rectangular, length: 600, spacing: 3, slope: 0, z_downstream: 100,"              \
    " manning_n: 0.03, bottom_width: 600, bank_height: 12}\n"                                          \
    "ice:\n"                                                                                           \
    "  numerics: {dt: 0.002, buoyancy_azimuth: 8}\n"                                                   \
    "prescribed_flow: {stage: 105.0}\n"

/* Brute force: prisms along n over the planform, each clamped against the
 * plane z = H0 + S (x - x_c); midpoint rule in phi (nphi), in r over the
 * core (nr) and in theta over the rim (r = R1 + R2 sin theta, nr). Returns
 * V and the first moment about the centre (M). */
static double brute(const dem *d, int i, double H0, double S, int nphi, int nr, ij_vec3 *M)
{
    ij_vec3 c = d->x[i], n = d->ez[i], e1 = d->ex[i], e2 = d->ey[i];
    double R1 = d->r1[i], R2 = d->r2[i], V = 0;
    ij_vec3 m = v3(0, 0, 0);
    for (int a = 0; a < nphi; a++) {
        double phi = (a + 0.5) * 2 * M_PI / nphi, dphi = 2 * M_PI / nphi;
        ij_vec3 dir = v3_add(v3_scale(e1, cos(phi)), v3_scale(e2, sin(phi)));
        for (int part = 0; part < 2; part++)
            for (int b = 0; b < nr; b++) {
                double r, t, w;
                if (part == 0) {
                    double h = R1 / nr;
                    r = (b + 0.5) * h;
                    t = R2;
                    w = r * h;
                } else {
                    double h = 0.5 * M_PI / nr, th = (b + 0.5) * h;
                    r = R1 + R2 * sin(th);
                    t = R2 * cos(th);
                    w = r * R2 * cos(th) * h;
                }
                /* point p + lam n is wet iff lam (n.z - S n.x) < H0 - p.z + S (p.x - c.x) */
                ij_vec3 p = v3_axpy(c, r, dir);
                double lhs = n.z - S * n.x, rhs = H0 - p.z + S * (p.x - c.x), lo = -t, hi = t;
                if (lhs > 0) hi = fmin(t, rhs / lhs);
                else if (lhs < 0) lo = fmax(-t, rhs / lhs);
                else if (rhs <= 0) continue;
                if (hi <= lo) continue;
                double dV = (hi - lo) * w * dphi;
                V += dV;
                m = v3_axpy(m, dV, v3_axpy(v3_scale(dir, r), 0.5 * (lo + hi), n));
            }
    }
    *M = m;
    return V;
}

static void random_floe(dem *d, double tmin, double tmax, double x, int *idx)
{
    double h = 0.3 + 0.5 * urand(), D = 1.6 + 1.6 * urand();
    double tilt = (tmin + (tmax - tmin) * urand()) * M_PI / 180, az = 2 * M_PI * urand();
    ij_quat q = q4_axis_angle(v3(cos(az), sin(az), 0), tilt);
    if (urand() < 0.3) q = q4_mul(q, q4_axis_angle(v3(1, 0, 0), M_PI)); /* upside down */
    q = q4_mul(q, q4_axis_angle(v3(0, 0, 1), 2 * M_PI * urand()));
    int id = dem_add_floe(d, D, h, v3(x, 0, 100), v3(0, 0, 0), q, v3(0, 0, 0));
    *idx = dem_find(d, id);
}

/* a draft through the whole vertical extent of floe i */
static double random_stage(const dem *d, int i, double S)
{
    ij_vec3 n = d->ez[i];
    double hz = d->r1[i] * sqrt(fmax(0, 1 - n.z * n.z)) + d->r2[i] + fabs(S) * d->rout[i];
    return d->x[i].z + hz * (2 * urand() - 1);
}

int main(void)
{
    ij_test_seed(2024);
    ij_log_set_level(IJ_LOG_WARN);
    dem_fixture f;
    if (fixture_open(&f, SCENE) != 0) return 1;
    dem *d = f.d;

    /* --- closed forms along the rays vs brute force ----------------------
     * 24 floes, tilts 0-90 deg; 2048 rays make the azimuthal sum converge
     * (< 1e-7 m^3 against 4096); the brute force (1024 azimuths x 800 x 800
     * midpoints, kinks unresolved) converges as h^2: 1.0e-5 m^3 / 5.2e-5 m^4
     * off at half this resolution, 4.5e-6 / 1.3e-6 here, so 2e-5. */
    double ev = 0, em = 0;
    for (int k = 0; k < 24; k++) {
        int i;
        random_floe(d, k < 8 ? 0 : 5.7, k < 8 ? 5.7 : 90, 10 + 5 * k, &i);
        double S = k % 2 ? 0.002 : 0.0, H0 = random_stage(d, i, S);
        ij_vec3 arm, Mb;
        double V = dem_submerged(d, i, H0, S, 2048, &arm);
        double Vb = brute(d, i, H0, S, 1024, 800, &Mb);
        ev = fmax(ev, fabs(V - Vb));
        em = fmax(em, v3_norm(v3_sub(v3_scale(arm, V), Mb)));
    }
    printf("rays (2048) vs brute force: max |dV| %.3g m^3, max |dM| %.3g m^4\n", ev, em);
    IJ_CHECK(ev < 2e-5);
    IJ_CHECK(em < 2e-5);

    /* --- the model's rays vs 2048 rays ------------------------------------
     * Bounds (docs/model.md (part 3), offline maxima over 48 000 floes in
     * brackets): nearly level, g (R1 + R2) <= 0.3 (R2 - |a0|) (the series):
     * 2e-5 m^3, 1e-4 m^4 [4.8e-6, 1.7e-5]; other floes within 2 deg of
     * the water plane and the plane off the faces (4 rays): 5e-4 m^3,
     * 2e-3 m^4 [1.7e-4, 7.7e-4]; other floes
     * within 5.7 deg (8 rays): 3e-3 m^3, 3e-3 m^4 [1.2e-3, 6.8e-4]; within
     * 1 deg: 2e-4 m^3, 5e-4 m^4 [6.5e-5, 1.7e-4]; tilted more (8 rays):
     * 0.3 m^3, 0.3 m^4 [0.175, 0.116] (floes nearly on edge; the scene's
     * buoyancy_azimuth sets the accuracy there). */
    double cv[5] = {0}, cm[5] = {0};
    for (int k = 0; k < 1500; k++) {
        int i, sample = k < 500 ? 0 : (k < 1000 ? 1 : 2);
        random_floe(d, 0, sample == 0 ? 5.7 : (sample == 1 ? 1 : 90), 10 + 0.3 * k, &i);
        double S = k % 2 ? 0.002 : 0.0, H0 = random_stage(d, i, S);
        ij_vec3 n = d->ez[i], e1 = d->ex[i], e2 = d->ey[i];
        double mu = n.z - S * n.x, A = e1.z - S * e1.x, B = e2.z - S * e2.x;
        double a0 = (H0 - d->x[i].z) / fabs(mu), g = sqrt(A * A + B * B) / fabs(mu);
        ij_vec3 arm, armr;
        double V = dem_submerged(d, i, H0, S, 0, &arm), Vr = dem_submerged(d, i, H0, S, 2048, &armr);
        double dv = fabs(V - Vr), dm = v3_norm(v3_sub(v3_scale(arm, V), v3_scale(armr, Vr)));
        double R1 = d->r1[i], R2 = d->r2[i];
        int c = g > 0.1 ? 3 : (g <= 0.035 && fabs(a0) + g * R1 <= R2 ? 0 : 1);
        if (c == 0 && g * (R1 + R2) <= 0.3 * (R2 - fabs(a0))) c = 4;
        cv[c] = fmax(cv[c], dv);
        cm[c] = fmax(cm[c], dm);
        if (sample == 1) {
            cv[2] = fmax(cv[2], dv);
            cm[2] = fmax(cm[2], dm);
        }
    }
    const char *name[5] = {"<= 2 deg, off the faces", "other <= 5.7 deg", "<= 1 deg", "> 5.7 deg",
                           "nearly level (series)"};
    const double bv[5] = {5e-4, 3e-3, 2e-4, 0.3, 2e-5}, bm[5] = {2e-3, 3e-3, 5e-4, 0.3, 1e-4};
    for (int c = 0; c < 5; c++) {
        printf("default rays vs 2048, %-24s max |dV| %.3g m^3, |dM| %.3g m^4\n", name[c], cv[c], cm[c]);
        IJ_CHECK(cv[c] < bv[c]);
        IJ_CHECK(cm[c] < bm[c]);
    }

    fixture_close(&f);
    return ij_test_finish("dem_buoyancy");
}
