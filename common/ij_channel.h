/* Channel geometry: sections along a straight centreline.
 *
 * Axes: x downstream along the centreline (chainage, 0 at the upstream end),
 * y across, positive towards the left bank (looking downstream), z up.
 * Every section i has a profile of np points (y_k, z_k), y increasing, the
 * first and last points being the bank tops. Prismatic shapes are built
 * exactly; surveyed sections (CSV) are reinterpolated at the scene spacing,
 * each profile resampled at np points evenly spaced in y between its banks,
 * and linearly interpolated in chainage between the surveyed sections. */
#ifndef IJ_CHANNEL_H
#define IJ_CHANNEL_H

struct ij_scene;

typedef struct ij_channel {
    int n;            /* sections */
    double dx;        /* m, spacing */
    double length;    /* m */
    double *x;        /* [n] chainage, m */
    double *z_bed;    /* [n] lowest bed point, m */
    double *z_bank;   /* [n] lower of the two bank tops, m */
    double *width;    /* [n] top width at z_bank, m */
    double *n_bed;    /* [n] Manning n of the bed */
    int np;           /* points per profile */
    double *py;       /* [n*np] profile y, m */
    double *pz;       /* [n*np] profile z, m */
} ij_channel;

/* Wetted geometry of a section below stage H (exact for the polyline). */
typedef struct {
    double area;      /* m^2 */
    double perimeter; /* m, wetted bed length */
    double top_width; /* m, width of the water surface */
    double y_left, y_right; /* m, extent of the water surface */
} ij_wet;

/* Build from the scene. Returns 0, or -1 with an error naming the file/key. */
int ij_channel_build(const struct ij_scene *s, ij_channel *ch);
void ij_channel_free(ij_channel *ch);

void ij_section_wet(const ij_channel *ch, int i, double H, ij_wet *w);

/* Bed elevation under (x, y), interpolated from the profiles (the DEM bed).
 * Outside the channel in y: the bank top of the nearest side. */
double ij_channel_bed_z(const ij_channel *ch, double x, double y);

/* Section index i and weight w with x = (1-w) x_i + w x_{i+1}, clamped. */
void ij_channel_locate(const ij_channel *ch, double x, int *i, double *w);

/* The bed as triangles between adjacent profiles: 2 (np-1) (n-1) triangles,
 * each 9 doubles (three vertices x, y, z), counter-clockwise seen from above
 * (normals point up, into the water). *tri is malloc'ed. */
int ij_channel_triangles(const ij_channel *ch, double **tri, int *ntri);

#endif
