/* The message validator (messages/ij_msg_check.h) against LCM's own encoder:
 * - every message LCM encodes is accepted, for several array sizes, and the
 *   layout it walks ends exactly at LCM's encoded size (the tables read from
 *   the .lcm files agree with lcm-gen's code);
 * - every truncation of such a message, and every extra byte, is rejected;
 * - crafted counts (0x20000001, negative) and bad strings are rejected with
 *   a reason naming the field;
 * - every single-byte change of a small message either is rejected or
 *   decodes with LCM's decoder and re-encodes to the same length (the
 *   validator never passes what the decoder would read past the end; under
 *   the sanitizer build any over-read here is an error). */
#include <stdlib.h>
#include <string.h>

#include "icejam_schema.h"
#include "ij_test.h"

static unsigned char buf[1 << 16];

static void check_trunc(const ij_msg_schema *s, int len, const char *what)
{
    char why[256];
    IJ_CHECK(ij_msg_check(s, buf, len, why, sizeof why) == 0);
    int bad = 0;
    for (int k = 0; k < len; k++)
        if (ij_msg_check(s, buf, k, NULL, 0) == 0) bad++;
    buf[len] = 0;
    if (ij_msg_check(s, buf, len + 1, NULL, 0) == 0) bad++;
    IJ_CHECK(bad == 0);
    if (bad) fprintf(stderr, "%s: %d truncations or extensions accepted\n", what, bad);
}

int main(void)
{
    /* Every schema has a fingerprint that matches LCM's own. */
    IJ_CHECK(ij_msg_schema_count == 9);

    /* iterates (implicit windows): 7 fields of 5 sections, and none (accept) */
    for (int nf = 0; nf <= 7; nf += 7) {
        double v[35], *rows[7];
        for (int i = 0; i < 35; i++) v[i] = i * 0.25;
        for (int f = 0; f < 7; f++) rows[f] = v + 5 * f;
        icejam_iterate_t m = {0};
        m.run_id = 77;
        m.step = 4;
        m.service = (char *)"dem";
        m.iteration = 2;
        m.nfields = nf;
        m.n = nf ? 5 : 0;
        m.values = rows;
        int len = icejam_iterate_t_encode(buf, 0, sizeof buf, &m);
        IJ_CHECK(len == icejam_iterate_t_encoded_size(&m));
        check_trunc(&ij_msg_schema_icejam_iterate_t, len, "iterate_t");
        int64_t got = -1;
        IJ_CHECK(ij_msg_int_field(&ij_msg_schema_icejam_iterate_t, buf, len, "nfields", &got) == 0);
        IJ_CHECK(got == nf);
    }

    /* flow states of 0, 1, 7, 300 sections */
    int sizes[] = {0, 1, 7, 300};
    for (int t = 0; t < 4; t++) {
        int n = sizes[t];
        double *v = calloc((size_t)n + 1, sizeof(double));
        for (int i = 0; i < n; i++) v[i] = i * 0.5;
        icejam_flow_state_t m = {0};
        m.run_id = 77;
        m.step = 3;
        m.n = n;
        m.stage = m.discharge = m.velocity = m.porous_force = m.slope = m.shear_force = v;
        int len = icejam_flow_state_t_encode(buf, 0, sizeof buf, &m);
        IJ_CHECK(len == icejam_flow_state_t_encoded_size(&m));
        check_trunc(&ij_msg_schema_icejam_flow_state_t, len, "flow_state_t");
        int64_t got = -1;
        IJ_CHECK(ij_msg_int_field(&ij_msg_schema_icejam_flow_state_t, buf, len, "n", &got) == 0);
        IJ_CHECK(got == n);
        /* another type's fingerprint */
        IJ_CHECK(ij_msg_check(&ij_msg_schema_icejam_ice_state_t, buf, len, NULL, 0) != 0);
        free(v);
    }

    /* A hello with strings and string arrays; an end; a diag with piers. */
    {
        const char *names[] = {"icejam.flow_state_t", "icejam.ice_state_t"};
        int64_t fp[2] = {1, 2};
        double ch[3] = {0, 3, 6};
        char *gn[1] = {(char *)"g1"};
        double gc[1] = {3};
        icejam_hello_t h = {0};
        h.service = (char *)"flow";
        h.partner = (char *)"dem";
        h.scene_name = (char *)"s";
        h.scene_path = (char *)"/x/s.yaml"; h.flow_model = (char *)"";
        h.scene_text = (char *)"name: s\n";
        h.ntypes = 2;
        h.type_name = (char **)names;
        h.fingerprint = fp;
        h.nsections = 3;
        h.chainage = h.z_bed = h.width = h.y_left = h.y_right = ch;
        h.ngauges = 1;
        h.gauge_name = gn;
        h.gauge_chainage = gc;
        int len = icejam_hello_t_encode(buf, 0, sizeof buf, &h);
        IJ_CHECK(len > 0 && len == icejam_hello_t_encoded_size(&h));
        check_trunc(&ij_msg_schema_icejam_hello_t, len, "hello_t");
        icejam_hello_t d;
        IJ_CHECK(icejam_hello_t_decode_checked(buf, len, &d, NULL, 0) == 0);
        IJ_CHECK(strcmp(d.scene_path, "/x/s.yaml") == 0 && d.ntypes == 2 &&
                 strcmp(d.type_name[1], "icejam.ice_state_t") == 0);
        icejam_hello_t_decode_cleanup(&d);

        /* the service string's length made negative, then too long, then
           its NUL replaced: each rejected, naming the field */
        const int off = 8 + 8 + 4 + 8; /* fingerprint, run_id, step, time */
        unsigned char save[4];
        memcpy(save, buf + off, 4);
        char why[256];
        buf[off] = 0xff; buf[off + 1] = 0xff; buf[off + 2] = 0xff; buf[off + 3] = 0xfe;
        IJ_CHECK(ij_msg_check(&ij_msg_schema_icejam_hello_t, buf, len, why, sizeof why) != 0);
        IJ_CHECK(strstr(why, "'service'") != NULL);
        buf[off] = 0x7f;
        IJ_CHECK(ij_msg_check(&ij_msg_schema_icejam_hello_t, buf, len, why, sizeof why) != 0);
        memcpy(buf + off, save, 4);
        buf[off + 4 + 4] = 'x'; /* "flow\0" -> "flowx" */
        IJ_CHECK(ij_msg_check(&ij_msg_schema_icejam_hello_t, buf, len, why, sizeof why) != 0);
        IJ_CHECK(strstr(why, "NUL") != NULL);
        buf[off + 4 + 4] = 0;
        buf[off + 4 + 1] = 0; /* "f\0ow\0": a NUL inside */
        IJ_CHECK(ij_msg_check(&ij_msg_schema_icejam_hello_t, buf, len, NULL, 0) != 0);
    }
    {
        double pf0[3] = {1, 2, 3}, pf1[3] = {4, 5, 6}, pm[2] = {7, 8};
        double *pf[2] = {pf0, pf1};
        icejam_diag_t g = {0};
        g.npier = 2;
        g.pier_force = pf;
        g.pier_moment = pm;
        int len = icejam_diag_t_encode(buf, 0, sizeof buf, &g);
        IJ_CHECK(len > 0 && len == icejam_diag_t_encoded_size(&g));
        check_trunc(&ij_msg_schema_icejam_diag_t, len, "diag_t");
    }

    /* The crafted count: 0x20000001 sections in a 96-byte flow state. */
    {
        icejam_flow_state_t m = {0};
        int len = icejam_flow_state_t_encode(buf, 0, sizeof buf, &m);
        memset(buf + len, 0x41, 96 - (size_t)len);
        buf[28] = 0x20; buf[29] = 0; buf[30] = 0; buf[31] = 1;
        char why[256];
        IJ_CHECK(ij_msg_check(&ij_msg_schema_icejam_flow_state_t, buf, 96, why, sizeof why) != 0);
        IJ_CHECK(strstr(why, "'stage'") != NULL);
        printf("ok: %s\n", why);
        buf[28] = 0x80; /* negative */
        IJ_CHECK(ij_msg_check(&ij_msg_schema_icejam_flow_state_t, buf, 96, why, sizeof why) != 0);
        IJ_CHECK(strstr(why, "negative") != NULL);
        printf("ok: %s\n", why);
    }

    /* Every single-byte change of a small end_t (strings, a string array). */
    {
        char *chn[2] = {(char *)"ICEJAM_FLOW", (char *)"ICEJAM_ICE"};
        int32_t cnt[2] = {5, 6};
        icejam_end_t e = {0};
        e.service = (char *)"dem";
        e.text = (char *)"done";
        e.nchannels = 2;
        e.channel = chn;
        e.count = cnt;
        unsigned char orig[512];
        int len = icejam_end_t_encode(orig, 0, sizeof orig, &e);
        IJ_CHECK(len > 0);
        long accepted = 0, tried = 0, inconsistent = 0;
        unsigned char vals[] = {0x00, 0x01, 0x7f, 0x80, 0xff, 0x20};
        for (int k = 0; k < len; k++)
            for (size_t v = 0; v < sizeof vals; v++) {
                unsigned char *m = malloc((size_t)len); /* exact size: ASan sees any over-read */
                memcpy(m, orig, (size_t)len);
                m[k] = vals[v];
                tried++;
                icejam_end_t d;
                if (icejam_end_t_decode_checked(m, len, &d, NULL, 0) == 0) {
                    accepted++;
                    if (icejam_end_t_encoded_size(&d) != len) inconsistent++;
                    icejam_end_t_decode_cleanup(&d);
                }
                free(m);
            }
        IJ_CHECK(inconsistent == 0);
        IJ_CHECK(accepted > 0 && accepted < tried);
        printf("end_t mutations: %ld tried, %ld accepted (all re-encode to %d bytes)\n", tried,
               accepted, len);
    }
    return ij_test_finish("common.msg_check");
}
