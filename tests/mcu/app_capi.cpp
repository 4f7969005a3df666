// SPDX-License-Identifier: MIT
// A minimal application on the C API in float: the paper's adaptive
// cascade in static memory, stepped on a sample the compiler cannot
// predict. Its flash, less app_empty's, is what the cascade adds (run_mcu.py).
#include <sidiff/sidiff.h>

namespace {
alignas(16) unsigned char g_memory[SIDIFF_CASCADE_MAX_SIZE];
volatile float g_in = 0.001f;
volatile float g_out;
}  // namespace

int main() {
  sidiff_config cfg;
  sidiff_config_paper_adaptive(&cfg);
  sidiff_cascade* c = nullptr;
  if (sidiff_cascade_init(g_memory, sizeof g_memory, &cfg, &c) != SIDIFF_OK) return 1;
  for (int k = 0; k < 100; ++k) g_out = sidiff_cascade_step(c, g_in).z2_b;
  return sidiff_cascade_size() <= sizeof g_memory ? 0 : 1;
}
