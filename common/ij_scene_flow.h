/* The scene's `flow` section (parsed in scene_flow.c). Owned by the flow service. */
#ifndef IJ_SCENE_FLOW_H
#define IJ_SCENE_FLOW_H

typedef struct {
    int present;          /* a `flow` section exists */
    char model[64];       /* flow model name, "preissmann" by default */
} ij_flow_scene;

#endif
