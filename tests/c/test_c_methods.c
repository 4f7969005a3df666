/* SPDX-License-Identifier: MIT */
/* The C API's methods: every method of the registry by its identifier
 * (sidiff_method_*, sidiff_differentiator_*), checked from C. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "sidiff/sidiff.h"

static int failures = 0;
#define CHECK(cond)                                                 \
  do {                                                              \
    if (!(cond)) {                                                  \
      fprintf(stderr, "%s:%d: failed: %s\n", __FILE__, __LINE__, #cond); \
      ++failures;                                                   \
    }                                                               \
  } while (0)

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
  }
  CHECK(found_cascade);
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
