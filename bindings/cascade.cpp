// Bindings of Cascade<double> and Cascade<float>: step, reset, state get/set
// and a batch `process` that loops in C++ with the GIL released.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cmath>
#include <sidiff/cascade.hpp>
#include <string>

#include "bindings.hpp"

namespace py = pybind11;

namespace sidiff::python {

namespace {

template <class Scalar>
py::dict stage_state_dict(const StageState<Scalar>& s, int sections) {
  py::list hp;
  for (int i = 0; i < 2 * sections; ++i) hp.append(static_cast<double>(s.hp[static_cast<std::size_t>(i)]));
  py::dict d;
  d["z1"] = static_cast<double>(s.z1);
  d["z2"] = static_cast<double>(s.z2);
  d["r"] = static_cast<double>(s.r);
  d["hp"] = hp;
  return d;
}

double number(const py::handle& h, const std::string& key) {
  try {
    return h.cast<double>();
  } catch (const py::cast_error&) {
    throw py::value_error("state." + key + ": must be a number");
  }
}

template <class Scalar>
StageState<Scalar> stage_state_from(const py::handle& obj, const std::string& name, int sections) {
  if (!py::isinstance<py::dict>(obj)) throw py::value_error("state." + name + ": must be a dict");
  const py::dict d = py::reinterpret_borrow<py::dict>(obj);
  StageState<Scalar> s;
  for (const char* key : {"z1", "z2", "r", "hp"})
    if (!d.contains(key)) throw py::value_error("state." + name + "." + key + ": missing");
  s.z1 = static_cast<Scalar>(number(d["z1"], name + ".z1"));
  s.z2 = static_cast<Scalar>(number(d["z2"], name + ".z2"));
  s.r = static_cast<Scalar>(number(d["r"], name + ".r"));
  const py::sequence hp = d["hp"].cast<py::sequence>();
  if (static_cast<int>(py::len(hp)) != 2 * sections)
    throw py::value_error("state." + name + ".hp: must hold " + std::to_string(2 * sections) + " values");
  for (int i = 0; i < 2 * sections; ++i)
    s.hp[static_cast<std::size_t>(i)] = static_cast<Scalar>(number(hp[static_cast<std::size_t>(i)], name + ".hp"));
  return s;
}

template <class Scalar>
py::tuple estimate_tuple(const Estimate<Scalar>& e) {
  auto d = [](Scalar v) { return static_cast<double>(v); };
  return py::make_tuple(d(e.z1_a), d(e.z2_a), d(e.z1_b), d(e.z2_b), d(e.theta_a), d(e.theta_b), d(e.r_a), d(e.r_b),
                        d(e.hp_a), d(e.hp_b), e.valid);
}

template <class Scalar>
void bind_one(py::module_& m, const char* name) {
  using C = Cascade<Scalar>;
  py::class_<C>(m, name,
                "The θ-projector cascade (Section III.C, Fig. 2; eq. (7), (9), (10)).\n\n"
                "Constructed from a validated Config (raises ValueError naming the field otherwise).")
      .def(py::init<const Config&>(), py::arg("config"))
      .def(
          "step", [](C& c, double y) { return estimate_tuple(c.step(static_cast<Scalar>(y))); }, py::arg("y"),
          "Consume one sample; returns (z1_a, z2_a, z1_b, z2_b, theta_a, theta_b, r_a, r_b, hp_a, hp_b, valid).")
      .def(
          "process",
          [](C& c, py::array_t<double, py::array::c_style | py::array::forcecast> y) {
            const auto in = y.template unchecked<1>();
            const py::ssize_t n = in.shape(0);
            const double h = c.config().h_s;
            const std::uint64_t k0 = c.steps();
            py::array_t<double> t(n), z1a(n), z2a(n), z1b(n), z2b(n), tha(n), thb(n), ra(n), rb(n), hpa(n), hpb(n);
            py::array_t<bool> valid(n);
            double* pt = t.mutable_data();
            double* p[10] = {z1a.mutable_data(), z2a.mutable_data(), z1b.mutable_data(), z2b.mutable_data(),
                             tha.mutable_data(), thb.mutable_data(), ra.mutable_data(),  rb.mutable_data(),
                             hpa.mutable_data(), hpb.mutable_data()};
            bool* pv = valid.mutable_data();
            const double* py_in = in.data(0);
            {
              py::gil_scoped_release release;
              for (py::ssize_t i = 0; i < n; ++i) {
                const Estimate<Scalar> e = c.step(static_cast<Scalar>(py_in[i]));
                pt[i] = static_cast<double>(k0 + static_cast<std::uint64_t>(i) + 1u) * h;
                p[0][i] = static_cast<double>(e.z1_a);
                p[1][i] = static_cast<double>(e.z2_a);
                p[2][i] = static_cast<double>(e.z1_b);
                p[3][i] = static_cast<double>(e.z2_b);
                p[4][i] = static_cast<double>(e.theta_a);
                p[5][i] = static_cast<double>(e.theta_b);
                p[6][i] = static_cast<double>(e.r_a);
                p[7][i] = static_cast<double>(e.r_b);
                p[8][i] = static_cast<double>(e.hp_a);
                p[9][i] = static_cast<double>(e.hp_b);
                pv[i] = e.valid;
              }
            }
            return py::make_tuple(t, z1a, z2a, z1b, z2b, tha, thb, ra, rb, hpa, hpb, valid);
          },
          py::arg("y"),
          "Run the whole loop over a 1-D float64 array in C++ (GIL released); returns the columns "
          "(t, z1_a, z2_a, z1_b, z2_b, theta_a, theta_b, r_a, r_b, hp_a, hp_b, valid).")
      .def("reset", py::overload_cast<>(&C::reset), "Back to the initial state (spec §5).")
      .def(
          "reset_to", [](C& c, double y0) { c.reset(static_cast<Scalar>(y0)); }, py::arg("y0"),
          "Reset and seed stage a from y0 (no start-up transient).")
      .def_property_readonly("steps", &C::steps)
      .def_property_readonly("seeded", &C::seeded)
      .def_property_readonly("config", &C::config)
      .def_property_readonly("hp_sections_a", &C::hp_sections_a)
      .def_property_readonly("hp_sections_b", &C::hp_sections_b)
      .def(
          "get_state",
          [](const C& c) {
            const CascadeState<Scalar> s = c.state();
            py::dict d;
            d["steps"] = s.steps;
            d["seeded"] = s.seeded;
            d["a"] = stage_state_dict(s.a, c.hp_sections_a());
            d["b"] = stage_state_dict(s.b, c.hp_sections_b());
            return d;
          },
          "The whole internal state as a dict (same layout as the NumPy reference).")
      .def(
          "set_state",
          [](C& c, const py::dict& d) {
            for (const char* key : {"steps", "seeded", "a", "b"})
              if (!d.contains(key)) throw py::value_error(std::string("state.") + key + ": missing");
            CascadeState<Scalar> s;
            s.a = stage_state_from<Scalar>(d["a"], "a", c.hp_sections_a());
            s.b = stage_state_from<Scalar>(d["b"], "b", c.hp_sections_b());
            const long long steps = d["steps"].cast<long long>();
            if (steps < 0) throw py::value_error("state.steps: must be >= 0");
            s.steps = static_cast<std::uint64_t>(steps);
            s.seeded = d["seeded"].cast<bool>();
            const Validation v = c.set_state(s);
            if (!v.ok()) throw py::value_error(std::string(v.field()) + ": must hold " + v.range());
          },
          py::arg("state"), "Restore a state from get_state(); raises ValueError and changes nothing when invalid.")
      .def_property_readonly_static("sizeof", [](const py::object&) { return sizeof(C); });
}

}  // namespace

void bind_cascade(py::module_& m) {
  bind_one<double>(m, "CascadeD");
  bind_one<float>(m, "CascadeF");
}

}  // namespace sidiff::python
