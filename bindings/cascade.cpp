// Bindings of Cascade<double> and Cascade<float>: the shared front-end
// template (differentiator.hpp) with the cascade's columns, state layout and
// construction from a Config.
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <memory>
#include <sidiff/cascade.hpp>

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

  static std::vector<StateField<C>> state(const C& c) {
    return cascade_state_fields<Scalar>(c.hp_sections_a(), c.hp_sections_b());
  }

  static void construct(py::class_<C>& cls) {
    cls.def(py::init([](const Config& config) {
              auto c = std::make_unique<C>();
              const Validation v = c->configure(config);
              if (!v.ok()) raise_config_error(v);
              return c;
            }),
            py::arg("config"), "Validate (ConfigError naming the field) and load the configuration.")
        .def_property_readonly("config", [](const C& c) { return c.config(); })
        .def_property_readonly("hp_sections_a", &C::hp_sections_a)
        .def_property_readonly("hp_sections_b", &C::hp_sections_b);
  }
};

void bind_cascade(py::module_& m) {
  bind_differentiator<Cascade<double>>(m, "CascadeD",
                                       "The θ-projector cascade (Section III.C, Fig. 2; eq. (7), (9), (10)), double.");
  bind_differentiator<Cascade<float>>(m, "CascadeF", "The θ-projector cascade, float.");
}

}  // namespace sidiff::python
