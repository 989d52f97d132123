/* icejam-export: the verdict on a log (complete, incomplete, tampered) and
 * the report printed and kept in results.h5. */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "export.h"


static void missing_ranges(const unsigned char *seen, int n, int offset, char *out, size_t outsize,
                           int *nmiss)
{
    size_t used = 0;
    *nmiss = 0;
    out[0] = 0;
    int shown = 0;
    for (int i = 0; i < n;) {
        if (seen[i]) {
            i++;
            continue;
        }
        int j = i;
        while (j + 1 < n && !seen[j + 1])
            j++;
        *nmiss += j - i + 1;
        if (shown < 6 && used < outsize - 40) {
            if (i == j)
                used += (size_t)snprintf(out + used, outsize - used, "%s%d", shown ? ", " : "",
                                         i + offset);
            else
                used += (size_t)snprintf(out + used, outsize - used, "%s%d..%d", shown ? ", " : "",
                                         i + offset, j + offset);
            shown++;
        } else if (shown == 6 && used < outsize - 8) {
            used += (size_t)snprintf(out + used, outsize - used, ", ...");
            shown++;
        }
        i = j + 1;
    }
}

static int count_of(const icejam_end_t *e, const char *ch)
{
    for (int i = 0; i < e->nchannels; i++)
        if (strcmp(e->channel[i], ch) == 0)
            return e->count[i];
    return -1;
}

static int count_seen(const unsigned char *s, int n)
{
    int k = 0;
    for (int i = 0; i < n; i++)
        k += s[i] != 0;
    return k;
}

/* The report's text: appended to, the length counted past the buffer's
 * end (as snprintf: the text is cut, never overrun) */
typedef struct {
    char *out;
    size_t size, u;
} rep_buf;

static void __attribute__((format(printf, 2, 3))) rep_add(rep_buf *b, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    b->u += (size_t)vsnprintf(b->u < b->size ? b->out + b->u : NULL, b->u < b->size ? b->size - b->u : 0, fmt, ap);
    va_end(ap);
}
#define ADD(...) rep_add(b, __VA_ARGS__)

/* Each state channel's steps against the steps due, and the counts its
 * service says it published; the floe snapshots. Returns 1 when none is
 * missing. */
static int report_states(const run_info *r, rep_buf *b)
{
    int complete = 1;
    struct {
        int sv;
        const char *what, *ch;
        const unsigned char *seen;
        int n, offset;
    } chk[3] = {/* coupled: F(-1) (open water, for the pack) .. F(N); alone: F(0) .. F(N) */
                {SV_FLOW, "flow states", IJ_CH_FLOW, r->seen_flow + (r->present[SV_DEM] ? 0 : 1),
                 r->nsteps + (r->present[SV_DEM] ? 2 : 1), r->present[SV_DEM] ? -1 : 0},
                {SV_DEM, "ice states", IJ_CH_ICE, r->seen_ice, r->nsteps + 1, -1},
                {SV_DEM, "diagnostics", IJ_CH_DIAG, r->seen_diag, r->nsteps, 0}};
    const int k0 = r->hello->restart_step;
    if (k0 > 0 && k0 <= r->nsteps) {
        /* restarted at window k0 (docs/protocol.md): F(k0) .. F(N), I(k0-1) .. I(N-1),
         * diagnostics k0 .. N-1 */
        ADD("\n  restarted from a checkpoint at window %d (t = %g s)", k0, k0 * r->dt);
        chk[0].seen = r->seen_flow + k0 + 1, chk[0].n = r->nsteps - k0 + 1, chk[0].offset = k0;
        chk[1].seen = r->seen_ice + k0, chk[1].n = r->nsteps - k0 + 1, chk[1].offset = k0 - 1;
        chk[2].seen = r->seen_diag + k0, chk[2].n = r->nsteps - k0, chk[2].offset = k0;
    }
    /* a step no window starts or ends at has no state: counted as neither
       due nor missing */
    const unsigned char *due[3] = {r->due_flow + (chk[0].seen - r->seen_flow),
                                   r->due_ice + (chk[1].seen - r->seen_ice),
                                   r->due_diag + (chk[2].seen - r->seen_diag)};
    unsigned char *eff = malloc((size_t)r->nsteps + 2);
    for (int c = 0; c < 3 && eff; c++) {
        if (!r->present[chk[c].sv])
            continue;
        char miss[256];
        int nmiss, ndue = 0;
        for (int i = 0; i < chk[c].n; i++) {
            eff[i] = chk[c].seen[i] || !due[c][i];
            ndue += due[c][i] != 0;
        }
        missing_ranges(eff, chk[c].n, chk[c].offset, miss, sizeof miss, &nmiss);
        ADD("\n  %s: %d of %d steps", chk[c].what, ndue - nmiss, ndue);
        if (nmiss) {
            complete = 0;
            ADD(", MISSING steps %s", miss);
        }
        const icejam_end_t *e = r->end[chk[c].sv];
        if (e) {
            int pub = count_of(e, chk[c].ch);
            int got = count_seen(chk[c].seen, chk[c].n);
            if (pub >= 0 && pub != got) {
                complete = 0;
                ADD("; %s says it published %d, the log holds %d", sv_name[chk[c].sv], pub, got);
            }
        }
    }
    free(eff);
    if (r->present[SV_DEM] && r->end[SV_DEM]) {
        int pub = count_of(r->end[SV_DEM], IJ_CH_FLOES);
        ADD("\n  floe snapshots: %d", r->nsnap_seen);
        if (pub >= 0 && pub != r->nsnap_seen) {
            complete = 0;
            ADD(", MISSING: dem published %d", pub);
        }
    }
    return complete;
}

/* Each service's end message (or its absence: a truncated log). Returns 1
 * when every service ended ok. */
static int report_ends(const run_info *r, rep_buf *b)
{
    int complete = 1;
    for (int s = 0; s < SV_N; s++) {
        if (!r->present[s])
            continue;
        const icejam_end_t *e = r->end[s];
        if (!e) {
            complete = 0;
            ADD("\n  %s: NO END MESSAGE: the log is truncated (process killed or logger stopped "
                "early); last status at t = %g s%s%s",
                sv_name[s], r->last_status_time[s], r->last_status_text[s][0] ? ": " : "",
                r->last_status_text[s]);
        } else {
            ADD("\n  %s: ended %s at step %d (t = %g s), wall %.2f s, waiting %.2f s, endpoint "
                "%.3f s, %d resends, %d duplicates, %d foreign, %d rejected, %d unauthenticated, "
                "%d forged, %d replayed",
                sv_name[s], e->ok ? "ok" : "FAILED", e->step, e->time, e->wall_seconds,
                e->wait_seconds, e->couple_seconds, e->resends, e->duplicates, e->foreign,
                e->rejected, e->unauthenticated, e->forged, e->replayed);
            if (!e->ok) {
                complete = 0;
                ADD(": %s", e->text);
            }
        }
    }
    return complete;
}

/* A cut file, other runs' and undecodable messages, conflicting states,
 * events failing authentication. Returns 1 when none makes the log
 * incomplete (a failing event makes it tampered, not incomplete). */
static int report_faults(const run_info *r, rep_buf *b)
{
    int complete = 1;
    if (r->trailing_bytes > 0) {
        complete = 0;
        ADD("\n  the file ends with %ld unreadable bytes (%s)", r->trailing_bytes,
            r->stop_why[0] ? r->stop_why : "a partial last event: truncated write");
    }
    if (r->foreign)
        ADD("\n  %ld messages of other runs ignored", r->foreign);
    if (r->bad)
        ADD("\n  %ld messages failed to decode", r->bad);
    if (r->nconflict) {
        complete = 0;
        ADD("\n  %ld CONFLICTING states (two processes with this run's key and id): %s",
            r->nconflict, r->conflict_text);
    }
    if (r->nfail) {
        ADD("\n  %ld events of this run FAIL AUTHENTICATION (changed after the run, or forged "
            "on the bus; not used)%s:",
            r->nfail, r->unauth ? ", some without any authentication" : "");
        for (int i = 0; i < r->nfail_kept && i < 10; i++)
            ADD("\n    event %ld on %s (step %d)%s", r->fail[i].ev, r->fail[i].channel,
                r->fail[i].step, r->fail[i].none ? ": no authentication" : "");
        if (r->nfail > 10)
            ADD("\n    ...");
    }
    return complete;
}

/* Builds the report; returns 1 when complete. */
int report(const run_info *r, char *out, size_t outsize)
{
    rep_buf buf = {out, outsize, 0}, *b = &buf;
    ADD("run %lld, scene '%s', %d windows of %g s, %d sections; %ld events",
        (long long)r->run_id, r->hello->scene_name, r->nsteps, r->dt, r->n, r->events);
    int complete = report_states(r, b);
    complete &= report_ends(r, b);
    complete &= report_faults(r, b);
    ADD("\nlog %s%s", complete ? "COMPLETE" : "INCOMPLETE", r->nfail ? ", TAMPERED" : "");
    return complete;
}
#undef ADD
