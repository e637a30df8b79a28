/* Outside C consumer of the installed lode::capi. */
#include <lode/lode.h>
#include <math.h>
#include <stdio.h>

int main(int argc, char** argv) {
  if (argc < 2) return 2;
  if (lode_abi_version() != LODE_ABI_VERSION) return 1;
  lode_model* m = NULL;
  lode_status s = lode_model_create_from_file(argv[1], &m);
  if (s.code != LODE_OK) {
    fprintf(stderr, "%s\n", s.message);
    return 1;
  }
  double L[9] = {0, 0.02, 0, 0, 0, 0, 0, 0, 0}; /* simple shear */
  double p = 1.0, stress[6], tangent[36], factor = 0.0;
  int status = -9;
  s = lode_update_rate(m, 1, 0.01, L, 0.0, &p, stress, tangent, &status, &factor);
  printf("%s\nsimple shear: T12 = %.6f, status %d\n", lode_model_description(m),
         stress[3] / sqrt(2.0), status);
  lode_model_destroy(m);
  return s.code == LODE_OK && status == LODE_POINT_OK && stress[3] > 0.0 ? 0 : 1;
}
