// Bindings of the baseline differentiators (include/sidiff/baselines/).
#include <pybind11/pybind11.h>

#include "bindings.hpp"

namespace py = pybind11;

namespace sidiff::python {

void bind_baselines(py::module_& m) { (void)m; }

}  // namespace sidiff::python
