// SPDX-License-Identifier: MIT
/* The C API from C: validation, step, process, reset, save/restore into a
 * caller buffer, caller-provided memory, status strings. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "sidiff/sidiff.h"

/* +1 per row of the status table (status_table.h, which sidiff.h includes) */
#define SIDIFF_TEST_ROW(name, NAME, value, f, fa, fb, range) +1

static int failures = 0;
#define CHECK(cond)                                    \
  do {                                                 \
    if (!(cond)) {                                     \
      printf("FAILED line %d: %s\n", __LINE__, #cond); \
      ++failures;                                      \
    }                                                  \
  } while (0)

/* Static, suitably aligned storage: no heap in a firmware build. */
static union {
  unsigned char bytes[SIDIFF_CASCADE_MAX_SIZE];
  long double align_ld;
  void* align_p;
} storage, storage2;

int main(void) {
  sidiff_config cfg;
  sidiff_config_paper_adaptive(&cfg);
  const char* field = NULL;
  const char* range = NULL;
  CHECK(sidiff_validate(&cfg, &field, &range) == SIDIFF_OK);
  CHECK(cfg.h_s == 0.2 && cfg.a.adaptive && cfg.b.adaptation.gain == 2.6);

  /* Every rule reports its own status and field. */
  sidiff_config bad = cfg;
  bad.b.adaptation.tau_s = 0.1;
  CHECK(sidiff_validate(&bad, &field, &range) == SIDIFF_EULER_NEEDS_H_LE_TAU);
  CHECK(strcmp(field, "stages.b.adaptation.tau") == 0);
  bad = cfg;
  bad.a.alpha = 1.0;
  CHECK(sidiff_validate(&bad, &field, &range) == SIDIFF_INVALID_ALPHA);
  CHECK(strcmp(field, "stages.a.alpha") == 0 && strcmp(range, "[0, 1)") == 0);
  CHECK(strcmp(sidiff_status_string(SIDIFF_INVALID_ALPHA), "invalid_alpha") == 0);
  CHECK(strcmp(sidiff_status_string(SIDIFF_BUFFER_TOO_SMALL), "buffer_too_small") == 0);
  CHECK(strcmp(sidiff_status_string(SIDIFF_INVALID_FOAW_N_MAX), "invalid_foaw_n_max") ==
        0); /* every code of status_table.h */
  CHECK(strcmp(sidiff_status_string(SIDIFF_HP_ORDER_CAPACITY), "hp_order_capacity") == 0);
  CHECK(strcmp(sidiff_status_string(SIDIFF_INVALID_IMAGE), "invalid_image") == 0);
  CHECK(strcmp(sidiff_status_string(SIDIFF_STEPS_MISMATCH), "steps_mismatch") == 0);
  CHECK(strcmp(sidiff_status_string(SIDIFF_INVALID_PARAM_MEMORY), "invalid_param_memory") == 0);
  CHECK(strcmp(sidiff_status_string(SIDIFF_INVALID_PARAM_HOLD), "invalid_param_hold") == 0);
  CHECK(strcmp(sidiff_status_string((sidiff_status)(0 SIDIFF_STATUS_TABLE(SIDIFF_TEST_ROW))), "unknown") ==
        0); /* one past the table's last row */

  /* The scaled preset outside its supported h (issue 21, 11): SIDIFF_INVALID_H, and validation names
   * h and the preset's range, not a stage field the caller never set. */
  sidiff_config rob;
  CHECK(sidiff_config_scaled(&rob, 0.001) == SIDIFF_OK);
  CHECK(sidiff_validate(&rob, &field, &range) == SIDIFF_OK);
  CHECK(sidiff_config_scaled(&rob, 1e-6) == SIDIFF_OK && sidiff_config_scaled(&rob, 10.0) == SIDIFF_OK);
  const double outside[] = {1e-300, 1e300, 1e-127, 11.0, 0.0, -1.0};
  for (int i = 0; i < 6; ++i) {
    CHECK(sidiff_config_scaled(&rob, outside[i]) == SIDIFF_INVALID_H);
    CHECK(sidiff_validate(&rob, &field, &range) == SIDIFF_INVALID_H);
    CHECK(strcmp(field, "h") == 0 && strstr(range, "the scaled preset: [1e-06, 10]") != NULL);
  }
  CHECK(sidiff_config_scaled(NULL, 0.001) == SIDIFF_NULL_ARGUMENT);

  sidiff_cascade* c = NULL;
  CHECK(sidiff_cascade_size() <= sizeof storage.bytes);
  CHECK(sidiff_cascade_init(storage.bytes, 16, &cfg, &c) == SIDIFF_BUFFER_TOO_SMALL);
  CHECK(sidiff_cascade_init(storage.bytes, sizeof storage.bytes, &bad, &c) == SIDIFF_INVALID_ALPHA);
  CHECK(sidiff_cascade_init(storage.bytes, sizeof storage.bytes, &cfg, &c) == SIDIFF_OK);
  CHECK(sidiff_cascade_init(NULL, 0, &cfg, &c) == SIDIFF_NULL_ARGUMENT);

  /* 1000 steps of the paper signal; NaN burst in the middle. */
  enum { N = 1000 };
  static sidiff_real y[N];
  static sidiff_estimate whole[N];
  for (int k = 0; k < N; ++k) y[k] = (sidiff_real)(0.04 * sin(0.15 * 0.2 * k));
  for (int k = 400; k < 410; ++k) y[k] = (sidiff_real)NAN;
  sidiff_cascade_process(c, y, N, whole);
  CHECK(!whole[405].valid && whole[500].valid);
  double v = 0.04 * 0.15 * cos(0.15 * 0.2 * N);
  CHECK(fabs((double)whole[N - 1].z2_a - v) < 1e-3);

  /* Save after k steps, restore into a fresh cascade: identical continuation. */
  sidiff_cascade_reset(c);
  int prefix_same = 1;
  for (int k = 0; k < 600; ++k) prefix_same = prefix_same && sidiff_cascade_step(c, y[k]).z2_b == whole[k].z2_b;
  CHECK(prefix_same); /* reset gives the same run again */
  static unsigned char buffer[4096];
  CHECK(sidiff_state_size() <= sizeof buffer);
  CHECK(sidiff_cascade_save(c, buffer, 8) == SIDIFF_BUFFER_TOO_SMALL);
  CHECK(sidiff_cascade_save(c, buffer, sizeof buffer) == SIDIFF_OK);
  sidiff_cascade* d = NULL;
  CHECK(sidiff_cascade_init(storage2.bytes, sizeof storage2.bytes, &cfg, &d) == SIDIFF_OK);
  CHECK(sidiff_cascade_restore(d, buffer, sizeof buffer) == SIDIFF_OK);
  int same = 1;
  for (int k = 600; k < N; ++k) {
    sidiff_estimate e = sidiff_cascade_step(d, y[k]);
    same = same && e.z2_b == whole[k].z2_b && e.z1_a == whole[k].z1_a;
  }
  CHECK(same);
  /* A state of another configuration is refused by its fingerprint, and changes nothing. */
  sidiff_config other = cfg;
  other.a.lambda1 = 2.0;
  sidiff_cascade* o = NULL;
  static union {
    unsigned char bytes[SIDIFF_CASCADE_MAX_SIZE];
    long double align_ld;
  } storage3;
  CHECK(sidiff_cascade_init(storage3.bytes, sizeof storage3.bytes, &other, &o) == SIDIFF_OK);
  CHECK(sidiff_cascade_restore(o, buffer, sizeof buffer) == SIDIFF_CONFIG_MISMATCH);
  CHECK(strcmp(sidiff_status_string(SIDIFF_CONFIG_MISMATCH), "config_mismatch") == 0);
  CHECK(sidiff_cascade_step(o, 0.0).z1_a == 0.0); /* still at its initial state: seeded from 0 */
  buffer[0] ^= 0xFF;                              /* a corrupted header is refused */
  CHECK(sidiff_cascade_restore(d, buffer, sizeof buffer) == SIDIFF_STATE_MISMATCH);

  /* A cascade image (designed here, loaded as firmware would): the same run bit for bit,
   * its states restore into the configured cascade; images of another scalar, with a
   * non-finite number or (in a build holding order 4) an order-8 design are refused. */
  static sidiff_image img;
  CHECK(sidiff_image_from_config(&bad, &img) == SIDIFF_INVALID_ALPHA);
  CHECK(sidiff_image_from_config(&cfg, &img) == SIDIFF_OK);
  CHECK(img.magic == SIDIFF_IMAGE_MAGIC && img.scalar_size == sizeof(sidiff_real) && img.a.adaptive == 1);
  sidiff_cascade* from_image = NULL;
  CHECK(sidiff_cascade_init_image(storage2.bytes, sizeof storage2.bytes, &img, &from_image) == SIDIFF_OK);
  int image_same = 1;
  for (int k = 0; k < N; ++k) {
    const sidiff_estimate a = sidiff_cascade_step(from_image, y[k]);
    image_same =
        image_same && a.valid == whole[k].valid && memcmp(&a.z1_a, &whole[k].z1_a, 10 * sizeof(sidiff_real)) == 0;
  }
  CHECK(image_same);
  static unsigned char image_state[4096];
  CHECK(sidiff_state_size() <= sizeof image_state);
  CHECK(sidiff_cascade_save(from_image, image_state, sizeof image_state) == SIDIFF_OK);
  CHECK(sidiff_cascade_restore(c, image_state, sizeof image_state) == SIDIFF_OK);
  sidiff_image wrong = img;
  wrong.scalar_size = 2;
  CHECK(sidiff_cascade_init_image(storage2.bytes, sizeof storage2.bytes, &wrong, &from_image) == SIDIFF_STATE_MISMATCH);
  wrong = img;
  wrong.b.sos[0][0] = (sidiff_real)INFINITY;
  CHECK(sidiff_cascade_init_image(storage2.bytes, sizeof storage2.bytes, &wrong, &from_image) == SIDIFF_INVALID_IMAGE);
  wrong = img;
  wrong.a.sections = 5;
  CHECK(sidiff_cascade_init_image(storage2.bytes, sizeof storage2.bytes, &wrong, &from_image) ==
        SIDIFF_INVALID_HP_ORDER);

  /* An image is validated as a configuration (issue 21, 8): each of these loaded with SIDIFF_OK. */
  {
    static sidiff_image rimg;
    sidiff_config rcfg;
    sidiff_config_scaled(&rcfg, 0.01);
    CHECK(sidiff_image_from_config(&rcfg, &rimg) == SIDIFF_OK);
    CHECK(rimg.b.scaled == 1 && rimg.checksum != 0);
    CHECK(sidiff_cascade_init_image(storage2.bytes, sizeof storage2.bytes, &rimg, &from_image) == SIDIFF_OK);
    struct {
      const sidiff_image* from;
      int field; /* which corruption */
      sidiff_status want;
    } cases[] = {
        {&img, 0, SIDIFF_INVALID_THETA},      {&img, 1, SIDIFF_INVALID_LAMBDA1},  {&img, 2, SIDIFF_INVALID_ALPHA},
        {&img, 3, SIDIFF_INVALID_LAMBDA2},    {&img, 4, SIDIFF_INVALID_LAW},      {&rimg, 5, SIDIFF_INVALID_IMAGE},
        {&img, 6, SIDIFF_INVALID_IMAGE},      {&img, 7, SIDIFF_INVALID_H},        {&img, 8, SIDIFF_INVALID_IMAGE},
        {&img, 9, SIDIFF_INVALID_PROJECTOR},  {&img, 10, SIDIFF_INVALID_LAW},     {&img, 11, SIDIFF_INVALID_INIT},
        {&img, 12, SIDIFF_INVALID_TAU},       {&img, 13, SIDIFF_INVALID_THETA_MAX}, {&rimg, 14, SIDIFF_INVALID_EXPONENT},
        {&img, 15, SIDIFF_INVALID_IMAGE},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; ++i) {
      wrong = *cases[i].from;
      switch (cases[i].field) {
        case 0: wrong.a.theta = 2; break;                        /* θ = 2 */
        case 1: wrong.b.lambda1 = -1; break;                     /* λ1 = −1 */
        case 2: wrong.a.one_minus_alpha = 5; break;              /* 1 − α = 5 */
        case 3: wrong.b.h_lambda2 = (sidiff_real)1e30; break;    /* h·λ2 = 1e30 (1e300 in double) */
        case 4: wrong.b.scaled = 1; break;                       /* a paper stage flagged scaled */
        case 5: wrong.a.scaled = 0; break;                       /* a scaled stage flagged paper: the checksum */
        case 6: wrong.fingerprint ^= 1u; break;                  /* a changed fingerprint: the checksum */
        case 7:                                                  /* a.h != b.h, each stage consistent */
          wrong.b.h *= 2;
          wrong.b.h_lambda1 *= 2;
          wrong.b.h_lambda2 *= 2;
          break;
        case 8: wrong.a.adaptive = 2; break;                     /* flags are 0 or 1 */
        case 9: wrong.b.continuous = 7; break;
        case 10: wrong.a.scaled = -1; break;
        case 11: wrong.seed_on_first = 3; break;
        case 12: wrong.a.take = (sidiff_real)0.5; break;         /* keep + take != 1 */
        case 13: wrong.b.theta_max = (sidiff_real)1.5; break;
        case 14: wrong.b.exponent = 0; break;
        case 15: wrong.checksum = 0; break;                      /* an image of an older header: no checksum */
      }
      if (cases[i].field == 3 && sizeof(sidiff_real) == 8) wrong.b.h_lambda2 = (sidiff_real)1e300;
      const sidiff_status st = sidiff_cascade_init_image(storage2.bytes, sizeof storage2.bytes, &wrong, &from_image);
      if (st != cases[i].want) printf("image case %d: %s\n", cases[i].field, sidiff_status_string(st));
      CHECK(st == cases[i].want);
    }
  }
  CHECK(sidiff_cascade_init_image(storage2.bytes, 8, &img, &from_image) == SIDIFF_BUFFER_TOO_SMALL);
  CHECK(sidiff_cascade_init_image(NULL, 0, &img, &from_image) == SIDIFF_NULL_ARGUMENT);

  /* Heap variant. */
  sidiff_cascade* h = NULL;
  CHECK(sidiff_cascade_create(&cfg, &h) == SIDIFF_OK);
  sidiff_estimate e = sidiff_cascade_step(h, y[0]);
  CHECK(e.valid && e.z1_a == whole[0].z1_a);
  sidiff_cascade_destroy(h);

  /* NULL cascade (a failed create leaves it NULL): not-valid estimates, nothing else happens. */
  sidiff_cascade* none = NULL;
  CHECK(sidiff_cascade_create(&bad, &none) == SIDIFF_INVALID_ALPHA && none == NULL);
  e = sidiff_cascade_step(none, y[0]);
  CHECK(!e.valid && isnan(e.z1_a) && isnan(e.z2_a) && isnan(e.z2_b) && isnan(e.theta_a) && isnan(e.hp_b));
  static sidiff_estimate out3[3];
  out3[1].valid = 1;
  sidiff_cascade_process(none, y, 3, out3);
  CHECK(!out3[0].valid && !out3[1].valid && !out3[2].valid && isnan(out3[2].z2_b));
  out3[1].valid = 1;
  sidiff_cascade_process(c, NULL, 3, out3); /* no samples: not valid either */
  CHECK(!out3[1].valid && isnan(out3[1].z1_a));
  sidiff_cascade_process(c, y, 3, NULL); /* nowhere to write: nothing */
  sidiff_cascade_reset(none);
  sidiff_cascade_destroy(none);

  printf("C API: %d failure(s)\n", failures);
  return failures == 0 ? 0 : 1;
}
