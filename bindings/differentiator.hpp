// SPDX-License-Identifier: MIT
// Bindings of the shared front end (include/sidiff/differentiator.hpp): one
// template binds every method, the cascade and the baselines alike, as one
// Python class per method whose scalar is a constructor argument (`dtype`,
// float64 or float32): the class holds a `Dual<D, F>`, the method's double
// and float front ends in a variant, and every call dispatches on it. What
// differs per method is its `Binding<Impl>` specialisation (cascade.cpp,
// baselines.cpp), for the double front end:
//
//   static constexpr Column<estimate_type> columns[]     the estimate's columns, in order
//   static std::vector<StateField<Impl>> state(const Impl&)   the state dict's values
//   template <class Cls> static void construct(Cls&)      py::init (with make_dual) and configuration properties
//   static void process_columns(Impl&, y, n, t, cols, valid)   optional: `process`'s loop (has_process_columns)
//
// (`columns` and `state` exist for the float front end too.) Every class gets
// `step` (a tuple: the columns, then valid), `process` (t, the columns, valid
// as arrays, the loop in C++ with the GIL released), `reset`, `reset_to`,
// `steps`, `seeded`, `get_state` / `set_state` (one strict parser: a missing
// or unknown key, a bool for a number, a wrong length are named), `dtype`,
// `columns` and `sizeof`.
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <array>
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <type_traits>
#include <utility>
#include <variant>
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
  bool optional = false;  ///< may be absent (then 0): a key added after states were first saved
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

/// Whether `Binding<Impl>` runs `process` itself: a static
/// `process_columns(impl, y, n, t, columns, valid)` (noexcept, GIL released),
/// as the cascade's does through the dispatched kernels (include/sidiff/simd.hpp).
template <class Impl, class = void>
struct has_process_columns : std::false_type {};
template <class Impl>
struct has_process_columns<
    Impl, std::void_t<decltype(Binding<Impl>::process_columns(
              std::declval<Impl&>(), static_cast<const double*>(nullptr), std::size_t{}, static_cast<double*>(nullptr),
              static_cast<double* const*>(nullptr), static_cast<bool*>(nullptr)))>> : std::true_type {};

/// The double (`D`) and float (`F`) front ends of one method, one of them live.
template <class D, class F>
struct Dual {
  std::variant<D, F> impl;
  /// Index 0 holds `D`, 1 holds `F` (`scalar_index`).
  explicit Dual(int index) {
    if (index == 1) impl.template emplace<1>();
  }
  template <class Fn>
  decltype(auto) visit(Fn&& fn) {
    return std::visit(std::forward<Fn>(fn), impl);
  }
  template <class Fn>
  decltype(auto) visit(Fn&& fn) const {
    return std::visit(std::forward<Fn>(fn), impl);
  }
};

/// 0 for a float64 `dtype`, 1 for float32 (anything numpy.dtype() reads); a
/// ValueError naming `dtype` for any other.
inline int scalar_index(const py::object& dtype) {
  py::dtype dt;
  try {
    dt = py::dtype::from_args(dtype);
  } catch (const py::error_already_set&) {
    throw py::value_error("dtype: must be float64 or float32, got " + std::string(py::repr(dtype)));
  }
  if (dt.kind() == 'f' && dt.itemsize() == 8) return 0;
  if (dt.kind() == 'f' && dt.itemsize() == 4) return 1;
  throw py::value_error("dtype: must be float64 or float32, got " + std::string(py::str(dt)));
}

/// A new `DualT` of `dtype`'s scalar, `configure(front_end)` called on it (it
/// raises, e.g. `raise_config_error`, to refuse the configuration).
template <class DualT, class Configure>
std::unique_ptr<DualT> make_dual(const py::object& dtype, Configure&& configure) {
  auto p = std::make_unique<DualT>(scalar_index(dtype));
  p->visit(configure);
  return p;
}

/// The `dtype` argument of every constructor (default float64).
inline py::arg_v dtype_arg() { return py::arg("dtype") = py::str("float64"); }

/// Set the Python error to the package's `ConfigError` (sidiff.config), with
/// `.field` the JSON path and the message of C++'s `ConfigError`.
inline void set_config_error(const Validation& v) {
  const std::string message = std::string("out of range, allowed ") + v.range() + " (" + to_string(v.status) + ")";
  py::object error = py::module_::import("sidiff.config").attr("ConfigError")(std::string(v.field()), message);
  PyErr_SetObject(reinterpret_cast<PyObject*>(Py_TYPE(error.ptr())), error.ptr());  // (get_type() is deprecated in pybind11 3)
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
inline void check_keys(const py::dict& d, const std::vector<std::string>& allowed, const std::string& prefix,
                       const std::vector<std::string>& optional = {}) {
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
    if (!has_path(d, a) && std::find(optional.begin(), optional.end(), a) == optional.end())
      throw py::value_error("state." + a + ": missing");
}

/// A fingerprint as the state dicts write it: 16 lowercase hex digits.
inline std::string fingerprint_text(std::uint64_t v) {
  static const char digits[] = "0123456789abcdef";
  std::string out(16, '0');
  for (int i = 15; i >= 0; --i, v >>= 4) out[static_cast<std::size_t>(i)] = digits[v & 0xfu];
  return out;
}

/// The fingerprint in `h` (16 hex digits), or a ValueError naming state.config.
inline std::uint64_t parse_fingerprint(const py::handle& h) {
  const char* what = "state.config: must be the 16 hex digits of a fingerprint (get_state() writes it)";
  if (!py::isinstance<py::str>(h)) throw py::value_error(what);
  const std::string t = py::str(h);
  if (t.size() != 16) throw py::value_error(what);
  std::uint64_t v = 0;
  for (char c : t) {
    const int d = c >= '0' && c <= '9' ? c - '0' : c >= 'a' && c <= 'f' ? c - 'a' + 10 : -1;
    if (d < 0) throw py::value_error(what);
    v = (v << 4) | static_cast<std::uint64_t>(d);
  }
  return v;
}

/// `s` as a dict: steps, seeded, config (the fingerprint), then the fields.
template <class State, class Scalar>
py::dict to_dict(State s, const std::vector<Field<State, Scalar>>& fields) {
  py::dict d;
  d["steps"] = s.steps;
  d["seeded"] = s.seeded;
  d["config"] = fingerprint_text(s.config);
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
/// `expected_config` (when not 0): the object's fingerprint, checked before the fields, so that a state of
/// another configuration is named as such rather than by the first field whose layout differs.
template <class State, class Scalar>
State from_dict(const py::handle& obj, const std::vector<Field<State, Scalar>>& fields,
                std::uint64_t expected_config = 0) {
  if (!py::isinstance<py::dict>(obj)) throw py::value_error("state: must be a dict");
  const py::dict d = py::reinterpret_borrow<py::dict>(obj);
  std::vector<std::string> allowed{"steps", "seeded", "config"}, optional;
  for (const Field<State, Scalar>& f : fields) {
    allowed.push_back(f.path);
    if (f.optional) optional.push_back(f.path);
  }
  check_keys(d, allowed, "", optional);
  State s{};
  const py::object steps = d["steps"];
  const char* steps_range = "state.steps: must be an integer in [0, 2**64)";
  if (is_bool(steps) || !PyIndex_Check(steps.ptr())) throw py::value_error(steps_range);
  const py::object index = py::reinterpret_steal<py::object>(PyNumber_Index(steps.ptr()));
  if (!index) throw py::error_already_set();
  const unsigned long long n = PyLong_AsUnsignedLongLong(index.ptr());  // negative or >= 2**64: an error
  if (PyErr_Occurred()) {
    PyErr_Clear();
    throw py::value_error(steps_range);
  }
  s.steps = static_cast<std::uint64_t>(n);
  if (!is_bool(d["seeded"])) throw py::value_error("state.seeded: must be a bool");
  s.seeded = d["seeded"].cast<bool>();
  s.config = parse_fingerprint(d["config"]);
  if (expected_config != 0 && s.config != expected_config)  // another configuration's state: say so first
    throw py::value_error("state.config: saved by an object of another configuration or scalar type (this "
                          "object's fingerprint is " + fingerprint_text(expected_config) + ")");
  for (const Field<State, Scalar>& f : fields) {
    if (f.optional && !has_path(d, f.path)) {
      *f.at(s) = Scalar(0);
      continue;
    }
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

/// A `set_state` verdict as a ValueError naming the part (`fingerprint`: the object's).
inline void check_restored(const Validation& v, std::uint64_t fingerprint) {
  if (v.status == Status::config_mismatch)
    throw py::value_error("state.config: saved by an object of another configuration or scalar type (this object's "
                          "fingerprint is " + fingerprint_text(fingerprint) + ")");
  if (!v.ok())
    throw py::value_error(std::string(v.field()) + ": must hold finite values within the state range |v| <= max/4, "
                          "with r >= 0 (" + to_string(v.status) + ")");
}

template <class Impl>
py::dict get_state(const Impl& impl) {
  return to_dict(impl.state(), Binding<Impl>::state(impl));
}

template <class Impl>
void set_state(Impl& impl, const py::dict& d) {
  check_restored(impl.set_state(from_dict(d, Binding<Impl>::state(impl), impl.fingerprint())), impl.fingerprint());
}

}  // namespace detail

/// Bind the front ends `D` (double) and `F` (float) of one method as the class `name`.
template <class D, class F>
py::class_<Dual<D, F>> bind_differentiator(py::module_& m, const char* name, const char* doc) {
  using Self = Dual<D, F>;
  constexpr std::size_t kColumns = std::extent<decltype(Binding<D>::columns)>::value;
  static_assert(kColumns == std::extent<decltype(Binding<F>::columns)>::value, "one column list per method");
  py::class_<Self> cls(m, name, doc);
  Binding<D>::construct(cls);
  cls.def(
         "step",
         [](Self& self, double y) {
           return self.visit([y](auto& d) {
             using Impl = std::decay_t<decltype(d)>;
             const auto e = d.step(static_cast<typename Impl::scalar_type>(y));
             py::tuple out(kColumns + 1);
             for (std::size_t j = 0; j < kColumns; ++j) out[j] = Binding<Impl>::columns[j].get(e);
             out[kColumns] = e.valid;
             return out;
           });
         },
         py::arg("y"), "Consume one sample; returns the columns (see `columns`), then valid.")
      .def(
          "process",
          [](Self& self, py::array_t<double, py::array::c_style | py::array::forcecast> y) {
            return self.visit([&y](auto& d) {
              using Impl = std::decay_t<decltype(d)>;
              using Scalar = typename Impl::scalar_type;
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
                if constexpr (has_process_columns<Impl>::value) {
                  Binding<Impl>::process_columns(d, py_in, static_cast<std::size_t>(n), pt, p.data(), pv);
                } else {
                  for (py::ssize_t i = 0; i < n; ++i) {
                    const auto e = d.step(static_cast<Scalar>(py_in[i]));
                    pt[i] = static_cast<double>(k0 + static_cast<std::uint64_t>(i) + 1u) * h;
                    for (std::size_t j = 0; j < kColumns; ++j) p[j][i] = Binding<Impl>::columns[j].get(e);
                    pv[i] = e.valid;
                  }
                }
              }
              py::tuple out(kColumns + 2);
              out[0] = t;
              for (std::size_t j = 0; j < kColumns; ++j) out[j + 1] = cols[j];
              out[kColumns + 1] = valid;
              return out;
            });
          },
          py::arg("y"),
          "Run the loop over a 1-D float64 array in C++ (GIL released); returns the arrays "
          "(t, the columns, valid).")
      .def(
          "reset", [](Self& self) { self.visit([](auto& d) { d.reset(); }); },
          "Back to the initial state (not seeded, step 0).")
      .def(
          "reset_to",
          [](Self& self, double y0) {
            self.visit([y0](auto& d) { d.reset(static_cast<typename std::decay_t<decltype(d)>::scalar_type>(y0)); });
          },
          py::arg("y0"), "Reset and seed from y0 as the first finite sample would (no start-up transient).")
      .def_property_readonly("steps",
                             [](const Self& self) { return self.visit([](const auto& d) { return d.steps(); }); })
      .def_property_readonly("seeded",
                             [](const Self& self) { return self.visit([](const auto& d) { return d.seeded(); }); })
      .def_property_readonly(
          "dtype",
          [](const Self& self) {
            return self.visit(
                [](const auto& d) { return py::dtype::of<typename std::decay_t<decltype(d)>::scalar_type>(); });
          },
          "The scalar of the C++ object: float64 or float32.")
      .def_property_readonly(
          "sizeof", [](const Self& self) { return self.visit([](const auto& d) { return sizeof(d); }); },
          "Bytes of the C++ object (of its scalar).")
      .def(
          "get_state",
          [](const Self& self) { return self.visit([](const auto& d) { return detail::get_state(d); }); },
          "The whole internal state as a dict (the reference's layout).")
      .def(
          "set_state",
          [](Self& self, const py::dict& state) { self.visit([&state](auto& d) { detail::set_state(d, state); }); },
          py::arg("state"),
          "Restore a state from get_state(); raises ValueError naming the key and changes nothing when invalid.")
      .def_property_readonly_static("columns", [](const py::object&) {
        py::tuple names(kColumns);
        for (std::size_t j = 0; j < kColumns; ++j) names[j] = Binding<D>::columns[j].name;
        return names;
      });
  return cls;
}

}  // namespace sidiff::python
