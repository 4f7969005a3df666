// SPDX-License-Identifier: MIT
// Bindings of the multi-channel bank (include/sidiff/bank.hpp): one class,
// Bank(config, dtype), holding Bank<double, 8> or Bank<float, 16> (the widths
// of the performance targets); the Python wrapper splits and pads any channel
// count into banks of these widths.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <sidiff/bank.hpp>
#include <sidiff/simd.hpp>
#include <limits>
#include <string>
#include <type_traits>
#include <vector>

#include "bindings.hpp"
#include "cascade_state.hpp"
#include "differentiator.hpp"

namespace py = pybind11;

namespace sidiff::python {

namespace {

using BankD8 = Bank<double, 8>;
using BankF16 = Bank<float, 16>;
using Self = Dual<BankD8, BankF16>;

template <class B>
using ScalarOf = typename std::decay_t<B>::scalar_type;
template <class B>
constexpr int width_of = std::decay_t<B>::channels;

template <class B>
auto state_fields(const B& bank) {
  using Scalar = ScalarOf<B>;
  return cascade_state_fields<Scalar>(hp_sections(bank.config().a), hp_sections(bank.config().b));
}

template <class B>
py::tuple run(B& bank, py::array_t<double, py::array::c_style | py::array::forcecast>& y) {
  constexpr int W = width_of<B>;
  if (y.ndim() != 2 || y.shape(1) != W) throw py::value_error("y: must have shape (n, " + std::to_string(W) + ")");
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
    simd::Columns columns;  // the dispatched kernel (include/sidiff/simd.hpp): bank.step on each row
    for (std::size_t j = 0; j < columns.values.size(); ++j) columns.values[j] = p[j];
    columns.valid = pv;
    simd::process_columns(bank, in, static_cast<std::size_t>(n), columns);
  }
  py::tuple out(11);
  for (int j = 0; j < 10; ++j) out[static_cast<std::size_t>(j)] = cols[static_cast<std::size_t>(j)];
  out[10] = valid;
  return out;
}

// ValueError when `channels` (a Python int) is outside [1, kMaxChannels] for banks of B
// (channels_error's message; an int beyond long long is shown as Python prints it).
template <class B>
void check_channels(const py::object& channels) {
  if (!py::isinstance<py::int_>(channels) || py::isinstance<py::bool_>(channels))
    throw py::value_error("channels: must be an integer, got " + std::string(py::repr(channels)));
  int overflow = 0;
  long long n = PyLong_AsLongLongAndOverflow(channels.ptr(), &overflow);
  if (overflow != 0) n = overflow > 0 ? std::numeric_limits<long long>::max() : std::numeric_limits<long long>::min();
  std::string err = channels_error<ScalarOf<B>, width_of<B>>(n);
  if (err.empty()) return;
  if (overflow != 0) {  // the number as given, not the clamped one
    const std::string got = "got " + std::to_string(n);
    err.replace(err.find(got), got.size(), "got " + std::string(py::str(channels)));
  }
  throw py::value_error(err);
}

// set_state's errors; channels of different step counts say which (state.steps).
template <class B, class State>
void check_bank_restored(const Validation& v, const State& st, std::uint64_t fingerprint) {
  if (v.status == Status::steps_mismatch)
    for (const auto& cs : st.channel)
      if (cs.steps != st.channel[0].steps)
        throw py::value_error("state.steps: channels' step counts differ (" + std::to_string(st.channel[0].steps) +
                              " and " + std::to_string(cs.steps) + ")");
  detail::check_restored(v, fingerprint);
}

}  // namespace

void bind_bank(py::module_& m) {
  py::class_<Self>(m, "Bank",
                   "Bank of identical cascades over SIMD lanes (include/sidiff/bank.hpp): Bank<double, 8> "
                   "(dtype float64) or Bank<float, 16> (float32).")
      .def(py::init([](const Config& config, const py::object& dtype, const py::object& channels) {
             return make_dual<Self>(dtype, [&config, &channels](auto& bank) {
               if (!channels.is_none()) check_channels<std::decay_t<decltype(bank)>>(channels);
               const Validation v = bank.configure(config);
               if (!v.ok()) raise_config_error(v);
             });
           }),
           py::arg("config"), dtype_arg(), py::arg("channels") = py::none(),
           "Load the configuration (validated for the scalar of dtype). `channels`, when given, is the "
           "channel count this bank is the first of (sidiff.Bank): ValueError saying the bound and the "
           "memory the request would take when it is outside [1, kMaxChannels] (include/sidiff/bank.hpp).")
      .def_property_readonly(
          "channels", [](const Self& s) { return s.visit([](const auto& b) { return width_of<decltype(b)>; }); },
          "Lanes of the bank: 8 (float64) or 16 (float32).")
      .def_property_readonly(
          "dtype",
          [](const Self& s) {
            return s.visit([](const auto& b) { return py::dtype::of<ScalarOf<decltype(b)>>(); });
          },
          "The scalar of the C++ object: float64 or float32.")
      .def_property_readonly(
          "sizeof", [](const Self& s) { return s.visit([](const auto& b) { return sizeof(b); }); },
          "Bytes of the C++ object.")
      .def_property_readonly("steps", [](const Self& s) { return s.visit([](const auto& b) { return b.steps(); }); })
      .def(
          "reset", [](Self& s) { s.visit([](auto& b) { b.reset(); }); }, "Back to the initial state (spec §5).")
      .def(
          "reset_to",
          [](Self& s, py::array_t<double, py::array::c_style | py::array::forcecast> y0) {
            s.visit([&y0](auto& bank) {
              using B = std::decay_t<decltype(bank)>;
              constexpr int W = width_of<B>;
              if (y0.ndim() != 1 || y0.shape(0) != W)
                throw py::value_error("y0: must have shape (" + std::to_string(W) + ",)");
              typename B::Array a;
              for (int c = 0; c < W; ++c) a(c) = static_cast<ScalarOf<B>>(y0.data()[c]);
              bank.reset(a);
            });
          },
          py::arg("y0"), "Reset, then seed each channel whose y0 is finite (no start-up transient).")
      .def(
          "get_state",
          [](const Self& s) {
            return s.visit([](const auto& bank) {
              const auto fields = state_fields(bank);
              const auto state = bank.state();
              py::list out;
              for (const auto& c : state.channel) out.append(detail::to_dict(c, fields));
              return out;
            });
          },
          "The state of every channel: a list of dicts in the layout of Cascade.get_state().")
      .def(
          "set_state",
          [](Self& s, const py::sequence& states) {
            s.visit([&states](auto& bank) {
              using B = std::decay_t<decltype(bank)>;
              constexpr int W = width_of<B>;
              if (static_cast<int>(py::len(states)) != W)
                throw py::value_error("state: must be a list of " + std::to_string(W) + " channel states");
              const auto fields = state_fields(bank);
              BankState<ScalarOf<B>, W> st;
              for (int c = 0; c < W; ++c)
                st.channel[static_cast<std::size_t>(c)] =
                    detail::from_dict(states[static_cast<std::size_t>(c)], fields, bank.fingerprint());
              check_bank_restored<B>(bank.set_state(st), st, bank.fingerprint());
            });
          },
          py::arg("state"), "Restore the states from get_state(); ValueError naming the part and no change when invalid.")
      .def(
          "process",
          [](Self& s, py::array_t<double, py::array::c_style | py::array::forcecast> y) {
            return s.visit([&y](auto& bank) { return run(bank, y); });
          },
          py::arg("y"),
          "Run the bank over an (n, channels) array in C++ (GIL released); returns the columns "
          "(z1_a, z2_a, z1_b, z2_b, theta_a, theta_b, r_a, r_b, hp_a, hp_b, valid), each (n, channels).");
}

}  // namespace sidiff::python
