// Bindings of the shared front end (include/sidiff/differentiator.hpp): one
// template binds every method, the cascade and the baselines alike. What
// differs per method is its `Binding<Impl>` specialisation (cascade.cpp,
// baselines.cpp):
//
//   static constexpr Column<estimate_type> columns[]     the estimate's columns, in order
//   static std::vector<StateField<Impl>> state(const Impl&)   the state dict's values
//   static void construct(py::class_<Impl>&)              py::init and configuration properties
//
// Every class gets `step` (a tuple: the columns, then valid), `process`
// (t, the columns, valid as arrays, the loop in C++ with the GIL released),
// `reset`, `reset_to`, `steps`, `seeded`, `get_state` / `set_state` (one
// strict parser: a missing or unknown key, a bool for a number, a wrong
// length are named), `columns` and `sizeof`.
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <type_traits>
#include <vector>

#include <sidiff/status.hpp>

namespace sidiff::python {

namespace py = pybind11;

/// One column of an estimate: its name and its value as a double.
template <class Estimate>
struct Column {
  const char* name;
  double (*get)(const Estimate&) noexcept;
};

/// The column of member `M` (`column<E, &E::velocity>("velocity")`).
template <class Estimate, auto M>
double member_value(const Estimate& e) noexcept {
  return static_cast<double>(e.*M);
}
template <class Estimate, auto M>
constexpr Column<Estimate> column(const char* name) noexcept {
  return {name, &member_value<Estimate, M>};
}

/// One value of a state dict: a number or a list of `count` numbers at
/// `path` ("a.z1": key z1 of the sub-dict a), read and written in place.
template <class State, class Scalar>
struct Field {
  std::string path;
  bool list;
  std::size_t count;
  std::function<Scalar*(State&)> at;
};

/// The field of the number member `m` of the state, at key `path`.
template <class State, class Scalar>
Field<State, Scalar> number_field(const char* path, Scalar State::*m) {
  return {path, false, 1, [m](State& s) { return &(s.*m); }};
}

/// The field of the list member `m` of the state, at key `path`: its first
/// `count` numbers (all of them unless given).
template <class State, class Scalar, std::size_t N>
Field<State, Scalar> list_field(const char* path, std::array<Scalar, N> State::*m, std::size_t count = N) {
  return {path, true, count, [m](State& s) { return (s.*m).data(); }};
}

/// The fields of the state of the front end `Impl`.
template <class Impl>
using StateField = Field<typename Impl::state_type, typename Impl::scalar_type>;

template <class Impl>
struct Binding;

/// Set the Python error to the package's `ConfigError` (sidiff.config), with
/// `.field` the JSON path and the message of C++'s `ConfigError`.
inline void set_config_error(const Validation& v) {
  const std::string message = std::string("out of range, allowed ") + v.range() + " (" + to_string(v.status) + ")";
  py::object error = py::module_::import("sidiff.config").attr("ConfigError")(std::string(v.field()), message);
  PyErr_SetObject(error.get_type().ptr(), error.ptr());
}

/// Raise the package's `ConfigError` for `v`.
[[noreturn]] inline void raise_config_error(const Validation& v) {
  set_config_error(v);
  throw py::error_already_set();
}

namespace detail {

inline bool is_bool(const py::handle& h) {
  return py::isinstance<py::bool_>(h) || std::string(py::str(py::type::of(h).attr("__name__"))) == "bool_";
}

inline double number(const py::handle& h, const std::string& path) {
  if (is_bool(h)) throw py::value_error(path + ": must be a number, got a bool");
  try {
    return h.cast<double>();
  } catch (const py::cast_error&) {
    throw py::value_error(path + ": must be a number");
  }
}

/// The sub-dict of `root` that holds the last key of `path` (created when `create`).
inline py::dict parent(py::dict root, const std::string& path, std::string& key, bool create) {
  std::size_t start = 0;
  for (std::size_t dot = path.find('.'); dot != std::string::npos; dot = path.find('.', start)) {
    const std::string part = path.substr(start, dot - start);
    if (create && !root.contains(part.c_str())) root[part.c_str()] = py::dict();
    const py::object sub = root[part.c_str()];
    if (!py::isinstance<py::dict>(sub)) throw py::value_error("state." + path.substr(0, dot) + ": must be a dict");
    root = py::reinterpret_borrow<py::dict>(sub);
    start = dot + 1;
  }
  key = path.substr(start);
  return root;
}

/// Whether `d` holds the dotted `path` (its branches already checked to be dicts).
inline bool has_path(py::dict d, const std::string& path) {
  std::size_t start = 0;
  for (std::size_t dot = path.find('.'); dot != std::string::npos; dot = path.find('.', start)) {
    const std::string part = path.substr(start, dot - start);
    if (!d.contains(part.c_str())) return false;
    d = py::reinterpret_borrow<py::dict>(d[part.c_str()]);
    start = dot + 1;
  }
  return d.contains(path.substr(start).c_str());
}

/// Every key of `d` (recursively, as dotted paths) must be one of `allowed`,
/// every one of `allowed` must be there.
inline void check_keys(const py::dict& d, const std::vector<std::string>& allowed, const std::string& prefix) {
  for (const auto& item : d) {
    const std::string key = prefix + std::string(py::str(item.first));
    bool leaf = false, branch = false;
    for (const std::string& a : allowed) {
      leaf = leaf || a == key;
      branch = branch || a.rfind(key + ".", 0) == 0;
    }
    if (!leaf && !branch) throw py::value_error("state." + key + ": unknown key");
    if (branch) {
      if (!py::isinstance<py::dict>(item.second)) throw py::value_error("state." + key + ": must be a dict");
      check_keys(py::reinterpret_borrow<py::dict>(item.second), allowed, key + ".");
    }
  }
  if (!prefix.empty()) return;
  for (const std::string& a : allowed)
    if (!has_path(d, a)) throw py::value_error("state." + a + ": missing");
}

/// `s` as a dict: steps, seeded, then the fields.
template <class State, class Scalar>
py::dict to_dict(State s, const std::vector<Field<State, Scalar>>& fields) {
  py::dict d;
  d["steps"] = s.steps;
  d["seeded"] = s.seeded;
  for (const Field<State, Scalar>& f : fields) {
    std::string key;
    py::dict p = parent(d, f.path, key, true);
    const Scalar* v = f.at(s);
    if (f.list) {
      py::list l;
      for (std::size_t i = 0; i < f.count; ++i) l.append(static_cast<double>(v[i]));
      p[key.c_str()] = l;
    } else {
      p[key.c_str()] = static_cast<double>(*v);
    }
  }
  return d;
}

/// The state a dict describes, every key, type and length checked (not yet its finiteness).
template <class State, class Scalar>
State from_dict(const py::handle& obj, const std::vector<Field<State, Scalar>>& fields) {
  if (!py::isinstance<py::dict>(obj)) throw py::value_error("state: must be a dict");
  const py::dict d = py::reinterpret_borrow<py::dict>(obj);
  std::vector<std::string> allowed{"steps", "seeded"};
  for (const Field<State, Scalar>& f : fields) allowed.push_back(f.path);
  check_keys(d, allowed, "");
  State s{};
  const py::object steps = d["steps"];
  if (is_bool(steps) || !PyIndex_Check(steps.ptr())) throw py::value_error("state.steps: must be an integer >= 0");
  const long long n = steps.cast<long long>();
  if (n < 0) throw py::value_error("state.steps: must be an integer >= 0");
  s.steps = static_cast<std::uint64_t>(n);
  if (!is_bool(d["seeded"])) throw py::value_error("state.seeded: must be a bool");
  s.seeded = d["seeded"].cast<bool>();
  for (const Field<State, Scalar>& f : fields) {
    std::string key;
    const py::dict p = parent(d, f.path, key, false);
    const py::object value = p[key.c_str()];
    const std::string path = "state." + f.path;
    Scalar* v = f.at(s);
    if (!f.list) {
      *v = static_cast<Scalar>(number(value, path));
      continue;
    }
    if (py::isinstance<py::str>(value) || !py::isinstance<py::sequence>(value))
      throw py::value_error(path + ": must be a list of " + std::to_string(f.count) + " numbers");
    const py::sequence seq = py::reinterpret_borrow<py::sequence>(value);
    if (static_cast<std::size_t>(py::len(seq)) != f.count)
      throw py::value_error(path + ": must hold " + std::to_string(f.count) + " values, got " +
                            std::to_string(py::len(seq)));
    for (std::size_t i = 0; i < f.count; ++i) v[i] = static_cast<Scalar>(number(seq[i], path));
  }
  return s;
}

/// A `set_state` verdict as a ValueError naming the part.
inline void check_restored(const Validation& v) {
  if (!v.ok())
    throw py::value_error(std::string(v.field()) + ": must hold finite values (" + to_string(v.status) + ")");
}

template <class Impl>
py::dict get_state(const Impl& impl) {
  return to_dict(impl.state(), Binding<Impl>::state(impl));
}

template <class Impl>
void set_state(Impl& impl, const py::dict& d) {
  check_restored(impl.set_state(from_dict(d, Binding<Impl>::state(impl))));
}

}  // namespace detail

/// Bind the front end `Impl` (a `Differentiator<Scalar, Core>`) as `name`.
template <class Impl>
py::class_<Impl> bind_differentiator(py::module_& m, const char* name, const char* doc) {
  using Scalar = typename Impl::scalar_type;
  using Estimate = typename Impl::estimate_type;
  using B = Binding<Impl>;
  constexpr std::size_t kColumns = std::extent<decltype(B::columns)>::value;
  py::class_<Impl> cls(m, name, doc);
  B::construct(cls);
  cls.def(
         "step",
         [](Impl& d, double y) {
           const Estimate e = d.step(static_cast<Scalar>(y));
           py::tuple out(kColumns + 1);
           for (std::size_t j = 0; j < kColumns; ++j) out[j] = B::columns[j].get(e);
           out[kColumns] = e.valid;
           return out;
         },
         py::arg("y"), "Consume one sample; returns the columns (see `columns`), then valid.")
      .def(
          "process",
          [](Impl& d, py::array_t<double, py::array::c_style | py::array::forcecast> y) {
            const auto in = y.template unchecked<1>();
            const py::ssize_t n = in.shape(0);
            const double h = d.config().h_s;
            const std::uint64_t k0 = d.steps();
            py::array_t<double> t(n);
            std::vector<py::array_t<double>> cols;
            std::vector<double*> p;
            for (std::size_t j = 0; j < kColumns; ++j) {
              cols.emplace_back(n);
              p.push_back(cols.back().mutable_data());
            }
            py::array_t<bool> valid(n);
            double* pt = t.mutable_data();
            bool* pv = valid.mutable_data();
            const double* py_in = in.data(0);
            {
              py::gil_scoped_release release;
              for (py::ssize_t i = 0; i < n; ++i) {
                const Estimate e = d.step(static_cast<Scalar>(py_in[i]));
                pt[i] = static_cast<double>(k0 + static_cast<std::uint64_t>(i) + 1u) * h;
                for (std::size_t j = 0; j < kColumns; ++j) p[j][i] = B::columns[j].get(e);
                pv[i] = e.valid;
              }
            }
            py::tuple out(kColumns + 2);
            out[0] = t;
            for (std::size_t j = 0; j < kColumns; ++j) out[j + 1] = cols[j];
            out[kColumns + 1] = valid;
            return out;
          },
          py::arg("y"),
          "Run the loop over a 1-D float64 array in C++ (GIL released); returns the arrays "
          "(t, the columns, valid).")
      .def(
          "reset", [](Impl& d) { d.reset(); }, "Back to the initial state (not seeded, step 0).")
      .def(
          "reset_to", [](Impl& d, double y0) { d.reset(static_cast<Scalar>(y0)); }, py::arg("y0"),
          "Reset and seed from y0 as the first finite sample would (no start-up transient).")
      .def_property_readonly("steps", [](const Impl& d) { return d.steps(); })
      .def_property_readonly("seeded", [](const Impl& d) { return d.seeded(); })
      .def("get_state", &detail::get_state<Impl>, "The whole internal state as a dict (the reference's layout).")
      .def("set_state", &detail::set_state<Impl>, py::arg("state"),
           "Restore a state from get_state(); raises ValueError naming the key and changes nothing when invalid.")
      .def_property_readonly_static("columns",
                                    [](const py::object&) {
                                      py::tuple names(kColumns);
                                      for (std::size_t j = 0; j < kColumns; ++j) names[j] = B::columns[j].name;
                                      return names;
                                    })
      .def_property_readonly_static("sizeof", [](const py::object&) { return sizeof(Impl); });
  return cls;
}

}  // namespace sidiff::python
