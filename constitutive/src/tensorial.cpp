// Tensorial mu(I, theta) law and consistent tangent (docs/reference/envelopes.md §7, §4).
#include "lode/constitutive/tensorial.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <memory>
#include <sstream>
#include <stdexcept>

#include "lode_map_detail.hpp"
#include "tensorial_detail.hpp"

namespace lode::constitutive {

std::string_view ToString(Regularisation r) {
  switch (r) {
    case Regularisation::kNone:
      return "none";
    case Regularisation::kSqrtSum:
      return "sqrt_sum";
    case Regularisation::kPapanastasiou:
      return "papanastasiou";
  }
  return "?";
}

Regularisation RegularisationFromString(std::string_view name) {
  for (Regularisation r :
       {Regularisation::kNone, Regularisation::kSqrtSum, Regularisation::kPapanastasiou}) {
    if (name == ToString(r)) return r;
  }
  throw std::invalid_argument("unknown regularisation '" + std::string(name) +
                              "' (expected none, sqrt_sum or papanastasiou)");
}

std::string_view ToString(LodeMap m) {
  switch (m) {
    case LodeMap::kIdentity:
      return "identity";
    case LodeMap::kQuadratic:
      return "quadratic";
    case LodeMap::kPolynomial:
      return "polynomial";
  }
  return "?";
}

LodeMap LodeMapFromString(std::string_view name) {
  if (name == "identity") return LodeMap::kIdentity;
  if (name == "quadratic") return LodeMap::kQuadratic;
  if (name == "polynomial") return LodeMap::kPolynomial;
  throw std::invalid_argument("unknown lode_map '" + std::string(name) +
                              "' (expected identity, quadratic or polynomial)");
}

std::string_view ToString(PointStatus s) {
  switch (s) {
    case PointStatus::kOk:
      return "ok";
    case PointStatus::kRest:
      return "rest";
    case PointStatus::kTensionCutoff:
      return "tension_cutoff";
    case PointStatus::kZeroPressure:
      return "zero_pressure";
    case PointStatus::kNegativePressure:
      return "negative_pressure";
    case PointStatus::kNonfinitePressure:
      return "nonfinite_pressure";
    case PointStatus::kNonfiniteRate:
      return "nonfinite_rate";
    case PointStatus::kOverflow:
      return "overflow";
  }
  return "?";
}

std::string_view ToString(OutputStores s) {
  switch (s) {
    case OutputStores::kAutomatic:
      return "automatic";
    case OutputStores::kCached:
      return "cached";
    case OutputStores::kStreaming:
      return "streaming";
  }
  return "?";
}

OutputStores OutputStoresFromString(std::string_view name) {
  for (OutputStores s :
       {OutputStores::kAutomatic, OutputStores::kCached, OutputStores::kStreaming}) {
    if (name == ToString(s)) return s;
  }
  throw std::invalid_argument("unknown output stores '" + std::string(name) +
                              "' (expected automatic, cached or streaming)");
}

bool TensorialOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error) *error = m;
    return false;
  };
  if (!(std::isfinite(grain_diameter) && grain_diameter > 0.0)) {
    return fail("grain_diameter: must be finite and > 0");
  }
  if (!(std::isfinite(grain_density) && grain_density > 0.0)) {
    return fail("grain_density: must be finite and > 0");
  }
  if (!std::isfinite(reference_rate) || reference_rate < 0.0 ||
      (regularisation != Regularisation::kNone && !(reference_rate > 0.0))) {
    return fail("reference_rate: must be finite and > 0 (>= 0 with regularisation none)");
  }
  if (!(std::isfinite(lode_map_kappa) && std::abs(lode_map_kappa) <= 0.5)) {
    return fail("lode_map_kappa: must be in [-0.5, 0.5]");
  }
  if (lode_map == LodeMap::kPolynomial) {
    std::string e;
    if (!lode_map_polynomial.IsValid(&e)) return fail(e);
  }
  if (!(max_inertial_number > 0.0)) return fail("max_inertial_number: must be > 0");
  return true;
}

bool TensorialOptions::HasLodeMap() const {
  return (lode_map == LodeMap::kQuadratic && lode_map_kappa != 0.0) ||
         (lode_map == LodeMap::kPolynomial && !lode_map_polynomial.IsIdentity());
}

LodeAngleMap TensorialOptions::EffectiveLodeMap() const {
  if (lode_map == LodeMap::kQuadratic) return QuadraticLodeMap(lode_map_kappa);
  if (lode_map == LodeMap::kPolynomial) return lode_map_polynomial;
  return LodeAngleMap{};
}

TensorialLaw::TensorialLaw(RheologyModel rheology, TensorialOptions options)
    : rheology_(std::move(rheology)), options_(options) {
  std::string err;
  if (!options_.IsValid(&err)) throw std::invalid_argument("TensorialOptions." + err);
}

namespace {

using namespace detail;  // NOLINT(google-build-using-namespace): the shared helpers

struct Extra {
  double inertial_number = 0.0;
  double x_rate = 0.0;
  double x_stress = 0.0;
  double mu = 0.0;
  double shear_rate = 0.0;
};

inline void WriteZero(double* p, int n) {
  for (int i = 0; i < n; ++i) p[i] = 0.0;
}

// The law at one point, in two halves around the evaluation of mu(I, x_sigma) so that the
// batched API can evaluate mu for a whole block of points in between (RheologyModel::
// evaluate_n). D: 9 row-major (symmetric part used). Outputs: T 9, C 81 or null, dTdP 9 or
// null. Scalar code on the six independent components.
struct PointState {  // every field is set before use (no initialisers: arrays of these are hot)
  double n[6];       // unit-J2 deviator of the rate
  double e, x, xs, j3n, inertial, p;
  bool capped;
};

// Checks, invariants and I. Returns true when the point is generic (mu(I, ps->xs) is needed,
// then finish_point completes it); otherwise the outputs, *ex and *status are final.
bool PreparePoint(const RheologyModel& rh, const TensorialOptions& o, const double* dp, double p,
                  double* tp, double* cp, double* dt_dp_p, Extra* ex, PointStatus* status,
                  PointState* ps) {
  *ex = Extra{};
  bool finite = true;
  for (int i = 0; i < 9; ++i) finite = finite && std::isfinite(dp[i]);
  auto fail = [&](PointStatus s) {
    WriteZero(tp, 9);
    if (cp) WriteZero(cp, 81);
    if (dt_dp_p) WriteZero(dt_dp_p, 9);
    *status = s;
    return false;
  };
  if (!finite) return fail(PointStatus::kNonfiniteRate);
  if (!std::isfinite(p)) return fail(PointStatus::kNonfinitePressure);
  if (p < 0.0) {
    return fail(o.tension_cutoff ? PointStatus::kTensionCutoff : PointStatus::kNegativePressure);
  }
  if (p == 0.0) return fail(PointStatus::kZeroPressure);  // stress-free granular state

  // sym(D), scaled by (a power of two near) its largest entry so that J2^{3/2} cannot
  // under/overflow (as in ComputeLodeInvariants, invariants.hpp: same isotropic criterion).
  const double a[6] = {
      dp[0], dp[4], dp[8], 0.5 * (dp[1] + dp[3]), 0.5 * (dp[2] + dp[6]), 0.5 * (dp[5] + dp[7])};
  double m = 0.0;
  for (double v : a) m = std::max(m, std::abs(v));
  double* n = ps->n;
  for (int k = 0; k < 6; ++k) n[k] = 0.0;
  double e = 0.0, x = 0.0, j3n = 0.0;
  bool isotropic = true;
  if (m > 0.0) {
    double s[6];
    double up = m, ms = 1.0;  // eps_S = up sqrt(J2(s)); ms = max |s_k|
    if (m > 1e-290) {         // by a power of two, as the block kernels (exact); m is finite here
      double down;
      PowerOfTwoScale(m, &up, &down);
      for (int k = 0; k < 6; ++k) s[k] = a[k] * down;
      ms = m * down;
    } else {
      for (int k = 0; k < 6; ++k) s[k] = a[k] / m;
    }
    const double j2n = DeviatorAndJ2(s);
    const double rn = std::sqrt(j2n);
    e = up * rn;
    if (rn > kIsotropicTolerance * ms) {
      isotropic = false;
      const double det = s[0] * (s[1] * s[2] - s[5] * s[5]) - s[3] * (s[3] * s[2] - s[5] * s[4]) +
                         s[4] * (s[3] * s[5] - s[1] * s[4]);
      j3n = det / (j2n * rn);
      x = std::clamp(1.5 * kSqrt3 * j3n, -1.0, 1.0);
      const double irn = 1.0 / rn;  // rn > kIsotropicTolerance here
      for (int k = 0; k < 6; ++k) n[k] = s[k] * irn;
    }
  }
  ex->shear_rate = e;
  double inertial = e * o.grain_diameter * std::sqrt(o.grain_density / p);
  const bool capped = !(inertial <= o.max_inertial_number);
  if (capped) inertial = o.max_inertial_number;  // documented cut-off (P -> 0)
  ex->inertial_number = inertial;

  if (isotropic) {
    // d counts as zero: theta := 0; the stress direction is undefined and the regularised
    // stress is (almost) zero; regularisation none: deviatoric stress 0, tangent 0.
    const RheologyPoint rp = rh.Evaluate(inertial, 0.0);
    ex->mu = rp.mu;
    double f = 0.0, eff = 0.0;
    if (o.regularisation != Regularisation::kNone) RegularisationFactor(o, e, &f, &eff);
    const double g = p * f * rp.mu;
    if (!std::isfinite(2.0 * (p + g))) return fail(PointStatus::kOverflow);
    double d6[6];
    for (int k = 0; k < 6; ++k) d6[k] = (k < 3 ? a[k] - (a[0] + a[1] + a[2]) / 3.0 : a[k]);
    WriteSym(d6, -p, (rp.mu * p) * f, tp);
    if (cp) {
      const double zero[6] = {0, 0, 0, 0, 0, 0};
      WriteTangent(zero, zero, g, cp);
    }
    if (dt_dp_p) WriteSym(d6, -1.0, f * rp.mu, dt_dp_p);
    *status = PointStatus::kRest;
    return false;
  }

  ps->xs = o.HasLodeMap() ? o.EffectiveLodeMap().XStress(x, inertial) : x;
  ex->x_rate = x;
  ex->x_stress = ps->xs;
  ps->e = e;
  ps->x = x;
  ps->j3n = j3n;
  ps->inertial = inertial;
  ps->p = p;
  ps->capped = capped;
  return true;
}

// Symmetric 3x3 from / to the 6 components (00, 11, 22, 01, 02, 12).
Mat3 SymOf(const double* s6) {
  Mat3 m;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) m(i, j) = s6[kIdx[i][j]];
  return m;
}
Mat3 DevOf(const Mat3& m) {
  return m - (m.trace() / 3.0) * Mat3::Identity();
}
double Upper(const Mat3& m, int i, int j) {
  return i <= j ? m(i, j) : m(j, i);
}
double Contract(const Mat3& a, const Mat3& b) {
  return (a.array() * b.array()).sum();
}

// Stress, dT/dP and tangent of a generic point with a Lode map (TensorialOptions::
// has_lode_map): n_sigma = cos(Delta) n + beta q at theta_sigma = g(theta_D; I)
// (lode_map_detail.hpp) and T = -P 1 + S n_sigma, S = mu(I, x_sigma) P f e. The tangent is the
// directional derivative along the six symmetric unit increments E_kl:
//   de = n:dd/2, dn = (dd - n de)/e, w = q:dd/e (dx = (3 sqrt3/2) w), dl = de/e (d ln I; 0 when
//   I is capped or outside the map's range), dq = dev(n dn + dn n) - (3/2) w n - (x/sqrt3) dn,
//   dn_sigma = (cd_x dx + cd_l dl) n + cd dn + (beta_x dx + beta_l dl) q + beta dq,
//   dx_sigma = x_sigma,x dx + x_sigma,l dl, dmu = nu de/e + mu_x dx_sigma,
//   dS = P f e dmu + mu P f (1 + e f'/f) de,  dT = dS n_sigma + S dn_sigma.
// A non-finite mu_x (MC corner) drops the Lode term, as the identity map's tangent does.
// Returns false if a result is not finite (the caller reports overflow).
bool FinishMapped(const TensorialOptions& o, const PointState& ps, const RheologyPoint& rp,
                  double f, double eff, double nu, double s, double* tp, double* cp,
                  double* dt_dp_p) {
  const LodeAngleMap map = o.EffectiveLodeMap();
  const double x = ps.x, e = ps.e, p = ps.p;
  const LodeMapPartials mp = ComputeLodeMapPartials(map, x, ps.inertial);
  const double lv = (!ps.capped && map.EllVaries(ps.inertial)) ? 1.0 : 0.0;
  const Mat3 n = SymOf(ps.n);
  const Mat3 q = DevOf(n * n) - (x / kSqrt3) * n;
  const Mat3 ns = mp.cd * n + mp.beta * q;
  const double mux = std::isfinite(rp.dmu_dx) ? rp.dmu_dx : 0.0;
  // Outputs from the upper triangles, so that they are symmetric bit for bit (and the same in
  // row- and column-major storage, as Evaluate() relies on).
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) tp[3 * i + j] = s * Upper(ns, i, j) - (i == j ? p : 0.0);
  if (dt_dp_p) {
    // d/dP at fixed D: I ~ P^-1/2, so dl/dP = -1/(2P).
    const double a = e * f * (rp.mu - 0.5 * nu - 0.5 * lv * mux * mp.dxs_dl);
    const double b = -0.5 * lv * e * f * rp.mu;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        dt_dp_p[3 * i + j] =
            a * ns(i, j) + b * (mp.dcd_dl * n(i, j) + mp.dbeta_dl * q(i, j)) - (i == j ? 1.0 : 0.0);
  }
  bool finite = true;
  for (int k = 0; k < 9; ++k) finite = finite && std::isfinite(tp[k]);
  if (dt_dp_p) {
    for (int k = 0; k < 9; ++k) finite = finite && std::isfinite(dt_dp_p[k]);
  }
  if (!cp) return finite;
  const double pf = p * f;
  for (int k = 0; k < 3; ++k) {
    for (int l = k; l < 3; ++l) {
      Mat3 d_d = Mat3::Zero();
      d_d(k, l) += 0.5;
      d_d(l, k) += 0.5;
      const Mat3 dd = DevOf(d_d);
      const double de = 0.5 * Contract(n, dd);
      const Mat3 dn = (dd - de * n) / e;
      const double w = Contract(q, dd) / e;
      const double dx = 1.5 * kSqrt3 * w;
      const double dl = lv * de / e;
      const Mat3 dq = DevOf(n * dn + dn * n) - (1.5 * w) * n - (x / kSqrt3) * dn;
      const Mat3 dns = (mp.dcd_dx * dx + mp.dcd_dl * dl) * n + mp.cd * dn +
                       (mp.dbeta_dx * dx + mp.dbeta_dl * dl) * q + mp.beta * dq;
      const double dxs = mp.dxs_dx * dx + mp.dxs_dl * dl;
      const double dmu = nu * de / e + mux * dxs;
      const double d_s = pf * e * dmu + rp.mu * pf * (1.0 + eff) * de;
      const Mat3 d_t = d_s * ns + s * dns;
      for (int a = 0; a < 9; ++a) {
        const double v = Upper(d_t, a / 3, a % 3);
        finite = finite && std::isfinite(v);
        cp[a * 9 + 3 * k + l] = v;
        cp[a * 9 + 3 * l + k] = v;
      }
    }
  }
  return finite;
}

// Stress, dT/dP and tangent of a generic point from mu(I, x_sigma) and its partials.
PointStatus FinishPoint(const TensorialOptions& o, const PointState& ps, const RheologyPoint& rp,
                        double* tp, double* cp, double* dt_dp_p, Extra* ex) {
  auto fail = [&](PointStatus s) {
    WriteZero(tp, 9);
    if (cp) WriteZero(cp, 81);
    if (dt_dp_p) WriteZero(dt_dp_p, 9);
    return s;
  };
  const double* n = ps.n;
  const double e = ps.e, p = ps.p;
  ex->mu = rp.mu;
  double f = 0.0, eff = 0.0;
  RegularisationFactor(o, e, &f, &eff);
  const PointStatus status = e <= o.reference_rate ? PointStatus::kRest : PointStatus::kOk;
  const double nu = ps.capped ? 0.0 : rp.i_dmu_di;
  const double s_mag = rp.mu * p * (f * e);  // sqrt(J2(sigma)); f e <= 1
  if (!std::isfinite(2.0 * (p + s_mag))) return fail(PointStatus::kOverflow);

  if (o.HasLodeMap()) {
    return FinishMapped(o, ps, rp, f, eff, nu, s_mag, tp, cp, dt_dp_p)
               ? status
               : fail(PointStatus::kOverflow);
  }
  WriteSym(n, -p, s_mag, tp);
  if (dt_dp_p) WriteSym(n, -1.0, e * f * (rp.mu - 0.5 * nu), dt_dp_p);
  if (!cp) return status;

  // C = P f [ n (x) g + mu I_dev ] (TangentDirection).
  double g[6];
  const double gmax = TangentDirection(n, nu, rp.mu, eff, rp.dmu_dx, ps.j3n, g);
  const double pf = p * f;
  if (!std::isfinite(4.0 * pf * (gmax + rp.mu))) return fail(PointStatus::kOverflow);
  double pn[6];
  for (int k = 0; k < 6; ++k) pn[k] = pf * n[k];
  WriteTangent(pn, g, pf * rp.mu, cp);
  return status;
}

PointStatus EvaluateCore(const RheologyModel& rh, const TensorialOptions& o, const double* dp,
                         double p, double* tp, double* cp, double* dt_dp_p, Extra* ex) {
  PointState ps;
  PointStatus status = PointStatus::kOk;
  if (!PreparePoint(rh, o, dp, p, tp, cp, dt_dp_p, ex, &status, &ps)) return status;
  const RheologyPoint rp = rh.Evaluate(ps.inertial, ps.xs);
  return FinishPoint(o, ps, rp, tp, cp, dt_dp_p, ex);
}

// evaluate_core for point j of a block, with the Mandel tangent (CM, 36 per point) from the
// 9x9 one when it is asked for (through a local 9x9 when C is not). zero_at_errors false: an
// error point's outputs are left as they were (BatchOutput::zero_at_errors), through locals.
PointStatus CorePoint(const RheologyModel& rh, const TensorialOptions& o, std::size_t j,
                      const double* rate, const double* pres, double* t, double* c, double* cm,
                      double* dt_dp, Extra* ex, bool zero_at_errors) {
  if (!zero_at_errors) {
    double t9[9], c9[81], d9[9];
    const PointStatus s = EvaluateCore(rh, o, rate + 9 * j, pres[j], t9, c || cm ? c9 : nullptr,
                                       dt_dp ? d9 : nullptr, ex);
    if (IsError(s)) return s;
    std::copy(t9, t9 + 9, t + 9 * j);
    if (c) std::copy(c9, c9 + 81, c + 81 * j);
    if (cm) MandelFromTangent9(c9, cm + 36 * j);
    if (dt_dp) std::copy(d9, d9 + 9, dt_dp + 9 * j);
    return s;
  }
  double c9[81];
  double* cj = c ? c + 81 * j : (cm ? c9 : nullptr);
  const PointStatus s = EvaluateCore(rh, o, rate + 9 * j, pres[j], t + 9 * j, cj,
                                     dt_dp ? dt_dp + 9 * j : nullptr, ex);
  if (cm) MandelFromTangent9(cj, cm + 36 * j);
  return s;
}

// Extras and status of the points the kernels finished; the others through evaluate_core.
void FinishStatuses(const RheologyModel& rh, const TensorialOptions& o, const BlockState& bs,
                    std::size_t m, const double* rate, const double* pres, double* t, double* c,
                    double* cm, double* dt_dp, Extra* ex, PointStatus* st, bool zero_at_errors) {
  for (std::size_t j = 0; j < m; ++j) {
    if (bs.done[j] != 0.0) {
      Extra& e = ex[j];
      e.shear_rate = bs.e[j];
      e.inertial_number = bs.inertial[j];
      e.x_rate = bs.x[j];
      e.x_stress = bs.x[j];
      e.mu = bs.mu[j];
      st[j] = bs.e[j] <= o.reference_rate ? PointStatus::kRest : PointStatus::kOk;
    } else {
      st[j] = CorePoint(rh, o, j, rate, pres, t, c, cm, dt_dp, &ex[j], zero_at_errors);
    }
  }
}

// A block of up to kBlock points: the hot path of both APIs. Generic points (finite, P > 0, d
// not isotropic, identity Lode map, largest rate entry > 1e-290) go through the vectorised
// block kernels (block_kernels.cpp): the invariants and I, mu(I, x) (separable_envelope, or
// RheologyModel::EvaluateN for the other forms), then stress and tangents; a block of one
// (Evaluate()) runs the same kernel bodies as one straight-line function (EvaluatePoint), so
// single point and batch agree bit for bit. The formulas are prepare_point/finish_point's,
// arranged for vectors; every other point (and a generic point whose result overflows) goes
// through evaluate_core. CM (Mandel, 36 per point) may be asked for beside or instead of C.
// zero_at_errors: BatchOutput::zero_at_errors.
void EvaluateBlock(const RheologyModel& rh, const TensorialOptions& o, KernelIsa isa, std::size_t m,
                   const double* rate, const double* pres, double* t, double* c, double* cm,
                   double* dt_dp, Extra* ex, PointStatus* st, bool zero_at_errors) {
  if (o.HasLodeMap()) {  // the non-codirectional flow rule: scalar path (finish_mapped)
    for (std::size_t j = 0; j < m; ++j) {
      st[j] = CorePoint(rh, o, j, rate, pres, t, c, cm, dt_dp, &ex[j], zero_at_errors);
    }
    return;
  }
  if (m == 1) {  // the single-point API: one straight-line function, the same bits
    PointSummary one;
    EvaluatePoint(rh, o, rate, pres[0], t, c, cm, dt_dp, &one);  // writes only if done
    if (one.done) {
      ex[0] = Extra{one.inertial, one.x, one.x, one.mu, one.e};
      st[0] = one.e <= o.reference_rate ? PointStatus::kRest : PointStatus::kOk;
    } else {
      st[0] = CorePoint(rh, o, 0, rate, pres, t, c, cm, dt_dp, &ex[0], zero_at_errors);
    }
    return;
  }
  BlockState bs;
  BlockInvariants(isa, o, m, rate, pres, &bs);
  if (HasSeparableEnvelope(rh)) {
    SeparableEnvelope(isa, rh, m, bs.env_i, bs.env_x, bs.mu, bs.i_dmu_di, bs.dmu_dx, nullptr,
                      c || cm || dt_dp);
  } else {
    RheologyPoint rp[kBlock];
    rh.EvaluateN(m, bs.env_i, bs.env_x, rp);
    for (std::size_t j = 0; j < m; ++j) {
      bs.mu[j] = rp[j].mu;
      bs.i_dmu_di[j] = rp[j].i_dmu_di;
      bs.dmu_dx[j] = rp[j].dmu_dx;
    }
  }
  BlockFinish(isa, o, m, &bs, t, c, cm, dt_dp);
  FinishStatuses(rh, o, bs, m, rate, pres, t, c, cm, dt_dp, ex, st, zero_at_errors);
}

// One prefetch per 4 KiB page of a[at + kPageDoubles, at + kPageDoubles + len), within a[0, end):
// the pages one page ahead of the block a[at, at + len).
constexpr std::size_t kPageDoubles = 4096 / sizeof(double);
inline void PrefetchPages(const double* a, std::size_t at, std::size_t len, std::size_t end,
                          bool write) {
  const std::size_t stop = std::min(at + kPageDoubles + len, end);
  for (std::size_t o = at + kPageDoubles; o < stop; o += kPageDoubles) {
    if (write) {
      __builtin_prefetch(a + o, 1, 3);
    } else {
      __builtin_prefetch(a + o, 0, 3);
    }
  }
}

}  // namespace

PointResult TensorialLaw::Evaluate(const Mat3& rate, double pressure_value, Tangent9* tangent,
                                   Mat3* dstress_dpressure) const {
  // The law reads only sym(D) and writes symmetric T and dT/dP (and the tangent in its own
  // layout), so Eigen's column-major storage is passed as it is: no copies.
  PointResult r;
  Extra ex;
  EvaluateBlock(rheology_, options_, GetKernelIsa(), 1, rate.data(), &pressure_value,
                r.stress.data(), tangent ? tangent->data() : nullptr, nullptr,
                dstress_dpressure ? dstress_dpressure->data() : nullptr, &ex, &r.status, true);
  r.inertial_number = ex.inertial_number;
  r.lode_angle_rate = LodeAngleFromX(ex.x_rate);
  r.lode_angle_stress = ex.x_stress == ex.x_rate ? r.lode_angle_rate : LodeAngleFromX(ex.x_stress);
  r.mu = ex.mu;
  r.shear_rate = ex.shear_rate;
  return r;
}

std::size_t TensorialLaw::EvaluateBatch(std::size_t n, const double* rate, const double* p,
                                        const BatchOutput& out) const {
  return EvaluateBatch(n, rate, p, out, GetKernelIsa());
}

std::size_t TensorialLaw::EvaluateBatch(std::size_t n, const double* rate, const double* p,
                                        const BatchOutput& out, KernelIsa isa) const {
  if (!KernelIsaSupported(isa)) {
    throw std::invalid_argument("evaluate_batch: kernel instruction set " +
                                std::string(ToString(isa)) + " is not supported here");
  }
  if (n > 0 && (!rate || !p || !out.stress)) {
    throw std::invalid_argument("evaluate_batch: rate, pressure and stress must be non-null");
  }
  // Streaming stores: each block is written to a staging buffer (in L1) and copied out with
  // non-temporal stores (OutputStores, tensorial.hpp).
  const std::size_t per_point =
      9 + (out.tangent ? 81 : 0) + (out.tangent_mandel ? 36 : 0) + (out.dstress_dpressure ? 9 : 0);
  const bool streaming = out.stores == OutputStores::kStreaming ||
                         (out.stores == OutputStores::kAutomatic &&
                          n > kStreamingThresholdBytes / (sizeof(double) * per_point));
  struct Staging {
    double t[9 * kBlock], c[81 * kBlock], cm[36 * kBlock], dt_dp[9 * kBlock];
  };
  std::size_t errors = 0;
  // The scalar outputs and the error count of points [b, b + m).
  auto scalars = [&](std::size_t b, std::size_t m, const Extra* ex, const PointStatus* st) {
    for (std::size_t j = 0; j < m; ++j) {
      const std::size_t i = b + j;
      if (IsError(st[j])) ++errors;
      if (out.status) out.status[i] = st[j];
      if (out.inertial_number) out.inertial_number[i] = ex[j].inertial_number;
      if (out.mu) out.mu[i] = ex[j].mu;
      if (out.lode_angle_rate || out.lode_angle_stress) {
        // as Evaluate(): theta_sigma is theta_D unless the Lode map moved it
        const double td = LodeAngleFromX(ex[j].x_rate);
        if (out.lode_angle_rate) out.lode_angle_rate[i] = td;
        if (out.lode_angle_stress) {
          out.lode_angle_stress[i] =
              ex[j].x_stress == ex[j].x_rate ? td : LodeAngleFromX(ex[j].x_stress);
        }
      }
      if (out.shear_rate) out.shear_rate[i] = ex[j].shear_rate;
    }
  };
  if (n == 1 && !streaming) {  // one point (the C ABI's single calls): no block-sized locals
    Extra ex;
    PointStatus st = PointStatus::kOk;
    EvaluateBlock(rheology_, options_, isa, 1, rate, p, out.stress, out.tangent, out.tangent_mandel,
                  out.dstress_dpressure, &ex, &st, out.zero_at_errors);
    scalars(0, 1, &ex, &st);
    return errors;
  }
  const std::unique_ptr<Staging> stage(streaming ? new Staging : nullptr);
  Extra ex[kBlock];
  PointStatus st[kBlock];
  for (std::size_t b = 0; b < n; b += kBlock) {
    const std::size_t m = std::min(kBlock, n - b);
    // Page-ahead prefetch: each page of the arrays this call reads, or writes with cached
    // stores, is touched a page ahead of the block that needs it, so that its TLB miss (a page
    // walk, long in a virtual machine) is taken while this block computes.
    PrefetchPages(rate, 9 * b, 9 * m, 9 * n, false);
    PrefetchPages(p, b, m, n, false);
    if (!streaming) {
      PrefetchPages(out.stress, 9 * b, 9 * m, 9 * n, true);
      if (out.tangent) PrefetchPages(out.tangent, 81 * b, 81 * m, 81 * n, true);
      if (out.tangent_mandel) PrefetchPages(out.tangent_mandel, 36 * b, 36 * m, 36 * n, true);
      if (out.dstress_dpressure) PrefetchPages(out.dstress_dpressure, 9 * b, 9 * m, 9 * n, true);
    }
    double* t = out.stress + 9 * b;
    double* c = out.tangent ? out.tangent + 81 * b : nullptr;
    double* cm = out.tangent_mandel ? out.tangent_mandel + 36 * b : nullptr;
    double* dt_dp = out.dstress_dpressure ? out.dstress_dpressure + 9 * b : nullptr;
    if (streaming) {
      EvaluateBlock(rheology_, options_, isa, m, rate + 9 * b, p + b, stage->t,
                    c ? stage->c : nullptr, cm ? stage->cm : nullptr,
                    dt_dp ? stage->dt_dp : nullptr, ex, st, out.zero_at_errors);
      if (!out.zero_at_errors) {  // an error point's staging holds nothing: stage what is there
        for (std::size_t j = 0; j < m; ++j) {
          if (!IsError(st[j])) continue;
          std::copy(t + 9 * j, t + 9 * j + 9, stage->t + 9 * j);
          if (c) std::copy(c + 81 * j, c + 81 * j + 81, stage->c + 81 * j);
          if (cm) std::copy(cm + 36 * j, cm + 36 * j + 36, stage->cm + 36 * j);
          if (dt_dp) std::copy(dt_dp + 9 * j, dt_dp + 9 * j + 9, stage->dt_dp + 9 * j);
        }
      }
      StreamCopy(isa, t, stage->t, 9 * m);
      if (c) StreamCopy(isa, c, stage->c, 81 * m);
      if (cm) StreamCopy(isa, cm, stage->cm, 36 * m);
      if (dt_dp) StreamCopy(isa, dt_dp, stage->dt_dp, 9 * m);
    } else {
      EvaluateBlock(rheology_, options_, isa, m, rate + 9 * b, p + b, t, c, cm, dt_dp, ex, st,
                    out.zero_at_errors);
    }
    scalars(b, m, ex, st);
  }
  if (streaming) StreamFence();
  return errors;
}

Mandel6 TangentToMandel(const Tangent9& c) {
  Mandel6 m;
  MandelFromTangent9(c.data(), m.data());
  return m;
}

}  // namespace lode::constitutive
