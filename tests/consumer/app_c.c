/* SPDX-License-Identifier: MIT
 * A downstream C program: sidiff's C API from an installed package (find_package(sidiff_c)). */
#include <math.h>
#include <stdio.h>

#include <sidiff/sidiff.h>

int main(void) {
  sidiff_config cfg;
  sidiff_config_paper_adaptive(&cfg);
  sidiff_cascade* c = NULL;
  if (sidiff_cascade_create(&cfg, &c) != SIDIFF_OK) return 2;
  sidiff_estimate e = sidiff_cascade_step(c, 0.0);
  for (int k = 1; k < 1000; ++k) e = sidiff_cascade_step(c, (sidiff_real)(0.04 * sin(0.15 * 0.2 * k)));
  sidiff_cascade_destroy(c);
  /* The C++ consumer's check (app.cpp): after 200 s within 1 mm/s of the true velocity. */
  const double v = 0.04 * 0.15 * cos(0.15 * 0.2 * 1000);
  printf("consumer (C): velocity %.6f (exact %.6f)\n", (double)e.z2_a, v);
  return fabs(e.z2_a - v) < 1e-3 ? 0 : 1;
}
