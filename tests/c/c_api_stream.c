// SPDX-License-Identifier: MIT
/* c_api_stream constant|adaptive < in.csv > out.csv: the paper's preset
 * through the C API, sample by sample, written as `sidiff_stream --preset
 * paper-constant|paper-adaptive` writes it (header, t = (k+1) h, y, the
 * estimate, valid; %.17g, NaN as "nan"). The input: a header, then one
 * sample a line, an empty line a NaN (the golden inputs' grammar; the full
 * one is sidiff_stream's). ctest compares the two outputs byte for byte
 * (c_api.same_as_stream.*): the C API is the C++ cascade, bit for bit. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "sidiff/sidiff.h"

static void number(double v) {
  if (isnan(v))
    fputs("nan", stdout);
  else
    printf("%.17g", v);
}

int main(int argc, char** argv) {
  sidiff_config cfg;
  if (argc == 2 && strcmp(argv[1], "constant") == 0) {
    sidiff_config_paper_constant(&cfg);
  } else if (argc == 2 && strcmp(argv[1], "adaptive") == 0) {
    sidiff_config_paper_adaptive(&cfg);
  } else {
    fputs("usage: c_api_stream constant|adaptive < in.csv > out.csv\n", stderr);
    return 2;
  }
  sidiff_cascade* c = NULL;
  if (sidiff_cascade_create(&cfg, &c) != SIDIFF_OK) {
    fputs("c_api_stream: configuration refused\n", stderr);
    return 2;
  }
  char line[256];
  if (!fgets(line, sizeof line, stdin)) {
    fputs("c_api_stream: no header\n", stderr);
    return 2;
  }
  fputs("t,y,z1_a,z2_a,z1_b,z2_b,theta_a,theta_b,r_a,r_b,hp_a,hp_b,valid\n", stdout);
  for (size_t k = 0; fgets(line, sizeof line, stdin); ++k) {
    line[strcspn(line, "\r\n")] = '\0';
    char* end = line;
    const double y = line[0] == '\0' ? NAN : strtod(line, &end);
    if (*end != '\0') {
      fprintf(stderr, "c_api_stream: sample %zu: not a number: '%s'\n", k + 1, line);
      return 2;
    }
    const sidiff_estimate e = sidiff_cascade_step(c, (sidiff_real)y);
    const sidiff_real columns[] = {e.z1_a, e.z2_a, e.z1_b, e.z2_b, e.theta_a, e.theta_b, e.r_a, e.r_b, e.hp_a, e.hp_b};
    number((double)(k + 1) * cfg.h_s);
    putchar(',');
    number(y);
    for (size_t j = 0; j < sizeof columns / sizeof columns[0]; ++j) {
      putchar(',');
      number((double)columns[j]);
    }
    fputs(e.valid ? ",1\n" : ",0\n", stdout);
  }
  sidiff_cascade_destroy(c);
  return fflush(stdout) == 0 ? 0 : 2;
}
