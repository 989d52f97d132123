/* icejam-export's parts (tools/export.c): the run as read from its log
 * (run_info), the rows kept at the output interval (series, tables), and the
 * functions of each stage: reading and checking the log (export_log.c), the
 * verdict (export_report.c), the results file (export_h5.c). */
#ifndef IJ_EXPORT_H
#define IJ_EXPORT_H

#include <limits.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include <lcm/eventlog.h>

#include "icejam_diag_t.h"
#include "icejam_end_t.h"
#include "icejam_floes_t.h"
#include "icejam_flow_state_t.h"
#include "icejam_hello_t.h"
#include "icejam_ice_state_t.h"
#include "icejam_iterate_t.h"
#include "icejam_schema.h"
#include "icejam_status_t.h"
#include "ij_auth.h"
#include "ij_channel.h"
#include "ij_couple.h"
#include "ij_eventlog.h"
#include "ij_h5.h"
#include "ij_log.h"
#include "ij_scene.h"
#include "tables.h"

enum { SV_FLOW, SV_DEM, SV_N };
extern const char *const sv_name[SV_N];


typedef struct {
    /* run */
    int have_hello;
    icejam_hello_t *hello;        /* first hello of the run */
    int64_t run_id;
    int present[SV_N];            /* hello seen from the service */
    icejam_end_t *end[SV_N];
    long foreign, bad, events;
    long trailing_bytes;          /* unreadable bytes at the end of the file */
    long file_bytes;              /* size of the log */
    char stop_why[256];           /* why reading stopped before the end ("" if it did not) */
    double last_status_time[SV_N];
    int last_status_state[SV_N];
    char last_status_text[SV_N][512];
    int nsteps, n, stride, nrows;
    double dt;
    /* which steps were seen (all steps, for completeness) */
    unsigned char *seen_flow;     /* [nsteps+2], step k+1 (k = -1..nsteps) */
    unsigned char *seen_ice;      /* [nsteps+1], step k+1 (k = -1..nsteps-1) */
    unsigned char *seen_diag;     /* [nsteps], step k */
    /* the windows (docs/protocol.md, flow_state_t.window): F(k).window and
       F(k).window_error by step (index k), and which steps a state is due at */
    int *win_len;
    double *win_err;
    unsigned char *due_flow, *due_ice, *due_diag; /* indexed as seen_* */
    int max_nf, max_npier, nsnap, npier_diag;
    int nsnap_seen;               /* distinct floe snapshots in the log */
    char flow_model[64];          /* the flow model the flow service's hello names */
    /* the first authentic state of each step: its bytes' hash and sender, so
       that a second, different one is reported (two senders of one run) */
    uint64_t *hash_flow, *hash_ice;   /* as seen_flow, seen_ice */
    uint64_t *from_flow, *from_ice;
    long nconflict;
    char conflict_text[512];
    /* authentication */
    ij_auth_key key;
    long nfail;                   /* events failing authentication (of this run) */
    long unauth;                  /* of them, without a trailer */
    struct fail_ev {
        long ev;
        char channel[32];
        int step;
        int64_t run_id;
        uint64_t sender;
        int none;
    } fail[64];
    int nfail_kept;
    long nfail_all;               /* before classification */
    uint64_t senders[16];         /* senders of authentic events of this run */
    int nsenders;
} run_info;

typedef struct {
    int rows;
    double *time;
    unsigned char *have;
    double *a[8];                 /* [rows * n] fields (at most 8) */
    double *b[5];                 /* [rows] scalars */
} series;

typedef struct {
    series fl, ic;                /* flow (6 fields, 5 books), ice rows */
    /* diagnostics rows: the decoded rows and their pier arrays */
    ij_h5_diag_row *dg;
    unsigned char *dg_have;
    double *pforce, *pmom;        /* [rows*npier*3], [rows*npier] */
    int npier;                    /* -1 until the first diagnostics */
    double barrier_off;           /* diag_t.barrier_removed_at (NaN: never) */
    int barrier_why;
    /* floe snapshots (appended to the file as they come) */
    int nsnap, snap_nf, snap_npier, last_snap_step;
    double *snap_times;
    double *pier_pos, *pier_r;
    double *fbuf;                 /* [snap_nf*18] padded rows of one snapshot */
    int *nbuf;                    /* [snap_nf] its contact counts */
    /* implicit windows: from the flow's accepting iterate of window k, its
       evaluations (iteration + 1; 0: not in the log) and residual */
    int *it_n;                    /* [nsteps] */
    double *it_res;               /* [nsteps] */
    int nwin;
} tables;

/* ---- export_log.c: reading and checking the log ---- */
int pass1(const char *path, run_info *r);
int setup(run_info *r, double output_interval);
int tables_alloc(tables *t, int rows, int n, int nsteps);
void tables_free(tables *t);
void pass2(const char *path, run_info *r, tables *t, ij_h5 *h);
void due_steps(run_info *r);
int restart_of(const run_info *r);
void run_info_free(run_info *r);

/* ---- export_report.c: the verdict ---- */
int report(const run_info *r, char *out, size_t outsize);

/* ---- export_h5.c: the results file ---- */
int load_run_scene(const char *path, const icejam_hello_t *hh, ij_scene *sc);
int write_results(ij_h5 *h, run_info *r, tables *t, const ij_scene *sc, char *rep, size_t repsize,
                  int *complete);

#endif
