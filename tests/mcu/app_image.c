// SPDX-License-Identifier: MIT
/* A minimal application on a cascade image: the paper's adaptive cascade
 * designed on the host (sidiff_image --float, image.h generated at build
 * time) and loaded with sidiff_cascade_init_image. Its flash, less
 * app_empty's, is what the cascade adds when nothing is designed on the
 * target (run_mcu.py). */
#include <sidiff/sidiff.h>

#include "paper_adaptive_image.h"

static union {
  unsigned char bytes[SIDIFF_CASCADE_MAX_SIZE];
  _Alignas(16) unsigned char align[16]; /* at least sidiff_cascade_align() */
} g_memory;
static volatile float g_in = 0.001f;
static volatile float g_out;

int main(void) {
  sidiff_cascade* c = 0;
  if (sidiff_cascade_init_image(g_memory.bytes, sizeof g_memory.bytes, &g_image, &c) != SIDIFF_OK) return 1;
  for (int k = 0; k < 100; ++k) g_out = sidiff_cascade_step(c, g_in).z2_b;
  return 0;
}
