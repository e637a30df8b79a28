/* C test of lode's C ABI (lode/lode.h), compiled as C11 against the shared library lode::capi.
 * Usage: lode_test_capi MODEL.json  (a Willam-Warnke model with Psi < 1)
 *
 * Checks: ABI version; model creation from file and string, and the error codes for a missing
 * file and malformed JSON; stress conventions (pressure, codirectionality, TXC stronger than
 * TXE, rest); the tangent against central finite differences of the stress through the ABI
 * (rate and increment forms, with and without a bulk modulus); increment form == rate form;
 * per-point failure isolation (NaN input) and dt_factor; tension cut-off; invalid arguments;
 * concurrent updates on one const handle from several threads, and per-thread messages;
 * the effective viscosity against the stress. Exit status 0 when every check passes. */
#include <math.h>
#include <pthread.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "lode/lode.h"

static int g_failures = 0;

#define CHECK(cond, ...)                                   \
  do {                                                     \
    if (!(cond)) {                                         \
      ++g_failures;                                        \
      fprintf(stderr, "FAIL %s:%d: ", __FILE__, __LINE__); \
      fprintf(stderr, __VA_ARGS__);                        \
      fprintf(stderr, "\n");                               \
    }                                                      \
  } while (0)

static const double kSqrt2 = 1.41421356237309504880;

static char* ReadFile(const char* path) {
  FILE* f = fopen(path, "rb");
  if (f == NULL) return NULL;
  fseek(f, 0, SEEK_END);
  long size = ftell(f);
  fseek(f, 0, SEEK_SET);
  char* text = malloc((size_t)size + 1);
  if (text == NULL || fread(text, 1, (size_t)size, f) != (size_t)size) {
    fclose(f);
    free(text);
    return NULL;
  }
  text[size] = '\0';
  fclose(f);
  return text;
}

/* Velocity gradient (row-major) of a deviatoric principal flow diag(d1, d2, d3) * rate. */
static void DiagonalFlow(double d1, double d2, double d3, double rate, double vel_grad[9]) {
  memset(vel_grad, 0, 9 * sizeof(double));
  vel_grad[0] = d1 * rate;
  vel_grad[4] = d2 * rate;
  vel_grad[8] = d3 * rate;
}

/* sqrt(J2) of the deviator of a Mandel stress, and the pressure. */
static double MandelPressure(const double s[6]) {
  return -(s[0] + s[1] + s[2]) / 3.0;
}
static double MandelSqrtJ2(const double s[6]) {
  const double p = MandelPressure(s);
  const double a = s[0] + p, b = s[1] + p, c = s[2] + p;
  return sqrt(0.5 * (a * a + b * b + c * c + s[3] * s[3] + s[4] * s[4] + s[5] * s[5]));
}

static int Finite6(const double v[6]) {
  for (int i = 0; i < 6; ++i)
    if (!isfinite(v[i])) return 0;
  return 1;
}

/* One-point rate update with the pressure reset to p0 (K > 0 changes it in place). */
static lode_status Rate1(const lode_model* m, const double vel_grad[9], double dt, double bulk,
                         double p0, double stress[6], double* tangent, int* status) {
  double p = p0;
  double factor = 0.0;
  return lode_update_rate(m, 1, dt, vel_grad, bulk, &p, stress, tangent, status, &factor);
}

/* Tangent dT/dD (Mandel) vs central differences: perturb D's Mandel component b by +-h through
 * a symmetric perturbation of L (shear: L_ij and L_ji each by h/sqrt2). */
static void CheckRateTangent(const lode_model* m, const char* name, const double vel_grad[9],
                             double dt, double bulk, double p0) {
  double s[6], c[36];
  int st = 0;
  lode_status r = Rate1(m, vel_grad, dt, bulk, p0, s, c, &st);
  CHECK(r.code == LODE_OK, "%s: update failed: %s", name, r.message);
  double scale = 0.0, worst = 0.0;
  for (int i = 0; i < 36; ++i) scale = fmax(scale, fabs(c[i]));
  double lnorm = 0.0;
  for (int i = 0; i < 9; ++i) lnorm = fmax(lnorm, fabs(vel_grad[i]));
  const double h = 1e-6 * lnorm;
  static const int kIa[6] = {0, 1, 2, 0, 0, 1}, kJa[6] = {0, 1, 2, 1, 2, 2};
  for (int b = 0; b < 6; ++b) {
    double lp[9], lm[9], sp[6], sm[6];
    memcpy(lp, vel_grad, sizeof lp);
    memcpy(lm, vel_grad, sizeof lm);
    if (b < 3) {
      lp[4 * b] += h;
      lm[4 * b] -= h;
    } else {
      const int i = kIa[b], j = kJa[b];
      lp[3 * i + j] += h / kSqrt2;
      lp[3 * j + i] += h / kSqrt2;
      lm[3 * i + j] -= h / kSqrt2;
      lm[3 * j + i] -= h / kSqrt2;
    }
    Rate1(m, lp, dt, bulk, p0, sp, NULL, &st);
    Rate1(m, lm, dt, bulk, p0, sm, NULL, &st);
    for (int a = 0; a < 6; ++a) {
      const double fd = (sp[a] - sm[a]) / (2.0 * h);
      worst = fmax(worst, fabs(fd - c[6 * a + b]));
    }
  }
  CHECK(scale > 0.0 && worst <= 1e-5 * scale, "%s (K = %g): tangent vs FD error %.3e of %.3e", name,
        bulk, worst, scale);
  printf("ok   %-22s K = %-5g tangent vs finite differences: %.2e relative\n", name, bulk,
         scale > 0.0 ? worst / scale : worst);
}

/* ---- threads: every thread updates the same batch on the same handle ---- */
enum { kBatch = 64 };
typedef struct {
  const lode_model* model;
  const double* vel_grad;
  double stress[6 * kBatch];
  int code;
  char message[256];
  const char* message_ptr;
} ThreadJob;

static void* ThreadMain(void* arg) {
  ThreadJob* job = (ThreadJob*)arg;
  double p[kBatch];
  for (int i = 0; i < kBatch; ++i) p[i] = 1.0;
  for (int rep = 0; rep < 50; ++rep) {
    lode_status r = lode_update_rate(job->model, kBatch, 0.01, job->vel_grad, 0.0, p, job->stress,
                                     NULL, NULL, NULL);
    job->code = r.code;
  }
  /* A per-thread error message: dt = -1 fails with a message of this thread's own. */
  lode_status bad = lode_update_rate(job->model, 1, -1.0, job->vel_grad, 0.0, p, job->stress + 0,
                                     NULL, NULL, NULL);
  snprintf(job->message, sizeof job->message, "%s", bad.message);
  job->message_ptr = bad.message;
  /* Restore the good result of point 0 (the failed call wrote nothing, but be explicit). */
  lode_update_rate(job->model, 1, 0.01, job->vel_grad, 0.0, p, job->stress, NULL, NULL, NULL);
  return NULL;
}

int main(int argc, char** argv) {
  if (argc < 2) {
    fprintf(stderr, "usage: %s MODEL.json [PURE_SHEAR_THETA_SIGMA]\n", argv[0]);
    return 2;
  }
  const char* path = argv[1];

  /* ---- version ---- */
  CHECK(lode_abi_version() == LODE_ABI_VERSION, "ABI version %d, header %d", lode_abi_version(),
        LODE_ABI_VERSION);
  CHECK(lode_version() != NULL && strlen(lode_version()) > 0, "empty version string");

  /* ---- batch memory: aligned, usable, NULL for 0 bytes and for an impossible size ---- */
  {
    const size_t big = (size_t)5 << 20; /* above the 2 MiB huge-page size */
    double* a = (double*)lode_batch_alloc(big);
    char* b = (char*)lode_batch_alloc(100);
    CHECK(a != NULL && ((uintptr_t)a % ((size_t)2 << 20)) == 0, "lode_batch_alloc(5 MiB) %p",
          (void*)a);
    CHECK(b != NULL && ((uintptr_t)b % 64) == 0, "lode_batch_alloc(100) %p", (void*)b);
    if (a != NULL) {
      for (size_t i = 0; i < big / sizeof(double); ++i) a[i] = (double)i;
      CHECK(a[big / sizeof(double) - 1] == (double)(big / sizeof(double) - 1), "batch memory");
    }
    if (b != NULL) memset(b, 1, 100);
    lode_batch_free(a);
    lode_batch_free(b);
    lode_batch_free(NULL);
    CHECK(lode_batch_alloc(0) == NULL, "lode_batch_alloc(0) is not NULL");
    CHECK(lode_batch_alloc((size_t)-1) == NULL, "lode_batch_alloc(SIZE_MAX) is not NULL");
  }

  /* ---- creation and its errors ---- */
  lode_model* model = NULL;
  lode_status st = lode_model_create_from_file(path, &model);
  if (st.code != LODE_OK || model == NULL) {
    fprintf(stderr, "FAIL cannot create the model from %s: %s\n", path, st.message);
    return 1;
  }
  printf("model: %s\n", lode_model_description(model));

  char* text = ReadFile(path);
  CHECK(text != NULL, "cannot read %s", path);
  lode_model* from_string = NULL;
  st = lode_model_create_from_string(text, &from_string);
  CHECK(st.code == LODE_OK && from_string != NULL, "create_from_string: %s", st.message);

  lode_model* bad = (lode_model*)0x1;
  st = lode_model_create_from_file("/nonexistent/lode/model.json", &bad);
  CHECK(st.code == LODE_ERROR_IO && bad == NULL, "missing file: code %d (%s)", st.code, st.message);
  CHECK(st.message != NULL && strstr(st.message, "/nonexistent/lode/model.json") != NULL,
        "missing-file message does not name the file: %s", st.message);
  st = lode_model_create_from_string("{\"schema\": \"lode.model\", \"schema_version\": 1", &bad);
  CHECK(st.code == LODE_ERROR_MODEL && bad == NULL, "malformed JSON: code %d", st.code);
  CHECK(strlen(st.message) > 0, "empty message for malformed JSON");
  st = lode_model_create_from_string(NULL, &bad);
  CHECK(st.code == LODE_ERROR_INVALID_ARGUMENT, "NULL JSON: code %d", st.code);
  lode_model_destroy(NULL); /* allowed */

  /* ---- conventions on single points (P = 1, K = 0) ---- */
  const double rate = 0.02, dt = 0.01, p0 = 1.0;
  double l_txc[9], l_txe[9], l_ps[9], l_ss[9], l_rest[9];
  const double r3 = sqrt(3.0);
  DiagonalFlow(1.0 / r3, 1.0 / r3, -2.0 / r3, rate, l_txc);  /* eps_S = rate, theta = -pi/6 */
  DiagonalFlow(2.0 / r3, -1.0 / r3, -1.0 / r3, rate, l_txe); /* theta = +pi/6 */
  DiagonalFlow(1.0, 0.0, -1.0, rate, l_ps);                  /* pure shear, theta = 0 */
  memset(l_ss, 0, sizeof l_ss);
  l_ss[1] = 2.0 * rate; /* simple shear v_x = gamma y, gamma = 2 rate: eps_S = rate */
  memset(l_rest, 0, sizeof l_rest);

  double s_txc[6], s_txe[6], s_ps[6], s_ss[6], s_rest[6];
  int ps = -5;
  CHECK(Rate1(model, l_txc, dt, 0.0, p0, s_txc, NULL, &ps).code == LODE_OK && ps == LODE_POINT_OK,
        "TXC update, point status %d", ps);
  CHECK(Rate1(model, l_txe, dt, 0.0, p0, s_txe, NULL, &ps).code == LODE_OK && ps == LODE_POINT_OK,
        "TXE update");
  CHECK(Rate1(model, l_ps, dt, 0.0, p0, s_ps, NULL, &ps).code == LODE_OK, "pure shear update");
  CHECK(Rate1(model, l_ss, dt, 0.0, p0, s_ss, NULL, &ps).code == LODE_OK, "simple shear update");
  CHECK(Rate1(model, l_rest, dt, 0.0, p0, s_rest, NULL, &ps).code == LODE_OK &&
            ps == LODE_POINT_AT_REST,
        "rest update: point status %d (want %d)", ps, LODE_POINT_AT_REST);
  CHECK(Finite6(s_txc) && Finite6(s_txe) && Finite6(s_ps) && Finite6(s_ss) && Finite6(s_rest),
        "non-finite stress");
  CHECK(fabs(MandelPressure(s_txc) - p0) < 1e-12 && fabs(MandelPressure(s_ss) - p0) < 1e-12,
        "pressure of the stress is not the given P: %g", MandelPressure(s_txc));
  /* Tension positive: TXC flow shortens axis 3 fastest, so T_33 is the most compressive. */
  CHECK(s_txc[2] < s_txc[0] && s_txc[0] == s_txc[1], "TXC stress not axisymmetric about 3");
  const double mu_txc = MandelSqrtJ2(s_txc) / p0, mu_txe = MandelSqrtJ2(s_txe) / p0;
  CHECK(mu_txc > mu_txe && mu_txe > 0.0, "mu_TXC = %g should exceed mu_TXE = %g (Psi < 1)", mu_txc,
        mu_txe);
  if (argc < 3) {
    /* Codirectional: the deviatoric stress of pure shear is along diag(1, 0, -1). */
    CHECK(fabs(s_ps[1] + MandelPressure(s_ps)) < 1e-12 * mu_txc && s_ps[0] > s_ps[2],
          "pure-shear deviator not along the rate");
  } else {
    /* A model with a Lode map: the pure-shear stress (coaxial, diagonal) has the expected
     * Lode angle theta_sigma = g(0; I) (argv[2], radians): its middle principal deviatoric
     * value is -(2/sqrt3) sqrt(J2) sin(theta_sigma). */
    const double expected = atof(argv[2]);
    const double th =
        asin(-(s_ps[1] + MandelPressure(s_ps)) * sqrt(3.0) / (2.0 * MandelSqrtJ2(s_ps)));
    CHECK(fabs(th - expected) < 1e-9 && s_ps[0] > s_ps[2] && s_ps[3] == 0.0,
          "pure-shear stress Lode angle %.12g, expected %.12g", th, expected);
  }
  /* Simple shear: only the 12 shear (Mandel sqrt2 T_12 > 0 for gamma > 0). */
  CHECK(s_ss[3] > 0.0 && s_ss[4] == 0.0 && s_ss[5] == 0.0, "simple-shear stress components");
  CHECK(MandelSqrtJ2(s_rest) < 1e-3 * mu_txc, "rest stress not ~ -P 1: sqrt J2 = %g",
        MandelSqrtJ2(s_rest));
  printf("ok   conventions: mu_TXC %.6f, mu_TXE %.6f, Psi %.4f\n", mu_txc, mu_txe, mu_txe / mu_txc);

  /* The string-built model is the same model. */
  double s_again[6];
  Rate1(from_string, l_txc, dt, 0.0, p0, s_again, NULL, &ps);
  CHECK(memcmp(s_again, s_txc, sizeof s_txc) == 0, "model from string differs from file model");

  /* ---- tangent vs finite differences through the ABI ---- */
  double l_gen[9] = {0.011, 0.004, -0.002, 0.007, -0.003, 0.005, 0.001, -0.006, -0.004};
  CheckRateTangent(model, "TXC", l_txc, dt, 0.0, p0);
  CheckRateTangent(model, "TXE-side", l_txe, dt, 0.0, p0);
  CheckRateTangent(model, "simple shear", l_ss, dt, 0.0, p0);
  CheckRateTangent(model, "general", l_gen, dt, 0.0, p0);
  CheckRateTangent(model, "general", l_gen, dt, 50.0, p0);
  CheckRateTangent(model, "simple shear", l_ss, dt, 50.0, p0);

  /* ---- increment form == rate form: deps = D dt, tangent = rate tangent / dt ---- */
  {
    const double bulk = 50.0;
    double deps[6];
    const double* vel_grad = l_gen;
    deps[0] = vel_grad[0] * dt;
    deps[1] = vel_grad[4] * dt;
    deps[2] = vel_grad[8] * dt;
    deps[3] = kSqrt2 * 0.5 * (vel_grad[1] + vel_grad[3]) * dt;
    deps[4] = kSqrt2 * 0.5 * (vel_grad[2] + vel_grad[6]) * dt;
    deps[5] = kSqrt2 * 0.5 * (vel_grad[5] + vel_grad[7]) * dt;
    double pr = p0, pi = p0, sr[6], si[6], cr[36], ci[36], fr = 0.0, fi = 0.0;
    lode_status a = lode_update_rate(model, 1, dt, vel_grad, bulk, &pr, sr, cr, NULL, &fr);
    lode_status b = lode_update_increment(model, 1, dt, deps, bulk, &pi, si, ci, NULL, &fi);
    CHECK(a.code == LODE_OK && b.code == LODE_OK, "rate/increment calls failed");
    double ds = 0.0, dc = 0.0, cs = 0.0;
    for (int i = 0; i < 6; ++i) ds = fmax(ds, fabs(sr[i] - si[i]));
    for (int i = 0; i < 36; ++i) {
      dc = fmax(dc, fabs(cr[i] / dt - ci[i]));
      cs = fmax(cs, fabs(ci[i]));
    }
    CHECK(ds < 1e-12 && dc < 1e-10 * cs, "increment form differs: stress %g, tangent %g", ds, dc);
    CHECK(fabs(pr - (p0 - bulk * (vel_grad[0] + vel_grad[4] + vel_grad[8]) * dt)) < 1e-14,
          "pressure update P - K tr(D) dt: got %.17g", pr);
    CHECK(fr == 1.0 && fi == 1.0, "dt_factor on success %g %g", fr, fi);
  }

  /* ---- failure isolation: a NaN point fails alone ---- */
  {
    double l3[27], p3[3] = {1.0, 1.0, 1.0}, s3[18], f = 0.0;
    int status3[3] = {7, 7, 7};
    memcpy(l3, l_txc, sizeof l_txc);
    memcpy(l3 + 9, l_txc, sizeof l_txc);
    memcpy(l3 + 18, l_txe, sizeof l_txe);
    l3[9 + 4] = NAN;
    for (int i = 0; i < 18; ++i) s3[i] = -123.0;
    lode_status r = lode_update_rate(model, 3, dt, l3, 0.0, p3, s3, NULL, status3, &f);
    CHECK(r.code == LODE_ERROR_POINT, "NaN point: call code %d", r.code);
    CHECK(strstr(r.message, "point 1") != NULL, "message does not name point 1: %s", r.message);
    CHECK(status3[0] == LODE_POINT_OK && status3[1] == LODE_POINT_FAILED &&
              status3[2] == LODE_POINT_OK,
          "point statuses %d %d %d", status3[0], status3[1], status3[2]);
    CHECK(s3[6] == -123.0 && s3[11] == -123.0, "failed point's stress was written");
    CHECK(memcmp(s3, s_txc, sizeof s_txc) == 0 && memcmp(s3 + 12, s_txe, sizeof s_txe) == 0,
          "good points of a batch with a failure differ from single-point results");
    CHECK(f == 0.5, "dt_factor after a failure: %g", f);
  }

  /* ---- n points in one call == n calls of one point, bit for bit (the law runs in blocks) ---- */
  {
    enum { kN = 300 }; /* more than one internal chunk (256), not a multiple of the block (32) */
    static double ln[9 * kN], pn[kN], p1[kN], sn[6 * kN], s1[6 * kN], cn[36 * kN], c1[36 * kN];
    static int stn[kN], st1[kN];
    unsigned long long seed = 12345u;
    for (int i = 0; i < 9 * kN; ++i) {
      seed = seed * 6364136223846793005ull + 1442695040888963407ull;
      ln[i] = 0.02 * ((double)(seed >> 11) / 9007199254740992.0 - 0.5);
    }
    for (int i = 0; i < kN; ++i) pn[i] = p1[i] = 0.5 + 0.01 * i;
    memcpy(ln + 9 * 7, l_txc, sizeof l_txc); /* the meridians and a point at rest */
    memcpy(ln + 9 * 8, l_txe, sizeof l_txe);
    memcpy(ln + 9 * 9, l_rest, sizeof l_rest);
    ln[9 * 10] = 50.0; /* strong extension: separated with K > 0 */
    ln[9 * 10 + 4] = 50.0;
    ln[9 * 10 + 8] = 50.0;
    double fn = 0.0, f1 = 0.0;
    lode_status a = lode_update_rate(model, kN, dt, ln, 50.0, pn, sn, cn, stn, &fn);
    int ok1 = 1;
    for (int i = 0; i < kN; ++i) {
      lode_status b1 = lode_update_rate(model, 1, dt, ln + 9 * i, 50.0, p1 + i, s1 + 6 * i,
                                        c1 + 36 * i, st1 + i, &f1);
      ok1 = ok1 && b1.code == a.code;
    }
    CHECK(a.code == LODE_OK && ok1, "n-point call code %d (%s)", a.code, a.message);
    CHECK(stn[10] == LODE_POINT_SEPARATED && stn[9] == LODE_POINT_AT_REST, "statuses %d %d",
          stn[10], stn[9]);
    CHECK(memcmp(sn, s1, sizeof sn) == 0 && memcmp(cn, c1, sizeof cn) == 0 &&
              memcmp(pn, p1, sizeof pn) == 0 && memcmp(stn, st1, sizeof stn) == 0,
          "an n-point call differs from n single-point calls");
  }

  /* ---- tension cut-off: strong extension with K > 0 ---- */
  {
    double l_ext[9] = {0};
    l_ext[0] = l_ext[4] = l_ext[8] = 1.0; /* tr D = 3 */
    double p = 1.0, s[6], c[36];
    int ps1 = -5;
    lode_status r = lode_update_rate(model, 1, 0.01, l_ext, 100.0, &p, s, c, &ps1, NULL);
    CHECK(r.code == LODE_OK && ps1 == LODE_POINT_SEPARATED, "separation: code %d status %d", r.code,
          ps1);
    CHECK(fabs(p - (1.0 - 3.0)) < 1e-14, "separated pressure not unclamped: %g", p);
    int zero = 1;
    for (int i = 0; i < 6; ++i) zero = zero && s[i] == 0.0;
    CHECK(zero, "separated stress is not zero");
  }

  /* ---- invalid arguments ---- */
  {
    double p = 1.0, s[6];
    CHECK(lode_update_rate(NULL, 1, dt, l_txc, 0.0, &p, s, NULL, NULL, NULL).code ==
              LODE_ERROR_INVALID_ARGUMENT,
          "NULL model accepted");
    CHECK(lode_update_rate(model, 1, 0.0, l_txc, 0.0, &p, s, NULL, NULL, NULL).code ==
              LODE_ERROR_INVALID_ARGUMENT,
          "dt = 0 accepted");
    CHECK(lode_update_rate(model, 1, dt, l_txc, -1.0, &p, s, NULL, NULL, NULL).code ==
              LODE_ERROR_INVALID_ARGUMENT,
          "negative bulk modulus accepted");
    CHECK(lode_update_rate(model, 1, dt, NULL, 0.0, &p, s, NULL, NULL, NULL).code ==
              LODE_ERROR_INVALID_ARGUMENT,
          "NULL input accepted");
    CHECK(lode_update_rate(model, 0, dt, NULL, 0.0, NULL, NULL, NULL, NULL, NULL).code == LODE_OK,
          "n = 0 with NULL arrays should be a no-op");
  }

  /* ---- threads on one const handle ---- */
  {
    double lb[9 * kBatch];
    for (int i = 0; i < kBatch; ++i) {
      for (int k = 0; k < 9; ++k)
        lb[9 * i + k] = l_gen[k] * (1.0 + 0.05 * i) + 1e-3 * ((i + k) % 5);
    }
    double serial[6 * kBatch], pser[kBatch];
    for (int i = 0; i < kBatch; ++i) pser[i] = 1.0;
    lode_update_rate(model, kBatch, 0.01, lb, 0.0, pser, serial, NULL, NULL, NULL);
    /* A message of the main thread that the workers must not overwrite. */
    lode_status mine = lode_update_rate(model, 1, dt, NULL, 0.0, pser, serial, NULL, NULL, NULL);
    char mine_copy[256];
    snprintf(mine_copy, sizeof mine_copy, "%s", mine.message);
    enum { kThreads = 4 };
    ThreadJob jobs[kThreads];
    pthread_t threads[kThreads];
    for (int t = 0; t < kThreads; ++t) {
      memset(&jobs[t], 0, sizeof jobs[t]);
      jobs[t].model = model;
      jobs[t].vel_grad = lb;
      CHECK(pthread_create(&threads[t], NULL, ThreadMain, &jobs[t]) == 0, "pthread_create");
    }
    for (int t = 0; t < kThreads; ++t) pthread_join(threads[t], NULL);
    for (int t = 0; t < kThreads; ++t) {
      CHECK(jobs[t].code == LODE_OK, "thread %d: code %d", t, jobs[t].code);
      CHECK(memcmp(jobs[t].stress, serial, sizeof serial) == 0, "thread %d result differs", t);
      CHECK(strstr(jobs[t].message, "dt") != NULL, "thread %d message: %s", t, jobs[t].message);
      CHECK(jobs[t].message_ptr != mine.message, "thread %d shares the main thread's buffer", t);
    }
    CHECK(strcmp(mine.message, mine_copy) == 0, "main thread's message was overwritten: %s",
          mine.message);
    printf("ok   %d threads x 50 batched updates of %d points agree with the serial result\n",
           kThreads, kBatch);
  }

  /* ---- fluid view: 2 eta |d| = sqrt(J2(sigma)) ---- */
  {
    double d6[6] = {l_ps[0], l_ps[4], l_ps[8], 0.0, 0.0, 0.0}, eta = 0.0, p = p0;
    int ps1 = -5;
    lode_status r = lode_effective_viscosity(model, 1, d6, &p, &eta, &ps1);
    CHECK(r.code == LODE_OK && ps1 == LODE_POINT_OK, "viscosity call: %s", r.message);
    /* eps_S of pure shear diag(1, 0, -1) rate is rate. */
    CHECK(fabs(2.0 * eta * rate - MandelSqrtJ2(s_ps)) < 1e-12,
          "2 eta eps_S = %.15g, sqrt J2(sigma) = %.15g", 2.0 * eta * rate, MandelSqrtJ2(s_ps));
    double d0[6] = {0}, eta0 = 0.0;
    r = lode_effective_viscosity(model, 1, d0, &p, &eta0, &ps1);
    CHECK(r.code == LODE_OK && isfinite(eta0) && eta0 > eta, "viscosity at rest: %g", eta0);
    double pneg = -1.0;
    r = lode_effective_viscosity(model, 1, d6, &pneg, &eta0, &ps1);
    CHECK(r.code == LODE_ERROR_POINT && ps1 == LODE_POINT_FAILED, "viscosity at P < 0: %d", r.code);
  }

  lode_model_destroy(from_string);
  lode_model_destroy(model);
  free(text);
  if (g_failures > 0) {
    fprintf(stderr, "%d check(s) failed\n", g_failures);
    return 1;
  }
  printf("test_capi: all checks passed\n");
  return 0;
}
