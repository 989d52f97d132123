/* The coupling endpoint: the lockstep protocol between the flow service and
 * the DEM over LCM (docs/protocol.md has the full description, field by field).
 *
 * One endpoint per service. It publishes this service's per-section state each
 * window, blocks until it holds the partner's state for the step it needs, and
 * keeps the protocol's promises on the way:
 *   - every message is authenticated with the run's key (ij_auth.h);
 *     unauthenticated, forged and replayed ones are ignored (counted), and
 *     two different states for one step stop the run naming both senders;
 *   - messages of another run_id and duplicates are ignored (counted);
 *   - a state that does not arrive within coupling.resend_timeout is asked for
 *     again (ICEJAM_REQUEST); the partner re-publishes it from a ring of its
 *     last IJ_COUPLE_RING publications;
 *   - a partner silent for longer than coupling.silent_limit ends the wait with
 *     an error naming the partner, the step and the simulated time;
 *   - a start handshake checks scene hash, the sections (count and geometry,
 *     IJ_COUPLE_GEOM_TOL), window and the message fingerprints; an end message carries the counts of what was published.
 * A heartbeat thread publishes ICEJAM_STATUS (progress) every `heartbeat`
 * seconds of wall clock, so a partner busy with a long window is not taken
 * for a dead one; the silent limit therefore detects dead processes, hung
 * networks and killed services, within silent_limit + one heartbeat.
 *
 * The schedule (who waits for which step) is the caller's, see
 * ij_couple_ice_step_needed(): in gauss-seidel the flow advances window k with
 * the ice of window k (published by the DEM just before), in jacobi with the
 * ice of window k-1, so both advance window k at once.
 *
 * Without a partner (partner NULL or "") the endpoint only publishes: a flow
 * alone or a DEM alone still leaves a complete log for icejam-export.
 *
 * Errors: functions return 0, or a negative code after ij_error() printed the
 * reason (also kept, see ij_couple_error()). Nothing calls exit(). */
#ifndef IJ_COUPLE_H
#define IJ_COUPLE_H

#include <stdint.h>

#include "ij_state.h"
#include "icejam_diag_t.h"
#include "icejam_floes_t.h"
#include "icejam_ice_state_t.h"

struct ij_scene;
struct ij_channel;

/* Channel names (LCM channels; docs/protocol.md). */
#define IJ_CH_HELLO   "ICEJAM_HELLO"
#define IJ_CH_FLOW    "ICEJAM_FLOW"
#define IJ_CH_ICE     "ICEJAM_ICE"
#define IJ_CH_DIAG    "ICEJAM_DIAG"
#define IJ_CH_FLOES   "ICEJAM_FLOES"
#define IJ_CH_STATUS  "ICEJAM_STATUS"
#define IJ_CH_REQUEST "ICEJAM_REQUEST"
#define IJ_CH_END     "ICEJAM_END"
/* coupling.scheme implicit only (not among the 8 of ij_couple_channel_names) */
#define IJ_CH_ITERATE "ICEJAM_ITERATE"

/* Publications kept for re-sending, and partner states held ahead. A partner
 * is never more than one window ahead, so 8 is plenty. */
#define IJ_COUPLE_RING 8

/* Largest difference (m) of a section's chainage, bed, top width or bank
 * top y between the two hellos that the handshake accepts. */
#define IJ_COUPLE_GEOM_TOL 1e-3

/* Error codes (negative). */
enum {
    IJ_COUPLE_EFAIL = -1,     /* local failure (LCM, memory, bad argument) */
    IJ_COUPLE_ESILENT = -2,   /* partner silent beyond the limit */
    IJ_COUPLE_EPARTNER = -3,  /* partner reported a failure */
    IJ_COUPLE_EMISMATCH = -4, /* handshake: scenes or message types differ */
    IJ_COUPLE_ECONFLICT = -5  /* two authenticated senders sent different states for one step */
};

typedef struct {
    /* transport */
    const char *url;          /* LCM URL; NULL: env IJ_LCM_URL, else LCM's default */
    void *lcm;                /* an lcm_t* to share instead (memq:// unit tests); not closed */
    /* who */
    const char *service;      /* "flow" or "dem" */
    const char *partner;      /* "dem", "flow", or NULL/"" for a run without partner */
    int64_t run_id;           /* 0: env IJ_RUN_ID, else derived from the key (ij_auth_run_id) */
    /* authentication (ij_auth.h): the run's key, raw (tests) or from a file */
    const unsigned char *key; /* IJ_AUTH_KEYBYTES bytes, or NULL */
    const char *key_file;     /* NULL: ij_couple_set_key_file's, else env IJ_KEY_FILE */
    /* the scene (ij_couple_opts_from_scene fills these) */
    uint64_t scene_hash;
    const char *scene_name, *scene_path, *scene_text;
    int scheme;               /* ij_scheme */
    double dt_couple;         /* s */
    int nsteps;               /* windows in the run (base windows of dt_couple) */
    int max_window;           /* longest window in base windows (coupling.window.max; 1: fixed) */
    int restart_step;         /* window the run resumes at from a checkpoint (0: from the
                                 start); partner states from restart_step - 1 on are taken */
    double output_interval, snapshot_interval; /* s (recorded in the hello) */
    double resend_timeout;    /* s */
    double silent_limit;      /* s */
    int nsections;
    const double *chainage, *z_bed, *width, *y_left, *y_right; /* [nsections], may be NULL */
    int ngauges;
    const char *const *gauge_name;   /* [ngauges] */
    const double *gauge_chainage;    /* [ngauges], m */
    const struct ij_scene *scene;    /* if set: gauges taken from it */
    const struct ij_channel *channel;/* if set: sections and bank tops taken from it */
    const char *flow_model;   /* the flow model this side runs (hello), NULL/"": none */
    /* behaviour */
    double heartbeat;         /* s between status messages; 0: default 0.5; < 0: none */
    double drop_fraction;     /* test only: fraction of protocol messages dropped
                                 deterministically; < 0: env IJ_COUPLE_DROP (default 0) */
    uint64_t drop_seed;       /* seed of the drop pattern (env IJ_COUPLE_DROP_SEED) */
    int quiet;                /* 1: no info messages */
} ij_couple_opts;

/* Counters (also published in the end message). */
typedef struct {
    int published[8];         /* distinct messages per channel, index as ij_couple_channel_names */
    int resends;              /* states re-published on request */
    int requests;             /* requests this side sent */
    int duplicates, foreign, rejected, dropped;
    int unauthenticated;      /* no authentication trailer */
    int forged;               /* this run's id, MAC does not verify */
    int replayed;             /* authenticated, sequence seen before or too old */
    int conflicts;            /* same step, different bytes, from two senders */
    double wall_seconds;      /* since open */
    double wait_seconds;      /* blocked in recv/handshake/finish waiting for the partner */
    double couple_seconds;    /* in the endpoint otherwise: encode, publish, decode, copy */
    int iterates;             /* iterates published (implicit scheme) */
} ij_couple_stats;


typedef struct ij_couple ij_couple;

/* Defaults then scene fields (hash, name, text, scheme, window, nsteps = round(duration/dt),
 * timeouts, sections and gauges from the channel). `ch` may be NULL. */
void ij_couple_opts_init(ij_couple_opts *o);
void ij_couple_opts_from_scene(ij_couple_opts *o, const struct ij_scene *s,
                               const struct ij_channel *ch);

/* The key file of every endpoint this process opens without opts.key_file
 * (the services' --key FILE). */
void ij_couple_set_key_file(const char *path);
/* That file, else env IJ_KEY_FILE, else NULL (for the readers of a log). */
const char *ij_couple_key_path(void);

/* Open: load the key, create/attach LCM, subscribe (queue capacities set), start the heartbeat. */
ij_couple *ij_couple_open(const ij_couple_opts *o);
/* Stop the heartbeat, unsubscribe, free. Does not publish (see ij_couple_finish). */
void ij_couple_close(ij_couple *c);

/* Start handshake; returns when both sides agree (or with an error). Without a
 * partner it publishes one hello (for the log) and returns. */
int ij_couple_handshake(ij_couple *c);

/* Publish this side's state for `step` (time in s). */
int ij_couple_send_flow(ij_couple *c, int step, double time, const ij_flow_sections *f,
                        const ij_flow_book *book);
/* The same with the window that starts at `step` (window base windows of
 * dt_couple, 1 .. nsteps - step; ignored for steps -1 and nsteps) and the
 * error estimate of the window that ended there (NaN: none); the plain call
 * sends window 1 (docs/protocol.md, flow_state_t). */
int ij_couple_send_flow_window(ij_couple *c, int step, double time, const ij_flow_sections *f,
                               const ij_flow_book *book, int window, double window_error);
int ij_couple_send_ice(ij_couple *c, int step, double time, const ij_ice_sections *s);
/* The same with the message's checkpoint flag (1: both services write a
 * checkpoint at the boundary after window `step`, docs/protocol.md). */
int ij_couple_send_ice_ckpt(ij_couple *c, int step, double time, const ij_ice_sections *s,
                            int checkpoint);
/* Block until the partner's state for `step` is held, then copy it out
 * (arrays must have nsections entries; time and book may be NULL). */
int ij_couple_recv_flow(ij_couple *c, int step, ij_flow_sections *f, ij_flow_book *book,
                        double *time);
int ij_couple_recv_ice(ij_couple *c, int step, ij_ice_sections *s, double *time);
/* The checkpoint flag of the ice state ij_couple_recv_ice handed out last (0 before any). */
int ij_couple_ice_checkpoint(const ij_couple *c);
/* The window (and, if window_error is not NULL, its error estimate) of the
 * flow state ij_couple_recv_flow handed out last. ij_couple_recv_flow
 * refuses a state whose window is out of 1 .. nsteps - step. */
int ij_couple_flow_window(const ij_couple *c, double *window_error);

/* Step of the ice state the flow needs to advance window k (k or k-1). */
int ij_couple_ice_step_needed(const ij_couple *c, int k);

/* Diagnostics and snapshots: run_id is filled in. Both are kept and re-sent
 * on request like a state: the flow endpoint asks for diag(k) and the
 * snapshot of window k (when the window has one) with I(k), and for the last
 * ones before it ends, so the log holds every row and every snapshot. */
int ij_couple_send_diag(ij_couple *c, icejam_diag_t *d);
int ij_couple_send_floes(ij_couple *c, icejam_floes_t *f);

/* Implicit windows (coupling.scheme implicit; docs/protocol.md, "Implicit
 * windows"): iteration j of window k on ICEJAM_ITERATE. The DEM sends the ice
 * it computed with the water of iteration j (decision IJ_ITER_DEM, the
 * IJ_ICE_NFIELDS fields of ij_ice_sections_fields), the flow its decision on
 * it (IJ_ITER_REPEAT with the 6 water fields stage, discharge, velocity,
 * porous_force, shear_force, slope for iteration j + 1, or IJ_ITER_ACCEPT
 * without values) and the residual. Kept and re-sent on request like states. */
enum { IJ_ITER_DEM = 0, IJ_ITER_REPEAT = 1, IJ_ITER_ACCEPT = 2 };
typedef struct {
    int step, iteration, decision;
    double time;              /* s, t_k+1 */
    double residual;          /* -, the flow's relative residual of iteration j (NaN: none) */
    int worst_section;        /* where it is largest (-1: none) */
    int nfields;              /* fields in values: 7 (DEM), 6 (repeat) or 0 (accept) */
    double *values;           /* [nfields * nsections], field by field */
} ij_iterate;
int ij_couple_send_iterate(ij_couple *c, const ij_iterate *it);
/* Block until the partner's iteration `iteration` of window `step` is held
 * and copy it out (out->values: room for IJ_ICE_NFIELDS * nsections). An
 * iterate of another key than the one waited for is an error naming both. */
int ij_couple_recv_iterate(ij_couple *c, int step, int iteration, ij_iterate *out);

/* Record progress for the heartbeat (cheap: call every window). */
void ij_couple_progress(ij_couple *c, int step, double time);
/* Serve pending messages without blocking (requests from the partner while
 * this side computes a long window). */
int ij_couple_poll(ij_couple *c);

/* Publish the end message (ok = 1 completed, 0 failed with `text`) and a final
 * status; with a partner and ok, wait (at most silent_limit) for the partner's
 * end while serving its requests. A missing partner end is a warning, not an
 * error, once every state was exchanged. */
int ij_couple_finish(ij_couple *c, int ok, const char *text);

const char *ij_couple_error(const ij_couple *c);
void ij_couple_get_stats(const ij_couple *c, ij_couple_stats *st);
int64_t ij_couple_run_id(const ij_couple *c);
/* Names of the 8 channels, in the order of ij_couple_stats.published. */
extern const char *const ij_couple_channel_names[8];

/* The per-section arrays of an ice_state_t message in the order of
 * ij_ice_field_names (for the export and the replay). */
void ij_ice_msg_fields(const icejam_ice_state_t *m, double *f[IJ_ICE_NFIELDS]);

#endif
