// SPDX-License-Identifier: MIT
// The command-line tools' --preset / --set arguments and number grammar (sidiff_stream,
// sidiff_image): one reading of the cascade's configuration through the schema
// (include/sidiff/schema.hpp), so that both tools take and refuse the same arguments with the
// same one-line messages.
#pragma once

#include <sidiff/config.hpp>
#include <sidiff/schema.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <utility>

namespace sidiff_tools {

// A number as Python's float() reads it (docs/spec.md §9): strtod without its extensions, which would
// also read hexadecimal (0x10) and NaN payloads (nan(123)) and stop at a NUL byte. False if `text` is not one.
inline bool read_number(const std::string& text, double& v) {
  if (text.find_first_of(std::string("xX(_\0", 5)) != std::string::npos) return false;
  const char* s = text.c_str();
  char* end = nullptr;
  v = std::strtod(s, &end);
  return end != s && end == s + text.size();
}

// The message of a value that is not a number (`what`: the field or option), or "" with `v` set.
inline std::string number(const std::string& text, const std::string& what, double& v) {
  return read_number(text, v) ? std::string() : what + ": not a number: '" + text + "'";
}

// --set PATH=VALUE through the schema: numbers, integers, choice names, and "null" / "on" for a
// stage's adaptation. Returns "" once set, else the one-line message (and changes nothing).
inline std::string set_field(sidiff::Config& c, const std::string& key, const std::string& value) {
  using namespace sidiff;
  const ConfigField* f = find_field(key.c_str());
  if (!f) return key + ": unknown field";
  if (f->kind != FieldKind::flag && key.find(".adaptation.") != std::string::npos) {
    const bool adaptive = key.compare(0, 9, "stages.a.") == 0 ? c.a.adaptive : c.b.adaptive;
    if (!adaptive) return key + ": this stage has no adaptation; set " + key.substr(0, 19) + "=on before its fields";
  }
  double v = 0.0;
  switch (f->kind) {
    case FieldKind::real:
    case FieldKind::integer: {
      const std::string err = number(value, key, v);
      if (!err.empty()) return err;
      if (f->kind == FieldKind::integer && (!(v == std::floor(v)) || std::fabs(v) > 1e9))
        return key + ": not an integer: '" + value + "'";
      break;
    }
    case FieldKind::choice: {
      const int i = choice_index(*f, value.c_str());
      if (i < 0) {
        std::string allowed = f->choices;
        for (std::size_t p = allowed.find(','); p != std::string::npos; p = allowed.find(',', p + 2))
          allowed.replace(p, 1, ", ");
        return key + ": unknown value '" + value + "'; allowed: " + allowed;
      }
      v = i;
      break;
    }
    case FieldKind::flag:
      if (value != "null" && value != "on") return key + ": allowed values: null, on";
      v = value == "on" ? 1.0 : 0.0;
      break;
  }
  sidiff::set_field(c, key.c_str(), v);
  return std::string();
}

// The message of a configuration the cascade refuses (`v` not ok), the same in both tools.
inline std::string config_error(const sidiff::Validation& v) {
  return std::string(v.field()) + ": out of range, allowed " + v.range() + " (" + sidiff::to_string(v.status) + ")";
}

// The cascade's configuration from --preset NAME and --set FIELD=VALUE, read in their order: the
// preset once, then each --set onto it; the scaled preset is made for its h, which must be its first
// --set (docs/spec.md §8), given once and within the preset's range (presets::kScaledHMin ...
// kScaledHMax). The robust preset is no cascade (the method kalman_bank, robust.hpp): refused here
// with a line that says so (sidiff_stream runs it as --method kalman_bank). `required` names what must
// come first ("--preset", or "--preset or --method").
class ConfigArgs {
 public:
  // `also`: more preset names the tool takes itself, for the list of the allowed ones (", robust").
  explicit ConfigArgs(std::string required, std::string also = std::string())
      : required_(std::move(required)), also_(std::move(also)) {}

  // --preset NAME: "" once read, else the one-line message.
  std::string preset(const std::string& name) {
    if (have_preset_) return "--preset: given twice (a later one would drop the --set before it)";
    if (name == "paper-constant")
      config_ = sidiff::presets::paper_constant();
    else if (name == "paper-adaptive")
      config_ = sidiff::presets::paper_adaptive();
    else if (name == "scaled")
      scaled_ = true;
    else if (name == "robust")
      return "--preset robust: the robust preset is the method kalman_bank, not a cascade (the scaled law's "
             "cascade is --preset scaled)";
    else
      return "--preset: unknown preset '" + name + "'; allowed: paper-constant, paper-adaptive, scaled" + also_;
    have_preset_ = true;
    return std::string();
  }

  // --set FIELD=VALUE: "" once set, else the one-line message (and nothing changes).
  std::string set(const std::string& item) {
    if (!have_preset_) return "--set must come after " + required_;
    const std::size_t eq = item.find('=');
    if (eq == std::string::npos) return "--set: expected FIELD=VALUE, got '" + item + "'";
    const std::string key = item.substr(0, eq), value = item.substr(eq + 1);
    if (scaled_ && key == "h") {
      if (other_sets_ || scaled_h_) return "--set h: with --preset scaled, h must be the first --set (given once)";
      double h = 0.0;
      const std::string err = number(value, "h", h);
      if (!err.empty()) return err;
      if (!(h >= sidiff::presets::kScaledHMin && h <= sidiff::presets::kScaledHMax)) {
        char text[160];
        std::snprintf(text, sizeof text,
                      "h: out of range for --preset scaled, allowed [%g, %g] (seconds), got %g (invalid_h)",
                      sidiff::presets::kScaledHMin, sidiff::presets::kScaledHMax, h);
        return text;
      }
      config_ = sidiff::presets::scaled(h);
      scaled_h_ = true;
      return std::string();
    }
    if (scaled_ && !scaled_h_) return "--preset scaled: its first --set must be h=VALUE (the sampling period)";
    other_sets_ = true;
    return set_field(config_, key, value);
  }

  // After the last argument: "" with `out` the configuration, else the one-line message.
  std::string finish(sidiff::Config& out) const {
    if (!have_preset_) return required_ + " is required";
    if (scaled_ && !scaled_h_) return "--preset scaled: needs --set h=VALUE (the sampling period)";
    out = config_;
    return std::string();
  }

  bool have_preset() const { return have_preset_; }

 private:
  std::string required_, also_;
  sidiff::Config config_{};
  bool have_preset_ = false, scaled_ = false, scaled_h_ = false, other_sets_ = false;
};

}  // namespace sidiff_tools
