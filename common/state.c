#include "ij_state.h"

#include <stdlib.h>

int ij_ice_sections_alloc(ij_ice_sections *s, int n)
{
    s->n = n;
    s->bottom = calloc((size_t)n, sizeof(double));
    s->top = calloc((size_t)n, sizeof(double));
    s->porosity = calloc((size_t)n, sizeof(double));
    s->volume = calloc((size_t)n, sizeof(double));
    s->velocity = calloc((size_t)n, sizeof(double));
    s->drag = calloc((size_t)n, sizeof(double));
    if (!s->bottom || !s->top || !s->porosity || !s->volume || !s->velocity || !s->drag) {
        ij_ice_sections_free(s);
        return -1;
    }
    return 0;
}

void ij_ice_sections_free(ij_ice_sections *s)
{
    free(s->bottom);
    free(s->top);
    free(s->porosity);
    free(s->volume);
    free(s->velocity);
    free(s->drag);
    s->bottom = s->top = s->porosity = s->volume = s->velocity = s->drag = NULL;
    s->n = 0;
}

int ij_flow_sections_alloc(ij_flow_sections *s, int n)
{
    s->n = n;
    s->stage = calloc((size_t)n, sizeof(double));
    s->discharge = calloc((size_t)n, sizeof(double));
    s->velocity = calloc((size_t)n, sizeof(double));
    s->porous_force = calloc((size_t)n, sizeof(double));
    s->slope = calloc((size_t)n, sizeof(double));
    if (!s->stage || !s->discharge || !s->velocity || !s->porous_force || !s->slope) {
        ij_flow_sections_free(s);
        return -1;
    }
    return 0;
}

void ij_flow_sections_free(ij_flow_sections *s)
{
    free(s->stage);
    free(s->discharge);
    free(s->velocity);
    free(s->porous_force);
    free(s->slope);
    s->stage = s->discharge = s->velocity = s->porous_force = s->slope = NULL;
    s->n = 0;
}
