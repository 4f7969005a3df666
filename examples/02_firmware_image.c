/* SPDX-License-Identifier: MIT
 * 02: a firmware loop from a cascade image. The host designs the cascade once:
 *     sidiff_image --name g_image --preset scaled --set h=0.001 > image.h
 * (the build runs it); the firmware only loads the image into static memory and steps it: no
 * configuration, no filter design, no heap (docs/firmware.md). */
#include <math.h>
#include <stdio.h>

#include <sidiff/sidiff.h>

#include "image.h" /* static const sidiff_image g_image = {...}; */

static _Alignas(64) unsigned char memory[4096]; /* the cascade's home: static, sized and aligned below */

int main(void) {
  sidiff_cascade* c = NULL;
  if (sidiff_cascade_size() > sizeof memory || sidiff_cascade_align() > 64) return 2;
  sidiff_status s = sidiff_cascade_init_image(memory, sizeof memory, &g_image, &c);
  if (s != SIDIFF_OK) {
    printf("image refused: %s\n", sidiff_status_string(s));
    return 2;
  }
  const double h = 0.001, w = 2.0 * 3.141592653589793 * 0.5; /* 1 kHz; a 2 cm, 0.5 Hz motion */
  double worst = 0.0;
  for (int k = 0; k < 10000; ++k) { /* the interrupt routine's body, every h seconds */
    const double y = 0.02 * sin(w * k * h);
    const sidiff_estimate e = sidiff_cascade_step(c, (sidiff_real)y); /* e.z2_a velocity, e.z2_b accel. */
    const double v_true = 0.02 * w * cos(w * (k + 1) * h);
    if (k >= 2000 && fabs(e.z2_a - v_true) > worst) worst = fabs(e.z2_a - v_true);
    if (k % 2500 == 2499) printf("t %5.2f s  v %+.5f m/s  a %+.4f m/s^2  valid %d\n", (k + 1) * h, e.z2_a, e.z2_b, e.valid);
  }
  printf("%zu bytes of cascade; worst velocity error after 2 s %.2e m/s\n", sidiff_cascade_size(), worst);
  /* The check ctest runs: a noise-free sine followed within 25 % of its velocity amplitude (0.063 m/s).
   * Measured 19 %: the preset overshoots and lags a 0.5 Hz sine at 1 kHz (docs/tuning.md), so this
   * catches an image that loads wrong, not a fine accuracy claim. */
  return worst < 0.25 * 0.02 * w ? 0 : 1;
}
