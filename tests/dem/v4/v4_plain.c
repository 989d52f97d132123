/* dem_v4.h's operations in their plain-C forms (DEM_V4_PLAIN) */
#define DEM_V4_PLAIN 1
#define V4_APPLY v4_apply_plain
#include "v4_apply.h"
