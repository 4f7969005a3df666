// SPDX-License-Identifier: MIT
// golden_compare ACTUAL.csv GOLDEN.csv: compare two spec §9 CSV files.
// Every column must agree within 1e-9 of its own scale, max |golden column|
// (a column of zeros exactly): the C++ code and the NumPy reference differ
// only by rounding (a few ulp per step, e.g. |e|^(1−α) computed as |e|/|e|^α;
// measured worst 4.1e-12 of the column's scale over every scenario), a
// formula or ordering error shows at 1e-3 or more; non-finite values must
// match exactly (nan with nan, inf with inf), `valid` exactly.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace {

std::vector<std::vector<double>> read(const char* path, std::string& header) {
  std::ifstream in(path);
  if (!in) {
    std::fprintf(stderr, "cannot read %s\n", path);
    std::exit(2);
  }
  std::getline(in, header);
  std::vector<std::vector<double>> rows;
  std::string line;
  while (std::getline(in, line)) {
    std::vector<double> row;
    std::stringstream ss(line);
    std::string field;
    while (std::getline(ss, field, ',')) row.push_back(std::strtod(field.c_str(), nullptr));
    rows.push_back(row);
  }
  return rows;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: golden_compare ACTUAL.csv GOLDEN.csv\n");
    return 2;
  }
  std::string ha, hg;
  const auto a = read(argv[1], ha);
  const auto g = read(argv[2], hg);
  if (ha != hg) {
    std::fprintf(stderr, "headers differ: '%s' vs '%s'\n", ha.c_str(), hg.c_str());
    return 1;
  }
  if (a.size() != g.size() || g.empty()) {
    std::fprintf(stderr, "row counts differ: %zu vs %zu\n", a.size(), g.size());
    return 1;
  }
  const std::size_t cols = g[0].size();
  std::vector<double> scale(cols, 0.0);
  for (const auto& r : g)
    for (std::size_t j = 0; j < cols && j < r.size(); ++j)
      if (std::isfinite(r[j])) scale[j] = std::fmax(scale[j], std::fabs(r[j]));
  double worst = 0.0;
  for (std::size_t i = 0; i < g.size(); ++i) {
    if (a[i].size() != cols || g[i].size() != cols) {
      std::fprintf(stderr, "row %zu: field count differs\n", i + 1);
      return 1;
    }
    for (std::size_t j = 0; j < cols; ++j) {
      const double x = a[i][j], y = g[i][j];
      if (!std::isfinite(y) || !std::isfinite(x)) {
        const bool same = (std::isnan(x) && std::isnan(y)) || x == y;
        if (!same) {
          std::fprintf(stderr, "row %zu col %zu: %.17g vs %.17g\n", i + 1, j, x, y);
          return 1;
        }
        continue;
      }
      const double d = std::fabs(x - y);
      const double err = scale[j] > 0.0 ? d / scale[j] : (d == 0.0 ? 0.0 : INFINITY);  // zeros: exactly
      worst = std::fmax(worst, err);
      const double tol = (j + 1 == cols) ? 0.0 : 1e-9;
      if (err > tol) {
        std::fprintf(stderr, "row %zu col %zu: %.17g vs %.17g (relative %.3g)\n", i + 1, j, x, y, err);
        return 1;
      }
    }
  }
  std::printf("%zu rows, worst relative error %.3g\n", g.size(), worst);
  return 0;
}
