/* Registry of flow models. A new model: one file defining a flow_model_ops
 * and one line below. */
#include <string.h>

#include "ij_log.h"

#include "flow_model.h"

extern const flow_model_ops flow_preissmann_ops; /* preissmann.c: full Saint-Venant */
extern const flow_model_ops flow_diffusive_ops;  /* diffusive.c: no inertia terms */
extern const flow_model_ops flow_fv_ops;         /* fv.c: finite volume, shock-capturing */

static const flow_model_ops *const registry[] = {
    &flow_preissmann_ops, /* the default: first */
    &flow_diffusive_ops,
    &flow_fv_ops,
};

int flow_model_count(void) { return (int)(sizeof registry / sizeof registry[0]); }

const flow_model_ops *flow_model_get(int k)
{
    return k >= 0 && k < flow_model_count() ? registry[k] : NULL;
}

const flow_model_ops *flow_model_find(const char *name)
{
    for (int k = 0; k < flow_model_count(); k++)
        if (strcmp(registry[k]->name, name) == 0) return registry[k];
    return NULL;
}

ij_ckpt *flow_model_snapshot(const flow_model_ops *ops, const void *m)
{
    if (!ops->save || !ops->load) {
        ij_error("flow: model '%s' cannot roll a window back (it has no save/load "
                 "operations): coupling.scheme implicit needs a model that has them",
                 ops->name);
        return NULL;
    }
    ij_ckpt *c = ij_ckpt_mem("flow");
    if (c && ops->save(m, c) != 0) {
        ij_ckpt_close(c);
        return NULL;
    }
    return c;
}

int flow_model_rollback(const flow_model_ops *ops, const ij_scene *s, const ij_channel *ch,
                        void **m, ij_ckpt *c)
{
    ops->destroy(*m);
    *m = NULL;
    if (ops->create(s, ch, m) != 0 || ops->load(*m, c) != 0) {
        ij_error("flow: model '%s' could not be restored to the window's start from %s",
                 ops->name, ij_ckpt_path(c));
        return -1;
    }
    return 0;
}
