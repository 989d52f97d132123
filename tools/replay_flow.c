/* icejam-replay-flow: drive a flow model open loop with the ice recorded in the
 * LCM log of a coupled run, to compare flow models on the same ice.
 *
 *   icejam-replay-flow --scene S.yaml --ice RUN.lcm --out F.h5 [--model NAME]
 *
 * The scene may differ from the recorded one in its flow section (another
 * model, other numerics); sections and coupling window must be the same. */
#include <stdio.h>
#include <string.h>

#include "flow_model.h"
#include "flow_replay.h"
#include "ij_log.h"
#include "ij_scene.h"

int main(int argc, char **argv)
{
    ij_log_set_program("icejam-replay-flow");
    const char *scene = NULL, *ice = NULL, *out = NULL, *model = NULL;
    for (int a = 1; a < argc; a++) {
        const char *o = argv[a];
        if (a + 1 < argc && (!strcmp(o, "--scene") || !strcmp(o, "--ice") ||
                             !strcmp(o, "--replay-ice") || !strcmp(o, "--out") ||
                             !strcmp(o, "--model"))) {
            const char *v = argv[++a];
            if (!strcmp(o, "--scene")) scene = v;
            else if (!strcmp(o, "--out")) out = v;
            else if (!strcmp(o, "--model")) model = v;
            else ice = v;
        } else {
            fprintf(stderr, "usage: icejam-replay-flow --scene S.yaml --ice RUN.lcm --out F.h5 "
                            "[--model NAME]\n");
            return 2;
        }
    }
    if (!scene || !ice || !out) {
        fprintf(stderr, "usage: icejam-replay-flow --scene S.yaml --ice RUN.lcm --out F.h5 "
                        "[--model NAME]\n");
        return 2;
    }
    ij_scene s;
    if (ij_scene_load(&s, scene) != 0) {
        ij_scene_free(&s);
        return 1;
    }
    const char *name = model ? model : s.flow.model;
    if (!flow_model_find(name)) {
        ij_error("unknown flow model '%s'", name);
        ij_scene_free(&s);
        return 2;
    }
    int code = flow_run_replay(&s, name, ice, out);
    ij_scene_free(&s);
    return code;
}
