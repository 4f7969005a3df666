// SPDX-License-Identifier: MIT
// Bindings of the run-time instruction-set dispatch (include/sidiff/simd.hpp):
// which variant of the kernels `Cascade.process` and `Bank.process` run, and
// the benchmark's C++ loops (bench/bench.py times them beside `process`, in
// the same process, alternately).
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <time.h>

#include <sidiff/simd.hpp>
#include <string>
#include <vector>

#include "bindings.hpp"

namespace py = pybind11;

namespace sidiff::python {

namespace {

std::string allowed_variants() {
  std::string s = "auto";
  for (int i = 0; i < simd::kVariants; ++i) s += std::string(", ") + simd::name(static_cast<simd::Variant>(i));
  return s;
}

py::tuple supported_variants() {
  py::list names;
  for (int i = 0; i < simd::kVariants; ++i)
    if (simd::supported(static_cast<simd::Variant>(i))) names.append(simd::name(static_cast<simd::Variant>(i)));
  return py::tuple(names);
}

double thread_cpu_ns() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) * 1e9 + static_cast<double>(ts.tv_nsec);
}

// The C++ side of the benchmark's Python/C++ ratio, on the thread's CPU clock
// (as bench.py times `process`): a Cascade<double> of `config`, reset, then
// - columns: the loop of `Cascade.process` without Python around it: the
//   twelve arrays (t, the ten values, valid) allocated as NumPy arrays, as the
//   binding allocates them (NumPy's allocator, its huge-page advice for large
//   arrays, the first-touch page faults), then the dispatched kernel writing
//   them with the GIL released;
// - otherwise: the dispatched process into a block of 256 estimates (the cost
//   of the cascade alone).
// Returns ns per sample; the arrays are freed after the clock stops.
double bench_loop(const Config& config, py::array_t<double, py::array::c_style | py::array::forcecast> y,
                  bool columns) {
  if (y.ndim() != 1) throw py::value_error("y: must be 1-D");
  Cascade<double> c;
  if (!c.configure(config).ok()) throw py::value_error("config: invalid");
  const std::size_t n = static_cast<std::size_t>(y.shape(0));
  if (n == 0) throw py::value_error("y: empty");
  const double* in = y.data();
  const py::ssize_t len = static_cast<py::ssize_t>(n);
  c.reset();
  if (columns) {
    std::vector<py::array_t<double>> cols;
    cols.reserve(11);
    const double t0 = thread_cpu_ns();
    for (int j = 0; j < 11; ++j) cols.emplace_back(len);
    py::array_t<bool> valid(len);
    simd::Columns out;
    out.t = cols[0].mutable_data();
    for (std::size_t j = 0; j < 10; ++j) out.values[j] = cols[j + 1].mutable_data();
    out.valid = valid.mutable_data();
    {
      py::gil_scoped_release release;
      simd::process_columns(c, in, n, out);
    }
    const double elapsed = thread_cpu_ns() - t0;
    return elapsed / static_cast<double>(n);
  }
  double elapsed = 0.0;
  {
    py::gil_scoped_release release;
    constexpr std::size_t kBlock = 256;
    Estimate<double> block[kBlock];
    double acc = 0.0;
    const double t0 = thread_cpu_ns();
    for (std::size_t i = 0; i < n; i += kBlock) {
      const std::size_t m = n - i < kBlock ? n - i : kBlock;
      simd::process(c, in + i, m, block);
      acc += block[m - 1].z2_b;
    }
    elapsed = thread_cpu_ns() - t0;
    if (acc == 12345.678) elapsed += 1.0;  // keeps the loop's results alive
  }
  return elapsed / static_cast<double>(n);
}

}  // namespace

void bind_simd(py::module_& m) {
  m.def(
      "simd_variant", [] { return std::string(simd::name(simd::active())); },
      "The instruction-set variant of the kernels `Cascade.process` and `Bank.process` run: sse2, avx2 or avx512 "
      "(the widest the CPU supports unless SIDIFF_SIMD or set_simd_variant chose another).");
  m.def("simd_variants", &supported_variants,
        "The variants this CPU and this build support, narrowest first (set_simd_variant accepts them).");
  m.def(
      "set_simd_variant",
      [](const std::string& name) {
        simd::Variant v{};
        if (name == "auto") {
          v = simd::best();
        } else if (!simd::parse(name.c_str(), v)) {
          throw py::value_error("simd variant: unknown '" + name + "'; allowed: " + allowed_variants());
        }
        if (!simd::select(v)) {
          std::string have;
          for (py::handle h : supported_variants()) have += (have.empty() ? "" : ", ") + std::string(py::str(h));
          throw py::value_error("simd variant: '" + name + "' is not supported here (" +
                                simd::why_unsupported(v) + "); supported: " + have);
        }
        return std::string(simd::name(simd::active()));
      },
      py::arg("name"),
      "Use the variant `name` (or 'auto': the widest supported) from now on, for every object; returns it. "
      "ValueError for an unknown name or a variant not supported here (not built, excluded by SIDIFF_SIMD_LIMIT or lacking in the CPU; nothing changes).");
  m.def("_bench_loop", &bench_loop, py::arg("config"), py::arg("y"), py::arg("columns"),
        "Benchmark only (bench/bench.py): ns/sample of the C++ loop over y on the thread's CPU clock.");
}

}  // namespace sidiff::python
