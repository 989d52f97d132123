/* icejam-dem --scene S.yaml [--standalone --out F.h5] [--threads N] */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dem_service.h"
#include "ij_log.h"

static void usage(void)
{
    fprintf(stderr, "usage: icejam-dem --scene S.yaml [--standalone --out F.h5] [--quiet]\n"
                    "  --standalone  run with the scene's prescribed_flow, no flow process\n"
                    "  --out F.h5    results file of the standalone run (XDMF beside it)\n");
}

int main(int argc, char **argv)
{
    ij_log_set_program("icejam-dem");
    const char *scene = NULL, *out = NULL;
    int standalone = 0;
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--scene") && i + 1 < argc) scene = argv[++i];
        else if (!strcmp(argv[i], "--out") && i + 1 < argc) out = argv[++i];
        else if (!strcmp(argv[i], "--standalone")) standalone = 1;
        else if (!strcmp(argv[i], "--quiet")) ij_log_set_level(IJ_LOG_WARN);
        else if (!strcmp(argv[i], "--help") || !strcmp(argv[i], "-h")) {
            usage();
            return 0;
        } else if (!standalone) {
            continue; /* options of the coupled mode are read by dem_run_coupled */
        } else {
            ij_error("unknown argument '%s'", argv[i]);
            usage();
            return 2;
        }
    }
    if (!scene) {
        ij_error("--scene is required");
        usage();
        return 2;
    }
    ij_scene s;
    if (ij_scene_load(&s, scene) != 0) return 1;
    ij_channel ch;
    if (ij_channel_build(&s, &ch) != 0) {
        ij_scene_free(&s);
        return 1;
    }
    int rc;
    if (standalone) {
        if (!out) {
            ij_error("--standalone needs --out F.h5");
            rc = 2;
        } else {
            rc = dem_run_standalone(&s, &ch, out);
        }
    } else {
        rc = dem_run_coupled(&s, &ch, argc, argv);
    }
    ij_channel_free(&ch);
    ij_scene_free(&s);
    return rc;
}
