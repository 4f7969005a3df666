// SPDX-License-Identifier: MIT
// sidiff_image: a cascade image as a C initialiser, for firmware that designs
// on the host (docs/firmware.md): the numbers a cascade precomputes from its
// configuration, in the firmware's scalar, loaded there with
// sidiff_cascade_init_image (include/sidiff/sidiff.h) so that the target links
// none of the design, validation or double arithmetic.
//
//   sidiff_image [--float] [--name NAME] --preset paper-adaptive [--set FIELD=VALUE ...] > image.h
//   sidiff_image --help | --version
//
// --preset (required) and --set as sidiff_stream takes them, read by the same
// parser (src/tool_set.hpp: the scaled preset is made for the h of its first
// --set, which must be h=VALUE; the robust preset, kalman_bank, is no cascade
// and has no image: sidiff_differentiator_init makes it from its name and h);
// --float for a C API built with
// SIDIFF_C_FLOAT. Numbers are written as C99 hexadecimal floating constants:
// exact; the image's checksum (sidiff::image_checksum) is over those numbers.
// A bad argument or configuration: exit status 2 and one line on stderr.
#include <sidiff/cascade.hpp>
#include <sidiff/schema.hpp>
#include <sidiff/version.hpp>

#include "tool_set.hpp"

#include <cinttypes>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

namespace {

[[noreturn]] void fail(const std::string& what) {
  std::fprintf(stderr, "sidiff_image: %s\n", what.c_str());
  std::exit(2);
}

void check(const std::string& err) {
  if (!err.empty()) fail(err);
}

template <class S>
void real(const char* name, S v) {
  std::printf("    .%s = %a%s,\n", name, static_cast<double>(v), sizeof(S) == 4 ? "f" : "");
}

template <class S>
void stage(const char* name, const sidiff::StageImage<S>& s) {
  std::printf("  .%s = {\n", name);
#define SIDIFF_EMIT_REAL(name, member) real(#name, s.member);
#define SIDIFF_EMIT_FLAG(name, member) std::printf("    ." #name " = %d,\n", s.member ? 1 : 0);
  SIDIFF_STAGE_IMAGE_REALS(SIDIFF_EMIT_REAL)
  SIDIFF_STAGE_IMAGE_FLAGS(SIDIFF_EMIT_FLAG)
#undef SIDIFF_EMIT_FLAG
#undef SIDIFF_EMIT_REAL
  std::printf("    .sections = %d,\n    .sos = {", s.sections);
  const char* f = sizeof(S) == 4 ? "f" : "";
  for (const auto& row : s.sos)
    std::printf("{%a%s, %a%s, %a%s, %a%s, %a%s}%s", static_cast<double>(row[0]), f, static_cast<double>(row[1]), f,
                static_cast<double>(row[2]), f, static_cast<double>(row[3]), f, static_cast<double>(row[4]), f,
                &row == &s.sos.back() ? "" : ", ");
  std::printf("},\n    .zi_unit = {");
  for (const auto& row : s.zi_unit)
    std::printf("{%a%s, %a%s}%s", static_cast<double>(row[0]), f, static_cast<double>(row[1]), f,
                &row == &s.zi_unit.back() ? "" : ", ");
  std::printf("}\n  }");
}

template <class S>
void emit(const sidiff::Config& config, const std::string& name, const std::string& args) {
  sidiff::Cascade<S> c;
  const sidiff::Validation v = c.configure(config);
  if (!v.ok()) fail(sidiff_tools::config_error(v));
  const sidiff::CascadeImage<S> im = c.image();
  std::printf("/* A sidiff cascade image (include/sidiff/sidiff.h), made by sidiff_image%s. */\n", args.c_str());
  std::printf("#include <sidiff/sidiff.h>\n\n");
  std::printf("#if %sdefined(SIDIFF_C_FLOAT)\n#error \"this image is for a C API built %s SIDIFF_C_FLOAT\"\n#endif\n\n",
              sizeof(S) == 4 ? "!" : "", sizeof(S) == 4 ? "with" : "without");
  std::printf("static const sidiff_image %s = {\n", name.c_str());
  std::printf("  .magic = SIDIFF_IMAGE_MAGIC,\n  .scalar_size = %u,\n  .fingerprint = UINT64_C(0x%016" PRIx64 "),\n",
              static_cast<unsigned>(sizeof(S)), im.fingerprint);
  std::printf("  .checksum = UINT64_C(0x%016" PRIx64 "),\n", im.checksum);
  std::printf("  .seed_on_first = %d,\n", im.seed_on_first ? 1 : 0);
  stage("a", im.a);
  std::printf(",\n");
  stage("b", im.b);
  std::printf("\n};\n");
}

}  // namespace

int main(int argc, char** argv) {
  sidiff_tools::ConfigArgs config_args("--preset");
  bool use_float = false;
  std::string name = "sidiff_image_config", args;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    args += " " + a;
    const auto value = [&]() -> std::string {
      if (i + 1 >= argc) fail(a + ": expected a value");
      args += std::string(" ") + argv[i + 1];
      return argv[++i];
    };
    if (a == "--help" || a == "-h") {
      std::puts("usage: sidiff_image [--float] [--name NAME] --preset paper-constant|paper-adaptive [--set FIELD=VALUE ...]"
                " > image.h");
      std::printf("       sidiff_image [--float] [--name NAME] --preset scaled --set h=VALUE [--set FIELD=VALUE ...]"
                  " > image.h (h in [%g, %g] s)\n",
                  sidiff::presets::kScaledHMin, sidiff::presets::kScaledHMax);
      std::puts("       sidiff_image --version");
      std::puts("writes the cascade's image, a C initialiser for sidiff_cascade_init_image (sidiff.h); --float for a C"
                " API built with SIDIFF_C_FLOAT");
      return 0;
    } else if (a == "--version") {
      std::puts("sidiff_image " SIDIFF_VERSION_STRING);
      return 0;
    } else if (a == "--float") {
      use_float = true;
    } else if (a == "--name") {
      name = value();
      if (name.empty() ||
          std::strspn(name.c_str(), "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ_0123456789") != name.size() ||
          (name[0] >= '0' && name[0] <= '9'))
        fail("--name: a C identifier, got '" + name + "'");
    } else if (a == "--preset") {
      check(config_args.preset(value()));
    } else if (a == "--set") {
      check(config_args.set(value()));
    } else {
      fail("unknown argument '" + a + "' (sidiff_image [--float] [--name NAME] --preset P [--set FIELD=VALUE ...]; see"
           " --help)");
    }
  }
  sidiff::Config config;
  check(config_args.finish(config));
  if (use_float)
    emit<float>(config, name, args);
  else
    emit<double>(config, name, args);
  return 0;
}
