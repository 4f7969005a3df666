/* SPDX-License-Identifier: MIT */
/* The C API's methods: every method of the registry by its identifier
 * (sidiff_method_*, sidiff_differentiator_*), checked from C. */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "sidiff/sidiff.h"

static int failures = 0;

/* Caller memory for any method (no heap), as sidiff.h says to declare it (and room to misalign it). */
static _Alignas(SIDIFF_DIFFERENTIATOR_MAX_ALIGN) unsigned char memory[SIDIFF_DIFFERENTIATOR_MAX_SIZE + 64];
#define CHECK(cond)                                                 \
  do {                                                              \
    if (!(cond)) {                                                  \
      fprintf(stderr, "%s:%d: failed: %s\n", __FILE__, __LINE__, #cond); \
      ++failures;                                                   \
    }                                                               \
  } while (0)

/* Two estimates with the same bits in every member (NaNs included; the struct's padding aside). */
static int same_bits(const sidiff_estimate* a, const sidiff_estimate* b) {
  const sidiff_real* x[] = {&a->z1_a, &a->z2_a, &a->z1_b, &a->z2_b, &a->theta_a,
                            &a->theta_b, &a->r_a, &a->r_b, &a->hp_a, &a->hp_b};
  const sidiff_real* y[] = {&b->z1_a, &b->z2_a, &b->z1_b, &b->z2_b, &b->theta_a,
                            &b->theta_b, &b->r_a, &b->r_b, &b->hp_a, &b->hp_b};
  for (int i = 0; i < 10; ++i)
    if (memcmp(x[i], y[i], sizeof(sidiff_real)) != 0) return 0;
  return a->valid == b->valid;
}

int main(void) {
  const int n = sidiff_method_count();
  int found_cascade = 0;
  CHECK(n >= 8);
  CHECK(sidiff_method_name(-1) == NULL);
  CHECK(sidiff_method_name(n) == NULL);
  CHECK(strcmp(sidiff_method_name(0), "explicit_euler") == 0);
  for (int i = 0; i < n; ++i) {
    const char* name = sidiff_method_name(i);
    sidiff_differentiator* d = NULL;
    sidiff_estimate e;
    CHECK(name != NULL);
    if (strcmp(name, "cascade") == 0) found_cascade = 1;
    CHECK(sidiff_differentiator_create(name, 0.01, &d) == SIDIFF_OK);
    CHECK(d != NULL);
    for (int k = 0; k < 3000; ++k) e = sidiff_differentiator_step(d, (sidiff_real)(1.0 + 0.5 * 0.01 * k));
    CHECK(e.valid == 1);
    CHECK(fabs((double)e.z2_a - 0.5) < 0.05); /* the slope of the ramp */
    CHECK(sidiff_differentiator_set(d, "h", -1.0) == SIDIFF_INVALID_H);
    CHECK(sidiff_differentiator_set(d, "no.such.field", 1.0) == SIDIFF_UNKNOWN_FIELD);
    e = sidiff_differentiator_step(d, (sidiff_real)NAN); /* the invalid h changed nothing */
    CHECK(e.valid == 0);
    CHECK(isfinite((double)e.z2_a));
    sidiff_differentiator_destroy(d);

    /* The same method in caller memory: its size within the maximum, the same estimates bit for bit,
     * and the buffer checks. */
    {
      const size_t size = sidiff_differentiator_size(name);
      const size_t align = sidiff_differentiator_align();
      sidiff_differentiator* heap = NULL;
      sidiff_differentiator* here = NULL;
      int same = 1;
      CHECK(size > 0 && size <= SIDIFF_DIFFERENTIATOR_MAX_SIZE);
      CHECK(align == SIDIFF_DIFFERENTIATOR_MAX_ALIGN && (align & (align - 1)) == 0 && ((uintptr_t)memory % align) == 0);
      CHECK(sidiff_differentiator_init(memory, size - 1, name, 0.01, &here) == SIDIFF_BUFFER_TOO_SMALL);
      CHECK(here == NULL);
      if (align > 1)
        CHECK(sidiff_differentiator_init(memory + 1, size, name, 0.01, &here) == SIDIFF_BUFFER_MISALIGNED);
      CHECK(sidiff_differentiator_init(memory, size, name, -1.0, &here) == SIDIFF_INVALID_H);
      CHECK(here == NULL);
      here = (sidiff_differentiator*)memory;
      CHECK(sidiff_differentiator_init(NULL, size, name, 0.01, &here) == SIDIFF_NULL_ARGUMENT);
      CHECK(here == NULL);
      CHECK(sidiff_differentiator_init(memory, size, name, 0.01, &here) == SIDIFF_OK);
      CHECK(here != NULL && (void*)here == (void*)memory);
      CHECK(sidiff_differentiator_create(name, 0.01, &heap) == SIDIFF_OK);
      for (int k = 0; k < 2000; ++k) {
        const sidiff_real y = (sidiff_real)(sin(0.01 * k) + ((k % 97) == 13 ? NAN : 0.0));
        const sidiff_estimate a = sidiff_differentiator_step(heap, y);
        const sidiff_estimate b = sidiff_differentiator_step(here, y);
        if (!same_bits(&a, &b)) same = 0;
      }
      CHECK(same);
      CHECK(sidiff_differentiator_set(here, "h", 0.02) == SIDIFF_OK);
      sidiff_differentiator_destroy(here); /* caller memory: left alone */
      CHECK(isfinite((double)sidiff_differentiator_step(here, (sidiff_real)1.0).z1_a));
      sidiff_differentiator_destroy(heap);
    }
  }
  CHECK(found_cascade);
  {
    /* The robust preset from C: its method at its defaults, in caller memory; a 0.5 m/s ramp at 1 kHz. */
    sidiff_differentiator* d = NULL;
    sidiff_estimate e;
    CHECK(strcmp(SIDIFF_ROBUST_METHOD, "kalman_bank") == 0);
    CHECK(sidiff_differentiator_init(memory, sizeof memory, SIDIFF_ROBUST_METHOD, 0.001, &d) == SIDIFF_OK);
    for (int k = 0; k < 200; ++k) e = sidiff_differentiator_step(d, (sidiff_real)(0.5 * 0.001 * k));
    CHECK(e.valid == 1 && fabs((double)e.z2_a - 0.5) < 1e-3); /* float: the ramp's rounding */
  }
  CHECK(sidiff_differentiator_size("savitzky") == 0);
  CHECK(sidiff_differentiator_size(NULL) == 0);
  {
    sidiff_differentiator* d = NULL;
    CHECK(sidiff_differentiator_init(memory, sizeof memory, "savitzky", 0.01, &d) == SIDIFF_INVALID_METHOD);
    CHECK(sidiff_differentiator_init(memory, sizeof memory, NULL, 0.01, &d) == SIDIFF_NULL_ARGUMENT);
    CHECK(sidiff_differentiator_init(memory, sizeof memory, "kalman", 0.01, NULL) == SIDIFF_NULL_ARGUMENT);
  }
  CHECK(n >= 9); /* the nine of this release, then any added after them */
  CHECK(strcmp(sidiff_method_name(8), "kalman_bank") == 0);
#ifdef SIDIFF_TOY_METHOD
  /* The toy build (tests/toy/toy_method.hpp): its method after the registry's own, the last. */
  CHECK(strcmp(sidiff_method_name(n - 1), "toy") == 0);
#endif
  {
    sidiff_differentiator* d = NULL;
    CHECK(sidiff_differentiator_create("savitzky", 0.01, &d) == SIDIFF_INVALID_METHOD);
    CHECK(d == NULL);
    CHECK(sidiff_differentiator_create("kalman", 0.0, &d) == SIDIFF_INVALID_H);
    CHECK(sidiff_differentiator_create("kalman", 0.01, &d) == SIDIFF_OK);
    CHECK(sidiff_differentiator_set(d, "params.r", -1.0) == SIDIFF_INVALID_PARAM_R);
    CHECK(sidiff_differentiator_set(d, "params.r", 1e-4) == SIDIFF_OK);
    CHECK(sidiff_differentiator_set(d, "stages.a.theta", 0.5) == SIDIFF_UNKNOWN_FIELD);
    sidiff_differentiator_destroy(d);
    CHECK(sidiff_differentiator_create("foaw", 0.01, &d) == SIDIFF_OK);
    CHECK(sidiff_differentiator_set(d, "params.n_max", 8.5) == SIDIFF_INVALID_FOAW_N_MAX);
    CHECK(sidiff_differentiator_set(d, "params.n_max", 8.0) == SIDIFF_OK);
    sidiff_differentiator_destroy(d);
    CHECK(sidiff_differentiator_create("cascade", 0.01, &d) == SIDIFF_OK);
    CHECK(sidiff_differentiator_set(d, "stages.a.theta", 2.0) == SIDIFF_INVALID_THETA);
    CHECK(sidiff_differentiator_set(d, "stages.a.theta", 0.25) == SIDIFF_OK);
    CHECK(sidiff_differentiator_set(d, "params.q", 1.0) == SIDIFF_UNKNOWN_FIELD);
    sidiff_differentiator_destroy(d);
    sidiff_differentiator_destroy(NULL);
    CHECK(sidiff_differentiator_step(NULL, 1.0).valid == 0);
    CHECK(strcmp(sidiff_status_string(SIDIFF_UNKNOWN_FIELD), "unknown_field") == 0);
  }
  printf("C API methods: %d method(s), %d failure(s)\n", n, failures);
  return failures == 0 ? 0 : 1;
}
