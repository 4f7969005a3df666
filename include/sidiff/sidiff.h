// SPDX-License-Identifier: MIT
/* sidiff: C API of the θ-projector cascade (Michel et al.), for firmware and
 * for any language with a C foreign-function interface.
 *
 *   sidiff_config cfg;
 *   sidiff_config_paper_adaptive(&cfg);
 *   static unsigned char mem[SIDIFF_CASCADE_MAX_SIZE];   // or sidiff_cascade_create()
 *   sidiff_cascade* c;
 *   if (sidiff_cascade_init(mem, sizeof mem, &cfg, &c) != SIDIFF_OK) { ... }
 *   sidiff_estimate e = sidiff_cascade_step(c, y);        // e.z2_a velocity, e.z2_b acceleration
 *
 * Real-time contract: after creation, step, process, reset, save and restore
 * allocate nothing, do no I/O and run in bounded time. The scalar is double,
 * or float when the library is built with SIDIFF_C_FLOAT (the `firmware`
 * CMake preset); sidiff_real names it. Status values are those of the C++
 * library (include/sidiff/status.hpp) plus the argument errors below.
 */
#ifndef SIDIFF_SIDIFF_H
#define SIDIFF_SIDIFF_H

#include "sidiff/status_table.h"

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#ifdef SIDIFF_C_FLOAT
typedef float sidiff_real;
#else
typedef double sidiff_real;
#endif

/** Status codes; 0 is success. The rows of status_table.h, the same as
 *  sidiff::Status (the baselines' codes included), then the C API's own. */
typedef enum sidiff_status {
#define SIDIFF_C_STATUS(name, NAME, value, field, field_a, field_b, range) SIDIFF_##NAME = value,
  SIDIFF_STATUS_TABLE(SIDIFF_C_STATUS)
#undef SIDIFF_C_STATUS
      SIDIFF_NULL_ARGUMENT = 100, /**< a required pointer is NULL */
  SIDIFF_BUFFER_TOO_SMALL = 101,  /**< caller memory smaller than required */
  SIDIFF_BUFFER_MISALIGNED = 102, /**< caller memory not aligned to sidiff_cascade_align() */
  SIDIFF_STATE_MISMATCH = 103,    /**< a saved state from another build or scalar type */
  SIDIFF_UNKNOWN_FIELD = 104      /**< sidiff_differentiator_set: no such field of the method */
} sidiff_status;

enum { SIDIFF_PROJECTOR_CONTINUOUS = 0, SIDIFF_PROJECTOR_PRINTED = 1 };
enum { SIDIFF_INIT_FIRST_SAMPLE = 0, SIDIFF_INIT_ZERO = 1 };
enum { SIDIFF_LP_EULER = 0, SIDIFF_LP_EXACT = 1 };
enum { SIDIFF_LAW_PAPER = 0, SIDIFF_LAW_SCALED = 1 };

/** θ adaptation of one stage (eq. (10)); units as in the C++ AdaptationConfig. */
typedef struct sidiff_adaptation_config {
  double gain;         /**< g > 0 */
  double epsilon;      /**< ε > 0 */
  double tau_s;        /**< τ > 0 [s] */
  int hp_order;        /**< 1 … 8 */
  double hp_cutoff_hz; /**< (0, 1/(2h)) [Hz] */
  int lp;              /**< SIDIFF_LP_EULER or SIDIFF_LP_EXACT */
  double theta_max;    /**< (0, 1] */
  int law;             /**< SIDIFF_LAW_PAPER (eq. (10)) or SIDIFF_LAW_SCALED (docs/spec.md §4.1) */
  double noise_ref;    /**< scaled law: σ₀ > 0 */
  double exponent;     /**< scaled law: p in (0, 2] */
  double clip;         /**< scaled law: κ >= 1 */
} sidiff_adaptation_config;

/** One stage (eq. (7), (9)). */
typedef struct sidiff_stage_config {
  double lambda1; /**< > 0 */
  double lambda2; /**< > 0 */
  double alpha;   /**< [0, 1) */
  double theta;   /**< [0, 1], constant θ */
  int adaptive;   /**< nonzero: θ adapted (Case 2) */
  sidiff_adaptation_config adaptation;
} sidiff_stage_config;

/** The cascade (Fig. 2). */
typedef struct sidiff_config {
  double h_s;    /**< sampling period [s] */
  int projector; /**< SIDIFF_PROJECTOR_* */
  int init;      /**< SIDIFF_INIT_* */
  sidiff_stage_config a, b;
} sidiff_config;

/** One step's output (the spec §9 row without t and y). */
typedef struct sidiff_estimate {
  sidiff_real z1_a, z2_a, z1_b, z2_b; /**< position, velocity, smoothed velocity, acceleration */
  sidiff_real theta_a, theta_b, r_a, r_b, hp_a, hp_b;
  int valid; /**< 0 when the sample was not finite */
} sidiff_estimate;

typedef struct sidiff_cascade sidiff_cascade; /**< opaque */

/** Upper bound of sidiff_cascade_size() for static buffers. */
#define SIDIFF_CASCADE_MAX_SIZE 2048

void sidiff_config_paper_constant(sidiff_config* cfg);
void sidiff_config_paper_adaptive(sidiff_config* cfg);
/** The `scaled` preset for sampling period h_s (docs/tuning.md): the scaled
 *  law on both stages, tuned once per h. It supports h_s in [1e-6, 10] s (C++
 *  sidiff::presets::kScaledHMin, kScaledHMax): outside (a non-finite or
 *  non-positive h_s included) it returns SIDIFF_INVALID_H and writes h_s as
 *  NaN, so that sidiff_validate names "h" and that range. (The `robust` preset
 *  is no cascade: the method SIDIFF_ROBUST_METHOD at its defaults, below.) */
sidiff_status sidiff_config_scaled(sidiff_config* cfg, double h_s);

/** Validate (spec §6). On failure, *field (if not NULL) names the field, e.g.
 *  "stages.b.adaptation.tau", and *range (if not NULL) its allowed range. */
sidiff_status sidiff_validate(const sidiff_config* cfg, const char** field, const char** range);

/** Memory a cascade needs, and its alignment. */
size_t sidiff_cascade_size(void);
size_t sidiff_cascade_align(void);

/** Construct in caller memory (no allocation at all). */
sidiff_status sidiff_cascade_init(void* memory, size_t size, const sidiff_config* cfg, sidiff_cascade** out);
/** Construct with one heap allocation; free with sidiff_cascade_destroy. */
sidiff_status sidiff_cascade_create(const sidiff_config* cfg, sidiff_cascade** out);
/** Destroy a cascade from sidiff_cascade_create (NULL is allowed). Not for
 *  caller memory: a cascade from sidiff_cascade_init needs no clean-up. */
void sidiff_cascade_destroy(sidiff_cascade* c);

/** Consume one sample. With c NULL (e.g. after a failed create): an
 *  estimate of NaNs with valid = 0. */
sidiff_estimate sidiff_cascade_step(sidiff_cascade* c, sidiff_real y);
/** Consume n samples, writing n estimates. With c or y NULL, n estimates of
 *  NaNs with valid = 0; with out NULL, nothing. */
void sidiff_cascade_process(sidiff_cascade* c, const sidiff_real* y, size_t n, sidiff_estimate* out);
/** Back to the initial state (spec §5); nothing with c NULL. */
void sidiff_cascade_reset(sidiff_cascade* c);

/** A cascade image: every number a cascade precomputes from its
 *  configuration (stage parameters, the high-pass design, the law's
 *  constants) in sidiff_real. Made on the host with sidiff_image_from_config
 *  (or the tool `sidiff_image --preset NAME ...`, which prints one as a C
 *  initialiser) and loaded in firmware with sidiff_cascade_init_image, which
 *  links none of the design, the configuration's validation or double arithmetic
 *  (docs/firmware.md). Member names as in the C++ CascadeImage. */
typedef struct sidiff_stage_image {
  sidiff_real h, lambda1, one_minus_alpha, h_lambda1, h_lambda2, ratio;
  int continuous; /**< projector continuous (1) or printed (0) */
  sidiff_real theta;
  int adaptive;
  int scaled; /**< SIDIFF_LAW_SCALED */
  sidiff_real gain, epsilon, theta_max, keep, take, rho0, exponent, clip;
  int sections;              /**< high-pass sections, 0 ... 4 */
  sidiff_real sos[4][5];     /**< b0 b1 b2 a1 a2 per section */
  sidiff_real zi_unit[4][2]; /**< steady state of a unit constant input */
} sidiff_stage_image;

#define SIDIFF_IMAGE_MAGIC 0x53494449u /* "SIDI" */
typedef struct sidiff_image {
  uint32_t magic;       /**< SIDIFF_IMAGE_MAGIC */
  uint32_t scalar_size; /**< sizeof(sidiff_real) of the build that made it */
  uint64_t fingerprint; /**< the configuration's: states saved either way restore into the other */
  uint64_t checksum;    /**< over every other member (C++ sidiff::image_checksum): a changed image is refused */
  int seed_on_first;    /**< init = first_sample */
  sidiff_stage_image a, b;
} sidiff_image;

/** Validate cfg (as sidiff_validate) and write its image. */
sidiff_status sidiff_image_from_config(const sidiff_config* cfg, sidiff_image* out);
/** Construct in caller memory from an image: SIDIFF_STATE_MISMATCH for an image of
 *  another scalar (or not an image); an image is validated as a configuration is, the
 *  first bad field's status returned: a number outside its field's range or
 *  inconsistent with the others (SIDIFF_INVALID_THETA for theta = 2, SIDIFF_INVALID_LAMBDA2
 *  for an h_lambda2 that is not h * ratio * lambda1, SIDIFF_INVALID_H for stages of two h,
 *  ...), SIDIFF_HP_ORDER_CAPACITY for more high-pass sections than this build holds,
 *  SIDIFF_INVALID_IMAGE for a flag other than 0 / 1, an unsound high-pass design or a
 *  checksum that does not match (a changed fingerprint or number). */
sidiff_status sidiff_cascade_init_image(void* memory, size_t size, const sidiff_image* im, sidiff_cascade** out);

/** Bytes of a saved state. */
size_t sidiff_state_size(void);
/** Save the whole internal state into buffer (at least sidiff_state_size() bytes). */
sidiff_status sidiff_cascade_save(const sidiff_cascade* c, void* buffer, size_t size);
/** Restore a state saved by sidiff_cascade_save from a cascade with the same
 *  configuration; on error nothing changes. */
sidiff_status sidiff_cascade_restore(sidiff_cascade* c, const void* buffer, size_t size);

/** The methods of the registry (C++ include/sidiff/methods.hpp): their number,
 *  and the identifier of method i in the registry's order ("explicit_euler",
 *  ..., "foaw", "cascade"); NULL when i is out of range. */
int sidiff_method_count(void);
const char* sidiff_method_name(int i);

/** Any method of the registry, by its identifier, in sidiff_real (opaque). */
typedef struct sidiff_differentiator sidiff_differentiator;
/** Create the method `name` at its defaults for h_s (C++ XConfig::defaults(h_s); the
 *  cascade: Case 1) with one heap allocation; free with sidiff_differentiator_destroy.
 *  SIDIFF_INVALID_METHOD for an unknown name, the method's status for an invalid h_s. */
sidiff_status sidiff_differentiator_create(const char* name, double h_s, sidiff_differentiator** out);
/** Memory for any method of the registry in sidiff_real, and the alignment it needs (a static buffer's:
 *  `_Alignas(SIDIFF_DIFFERENTIATOR_MAX_ALIGN) unsigned char m[SIDIFF_DIFFERENTIATOR_MAX_SIZE]`; the library
 *  fails to compile when a method needs more); the memory method `name` needs (0 for an unknown name or
 *  NULL); the alignment again, as a function. */
#define SIDIFF_DIFFERENTIATOR_MAX_SIZE 8192
#define SIDIFF_DIFFERENTIATOR_MAX_ALIGN 16
size_t sidiff_differentiator_size(const char* name);
size_t sidiff_differentiator_align(void);
/** The robust preset, what to run when nothing is tuned (C++ include/sidiff/robust.hpp): this method at
 *  its defaults for h, e.g. sidiff_differentiator_init(m, sizeof m, SIDIFF_ROBUST_METHOD, 0.001, &d). */
#define SIDIFF_ROBUST_METHOD "kalman_bank"
/** Create the method `name` at its defaults for h_s in caller memory (no allocation at all), as
 *  sidiff_differentiator_create does on the heap. Checked in this order: SIDIFF_NULL_ARGUMENT,
 *  SIDIFF_INVALID_METHOD, SIDIFF_BUFFER_TOO_SMALL (size below sidiff_differentiator_size(name)),
 *  SIDIFF_BUFFER_MISALIGNED (memory not a multiple of SIDIFF_DIFFERENTIATOR_MAX_ALIGN), then the method's
 *  status for h_s; *out is NULL on failure. Nothing to free (sidiff_differentiator_destroy leaves it alone). */
sidiff_status sidiff_differentiator_init(void* memory, size_t size, const char* name, double h_s,
                                         sidiff_differentiator** out);
/** Set one field and reconfigure (the state is reset): "h" or "params.NAME" (a baseline), a
 *  JSON path of the schema (the cascade; a choice by its index). SIDIFF_UNKNOWN_FIELD for a
 *  field the method does not have, the status of the rule a value breaks (nothing changes then). */
sidiff_status sidiff_differentiator_set(sidiff_differentiator* d, const char* field, double value);
/** Consume one sample: position z1_a, velocity z2_a, acceleration z2_b, valid (the
 *  cascade: every member). With d NULL: NaNs, valid = 0. */
sidiff_estimate sidiff_differentiator_step(sidiff_differentiator* d, sidiff_real y);
/** Free a differentiator from sidiff_differentiator_create (NULL is allowed; one from
 *  sidiff_differentiator_init is left alone). */
void sidiff_differentiator_destroy(sidiff_differentiator* d);

/** Name of a status ("invalid_alpha"). */
const char* sidiff_status_string(sidiff_status s);

#ifdef __cplusplus
}
#endif

#endif /* SIDIFF_SIDIFF_H */
