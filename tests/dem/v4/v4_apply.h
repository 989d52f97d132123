/* Every operation of dem_service/dem_v4.h applied to the inputs of
 * test_v4_ops.c, its results written to out (in the order of V4_OPS);
 * included by v4_native.c (the intrinsic forms where the build has AVX) and
 * v4_plain.c (DEM_V4_PLAIN: the plain-C forms), which name it V4_APPLY. */
#include <string.h>

#include "dem_v4.h"
#include "v4_cases.h"

void V4_APPLY(const v4_in *in, v4_out *o)
{
    memset(o, 0, sizeof *o);
    for (int c = 0; c < V4_NCASE; c++) {
        const dem_v4 a = v4_load(in->a[c]), b = v4_load(in->b[c]);
        const dem_m4 m = (dem_m4)v4_load(in->m[c]);
        v4_store(o->sel[c], v4_sel(m, a, b));
        v4_store(o->sqrt[c], v4_sqrt(a));
        v4_store(o->max[c], v4_max(a, b));
        v4_store(o->min[c], v4_min(a, b));
        v4_store(o->clamp1[c], v4_clamp1(a));
        v4_store(o->abs[c], DEM_ABS4(a));
        v4_store(o->pos[c], v4_pos(a));
        o->hsum[c] = v4_hsum(a);
        v4_store(o->yzx[c], v4_yzx(a));
        v4_store(o->zxy[c], v4_zxy(a));
        v4_store(o->floor[c], v4_floor(a));
        const dem_i4 t = i4_cvtt(a);
        memcpy(o->cvtt[c], &t, sizeof t);
        const dem_i4 cl = i4_clamp(t, -3, 5);
        memcpy(o->clamp[c], &cl, sizeof cl);
        o->bits[c][0] = m4_bits(v4_nge(a, b));
        o->bits[c][1] = m4_bits(v4_ngt(a, b));
        o->bits[c][2] = m4_bits(m);
        o->bits[c][3] = m4_any(m);
        v4_store(o->win2[c], v4_win2(a, b));
        v4_store(o->win3[c], v4_win3(a, b));
        /* memory: loads and stores of three and two lanes into guarded rows */
        double row[6] = {-7, -7, -7, -7, -7, -7};
        v4_store(o->load3[c], v4_load3(in->a[c]));
        v4_store3(row + 1, a);
        v4_store2(row + 1, b); /* (over the first two of store3's) */
        v4_store2hi(row + 4, a);
        memcpy(o->rows[c], row, sizeof row);
        const dem_v2 h = v2_load(in->a[c] + 1);
        v2_store(o->v2[c], h + h);
        char cp[56];
        memset(cp, 0x5a, sizeof cp);
        dem_copy32(cp + 3, in->a[c]);
        dem_copy16(cp + 35, in->b[c]);
        memcpy(o->copy[c], cp, sizeof cp);
    }
    /* index fills, gathers and the pair list */
    for (unsigned lm = 1; lm < 16; lm++) {
        const dem_i4 f = i4_fill(i4_load(in->idx), lm);
        memcpy(o->fill[lm], &f, sizeof f);
        v4_store(o->gather[lm], v4_gather(in->pool, f));
    }
    for (int n = 1; n <= 20; n++) {
        unsigned mt = 0, mm = 0;
        int pk[16];
        dem_list16(in->list, n, in->flags, in->owner, 3, &mt, &mm, pk);
        o->list[n][0] = (int)mt;
        o->list[n][1] = (int)mm;
        for (unsigned t = mt; t; t &= t - 1) o->list[n][2 + __builtin_ctz(t)] = pk[__builtin_ctz(t)];
    }
    /* transposes: of the pool's rows */
    const double *p = in->pool;
    dem_v4 c4[4];
    v4_tr4(v4_load(p), v4_load(p + 4), v4_load(p + 8), v4_load(p + 12), c4);
    for (int k = 0; k < 4; k++) v4_store(o->tr[k], c4[k]);
    v4_cols2(p + 1, p + 7, p + 13, p + 19, &c4[0], &c4[1]);
    v4_cols02(p + 2, p + 9, p + 16, p + 23, &c4[2], &c4[3]);
    for (int k = 0; k < 4; k++) v4_store(o->cols[k], c4[k]);
    double rec[4][6];
    for (int l = 0; l < 4; l++)
        for (int k = 0; k < 6; k++) rec[l][k] = -1;
    double *const ro[4] = {rec[0], rec[1] + 1, rec[2], rec[3] + 2};
    v4_store_cols(ro, c4[0], c4[1], c4[2], c4[3]);
    memcpy(o->rec[0], rec, sizeof rec);
    v4_store_cols2(ro, c4[3], c4[2]);
    memcpy(o->rec[1], rec, sizeof rec);
    v4_store_cols3(ro, c4[1], c4[3], c4[0]);
    memcpy(o->rec[2], rec, sizeof rec);
    dem_v4 x, y, z;
    v4_load43(p + 5, &x, &y, &z);
    v4_store(o->l43[0], x);
    v4_store(o->l43[1], y);
    v4_store(o->l43[2], z);
    double s43[14];
    for (int k = 0; k < 14; k++) s43[k] = -2;
    v4_store43(s43 + 1, z, x, y);
    memcpy(o->s43, s43, sizeof s43);
}
