// SPDX-License-Identifier: MIT
// sidiff_stream: stream samples from stdin through the cascade, write the
// spec §9 CSV on stdout. No Python needed; firmware-like use of the library.
//
//   sidiff_stream --preset paper-adaptive [--set FIELD=VALUE ...] [--float] < in.csv > out.csv
//   sidiff_stream --method NAME [--set h=VALUE] [--set params.NAME=VALUE ...] [--float] < in.csv > out.csv
//   sidiff_stream --version   (prints `sidiff_stream X.Y.Z`, the project's version)
//
// FIELD is a JSON path of spec §9 (h, projector, init, stages.a.alpha,
// stages.b.adaptation.tau, ...); `stages.X.adaptation=null` switches the
// adaptation of a stage off, `stages.X.adaptation=on` on (with the preset's
// or the library's default values). The input has a header and a column `y`,
// or columns `t,y` (t is ignored). Empty fields, nan, inf, -inf are non-finite
// samples (spec §7); the input grammar is that of the Python CLI (docs/spec.md §9).
// Bad arguments or input, or an output that cannot be written: exit status 2
// and one line on stderr.
//
// --method NAME runs a baseline differentiator instead (include/sidiff/baselines/:
// explicit_euler, implicit_euler, levant2, hgo, kalman, lowpass_diff, foaw)
// with its defaults at h (XConfig::defaults(h), h = 0.2 unless `--set h=...`),
// then the `--set params.NAME=VALUE` overrides, and writes the columns
// t,y,position,velocity,acceleration,valid (t = (k+1) h).
//
// The cascade runs the kernel of the CPU's instruction set (include/sidiff/simd.hpp;
// SIDIFF_SIMD=sse2|avx2|avx512 forces one) over the samples already read, in blocks;
// built with SIDIFF_STREAM_INLINE (sidiff_stream_O0) it steps the headers' inline
// cascade instead. Both print the same bytes (tests: determinism, test_simd.py).
#include <sidiff/baselines.hpp>
#include <sidiff/schema.hpp>
#include <sidiff/sidiff.hpp>
#include <sidiff/version.hpp>
#ifndef SIDIFF_STREAM_INLINE
#include <sidiff/simd.hpp>
#endif

#include <array>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <unistd.h>
#include <iostream>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "tool_set.hpp"

namespace {

[[noreturn]] void fail(const std::string& msg) {
  std::fprintf(stderr, "sidiff_stream: error: %s\n", msg.c_str());
  std::exit(2);
}

// What to do before an input error ends the run (set by the block-wise cascade: write the rows of
// the samples read before the bad one, as a sample-by-sample run would have), run once.
void (*g_before_input_error)(void*) = nullptr;
void* g_before_input_error_arg = nullptr;

[[noreturn]] void input_error(const std::string& msg) {
  void (*before)(void*) = g_before_input_error;
  g_before_input_error = nullptr;
  if (before) before(g_before_input_error_arg);
  fail(msg);
}

using sidiff_tools::read_number;

double parse_number(const std::string& text, const std::string& what) {
  double v = 0.0;
  const std::string err = sidiff_tools::number(text, what, v);
  if (!err.empty()) fail(err);
  return v;
}

void check(const std::string& err) {
  if (!err.empty()) fail(err);
}

std::string trim(const std::string& s) {
  std::size_t b = 0, e = s.size();
  while (b < e && (s[b] == ' ' || s[b] == '\t' || s[b] == '\r')) ++b;
  while (e > b && (s[e - 1] == ' ' || s[e - 1] == '\t' || s[e - 1] == '\r')) --e;
  return s.substr(b, e - b);
}

// A sample field: empty, nan, inf, -inf are non-finite samples (spec §9); else `read_number`'s grammar.
double parse_sample(const std::string& field, std::size_t line) {
  const std::string f = trim(field);
  if (f.empty()) return std::nan("");
  double v = 0.0;
  if (!read_number(f, v)) input_error("input line " + std::to_string(line) + ": not a number: '" + f + "'");
  return v;
}

// Every write is checked: a full disk, a closed stdout or a broken pipe is one line and status 2.
void write_all(const std::string& out) {
  if (out.empty()) return;
  if (std::fwrite(out.data(), 1, out.size(), stdout) != out.size())
    fail(std::string("writing the output: ") + std::strerror(errno));
}

void finish_output() {
  if (std::fflush(stdout) != 0 || std::ferror(stdout)) fail(std::string("writing the output: ") + std::strerror(errno));
  if (std::fclose(stdout) != 0) fail(std::string("closing the output: ") + std::strerror(errno));
}

void write_number(std::string& out, double v) {
  char buf[40];
  if (std::isnan(v)) {
    out += "nan";
    return;
  }
  std::snprintf(buf, sizeof buf, "%.17g", v);
  out += buf;
}

// The input, line by line, read from stdin in chunks (memory bounded by one chunk and one line,
// whatever the input's length). Line ends \n, \r\n or \r alone; the final line end adds no line.
class LineReader {
 public:
  bool next(std::string& line) {
    line.clear();
    for (;;) {
      if (pos_ == len_ && !fill()) {  // end of input: a last line without a line end, or none
        const bool last = pending_;
        pending_ = false;
        return last;
      }
      pending_ = true;
      const char* begin = buf_ + pos_;
      const char* end = buf_ + len_;
      const char* stop = begin;
      while (stop < end && *stop != '\n' && *stop != '\r') ++stop;
      line.append(begin, stop);
      pos_ = static_cast<std::size_t>(stop - buf_);
      if (stop == end) continue;  // the line goes on in the next chunk
      ++pos_;
      if (*stop == '\r') {  // \r\n is one line end, also when \n starts the next chunk
        if (pos_ == len_) fill();
        if (pos_ < len_ && buf_[pos_] == '\n') ++pos_;
      }
      pending_ = false;
      return true;
    }
  }

  /// Whether the next line is already in the buffer, whole: next() returns it without reading
  /// (a \r at the buffer's end is not enough, a \n may follow in the next chunk).
  bool line_ready() const {
    for (std::size_t i = pos_; i < len_; ++i)
      if (buf_[i] == '\n' || (buf_[i] == '\r' && i + 1 < len_)) return true;
    return false;
  }

 private:
  // What stdin has now (read(2), not fread: a pipe's rows are used as they arrive).
  bool fill() {
    pos_ = 0;
    for (;;) {
      const ssize_t n = ::read(STDIN_FILENO, buf_, sizeof buf_);
      if (n >= 0) {
        len_ = static_cast<std::size_t>(n);
        return len_ > 0;
      }
      if (errno != EINTR) input_error(std::string("reading the input: ") + std::strerror(errno));
    }
  }

  char buf_[1 << 16];
  std::size_t pos_ = 0, len_ = 0;
  bool pending_ = false;  // `line` holds characters of a line not yet ended
};

// The samples of the input after its header (spec §9), one at a time.
class Samples {
 public:
  Samples(LineReader& lines, bool two_columns) : lines_(lines), two_(two_columns) {}
  bool next(double& y) {
    if (!lines_.next(line_)) return false;
    ++number_;
    if (two_) {
      const std::size_t comma = line_.find(',');
      if (comma == std::string::npos || line_.find(',', comma + 1) != std::string::npos)
        input_error("input line " + std::to_string(number_) + ": expected two fields 't,y'");
      y = parse_sample(line_.substr(comma + 1), number_);
    } else {
      if (line_.find(',') != std::string::npos)
        input_error("input line " + std::to_string(number_) + ": expected one field 'y'");
      y = parse_sample(line_, number_);
    }
    return true;
  }

  /// Whether the next sample's line has been read already (next() will not wait for input).
  bool ready() const { return lines_.line_ready(); }

 private:
  LineReader& lines_;
  bool two_;
  std::string line_;
  std::size_t number_ = 1;  // the header is line 1
};

// Configure the front end `Impl` (the cascade or a baseline) with `config`, step it
// through the samples as they are read and write the CSV as it goes (in blocks of
// 64 KiB): `header`, then per step t = (k+1) h, y_k, the estimate's `columns(e)`
// and valid (1 or 0). An input error ends the run with status 2; rows already
// written stay (none for an input of under about 300 rows).
template <class Impl, class Columns>
void stream(const typename Impl::config_type& config, Samples& y, const char* header, Columns columns) {
  using Scalar = typename Impl::scalar_type;
  Impl diff;
  const sidiff::Validation v = diff.configure(config);
  if (!v.ok()) fail(sidiff_tools::config_error(v));
  std::string out = header;
  double yk = 0.0;
  for (std::size_t k = 0; y.next(yk); ++k) {
    const typename Impl::estimate_type e = diff.step(static_cast<Scalar>(yk));
    write_number(out, static_cast<double>(k + 1) * config.h_s);
    out += ',';
    write_number(out, yk);
    out += ',';
    for (Scalar c : columns(e)) {
      write_number(out, static_cast<double>(c));
      out += ',';
    }
    out += e.valid ? "1\n" : "0\n";
    if (out.size() > (1u << 16)) {
      write_all(out);
      out.clear();
    }
  }
  write_all(out);
  finish_output();
}

constexpr const char* kCascadeHeader = "t,y,z1_a,z2_a,z1_b,z2_b,theta_a,theta_b,r_a,r_b,hp_a,hp_b,valid\n";

#ifdef SIDIFF_STREAM_INLINE
template <class Scalar>
void run(const sidiff::Config& config, Samples& y) {
  stream<sidiff::Cascade<Scalar>>(config, y, kCascadeHeader, [](const sidiff::Estimate<Scalar>& e) {
    return std::array<Scalar, 10>{e.z1_a, e.z2_a, e.z1_b, e.z2_b, e.theta_a, e.theta_b, e.r_a, e.r_b, e.hp_a, e.hp_b};
  });
}
#else
// The cascade through the dispatched kernel, `stream`'s rows: the samples read are processed in
// blocks of up to kBlock, a block ending when the next line is not in the input buffer yet (a
// pipe's rows are not held back waiting for more), then printed and written as `stream` does.
template <class Scalar>
class CascadeBlocks {
 public:
  static constexpr std::size_t kBlock = 1024;

  explicit CascadeBlocks(const sidiff::Config& config) {
    const sidiff::Validation v = diff_.configure(config);
    if (!v.ok()) fail(sidiff_tools::config_error(v));
    cols_.t = t_.data();
    for (std::size_t j = 0; j < cols_.values.size(); ++j) cols_.values[j] = v_[j].data();
    cols_.valid = valid_.data();
  }

  void run(Samples& y) {
    g_before_input_error = [](void* self) { static_cast<CascadeBlocks*>(self)->flush(); };
    g_before_input_error_arg = this;
    double yk = 0.0;
    while (y.next(yk)) {
      y_[m_++] = yk;
      if (m_ == kBlock || !y.ready()) flush();
    }
    flush();
    g_before_input_error = nullptr;
    write_all(out_);
    finish_output();
  }

 private:
  void flush() {
    if (m_ == 0) return;
    sidiff::simd::process_columns(diff_, y_.data(), m_, cols_);
    for (std::size_t i = 0; i < m_; ++i) {
      write_number(out_, t_[i]);
      out_ += ',';
      write_number(out_, y_[i]);
      out_ += ',';
      for (const auto& col : v_) {
        write_number(out_, col[i]);
        out_ += ',';
      }
      out_ += valid_[i] ? "1\n" : "0\n";
      if (out_.size() > (1u << 16)) {
        write_all(out_);
        out_.clear();
      }
    }
    m_ = 0;
  }

  sidiff::Cascade<Scalar> diff_;
  sidiff::simd::Columns cols_;
  std::array<double, kBlock> y_{}, t_{};
  std::array<std::array<double, kBlock>, 10> v_{};
  std::array<bool, kBlock> valid_{};
  std::size_t m_ = 0;
  std::string out_ = kCascadeHeader;
};

template <class Scalar>
void run(const sidiff::Config& config, Samples& y) {
  auto blocks = std::make_unique<CascadeBlocks<Scalar>>(config);  // 100 KB of blocks: on the heap
  blocks->run(y);
}
#endif

// -- baselines (--method) -----------------------------------------------------

using Sets = std::vector<std::pair<std::string, std::string>>;

template <class Impl>
void run_baseline_impl(const typename Impl::config_type& config, Samples& y) {
  using Scalar = typename Impl::scalar_type;
  stream<Impl>(config, y, "t,y,position,velocity,acceleration,valid\n",
               [](const sidiff::baselines::BaselineEstimate<Scalar>& e) {
                 return std::array<Scalar, 3>{e.position, e.velocity, e.acceleration};
               });
}

// Defaults of the method at h, the params overrides, then run in double or float.
template <class Tag>
void run_baseline(const char* name, const Sets& sets, bool use_float, Samples& y) {
  using Config = typename Tag::config_type;
  double h = 0.2;
  for (const auto& kv : sets)
    if (kv.first == "h") h = parse_number(kv.second, "h");
  Config config = Config::defaults(h);
  for (const auto& kv : sets) {
    if (kv.first == "h") continue;
    const std::string prefix = "params.";
    if (kv.first.compare(0, prefix.size(), prefix) != 0)
      fail(kv.first + ": unknown field (baselines take h and params.NAME)");
    const std::string param = kv.first.substr(prefix.size());
    switch (sidiff::baselines::set_param(config, param.c_str(), parse_number(kv.second, kv.first))) {
      case sidiff::baselines::ParamResult::ok:
        break;
      case sidiff::baselines::ParamResult::not_integer:
        fail(kv.first + ": not an integer: '" + kv.second + "'");
      case sidiff::baselines::ParamResult::unknown: {
        std::string allowed;
        for (const auto& p : sidiff::baselines::ParamTable<Config>::params)
          allowed += (allowed.empty() ? "" : ", ") + std::string(p.name);
        fail(kv.first + ": unknown parameter of method '" + name + "'; allowed: " + allowed);
      }
    }
  }
  if (use_float)
    run_baseline_impl<typename Tag::template type<float>>(config, y);
  else
    run_baseline_impl<typename Tag::template type<double>>(config, y);
}

void dispatch_baseline(sidiff::baselines::Method m, const Sets& sets, bool use_float, Samples& y) {
  namespace bl = sidiff::baselines;
  bl::visit(m, [&](auto tag) { run_baseline<decltype(tag)>(bl::to_string(m), sets, use_float, y); });
}

}  // namespace

int main(int argc, char** argv) {
  // --preset and --set of the cascade: the parser sidiff_image uses too (src/tool_set.hpp).
  sidiff_tools::ConfigArgs config_args("--preset or --method");
  bool use_float = false;
  bool have_method = false;
  sidiff::baselines::Method method = sidiff::baselines::Method::explicit_euler;
  Sets baseline_sets;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    const auto value = [&]() -> std::string {
      if (i + 1 >= argc) fail(arg + ": expected a value");
      return argv[++i];
    };
    if (arg == "--method") {
      if (config_args.have_preset() || have_method) fail("--method: only one of --preset, --method");
      const std::string name = value();
      if (!sidiff::baselines::parse_method(name.c_str(), method))
        fail("--method: unknown method '" + name +
             "'; allowed: explicit_euler, implicit_euler, levant2, hgo, kalman, "
             "lowpass_diff, foaw");
      have_method = true;
    } else if (arg == "--preset") {
      if (have_method) fail("--preset: only one of --preset, --method");
      check(config_args.preset(value()));
    } else if (arg == "--set") {
      const std::string kv = value();
      if (!have_method) {
        check(config_args.set(kv));
        continue;
      }
      const std::size_t eq = kv.find('=');
      if (eq == std::string::npos) fail("--set: expected FIELD=VALUE, got '" + kv + "'");
      baseline_sets.emplace_back(kv.substr(0, eq), kv.substr(eq + 1));
    } else if (arg == "--float") {
      use_float = true;
    } else if (arg == "--version") {
      std::puts("sidiff_stream " SIDIFF_VERSION_STRING);
      return 0;
    } else if (arg == "--help" || arg == "-h") {
      std::puts(
          "usage: sidiff_stream --preset paper-constant|paper-adaptive [--set FIELD=VALUE ...] [--float] < in.csv > "
          "out.csv");
      std::printf(
          "       sidiff_stream --preset robust --set h=VALUE [--set FIELD=VALUE ...] [--float] < in.csv > out.csv"
          " (h in [%g, %g] s)\n",
          sidiff::presets::kRobustHMin, sidiff::presets::kRobustHMax);
      std::puts(
          "       sidiff_stream --method explicit_euler|implicit_euler|levant2|hgo|kalman|lowpass_diff|foaw "
          "[--set h=VALUE] [--set params.NAME=VALUE ...] [--float] < in.csv > out.csv");
      std::puts("       sidiff_stream --version");
#ifndef SIDIFF_STREAM_INLINE
      std::printf(
          "the cascade runs the %s kernels (by default the widest the CPU supports; SIDIFF_SIMD=sse2|avx2|avx512)\n",
          sidiff::simd::name(sidiff::simd::active()));
#endif
      return 0;
    } else {
      fail("unknown argument '" + arg + "' (see --help)");
    }
  }
  sidiff::Config config;
  if (!have_method) check(config_args.finish(config));

  // The input, read as it comes: header, then one sample per line. A UTF-8 byte-order mark before
  // the header is not data; spaces in the header are ignored ("t, y").
  LineReader lines;
  std::string line;
  if (!lines.next(line)) fail("input: empty, expected a header 'y' or 't,y'");
  if (line.compare(0, 3, "\xEF\xBB\xBF") == 0) line.erase(0, 3);
  std::string header;
  for (char ch : line)
    if (ch != ' ') header += ch;
  header = trim(header);
  bool two_columns;
  if (header == "y")
    two_columns = false;
  else if (header == "t,y")
    two_columns = true;
  else
    fail("input: header must be 'y' or 't,y', got '" + header + "'");
  Samples y(lines, two_columns);
  if (have_method)
    dispatch_baseline(method, baseline_sets, use_float, y);
  else if (use_float)
    run<float>(config, y);
  else
    run<double>(config, y);
  return 0;
}
