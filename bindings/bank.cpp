// Bindings of the multi-channel bank (include/sidiff/bank.hpp).
#include <pybind11/pybind11.h>

#include "bindings.hpp"

namespace py = pybind11;

namespace sidiff::python {

void bind_bank(py::module_& m) { (void)m; }

}  // namespace sidiff::python
