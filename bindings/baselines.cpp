// SPDX-License-Identifier: MIT
// Bindings of the baseline differentiators (include/sidiff/baselines/), in the
// submodule sidiff._core.baselines: the shared front-end template
// (differentiator.hpp) for every method of the registry (methods.hpp), one class each
// (ExplicitEuler, Levant2, ...), constructed from (h, params dict, dtype) as
// the JSON form names them; the state in the dict layout its header gives
// (`State::layout`), the Python reference's (python/sidiff/reference.py).
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <array>
#include <cctype>
#include <cmath>
#include <memory>
#include <vector>
#include <sidiff/baselines.hpp>
#include <string>

#include "bindings.hpp"
#include "differentiator.hpp"

namespace py = pybind11;

namespace sidiff::python {

namespace {

namespace bl = sidiff::baselines;

/// Defaults at h, then every entry of `params` set by name (no range check).
template <class Config>
Config config_from(double h, const py::dict& params) {
  Config c = Config::defaults(h);
  for (const auto& item : params) {
    const std::string name = py::str(item.first);
    const std::string path = "params." + name;
    const double value = detail::number(item.second, path);
    switch (bl::set_param(c, name.c_str(), value)) {
      case bl::ParamResult::ok:
        break;
      case bl::ParamResult::unknown:
        throw py::value_error(path + ": unknown parameter");
      case bl::ParamResult::not_integer:
        throw py::value_error(path + ": must be an integer");
    }
  }
  return c;
}

template <class Config>
py::dict params_dict(const Config& c) {
  py::dict d;
  for (const bl::Param<Config>& p : bl::ParamTable<Config>::params) {
    if (p.integer)
      d[p.name] = static_cast<int>(p.get(c));
    else
      d[p.name] = p.get(c);
  }
  return d;
}

// -- the state dict's values, from the state's own layout (the core header) ----

/// Collects the fields that `State::layout(v, core)` names, in its order.
template <class Impl>
struct FieldCollector {
  using State = typename Impl::state_type;
  using Scalar = typename Impl::scalar_type;
  std::vector<StateField<Impl>>& out;

  void operator()(const char* key, Scalar State::*m) const { out.push_back(number_field(key, m)); }
  template <std::size_t N>
  void operator()(const char* key, std::array<Scalar, N> State::*m, std::size_t count = N) const {
    out.push_back(list_field(key, m, count));
  }
};

template <class Impl>
std::vector<StateField<Impl>> fields(const Impl& impl) {
  std::vector<StateField<Impl>> out;
  Impl::state_type::layout(FieldCollector<Impl>{out}, impl.core());
  return out;
}

// -- method-specific read-only properties -----------------------------------

template <class Cls>
void extras(Cls&) {}

void extras(py::class_<Dual<bl::Kalman<double>, bl::Kalman<float>>>& cls) {
  using Self = Dual<bl::Kalman<double>, bl::Kalman<float>>;
  cls.def_property_readonly(
         "gain",
         [](const Self& s) {
           return s.visit([](const auto& k) {
             const auto& g = k.core().design().K;
             return py::make_tuple(g(0), g(1), g(2));
           });
         },
         "Steady-state gain K = P H^T/(H P H^T + r), double precision.")
      .def_property_readonly(
          "covariance",
          [](const Self& s) {
            return s.visit([](const auto& k) {
              py::array_t<double> out({3, 3});
              auto w = out.mutable_unchecked<2>();
              for (py::ssize_t i = 0; i < 3; ++i)
                for (py::ssize_t j = 0; j < 3; ++j) w(i, j) = k.core().design().P(i, j);
              return out;
            });
          },
          "Steady-state prediction covariance P.")
      .def_property_readonly(
          "iterations",
          [](const Self& s) { return s.visit([](const auto& k) { return k.core().design().iterations; }); },
          "Doubling iterations of the Riccati solution.");
}

void extras(py::class_<Dual<bl::KalmanBank<double>, bl::KalmanBank<float>>>& cls) {
  using Self = Dual<bl::KalmanBank<double>, bl::KalmanBank<float>>;
  cls.def_property_readonly(
      "selected", [](const Self& s) { return s.visit([](const auto& b) { return b.core().selected(); }); },
      "The lane the last step reported: an index of kalman_bank_lanes() (order, log10 lambda, ...).");
}

void extras(py::class_<Dual<bl::LowpassDiff<double>, bl::LowpassDiff<float>>>& cls) {
  using Self = Dual<bl::LowpassDiff<double>, bl::LowpassDiff<float>>;
  cls.def_property_readonly("sections",
                            [](const Self& s) { return s.visit([](const auto& l) { return l.core().sections(); }); });
}

}  // namespace

/// Every baseline: the estimate's three columns, its state layout, (h, params) construction.
template <class Scalar, class Core>
struct Binding<Differentiator<Scalar, Core>> {
  using Impl = Differentiator<Scalar, Core>;
  using Config = typename Impl::config_type;
  using E = Estimate<Scalar>;  // the members Estimate::motion sets
  static constexpr Column<E> columns[] = {column<E, &E::z1_a>("position"), column<E, &E::z2_a>("velocity"),
                                          column<E, &E::z2_b>("acceleration")};

  static std::vector<StateField<Impl>> state(const Impl& impl) {
    return fields(impl);
  }

  template <class Cls>
  static void construct(Cls& cls) {
    using Self = typename Cls::type;
    cls.def(py::init([](double h, const py::dict& params, const py::object& dtype) {
              const Config c = config_from<Config>(h, params);
              return make_dual<Self>(dtype, [&c](auto& impl) {
                const Validation v = impl.configure(c);
                if (!v.ok()) raise_config_error(v);
              });
            }),
            py::arg("h"), py::arg("params"), dtype_arg(),
            "Validate for the scalar of dtype and load (h, params); missing parameters take the method's "
            "defaults at h. Raises ConfigError naming the field.")
        .def_property_readonly("h", [](const Self& s) { return s.visit([](const auto& b) { return b.config().h_s; }); })
        .def_property_readonly(
            "params", [](const Self& s) { return s.visit([](const auto& b) { return params_dict(b.config()); }); },
            "The parameters as loaded (name -> value).");
  }
};

namespace {

template <class Config>
py::dict defaults_of(double h) {
  return params_dict(Config::defaults(h));
}

template <class Config>
py::dict validation_of(double h, const py::dict& params, bool as_float) {
  const Config c = config_from<Config>(h, params);
  const Validation v = as_float ? bl::validate_for<float>(c) : bl::validate(c);
  py::dict d;
  d["ok"] = v.ok();
  d["status"] = std::string(to_string(v.status));
  d["code"] = static_cast<int>(v.status);
  d["field"] = std::string(v.field());
  d["range"] = std::string(v.range());
  return d;
}

/// The identifiers of the methods configured by (h, params), in the registry's order.
py::list param_methods() {
  py::list l;
  bl::for_each_method([&](auto tag) { l.append(to_string(decltype(tag)::method)); });
  return l;
}

/// `f(tag)` for the method of (h, params) named `name`; ValueError for any other name.
template <class F>
py::dict with_param_method(const std::string& name, F&& f) {
  Method m{};
  const bool known = parse_method(name.c_str(), m);
  py::dict out;
  bool done = false;
  if (known)
    visit(m, [&](auto tag) {
      if constexpr (decltype(tag)::by_params) {
        out = f(tag);
        done = true;
      }
    });
  if (!done)
    throw py::value_error("method: unknown value '" + name + "'; allowed: " +
                          py::str(", ").attr("join")(param_methods()).cast<std::string>());
  return out;
}

/// The class name of a method's front end: "levant2" -> "Levant2", "lowpass_diff" -> "LowpassDiff".
std::string class_name(const char* id) {
  std::string out;
  bool upper = true;
  for (const char* c = id; *c; ++c) {
    if (*c == '_') {
      upper = true;
      continue;
    }
    out += upper ? static_cast<char>(std::toupper(static_cast<unsigned char>(*c))) : *c;
    upper = false;
  }
  return out;
}

}  // namespace

void bind_baselines(py::module_& m) {
  py::module_ b = m.def_submodule("baselines", "Baseline differentiators (include/sidiff/baselines/).");
  bl::for_each_method([&](auto tag) {
    using Tag = decltype(tag);
    const char* id = bl::to_string(Tag::method);
    const std::string doc = std::string(id) + ": " + bl::summary(Tag::method);
    auto cls = bind_differentiator<typename Tag::template type<double>, typename Tag::template type<float>>(
        b, class_name(id).c_str(), doc.c_str());
    extras(cls);
  });

  b.def("methods", &param_methods, "The identifiers of the methods of (h, params), in the registry's order.");
  b.def(
      "defaults",
      [](const std::string& method, double h) -> py::dict {
        return with_param_method(method, [&](auto tag) { return defaults_of<typename decltype(tag)::config_type>(h); });
      },
      py::arg("method"), py::arg("h"), "The C++ defaults of a method at h (XConfig::defaults(h)).");
  b.def(
      "validate",
      [](const std::string& method, double h, const py::dict& params, bool as_float) -> py::dict {
        return with_param_method(
            method, [&](auto tag) { return validation_of<typename decltype(tag)::config_type>(h, params, as_float); });
      },
      py::arg("method"), py::arg("h"), py::arg("params"), py::arg("as_float") = false,
      "The C++ validation of (h, params over the defaults): dict ok, status, code, field, range.");
  b.attr("FOAW_MAX_WINDOW") = bl::kFoawMaxWindow;
  b.def(
      "kalman_bank_lanes",
      []() -> py::list {
        py::list out;
        for (const bl::KalmanBankLane& lane : bl::kKalmanBankLanes) {
          py::list gain;
          for (int j = 0; j < lane.order; ++j) gain.append(lane.gain[j]);
          out.append(py::make_tuple(lane.order, lane.log10_lambda, py::tuple(gain), lane.s, lane.switch_at));
        }
        return out;
      },
      "The lanes of kalman_bank (kalman_bank_lanes.hpp): (order, log10 lambda, gain, S / r, switch) each.");
}

}  // namespace sidiff::python
