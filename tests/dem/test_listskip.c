/* The contact list's bounds (docs/model.md part 3, "Neighbour search"):
 *  - the displacement bound: a core disk (centre c, normal n, radius R)
 *    moved to (c', n') lies within |c' - c| + R |n' - n| of where it was, so
 *    the distance of two disks shrinks by at most the sum of the two; checked
 *    for random disks and motions against distances from alternating
 *    projections run to convergence;
 *  - the list holds every touching pair: a 700-floe pack pushed against a
 *    barrier by a current, every pair whose bounding spheres overlap tested
 *    with dem_pair_contact every 0.05 s, each touching pair must be listed
 *    (when the list is valid: no rebuild pending);
 *  - the far pairs' skip changes nothing: the same run with every far pair
 *    evaluated each step (far_awake) gives the same bits;
 *  - the fused step's pieces (dem_pair_ranges on the ranges of groups of
 *    consecutive first floes, pa_near and pa_far, bounds not aligned to the
 *    blocks of four) give the bits of one pass over the list, and pa_low is
 *    the lowest first floe of the pairs that read a floe >= m. */
#include <string.h>

#include "dem_internal.h"
#include "dem_test_util.h"
#include "ij_test.h"

/* n turned by the angle a about the unit axis u (Rodrigues) */
static ij_vec3 turn(ij_vec3 n, ij_vec3 u, double a)
{
    return v3_add(v3_add(v3_scale(n, cos(a)), v3_scale(v3_cross(u, n), sin(a))),
                  v3_scale(u, v3_dot(u, n) * (1 - cos(a))));
}

static const char *yaml =
    "name: listskip\nseed: 5\n"
    "time: {duration: 20, dt_couple: 0.1}\n"
    "channel: {shape: trapezoidal, length: 90, spacing: 3, slope: 0.001, z_downstream: 100,"
    " manning_n: 0.03, bottom_width: 20, side_slope: 2, bank_height: 4}\n"
    "ice:\n"
    "  floe: {diameter: 2.6, thickness: 0.6}\n"
    "  pack: {count: 700, x_min: 3, x_max: 80, gap: 0.05, margin: 0.3}\n"
    "structure: {barrier: {chainage: 82}}\n"
    "prescribed_flow: {stage: 101.3, velocity: 0.5, porous_force: 20}\n";

/* is the list valid at the present positions (the next step would not
 * rebuild it)? */
static int list_valid(const dem *d)
{
    if (d->need_rebuild || d->nbuild_n != d->n) return 0;
    const double s = d->P.skin;
    for (int i = 0; i < d->n; i++) {
        const double *nb = &d->nbuild[(size_t)(i / 4) * 32 + i % 4];
        if (v3_norm2(v3_sub(d->x[i], d->xbuild[i])) > 0.25 * s * s) return 0;
        if (v3_norm2(v3_sub(d->geo[i].n, v3(nb[0], nb[4], nb[8]))) > nb[12]) return 0;
    }
    return 1;
}

static int listed(const dem *d, int i, int j)
{
    for (int k = d->adj_start[i]; k < d->adj_start[i + 1]; k++) {
        const int p = d->adj[k];
        if ((d->pi[p] == i && d->pj[p] == j) || (d->pi[p] == j && d->pj[p] == i)) return 1;
    }
    return 0;
}

/* The pair pass of the list in pieces, from the state h0, o0, t0 (springs,
 * records, flags) with every far pair evaluated, against the one pass just
 * made (d->ph, d->pout, d->ptouch): groups of 1 .. 97 consecutive first
 * floes, each its near and its far range in one call, as dem_step's fused
 * pipeline takes them; also pa_near, pa_far, pa_low checked. The one
 * pass's result is left in d. Returns the differences. */
static int pieces_vs_whole(dem *d, const ij_vec3 *h0, const dem_pair_rec *o0, const unsigned char *t0)
{
    const int np = d->np, n = d->n;
    int bad = 0;
    /* the ranges: every pair once, in its part */
    bad += d->pa_near[0] != 0 || d->pa_near[n] != d->pnear || d->pa_far[0] != d->pnear || d->pa_far[n] != np;
    for (int i = 0; i < n; i++)
        for (int p = d->pa_near[i]; p < d->pa_near[i + 1]; p++) bad += d->pi[p] != i;
    for (int i = 0; i < n; i++)
        for (int p = d->pa_far[i]; p < d->pa_far[i + 1]; p++) bad += d->pi[p] != i;
    /* pa_low[m]: no pair reading a floe >= m has a first floe below it, and
     * one has it as first floe (or none reads a floe >= m: n) */
    for (int m = 0; m <= n; m += 7) {
        int lo = n;
        for (int p = 0; p < np; p++)
            if (d->pj[p] >= m && d->pi[p] < lo) lo = d->pi[p];
        bad += d->pa_low[m] != lo;
    }
    ij_vec3 *h1 = malloc((size_t)np * sizeof *h1);
    dem_pair_rec *o1 = malloc((size_t)np * sizeof *o1);
    unsigned char *t1 = malloc((size_t)np + 4);
    memcpy(h1, d->ph, (size_t)np * sizeof *h1);
    memcpy(o1, d->pout, (size_t)np * sizeof *o1);
    memcpy(t1, d->ptouch, (size_t)np + 4);
    memcpy(d->ph, h0, (size_t)np * sizeof *h0);
    memcpy(d->pout, o0, (size_t)np * sizeof *o0);
    memcpy(d->ptouch, t0, (size_t)np + 4);
    const int awake = d->far_awake;
    d->far_awake = 1;
    for (int g0 = 0, k = 0; g0 < n; k++) {
        const int g1 = g0 + 1 + (k * 37) % 97 < n ? g0 + 1 + (k * 37) % 97 : n;
        dem_pair_ranges(d, d->pa_near[g0], d->pa_near[g1], d->pa_far[g0], d->pa_far[g1]);
        g0 = g1;
    }
    d->far_awake = awake;
    for (int p = 0; p < np; p++)
        bad += memcmp(&h1[p], &d->ph[p], sizeof h1[p]) != 0 || t1[p] != d->ptouch[p] ||
               memcmp(&o1[p], &d->pout[p], sizeof o1[p]) != 0;
    memcpy(d->ph, h1, (size_t)np * sizeof *h1);
    memcpy(d->pout, o1, (size_t)np * sizeof *o1);
    memcpy(d->ptouch, t1, (size_t)np + 4);
    free(h1), free(o1), free(t1);
    return bad;
}

/* The step's pair pass (dem_pair_list: the lanes' own lower bound and
 * classes) against one pair at a time (dem_pair_contact: the batch entry's
 * scalar classes), on the present state with every far pair evaluated: the
 * same touch flag for every listed pair, and for the touching ones the same
 * record and spring bit for bit (the classification exists in both; this
 * holds them in step). The state is put
 * back afterwards, so the run goes on as if nothing was called. Returns the
 * pairs that differ; *nt: the touching ones compared. */
static int pass_vs_pairs(dem *d, int *nt, int *npiece)
{
    const int np = d->np;
    ij_vec3 *h0 = malloc((size_t)np * sizeof *h0), *h1 = malloc((size_t)np * sizeof *h1);
    dem_pair_rec *o0 = malloc((size_t)np * sizeof *o0);
    unsigned char *t0 = malloc((size_t)np + 4);
    memcpy(h0, d->ph, (size_t)np * sizeof *h0);
    memcpy(o0, d->pout, (size_t)np * sizeof *o0);
    memcpy(t0, d->ptouch, (size_t)np + 4);
    const int awake = d->far_awake;
    d->far_awake = 1;
    dem_pair_list(d, 0, (np + 3) / 4);
    d->far_awake = awake;
    memcpy(h1, d->ph, (size_t)np * sizeof *h1);
    *npiece += pieces_vs_whole(d, h0, o0, t0);
    int bad = 0;
    for (int p = 0; p < np; p++) {
        ij_vec3 h = h0[p];
        dem_contact_out o;
        memset(&o, 0, sizeof o);
        const int t = dem_pair_contact(d, d->pi[p], d->pj[p], &h, &o);
        const int tl = (d->ptouch[p] & DEM_PAIR_TOUCH) != 0;
        dem_pair_rec r;
        memset(&r, 0, sizeof r);
        if (t) dem_pair_rec_put(&r, &o);
        /* touching: the record (its 30 doubles) and the spring bit for bit;
         * apart: both springs zero (their signs may differ: -0 and +0 are the
         * same spring) */
        const int same = t ? memcmp(&h, &h1[p], sizeof h) == 0 &&
                                 memcmp(&r, &d->pout[p], offsetof(dem_pair_rec, spare)) == 0 &&
                                 o.point.x == 0 && o.point.y == 0 && o.point.z == 0 && o.touching == 1
                           : v3_norm2(h) == 0 && v3_norm2(h1[p]) == 0;
        if (t != tl || !same) bad++;
        *nt += t;
    }
    memcpy(d->ph, h0, (size_t)np * sizeof *h0);
    memcpy(d->pout, o0, (size_t)np * sizeof *o0);
    memcpy(d->ptouch, t0, (size_t)np + 4);
    free(h0), free(h1), free(o0), free(t0);
    return bad;
}

static void run(int awake, int check, double *pos, double *quat, int cap, int *nmiss, int *ntouch, int *nfar,
                int *ndiff, int *ncmp, int *npiece)
{
    dem_fixture f;
    if (fixture_open(&f, yaml) != 0) exit(1);
    dem *d = f.d;
    dem_set_threads(d, 1);
    d->far_awake = awake;
    ij_flow_sections fl;
    dem_prescribed_flow(&f.s, &f.ch, &fl);
    dem_set_flow(d, &fl);
    *nmiss = *ntouch = *nfar = *ndiff = *ncmp = *npiece = 0;
    for (int w = 0; w < 60; w++) {
        if (dem_advance(d, dem_time(d) + 0.05) != 0) exit(1);
        if (d->np > d->pnear) (*nfar)++;
        if (!check || !list_valid(d)) continue;
        *ndiff += pass_vs_pairs(d, ncmp, npiece);
        for (int i = 0; i < d->n; i++)
            for (int j = i + 1; j < d->n; j++) {
                const double r = d->rout[i] + d->rout[j];
                if (v3_norm2(v3_sub(d->x[j], d->x[i])) >= r * r) continue;
                ij_vec3 h = v3(0, 0, 0);
                dem_contact_out o;
                if (!dem_pair_contact(d, i, j, &h, &o)) continue;
                (*ntouch)++;
                if (!listed(d, i, j)) (*nmiss)++;
            }
    }
    dem_snapshot(d, cap, pos, quat);
    ij_flow_sections_free(&fl);
    fixture_close(&f);
}

int main(void)
{
    ij_log_set_level(IJ_LOG_WARN);
    ij_test_seed(777);
    /* the displacement bound: 3000 random pairs and motions (shifts up to
     * 0.3 m, turns up to 0.5 rad); the reference converges to ~1e-7 m */
    int bad = 0;
    double worst = -INFINITY;
    for (int k = 0; k < 3000; k++) {
        const double Ra = 0.7 + 0.6 * urand(), Rb = 0.7 + 0.6 * urand();
        ij_vec3 na = runit(), nb = runit();
        if (k % 2) { /* nearly coplanar, as in a jam */
            na = v3_unit_or(v3_add(v3(0, 0, 1), v3_scale(runit(), 0.17 * urand())), 1e-12, v3(0, 0, 1));
            nb = v3_unit_or(v3_add(v3(0, 0, 1), v3_scale(runit(), 0.17 * urand())), 1e-12, v3(0, 0, 1));
        }
        const ij_vec3 ca = v3(0, 0, 0), cb = v3_scale(runit(), 1.5 + 2.5 * urand());
        const ij_vec3 ca2 = v3_add(ca, v3_scale(runit(), 0.3 * urand())), cb2 = v3_add(cb, v3_scale(runit(), 0.3 * urand()));
        const ij_vec3 na2 = turn(na, runit(), 0.5 * urand()), nb2 = turn(nb, runit(), 0.5 * urand());
        const double h = v3_norm(v3_sub(ca2, ca)) + Ra * v3_norm(v3_sub(na2, na)) + v3_norm(v3_sub(cb2, cb)) +
                         Rb * v3_norm(v3_sub(nb2, nb));
        const double d0 = sqrt(ref_disk_dist2(ca, na, Ra, cb, nb, Rb)), d1 = sqrt(ref_disk_dist2(ca2, na2, Ra, cb2, nb2, Rb));
        const double ex = d0 - h - d1; /* <= 0 by the bound */
        if (ex > 1e-6) bad++;
        worst = fmax(worst, ex);
    }
    printf("displacement bound: %d of 3000 violated (worst d0 - h - d1 = %.3g m)\n", bad, worst);
    IJ_CHECK(bad == 0);

    int cap = 700, miss, touch, far, miss2, touch2, far2, diff, cmp, diff2, cmp2, piece, piece2;
    double *p1 = malloc(cap * 3 * sizeof(double)), *p2 = malloc(cap * 3 * sizeof(double));
    double *q1 = malloc(cap * 4 * sizeof(double)), *q2 = malloc(cap * 4 * sizeof(double));
    run(0, 1, p1, q1, cap, &miss, &touch, &far, &diff, &cmp, &piece);
    run(1, 0, p2, q2, cap, &miss2, &touch2, &far2, &diff2, &cmp2, &piece2);
    printf("list: %d touching pairs checked, %d not listed; far pairs in %d of 60 windows\n", touch, miss, far);
    IJ_CHECK(touch > 1000);
    IJ_CHECK(miss == 0);
    IJ_CHECK(far > 0);
    printf("pair pass against one pair at a time: %d touching pairs compared, %d listed pairs differ\n", cmp, diff);
    IJ_CHECK(cmp > 1000);
    IJ_CHECK(diff == 0);
    printf("pair pass in the fused step's pieces (unaligned ranges): %d differences\n", piece);
    IJ_CHECK(piece == 0);
    /* the skip changes nothing */
    IJ_CHECK(memcmp(p1, p2, cap * 3 * sizeof(double)) == 0);
    IJ_CHECK(memcmp(q1, q2, cap * 4 * sizeof(double)) == 0);
    free(p1), free(p2), free(q1), free(q2);
    return ij_test_finish("dem_listskip");
}
