// SPDX-License-Identifier: MIT
/* On the target: the cascade loaded from the host's image (x86-64 design,
 * glibc) against the one configured here (newlib's double libm), the same
 * configuration, on 5000 samples of a noisy two-sine signal with bursts of
 * NaN. Prints how many estimates differ in any bit and the largest
 * difference relative to each column's scale; exit 0 when they agree within
 * 1e-6 of scale (the host's and the target's double design may round one
 * coefficient differently to float), 1 otherwise. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include <sidiff/sidiff.h>

#include "paper_adaptive_image.h"

void initialise_monitor_handles(void);

static union {
  unsigned char bytes[SIDIFF_CASCADE_MAX_SIZE];
  _Alignas(16) unsigned char align[16]; /* at least sidiff_cascade_align() */
} g_a, g_b;

int main(void) {
  initialise_monitor_handles();
  sidiff_config cfg;
  sidiff_config_paper_adaptive(&cfg);
  sidiff_cascade *a = 0, *b = 0;
  const sidiff_status sa = sidiff_cascade_init(g_a.bytes, sizeof g_a.bytes, &cfg, &a);
  const sidiff_status sb = sidiff_cascade_init_image(g_b.bytes, sizeof g_b.bytes, &g_image, &b);
  if (sa != SIDIFF_OK || sb != SIDIFF_OK) {
    printf("image_check: init %s, init_image %s\n", sidiff_status_string(sa), sidiff_status_string(sb));
    return 2;
  }
  unsigned s = 7u;
  int differ = 0;
  double worst = 0.0, scale[10] = {0}, diff[10] = {0};
  for (int k = 0; k < 5000; ++k) {
    s = s * 1664525u + 1013904223u;
    const double t = 0.2 * k, noise = 1e-4 * ((double)(s >> 8) / 16777216.0 - 0.5);
    const float y = (k % 700 >= 690) ? NAN : (float)(0.04 * sin(0.15 * t) + 0.01 * sin(3.0 * t) + noise);
    const sidiff_estimate ea = sidiff_cascade_step(a, y), eb = sidiff_cascade_step(b, y);
    if (memcmp(&ea.z1_a, &eb.z1_a, 10 * sizeof(float)) != 0 || ea.valid != eb.valid) ++differ;
    const float* pa = &ea.z1_a;
    const float* pb = &eb.z1_a;
    for (int j = 0; j < 10; ++j) {
      if (fabs((double)pa[j]) > scale[j]) scale[j] = fabs((double)pa[j]);
      if (fabs((double)pa[j] - (double)pb[j]) > diff[j]) diff[j] = fabs((double)pa[j] - (double)pb[j]);
    }
  }
  for (int j = 0; j < 10; ++j)
    if (scale[j] > 0 && diff[j] / scale[j] > worst) worst = diff[j] / scale[j];
  /* newlib-nano's printf has no %g: the worst difference in parts per 10^12 of scale. */
  printf("image_check: %d of 5000 estimates differ in any bit; worst %lu e-12 of scale\n", differ,
         (unsigned long)(worst * 1e12 + 0.5));
  return worst <= 1e-6 ? 0 : 1;
}
