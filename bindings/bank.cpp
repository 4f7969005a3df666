// Bindings of the multi-channel bank (include/sidiff/bank.hpp): Bank<float, 16>
// and Bank<double, 8>, the widths of the performance targets; the Python
// wrapper splits and pads any channel count into banks of these widths.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <sidiff/bank.hpp>
#include <string>
#include <vector>

#include "bindings.hpp"
#include "cascade_state.hpp"
#include "differentiator.hpp"

namespace py = pybind11;

namespace sidiff::python {

namespace {

template <class Scalar, int W>
void bind_width(py::module_& m, const char* name) {
  using B = Bank<Scalar, W>;
  py::class_<B>(m, name, "Bank of identical cascades over SIMD lanes (include/sidiff/bank.hpp).")
      .def(py::init<const Config&>(), py::arg("config"))
      .def_property_readonly_static("channels", [](const py::object&) { return W; })
      .def_property_readonly_static("sizeof", [](const py::object&) { return sizeof(B); })
      .def_property_readonly("steps", &B::steps)
      .def("reset", py::overload_cast<>(&B::reset), "Back to the initial state (spec §5).")
      .def(
          "reset_to",
          [](B& bank, py::array_t<double, py::array::c_style | py::array::forcecast> y0) {
            if (y0.ndim() != 1 || y0.shape(0) != W) throw py::value_error("y0: must have shape (" + std::to_string(W) + ",)");
            typename B::Array a;
            for (int c = 0; c < W; ++c) a(c) = static_cast<Scalar>(y0.data()[c]);
            bank.reset(a);
          },
          py::arg("y0"), "Reset, then seed each channel whose y0 is finite (no start-up transient).")
      .def(
          "get_state",
          [](const B& bank) {
            const auto fields = cascade_state_fields<Scalar>(hp_sections(bank.config().a), hp_sections(bank.config().b));
            const BankState<Scalar, W> s = bank.state();
            py::list out;
            for (const CascadeState<Scalar>& c : s.channel) out.append(detail::to_dict(c, fields));
            return out;
          },
          "The state of every channel: a list of dicts in the layout of Cascade.get_state().")
      .def(
          "set_state",
          [](B& bank, const py::sequence& states) {
            if (static_cast<int>(py::len(states)) != W)
              throw py::value_error("state: must be a list of " + std::to_string(W) + " channel states");
            const auto fields = cascade_state_fields<Scalar>(hp_sections(bank.config().a), hp_sections(bank.config().b));
            BankState<Scalar, W> s;
            for (int c = 0; c < W; ++c)
              s.channel[static_cast<std::size_t>(c)] = detail::from_dict(states[static_cast<std::size_t>(c)], fields);
            detail::check_restored(bank.set_state(s));
          },
          py::arg("state"), "Restore the states from get_state(); ValueError naming the part and no change when invalid.")
      .def(
          "process",
          [](B& bank, py::array_t<double, py::array::c_style | py::array::forcecast> y) {
            if (y.ndim() != 2 || y.shape(1) != W)
              throw py::value_error("y: must have shape (n, " + std::to_string(W) + ")");
            const py::ssize_t n = y.shape(0);
            std::vector<py::array_t<double>> cols;
            for (int j = 0; j < 10; ++j) cols.emplace_back(std::vector<py::ssize_t>{n, W});
            py::array_t<bool> valid({n, static_cast<py::ssize_t>(W)});
            double* p[10];
            for (int j = 0; j < 10; ++j) p[j] = cols[static_cast<std::size_t>(j)].mutable_data();
            bool* pv = valid.mutable_data();
            const double* in = y.data();
            {
              py::gil_scoped_release release;
              typename B::Array a;
              for (py::ssize_t k = 0; k < n; ++k) {
                for (int c = 0; c < W; ++c) a(c) = static_cast<Scalar>(in[k * W + c]);
                const auto e = bank.step(a);
                const typename B::Array* src[10] = {&e.z1_a,    &e.z2_a, &e.z1_b, &e.z2_b, &e.theta_a,
                                                    &e.theta_b, &e.r_a,  &e.r_b,  &e.hp_a, &e.hp_b};
                for (int j = 0; j < 10; ++j)
                  for (int c = 0; c < W; ++c) p[j][k * W + c] = static_cast<double>((*src[j])(c));
                for (int c = 0; c < W; ++c) pv[k * W + c] = e.valid(c);
              }
            }
            py::tuple out(11);
            for (int j = 0; j < 10; ++j) out[static_cast<std::size_t>(j)] = cols[static_cast<std::size_t>(j)];
            out[10] = valid;
            return out;
          },
          py::arg("y"),
          "Run the bank over an (n, channels) array in C++ (GIL released); returns the columns "
          "(z1_a, z2_a, z1_b, z2_b, theta_a, theta_b, r_a, r_b, hp_a, hp_b, valid), each (n, channels).");
}

}  // namespace

void bind_bank(py::module_& m) {
  bind_width<float, 16>(m, "BankF16");
  bind_width<double, 8>(m, "BankD8");
}

}  // namespace sidiff::python
