/* Private layout of the DEM context, shared by the DEM's files (dem.c, dem_floes.c,
 * dem_place.c, dem_list.c, dem_exposure.c, dem_integrate.c, dem_step.c,
 * dem_sections.c, dem_contact.c, dem_walls.c, dem_fluid.c, ...). */
#ifndef DEM_INTERNAL_H
#define DEM_INTERNAL_H

#include <stddef.h>

#include "dem.h"

#define DEM_MAXS 8     /* contact samples per contact (manifold points) */
#define DEM_NPSLOT 2
#ifndef DEM_PROJ_ITERS
#define DEM_PROJ_ITERS 4   /* alternating projections per rim sample */
#endif   /* pier contacts a floe may hold at once */

/* Result of one contact evaluation (force on the first body "a"). */
typedef struct {
    ij_vec3 f_el, f_damp, f_t;    /* N: normal spring, normal damping, tangential (all) */
    ij_vec3 t_el, t_damp, t_t;    /* N m torques on a about its centre, same split */
    ij_vec3 tb_el, tb_damp, tb_t; /* torques on b about its centre (force -f; pairs only) */
    ij_vec3 point;                /* force-weighted contact point (fixed bodies only:
                                   * walls, barrier, piers, bed; not written for pairs) */
    double e_el;                  /* J, stored energy of the normal springs */
    double e_t;                   /* J, stored energy of the tangential spring */
    double overlap;               /* m, largest sample overlap (0 when apart) */
    int touching;
} dem_contact_out;

/* The record of one list pair (d->pout[p]; dem_contact_out's values of a
 * floe-floe pair, without point, which pairs do not have, and touching,
 * which is the flag ptouch[p]): 30 doubles and 2 spare in 256 bytes, the
 * array 64-byte aligned, so a record is 4 cache lines of its own. The order
 * is what the floe pass reads (gather_floe): the second floe b reads
 * tb, f, e_el .. overlap (doubles 0 .. 20, lines 0-2), the first floe a
 * f, e_el .. overlap, t (doubles 9 .. 29, lines 1-3). Written only when the
 * pair touches (an apart pair's record is left as it was: its flag says so). */
typedef struct {
    ij_vec3 tb_el, tb_damp, tb_t; /* torques on b (doubles 0 .. 8) */
    ij_vec3 f_el, f_damp, f_t;    /* force on a (9 .. 17) */
    double e_el, e_t, overlap;    /* (18 .. 20) */
    ij_vec3 t_el, t_damp, t_t;    /* torques on a (21 .. 29) */
    double spare[2];              /* (30, 31: the lanes may write anything there) */
} dem_pair_rec;
#define DEM_PR_AT(f) ((int)(offsetof(dem_pair_rec, f) / sizeof(double)))
_Static_assert(sizeof(dem_pair_rec) == 256 && sizeof(ij_vec3) == 3 * sizeof(double) && DEM_PR_AT(tb_el) == 0 &&
                   DEM_PR_AT(tb_damp) == 3 && DEM_PR_AT(tb_t) == 6 && DEM_PR_AT(f_el) == 9 &&
                   DEM_PR_AT(f_damp) == 12 && DEM_PR_AT(f_t) == 15 && DEM_PR_AT(e_el) == 18 &&
                   DEM_PR_AT(e_t) == 19 && DEM_PR_AT(overlap) == 20 && DEM_PR_AT(t_el) == 21 &&
                   DEM_PR_AT(t_damp) == 24 && DEM_PR_AT(t_t) == 27,
               "dem_pair_rec: [tb | f | e_el e_t overlap | t | spare] as 32 consecutive doubles");
/* a touching pair's dem_contact_out into its record (the same bits) */
static inline void dem_pair_rec_put(dem_pair_rec *r, const dem_contact_out *o)
{
    r->tb_el = o->tb_el, r->tb_damp = o->tb_damp, r->tb_t = o->tb_t;
    r->f_el = o->f_el, r->f_damp = o->f_damp, r->f_t = o->f_t;
    r->e_el = o->e_el, r->e_t = o->e_t, r->overlap = o->overlap;
    r->t_el = o->t_el, r->t_damp = o->t_damp, r->t_t = o->t_t;
}
/* a touching pair's record as dem_contact_out (point 0, touching 1) */
static inline void dem_pair_rec_get(dem_contact_out *o, const dem_pair_rec *r)
{
    o->tb_el = r->tb_el, o->tb_damp = r->tb_damp, o->tb_t = r->tb_t;
    o->f_el = r->f_el, o->f_damp = r->f_damp, o->f_t = r->f_t;
    o->e_el = r->e_el, o->e_t = r->e_t, o->overlap = r->overlap;
    o->t_el = r->t_el, o->t_damp = r->t_damp, o->t_t = r->t_t;
    o->point.x = o->point.y = o->point.z = 0;
    o->touching = 1;
}

/* What the pair loop reads of a floe, packed in one record (two cache lines
 * instead of six scattered ones); refreshed whenever x or q change. */
typedef struct {
    ij_vec3 x, n;
    double r1, r2, rout, mass;
    /* exposure (docs/model.md part 3, "Exposure rule"), decided per pair in
     * the pair loop: rel = v - (U, 0, 0) at the floe's centre, and
     * c2r2 = cos^2(shadow_angle) |rel|^2 (INFINITY when |rel| <= 1e-9 m/s:
     * never shadowed) */
    ij_vec3 rel;
    double c2r2;
} dem_geo;

/* The water at a floe's centre (dem_water_at), kept from the end of the
 * floe's last integration to its next force evaluation (same x, same flow). */
typedef struct {
    double H, U, vp, S, sh; /* m, m/s, m/s (pore velocity), m/m, N/m^3 (under-ice shear) */
} dem_water;

/* held[i] bits: DEM_HELD by dem_hold_floe (tests), DEM_ASLEEP a sleeping
 * floe (dem_sleep.c); either keeps the floe where it is (integrate_floe) */
enum { DEM_HELD = 1, DEM_ASLEEP = 2 };

/* What the floe pass kept of floe i's last force evaluation, for a pass
 * block whose floes all sleep (its sums are then made from these and fk
 * without evaluating anything: dem_sleep.c), and its still time. */
typedef struct {
    double t;          /* s, how long the floe has been still (at window ends) */
    double eel, eelt;  /* J, its stored normal and tangential energies */
    double ovl;        /* m, its largest overlap */
    double touch;      /* touching pairs with it as first floe */
} dem_sleep_rec;

/* pair flag (ptouch[p]): the pair touched at its last evaluation (its record
 * is valid, its spring may be non-zero) */
enum { DEM_PAIR_TOUCH = 1 };

/* rows of struct dem's pconst: Ra + Rb, Rb (core radii of floes pi, pj),
 * (sa + sb)^2 (1 + 1e-9) (sa, sb: their r2; the lower bound's threshold),
 * for a far pair (p >= pnear) a lower bound of its gap at the build, m
 * (-INFINITY for the others, INFINITY past np) */
enum { DEM_PC_RS, DEM_PC_RB, DEM_PC_THR, DEM_PC_GAP, DEM_PC_N };
/* m: a pair without spring whose core disks are this far apart (lower
 * bound) at the build is a far pair (build_list) */
#define DEM_FAR_GAP 0.01

/* What the queue entry of a list pair starts with (the first fields of
 * dem_contact.c's dem_qpair, the same layout): its floes, its index, its
 * records; one per list pair, written at the build (dem_pair_list copies it) */
typedef struct {
    int i, j, p;
    ij_vec3 *hist;
    dem_pair_rec *o;
} dem_qhead;

/* Offsets into a dem_geo record, in doubles (the pair loop gathers the
 * records' fields with one index per floe: DEM_GEO_STRIDE * i) */
#define DEM_GEO_STRIDE ((int)(sizeof(dem_geo) / sizeof(double)))
#define DEM_GEO_X ((int)(offsetof(dem_geo, x) / sizeof(double)))       /* x.x, x.y, x.z */
#define DEM_GEO_ROUT ((int)(offsetof(dem_geo, rout) / sizeof(double)))
#define DEM_GEO_N ((int)(offsetof(dem_geo, n) / sizeof(double)))       /* n.x, n.y, n.z */
_Static_assert(sizeof(dem_geo) % sizeof(double) == 0 && offsetof(dem_geo, x) % sizeof(double) == 0 &&
                   offsetof(dem_geo, rout) % sizeof(double) == 0 && sizeof(ij_vec3) == 3 * sizeof(double),
               "dem_geo: doubles only, x as three consecutive doubles");

/* What one floe's force evaluation sums (gather_floe, dem_floe_walls,
 * dem_fluid) and its integration reads: on the stack of the floe's pass,
 * not in per-floe arrays (docs/model.md part 3, section 8: one pass per floe). */
typedef struct {
    ij_vec3 *fk;                    /* N, force of each kind: the floe's DEM_F_NKIND entries
                                     * of struct dem's fk (kept: dem_floe_force) */
    ij_vec3 fe, fd, ft, te, td, tt; /* contacts (pairs, bed, walls, piers): elastic, damping,
                                     * tangential forces, and their torques about the centre */
    ij_vec3 ff;                     /* N, water force (buoyancy, pressure, seepage, drag) */
    double eel, eelt;               /* J, stored normal / tangential energy (walls + half of pairs) */
    double ovl;                     /* m, largest overlap */
    double vsub;                    /* m^3, submerged volume */
    double zext;                    /* m, R1 sqrt(1 - n_z^2) + R2, the floe's half height:
                                     * set by dem_floe_walls, read by dem_fluid */
} dem_floe_acc;

/* The floe pass's sums over one block of DEM_BLOCK consecutive floes, in
 * index order; dem_step adds the blocks in order. */
#define DEM_BLOCK 64
typedef struct {
    double imp[3 * DEM_F_NKIND];    /* N, sum of the floes' fk */
    double e_el, e_t, w_damp, w_tan, w_fluid; /* J */
    double ovl;                     /* m, largest overlap */
    double fail_ovl;                /* m, the failing floe's overlap */
    double fail_disp;               /* m, the failing floe's reach in its step (0: it failed
                                       on its overlap or a non-finite position) */
    int touch;                      /* touching pairs of the block's floes as first floe */
    int rebuild;                    /* a floe moved more than skin/2 since the list build */
    int fail;                       /* first floe overlapping too much or not finite, or -1 */
    int pier;                       /* a floe holds a pier slot */
    int ndrag;                      /* entries in drag_sec/drag_x from b * DEM_BLOCK */
} dem_block;

/* Bed triangle with its plane, and what the barycentric test of a point's
 * projection needs: edges e0 = b - a, e1 = c - a, their Gram matrix
 * (d00 d01; d01 d11) and 1 / its determinant (NaN when degenerate). */
typedef struct {
    ij_vec3 a, b, c, n;
    ij_vec3 e0, e1;
    double d00, d01, d11, inv;
} dem_tri;

/* A planar stretch of bed: the plane through o with unit normal n (n.z > 0);
 * the projection of a point at |height| <= hlim lands where the bed is this
 * plane (dem_bed_build checks it). */
typedef struct {
    ij_vec3 n, o;
    double hlim;
} dem_bed_plane;

struct dem {
    /* ---- hot: what every step reads or writes ---- */
    /* the step's constants */
    double rho_i, rho_w, g;
    double dt, t;
    long long step;
    double zeta;              /* damping ratio from the restitution */
    double sqrt_kt_ratio;     /* sqrt(k_t / k_n) */
    double hz_k[2], hz_cc[2], hz_ktr, hz_ctr; /* Hertz-Mindlin constants (dem_law_hertz.h) */
    double shadow_cos;        /* cos(shadow_angle) of the exposure cone */
    double rim6_cos[6], rim6_sin[6]; /* bed sample directions (k 60 deg) */
    int nthreads;

    /* floes: hot SoA (every step) */
    int n, cap;
    int *id;
    double *r1, *r2, *mass, *inv_m, *i1, *i3, *vol, *rout;
    ij_vec3 *x, *v, *wb, *ww;      /* position, velocity (half step), body/world ang. velocity */
    ij_quat *q;
    ij_vec3 *ex, *ey, *ez;         /* body axes in world (cached from q) */
    dem_geo *geo;                  /* packed copy for the pair loop */
    /* what a floe's pass sums and integrates with lives in a dem_floe_acc on
     * the pass's stack; of it only these are kept (dem_floe_force,
     * dem_floe_fluid_torque: the last step's) */
    ij_vec3 *tf;                   /* N m, world torque of the water */
    ij_vec3 *fk;                   /* [n*DEM_F_NKIND] force of each kind this step */
    ij_vec3 *hbed, *hbar, *hwl, *hwr, *hup; /* tangential springs: bed, barrier, side walls, upstream end */
    int *pslot_k;                  /* [n*DEM_NPSLOT] pier index or -1 */
    ij_vec3 *pslot_h, *pslot_f, *pslot_x; /* spring, force on ice, contact point */
    ij_vec3 *xbuild;               /* position at the last list build */
    dem_water *wat;                /* water at the centre (valid unless water_stale) */
    unsigned char *held, *exposed; /* held: DEM_HELD | DEM_ASLEEP bits */
    dem_sleep_rec *slp;            /* what sleep needs of each floe */
    unsigned char *wnear;          /* 1: a plane wall's spring (hwr, hwl, hup, hbar) may be nonzero
                                    * (the floe was within reach of one at its last evaluation) */
    /* the floe pass's sums, per block of DEM_BLOCK floes (fixed blocks, summed
     * in block order: the same bits for any thread count) */
    dem_block *blk;
    int blk_cap;                   /* entries of blk */
    int *drag_sec;                 /* [blk_cap*DEM_BLOCK] section of each floe with x drag, per block */
    double *drag_x;                /* N, its drag along x (DEM_F_DRAG .x) */

    /* sums over all floes of the last step (blocks in order) and since the start */
    double e_el, e_t;              /* J, stored normal / tangential energy at the last force evaluation */
    double w_damp, w_tan, w_fluid; /* J, work of damping, tangential and water forces since the start */
    double e_in, e_out;            /* energies brought in / carried out */
    double e_tan0;                 /* tangential stored energy at start (0) */
    double e0;                     /* K + U + E_el at the start (set at the first step) */
    int e0_set;

    /* pair list (Verlet list with skin: the contact candidates), sorted by (i, j) */
    int np, pcap;
    int *pi, *pj;
    ij_vec3 *ph;                   /* tangential spring (force on i), persistent */
    dem_pair_rec *pout;            /* [pcap], 64-byte aligned */
    unsigned char *ptouch;         /* the pair's touch flag (DEM_PAIR_TOUCH) */
    int *adj_start, *adj;          /* CSR: pairs of each floe */
    int need_rebuild;
    int ntouch;
    int water_stale;               /* wat and geo[].rel must be recomputed before the step */
    int *pgi, *pgj;                /* [np rounded up to 4]: DEM_GEO_STRIDE * pi, * pj (0 past np) */
    /* shadow neighbours (exposure rule): CSR per floe, both directions,
     * every floe within shadow_distance (R_out,i + R_out,j) + skin at the
     * build; each floe's list padded to a multiple of 4 with itself (which
     * never shadows: dab = 0) */
    int *nbr_start;                /* [n + 1] */
    int *nbr_g;                    /* DEM_GEO_STRIDE * j */
    double *nbr_lim2;              /* L_ij^2, L_ij = shadow_distance (R_out,i + R_out,j) */
    int *nbr_hint;                 /* [n]: offset in i's list of the block of 4 holding its last shadower */
    /* per block c of 4 list pairs, DEM_PC_N rows of 4 (lane l: pair 4 c + l;
     * 0 past np): what the pair loop's tests need of the radii, computed
     * once at the build (radii do not change) */
    double *pconst;
    double *nbuild;                /* per block of 4 floes (lane l: floe 4 b + l), 8 rows of 4:
                                    * geo.n (x, y, z) at the last list build,
                                    * skin^2 / (4 R1^2) (INFINITY past the last floe),
                                    * geo.x (x, y, z) at the build, R1 */
    int nbuild_n;                  /* floes at the last list build */
    int pnear;                     /* pairs 0 .. pnear-1: the near part of the list; the far
                                    * pairs follow (each part in (i, j) order) */
    dem_qhead *qhead;              /* [np]: pi, pj, p, &ph[p], &pout[p] */
    /* the fused step (dem_step): the pairs of a group of consecutive floes
     * as ranges of the list, made at the build ([n + 1] each) */
    int *pa_near;                  /* first near pair (p < pnear) whose first floe is >= i */
    int *pa_far;                   /* first far pair (p >= pnear) whose first floe is >= i */
    int *pa_low;                   /* the lowest first floe of the pairs whose second floe is
                                    * >= m (n when there is none): the pairs that read floes
                                    * >= m have first floes in pa_low[m] .. */
    int far_awake;                 /* tests only: evaluate the far pairs every step (no skip) */
    double *hmove;                 /* [n + 4] m, |x - x_build| + R1 |n - n_build|: how far a
                                    * point of the floe's core disk may be from where it was
                                    * at the build (list_moved, every step) */

    /* bed */
    int ntri;
    dem_tri *tri;
    double gx0, gy0, gcs, ginv;    /* grid origin, cell size, 1 / cell size */
    int gnx, gny;
    int *gstart, *gitem;           /* CSR triangle lists per cell */
    double *gzmax;                 /* highest bed point within reach of the cell (grown by a floe radius) */
    double *gzmax_s;               /* highest vertex of the triangles listed in the cell (grown by a sample radius) */
    /* the sample grid: gsub x gsub sub-cells a cell (same origin), each
     * listing the triangles within a sample's reach of it (the cell's list
     * restricted, in the same order): the nearest-point search of a sample
     * (bed_nearest_in) and its height bound */
    int gsub, snx, sny;
    double bed_reach_s;            /* m, a sample's listing reach: R2max + skin */
    double sinv;                   /* 1 / sub-cell size */
    int *sstart, *sitem;           /* CSR triangle lists per sub-cell */
    double *szmax_s;               /* highest vertex of the triangles listed in the sub-cell */
    int *gplane;                   /* per cell: index into bpl of the plane under every floe
                                      centred in the cell (docs/model.md part 3, "Planar bed");
                                      -2 - index: the cell alone is planar; -1: not planar */
    dem_bed_plane *bpl;            /* planes of the planar cells */
    int nbpl;                      /* entries of bpl */
    double bed_rmax;               /* m, largest core radius the planes were checked for */
    double pier_box[4];            /* m, x0 x1 y0 y1 of the pier axes grown by the largest pier radius */
    double bed_zmax;               /* m, max of gzmax (-inf without a bed): the floes' first bed test */
    double wall_yr, wall_yl, wall_xup; /* m, side walls (no channel) and upstream end; +-inf: absent */
    int walls_general;             /* a channel or piers (dem_bed_build): dem_floe_walls' every-case path */
    double bed_ekt;                /* 1/(2 k_t) (0 when k_t = 0; dem_bed_build): the bed spring's energy
                                      per |h|^2, 1/(N/m) */
    double bed_zreach;             /* m, bed_zmax + skin (dem_bed_build): dem_floe_walls' first bed test */
    double wall_xbar;              /* m, the barrier's chainage while barrier_on, else +inf (set with
                                      barrier_on, dem_place.c): dem_floe_walls' barrier distance */

    /* side walls (glass walls at the bank tops) */
    const ij_channel *ch;
    double wall_ymin, wall_ymax;   /* used when ch == NULL */

    /* sections */
    int nsec, nsub;
    double *sx;
    double sx_inv_dx;              /* (nsec - 1) / (sx[nsec-1] - sx[0]): first guess of a section index, 1/m */
    ij_flow_sections flow;
    double *pore_v;                /* [nsec] m/s, pore velocity v_p of the flow's seepage force
                                      on ice at rest, porous_force = c v_p|v_p| (dem_set_flow) */
    double porous_c;               /* c of the seepage law (ij_porous_coef), N s^2/m^5 */
    double porosity_max;           /* the seepage law's porosity cap (flow.porosity_max) */
    int mean_surfaces;             /* eq 7 on the mean surfaces (channel.ice_surfaces: mean) */
    double *sec_drag;              /* window impulse of the ice on the water, N s */
    int water_uniform;             /* every section has the same stage, velocity, porous force
                                      and slope (dem_water_prepare): dem_water_at needs no index */
    double water0[5];              /* section 0's stage, velocity, pore velocity, slope, shear (copied by
                                      dem_water_prepare): dem_water_at's values when water_uniform */
    double rho_w_g;                /* rho_w g (dem_water_prepare): the buoyancy per submerged m^3, N/m^3 */

    /* structure */
    int barrier_on;
    double *pier_zbase;            /* [npier] m, bed under each pier axis */


    /* window diagnostics */
    double win_t0;
    ij_vec3 win_p0;                /* momentum at window start */
    ij_vec3 win_pflux;             /* momentum carried out - brought in during window */
    double *win_pier_imp;          /* [npier*3] N s */
    double *win_pier_mom;          /* [npier] N m s */
    double win_maxovl;
    double step_reach;             /* m, the farthest a floe's point may move in one step
                                      (dem.c step_reach_bound) */
    ij_vec3 win_imp[DEM_F_NKIND];  /* N s, impulse of each kind on all floes in the window */

    /* buoyancy quadrature */
    double *qcos, *qsin;           /* [azimuth] */
    double qcore_x[2], qcore_w[2]; /* Gauss on [0,1] in u = (r/R1)^2 */
    double *qrim_x, *qrim_w;       /* Gauss on [0,1] in theta/(pi/2) */


    /* the threads' split of the fused step (step_fused, pipe_split): each
     * pass block's wall time in the pipeline (its pairs and its floe pass),
     * smoothed over steps; valid once every block of cost_n floes has been
     * timed. The split changes no result, only which thread does what. */
    double *blk_cost;              /* [blk_cap] s */
    int cost_n, cost_valid;

    /* sleeping floes (dem_sleep.c): derived from the held bits and the list
     * (dem_sleep_refresh, when sleep_dirty) */
    int sleep_dirty;               /* the sleep set, the list or the floes changed */
    int nasleep;                   /* floes asleep */
    unsigned char *blk_closed;     /* [blk_cap] the block's floes all sleep and no pair links
                                      them to an awake floe: its pairs and pass are skipped */
    int blk_closed_cap;
    int *bnd;                      /* list pairs linking a sleeping and an awake floe */
    int nbnd, bnd_cap;

    /* ---- cold: the scene, preparation and feeding, and what the services
     * read between windows ---- */
    ij_ice_scene P;                /* the scene's ice keys (the step reads a few of them:
                                      skin, max_overlap, shadow and sleep keys) */
    int next_id, entered, left;    /* the next floe's id; floes fed and gone since the start */
    double barrier_off_t;          /* s, when the barrier was removed (NaN while it stands or
                                      without one) */
    int barrier_reason;            /* why it was removed: a DEM_RELEASE_* (dem_release.h), kept
                                      here so a checkpoint carries it */
    /* the initial pack and the feed */
    int pack_pending;
    int nsize;                     /* sizes drawn per id up front */
    double *size_r1, *size_r2;
    double feed_credit;
    unsigned long long rng;
    /* the window's diagnostics and the last aggregation (dem_get_ice) */
    dem_diag diag;
    ij_ice_sections ice_out;       /* last aggregation */
    int failed;                    /* a step failed: every later call refuses */
    double tph[5];                 /* s, wall time of the step's phases */
    long long slept, woken;        /* floes put to sleep and woken since the start (log) */
};

/* Lower bound of the squared distance between two core disks (centres ca,
 * cb = ca + dab, unit normals na, nb, radii Ra, Rb), exact (no estimate):
 * every point of disk B lies at a height dab.na +- Rb sqrt(1 - (na.nb)^2)
 * above A's plane, and its projection on that plane within |u| +- Rb of A's
 * axis (u: dab in A's plane); every point of A is in the plane within Ra of
 * ca. The normal and in-plane parts of pb - pa are orthogonal, so
 *   |pb - pa|^2 >= max(0, |dab.na| - Rb s)^2 + max(0, |u| - Ra - Rb)^2.
 * tests/dem/test_numerics.c checks it against converged projections. */
static inline double dem_disk_dist2_lower(ij_vec3 dab, ij_vec3 na, ij_vec3 nb, double Ra, double Rb)
{
    double hn = v3_dot(dab, na), cab = v3_dot(na, nb);
    double u2 = v3_norm2(dab) - hn * hn;
    double sab2 = 1.0 - cab * cab;
    double lv = fabs(hn) - Rb * sqrt(sab2 > 0 ? sab2 : 0.0);
    double lh = sqrt(u2 > 0 ? u2 : 0.0) - (Ra + Rb);
    return (lv > 0 ? lv * lv : 0.0) + (lh > 0 ? lh * lh : 0.0);
}

/* dem_contact.c, dem_walls.c */
int dem_pair_contact(const dem *d, int i, int j, ij_vec3 *hist, dem_contact_out *o);
/* n candidate pairs at once, those past the bounding-sphere test (the same
 * result per pair as dem_pair_contact, whatever the batch): pair k is
 * p = pidx[k] (k when pidx is NULL), floes pi[p], pj[p], records ph[p],
 * pout[p]; touch[p] |= DEM_PAIR_TOUCH when it touches */
void dem_pair_contact_batch(const dem *d, int n, const int *pi, const int *pj, const int *pidx, ij_vec3 *ph,
                            dem_pair_rec *pout, unsigned char *touch);
/* the list's pairs in its blocks of four c0 .. c1-1 (pairs 4 c0 .. min(4 c1,
 * np) - 1): each pair's result as dem_pair_contact's, into d->ph, d->pout,
 * d->ptouch (those pairs' entries only) */
void dem_pair_list(const dem *d, int c0, int c1);
/* the list's pairs lo0 .. hi0-1, then lo1 .. hi1-1 (any bounds, not aligned to
 * the blocks of four: lanes outside are neither read nor written), each
 * pair's result as dem_pair_contact's; the queues flushed at the end (every
 * pair of the call evaluated when it returns) */
void dem_pair_ranges(const dem *d, int lo0, int hi0, int lo1, int hi1);
void dem_floe_walls(dem *d, int i, dem_floe_acc *a);
int dem_bed_height(const dem *d, double x, double y, double *z);
int dem_bed_build(dem *d, const double *tri, int ntri);
void dem_combine(const dem *d, int na, const ij_vec3 *pt, const ij_vec3 *nrm, const double *gap,
                 ij_vec3 ca, ij_vec3 va, ij_vec3 wa, double ma, ij_vec3 cb, ij_vec3 vb, ij_vec3 wb,
                 double mb, double mu, ij_vec3 *hist, dem_contact_out *o);

/* dem_place.c: a new random stream from `seed` for what comes next (a restart with
 * another seed, dem_checkpoint.c): the generator, and the sizes drawn up front
 * of the ids not handed out yet */
void dem_reseed(dem *d, unsigned long long seed);
/* dem_floes.c: room for cap floes in every per-floe array (dem_checkpoint.c) */
int dem_floes_reserve(dem *d, int cap);

/* dem_integrate.c: the water at floe i's centre, as after its integration (floe_water) */
void dem_floe_water(dem *d, int i);

/* dem_sleep.c (docs/model.md part 3, "Sleeping floes"; off unless
 * ice.numerics.sleep.enabled) */
/* the closed blocks and the boundary pairs, when sleep_dirty (a step's start) */
int dem_sleep_refresh(dem *d);
/* after a step: wake the sleepers an awake, moving floe touches */
void dem_sleep_step(dem *d);
/* at a window's end (T: its length): the still times; still islands to sleep */
void dem_sleep_window(dem *d, double T);
/* after the flow changed: wake the sleepers whose water changed */
void dem_sleep_water(dem *d);
/* wake every floe (the barrier went, ...) */
void dem_wake_all(dem *d);
static inline int dem_block_closed(const dem *d, int bi)
{
    return d->nasleep > 0 && !d->sleep_dirty && d->blk_closed[bi];
}

/* dem_fluid.c */
/* Water forces on floe i; H, U, vp, S: dem_water_at at its centre. */
void dem_fluid(dem *d, int i, double H, double U, double vp, double S, dem_floe_acc *a);
void dem_gauss01(int n, double *x, double *w);
void dem_water_at(const dem *d, double x, double *H, double *U, double *vp, double *S, double *sh);
/* After the flow's sections change: what dem_water_at keeps of them (water_uniform) */
void dem_water_prepare(dem *d);

/* Every per-floe array of struct dem, for code that must touch all of them
 * (grow, compact, permute): F(name) for one element per floe, FK(name, k) for
 * k elements per floe. A new per-floe array is added here once. */
#define DEM_FLOE_ARRAYS(F, FK)                                                                \
    F(id); F(r1); F(r2); F(mass); F(inv_m); F(i1); F(i3); F(vol); F(rout);                   \
    F(x); F(v); F(wb); F(ww); F(q); F(ex); F(ey); F(ez); F(geo); F(tf);                       \
    FK(fk, DEM_F_NKIND); F(hbed); F(hbar); F(hwl); F(hwr); F(hup);                            \
    FK(pslot_k, DEM_NPSLOT); FK(pslot_h, DEM_NPSLOT); FK(pslot_f, DEM_NPSLOT);                \
    FK(pslot_x, DEM_NPSLOT);                                                                  \
    F(xbuild); F(wat); F(held); F(exposed); F(wnear); F(slp);


/* ---- shared between the DEM's files ---------------------------------------- */

/* p grown to n elements (NULL when out of memory; the caller checks) */
#define GROW(p, n) ((p) = realloc((p), (size_t)(n) * sizeof *(p)))

/* floe i's axes, world angular velocity and pair-loop record from q, wb, x;
 * after its orientation or position changes */
static inline void refresh_axes(dem *d, int i)
{
    ij_vec3 ex, ey, ez;
    q4_axes(d->q[i], &ex, &ey, &ez);
    d->ex[i] = ex;
    d->ey[i] = ey;
    d->ez[i] = ez;
    ij_vec3 w = d->wb[i]; /* body -> world with the axes just computed */
    d->ww[i] = v3_axpy(v3_axpy(v3_scale(ex, w.x), w.y, ey), w.z, ez);
    dem_geo *g = &d->geo[i];
    g->x = d->x[i];
    g->n = ez;
}

#ifdef ICEJAM_VALIDATE
#include <stdlib.h>
#include "ij_log.h"
/* A validate build's assertions (cmake -DICEJAM_VALIDATE=ON): a broken
 * invariant aborts with what, which floe and when. */
#define DEM_ASSERT(cond, ...)                                                                           \
    do {                                                                                                \
        if (!(cond)) {                                                                                  \
            ij_error("dem validate: " __VA_ARGS__);                                                     \
            abort();                                                                                    \
        }                                                                                               \
    } while (0)
#endif

/* floe i's kinetic energy, translation and rotation (body frame: I1 about
 * the in-plane axes, I3 about the axis), J; and its potential energy m g z,
 * J: the energy book's (sum_energy) and the feed's and outflow's
 * (floe_energy) */
static inline double dem_floe_kinetic(const dem *d, int i)
{
    const ij_vec3 w = d->wb[i];
    return 0.5 * d->mass[i] * v3_norm2(d->v[i]) + 0.5 * (d->i1[i] * (w.x * w.x + w.y * w.y) + d->i3[i] * w.z * w.z);
}
static inline double dem_floe_potential(const dem *d, int i) { return d->mass[i] * d->g * d->x[i].z; }

/* dem_floes.c */
int add_floe_raw(dem *d, double R1, double R2, ij_vec3 x, ij_vec3 v, ij_quat q, ij_vec3 wb);
void remove_floes(dem *d, const unsigned char *gone);
/* dem_place.c */
void feed(dem *d);
int place_pack(dem *d);
int world_changes(dem *d);
/* dem_list.c */
int build_list(dem *d);
int sort_floes(dem *d);
void moved_block(dem *d, int bi);
/* dem_exposure.c: exposed[i] of the floes i0 .. i1-1 */
void dem_exposure_range(dem *d, int i0, int i1);
/* dem_integrate.c */
/* floe i's forces into a (gather_floe, not inlined: the first step) */
int dem_gather_floe(dem *d, int i, dem_floe_acc *a);
void pass_block(dem *d, int bi, const dem_floe_acc *pre);
void closed_block(dem *d, int bi);

#endif
