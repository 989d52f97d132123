/* icejam-export RUN.lcm OUT.h5: an LCM log of a run -> the HDF5 results file
 * (names of DESIGN.md "Outputs", docs/outputs.md), and a verdict on whether
 * the log is complete: every step of every state channel present, and as many
 * messages as each service says (in its end message) it published.
 *
 * Two passes over the log: the first finds the run (its hello: scene, sections,
 * window, which services ran), the counts and the largest floe snapshot; the
 * second keeps the rows at the output interval and writes them. A log cut short
 * (killed run, partial last event) is reported, never a crash.
 *
 * Every event is authenticated with the run's key before it is read
 * (ij_auth.h): an event that fails (changed after the run, or forged on the
 * bus and recorded) is not used and is named in the report (channel, event
 * number, step), and the log is TAMPERED.
 *
 * Exit: 0 complete; 3 written but incomplete (missing steps, no end message,
 * truncated file); 4 written from the authentic events but the log holds
 * events that fail authentication (TAMPERED, also when incomplete); 5 the log
 * is complete and the results file written, but the tables (--csv) or
 * ParaView files (--paraview) are not; 1 nothing could be written. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "export.h"
#include "paraview.h"
#include "tables.h"

/* ---- options ---- */

#define MAX_PROFILE_TIMES 64

typedef struct {
    const char *in, *out;
    double output_interval;
    int quiet;
    const char *csv_dir;          /* --csv DIR */
    const char *vtk_dir;          /* --paraview DIR */
    const char *keyfile;          /* --key FILE */
    const char *scene_path;       /* --scene S.yaml */
    double ptimes[MAX_PROFILE_TIMES];
    int nptimes;                  /* --profile-times T1,T2,... */
} options;

static void usage(void)
{
    fprintf(stderr,
            "usage: icejam-export RUN.lcm OUT.h5 [--key FILE] [--scene S.yaml] [--output-interval S]\n"
            "                     [--quiet] [--csv DIR] [--profile-times T1,T2,...] [--paraview DIR]\n"
            "       icejam-export RESULTS.h5 [--csv DIR [--profile-times ...]] [--paraview DIR]\n"
            "  writes the results file of a run from its LCM log and says whether the\n"
            "  log is complete and authentic. --key: the run's key (default: env\n"
            "  IJ_KEY_FILE, else run.key beside the log). --scene: the run's scene file,\n"
            "  checked against the log's scene hash, kept in /scene.\n"
            "  Exit 0 complete, 3 incomplete (file written), 4 events failing\n"
            "  authentication (TAMPERED; file written from the others), 5 results\n"
            "  written but not the tables, 1 error.\n"
            "  --csv DIR: the tables (gauges.csv, piers.csv, profiles.csv) of the results\n"
            "  file into DIR; --profile-times: the times of the profiles (s; default the\n"
            "  first and last flow rows). --paraview DIR: floes_KKKKKK.vtp per snapshot,\n"
            "  floes.pvd (the time series), bed.vtp, banks.vtp, piers.vtp. With a results\n"
            "  file alone: only the tables and ParaView files.\n");
}

/* "T1,T2,..." (s) into o->ptimes. */
static int parse_times(const char *v, options *o)
{
    const char *p = v;
    o->nptimes = 0;
    while (*p) {
        char *end = NULL;
        double t = strtod(p, &end);
        if (end == p || !isfinite(t) || (*end && *end != ',') || o->nptimes == MAX_PROFILE_TIMES) {
            ij_error("--profile-times '%s': give up to %d times in seconds, separated by commas "
                     "(e.g. 0,60,120)",
                     v, MAX_PROFILE_TIMES);
            return -1;
        }
        o->ptimes[o->nptimes++] = t;
        p = *end ? end + 1 : end;
    }
    if (o->nptimes == 0) {
        ij_error("--profile-times needs at least one time (s)");
        return -1;
    }
    return 0;
}

static int ends_with(const char *s, const char *tail)
{
    size_t a = strlen(s), b = strlen(tail);
    return a >= b && strcmp(s + a - b, tail) == 0;
}

/* 0: run; 1: exit 1 (message printed); 2: exit 0 (help). */
static int parse_options(int argc, char **argv, options *o)
{
    memset(o, 0, sizeof *o);
    for (int i = 1; i < argc; i++) {
        if (strcmp(argv[i], "--output-interval") == 0) {
            char *end = NULL;
            const char *v = i + 1 < argc ? argv[++i] : "";
            o->output_interval = strtod(v, &end);
            if (!*v || *end || !(o->output_interval > 0 && o->output_interval < 1e9)) {
                ij_error("--output-interval '%s': give a time in seconds, > 0", v);
                usage();
                return 1;
            }
        } else if (strcmp(argv[i], "--quiet") == 0)
            o->quiet = 1;
        else if (strcmp(argv[i], "--key") == 0 || strcmp(argv[i], "--scene") == 0) {
            if (i + 1 >= argc) {
                ij_error("%s needs a file", argv[i]);
                usage();
                return 1;
            }
            if (strcmp(argv[i], "--key") == 0)
                o->keyfile = argv[++i];
            else
                o->scene_path = argv[++i];
        } else if (strcmp(argv[i], "--csv") == 0 || strcmp(argv[i], "--paraview") == 0) {
            if (i + 1 >= argc) {
                ij_error("%s needs a folder", argv[i]);
                return 1;
            }
            if (argv[i][2] == 'c')
                o->csv_dir = argv[++i];
            else
                o->vtk_dir = argv[++i];
        } else if (strcmp(argv[i], "--profile-times") == 0) {
            const char *v = i + 1 < argc ? argv[++i] : "";
            if (parse_times(v, o) != 0)
                return 1;
        }
        else if (strcmp(argv[i], "-h") == 0 || strcmp(argv[i], "--help") == 0) {
            usage();
            return 2;
        } else if (argv[i][0] == '-') {
            ij_error("unknown option '%s'", argv[i]);
            usage();
            return 1;
        } else if (!o->in)
            o->in = argv[i];
        else if (!o->out)
            o->out = argv[i];
        else {
            usage();
            return 1;
        }
    }
    if (o->in && !o->out && (o->csv_dir || o->vtk_dir) && ends_with(o->in, ".h5"))
        return 0; /* the tables of an existing results file */
    if (!o->in || !o->out) {
        usage();
        return 1;
    }
    return 0;
}

/* The run's key: --key, else IJ_KEY_FILE, else run.key beside the log (where
 * the launcher keeps it). */
static int load_key(const options *o, run_info *r)
{
    char keybuf[4096];
    const char *keyfile = ij_auth_key_path(o->keyfile);
    if (!keyfile) {
        snprintf(keybuf, sizeof keybuf, "%s", o->in);
        char *slash = strrchr(keybuf, '/');
        if (slash)
            snprintf(slash + 1, sizeof keybuf - (size_t)(slash + 1 - keybuf), "run.key");
        else
            snprintf(keybuf, sizeof keybuf, "run.key");
        struct stat kst;
        if (stat(keybuf, &kst) == 0)
            keyfile = keybuf;
    }
    if (!keyfile) {
        ij_error("%s: no key to authenticate the log with: give --key FILE (the run's key; "
                 "launch/run.sh keeps it as run.key beside run.lcm)",
                 o->in);
        return -1;
    }
    char kwhy[512];
    if (ij_auth_key_load(keyfile, &r->key, kwhy, sizeof kwhy) != 0) {
        ij_error("%s", kwhy);
        return -1;
    }
    return 0;
}

/* --csv and --paraview from a results file. */
static int write_tables(const char *h5, const options *o)
{
    int rc = 0;
    if (o->csv_dir && tables_write_csv(h5, o->csv_dir, o->ptimes, o->nptimes) != 0)
        rc = -1;
    if (o->vtk_dir && paraview_write(h5, o->vtk_dir) != 0)
        rc = -1;
    return rc;
}

int main(int argc, char **argv)
{
    ij_log_set_program("icejam-export");
    ij_set_command_line(argc, argv);
    options o;
    int prc = parse_options(argc, argv, &o);
    if (prc)
        return prc == 2 ? 0 : 1;

    if (!o.out) /* the tables of an existing results file */
        return write_tables(o.in, &o) == 0 ? 0 : 1;

    run_info r;
    memset(&r, 0, sizeof r);
    if (load_key(&o, &r) != 0 || pass1(o.in, &r) != 0 || setup(&r, o.output_interval) != 0) {
        run_info_free(&r);
        return 1;
    }
    ij_scene sc;
    memset(&sc, 0, sizeof sc);
    const int have_sc = o.scene_path != NULL;
    if (have_sc && load_run_scene(o.scene_path, r.hello, &sc) != 0) {
        run_info_free(&r);
        return 1;
    }
    tables t;
    if (tables_alloc(&t, r.nrows, r.n, r.nsteps) != 0) {
        if (have_sc)
            ij_scene_free(&sc);
        run_info_free(&r);
        return 1;
    }
    /* The hello carries the scene's hash, not its text (docs/protocol.md):
     * the text in /scene comes from --scene. */
    ij_h5 *h = ij_h5_create(o.out, have_sc && sc.text ? sc.text : r.hello->scene_text);
    if (!h) {
        tables_free(&t);
        if (have_sc)
            ij_scene_free(&sc);
        run_info_free(&r);
        return 1;
    }
    pass2(o.in, &r, &t, h);
    char rep[8192];
    int complete = 0;
    int wrc = write_results(h, &r, &t, have_sc ? &sc : NULL, rep, sizeof rep, &complete);
    if (have_sc)
        ij_scene_free(&sc);
    if (ij_h5_close(h) != 0 || wrc != 0) {
        ij_error("writing %s failed", o.out);
        tables_free(&t);
        run_info_free(&r);
        return 1;
    }
    if (!o.quiet || !complete)
        printf("icejam-export: %s -> %s\n%s\n", o.in, o.out, rep);
    const long nfail = r.nfail;
    tables_free(&t);
    run_info_free(&r);
    if (write_tables(o.out, &o) != 0) {
        ij_error("the tables or ParaView files could not be written (above): %s is whole", o.out);
        return nfail ? 4 : complete ? 5 : 3;
    }
    return nfail ? 4 : complete ? 0 : 3;
}
