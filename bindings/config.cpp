// SPDX-License-Identifier: MIT
// Bindings of the configuration aggregate, the presets and validation.
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <sidiff/config.hpp>
#include <sidiff/schema.hpp>
#include <sstream>
#include <vector>

#include "bindings.hpp"
#include "differentiator.hpp"

namespace py = pybind11;

namespace sidiff::python {

void bind_config(py::module_& m) {
  py::enum_<Status> status(m, "Status", "Result codes (include/sidiff/status_table.h), every one.");
  for (Status st : kStatuses) status.value(to_string(st), st);

  py::enum_<Where>(m, "Where")
      .value("config", Where::config)
      .value("stage_a", Where::stage_a)
      .value("stage_b", Where::stage_b);
  py::enum_<Projector>(m, "Projector").value("continuous", Projector::continuous).value("printed", Projector::printed);
  py::enum_<Init>(m, "Init").value("first_sample", Init::first_sample).value("zero", Init::zero);
  py::enum_<LowPass>(m, "LowPass").value("euler", LowPass::euler).value("exact", LowPass::exact);
  py::enum_<AdaptationLaw>(m, "AdaptationLaw")
      .value("paper", AdaptationLaw::paper)
      .value("scaled", AdaptationLaw::scaled);

  py::class_<Validation>(m, "Validation", "Outcome of a validation: a status code and the field it concerns.")
      .def_readonly("status", &Validation::status)
      .def_readonly("where", &Validation::where)
      .def_property_readonly("ok", &Validation::ok)
      .def_property_readonly("field", [](const Validation& v) { return std::string(v.field()); })
      .def_property_readonly("range", [](const Validation& v) { return std::string(v.range()); })
      .def("__bool__", &Validation::ok)
      .def("__repr__", [](const Validation& v) {
        std::ostringstream os;
        os << "Validation(" << to_string(v.status) << ", field='" << v.field() << "', range='" << v.range() << "')";
        return os.str();
      });

  // The members of the configuration structs, as C++ names them (tau_s, adaptive, h_s), from the schema's
  // rows (schema.hpp): each stage's fields once, from stage a's rows.
  py::class_<AdaptationConfig> adaptation(m, "AdaptationConfig", "θ adaptation of one stage (eq. (10)).");
  py::class_<StageConfig> stage(m, "StageConfig", "One semi-implicit stage (eq. (7), (9)).");
  py::class_<Config> config(m, "Config", "Configuration of the cascade; defaults are the paper's Case 1.");
  adaptation.def(py::init<>());
  stage.def(py::init<>());
  config.def(py::init<>());
#define SIDIFF_BIND_TOP(path, T, member, ...) config.def_readwrite(#member, &Config::member);
#define SIDIFF_BIND_STAGE(s, name, T, member, ...) stage.def_readwrite(#member, &StageConfig::member);
#define SIDIFF_BIND_ADAPT(s, name, T, member, ...) adaptation.def_readwrite(#member, &AdaptationConfig::member);
#define SIDIFF_BIND_NONE(...)
  SIDIFF_CONFIG_SCHEMA(SIDIFF_BIND_TOP, SIDIFF_BIND_NONE, SIDIFF_BIND_NONE)
  SIDIFF_CONFIG_SCHEMA_STAGE(a, SIDIFF_BIND_STAGE, SIDIFF_BIND_ADAPT)
#undef SIDIFF_BIND_TOP
#undef SIDIFF_BIND_STAGE
#undef SIDIFF_BIND_ADAPT
#undef SIDIFF_BIND_NONE
  stage.def_readwrite("adaptation", &StageConfig::adaptation);

  config.def_readwrite("a", &Config::a)
      .def_readwrite("b", &Config::b)
      .def("__repr__",
           [](const Config& c) {
             std::ostringstream os;
             os << "Config(h_s=" << c.h_s << ", a.adaptive=" << c.a.adaptive << ", b.adaptive=" << c.b.adaptive << ")";
             return os.str();
           })
      .def(
          "get_field",
          [](const Config& c, const std::string& path) {
            const ConfigField* f = find_field(path.c_str());
            if (!f) throw py::value_error(path + ": unknown field");
            return f->get(c);
          },
          py::arg("path"), "The value at a JSON path as a number (choices: the index, flags: 0/1).")
      .def(
          "set_field",
          [](Config& c, const std::string& path, double value) {
            switch (set_field(c, path.c_str(), value)) {
              case SetResult::ok:
                return;
              case SetResult::unknown_field:
                throw py::value_error(path + ": unknown field");
              case SetResult::not_integer:
                throw py::value_error(path + ": must be an integer");
              case SetResult::unknown_choice:
                throw py::value_error(path + ": not one of the allowed values");
            }
          },
          py::arg("path"), py::arg("value"), "Set the value at a JSON path (no range check: validate does that).");

  m.def(
      "config_fields",
      []() {
        static const char* kinds[] = {"real", "integer", "choice", "flag"};
        py::list out;
        for (const ConfigField& f : kConfigFields) {
          py::dict d;
          d["path"] = f.path;
          d["kind"] = kinds[static_cast<int>(f.kind)];
          py::list choices;
          std::string all = f.choices;
          for (std::size_t start = 0; !all.empty() && start <= all.size();) {
            const std::size_t comma = all.find(',', start);
            choices.append(all.substr(start, comma == std::string::npos ? std::string::npos : comma - start));
            if (comma == std::string::npos) break;
            start = comma + 1;
          }
          d["choices"] = choices;
          d["status"] = to_string(f.status);
          d["range"] = range_text(f.status);
          out.append(d);
        }
        return out;
      },
      "The configuration schema (include/sidiff/schema.hpp): path, kind, choices, status and range of every field.");

  m.def("paper_constant", &presets::paper_constant, "Preset of the paper's Case 1 (constant θ).");
  m.def("paper_adaptive", &presets::paper_adaptive, "Preset of the paper's Case 2 (adaptive θ).");
  m.def("scaled_config", &presets::scaled, py::arg("h"),
        "The scaled preset for sampling period h (the scaled law tuned once per h, docs/tuning.md).");
  m.def(
      "scaled_table",
      [] {
        std::vector<std::vector<double>> rows;
        for (const presets::ScaledRow& r : presets::kScaledTable)
          rows.push_back({r.log10_h, r.log10_lambda1[0], r.log10_lambda1[1], r.log10_lambda2[0], r.log10_lambda2[1],
                          r.alpha[0], r.alpha[1], r.log10_noise_ref[0], r.log10_noise_ref[1]});
        return rows;
      },
      "The scaled preset's table: per row log10 h, log10 λ1 (a, b), log10 λ2 (a, b), α (a, b), log10 σ₀ (a, b).");
  m.attr("scaled_h_range") = py::make_tuple(presets::kScaledHMin, presets::kScaledHMax);
  m.def("validate", &validate, py::arg("config"), "Check the rules of spec §6; returns a Validation.");
}

}  // namespace sidiff::python
