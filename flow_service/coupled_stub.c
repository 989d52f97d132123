/* Placeholder for the coupled mode until flow_service/coupled.c exists
 * (CMakeLists.txt picks coupled.c over this file when it is present). */
#include "flow_service.h"
#include "ij_log.h"

int flow_run_coupled(const ij_scene *s, const char *model_name, const char *out_path)
{
    (void)s;
    (void)model_name;
    (void)out_path;
    ij_error("coupled mode not available (run with --standalone --out F.h5)");
    return 2;
}
