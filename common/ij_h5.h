/* HDF5 results writer, shared by the standalone services and icejam-export,
 * so every producer writes the same names (docs/outputs.md).
 *
 * Time series are extendible chunked datasets: ij_h5_append() adds one row
 * ([n], [n,3], ... per time) and creates the dataset and its groups on first
 * use. After each append batch, ij_h5_flush() makes the file consistent on
 * disk, so a run that fails later loses nothing it already recorded.
 *
 * Every dataset gets the attribute `units` (UDUNITS-2 spelling, "1" for a
 * pure number) from one table (ij_h5_units, h5.c) when it is created; a name
 * the table does not know is refused, so no dataset is written without its
 * unit. The time datasets also get `rows` (what their first row is), and at
 * ij_h5_close every time dataset becomes an HDF5 dimension scale attached to
 * dimension 0 of the series it times. */
#ifndef IJ_H5_H
#define IJ_H5_H

#include <stddef.h>
#include <stdint.h>

typedef struct ij_h5 ij_h5;

/* Create (truncate) a results file; `scene_text` (may be NULL) is stored as the
 * string attribute "scene" of "/". NULL on failure (message printed). */
ij_h5 *ij_h5_create(const char *path, const char *scene_text);
/* Attach the time scales, then close; 0 or -1 (message printed). */
int ij_h5_close(ij_h5 *h);
int ij_h5_flush(ij_h5 *h);

/* The unit of a dataset name ("/gauges/NAME/stage" matches "/gauges/ * /stage"),
 * NULL if the table has none. */
const char *ij_h5_unit_of(const char *name);

/* A fixed dataset of doubles: rank 1..3, dims given. */
int ij_h5_write(ij_h5 *h, const char *name, const double *data, int rank, const size_t *dims);
int ij_h5_write_int(ij_h5 *h, const char *name, const int *data, int rank, const size_t *dims);
/* Append one row of shape rowdims[0..rowrank-1] (rowrank 0 = a scalar row). */
int ij_h5_append(ij_h5 *h, const char *name, const double *row, int rowrank, const size_t *rowdims);
/* The same for integer counters (stored as int64). */
int ij_h5_append_int(ij_h5 *h, const char *name, const int64_t *row, int rowrank,
                     const size_t *rowdims);
/* Attributes on a group or dataset (created if missing: a group). */
int ij_h5_attr_double(ij_h5 *h, const char *obj, const char *attr, double v);
int ij_h5_attr_int(ij_h5 *h, const char *obj, const char *attr, int64_t v);
int ij_h5_attr_string(ij_h5 *h, const char *obj, const char *attr, const char *v);

/* One row of every /ice/NAME field of ij_ice_sections, with /ice/time. */
#include "ij_state.h"
int ij_h5_append_ice(ij_h5 *h, double t, const ij_ice_sections *ice);

/* One row of /flow: the state fl at t and the reach's books (ij_state.h's
 * ij_flow_book: water, inflow and outflow volumes, momentum, ice impulse). */
int ij_h5_append_flow(ij_h5 *h, double t, const ij_flow_sections *fl, const ij_flow_book *book);

/* One row of /coupling: a coupling window ending at t_end, its length (s)
 * and its error estimate (ij_couple_window.h; NaN: none). */
int ij_h5_append_window(ij_h5 *h, double t_end, double length, double error);

/* One row of every /gauges/NAME/{stage,discharge}: linear in chainage between
 * the sections x[0..n-1] around each gauge gx[k] (ij_interp_weight); the
 * `chainage` attributes on the first row. discharge may be NULL (not written). */
int ij_h5_append_gauges(ij_h5 *h, const double *x, int n, int ng, const char *const *names,
                        const double *gx, const double *stage, const double *discharge);

/* Section i and weight w of chainage xq among x[0..n-1] (increasing):
 * xq = (1-w) x_i + w x_{i+1}, clamped to the ends. */
void ij_interp_weight(const double *x, int n, double xq, int *i, double *w);

/* One row of the DEM's window diagnostics: /forces, /energy, /dem. */
enum {
    IJ_H5_F_PIERS, IJ_H5_F_BED, IJ_H5_F_BARRIER, IJ_H5_F_DRAG, IJ_H5_F_POROUS,
    IJ_H5_F_PRESSURE, IJ_H5_F_GRAVITY_BUOYANCY, IJ_H5_F_MOMENTUM_RATE, IJ_H5_F_RESIDUAL,
    IJ_H5_NFORCE
};
enum {
    IJ_H5_E_KINETIC, IJ_H5_E_POTENTIAL, IJ_H5_E_ELASTIC, IJ_H5_E_DISSIPATED_NORMAL,
    IJ_H5_E_DISSIPATED_FRICTION, IJ_H5_E_FLUID_WORK, IJ_H5_E_INFLOW, IJ_H5_E_OUTFLOW,
    IJ_H5_E_ERROR, IJ_H5_NENERGY
};
extern const char *const ij_h5_force_names[IJ_H5_NFORCE];   /* /forces/ice/NAME */
extern const char *const ij_h5_energy_names[IJ_H5_NENERGY]; /* /energy/NAME */
typedef struct {
    double time;                      /* s, end of the window */
    double force[IJ_H5_NFORCE][3];    /* N, forces on the ice mass, window means */
    double momentum[3];               /* N s, total ice momentum at `time` */
    int npier;
    const double *pier_force;         /* [npier*3] N */
    const double *pier_moment;        /* [npier] N m */
    double energy[IJ_H5_NENERGY];     /* J (error: 1) */
    int64_t nfloes, ncontacts, entered, left, substeps;
    double max_overlap;               /* m */
} ij_h5_diag_row;
int ij_h5_append_diag(ij_h5 *h, const ij_h5_diag_row *d);

/* One floe snapshot at t: nf id slots (NaN position in an empty slot). Any
 * array but pos may be NULL (not written). */
typedef struct {
    double time;
    int nf;
    const double *pos;       /* [nf*3] m */
    const double *quat;      /* [nf*4] w, x, y, z */
    const double *r1, *r2;   /* [nf] m */
    const double *vel;       /* [nf*3] m/s */
    const double *omega;     /* [nf*3] rad/s */
    const double *fcontact;  /* [nf*3] N, sum of the contact forces on the floe */
    const int *ncontact;     /* [nf] touching contacts of the floe */
} ij_h5_floes_row;
int ij_h5_append_floes(ij_h5 *h, const ij_h5_floes_row *f);

/* Write the /sections group from a channel (chainage, z_bed, z_bank, width,
 * the bank tops y_left/y_right and the profiles). */
struct ij_channel;
int ij_h5_write_sections(ij_h5 *h, const struct ij_channel *ch);

/* Pier p of the scene: its base centre (the axis at the bed) and radius. */
struct ij_scene;
void ij_pier_base(const struct ij_scene *s, const struct ij_channel *ch, int p, double pos[3],
                  double *radius);
/* /structure: every pier's base centre, radius and height above the bed. */
int ij_h5_write_structure(ij_h5 *h, const struct ij_scene *s, const struct ij_channel *ch);

/* Provenance, attributes of "/": what ran and from what (docs/outputs.md). */
typedef struct {
    const char *program;      /* "icejam-flow", ... */
    const char *flow_model;   /* the flow model that ran ("" none, "external" unknown) */
    const char *scene_path;
    uint64_t scene_hash;      /* FNV-1a 64, as in the hello */
    unsigned long long seed;
    const char *command_line; /* NULL: the one ij_set_command_line stored */
} ij_provenance;
int ij_h5_provenance(ij_h5 *h, const ij_provenance *p);
/* The same as one line of the program's log. */
void ij_provenance_log(const ij_provenance *p);
/* `git describe` of the source tree at configure time ("unknown" outside git). */
const char *ij_version(void);
/* argv joined by spaces (arguments with a space or quote in single quotes). */
void ij_command_line(int argc, char **argv, char *out, size_t n);
/* Store the program's command line for ij_h5_provenance (main calls it first). */
void ij_set_command_line(int argc, char **argv);

#endif
