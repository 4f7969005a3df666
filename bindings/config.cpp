// Bindings of the configuration aggregate, the presets and validation.
#include <pybind11/pybind11.h>

#include <sidiff/config.hpp>
#include <sstream>

#include "bindings.hpp"

namespace py = pybind11;

namespace sidiff::python {

void bind_config(py::module_& m) {
  py::enum_<Status>(m, "Status", "Result codes (include/sidiff/status.hpp).")
      .value("ok", Status::ok)
      .value("invalid_h", Status::invalid_h)
      .value("invalid_projector", Status::invalid_projector)
      .value("invalid_init", Status::invalid_init)
      .value("invalid_lambda1", Status::invalid_lambda1)
      .value("invalid_lambda2", Status::invalid_lambda2)
      .value("invalid_alpha", Status::invalid_alpha)
      .value("invalid_theta", Status::invalid_theta)
      .value("invalid_gain", Status::invalid_gain)
      .value("invalid_epsilon", Status::invalid_epsilon)
      .value("invalid_tau", Status::invalid_tau)
      .value("invalid_hp_order", Status::invalid_hp_order)
      .value("invalid_hp_cutoff", Status::invalid_hp_cutoff)
      .value("invalid_lp", Status::invalid_lp)
      .value("invalid_theta_max", Status::invalid_theta_max)
      .value("euler_needs_h_le_tau", Status::euler_needs_h_le_tau)
      .value("invalid_state", Status::invalid_state);

  py::enum_<Where>(m, "Where")
      .value("config", Where::config)
      .value("stage_a", Where::stage_a)
      .value("stage_b", Where::stage_b);
  py::enum_<Projector>(m, "Projector").value("continuous", Projector::continuous).value("printed", Projector::printed);
  py::enum_<Init>(m, "Init").value("first_sample", Init::first_sample).value("zero", Init::zero);
  py::enum_<LowPass>(m, "LowPass").value("euler", LowPass::euler).value("exact", LowPass::exact);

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

  py::class_<AdaptationConfig>(m, "AdaptationConfig", "θ adaptation of one stage (eq. (10)).")
      .def(py::init<>())
      .def_readwrite("gain", &AdaptationConfig::gain)
      .def_readwrite("epsilon", &AdaptationConfig::epsilon)
      .def_readwrite("tau_s", &AdaptationConfig::tau_s)
      .def_readwrite("hp_order", &AdaptationConfig::hp_order)
      .def_readwrite("hp_cutoff_hz", &AdaptationConfig::hp_cutoff_hz)
      .def_readwrite("lp", &AdaptationConfig::lp)
      .def_readwrite("theta_max", &AdaptationConfig::theta_max);

  py::class_<StageConfig>(m, "StageConfig", "One semi-implicit stage (eq. (7), (9)).")
      .def(py::init<>())
      .def_readwrite("lambda1", &StageConfig::lambda1)
      .def_readwrite("lambda2", &StageConfig::lambda2)
      .def_readwrite("alpha", &StageConfig::alpha)
      .def_readwrite("theta", &StageConfig::theta)
      .def_readwrite("adaptive", &StageConfig::adaptive)
      .def_readwrite("adaptation", &StageConfig::adaptation);

  py::class_<Config>(m, "Config", "Configuration of the cascade; defaults are the paper's Case 1.")
      .def(py::init<>())
      .def_readwrite("h_s", &Config::h_s)
      .def_readwrite("projector", &Config::projector)
      .def_readwrite("init", &Config::init)
      .def_readwrite("a", &Config::a)
      .def_readwrite("b", &Config::b)
      .def("__repr__", [](const Config& c) {
        std::ostringstream os;
        os << "Config(h_s=" << c.h_s << ", a.adaptive=" << c.a.adaptive << ", b.adaptive=" << c.b.adaptive << ")";
        return os.str();
      });

  m.def("paper_constant", &presets::paper_constant, "Preset of the paper's Case 1 (constant θ).");
  m.def("paper_adaptive", &presets::paper_adaptive, "Preset of the paper's Case 2 (adaptive θ).");
  m.def("validate", &validate, py::arg("config"), "Check the rules of spec §6; returns a Validation.");
}

}  // namespace sidiff::python
