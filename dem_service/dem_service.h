/* Entry points of the icejam-dem process (main.c). */
#ifndef DEM_SERVICE_H
#define DEM_SERVICE_H

#include "ij_channel.h"
#include "ij_scene.h"

/* Coupled run over LCM (dem_service/coupled.c). argc/argv are the full
 * command line. Returns the process exit code. */
int dem_run_coupled(const ij_scene *s, const ij_channel *ch, int argc, char **argv);

/* Standalone run with the scene's prescribed_flow, writing `out` (HDF5) and an
 * XDMF file beside it. Returns the process exit code. */
int dem_run_standalone(const ij_scene *s, const ij_channel *ch, const char *out);

#endif
