// SPDX-License-Identifier: MIT
// Bindings of the Butterworth design and SOS filtering, for tests against SciPy.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <sidiff/butterworth.hpp>
#include <sidiff/config.hpp>
#include <stdexcept>

#include "bindings.hpp"

namespace py = pybind11;

namespace sidiff::python {

namespace {

py::array_t<double> design_array(const SosDesign& d) {
  py::array_t<double> out({d.sections, 6});
  auto w = out.mutable_unchecked<2>();
  for (py::ssize_t s = 0; s < d.sections; ++s)
    for (py::ssize_t j = 0; j < 6; ++j) w(s, j) = d.sos[static_cast<std::size_t>(s)][static_cast<std::size_t>(j)];
  return out;
}

SosDesign checked_design(int order, double cutoff_hz, double fs_hz, const std::string& btype) {
  if (order < 1 || order > kMaxHpOrder) throw py::value_error("order: must be in {1, ..., 8}");
  if (!(fs_hz > 0.0) || !(cutoff_hz > 0.0 && cutoff_hz < fs_hz / 2.0))
    throw py::value_error("cutoff_hz: must be in (0, fs_hz/2)");
  if (btype != "lowpass" && btype != "highpass") throw py::value_error("btype: must be 'lowpass' or 'highpass'");
  return butterworth(order, cutoff_hz, fs_hz, btype == "highpass" ? FilterType::highpass : FilterType::lowpass);
}

template <class Scalar>
py::array_t<double> sosfilt(int order, double cutoff_hz, double fs_hz, const std::string& btype,
                            py::array_t<double, py::array::c_style | py::array::forcecast> x, bool steady) {
  SosFilter<Scalar> f(checked_design(order, cutoff_hz, fs_hz, btype));
  const auto in = x.unchecked<1>();
  py::array_t<double> out(in.shape(0));
  auto w = out.mutable_unchecked<1>();
  if (steady && in.shape(0) > 0) f.set_steady_state(static_cast<Scalar>(in(0)));
  {
    py::gil_scoped_release release;
    for (py::ssize_t i = 0; i < in.shape(0); ++i) w(i) = static_cast<double>(f.step(static_cast<Scalar>(in(i))));
  }
  return out;
}

}  // namespace

void bind_filters(py::module_& m) {
  m.def(
      "butterworth",
      [](int order, double cutoff_hz, double fs_hz, const std::string& btype) {
        return design_array(checked_design(order, cutoff_hz, fs_hz, btype));
      },
      py::arg("order"), py::arg("cutoff_hz"), py::arg("fs_hz"), py::arg("btype") = "highpass",
      "Butterworth design of the C++ library as an (n_sections, 6) SOS array, SciPy's layout.");
  m.def(
      "butterworth_steady_state",
      [](int order, double cutoff_hz, double fs_hz, const std::string& btype) {
        SosFilter<double> f(checked_design(order, cutoff_hz, fs_hz, btype));
        py::array_t<double> out({f.sections(), 2});
        auto w = out.mutable_unchecked<2>();
        for (int s = 0; s < f.sections(); ++s)
          for (int j = 0; j < 2; ++j) w(s, j) = f.unit_steady_state()(s, j);
        return out;
      },
      py::arg("order"), py::arg("cutoff_hz"), py::arg("fs_hz"), py::arg("btype") = "highpass",
      "Steady state of a unit constant input (as scipy.signal.sosfilt_zi).");
  m.def("sosfilt", &sosfilt<double>, py::arg("order"), py::arg("cutoff_hz"), py::arg("fs_hz"), py::arg("btype"),
        py::arg("x"), py::arg("steady_state") = false,
        "Filter x with the C++ design and SosFilter<double> (steady state of x[0] if asked).");
  m.def("sosfilt_float", &sosfilt<float>, py::arg("order"), py::arg("cutoff_hz"), py::arg("fs_hz"), py::arg("btype"),
        py::arg("x"), py::arg("steady_state") = false, "As sosfilt, with SosFilter<float>.");
}

}  // namespace sidiff::python
