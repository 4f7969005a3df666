// SPDX-License-Identifier: MIT
// sidiff._core: the C++ library bound with pybind11. The Python package
// (python/sidiff) wraps it; use `sidiff.Cascade` rather than this module.
#include "bindings.hpp"
#include "differentiator.hpp"

#include <sidiff/methods.hpp>
#include <sidiff/sidiff.hpp>
#include <sidiff/version.hpp>

PYBIND11_MODULE(_core, m) {
  m.doc() = "C++ core of sidiff: the θ-projector cascade of Michel et al. (eq. (7), (9), (10)).";
  m.attr("version") = pybind11::str(SIDIFF_VERSION_STRING);  // generated from project(VERSION)
#ifdef SIDIFF_NUMPY_BUILT
  m.attr("numpy_built") = pybind11::str(SIDIFF_NUMPY_BUILT);  // the NumPy of the build (CMakeLists.txt)
#else
  m.attr("numpy_built") = pybind11::str("");
#endif
  pybind11::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const sidiff::ConfigError& e) {
      sidiff::python::set_config_error(e.validation);  // sidiff.config.ConfigError, with .field
    }
  });
  m.def(
      "methods",
      [] {
        pybind11::list out;
        for (int i = 0; i < sidiff::kMethodCount; ++i) out.append(sidiff::to_string(static_cast<sidiff::Method>(i)));
        return out;
      },
      "The identifiers of every method of the registry (include/sidiff/methods.hpp), in its order.");
  sidiff::python::bind_config(m);
  sidiff::python::bind_cascade(m);
  sidiff::python::bind_baselines(m);
  sidiff::python::bind_bank(m);
  sidiff::python::bind_simd(m);
}
