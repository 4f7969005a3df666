// SPDX-License-Identifier: MIT
// sidiff_stream: stream samples from stdin through the cascade, write the
// spec §9 CSV on stdout. No Python needed; firmware-like use of the library.
//
//   sidiff_stream --preset paper-adaptive [--set FIELD=VALUE ...] [--float] < in.csv > out.csv
//   sidiff_stream --preset robust --set h=VALUE [--set params.NAME=VALUE ...]   (kalman_bank, robust.hpp)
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
// --method NAME runs any method of the registry (include/sidiff/methods.hpp) with its
// defaults at h (XConfig::defaults(h), h = 0.2 unless `--set h=...`), then the
// `--set params.NAME=VALUE` overrides (the cascade: `--set FIELD=VALUE` as above), and
// writes the columns t,y,position,velocity,acceleration,valid (t = (k+1) h; the
// cascade: its stages' columns). --preset robust runs --method kalman_bank and writes, as
// every preset's run, spec §9's columns. Every method takes the same run (`Run`).
//
// The cascade runs the kernel of the CPU's instruction set (include/sidiff/simd.hpp;
// SIDIFF_SIMD=sse2|avx2|avx512 forces one) over the samples already read, in blocks;
// built with SIDIFF_STREAM_INLINE (sidiff_stream_O0) it steps the headers' inline
// cascade instead. Both print the same bytes (tests: determinism, test_simd.py).
#include <sidiff/methods.hpp>
#include <sidiff/schema.hpp>
#include <sidiff/sidiff.hpp>
#include <sidiff/version.hpp>
#ifndef SIDIFF_STREAM_INLINE
#include <sidiff/simd.hpp>
#endif

#include <algorithm>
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
#include <type_traits>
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

using Sets = std::vector<std::pair<std::string, std::string>>;

// The columns a method prints between y and valid: the cascade its stages' row (spec §9), every
// other method position, velocity, acceleration (the members Estimate::motion sets).
template <class Scalar>
using Member = Scalar sidiff::Estimate<Scalar>::*;
template <class Scalar>
struct Column {
  const char* name;
  Member<Scalar> member;
};
template <class Scalar>
using E = sidiff::Estimate<Scalar>;
template <class Scalar>
const Column<Scalar> kStageColumns[] = {{"z1_a", &E<Scalar>::z1_a},       {"z2_a", &E<Scalar>::z2_a},
                                        {"z1_b", &E<Scalar>::z1_b},       {"z2_b", &E<Scalar>::z2_b},
                                        {"theta_a", &E<Scalar>::theta_a}, {"theta_b", &E<Scalar>::theta_b},
                                        {"r_a", &E<Scalar>::r_a},         {"r_b", &E<Scalar>::r_b},
                                        {"hp_a", &E<Scalar>::hp_a},       {"hp_b", &E<Scalar>::hp_b}};
template <class Scalar>
const Column<Scalar> kMotionColumns[] = {
    {"position", &E<Scalar>::z1_a}, {"velocity", &E<Scalar>::z2_a}, {"acceleration", &E<Scalar>::z2_b}};
// A preset's run (kPreset) writes spec §9's columns whatever method runs it (--preset robust: kalman_bank):
// a method with one velocity has it in both velocity columns (z2_a, z1_b); its θ, r and hp are 0.

// The one run of every method: configure the front end `Impl` with `config`, step it through the
// samples as they are read, in blocks of up to kBlock (a block ending when the next line is not in
// the input buffer yet: a pipe's rows are not held back waiting for more), and write the CSV as it
// goes (in pieces of 64 KiB): the header t,y, the method's columns, valid; then per step
// t = (k+1) h, y_k, the columns and valid (1 or 0). An input error writes the rows of the samples
// read before the bad one, then ends the run with status 2. The cascade's blocks run the kernel of
// the CPU's instruction set (include/sidiff/simd.hpp) unless built with SIDIFF_STREAM_INLINE.
template <class Impl, bool kPreset = false>
class Run {
 public:
  using Scalar = typename Impl::scalar_type;
  static constexpr std::size_t kBlock = 1024;
  static constexpr bool kStages = std::is_same<typename Impl::config_type, sidiff::Config>::value;
  static constexpr std::size_t kColumns = kStages || kPreset ? 10 : 3;

  explicit Run(const typename Impl::config_type& config) : h_(config.h_s) {
    const sidiff::Validation v = diff_.configure(config);
    if (!v.ok()) fail(sidiff_tools::config_error(v));
    out_ = "t,y,";
    for (const Column<Scalar>& c : columns()) out_ += std::string(c.name) + ",";
    out_ += "valid\n";
  }

  void run(Samples& y) {
    g_before_input_error = [](void* self) { static_cast<Run*>(self)->flush(); };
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
  static const Column<Scalar> (&columns())[kColumns] {
    if constexpr (kStages || kPreset)
      return kStageColumns<Scalar>;
    else
      return kMotionColumns<Scalar>;
  }

  void process_block() {
#ifndef SIDIFF_STREAM_INLINE
    if constexpr (kStages) {
      sidiff::simd::Columns cols;
      cols.t = t_.data();
      for (std::size_t j = 0; j < kColumns; ++j) cols.values[j] = v_[j].data();
      cols.valid = valid_.data();
      sidiff::simd::process_columns(diff_, y_.data(), m_, cols);
      return;
    }
#endif
    for (std::size_t i = 0; i < m_; ++i) {
      sidiff::Estimate<Scalar> e = diff_.step(static_cast<Scalar>(y_[i]));
      if constexpr (kPreset && !kStages) e.z1_b = e.z2_a;  // its one velocity in both velocity columns
      t_[i] = static_cast<double>(diff_.steps()) * h_;  // (k + 1) h
      for (std::size_t j = 0; j < kColumns; ++j) v_[j][i] = static_cast<double>(e.*columns()[j].member);
      valid_[i] = e.valid;
    }
  }

  void flush() {
    if (m_ == 0) return;
    process_block();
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

  Impl diff_;
  double h_;
  std::array<double, kBlock> y_{}, t_{};
  std::array<std::array<double, kBlock>, kColumns> v_{};
  std::array<bool, kBlock> valid_{};
  std::size_t m_ = 0;
  std::string out_;
};

// A method's configuration from the command line: the cascade's from --preset / --set through the
// schema (the parser sidiff_image uses too, src/tool_set.hpp); a method of (h, params) from its
// defaults at h (h = 0.2 unless --set h=...), then the --set params.NAME=VALUE overrides.
template <class Tag>
typename Tag::config_type method_config(const sidiff_tools::ConfigArgs& args, const Sets& sets) {
  using Config = typename Tag::config_type;
  if constexpr (!Tag::by_params) {
    (void)sets;
    Config config;
    check(args.finish(config));
    return config;
  } else {
    (void)args;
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
          fail(kv.first + ": unknown parameter of method '" + sidiff::to_string(Tag::method) + "'; allowed: " + allowed);
        }
      }
    }
    return config;
  }
}

// The method's configuration, then its run in double or float (`Run` is 100 KB: on the heap); a preset's
// run (`preset`: --preset robust) in spec §9's columns.
template <bool kPreset, class Tag>
void run_as(const typename Tag::config_type& config, bool use_float, Samples& y) {
  if (use_float)
    std::make_unique<Run<typename Tag::template type<float>, kPreset>>(config)->run(y);
  else
    std::make_unique<Run<typename Tag::template type<double>, kPreset>>(config)->run(y);
}

void dispatch(sidiff::Method m, const sidiff_tools::ConfigArgs& args, const Sets& sets, bool use_float, bool preset,
              Samples& y) {
  sidiff::visit(m, [&](auto tag) {
    using Tag = decltype(tag);
    const typename Tag::config_type config = method_config<Tag>(args, sets);
    if (preset && !std::is_same<typename Tag::config_type, sidiff::Config>::value)
      run_as<true, Tag>(config, use_float, y);
    else
      run_as<false, Tag>(config, use_float, y);
  });
}

// The identifiers of the registry, "a, b, ..." or "a|b|...".
std::string method_names(const char* sep) {
  std::string out;
  for (int i = 0; i < sidiff::kMethodCount; ++i)
    out += std::string(i ? sep : "") + sidiff::to_string(static_cast<sidiff::Method>(i));
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  // --preset and --set of the cascade: the parser sidiff_image uses too (src/tool_set.hpp).
  sidiff_tools::ConfigArgs config_args("--preset or --method", ", robust");  // robust: handled here
  bool use_float = false;
  bool have_method = false, robust_preset = false;
  sidiff::Method method = sidiff::Method::cascade;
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
      if (!sidiff::parse_method(name.c_str(), method))
        fail("--method: unknown method '" + name + "'; allowed: " + method_names(", "));
      if (method == sidiff::Method::cascade) check(config_args.preset("paper-constant"));  // Config::defaults
      have_method = true;
    } else if (arg == "--preset") {
      if (robust_preset) fail("--preset: given twice (a later one would drop the --set before it)");
      if (have_method) fail("--preset: only one of --preset, --method");
      const std::string name = value();
      if (name == "robust" && !config_args.have_preset()) {
        // The robust preset is a method at its defaults for h (include/sidiff/robust.hpp): kalman_bank.
        method = sidiff::Method::kalman_bank;
        have_method = robust_preset = true;
      } else {
        check(config_args.preset(name));
      }
    } else if (arg == "--set") {
      const std::string kv = value();
      if (!have_method || method == sidiff::Method::cascade) {
        check(config_args.set(kv));
        continue;
      }
      const std::size_t eq = kv.find('=');
      if (eq == std::string::npos) fail("--set: expected FIELD=VALUE, got '" + kv + "'");
      if (robust_preset && kv.substr(0, eq) == "h" &&
          std::any_of(baseline_sets.begin(), baseline_sets.end(), [](const auto& s) { return s.first == "h"; }))
        fail("--set h: with --preset robust, h is given once");  // as the scaled preset's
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
      std::puts(
          "       sidiff_stream --preset robust --set h=VALUE [--set params.NAME=VALUE ...] [--float] < in.csv > "
          "out.csv (the robust preset: --method kalman_bank)");
      std::printf(
          "       sidiff_stream --preset scaled --set h=VALUE [--set FIELD=VALUE ...] [--float] < in.csv > out.csv"
          " (h in [%g, %g] s)\n",
          sidiff::presets::kScaledHMin, sidiff::presets::kScaledHMax);
      std::printf(
          "       sidiff_stream --method %s [--set h=VALUE] [--set params.NAME=VALUE ...] [--float] < in.csv > out.csv"
          " (cascade: --set FIELD=VALUE of the schema)\n",
          method_names("|").c_str());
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
  if (!have_method) {
    sidiff::Config preset;  // --preset or --method is required: said before the input is read
    check(config_args.finish(preset));
  }
  if (robust_preset && std::none_of(baseline_sets.begin(), baseline_sets.end(),
                                    [](const auto& kv) { return kv.first == "h"; }))
    fail("--preset robust: needs --set h=VALUE (the sampling period)");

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
  dispatch(method, config_args, baseline_sets, use_float, robust_preset, y);
  return 0;
}
