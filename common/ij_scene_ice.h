/* The scene's `ice`, `structure` and `prescribed_flow` sections (scene_ice.c).
 * Owned by the DEM service. */
#ifndef IJ_SCENE_ICE_H
#define IJ_SCENE_ICE_H

typedef struct {
    int present;          /* an `ice` section exists */
} ij_ice_scene;

#endif
