/* icejam-export on crafted logs: it must end with an exit code (never a
 * signal), say what it could not read, and not allocate by what the bytes
 * claim.
 *   test_export_crafted PATH_TO_icejam-export
 * Logs written here, each with a valid hello of a 3-section, 10-window run:
 *   1. then a flow state whose section count is 0x20000001, a status with a
 *      negative string length, and an event header claiming 2 GB of data;
 *   2. a hello claiming 2e9 windows (the tables it would size: hundreds of GB),
 *      and one claiming 2e7 windows but 3 output rows (its per-window entries);
 *   3. only a hello whose type-name array count is crafted (the half-decoded
 *      hello, which the exporter must not free as if whole);
 *   4. a whole run's log (hello, flow states 0..10, end) with one stage of
 *      step 5 changed to 1e6 after it was written: exit 4 (TAMPERED), the
 *      event named; the same log unchanged is complete (exit 0); the log
 *      read with another key holds no authentic hello (exit 1).
 * Every event is sealed with the test's key (a process of the run sending
 * crafted bytes), as the exporter reads only authenticated events. */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <lcm/eventlog.h>

#include "icejam_schema.h"
#include "ij_auth.h"
#include "ij_couple.h"
#include "ij_test.h"

static unsigned char buf[8192];
static ij_auth_ctx sealer;

static int encode_hello_n(int nsteps, int ntypes, double output_interval)
{
    static char *tn[1] = {(char *)"icejam.x"};
    static int64_t fp[1] = {7};
    static double ch[3] = {0, 3, 6};
    icejam_hello_t h = {0};
    h.run_id = 99;
    h.step = -1;
    h.service = (char *)"flow";
    h.partner = (char *)"";
    h.scene_name = (char *)"crafted";
    h.scene_path = (char *)"crafted.yaml"; h.flow_model = (char *)"";
    h.scene_text = (char *)"name: crafted\n";
    h.dt_couple = 0.1;
    h.output_interval = output_interval;
    h.nsteps = nsteps;
    h.nsections = 3;
    h.chainage = h.z_bed = h.width = h.y_left = h.y_right = ch;
    h.ntypes = ntypes;
    h.type_name = tn;
    h.fingerprint = fp;
    return icejam_hello_t_encode(buf, 0, sizeof buf, &h);
}

static int encode_hello(int nsteps) { return encode_hello_n(nsteps, 0, 0.1); }
static int encode_hello_types(int ntypes) { return encode_hello_n(10, ntypes, 0.1); }

static void put(lcm_eventlog_t *log, const char *channel, const void *data, int len, int64_t k)
{
    lcm_eventlog_event_t ev = {0};
    ev.eventnum = k;
    ev.timestamp = k;
    ev.channellen = (int32_t)strlen(channel);
    ev.channel = (char *)channel;
    int sl;
    unsigned char *sb = ij_auth_seal(&sealer, channel, data, len, &sl);
    ev.datalen = sl;
    ev.data = sb;
    IJ_CHECK(lcm_eventlog_write_event(log, &ev) == 0);
    free(sb);
}

/* ASan reserves terabytes of shadow: no address-space cap there (GCC says
 * so with __SANITIZE_ADDRESS__, clang 14 only with __has_feature). */
#if defined(__SANITIZE_ADDRESS__)
#define IJ_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define IJ_ASAN 1
#endif
#endif

/* Run the exporter with its address space capped at 2 GiB: an allocation by
 * a crafted count fails instead of succeeding lazily. Returns the exit code,
 * or 1000 + signal. */
static int run_export(const char *exe, const char *in, const char *out)
{
    fflush(stdout);
    pid_t p = fork();
    if (p == 0) {
#ifndef IJ_ASAN
        struct rlimit rl = {2UL << 30, 2UL << 30};
        setrlimit(RLIMIT_AS, &rl);
#endif
        if (!freopen("/dev/null", "w", stdout)) _exit(126);
        execl(exe, exe, in, out, (char *)NULL);
        _exit(127);
    }
    int st = 0;
    waitpid(p, &st, 0);
    return WIFEXITED(st) ? WEXITSTATUS(st) : 1000 + WTERMSIG(st);
}

int main(int argc, char **argv)
{
    if (argc != 2) {
        fprintf(stderr, "usage: test_export_crafted PATH_TO_icejam-export\n");
        return 2;
    }
    const char *exe = argv[1];
    char why[512];
    unlink("crafted.key");
    IJ_CHECK(ij_auth_key_create("crafted.key", why, sizeof why) == 0);
    ij_auth_key key;
    IJ_CHECK(ij_auth_key_load("crafted.key", &key, why, sizeof why) == 0);
    ij_auth_ctx_init(&sealer, &key, "flow");
    setenv("IJ_KEY_FILE", "crafted.key", 1);

    /* 1 */
    lcm_eventlog_t *log = lcm_eventlog_create("crafted1.lcm", "w");
    IJ_CHECK(log != NULL);
    int len = encode_hello(10);
    put(log, IJ_CH_HELLO, buf, len, 0);
    icejam_flow_state_t f = {0};
    f.run_id = 99;
    len = icejam_flow_state_t_encode(buf, 0, sizeof buf, &f);
    memset(buf + len, 0x41, 96 - (size_t)len);
    buf[28] = 0x20; buf[29] = 0; buf[30] = 0; buf[31] = 1;
    put(log, IJ_CH_FLOW, buf, 96, 1);
    icejam_status_t s = {0};
    s.run_id = 99;
    s.service = (char *)"flow";
    s.text = (char *)"";
    len = icejam_status_t_encode(buf, 0, sizeof buf, &s);
    buf[28] = 0xff; buf[29] = 0xff; buf[30] = 0xff; buf[31] = 0xf0;
    put(log, IJ_CH_STATUS, buf, len, 2);
    lcm_eventlog_destroy(log);
    /* an event header claiming 0x7ffffff0 bytes of data, then 40 bytes */
    FILE *fp = fopen("crafted1.lcm", "ab");
    unsigned char hdr[28] = {0xED, 0xA1, 0xDA, 0x01};
    hdr[23] = 11;
    hdr[24] = 0x7f; hdr[25] = 0xff; hdr[26] = 0xff; hdr[27] = 0xf0;
    fwrite(hdr, 1, sizeof hdr, fp);
    fwrite("ICEJAM_FLOWAAAAAAAAAAAAAAAAAAAAAAAAAAAAA", 1, 40, fp);
    fclose(fp);
    int rc = run_export(exe, "crafted1.lcm", "crafted1.h5");
    printf("crafted counts and lengths: icejam-export exit %d\n", rc);
    IJ_CHECK(rc == 3); /* written, incomplete: what it could read, and why not the rest */

    /* 2 */
    log = lcm_eventlog_create("crafted2.lcm", "w");
    len = encode_hello(2000000000);
    put(log, IJ_CH_HELLO, buf, len, 0);
    lcm_eventlog_destroy(log);
    rc = run_export(exe, "crafted2.lcm", "crafted2.h5");
    printf("hello claiming 2e9 windows: icejam-export exit %d\n", rc);
    IJ_CHECK(rc == 1);
    /* 2b: 2e7 windows with one output row every 1e6 s: few table rows, but
     * every window has its own flags, hashes and iteration entries (64
     * bytes: 1.3 GB for a 1 kB log, and minutes of loops over them) */
    log = lcm_eventlog_create("crafted2b.lcm", "w");
    len = encode_hello_n(20000000, 0, 1e6);
    put(log, IJ_CH_HELLO, buf, len, 0);
    lcm_eventlog_destroy(log);
    rc = run_export(exe, "crafted2b.lcm", "crafted2b.h5");
    printf("hello claiming 2e7 windows and 3 rows: icejam-export exit %d\n", rc);
    IJ_CHECK(rc == 1);

    /* 3: the hello's ntypes, found where an encoding with one type first
       differs from one with none (the count's low byte: 3 bytes in) */
    log = lcm_eventlog_create("crafted3.lcm", "w");
    static unsigned char one[8192];
    len = encode_hello_types(1);
    memcpy(one, buf, (size_t)len);
    len = encode_hello_types(0);
    int at = -1;
    for (int k = 8; k < len; k++)
        if (buf[k] != one[k]) {
            at = k - 3;
            break;
        }
    IJ_CHECK(at > 0);
    buf[at] = 0x10; /* ntypes = 0x10000000 */
    put(log, IJ_CH_HELLO, buf, len, 0);
    lcm_eventlog_destroy(log);
    rc = run_export(exe, "crafted3.lcm", "crafted3.h5");
    printf("hello with a crafted type count: icejam-export exit %d\n", rc);
    IJ_CHECK(rc == 1);

    /* 4: a run of the flow alone, 10 windows */
    {
        log = lcm_eventlog_create("tamper.lcm", "w");
        /* a hello of a real run: every type with its fingerprint */
        static char *tn[8] = {"icejam.hello_t", "icejam.flow_state_t", "icejam.ice_state_t",
                              "icejam.diag_t", "icejam.floes_t", "icejam.status_t",
                              "icejam.request_t", "icejam.end_t"};
        static double ch3[3] = {0, 3, 6};
        int64_t fp8[8] = {__icejam_hello_t_get_hash(), __icejam_flow_state_t_get_hash(),
                          __icejam_ice_state_t_get_hash(), __icejam_diag_t_get_hash(),
                          __icejam_floes_t_get_hash(), __icejam_status_t_get_hash(),
                          __icejam_request_t_get_hash(), __icejam_end_t_get_hash()};
        icejam_hello_t h = {0};
        h.run_id = 99; h.step = -1; h.service = "flow"; h.partner = ""; h.ready = 1;
        h.scene_name = "tamper"; h.scene_path = ""; h.scene_text = ""; h.flow_model = "";
        h.dt_couple = 0.1; h.output_interval = 0.1; h.nsteps = 10; h.nsections = 3;
        h.chainage = h.z_bed = h.width = h.y_left = h.y_right = ch3;
        h.ntypes = 8; h.type_name = tn; h.fingerprint = fp8;
        len = icejam_hello_t_encode(buf, 0, sizeof buf, &h);
        put(log, IJ_CH_HELLO, buf, len, 0);
        double st[3] = {100, 100.5, 101}, z[3] = {0, 0, 0};
        for (int k = 0; k <= 10; k++) {
            icejam_flow_state_t m = {0};
            m.run_id = 99; m.step = k; m.time = 0.1 * k; m.n = 3;
            m.stage = st; m.discharge = m.velocity = m.porous_force = m.shear_force = m.slope = z;
            len = icejam_flow_state_t_encode(buf, 0, sizeof buf, &m);
            put(log, IJ_CH_FLOW, buf, len, 1 + k);
        }
        char *chn[8];
        int32_t cnt[8] = {1, 11, 0, 0, 0, 0, 0, 1};
        for (int i = 0; i < 8; i++)
            chn[i] = (char *)ij_couple_channel_names[i];
        icejam_end_t e = {0};
        e.run_id = 99; e.step = 10; e.time = 1.0; e.service = "flow"; e.ok = 1; e.text = "";
        e.nchannels = 8; e.channel = chn; e.count = cnt;
        len = icejam_end_t_encode(buf, 0, sizeof buf, &e);
        put(log, IJ_CH_END, buf, len, 12);
        lcm_eventlog_destroy(log);
        rc = run_export(exe, "tamper.lcm", "tamper.h5");
        printf("the run's log unchanged: icejam-export exit %d\n", rc);
        IJ_CHECK(rc == 0);
        /* stage[0] of step 5 (event 7 of the file) -> 1e6: the 8 bytes of 100.0 in
         * that event's data (fingerprint 8, run 8, step 4, time 8, n 4: offset 32) */
        FILE *fl = fopen("tamper.lcm", "r+b");
        IJ_CHECK(fl != NULL);
        static unsigned char all[65536];
        size_t nall = fread(all, 1, sizeof all, fl);
        size_t off = 0;
        for (int evn = 1; off + 28 <= nall; evn++) {
            uint32_t cl = (uint32_t)all[off + 20] << 24 | (uint32_t)all[off + 21] << 16 |
                          (uint32_t)all[off + 22] << 8 | all[off + 23];
            uint32_t dl = (uint32_t)all[off + 24] << 24 | (uint32_t)all[off + 25] << 16 |
                          (uint32_t)all[off + 26] << 8 | all[off + 27];
            if (evn == 7) {
                unsigned char *d = all + off + 28 + cl + 32;
                double v = 1e6;
                uint64_t u;
                memcpy(&u, &v, 8);
                for (int b = 0; b < 8; b++)
                    d[b] = (unsigned char)(u >> (56 - 8 * b));
                break;
            }
            off += 28 + cl + dl;
        }
        fseek(fl, 0, SEEK_SET);
        fwrite(all, 1, nall, fl);
        fclose(fl);
        fflush(stdout);
        pid_t p = fork();
        if (p == 0) {
            if (!freopen("tamper.out", "w", stdout)) _exit(126);
            execl(exe, exe, "tamper.lcm", "tamper2.h5", (char *)NULL);
            _exit(127);
        }
        int wst = 0;
        waitpid(p, &wst, 0);
        rc = WIFEXITED(wst) ? WEXITSTATUS(wst) : 1000;
        char out[8192] = "";
        FILE *fo = fopen("tamper.out", "r");
        if (fo) {
            out[fread(out, 1, sizeof out - 1, fo)] = 0;
            fclose(fo);
        }
        printf("one stage changed: icejam-export exit %d\n%s", rc, out);
        IJ_CHECK(rc == 4);
        IJ_CHECK(strstr(out, "event 7 on ICEJAM_FLOW (step 5)") != NULL);
        IJ_CHECK(strstr(out, "TAMPERED") != NULL);
        IJ_CHECK(strstr(out, "MISSING steps 5") != NULL); /* the changed state is not used */
        /* another key: nothing of the log authenticates */
        unlink("other.key");
        IJ_CHECK(ij_auth_key_create("other.key", why, sizeof why) == 0);
        setenv("IJ_KEY_FILE", "other.key", 1);
        rc = run_export(exe, "tamper.lcm", "tamper3.h5");
        printf("another key: icejam-export exit %d\n", rc);
        IJ_CHECK(rc == 1);
        setenv("IJ_KEY_FILE", "crafted.key", 1);
    }
    return ij_test_finish("coupling.export_crafted");
}
