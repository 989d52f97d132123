/* The inputs and outputs of test_v4_ops.c (see v4_apply.h) */
#ifndef V4_CASES_H
#define V4_CASES_H

#define V4_NCASE 12
typedef struct {
    double a[V4_NCASE][4], b[V4_NCASE][4], m[V4_NCASE][4]; /* m: lane masks as doubles' bits */
    int idx[4];
    double pool[40];
    int list[20];
    unsigned char flags[40];
    int owner[40];
} v4_in;
typedef struct {
    double sel[V4_NCASE][4], sqrt[V4_NCASE][4], max[V4_NCASE][4], min[V4_NCASE][4], clamp1[V4_NCASE][4];
    double abs[V4_NCASE][4], pos[V4_NCASE][4], hsum[V4_NCASE], yzx[V4_NCASE][4], zxy[V4_NCASE][4];
    double floor[V4_NCASE][4];
    int cvtt[V4_NCASE][4], clamp[V4_NCASE][4], bits[V4_NCASE][4];
    double win2[V4_NCASE][4], win3[V4_NCASE][4], load3[V4_NCASE][4], rows[V4_NCASE][6], v2[V4_NCASE][2];
    char copy[V4_NCASE][56];
    int fill[16][4];
    double gather[16][4];
    int list[21][18];
    double tr[4][4], cols[4][4], rec[3][4][6], l43[3][4], s43[14];
} v4_out;
#define V4_OPS                                                                                                  \
    X(sel) X(sqrt) X(max) X(min) X(clamp1) X(abs) X(pos) X(hsum) X(yzx) X(zxy) X(floor) X(cvtt) X(clamp)      \
    X(bits) X(win2) X(win3) X(load3) X(rows) X(v2) X(copy) X(fill) X(gather) X(list) X(tr) X(cols) X(rec)     \
    X(l43) X(s43)

void v4_apply_native(const v4_in *in, v4_out *o);
void v4_apply_plain(const v4_in *in, v4_out *o);

#endif
