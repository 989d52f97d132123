/* dem_v4.h's operations as the build compiles them (intrinsics with AVX) */
#define V4_APPLY v4_apply_native
#include "v4_apply.h"
