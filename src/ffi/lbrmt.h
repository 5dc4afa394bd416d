/* lbrmt: the C ABI of the LB-RMT backend (src/ffi/mod.rs).
 *
 * Every function returns a status code (LBRMT_OK on success) except lbrmt_create,
 * which returns NULL on failure, and lbrmt_destroy. Where a function takes an error
 * buffer of error_len bytes, it writes a NUL-terminated message there on failure.
 * Fields are in lattice units, row-major from node (0, 0): index j * nx + i.
 * A handle is not thread-safe: use it from one thread at a time. */
#ifndef LBRMT_H
#define LBRMT_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define LBRMT_OK 0
#define LBRMT_ERROR 1
#define LBRMT_NULL 2
#define LBRMT_BUFFER_TOO_SMALL 3
#define LBRMT_UNKNOWN_FIELD 4
#define LBRMT_PANIC 5

typedef struct LbrmtSimulation LbrmtSimulation;

/* A simulation from a TOML case (`lbrmt cases --show NAME` prints one); NULL on failure. */
LbrmtSimulation *lbrmt_create(const char *case_toml, char *error, size_t error_len);

/* Frees a simulation; NULL is ignored. */
void lbrmt_destroy(LbrmtSimulation *sim);

/* Advances `steps` steps. */
int lbrmt_step(LbrmtSimulation *sim, uint64_t steps, char *error, size_t error_len);

/* Interior nodes along x and y, and the steps taken so far. */
int lbrmt_dims(const LbrmtSimulation *sim, size_t *nx, size_t *ny, uint64_t *steps);

/* Copies a field into out (len >= nx * ny doubles). Names: density, velocity_x,
 * velocity_y, force_x, force_y; per body k: body<k>_level_set, body<k>_xi_x,
 * body<k>_xi_y (NaN beyond the body's band). */
int lbrmt_copy_field(const LbrmtSimulation *sim, const char *name, double *out, size_t len,
                     char *error, size_t error_len);

/* Borrows a grid field (density, velocity_x, velocity_y, force_x, force_y) without a
 * copy: node (i, j) is (*data)[*first + j * *stride + i]. Valid until the simulation is
 * next stepped, changed or destroyed. */
int lbrmt_borrow_field(const LbrmtSimulation *sim, const char *name, const double **data,
                       size_t *first, size_t *stride, char *error, size_t error_len);

/* The number of bodies. */
int lbrmt_body_count(const LbrmtSimulation *sim, size_t *count);

/* A body's area (sum of H, nodes^2) and centroid (nodes, unwrapped across periodic edges). */
int lbrmt_body_area_centroid(const LbrmtSimulation *sim, size_t body, double *area, double *cx,
                             double *cy);

/* Sets the uniform driving force per unit mass (lattice units) from the next step on. */
int lbrmt_set_body_force(LbrmtSimulation *sim, double fx, double fy, char *error,
                         size_t error_len);

#ifdef __cplusplus
}
#endif

#endif /* LBRMT_H */
