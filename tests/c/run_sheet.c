/* Runs `sheet` for 1 000 steps through the C ABI and prints a digest of its velocity
 * and its body's area and centroid, which tests/ffi.rs compares with the Rust API's.
 * Usage: run_sheet CASE.toml [STEPS] */
#include "lbrmt.h"
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static char *read_file(const char *path) {
    FILE *f = fopen(path, "rb");
    if (!f) return NULL;
    fseek(f, 0, SEEK_END);
    long n = ftell(f);
    fseek(f, 0, SEEK_SET);
    char *text = malloc((size_t)n + 1);
    if (text && fread(text, 1, (size_t)n, f) != (size_t)n) { free(text); text = NULL; }
    if (text) text[n] = 0;
    fclose(f);
    return text;
}

/* FNV-1a 64 over the doubles' bytes. */
static uint64_t digest(const double *v, size_t n) {
    uint64_t h = 0xcbf29ce484222325ULL;
    const unsigned char *b = (const unsigned char *)v;
    for (size_t k = 0; k < n * sizeof(double); k++) { h ^= b[k]; h *= 0x00000100000001b3ULL; }
    return h;
}

int main(int argc, char **argv) {
    char error[512];
    if (argc < 2) { fprintf(stderr, "usage: run_sheet CASE.toml [STEPS]\n"); return 2; }
    uint64_t steps = argc > 2 ? strtoull(argv[2], NULL, 10) : 1000;
    char *toml = read_file(argv[1]);
    if (!toml) { fprintf(stderr, "cannot read %s\n", argv[1]); return 2; }
    LbrmtSimulation *sim = lbrmt_create(toml, error, sizeof error);
    free(toml);
    if (!sim) { fprintf(stderr, "lbrmt_create: %s\n", error); return 1; }
    if (lbrmt_step(sim, steps, error, sizeof error) != LBRMT_OK) {
        fprintf(stderr, "lbrmt_step: %s\n", error);
        lbrmt_destroy(sim);
        return 1;
    }
    size_t nx, ny; uint64_t done;
    lbrmt_dims(sim, &nx, &ny, &done);
    double *ux = malloc(nx * ny * sizeof(double));
    if (lbrmt_copy_field(sim, "velocity_x", ux, nx * ny, error, sizeof error) != LBRMT_OK) {
        fprintf(stderr, "lbrmt_copy_field: %s\n", error);
        return 1;
    }
    /* The borrowed field must hold the same values as the copy. */
    const double *data; size_t first, stride;
    if (lbrmt_borrow_field(sim, "velocity_x", &data, &first, &stride, error, sizeof error) != LBRMT_OK) {
        fprintf(stderr, "lbrmt_borrow_field: %s\n", error);
        return 1;
    }
    for (size_t j = 0; j < ny; j++)
        for (size_t i = 0; i < nx; i++)
            if (memcmp(&data[first + j * stride + i], &ux[j * nx + i], sizeof(double)) != 0) {
                fprintf(stderr, "borrowed and copied velocity differ at (%zu, %zu)\n", i, j);
                return 1;
            }
    double area = 0, cx = 0, cy = 0;
    size_t bodies = 0;
    lbrmt_body_count(sim, &bodies);
    if (bodies > 0) lbrmt_body_area_centroid(sim, 0, &area, &cx, &cy);
    printf("steps %llu nx %zu ny %zu velocity_x %016llx area %.17g centroid %.17g %.17g\n",
           (unsigned long long)done, nx, ny, (unsigned long long)digest(ux, nx * ny), area, cx, cy);
    free(ux);
    lbrmt_destroy(sim);
    return 0;
}
