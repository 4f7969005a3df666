// SPDX-License-Identifier: MIT
// sidiff_testing: bindings that only the test suite uses (the Butterworth
// design and SOS filtering, compared with SciPy by
// tests/python/test_butterworth.py). Built with the tests, never shipped:
// the package's module sidiff._core does not carry them.
#include "bindings.hpp"

PYBIND11_MODULE(sidiff_testing, m) {
  m.doc() = "Test-only bindings of sidiff: Butterworth design and SOS filtering (spec §4).";
  sidiff::python::bind_filters(m);
}
