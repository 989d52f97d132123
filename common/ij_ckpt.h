/* Checkpoint files: one HDF5 file per service and checkpoint (docs/outputs.md,
 * "Checkpoints"), written under a temporary name and renamed when complete,
 * so a crash mid-write never leaves a file that looks good; read back with
 * every dataset's type and shape checked before use, so a truncated or
 * foreign file is a message naming the file and the dataset, never a crash.
 *
 * A checkpoint is a folder DIR/step_KKKKKK (K: the coupling window the run
 * resumes at) holding dem.h5 and flow.h5; each service writes and reads its
 * own file. Every file carries, as attributes of "/": `service`, `step`,
 * `time` (s), `scene_hash` and `restart_hash` (ij_scene_restart_hash), `seed`,
 * `nsections`, `scheme` and the scene text (`scene`).
 *
 * Errors: functions return 0, or -1 after ij_error() named the file, the
 * dataset and what differs. */
#ifndef IJ_CKPT_H
#define IJ_CKPT_H

#include <stddef.h>
#include <stdint.h>

struct ij_scene;

typedef enum { IJ_CKPT_F64, IJ_CKPT_I32, IJ_CKPT_I64, IJ_CKPT_U8 } ij_ckpt_type;

typedef struct ij_ckpt ij_ckpt;

/* The folder of the checkpoint of window `step` under `dir` (no I/O). */
void ij_ckpt_folder(const char *dir, int step, char *out, size_t outsize);
/* mkdir -p: the folder and its missing parents; 0 or -1 (errno set). */
int ij_mkdir_p(const char *dir);

/* Write: create the folder if needed, open FOLDER/SERVICE.h5.tmp and write the
 * header attributes (scene, step, time); ij_ckpt_commit() closes and renames
 * it to FOLDER/SERVICE.h5; ij_ckpt_abort() removes the temporary file. */
ij_ckpt *ij_ckpt_create(const char *folder, const char *service, const struct ij_scene *s,
                        int nsections, int step, double time);
int ij_ckpt_commit(ij_ckpt *c);
void ij_ckpt_abort(ij_ckpt *c);

/* Read: open FOLDER/SERVICE.h5 and check its header against the scene: the
 * service, the restart hash (the scene up to the keys a restart may change),
 * the sections and the scheme. *step and *time: the window it resumes at. */
ij_ckpt *ij_ckpt_open(const char *folder, const char *service, const struct ij_scene *s,
                      int nsections, int *step, double *time);
void ij_ckpt_close(ij_ckpt *c);
/* In memory only (the implicit coupling's rollback of a window): an HDF5
 * file in memory (the core driver, no backing store) without a header,
 * written with ij_ckpt_put* and read with ij_ckpt_get* as often as needed
 * until ij_ckpt_close frees it. `label` names it in messages. */
ij_ckpt *ij_ckpt_mem(const char *label);
const char *ij_ckpt_path(const ij_ckpt *c);
/* The seed of the scene that wrote the checkpoint. */
unsigned long long ij_ckpt_seed(const ij_ckpt *c);

/* A dataset of rows x cols values of a type (cols 1: rank 1). */
int ij_ckpt_put(ij_ckpt *c, const char *name, ij_ckpt_type type, const void *data, size_t rows,
                size_t cols);
/* Read exactly rows x cols values into data (the caller's buffer of that size):
 * a dataset of another type, rank or shape is an error naming both shapes. */
int ij_ckpt_get(ij_ckpt *c, const char *name, ij_ckpt_type type, void *data, size_t rows,
                size_t cols);
/* The number of rows of a dataset (its first dimension), and of columns when
 * cols is not NULL (1 for rank 1); -1 after a message when it is absent. */
long ij_ckpt_rows(ij_ckpt *c, const char *name, size_t *cols);

/* Scalars, as attributes of "/". */
int ij_ckpt_put_f64(ij_ckpt *c, const char *name, double v);
int ij_ckpt_put_i64(ij_ckpt *c, const char *name, int64_t v);
int ij_ckpt_get_f64(ij_ckpt *c, const char *name, double *v);
int ij_ckpt_get_i64(ij_ckpt *c, const char *name, int64_t *v);

#endif
