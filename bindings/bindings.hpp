// SPDX-License-Identifier: MIT
// sidiff._core: one binding function per exposed concept.
#pragma once

#include <pybind11/pybind11.h>

namespace sidiff::python {

void bind_config(pybind11::module_& m);
void bind_cascade(pybind11::module_& m);
void bind_filters(pybind11::module_& m);  // test-only module sidiff_testing
void bind_baselines(pybind11::module_& m);
void bind_bank(pybind11::module_& m);
void bind_simd(pybind11::module_& m);  // run-time instruction-set dispatch (include/sidiff/simd.hpp)

}  // namespace sidiff::python
