/* Speed of the C ABI (lode/lode.h) from C, as an FEM/MPM host calls it: n = 20 000 random
 * velocity gradients (|L_ij| <= 0.01, P = 1, K = 0, dt = 0.01) with the tangent, once as one
 * n-point lode_update_rate call and once as n one-point calls; best of 7 rounds of each,
 * ns per point. Not a test.
 *   bench_capi_speed MODEL.json        (e.g. tests/capi/model_ww.json)
 * Side by side with another build: run both binaries alternately (docs/constitutive.md). */
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include "lode/lode.h"

static double Now(void) {
  struct timespec t;
  clock_gettime(CLOCK_MONOTONIC, &t);
  return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

enum { kN = 20000, kRounds = 7 };
static double velocity_gradient[9 * kN], p[kN], s[6 * kN], c[36 * kN];

int main(int argc, char** argv) {
  if (argc < 2) {
    fprintf(stderr, "usage: %s MODEL.json\n", argv[0]);
    return 2;
  }
  lode_model* m = NULL;
  lode_status st = lode_model_create_from_file(argv[1], &m);
  if (st.code != LODE_OK) {
    fprintf(stderr, "%s\n", st.message);
    return 1;
  }
  unsigned long long seed = 1;
  for (int i = 0; i < 9 * kN; ++i) {
    seed = seed * 6364136223846793005ull + 1442695040888963407ull;
    velocity_gradient[i] = 0.02 * ((double)(seed >> 11) / 9007199254740992.0 - 0.5);
  }
  double best_n = 1e30, best_1 = 1e30;
  for (int r = 0; r < kRounds; ++r) {
    for (int i = 0; i < kN; ++i) p[i] = 1.0;
    const double t0 = Now();
    st = lode_update_rate(m, kN, 0.01, velocity_gradient, 0.0, p, s, c, NULL, NULL);
    const double t1 = Now();
    if (st.code != LODE_OK) {
      fprintf(stderr, "%s\n", st.message);
      return 1;
    }
    for (int i = 0; i < kN; ++i) p[i] = 1.0;
    for (int i = 0; i < kN; ++i) {
      lode_update_rate(m, 1, 0.01, velocity_gradient + 9 * i, 0.0, p + i, s + 6 * i, c + 36 * i,
                       NULL, NULL);
    }
    const double t2 = Now();
    if (t1 - t0 < best_n) best_n = t1 - t0;
    if (t2 - t1 < best_1) best_1 = t2 - t1;
  }
  printf("n-point call %.1f ns/point, one call per point %.1f ns/point\n", 1e9 * best_n / kN,
         1e9 * best_1 / kN);
  lode_model_destroy(m);
  return 0;
}
