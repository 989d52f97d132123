/* Placeholder for the coupled mode; the coupling work replaces this file by
 * dem_service/coupled.c (and swaps it in CMakeLists.txt). */
#include <stdio.h>

#include "dem_service.h"

int dem_run_coupled(const ij_scene *s, const ij_channel *ch, int argc, char **argv)
{
    (void)s, (void)ch, (void)argc, (void)argv;
    fprintf(stderr, "icejam-dem: coupled mode not available (use --standalone with a "
                    "scene that has prescribed_flow)\n");
    return 2;
}
