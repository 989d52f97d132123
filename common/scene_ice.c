#include "ij_scene.h"

/* Placeholder until the DEM service defines its keys. */
int ij_scene_ice_parse(ij_scene *s, const ij_node *root)
{
    ij_cfg *c = &s->cfg;
    const ij_node *ice = ij_cfg_map(c, root, "ice", 0);
    s->ice.present = ice != 0;
    s->has_ice = s->ice.present;
    return c->failed ? -1 : 0;
}

void ij_scene_ice_free(ij_ice_scene *ice) { (void)ice; }
