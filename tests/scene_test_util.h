/* Bad-scene checks shared by the scene tests: replace the first `from` in a
 * good scene by `to`, load it, and expect a failure whose message contains
 * want1 (and want2 if not NULL): the file, the line and the key name. */
#ifndef IJ_SCENE_TEST_UTIL_H
#define IJ_SCENE_TEST_UTIL_H

#include <stdio.h>
#include <string.h>

#include "ij_scene.h"
#include "ij_test.h"

static void ij_expect_scene_error(const char *good, const char *from, const char *to,
                                  const char *want1, const char *want2)
{
    char text[8192];
    const char *p = strstr(good, from);
    IJ_CHECK(p != NULL);
    if (!p) return;
    snprintf(text, sizeof text, "%.*s%s%s", (int)(p - good), good, to, p + strlen(from));
    ij_scene s;
    int rc = ij_scene_load_string(&s, "bad.yaml", text, NULL);
    IJ_CHECK(rc != 0);
    if (rc == 0) {
        fprintf(stderr, "accepted a bad scene:\n%s\n", text);
    } else {
        int ok1 = strstr(s.cfg.msg, want1) != NULL, ok2 = !want2 || strstr(s.cfg.msg, want2);
        IJ_CHECK(ok1 && ok2);
        if (!(ok1 && ok2))
            fprintf(stderr, "message '%s' lacks '%s'/'%s'\n", s.cfg.msg, want1, want2 ? want2 : "");
        else
            printf("ok: %s\n", s.cfg.msg);
    }
    ij_scene_free(&s);
}

#endif
