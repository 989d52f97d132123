/* The scene loader: a good scene loads; each kind of bad input is an error
 * that names the line and the key (the message is the user's only guide). */
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>
#include <time.h>

#include "ij_log.h"
#include "ij_scene.h"
#include "ij_test.h"
#include "scene_test_util.h"

static const char *good =
    "name: t\n"
    "seed: 7\n"
    "time: {duration: 10, dt_couple: 0.5, output_interval: 1.0}\n"
    "channel:\n"
    "  shape: rectangular\n"
    "  length: 300\n"
    "  spacing: 3\n"
    "  slope: 0.001\n"
    "  manning_n: 0.03\n"
    "  bottom_width: 40\n"
    "  bank_height: 5\n"
    "gauges:\n"
    "  - {name: up, chainage: 10}\n";

/* Replace the first occurrence of `from` in `good` by `to` and load it;
 * expect failure with a message containing every piece in `want` (NULL-ended). */
static void expect_error(const char *from, const char *to, const char *want1, const char *want2)
{
    ij_expect_scene_error(good, from, to, want1, want2);
}

int main(void)
{
    ij_scene s;
    IJ_CHECK(ij_scene_load_string(&s, "good.yaml", good, NULL) == 0);
    IJ_CHECK(strcmp(s.name, "t") == 0);
    IJ_CHECK(s.seed == 7);
    IJ_CHECK_ABS(s.dt_couple, 0.5, 0);
    IJ_CHECK(s.ngauges == 1 && strcmp(s.gauges[0].name, "up") == 0);
    IJ_CHECK(s.scheme == IJ_SCHEME_GAUSS_SEIDEL);
    uint64_t h1 = s.hash;
    ij_scene_free(&s);
    /* The hash depends on the text (the handshake compares it). */
    char other[4096];
    snprintf(other, sizeof other, "%s# comment\n", good);
    IJ_CHECK(ij_scene_load_string(&s, "good.yaml", other, NULL) == 0);
    IJ_CHECK(s.hash != h1);
    ij_scene_free(&s);

    /* unknown key, with its line (line 9 is manning_n) */
    expect_error("  manning_n: 0.03\n", "  manning_n: 0.03\n  maning_n: 0.03\n",
                 "bad.yaml:10: key 'channel.maning_n'", "unknown key");
    /* a misspelt required key: the typo is named, with the key meant */
    expect_error("  bottom_width: 40\n", "  botom_width: 40\n", "bad.yaml:10: key 'channel.botom_width'",
                 "did you mean 'bottom_width'");
    /* missing required key */
    expect_error("  bottom_width: 40\n", "", "key 'channel.bottom_width'", "required");
    /* wrong type */
    expect_error("slope: 0.001", "slope: steep", "bad.yaml:8: key 'channel.slope'", "not a number");
    /* out of range */
    expect_error("manning_n: 0.03", "manning_n: 3", "key 'channel.manning_n'", "out of range");
    /* the heave's coefficients: [0, 10] (docs/scene-ice.md) */
    expect_error("gauges:\n", "ice:\n  heave: {added_mass: 11}\ngauges:\n", "bad.yaml:13: key 'ice.heave.added_mass'",
                 "out of range");
    expect_error("gauges:\n", "ice:\n  heave:\n    radiation: -1\ngauges:\n", "bad.yaml:14: key 'ice.heave.radiation'",
                 "out of range");
    /* wrong choice */
    expect_error("shape: rectangular", "shape: round", "key 'channel.shape'", "not one of");
    /* fewer than two sections */
    expect_error("length: 300", "length: 2", "key 'channel.length'", "fewer than two sections");
    /* a duplicate key */
    expect_error("seed: 7\n", "seed: 7\nseed: 8\n", "key 'seed'", "duplicate");
    /* a duration that is not a whole number of windows: an error naming the key
     * and the two durations that would be */
    expect_error("duration: 10,", "duration: 10.2,",
                 "bad.yaml:3: key 'time.duration': 10.2 s is not a whole number of coupling "
                 "windows of 0.5 s", "make it 10 s or 10.5 s");
    /* output interval not a multiple of the window */
    expect_error("output_interval: 1.0", "output_interval: 0.7", "key 'time.output_interval'", NULL);
    /* gauge beyond the end */
    expect_error("chainage: 10", "chainage: 400", "gauges[0].chainage", "beyond");
    /* YAML syntax */
    expect_error("seed: 7\n", "seed: [7\n", "bad.yaml:", "YAML syntax");
    /* wrong structure */
    expect_error("gauges:\n", "gauges: 3\n#", "key 'gauges'", "expected a list");

    /* Bounds (docs/scene.md): sections, windows, nesting depth. */
    expect_error("  length: 300\n  spacing: 3\n", "  length: 9000000\n  spacing: 0.03\n",
                 "bad.yaml:6", "channel.length");
    expect_error("duration: 10, dt_couple: 0.5", "duration: 1.0e9, dt_couple: 1.0e-6",
                 "bad.yaml:3", "time.dt_couple");
    {
        /* 6718 nested '[' once overflowed the recursive walk's stack; now
           a clear error at depth 64, as is one nested 70 deep. */
        static char deep[8192 + 64];
        int k = snprintf(deep, sizeof deep, "name: t\nx: ");
        for (int i = 0; i < 6718; i++) deep[k++] = '[';
        deep[k++] = '\n';
        deep[k] = 0;
        ij_scene d;
        IJ_CHECK(ij_scene_load_string(&d, "deep.yaml", deep, NULL) != 0);
        IJ_CHECK(strstr(d.cfg.msg, "nested more than 64") != NULL);
        ij_scene_free(&d);
    }
    {
        /* 80 000 keys in one map: duplicate detection stays linear (it took
           37 s when quadratic); the last key repeats the first. Linear means
           4 times the keys take about 4 times the CPU time (quadratic: 16);
           CPU time, not wall time, so a loaded machine or a sanitizer build
           does not change the ratio. Below 0.5 s the ratio is noise. */
        double cpu[2];
        const int nkeys[2] = {20000, 80000};
        for (int r = 0; r < 2; r++) {
            const int nk = nkeys[r];
            size_t cap = (size_t)nk * 16 + 64;
            char *big = malloc(cap);
            IJ_CHECK(big != NULL);
            size_t k = (size_t)snprintf(big, cap, "name: t\nx:\n");
            for (int i = 0; i < nk; i++) k += (size_t)snprintf(big + k, cap - k, "  k%d: 1\n", i);
            snprintf(big + k, cap - k, "  k0: 2\n");
            clock_t c0 = clock();
            ij_scene d;
            IJ_CHECK(ij_scene_load_string(&d, "big.yaml", big, NULL) != 0);
            cpu[r] = (double)(clock() - c0) / CLOCKS_PER_SEC;
            char want[96];
            snprintf(want, sizeof want, "big.yaml:%d: key 'x.k0': duplicate key (first given at "
                     "line 3)", nk + 3);
            IJ_CHECK(strstr(d.cfg.msg, want) != NULL);
            printf("%d keys: duplicate found in %.3f s of CPU (%s)\n", nk, cpu[r], d.cfg.msg);
            ij_scene_free(&d);
            free(big);
        }
        IJ_CHECK(cpu[1] < 0.5 || cpu[1] < 8 * cpu[0]);
    }
    /* checkpoint.interval: whole windows only */
    expect_error("seed: 7\n", "seed: 7\ncheckpoint: {interval: 0.7}\n", "key 'checkpoint.interval'",
                 "not a whole multiple");
    expect_error("seed: 7\n", "seed: 7\ncheckpoint: {}\n", "key 'checkpoint'", "give checkpoint.interval");
    expect_error("seed: 7\n", "seed: 7\ncheckpoint: {at_release: true}\n", "key 'checkpoint.at_release'",
                 "no structure.barrier");

    /* The restart hash (what a checkpoint must match): the same for the keys a
     * restart may change and for comments, another for any other key. */
    IJ_CHECK(ij_scene_load_string(&s, "good.yaml", good, NULL) == 0);
    const uint64_t r0 = s.restart_hash;
    IJ_CHECK(s.checkpoint_interval == 0);
    ij_scene_free(&s);
    static const char *const same[][2] = {
        {"name: t\n", "name: release\n"},
        {"seed: 7\n", "seed: 8\ncheckpoint: {interval: 2.5}\n"},
        {"{duration: 10, dt_couple: 0.5, output_interval: 1.0}", "{duration: 99, dt_couple: 0.5, output_interval: 2.0, snapshot_interval: 5}"},
        {"gauges:\n", "# a comment\ncoupling: {silent_limit: 60}\ngauges:\n"},
    };
    static const char *const other_keys[][2] = {
        {"manning_n: 0.03", "manning_n: 0.031"},
        {"dt_couple: 0.5", "dt_couple: 0.25"},
        {"chainage: 10", "chainage: 11"},
        {"seed: 7\n", "seed: 7\ncoupling: {scheme: jacobi}\n"},
    };
    for (int k = 0; k < 8; k++) {
        const char *const *e = k < 4 ? same[k] : other_keys[k - 4];
        char txt[4096];
        const char *at = strstr(good, e[0]);
        IJ_CHECK(at != NULL);
        if (!at) continue;
        snprintf(txt, sizeof txt, "%.*s%s%s", (int)(at - good), good, e[1], at + strlen(e[0]));
        IJ_CHECK(ij_scene_load_string(&s, "t.yaml", txt, NULL) == 0);
        if (k < 4) IJ_CHECK(s.restart_hash == r0);
        else IJ_CHECK(s.restart_hash != r0);
        if (k == 1) IJ_CHECK_ABS(s.checkpoint_interval, 2.5, 0);
        ij_scene_free(&s);
    }
    /* A survey reached by another path (an ensemble's members name it with
     * an absolute path, the checkpoint's scene relatively): the same restart
     * hash; the same name with other content: another */
    {
        char dir[] = "/tmp/ij_rhashXXXXXX";
        IJ_CHECK(mkdtemp(dir) != NULL);
        char sub[300], p1[340], p2[340], y1[340], y2[340];
        snprintf(sub, sizeof sub, "%s/b", dir);
        IJ_CHECK(mkdir(sub, 0700) == 0);
        snprintf(p1, sizeof p1, "%s/s.csv", dir);
        snprintf(p2, sizeof p2, "%s/s.csv", sub);
        const char *csv = "chainage,y,z\n0,-10,12\n0,0,10\n0,10,12\n9,-10,11\n9,0,9\n9,10,11\n";
        for (int k = 0; k < 2; k++) {
            FILE *f = fopen(k ? p2 : p1, "w");
            IJ_CHECK(f != NULL);
            if (f) fputs(csv, f), fclose(f);
        }
#define RH_SCENE(path) "name: t\ntime: {duration: 10, dt_couple: 0.5}\nchannel:\n  shape: survey\n" \
                       "  survey: " path "\n  spacing: 3\n  manning_n: 0.03\n  profile_points: 21\n"
        char t1[600], t2[600];
        snprintf(t1, sizeof t1, RH_SCENE("s.csv"));
        snprintf(t2, sizeof t2, RH_SCENE("%s"), p1);
#undef RH_SCENE
        snprintf(y1, sizeof y1, "%s/a.yaml", dir);
        snprintf(y2, sizeof y2, "%s/a.yaml", sub);
        uint64_t h[4];
        IJ_CHECK(ij_scene_load_string(&s, y1, t1, dir) == 0); /* dir/s.csv, relative */
        h[0] = s.restart_hash;
        ij_scene_free(&s);
        IJ_CHECK(ij_scene_load_string(&s, y2, t2, sub) == 0); /* dir/s.csv, absolute, from dir/b */
        h[1] = s.restart_hash;
        ij_scene_free(&s);
        IJ_CHECK(ij_scene_load_string(&s, y2, t1, sub) == 0); /* dir/b/s.csv: a copy */
        h[2] = s.restart_hash;
        ij_scene_free(&s);
        FILE *f = fopen(p2, "w");
        IJ_CHECK(f != NULL);
        if (f) fputs("chainage,y,z\n0,-10,12\n0,0,10\n0,10,12\n9,-10,11\n9,0,8\n9,10,11\n", f), fclose(f);
        IJ_CHECK(ij_scene_load_string(&s, y2, t1, sub) == 0); /* dir/b/s.csv: another bed */
        h[3] = s.restart_hash;
        ij_scene_free(&s);
        IJ_CHECK(h[0] == h[1] && h[0] == h[2]);
        IJ_CHECK(h[3] != h[0]);
        printf("restart hash: %016llx by a relative path, by an absolute one, of a copy; %016llx of "
               "another survey\n", (unsigned long long)h[0], (unsigned long long)h[3]);
        remove(p1);
        remove(p2);
        rmdir(sub);
        rmdir(dir);
    }
    return ij_test_finish("test_scene");
}
