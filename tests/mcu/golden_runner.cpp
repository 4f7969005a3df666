// SPDX-License-Identifier: MIT
// The golden-vector runner of the Cortex-M4F target: the C API in float (as
// the `firmware` CMake preset builds it) on the committed golden inputs.
//
// Files through semihosting, in QEMU's working directory (run_golden_mcu.py
// writes and reads them):
//   job.txt   "preset NAME [H]" then "set PATH VALUE" lines: the
//             configuration of a golden file's sidiff_stream arguments,
//             resolved through the schema (sidiff/schema.hpp) as
//             sidiff_stream --set does, then copied into the C struct;
//   in.bin    the samples y_k, float32 (NaN and ±inf as in the CSV);
//   out.bin   per sample the ten outputs of sidiff_estimate then `valid`, float32.
// Exit status 0 on success; 2 with a message on a bad job or file.
#include <sidiff/schema.hpp>
#include <sidiff/sidiff.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "mcu.hpp"

extern "C" void initialise_monitor_handles(void);

namespace {

int fail(const char* what) {
  mcu::write("golden_runner: ");
  mcu::write(what);
  mcu::write("\n");
  return 2;
}

// sidiff::Config -> sidiff_config, member by member from the schema (as src/sidiff_c.cpp).
template <class To, class From>
void copy_field(To& to, const From& from) {
  to = static_cast<To>(from);
}
sidiff_config to_c(const sidiff::Config& in) {
  sidiff_config out{};
#define TOP(path, T, member, kind, status, choices) copy_field(out.member, in.member);
#define STAGE(s, name, T, member, kind, status, choices) copy_field(out.s.member, in.s.member);
#define ADAPT(s, name, T, member, kind, status, choices) copy_field(out.s.adaptation.member, in.s.adaptation.member);
  SIDIFF_CONFIG_SCHEMA(TOP, STAGE, ADAPT)
#undef ADAPT
#undef STAGE
#undef TOP
  return out;
}

// One "set PATH VALUE" line: numbers, integers and choice names (schema.hpp).
bool apply(sidiff::Config& c, const char* path, const char* value) {
  const sidiff::ConfigField* f = sidiff::find_field(path);
  if (f == nullptr) return false;
  double v;
  if (f->kind == sidiff::FieldKind::choice) {
    const int i = sidiff::choice_index(*f, value);
    if (i < 0) return false;
    v = i;
  } else {
    char* end = nullptr;
    v = std::strtod(value, &end);
    if (end == value) return false;
  }
  return sidiff::set_field(c, path, v) == sidiff::SetResult::ok;
}

alignas(16) unsigned char g_memory[SIDIFF_CASCADE_MAX_SIZE];

}  // namespace

int main() {
  initialise_monitor_handles();
  std::FILE* job = std::fopen("job.txt", "r");
  if (!job) return fail("cannot open job.txt");
  sidiff::Config cfg = sidiff::presets::paper_adaptive();
  char line[256];
  while (std::fgets(line, sizeof line, job)) {
    char* nl = std::strchr(line, '\n');
    if (nl) *nl = '\0';
    char* key = std::strtok(line, " ");
    char* a = std::strtok(nullptr, " ");
    char* b = std::strtok(nullptr, " ");
    if (key == nullptr) continue;
    if (std::strcmp(key, "preset") == 0 && a) {
      if (std::strcmp(a, "paper-constant") == 0)
        cfg = sidiff::presets::paper_constant();
      else if (std::strcmp(a, "paper-adaptive") == 0)
        cfg = sidiff::presets::paper_adaptive();
      else if (std::strcmp(a, "scaled") == 0 && b)
        cfg = sidiff::presets::scaled(std::strtod(b, nullptr));
      else
        return fail("unknown preset");
    } else if (std::strcmp(key, "set") == 0 && a && b) {
      if (!apply(cfg, a, b)) return fail("bad set line");
    } else {
      return fail("bad job line");
    }
  }
  std::fclose(job);

  const sidiff_config c = to_c(cfg);
  const char* field = nullptr;
  if (sidiff_validate(&c, &field, nullptr) != SIDIFF_OK) return fail(field ? field : "invalid configuration");
  sidiff_cascade* cascade = nullptr;
  if (sidiff_cascade_init(g_memory, sizeof g_memory, &c, &cascade) != SIDIFF_OK) return fail("init failed");

  std::FILE* in = std::fopen("in.bin", "rb");
  std::FILE* out = std::fopen("out.bin", "wb");
  if (!in || !out) return fail("cannot open in.bin / out.bin");
  float y;
  while (std::fread(&y, sizeof y, 1, in) == 1) {
    const sidiff_estimate e = sidiff_cascade_step(cascade, y);
    const float row[11] = {e.z1_a,
                           e.z2_a,
                           e.z1_b,
                           e.z2_b,
                           e.theta_a,
                           e.theta_b,
                           e.r_a,
                           e.r_b,
                           e.hp_a,
                           e.hp_b,
                           static_cast<float>(e.valid)};
    if (std::fwrite(row, sizeof row, 1, out) != 1) return fail("write failed");
  }
  std::fclose(in);
  std::fclose(out);
  return 0;
}
