// sidiff_image: a cascade image as a C initialiser, for firmware that designs
// on the host (docs/firmware.md): the numbers a cascade precomputes from its
// configuration, in the firmware's scalar, loaded there with
// sidiff_cascade_init_image (include/sidiff/sidiff.h) so that the target links
// none of the design, validation or double arithmetic.
//
//   sidiff_image [--float] [--name NAME] --preset paper-adaptive [--set FIELD=VALUE ...] > image.h
//
// --preset and --set as sidiff_stream takes them (the robust preset is made
// for the h of its first --set, which must be h=VALUE); --float for a C API
// built with SIDIFF_C_FLOAT. Numbers are written as C99 hexadecimal floating
// constants: exact. A bad argument or configuration: exit status 2 and one
// line on stderr.
#include <sidiff/cascade.hpp>
#include <sidiff/schema.hpp>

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

double number(const std::string& text, const std::string& what) {
  double v = 0.0;
  const std::string err = sidiff_tools::number(text, what, v);
  if (!err.empty()) fail(err);
  return v;
}

// FIELD=VALUE through the schema, as sidiff_stream reads it (src/tool_set.hpp).
void set(sidiff::Config& c, const std::string& item) {
  const auto eq = item.find('=');
  if (eq == std::string::npos) fail("--set " + item + ": expected FIELD=VALUE");
  const std::string err = sidiff_tools::set_field(c, item.substr(0, eq), item.substr(eq + 1));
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
  if (!v.ok()) fail(std::string(v.field()) + ": must be " + v.range() + " (" + sidiff::to_string(v.status) + ")");
  const sidiff::CascadeImage<S> im = c.image();
  std::printf("/* A sidiff cascade image (include/sidiff/sidiff.h), made by sidiff_image%s. */\n", args.c_str());
  std::printf("#include <sidiff/sidiff.h>\n\n");
  std::printf("#if %sdefined(SIDIFF_C_FLOAT)\n#error \"this image is for a C API built %s SIDIFF_C_FLOAT\"\n#endif\n\n",
              sizeof(S) == 4 ? "!" : "", sizeof(S) == 4 ? "with" : "without");
  std::printf("static const sidiff_image %s = {\n", name.c_str());
  std::printf("  .magic = SIDIFF_IMAGE_MAGIC,\n  .scalar_size = %u,\n  .fingerprint = UINT64_C(0x%016" PRIx64 "),\n",
              static_cast<unsigned>(sizeof(S)), im.fingerprint);
  std::printf("  .seed_on_first = %d,\n", im.seed_on_first ? 1 : 0);
  stage("a", im.a);
  std::printf(",\n");
  stage("b", im.b);
  std::printf("\n};\n");
}

}  // namespace

int main(int argc, char** argv) {
  sidiff::Config config = sidiff::presets::paper_adaptive();
  bool use_float = false, have_preset = false, robust = false;
  std::string name = "sidiff_image_config", args;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    args += " " + a;
    const auto value = [&]() -> std::string {
      if (i + 1 >= argc) fail(a + ": expected a value");
      args += std::string(" ") + argv[i + 1];
      return argv[++i];
    };
    if (a == "--float") {
      use_float = true;
    } else if (a == "--name") {
      name = value();
      if (name.empty() ||
          std::strspn(name.c_str(), "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ_0123456789") != name.size() ||
          (name[0] >= '0' && name[0] <= '9'))
        fail("--name: a C identifier, got '" + name + "'");
    } else if (a == "--preset") {
      const std::string p = value();
      if (have_preset) fail("--preset: given twice");
      have_preset = true;
      if (p == "paper-adaptive")
        config = sidiff::presets::paper_adaptive();
      else if (p == "paper-constant")
        config = sidiff::presets::paper_constant();
      else if (p == "robust")
        robust = true;
      else
        fail("--preset: one of paper-adaptive, paper-constant, robust, got '" + p + "'");
    } else if (a == "--set") {
      const std::string item = value();
      if (robust) {  // the robust preset is made for its h: the first --set
        if (item.compare(0, 2, "h=") != 0) fail("--preset robust: the first --set must be h=VALUE");
        config = sidiff::presets::robust(number(item.substr(2), "h"));
        robust = false;
        continue;
      }
      set(config, item);
    } else {
      fail("unknown argument '" + a + "' (sidiff_image [--float] [--name NAME] --preset P [--set FIELD=VALUE ...])");
    }
  }
  if (robust) fail("--preset robust: needs --set h=VALUE");
  if (use_float)
    emit<float>(config, name, args);
  else
    emit<double>(config, name, args);
  return 0;
}
