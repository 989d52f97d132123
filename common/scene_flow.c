#include "ij_scene.h"

#include <string.h>

/* Placeholder until the flow service defines its keys: accepts `flow.model`. */
int ij_scene_flow_parse(ij_scene *s, const ij_node *root)
{
    ij_cfg *c = &s->cfg;
    const ij_node *f = ij_cfg_map(c, root, "flow", 0);
    strcpy(s->flow.model, "preissmann");
    if (!f) return c->failed ? -1 : 0;
    s->flow.present = 1;
    ij_cfg_string(c, f, "model", 0, s->flow.model, sizeof s->flow.model);
    return c->failed ? -1 : 0;
}

void ij_scene_flow_free(ij_flow_scene *f) { (void)f; }
