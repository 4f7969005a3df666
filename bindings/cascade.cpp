// SPDX-License-Identifier: MIT
// Bindings of Cascade<double> and Cascade<float> as one class, Cascade(config,
// dtype): the shared front-end template (differentiator.hpp) with the
// cascade's columns, state layout and construction from a Config; its
// `process` runs the kernel of the CPU's instruction set (include/sidiff/simd.hpp).
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <array>
#include <cstddef>
#include <memory>
#include <sidiff/cascade.hpp>
#include <sidiff/simd.hpp>

#include "bindings.hpp"
#include "cascade_state.hpp"
#include "differentiator.hpp"

namespace sidiff::python {

template <class Scalar>
struct Binding<Cascade<Scalar>> {
  using C = Cascade<Scalar>;
  using E = Estimate<Scalar>;
  static constexpr Column<E> columns[] = {
      column<E, &E::z1_a>("z1_a"),       column<E, &E::z2_a>("z2_a"),       column<E, &E::z1_b>("z1_b"),
      column<E, &E::z2_b>("z2_b"),       column<E, &E::theta_a>("theta_a"), column<E, &E::theta_b>("theta_b"),
      column<E, &E::r_a>("r_a"),         column<E, &E::r_b>("r_b"),         column<E, &E::hp_a>("hp_a"),
      column<E, &E::hp_b>("hp_b"),
  };

  /// `process`'s loop: the dispatched kernel (include/sidiff/simd.hpp), the columns in the order above.
  static void process_columns(C& c, const double* y, std::size_t n, double* t, double* const* cols,
                              bool* valid) noexcept {
    simd::Columns out;
    out.t = t;
    for (std::size_t j = 0; j < out.values.size(); ++j) out.values[j] = cols[j];
    out.valid = valid;
    simd::process_columns(c, y, n, out);
  }

  static std::vector<StateField<C>> state(const C& c) {
    return cascade_state_fields<Scalar>(c.hp_sections_a(), c.hp_sections_b());
  }

  template <class Cls>
  static void construct(Cls& cls) {
    using Self = typename Cls::type;
    cls.def(py::init([](const Config& config, const py::object& dtype) {
              return make_dual<Self>(dtype, [&config](auto& c) {
                const Validation v = c.configure(config);
                if (!v.ok()) raise_config_error(v);
              });
            }),
            py::arg("config"), dtype_arg(),
            "Validate for the scalar of dtype (ConfigError naming the field) and load the configuration.")
        .def_property_readonly("config",
                               [](const Self& s) { return s.visit([](const auto& c) { return c.config(); }); })
        .def_property_readonly(
            "hp_sections_a", [](const Self& s) { return s.visit([](const auto& c) { return c.hp_sections_a(); }); })
        .def_property_readonly(
            "hp_sections_b", [](const Self& s) { return s.visit([](const auto& c) { return c.hp_sections_b(); }); });
  }
};

void bind_cascade(py::module_& m) {
  bind_differentiator<Cascade<double>, Cascade<float>>(
      m, "Cascade", "The θ-projector cascade (Section III.C, Fig. 2; eq. (7), (9), (10)), float64 or float32.");
}

}  // namespace sidiff::python
