/* The DEM's state in a checkpoint file (dem_checkpoint.c; the file and its
 * header: common/ij_ckpt.h; the layout: docs/outputs.md, "Checkpoints"). */
#ifndef DEM_CHECKPOINT_H
#define DEM_CHECKPOINT_H

#include "dem.h"
#include "ij_ckpt.h"

/* Everything a step reads that earlier steps wrote. Between steps only. */
int dem_checkpoint_save(const dem *d, ij_ckpt *c);
/* Into a DEM just created from the checkpoint's scene (no floes yet, no
 * dem_prepare): afterwards it is the DEM that wrote the checkpoint. reseed:
 * a new random stream from `seed` for what comes next (feeding positions,
 * sizes of the floes not created yet), else the saved stream continues. */
int dem_checkpoint_load(dem *d, ij_ckpt *c, int reseed, unsigned long long seed);

/* The implicit coupling's rollback of a window (docs/model.md, "Implicit
 * coupling"): a new DEM built from the scene with the state that
 * dem_checkpoint_save wrote into `c` (an in-memory ij_ckpt_mem at the
 * window's start), the same random stream; NULL after a message. The caller
 * frees the DEM it replaces. */
dem *dem_checkpoint_restore(const ij_scene *s, const ij_channel *ch, ij_ckpt *c);

#endif
