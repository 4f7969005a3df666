// Bindings of the baseline differentiators (include/sidiff/baselines/), in the
// submodule sidiff._core.baselines: one class per method and scalar
// (ExplicitEulerD / ExplicitEulerF, ...), constructed from (h, params dict) as
// the JSON form names them, with step, a batch `process` that loops in C++
// with the GIL released, reset, and state get/set in the dict layout of the
// Python reference (python/sidiff/baselines/reference.py).
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cmath>
#include <memory>
#include <sidiff/baselines.hpp>
#include <string>

#include "bindings.hpp"

namespace py = pybind11;

namespace sidiff::python {

namespace {

namespace bl = sidiff::baselines;

[[noreturn]] void invalid(const Validation& v) {
  throw py::value_error(std::string(v.field()) + ": out of range, allowed " + v.range() + " (" + to_string(v.status) +
                        ")");
}

double number(const py::handle& h, const std::string& path) {
  if (py::isinstance<py::bool_>(h)) throw py::value_error(path + ": must be a number");
  try {
    return h.cast<double>();
  } catch (const py::cast_error&) {
    throw py::value_error(path + ": must be a number");
  }
}

/// Defaults at h, then every entry of `params` set by name (no range check).
template <class Config>
Config config_from(double h, const py::dict& params) {
  Config c = Config::defaults(h);
  for (const auto& item : params) {
    const std::string name = py::str(item.first);
    const std::string path = "params." + name;
    const double value = number(item.second, path);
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

// -- state <-> dict, one overload per state type ----------------------------

template <class Scalar, std::size_t N>
py::list to_list(const std::array<Scalar, N>& a, std::size_t n = N) {
  py::list l;
  for (std::size_t i = 0; i < n; ++i) l.append(static_cast<double>(a[i]));
  return l;
}

template <class Scalar, std::size_t N>
void from_list(const py::dict& d, const char* key, std::array<Scalar, N>& a, std::size_t n = N) {
  const std::string path = std::string("state.") + key;
  const py::object obj = d[key];
  if (py::isinstance<py::str>(obj) || !py::isinstance<py::sequence>(obj))
    throw py::value_error(path + ": must be a list of " + std::to_string(n) + " numbers");
  const py::sequence seq = py::reinterpret_borrow<py::sequence>(obj);
  if (static_cast<std::size_t>(py::len(seq)) != n)
    throw py::value_error(path + ": must hold " + std::to_string(n) + " values, got " + std::to_string(py::len(seq)));
  for (std::size_t i = 0; i < n; ++i) a[i] = static_cast<Scalar>(number(seq[i], path));
}

template <class Scalar>
Scalar scalar(const py::dict& d, const char* key) {
  return static_cast<Scalar>(number(d[key], std::string("state.") + key));
}

template <class Scalar, class Core>
std::size_t lp_values(const bl::Baseline<Scalar, Core>&) {
  return 0;
}
template <class Scalar>
std::size_t lp_values(const bl::LowpassDiff<Scalar>& b) {
  return static_cast<std::size_t>(2 * b.core().sections());
}

template <class Impl, class Scalar>
void values_to(py::dict& d, const Impl&, const bl::TwoStageState<Scalar>& s) {
  d["z1_a"] = static_cast<double>(s.z1_a);
  d["z2_a"] = static_cast<double>(s.z2_a);
  d["z1_b"] = static_cast<double>(s.z1_b);
  d["z2_b"] = static_cast<double>(s.z2_b);
}
template <class Impl, class Scalar>
void values_from(const py::dict& d, const Impl&, bl::TwoStageState<Scalar>& s) {
  s.z1_a = scalar<Scalar>(d, "z1_a");
  s.z2_a = scalar<Scalar>(d, "z2_a");
  s.z1_b = scalar<Scalar>(d, "z1_b");
  s.z2_b = scalar<Scalar>(d, "z2_b");
}

template <class Impl, class Scalar>
void values_to(py::dict& d, const Impl&, const bl::Levant2State<Scalar>& s) {
  d["z0"] = static_cast<double>(s.z0);
  d["z1"] = static_cast<double>(s.z1);
  d["z2"] = static_cast<double>(s.z2);
}
template <class Impl, class Scalar>
void values_from(const py::dict& d, const Impl&, bl::Levant2State<Scalar>& s) {
  s.z0 = scalar<Scalar>(d, "z0");
  s.z1 = scalar<Scalar>(d, "z1");
  s.z2 = scalar<Scalar>(d, "z2");
}

template <class Impl, class Scalar>
void values_to(py::dict& d, const Impl&, const bl::KalmanState<Scalar>& s) {
  d["x"] = to_list(s.x);
}
template <class Impl, class Scalar>
void values_from(const py::dict& d, const Impl&, bl::KalmanState<Scalar>& s) {
  from_list(d, "x", s.x);
}

template <class Impl, class Scalar>
void values_to(py::dict& d, const Impl& impl, const bl::LowpassDiffState<Scalar>& s) {
  d["lp"] = to_list(s.lp, lp_values(impl));
  d["u_prev"] = static_cast<double>(s.u_prev);
  d["f_prev"] = static_cast<double>(s.f_prev);
  d["v_prev"] = static_cast<double>(s.v_prev);
}
template <class Impl, class Scalar>
void values_from(const py::dict& d, const Impl& impl, bl::LowpassDiffState<Scalar>& s) {
  from_list(d, "lp", s.lp, lp_values(impl));
  s.u_prev = scalar<Scalar>(d, "u_prev");
  s.f_prev = scalar<Scalar>(d, "f_prev");
  s.v_prev = scalar<Scalar>(d, "v_prev");
}

template <class Impl, class Scalar>
void values_to(py::dict& d, const Impl&, const bl::FoawState<Scalar>& s) {
  d["y"] = to_list(s.y);
  d["v"] = to_list(s.v);
}
template <class Impl, class Scalar>
void values_from(const py::dict& d, const Impl&, bl::FoawState<Scalar>& s) {
  from_list(d, "y", s.y);
  from_list(d, "v", s.v);
}

/// The keys of a state dict: steps, seeded, then those written by values_to.
template <class Impl>
py::list state_keys(const Impl& impl) {
  py::dict d;
  values_to(d, impl, impl.state());
  py::list keys;
  keys.append("steps");
  keys.append("seeded");
  for (const auto& item : d) keys.append(item.first);
  return keys;
}

template <class Impl>
py::dict get_state(const Impl& impl) {
  const typename Impl::state_type s = impl.state();
  py::dict d;
  d["steps"] = s.steps;
  d["seeded"] = s.seeded;
  values_to(d, impl, s);
  return d;
}

template <class Impl>
void set_state(Impl& impl, const py::dict& d) {
  const py::list keys = state_keys(impl);
  for (const auto& k : keys)
    if (!d.contains(k)) throw py::value_error("state." + std::string(py::str(k)) + ": missing");
  for (const auto& item : d) {
    bool known = false;
    for (const auto& k : keys) known = known || py::str(k).equal(item.first);
    if (!known) throw py::value_error("state." + std::string(py::str(item.first)) + ": unknown key");
  }
  typename Impl::state_type s;
  const py::object steps = d["steps"];
  if (py::isinstance<py::bool_>(steps) || !py::isinstance<py::int_>(steps))
    throw py::value_error("state.steps: must be an integer >= 0");
  const long long n = steps.cast<long long>();
  if (n < 0) throw py::value_error("state.steps: must be an integer >= 0");
  s.steps = static_cast<std::uint64_t>(n);
  if (!py::isinstance<py::bool_>(d["seeded"])) throw py::value_error("state.seeded: must be a bool");
  s.seeded = d["seeded"].cast<bool>();
  values_from(d, impl, s);
  const Validation v = impl.set_state(s);
  if (!v.ok())
    throw py::value_error(std::string(v.field()) + ": must hold finite values (" + to_string(v.status) + ")");
}

// -- method-specific read-only properties -----------------------------------

template <class Cls>
void extras(Cls&) {}

template <class Scalar>
void extras(py::class_<bl::Kalman<Scalar>>& cls) {
  using K = bl::Kalman<Scalar>;
  cls.def_property_readonly(
         "gain",
         [](const K& k) {
           const auto& g = k.core().design().K;
           return py::make_tuple(g(0), g(1), g(2));
         },
         "Steady-state gain K = P H^T/(H P H^T + r), double precision.")
      .def_property_readonly(
          "covariance",
          [](const K& k) {
            py::array_t<double> out({3, 3});
            auto w = out.mutable_unchecked<2>();
            for (py::ssize_t i = 0; i < 3; ++i)
              for (py::ssize_t j = 0; j < 3; ++j) w(i, j) = k.core().design().P(i, j);
            return out;
          },
          "Steady-state prediction covariance P.")
      .def_property_readonly(
          "iterations", [](const K& k) { return k.core().design().iterations; },
          "Doubling iterations of the Riccati solution.");
}

template <class Scalar>
void extras(py::class_<bl::LowpassDiff<Scalar>>& cls) {
  using L = bl::LowpassDiff<Scalar>;
  cls.def_property_readonly("sections", [](const L& l) { return l.core().sections(); });
}

template <class Impl>
void bind_method(py::module_& m, const char* name, const char* doc) {
  using Scalar = typename Impl::scalar_type;
  using Config = typename Impl::config_type;
  py::class_<Impl> cls(m, name, doc);
  cls.def(py::init([](double h, const py::dict& params) {
            const Config c = config_from<Config>(h, params);
            auto impl = std::make_unique<Impl>();
            const Validation v = impl->configure(c);
            if (!v.ok()) invalid(v);
            return impl;
          }),
          py::arg("h"), py::arg("params"),
          "Validate and load (h, params); missing parameters take the method's defaults at h. "
          "Raises ValueError naming the field.")
      .def(
          "step",
          [](Impl& b, double y) {
            const bl::BaselineEstimate<Scalar> e = b.step(static_cast<Scalar>(y));
            return py::make_tuple(static_cast<double>(e.position), static_cast<double>(e.velocity),
                                  static_cast<double>(e.acceleration), e.valid);
          },
          py::arg("y"), "Consume one sample; returns (position, velocity, acceleration, valid).")
      .def(
          "process",
          [](Impl& b, py::array_t<double, py::array::c_style | py::array::forcecast> y) {
            const auto in = y.template unchecked<1>();
            const py::ssize_t n = in.shape(0);
            const double h = b.config().h_s;
            const std::uint64_t k0 = b.steps();
            py::array_t<double> t(n), pos(n), vel(n), acc(n);
            py::array_t<bool> valid(n);
            double* pt = t.mutable_data();
            double* pp = pos.mutable_data();
            double* pv = vel.mutable_data();
            double* pa = acc.mutable_data();
            bool* pok = valid.mutable_data();
            const double* py_in = in.data(0);
            {
              py::gil_scoped_release release;
              for (py::ssize_t i = 0; i < n; ++i) {
                const bl::BaselineEstimate<Scalar> e = b.step(static_cast<Scalar>(py_in[i]));
                pt[i] = static_cast<double>(k0 + static_cast<std::uint64_t>(i) + 1u) * h;
                pp[i] = static_cast<double>(e.position);
                pv[i] = static_cast<double>(e.velocity);
                pa[i] = static_cast<double>(e.acceleration);
                pok[i] = e.valid;
              }
            }
            return py::make_tuple(t, pos, vel, acc, valid);
          },
          py::arg("y"),
          "Run the loop over a 1-D float64 array in C++ (GIL released); returns the columns "
          "(t, position, velocity, acceleration, valid).")
      .def("reset", py::overload_cast<>(&Impl::reset), "Back to the initial state (zero, not seeded).")
      .def(
          "reset_to", [](Impl& b, double y0) { b.reset(static_cast<Scalar>(y0)); }, py::arg("y0"),
          "Reset and seed from y0 as the first finite sample would.")
      .def_property_readonly("steps", &Impl::steps)
      .def_property_readonly("seeded", &Impl::seeded)
      .def_property_readonly("h", [](const Impl& b) { return b.config().h_s; })
      .def_property_readonly(
          "params", [](const Impl& b) { return params_dict(b.config()); }, "The parameters as loaded (name -> value).")
      .def("get_state", &get_state<Impl>, "The whole state as a dict (layout of the Python reference).")
      .def("set_state", &set_state<Impl>, py::arg("state"),
           "Restore a state from get_state(); raises ValueError and changes nothing when invalid.")
      .def_property_readonly_static("sizeof", [](const py::object&) { return sizeof(Impl); });
  extras(cls);
}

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

bl::Method method_of(const std::string& name) {
  bl::Method m{};
  if (!bl::parse_method(name.c_str(), m))
    throw py::value_error("method: unknown value '" + name + "'; allowed: " + range_text(Status::invalid_method));
  return m;
}

}  // namespace

void bind_baselines(py::module_& m) {
  py::module_ b = m.def_submodule("baselines", "Baseline differentiators (include/sidiff/baselines/).");
  bind_method<bl::ExplicitEuler<double>>(b, "ExplicitEulerD",
                                         "explicit_euler: eq. (5) with sgn, explicit Euler, cascaded.");
  bind_method<bl::ExplicitEuler<float>>(b, "ExplicitEulerF", "explicit_euler, float.");
  bind_method<bl::ImplicitEuler<double>>(b, "ImplicitEulerD", "implicit_euler: eq. (3)-(4), cascaded.");
  bind_method<bl::ImplicitEuler<float>>(b, "ImplicitEulerF", "implicit_euler, float.");
  bind_method<bl::Levant2<double>>(b, "Levant2D", "levant2: Levant's second-order differentiator, explicit Euler.");
  bind_method<bl::Levant2<float>>(b, "Levant2F", "levant2, float.");
  bind_method<bl::Hgo<double>>(b, "HgoD", "hgo: linear high-gain observer, cascaded.");
  bind_method<bl::Hgo<float>>(b, "HgoF", "hgo, float.");
  bind_method<bl::Kalman<double>>(b, "KalmanD", "kalman: steady-state Kalman filter, constant acceleration.");
  bind_method<bl::Kalman<float>>(b, "KalmanF", "kalman, float.");
  bind_method<bl::LowpassDiff<double>>(b, "LowpassDiffD", "lowpass_diff: Butterworth low-pass, backward differences.");
  bind_method<bl::LowpassDiff<float>>(b, "LowpassDiffF", "lowpass_diff, float.");
  bind_method<bl::Foaw<double>>(b, "FoawD", "foaw: first-order adaptive windowing (end-fit), twice.");
  bind_method<bl::Foaw<float>>(b, "FoawF", "foaw, float.");

  b.def(
      "methods",
      []() {
        py::list l;
        for (int i = 0; i < bl::kMethodCount; ++i) l.append(bl::to_string(static_cast<bl::Method>(i)));
        return l;
      },
      "The method identifiers in the order of sidiff::baselines::Method.");
  b.def(
      "defaults",
      [](const std::string& method, double h) -> py::dict {
        switch (method_of(method)) {
          case bl::Method::explicit_euler:
            return defaults_of<bl::ExplicitEulerConfig>(h);
          case bl::Method::implicit_euler:
            return defaults_of<bl::ImplicitEulerConfig>(h);
          case bl::Method::levant2:
            return defaults_of<bl::Levant2Config>(h);
          case bl::Method::hgo:
            return defaults_of<bl::HgoConfig>(h);
          case bl::Method::kalman:
            return defaults_of<bl::KalmanConfig>(h);
          case bl::Method::lowpass_diff:
            return defaults_of<bl::LowpassDiffConfig>(h);
          case bl::Method::foaw:
            return defaults_of<bl::FoawConfig>(h);
        }
        return py::dict();
      },
      py::arg("method"), py::arg("h"), "The C++ defaults of a method at h (XConfig::defaults(h)).");
  b.def(
      "validate",
      [](const std::string& method, double h, const py::dict& params, bool as_float) -> py::dict {
        switch (method_of(method)) {
          case bl::Method::explicit_euler:
            return validation_of<bl::ExplicitEulerConfig>(h, params, as_float);
          case bl::Method::implicit_euler:
            return validation_of<bl::ImplicitEulerConfig>(h, params, as_float);
          case bl::Method::levant2:
            return validation_of<bl::Levant2Config>(h, params, as_float);
          case bl::Method::hgo:
            return validation_of<bl::HgoConfig>(h, params, as_float);
          case bl::Method::kalman:
            return validation_of<bl::KalmanConfig>(h, params, as_float);
          case bl::Method::lowpass_diff:
            return validation_of<bl::LowpassDiffConfig>(h, params, as_float);
          case bl::Method::foaw:
            return validation_of<bl::FoawConfig>(h, params, as_float);
        }
        return py::dict();
      },
      py::arg("method"), py::arg("h"), py::arg("params"), py::arg("as_float") = false,
      "The C++ validation of (h, params over the defaults): dict ok, status, code, field, range.");
  b.attr("FOAW_MAX_WINDOW") = bl::kFoawMaxWindow;
}

}  // namespace sidiff::python
