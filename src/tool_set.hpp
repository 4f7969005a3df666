// The command-line tools' --set PATH=VALUE and number grammar (sidiff_stream, sidiff_image): one
// reading of a value through the schema (include/sidiff/schema.hpp), so that both tools take and
// refuse the same arguments with the same one-line messages.
#pragma once

#include <sidiff/config.hpp>
#include <sidiff/schema.hpp>

#include <cmath>
#include <cstdlib>
#include <string>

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

}  // namespace sidiff_tools
