/* The scene: everything a run needs, read from one YAML file.
 *
 * Both services load the whole scene with ij_scene_load(), so both validate the
 * same file the same way and agree on its hash (checked in the start
 * handshake). The top-level keys, the time, coupling, channel and gauges are
 * parsed in scene.c; the `flow` section in scene_flow.c (flow service's keys);
 * the `ice`, `structure` and `prescribed_flow` sections in scene_ice.c (DEM's
 * keys). docs/scene.md documents every key with its unit. */
#ifndef IJ_SCENE_H
#define IJ_SCENE_H

#include <stdint.h>

#include "ij_cfg.h"
#include "ij_scene_flow.h"
#include "ij_scene_ice.h"

struct ij_channel;

#define IJ_NAME_LEN 64
#define IJ_PATH_LEN 4096
/* Bounds on what a scene can ask for, checked when it loads (a scene within
 * them runs; beyond them it is refused naming the key):
 * sections along the channel (300 km at the paper's 3 m), and coupling
 * windows (10^8: 115 days at 0.1 s). */
#define IJ_MAX_SECTIONS 100000
#define IJ_MAX_WINDOWS 100000000
/* Floe ids (the snapshot capacity, ice.max_floes; 125 times the paper-scale
 * scene's 8000 floes), and the bytes a run may write into its results or its
 * log (ij_scene_output_bytes): 10 GB, 200 times the paper-scale scene. */
#define IJ_MAX_FLOES 1000000
/* Points of a surveyed channel's profiles, sections x channel.profile_points
 * (360 times the paper-scale survey's 278 x 41; its bed triangles then take
 * 0.6 GB). */
#define IJ_MAX_BED_POINTS 4000000
#define IJ_MAX_OUTPUT_BYTES 1e10

/* implicit: each window iterated to a fixed point of the interface values
 * (coupling.implicit; docs/model.md, "Implicit coupling") */
typedef enum { IJ_SCHEME_GAUSS_SEIDEL = 0, IJ_SCHEME_JACOBI = 1, IJ_SCHEME_IMPLICIT = 2 } ij_scheme;

/* coupling.implicit (with coupling.scheme: implicit) */
typedef struct {
    double tolerance;         /* relative residual of a window's fixed point accepted (-) */
    int max_iterations;       /* evaluations of a window at most; more is an error */
    int reuse;                /* earlier windows whose IQN-ILS columns are kept */
    double relaxation;        /* under-relaxation of the first step of a window (0..1] */
} ij_implicit;

typedef enum {
    IJ_SHAPE_RECTANGULAR = 0,
    IJ_SHAPE_TRAPEZOIDAL = 1,
    IJ_SHAPE_SURVEY = 2
} ij_shape;

typedef struct {
    double length;        /* m, upstream end to downstream end (prismatic) */
    double spacing;       /* m, section spacing (3 m in the paper) */
    double slope;         /* bed slope, m/m, positive falling downstream */
    double z_downstream;  /* m, bed (lowest point) at the downstream end */
    double manning_n;     /* bed Manning n, s m^-1/3 */
    int shape;            /* ij_shape */
    double bottom_width;  /* m, rectangular width or trapezoid bottom width */
    double side_slope;    /* trapezoid banks: horizontal m per vertical m */
    double bank_height;   /* m, bank top above the lowest bed point */
    char survey_path[IJ_PATH_LEN]; /* CSV "chainage,y,z", resolved against the scene folder */
    int profile_points;   /* points per reinterpolated surveyed profile */
    int subsections;      /* transverse subsections for eqs 7-10 */
    int ice_surfaces;     /* eq 7's top and bottom surfaces of a subsection: 0 the
                             envelope of its floes, 1 their mean surfaces */
} ij_channel_spec;

typedef struct {
    char name[IJ_NAME_LEN];
    double chainage;      /* m from the upstream end */
} ij_gauge;

typedef struct ij_scene {
    char path[IJ_PATH_LEN];   /* as given */
    char dir[IJ_PATH_LEN];    /* folder of the scene file (relative paths) */
    char *text;               /* the file's text (stored as an attribute of /) */
    uint64_t hash;            /* FNV-1a 64 of the text and any files it names */
    uint64_t files_hash;      /* FNV-1a 64 of the files it names (IJ_FNV_OFFSET: none) */
    uint64_t restart_hash;    /* ij_scene_restart_hash: what a checkpoint must match */
    char name[IJ_NAME_LEN];
    unsigned long long seed;

    /* time */
    double duration;          /* s */
    double dt_couple;         /* s, coupling window */
    double output_interval;   /* s, state rows in results (multiple of dt_couple) */
    double snapshot_interval; /* s, floe snapshots */
    double checkpoint_interval; /* s, checkpoint every this long (0: none; multiple of dt_couple) */
    int checkpoint_at_release; /* 1: a checkpoint at the end of the window the barrier is removed in */
    double restart_perturbation; /* m/s, checkpoint.restart_perturbation: a restart with another
                                    seed than its checkpoint's perturbs every floe's velocity by
                                    up to this much (0: none) */

    /* coupling */
    int scheme;               /* ij_scheme */
    ij_implicit implicit;     /* coupling.implicit: read with scheme implicit only */
    double resend_timeout;    /* s, ask again for a missing state after this */
    double silent_limit;      /* s, a partner silent this long ends the run */
    /* coupling.window: windows that control their own error (ij_couple_window.h) */
    int window_adaptive;      /* 0: every window is time.dt_couple */
    double window_tolerance;  /* -, target of the window's error estimate */
    double window_min, window_max; /* s, whole multiples of time.dt_couple */
    double window_safety, window_shrink, window_grow; /* the controller's factors */

    ij_channel_spec channel;
    int ngauges;
    ij_gauge *gauges;

    /* which parts the scene has (decides which services run) */
    int has_ice;              /* an `ice` section: the DEM runs */
    int has_prescribed_flow;  /* a `prescribed_flow` section: no flow process */

    ij_flow_scene flow;
    ij_ice_scene ice;

    ij_cfg cfg;               /* kept for the parsers' error reporting */
} ij_scene;

/* Load and validate. Returns 0, or -1 after printing "FILE:LINE: key 'K': ..." */
int ij_scene_load(ij_scene *s, const char *path);
/* Same from a string (tests); `dir` resolves relative paths. */
int ij_scene_load_string(ij_scene *s, const char *name, const char *text, const char *dir);
void ij_scene_free(ij_scene *s);

/* Refuse a set-up after loading (a model that cannot run what the scene
 * asks): prints "FILE:LINE: key 'PATH': what" with ij_error, the line of the
 * key (or of its deepest ancestor in the file, the key named as given), and
 * returns -1. For a model's create(): the refusal names file, line and key. */
int ij_scene_refuse(const ij_scene *s, const char *path, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));

/* What can only be checked once the channel is built (a survey's length is
 * known only then): gauges, the pack, the feed, the outflow, the piers and
 * the barrier inside the channel, and the output size within
 * IJ_MAX_OUTPUT_BYTES. ij_channel_build calls it last. Returns 0, or -1
 * after an ij_scene_refuse naming the key. */
int ij_scene_check_channel(const ij_scene *s, const struct ij_channel *ch);

/* Estimated bytes a run of the scene on `nsections` sections writes: its
 * results file (state rows every output_interval, floe snapshots of
 * ice.capacity floes every snapshot_interval) and, for a coupled run (ice and
 * flow), its message log (every window's states, the snapshots again).
 * `detail` (may be NULL) receives a one-line account for messages. */
void ij_scene_output_bytes(const ij_scene *s, int nsections, double *results, double *log,
                           char *detail, size_t detailsize);

/* Print (ij_info) that estimate before a run starts and in --check. */
void ij_scene_output_note(const ij_scene *s, const struct ij_channel *ch);

/* Resolve a path named in the scene against the scene's folder. */
void ij_scene_resolve(const ij_scene *s, const char *rel, char *out, size_t outsize);
/* The whole file, NUL-terminated (malloc'ed; *len its size if len), or NULL
 * with errno set. */
char *ij_scene_read_file(const char *path, size_t *len);

/* The hash a checkpoint records and a restart must match: FNV-1a 64 of every
 * scalar of the scene as "path=value" lines in file order, except the keys a
 * restart may change (ij_scene_restart_keys), then of the files the scene
 * names. So a release may run longer or with another seed than the
 * preparation that wrote its checkpoint, and nothing else may differ. */
uint64_t ij_scene_restart_hash(const ij_scene *s);
/* Those keys, as text for messages: "name, seed, time.duration, ...". */
const char *ij_scene_restart_keys(void);

/* FNV-1a 64-bit, continued from h (start with IJ_FNV_OFFSET). */
#define IJ_FNV_OFFSET 14695981039346656037ULL
uint64_t ij_fnv1a(uint64_t h, const void *data, size_t n);

/* The ice sections against the built channel (scene_ice.c; part of
 * ij_scene_check_channel). */
int ij_scene_ice_check_channel(const ij_scene *s, const struct ij_channel *ch);

/* Section parsers (scene_flow.c, scene_ice.c). They read their keys from the
 * top-level map `root`, may use the already-parsed time/channel fields of s,
 * and report errors through s->cfg. Return 0 or -1. */
int ij_scene_flow_parse(ij_scene *s, const ij_node *root);
void ij_scene_flow_free(ij_flow_scene *f);
int ij_scene_ice_parse(ij_scene *s, const ij_node *root);
void ij_scene_ice_free(ij_ice_scene *ice);

#endif
