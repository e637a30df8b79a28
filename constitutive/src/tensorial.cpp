// Tensorial mu(I, theta) law and consistent tangent (reference note yield_models.md §7, §4).
#include "lode/constitutive/tensorial.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace lode::constitutive {

std::string_view to_string(Regularisation r) {
  switch (r) {
    case Regularisation::none:
      return "none";
    case Regularisation::sqrt_sum:
      return "sqrt_sum";
    case Regularisation::papanastasiou:
      return "papanastasiou";
  }
  return "?";
}

Regularisation regularisation_from_string(std::string_view name) {
  for (Regularisation r :
       {Regularisation::none, Regularisation::sqrt_sum, Regularisation::papanastasiou}) {
    if (name == to_string(r)) return r;
  }
  throw std::invalid_argument("unknown regularisation '" + std::string(name) +
                              "' (expected none, sqrt_sum or papanastasiou)");
}

std::string_view to_string(LodeMap m) {
  switch (m) {
    case LodeMap::identity:
      return "identity";
    case LodeMap::quadratic:
      return "quadratic";
  }
  return "?";
}

LodeMap lode_map_from_string(std::string_view name) {
  if (name == "identity") return LodeMap::identity;
  if (name == "quadratic") return LodeMap::quadratic;
  throw std::invalid_argument("unknown lode_map '" + std::string(name) +
                              "' (expected identity or quadratic)");
}

std::string_view to_string(PointStatus s) {
  switch (s) {
    case PointStatus::ok:
      return "ok";
    case PointStatus::rest:
      return "rest";
    case PointStatus::tension_cutoff:
      return "tension_cutoff";
    case PointStatus::zero_pressure:
      return "zero_pressure";
    case PointStatus::negative_pressure:
      return "negative_pressure";
    case PointStatus::nonfinite_pressure:
      return "nonfinite_pressure";
    case PointStatus::nonfinite_rate:
      return "nonfinite_rate";
    case PointStatus::overflow:
      return "overflow";
  }
  return "?";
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
      (regularisation != Regularisation::none && !(reference_rate > 0.0))) {
    return fail("reference_rate: must be finite and > 0 (>= 0 with regularisation none)");
  }
  if (!(std::isfinite(lode_map_kappa) && std::abs(lode_map_kappa) <= 0.5)) {
    return fail("lode_map_kappa: must be in [-0.5, 0.5]");
  }
  if (!(max_inertial_number > 0.0)) return fail("max_inertial_number: must be > 0");
  return true;
}

TensorialLaw::TensorialLaw(RheologyModel rheology, TensorialOptions options)
    : rheology_(std::move(rheology)), options_(options) {
  std::string err;
  if (!options_.IsValid(&err)) throw std::invalid_argument("TensorialOptions." + err);
}

namespace {

// s (6 components xx yy zz xy xz yz) <- dev(s); returns J2 = s:s/2 of the deviator.
inline double DeviatorAndJ2(double s[6]) {
  const double t3 = (s[0] + s[1] + s[2]) / 3.0;
  s[0] -= t3;
  s[1] -= t3;
  s[2] -= t3;
  return 0.5 * (s[0] * s[0] + s[1] * s[1] + s[2] * s[2]) + s[3] * s[3] + s[4] * s[4] + s[5] * s[5];
}

// The vector g of the tangent C = P f [ n (x) g + mu I_dev ] (n: unit deviatoric direction of D,
// 6 components xx yy zz xy xz yz):
//   g = (nu/2 + mu e f'/(2 f)) n + (3 sqrt3/2) mu_x q,  q = dev(n^2) - (3/2) det(n) n
// (e dx/dD, note §4 with J2(n) = 1). A non-finite dmu/dx (MC corner, WW Psi = 1/2 at TXC) is a
// subgradient: the Lode term is dropped.
inline void TangentDirection(const double n[6], double nu, double mu, double eff, double dmu_dx,
                             double j3n, double g[6]) {
  const double cn = 0.5 * nu + 0.5 * mu * eff;
  for (int k = 0; k < 6; ++k) g[k] = cn * n[k];
  if (!(std::isfinite(dmu_dx) && dmu_dx != 0.0)) return;
  double n2[6];  // n^2 (symmetric), then its deviator
  n2[0] = n[0] * n[0] + n[3] * n[3] + n[4] * n[4];
  n2[1] = n[3] * n[3] + n[1] * n[1] + n[5] * n[5];
  n2[2] = n[4] * n[4] + n[5] * n[5] + n[2] * n[2];
  n2[3] = n[0] * n[3] + n[3] * n[1] + n[4] * n[5];
  n2[4] = n[0] * n[4] + n[3] * n[5] + n[4] * n[2];
  n2[5] = n[3] * n[4] + n[1] * n[5] + n[5] * n[2];
  const double t3 = (n2[0] + n2[1] + n2[2]) / 3.0;
  const double cq = 1.5 * kSqrt3 * dmu_dx;
  for (int k = 0; k < 6; ++k) {
    const double q = (k < 3 ? n2[k] - t3 : n2[k]) - 1.5 * j3n * n[k];
    g[k] += cq * q;
  }
}

struct Extra {
  double inertial_number = 0.0;
  double x_rate = 0.0;
  double x_stress = 0.0;
  double mu = 0.0;
  double shear_rate = 0.0;
};

// Regularisation factor f(e) (sigma = mu P f(e) d) and e f'(e)/f(e).
inline void regularisation_factor(const TensorialOptions& o, double e, double* f,
                                  double* ef_over_f) {
  const double er = o.reference_rate;
  switch (o.regularisation) {
    case Regularisation::none:
      *f = 1.0 / e;
      *ef_over_f = -1.0;
      return;
    case Regularisation::sqrt_sum: {
      // sqrt(e^2 + er^2) without overflow for huge rates (hypot is slow)
      const double h = (e < 1e150 && er < 1e150) ? std::sqrt(e * e + er * er) : std::hypot(e, er);
      *f = 1.0 / h;
      *ef_over_f = -(e / h) * (e / h);
      return;
    }
    case Regularisation::papanastasiou: {
      const double u = e / er;
      if (u < 1e-4) {  // series: avoids 0/0 at e -> 0
        *f = (1.0 - u / 2.0 + u * u / 6.0) / er;
        *ef_over_f = (-u / 2.0 + u * u / 3.0) / (1.0 - u / 2.0 + u * u / 6.0);
        return;
      }
      const double g = -std::expm1(-u);  // 1 - exp(-u)
      *f = g / e;
      // e f'/f = u exp(-u)/g - 1
      *ef_over_f = u * std::exp(-u) / g - 1.0;
      return;
    }
  }
}

// Unit-J2 deviator coaxial with n (unit J2, Lode x) whose Lode sine is xs (quadratic map).
Mat3 mapped_direction(const Mat3& n, double x, double xs) {
  if (1.0 - std::abs(x) < 1e-12) return n;  // the map fixes the meridians
  const double td = lode_angle_from_x(x);
  const double ts = lode_angle_from_x(xs);
  const double c3 = std::cos(3.0 * td);
  const double a = std::cos(2.0 * td + ts) / c3;
  const double b = std::sin(ts - td) / c3;
  // sqrt3 dev(n^2) is the unit-J2 deviator at angle pi/2 - 2 theta_D in the deviatoric plane.
  const Mat3 t = a * n + (b * kSqrt3) * deviator(n * n);
  const double r = std::sqrt(0.5 * t.cwiseProduct(t).sum());
  return t / r;
}

inline void write_zero(double* p, int n) {
  for (int i = 0; i < n; ++i) p[i] = 0.0;
}

// Symmetric tensors as 6 components (00, 11, 22, 01, 02, 12); kIdx maps (i, j) to them.
constexpr int kIdx[3][3] = {{0, 3, 4}, {3, 1, 5}, {4, 5, 2}};

inline void write_sym(const double* s6, double diag_shift, double scale, double* out9) {
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j)
      out9[3 * i + j] = scale * s6[kIdx[i][j]] + (i == j ? diag_shift : 0.0);
  }
}

// Pairs of doubles (GCC/Clang vector extension: one SSE2 register on x86-64, plain scalar
// code elsewhere); the 81 tangent entries are the bulk of the per-point stores. V2u is the
// same vector with 8-byte alignment and may_alias, for unaligned stores into the row-major
// double output (as GCC's own _mm_storeu_pd does).
using V2 = double __attribute__((vector_size(16)));
using V2u = double __attribute__((vector_size(16), aligned(8), may_alias));

// Entries 2Q, 2Q+1 of one row of C = a (x) b + c I_dev: a b_kl, then + h at kl = ij and at
// kl = ji, then - t at k = l when i = j (h = c/2, t = c/3), in this order (the order of the
// reference scalar loop, so the bits do not depend on the vectorisation).
template <int I, int J, int Q>
inline V2 tangent_pair(double a, V2 b, double h, double t) {
  constexpr int p1 = 3 * I + J, p2 = 3 * J + I;
  V2 r = a * b;
  if constexpr (p1 / 2 == Q) r += V2{p1 == 2 * Q ? h : 0.0, p1 == 2 * Q ? 0.0 : h};
  if constexpr (p2 / 2 == Q) r += V2{p2 == 2 * Q ? h : 0.0, p2 == 2 * Q ? 0.0 : h};
  if constexpr (I == J && (Q == 0 || Q == 2)) r -= V2{t, 0.0};  // entries 0 and 4 (k = l)
  return r;
}

// One row pair of C (rows 3i+j and 3j+i are equal by the minor symmetry, so each of the 6
// distinct rows is computed once and stored once or twice).
template <int I, int J>
inline void tangent_row(double a, const V2* b2, double b8, double h, double t, double* Cp) {
  const V2 r0 = tangent_pair<I, J, 0>(a, b2[0], h, t);
  const V2 r1 = tangent_pair<I, J, 1>(a, b2[1], h, t);
  const V2 r2 = tangent_pair<I, J, 2>(a, b2[2], h, t);
  const V2 r3 = tangent_pair<I, J, 3>(a, b2[3], h, t);
  double r8 = a * b8;
  if constexpr (I == 2 && J == 2) r8 += h;
  if constexpr (I == 2 && J == 2) r8 += h;
  if constexpr (I == J) r8 -= t;
  double* row = Cp + 9 * (3 * I + J);
  *reinterpret_cast<V2u*>(row) = r0;
  *reinterpret_cast<V2u*>(row + 2) = r1;
  *reinterpret_cast<V2u*>(row + 4) = r2;
  *reinterpret_cast<V2u*>(row + 6) = r3;
  row[8] = r8;
  if constexpr (I != J) {
    double* row2 = Cp + 9 * (3 * J + I);
    *reinterpret_cast<V2u*>(row2) = r0;
    *reinterpret_cast<V2u*>(row2 + 2) = r1;
    *reinterpret_cast<V2u*>(row2 + 4) = r2;
    *reinterpret_cast<V2u*>(row2 + 6) = r3;
    row2[8] = r8;
  }
}

// C = a (x) b + c I_dev for symmetric a, b given as 6 components (9x9 row-major, see header).
inline void write_tangent(const double* a6, const double* b6, double c, double* Cp) {
  const V2 b2[4] = {{b6[0], b6[3]}, {b6[4], b6[3]}, {b6[1], b6[5]}, {b6[4], b6[5]}};
  const double b8 = b6[2];
  const double h = 0.5 * c, t = c / 3.0;
  tangent_row<0, 0>(a6[0], b2, b8, h, t, Cp);
  tangent_row<1, 1>(a6[1], b2, b8, h, t, Cp);
  tangent_row<2, 2>(a6[2], b2, b8, h, t, Cp);
  tangent_row<0, 1>(a6[3], b2, b8, h, t, Cp);
  tangent_row<0, 2>(a6[4], b2, b8, h, t, Cp);
  tangent_row<1, 2>(a6[5], b2, b8, h, t, Cp);
}

void fd_tangent(const RheologyModel& rh, const TensorialOptions& o, const double* Dp, double P,
                double* Cp);

// The law at one point, in two halves around the evaluation of mu(I, x_sigma) so that the
// batched API can evaluate mu for a whole block of points in between (RheologyModel::
// evaluate_n). D: 9 row-major (symmetric part used). Outputs: T 9, C 81 or null, dTdP 9 or
// null. Scalar code on the six independent components.
struct PointState {  // every field is set before use (no initialisers: arrays of these are hot)
  double n[6];       // unit-J2 deviator of the rate
  double e, x, xs, j3n, I, P;
  bool capped;
};

// Checks, invariants and I. Returns true when the point is generic (mu(I, ps->xs) is needed,
// then finish_point completes it); otherwise the outputs, *ex and *status are final.
bool prepare_point(const RheologyModel& rh, const TensorialOptions& o, const double* Dp, double P,
                   double* Tp, double* Cp, double* dTdPp, Extra* ex, PointStatus* status,
                   PointState* ps) {
  *ex = Extra{};
  bool finite = true;
  for (int i = 0; i < 9; ++i) finite = finite && std::isfinite(Dp[i]);
  auto fail = [&](PointStatus s) {
    write_zero(Tp, 9);
    if (Cp) write_zero(Cp, 81);
    if (dTdPp) write_zero(dTdPp, 9);
    *status = s;
    return false;
  };
  if (!finite) return fail(PointStatus::nonfinite_rate);
  if (!std::isfinite(P)) return fail(PointStatus::nonfinite_pressure);
  if (P < 0.0) {
    return fail(o.tension_cutoff ? PointStatus::tension_cutoff : PointStatus::negative_pressure);
  }
  if (P == 0.0) return fail(PointStatus::zero_pressure);  // stress-free granular state

  // sym(D), scaled by its largest entry so that J2^{3/2} cannot under/overflow (as in
  // lode_invariants, invariants.hpp: same isotropic criterion).
  const double a[6] = {
      Dp[0], Dp[4], Dp[8], 0.5 * (Dp[1] + Dp[3]), 0.5 * (Dp[2] + Dp[6]), 0.5 * (Dp[5] + Dp[7])};
  double m = 0.0;
  for (double v : a) m = std::max(m, std::abs(v));
  double* n = ps->n;
  for (int k = 0; k < 6; ++k) n[k] = 0.0;
  double e = 0.0, x = 0.0, j3n = 0.0;
  bool isotropic = true;
  if (m > 0.0) {
    double s[6];
    if (m > 1e-290) {  // multiply by the reciprocal unless it would overflow
      const double im = 1.0 / m;
      for (int k = 0; k < 6; ++k) s[k] = a[k] * im;
    } else {
      for (int k = 0; k < 6; ++k) s[k] = a[k] / m;
    }
    const double j2n = DeviatorAndJ2(s);
    const double rn = std::sqrt(j2n);
    e = m * rn;
    if (rn > kIsotropicTolerance) {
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
  double I = e * o.grain_diameter * std::sqrt(o.grain_density / P);
  const bool capped = !(I <= o.max_inertial_number);
  if (capped) I = o.max_inertial_number;  // documented cut-off (P -> 0)
  ex->inertial_number = I;

  if (isotropic) {
    // d counts as zero: theta := 0; the stress direction is undefined and the regularised
    // stress is (almost) zero; regularisation none: deviatoric stress 0, tangent 0.
    const RheologyPoint rp = rh.evaluate(I, 0.0);
    ex->mu = rp.mu;
    double f = 0.0, eff = 0.0;
    if (o.regularisation != Regularisation::none) regularisation_factor(o, e, &f, &eff);
    const double g = P * f * rp.mu;
    if (!std::isfinite(2.0 * (P + g))) return fail(PointStatus::overflow);
    double d6[6];
    for (int k = 0; k < 6; ++k) d6[k] = (k < 3 ? a[k] - (a[0] + a[1] + a[2]) / 3.0 : a[k]);
    write_sym(d6, -P, (rp.mu * P) * f, Tp);
    if (Cp) {
      const double zero[6] = {0, 0, 0, 0, 0, 0};
      write_tangent(zero, zero, g, Cp);
    }
    if (dTdPp) write_sym(d6, -1.0, f * rp.mu, dTdPp);
    *status = PointStatus::rest;
    return false;
  }

  const bool mapped = o.lode_map == LodeMap::quadratic && o.lode_map_kappa != 0.0;
  ps->xs = mapped ? std::clamp(x + o.lode_map_kappa * (1.0 - x * x), -1.0, 1.0) : x;
  ex->x_rate = x;
  ex->x_stress = ps->xs;
  ps->e = e;
  ps->x = x;
  ps->j3n = j3n;
  ps->I = I;
  ps->P = P;
  ps->capped = capped;
  return true;
}

// Stress, dT/dP and tangent of a generic point from mu(I, x_sigma) and its partials.
PointStatus finish_point(const RheologyModel& rh, const TensorialOptions& o, const double* Dp,
                         const PointState& ps, const RheologyPoint& rp, double* Tp, double* Cp,
                         double* dTdPp, Extra* ex) {
  auto fail = [&](PointStatus s) {
    write_zero(Tp, 9);
    if (Cp) write_zero(Cp, 81);
    if (dTdPp) write_zero(dTdPp, 9);
    return s;
  };
  const double* n = ps.n;
  const double e = ps.e, x = ps.x, xs = ps.xs, P = ps.P;
  const bool mapped = o.lode_map == LodeMap::quadratic && o.lode_map_kappa != 0.0;
  ex->mu = rp.mu;
  double f = 0.0, eff = 0.0;
  regularisation_factor(o, e, &f, &eff);
  const PointStatus status = e <= o.reference_rate ? PointStatus::rest : PointStatus::ok;
  const double nu = ps.capped ? 0.0 : rp.I_dmu_dI;
  const double s_mag = rp.mu * P * (f * e);  // sqrt(J2(sigma)); f e <= 1
  if (!std::isfinite(2.0 * (P + s_mag))) return fail(PointStatus::overflow);

  double dir[6];
  if (mapped) {
    Mat3 nm;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) nm(i, j) = n[kIdx[i][j]];
    const Mat3 t = mapped_direction(nm, x, xs);
    for (int i = 0; i < 3; ++i)
      for (int j = i; j < 3; ++j) dir[kIdx[i][j]] = t(i, j);
  } else {
    for (int k = 0; k < 6; ++k) dir[k] = n[k];
  }
  write_sym(dir, -P, s_mag, Tp);
  if (dTdPp) write_sym(dir, -1.0, e * f * (rp.mu - 0.5 * nu), dTdPp);
  if (!Cp) return status;
  if (mapped) {  // documented: FD tangent for the quadratic Lode map
    fd_tangent(rh, o, Dp, P, Cp);
    for (int k = 0; k < 81; ++k) {
      if (!std::isfinite(Cp[k])) return fail(PointStatus::overflow);
    }
    return status;
  }

  // C = P f [ n (x) g + mu I_dev ] (TangentDirection).
  double g[6];
  TangentDirection(n, nu, rp.mu, eff, rp.dmu_dx, ps.j3n, g);
  const double pf = P * f;
  double gmax = 0.0;
  for (double v : g) gmax = std::max(gmax, std::abs(v));
  if (!std::isfinite(4.0 * pf * (gmax + rp.mu))) return fail(PointStatus::overflow);
  double pn[6];
  for (int k = 0; k < 6; ++k) pn[k] = pf * n[k];
  write_tangent(pn, g, pf * rp.mu, Cp);
  return status;
}

PointStatus evaluate_core(const RheologyModel& rh, const TensorialOptions& o, const double* Dp,
                          double P, double* Tp, double* Cp, double* dTdPp, Extra* ex) {
  PointState ps;
  PointStatus status = PointStatus::ok;
  if (!prepare_point(rh, o, Dp, P, Tp, Cp, dTdPp, ex, &status, &ps)) return status;
  const RheologyPoint rp = rh.evaluate(ps.I, ps.xs);
  return finish_point(rh, o, Dp, ps, rp, Tp, Cp, dTdPp, ex);
}

// A block of up to kBlock points (the hot path of both APIs; evaluate() is a block of one, so
// the two agree bit for bit). Generic points (finite, P > 0, d not isotropic, identity Lode
// map, largest rate entry > 1e-290) run stage by stage over the block: the invariants and I in
// one loop, mu(I, x) through RheologyModel::evaluate_n, then stress and tangent per point.
// Each stage's iterations are independent, so the latencies of the divisions, square roots
// and libm calls of successive points overlap instead of adding up. The arithmetic is the
// scalar prepare_point/finish_point's, expression for expression; every other point (and a
// generic point whose result overflows) goes through evaluate_core.
constexpr std::size_t kBlock = 32;
constexpr double kMaxFinite = std::numeric_limits<double>::max();

// Stress, dT/dP and tangent of a generic point with the identity Lode map (finish_point
// without the mapped branches). Returns false on overflow (nothing useful written then).
inline bool finish_generic(const TensorialOptions& o, const PointState& q, const RheologyPoint& rp,
                           double* Tp, double* Cp, double* dTdPp) {
  const double* n = q.n;
  const double e = q.e, P = q.P;
  double f = 0.0, eff = 0.0;
  regularisation_factor(o, e, &f, &eff);
  const double nu = q.capped ? 0.0 : rp.I_dmu_dI;
  const double s_mag = rp.mu * P * (f * e);  // sqrt(J2(sigma)); f e <= 1
  if (!std::isfinite(2.0 * (P + s_mag))) return false;
  write_sym(n, -P, s_mag, Tp);
  if (dTdPp) write_sym(n, -1.0, e * f * (rp.mu - 0.5 * nu), dTdPp);
  if (!Cp) return true;
  // C = P f [ n (x) g + mu I_dev ], see finish_point.
  double g[6];
  TangentDirection(n, nu, rp.mu, eff, rp.dmu_dx, q.j3n, g);
  const double pf = P * f;
  double gmax = 0.0;
  for (double v : g) gmax = std::max(gmax, std::abs(v));
  if (!std::isfinite(4.0 * pf * (gmax + rp.mu))) return false;
  double pn[6];
  for (int k = 0; k < 6; ++k) pn[k] = pf * n[k];
  write_tangent(pn, g, pf * rp.mu, Cp);
  return true;
}

// B: the buffer size (kBlock for the batched API, 1 for evaluate(): the same code either way).
template <std::size_t B>
void evaluate_block(const RheologyModel& rh, const TensorialOptions& o, std::size_t m,
                    const double* rate, const double* pres, double* T, double* C, double* dTdP,
                    Extra* ex, PointStatus* st) {
  const bool mapped = o.lode_map == LodeMap::quadratic && o.lode_map_kappa != 0.0;
  double I[B], x[B];
  PointState ps[B];
  bool generic[B];
  for (std::size_t j = 0; j < m; ++j) {
    const double* D = rate + 9 * j;
    const double pj = pres[j];
    // No separate finiteness test of D: an Inf or NaN entry makes j2n NaN (Inf * 1/Inf or
    // NaN in some s[k]; every entry of D reaches one), so the point fails `anisotropic`.
    const double s0[6] = {
        D[0], D[4], D[8], 0.5 * (D[1] + D[3]), 0.5 * (D[2] + D[6]), 0.5 * (D[5] + D[7])};
    double mx = 0.0;
    for (int k = 0; k < 6; ++k) mx = std::max(mx, std::abs(s0[k]));
    const bool scalable = mx > 1e-290;
    const double im = 1.0 / (scalable ? mx : 1.0);
    double s[6];
    for (int k = 0; k < 6; ++k) s[k] = s0[k] * im;
    const double j2n = DeviatorAndJ2(s);
    const double rn = std::sqrt(j2n);
    const bool anisotropic = rn > kIsotropicTolerance;
    const double rr = anisotropic ? rn : 1.0, jj = anisotropic ? j2n : 1.0;
    const double det = s[0] * (s[1] * s[2] - s[5] * s[5]) - s[3] * (s[3] * s[2] - s[5] * s[4]) +
                       s[4] * (s[3] * s[5] - s[1] * s[4]);
    const bool gen = pj > 0.0 && pj <= kMaxFinite && scalable && anisotropic && !mapped;
    PointState& q = ps[j];
    q.e = mx * rn;
    q.j3n = det / (jj * rr);
    q.x = std::clamp(1.5 * kSqrt3 * q.j3n, -1.0, 1.0);
    q.xs = q.x;
    const double irn = 1.0 / rr;
    for (int k = 0; k < 6; ++k) q.n[k] = s[k] * irn;
    q.P = pj;
    double Ij = q.e * o.grain_diameter * std::sqrt(o.grain_density / (gen ? pj : 1.0));
    q.capped = !(Ij <= o.max_inertial_number);
    if (q.capped) Ij = o.max_inertial_number;  // documented cut-off (P -> 0)
    q.I = Ij;
    I[j] = gen ? Ij : 0.0;
    x[j] = gen ? q.x : 0.0;
    generic[j] = gen;
  }
  RheologyPoint rp[B];
  rh.evaluate_n(m, I, x, rp);
  for (std::size_t j = 0; j < m; ++j) {
    double* Tj = T + 9 * j;
    double* Cj = C ? C + 81 * j : nullptr;
    double* dj = dTdP ? dTdP + 9 * j : nullptr;
    const PointState& q = ps[j];
    if (generic[j] && finish_generic(o, q, rp[j], Tj, Cj, dj)) {
      Extra& e = ex[j];
      e.shear_rate = q.e;
      e.inertial_number = q.I;
      e.x_rate = q.x;
      e.x_stress = q.xs;
      e.mu = rp[j].mu;
      st[j] = q.e <= o.reference_rate ? PointStatus::rest : PointStatus::ok;
    } else {
      st[j] = evaluate_core(rh, o, rate + 9 * j, pres[j], Tj, Cj, dj, &ex[j]);
    }
  }
}

// Central-difference tangent over the six symmetric directions (quadratic Lode map).
void fd_tangent(const RheologyModel& rh, const TensorialOptions& o, const double* Dp, double P,
                double* Cp) {
  double scale = 0.0;
  for (int i = 0; i < 9; ++i) scale = std::max(scale, std::abs(Dp[i]));
  const double h = 1e-6 * std::max(scale, o.reference_rate > 0.0 ? o.reference_rate : 1e-300);
  double Dq[9], Tplus[9], Tminus[9];
  Extra ex;
  for (int k = 0; k < 3; ++k) {
    for (int l = k; l < 3; ++l) {
      for (int sgn = 0; sgn < 2; ++sgn) {
        std::copy(Dp, Dp + 9, Dq);
        const double step = sgn == 0 ? h : -h;
        if (k == l) {
          Dq[3 * k + l] += step;
        } else {
          Dq[3 * k + l] += 0.5 * step;
          Dq[3 * l + k] += 0.5 * step;
        }
        evaluate_core(rh, o, Dq, P, sgn == 0 ? Tplus : Tminus, nullptr, nullptr, &ex);
      }
      for (int a = 0; a < 9; ++a) {
        const double v = (Tplus[a] - Tminus[a]) / (2.0 * h);
        Cp[a * 9 + 3 * k + l] = v;
        Cp[a * 9 + 3 * l + k] = v;
      }
    }
  }
}

}  // namespace

PointResult TensorialLaw::evaluate(const Mat3& rate, double pressure_value, Tangent9* tangent,
                                   Mat3* dstress_dpressure) const {
  using RowMat3 = Eigen::Matrix<double, 3, 3, Eigen::RowMajor>;
  PointResult r;
  const RowMat3 d_rm = rate;
  RowMat3 t_rm, dtdp_rm;
  Extra ex;
  evaluate_block<1>(rheology_, options_, 1, d_rm.data(), &pressure_value, t_rm.data(),
                    tangent ? tangent->data() : nullptr,
                    dstress_dpressure ? dtdp_rm.data() : nullptr, &ex, &r.status);
  r.stress = t_rm;
  if (dstress_dpressure) *dstress_dpressure = dtdp_rm;
  r.inertial_number = ex.inertial_number;
  r.lode_angle_rate = lode_angle_from_x(ex.x_rate);
  r.lode_angle_stress =
      ex.x_stress == ex.x_rate ? r.lode_angle_rate : lode_angle_from_x(ex.x_stress);
  r.mu = ex.mu;
  r.shear_rate = ex.shear_rate;
  return r;
}

std::size_t TensorialLaw::evaluate_batch(std::size_t n, const double* rate, const double* p,
                                         const BatchOutput& out) const {
  if (n > 0 && (!rate || !p || !out.stress)) {
    throw std::invalid_argument("evaluate_batch: rate, pressure and stress must be non-null");
  }
  std::size_t errors = 0;
  Extra ex[kBlock];
  PointStatus st[kBlock];
  for (std::size_t b = 0; b < n; b += kBlock) {
    const std::size_t m = std::min(kBlock, n - b);
    evaluate_block<kBlock>(rheology_, options_, m, rate + 9 * b, p + b, out.stress + 9 * b,
                           out.tangent ? out.tangent + 81 * b : nullptr,
                           out.dstress_dpressure ? out.dstress_dpressure + 9 * b : nullptr, ex, st);
    for (std::size_t j = 0; j < m; ++j) {
      const std::size_t i = b + j;
      if (is_error(st[j])) ++errors;
      if (out.status) out.status[i] = st[j];
      if (out.inertial_number) out.inertial_number[i] = ex[j].inertial_number;
      if (out.mu) out.mu[i] = ex[j].mu;
      if (out.lode_angle_rate) out.lode_angle_rate[i] = lode_angle_from_x(ex[j].x_rate);
    }
  }
  return errors;
}

Mandel6 tangent_to_mandel(const Tangent9& c) {
  static constexpr int ii[6] = {0, 1, 2, 0, 0, 1};
  static constexpr int jj[6] = {0, 1, 2, 1, 2, 2};
  Mandel6 m;
  for (int a = 0; a < 6; ++a) {
    const double wa = a < 3 ? 1.0 : 1.4142135623730951;
    for (int b = 0; b < 6; ++b) {
      const double wb = b < 3 ? 1.0 : 1.4142135623730951;
      m(a, b) = wa * wb * c(3 * ii[a] + jj[a], 3 * ii[b] + jj[b]);
    }
  }
  return m;
}

}  // namespace lode::constitutive
