/* dem_service/dem_v4.h's two forms agree: every operation applied to the
 * same lanes by the forms the build compiles (the AVX intrinsics in an
 * x86-64-v3 build) and by the plain-C forms (DEM_V4_PLAIN, what the
 * baseline build runs), the results compared bit for bit (memcmp: no
 * tolerance; both are exact data movements or IEEE operations, and max,
 * min, compares and truncation are specified for NaN, -0, equal values,
 * denormals and out-of-range values alike: vmaxpd/vminpd return the second
 * operand when the lanes are equal or one is NaN, vcvttpd2dq INT_MIN for
 * NaN and out of range). The edge cases: quiet NaNs of both signs (one
 * with a payload), +-0, +-inf, the smallest and largest denormals, equal
 * lanes, values at the int range's ends and at half-integers. In a
 * baseline build both forms are plain C: the test then checks that the
 * two compilations agree. */
#include <float.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "ij_test.h"
#include "v4/v4_cases.h"

static double bits_d(uint64_t u)
{
    double d;
    memcpy(&d, &u, sizeof d);
    return d;
}

int main(void)
{
    static v4_in in;
    const double qnan = NAN, nnan = -NAN, pnan = bits_d(0x7ff8000000c0ffeeull);
    const double dmin = bits_d(1), dmax = bits_d(0x000fffffffffffffull);
    const double vals[] = {0.0,      -0.0,   1.0,         -1.0,          0.5,           -0.5,
                           1.5,      -2.5,   qnan,        nnan,          pnan,          INFINITY,
                           -INFINITY, dmin,  -dmin,       dmax,          DBL_MAX,       -DBL_MAX,
                           3e9,      -3e9,   2147483647.9, -2147483648.5, -2147483649.5, 1e-300,
                           4.0,      -7.25,  2.0,         0.999999999999, -1.0000000001, 1e300};
    const int nv = (int)(sizeof vals / sizeof vals[0]);
    for (int c = 0; c < V4_NCASE; c++)
        for (int l = 0; l < 4; l++) {
            in.a[c][l] = vals[(7 * c + 3 * l) % nv];
            /* b: equal to a in some lanes (max/min of equal values, +0 and -0) */
            in.b[c][l] = (c + l) % 3 == 0 ? in.a[c][l] : (c + l) % 3 == 1 ? -in.a[c][l] : vals[(5 * c + l + 11) % nv];
            in.m[c][l] = bits_d((c >> l & 1) ? ~0ull : 0ull);
        }
    /* the cases max and min must get right whatever the form: +0 against -0
     * both ways, equal lanes, NaN against a number both ways; denormals */
    const double c0a[4] = {0.0, -0.0, 1.0, qnan}, c0b[4] = {-0.0, 0.0, 1.0, 1.0};
    const double c1a[4] = {dmin, -dmin, dmax, 2.0}, c1b[4] = {-dmin, dmin, dmax, nnan};
    memcpy(in.a[0], c0a, sizeof c0a), memcpy(in.b[0], c0b, sizeof c0b);
    memcpy(in.a[1], c1a, sizeof c1a), memcpy(in.b[1], c1b, sizeof c1b);
    for (int k = 0; k < 40; k++) in.pool[k] = vals[k % nv] + k; /* (NaN and inf stay so) */
    const int idx[4] = {5, 31, 0, 17};
    memcpy(in.idx, idx, sizeof idx);
    for (int k = 0; k < 20; k++) in.list[k] = (k * 13 + 5) % 37;
    for (int p = 0; p < 40; p++) {
        in.flags[p] = (unsigned char)((p * 7 % 5 < 3) | (p % 4) << 1); /* bit 0 the flag, other bits set too */
        in.owner[p] = p % 3 == 0 ? 3 : p % 7;
    }
    static v4_out nat, pla;
    v4_apply_native(&in, &nat);
    v4_apply_plain(&in, &pla);
    int bad = 0;
#define X(f)                                                                                                  \
    if (memcmp(&nat.f, &pla.f, sizeof nat.f) != 0) {                                                          \
        fprintf(stderr, "dem_v4_ops: %s differs between the intrinsic and the plain-C form\n", #f);           \
        bad++;                                                                                                \
    }
    V4_OPS
#undef X
    IJ_CHECK(bad == 0);
    /* and the two outputs are whole: every field compared above, nothing else */
    IJ_CHECK(memcmp(&nat, &pla, sizeof nat) == 0);
    /* the specified answers, known without either form: max and min as
     * a > b ? a : b and a < b ? a : b, the truncation, the 3-lane load */
    for (int c = 0; c < V4_NCASE; c++)
        for (int l = 0; l < 4; l++) {
            const double a = in.a[c][l], b = in.b[c][l];
            const double mx = a > b ? a : b, mn = a < b ? a : b;
            IJ_CHECK(memcmp(&nat.max[c][l], &mx, sizeof mx) == 0);
            IJ_CHECK(memcmp(&nat.min[c][l], &mn, sizeof mn) == 0);
            const int want = isnan(a) || !(a > -2147483649.0 && a < 2147483648.0) ? INT32_MIN : (int)a;
            IJ_CHECK(nat.cvtt[c][l] == want);
            IJ_CHECK(nat.load3[c][l] == (l < 3 ? in.a[c][l] : 0.0) || isnan(in.a[c][l]));
        }
    return ij_test_finish("dem_v4_ops");
}
