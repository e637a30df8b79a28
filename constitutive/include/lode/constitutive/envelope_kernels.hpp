#pragma once
// Header-only envelope kernels templated on the scalar type T of the *parameters*, so that
// the calibrator can evaluate them with ceres::Jet (or Eigen::AutoDiffScalar) and get exact
// parameter derivatives (docs/reference/envelopes.md §0, §2.2, §3, §6).
//
// Design choices (namespace lode::constitutive::kernels):
//   * The Lode variable is a plain double: x = sin 3 theta for DP/MN/LD/WW, theta itself for
//     MC (the only model that needs theta, envelopes.md §2.1). Measured Lode angles are data, not
//     fit parameters, and keeping them double means no derivative is ever taken through
//     asin/acos at x = +-1, where it is infinite (envelopes.md §4). dmu/dx is given in closed form.
//   * Every function is branch-free in T except clamps (R >= 0 in WW, |beta x| <= 1) and the
//     WW form switch at Psi = 1 (both forms are the same function, envelopes.md §3.6).
//   * Math functions are called unqualified after `using std::sqrt; ...`, so ADL finds the
//     overloads of the autodiff type.
//   * No validation here: callers (Envelope, RheologyModel, the calibrator's bounds) keep the
//     parameters in range: 0 <= s < 1, mu_txc > 0, 1/2 <= Psi < 2.
//
//   s = sin(phi) is the Mohr-Coulomb friction-angle sine; x = sin(3 theta) in [-1, 1] with
//   x = -1 the TXC meridian and x = +1 TXE (docs/conventions.md §2).

#include <cmath>

namespace lode::constitutive::kernels {

inline constexpr double kSqrt3 = 1.73205080756887729353;
inline constexpr double kPi = 3.14159265358979323846;

// Clamp to [-1, 1] (value-only: for autodiff types the derivative of a clamped value is
// that of the bound, i.e. zero).
template <typename T>
T ClampUnit(const T& v) {
  if (v > T(1.0)) return T(1.0);
  if (v < T(-1.0)) return T(-1.0);
  return v;
}

inline double ClampUnitX(double x) {
  return x > 1.0 ? 1.0 : (x < -1.0 ? -1.0 : x);
}

// ---- fit protocol through the Mohr-Coulomb TXC vertex (envelopes.md §2.2) -------------

// s = sin(phi) = 3 mu_TXC / (2 sqrt3 + mu_TXC); valid for 0 <= mu_TXC < sqrt3.
template <typename T>
T SinPhiFromMuTxc(const T& mu_txc) {
  return T(3.0) * mu_txc / (T(2.0 * kSqrt3) + mu_txc);
}
// Inverse: mu_TXC = 2 sqrt3 s / (3 - s).
template <typename T>
T MuTxcFromSinPhi(const T& s) {
  return T(2.0 * kSqrt3) * s / (T(3.0) - s);
}
// Psi of MC and MN: (3 - s)/(3 + s).
template <typename T>
T PsiMohrCoulomb(const T& s) {
  return (T(3.0) - s) / (T(3.0) + s);
}

// ---- Drucker-Prager ------------------------------------------------------------------
template <typename T>
T DpMu(const T& mu_txc) {
  return mu_txc;
}

// ---- Mohr-Coulomb (envelopes.md §3.2): mu = s / (cos theta + (s/sqrt3) sin theta) -----
template <typename T>
T McMu(const T& s, double theta) {
  using std::cos;
  using std::sin;
  return s / (T(cos(theta)) + s * T(sin(theta) / kSqrt3));
}
// dmu/dtheta = s (sin theta - (s/sqrt3) cos theta) / (cos theta + (s/sqrt3) sin theta)^2
// (finite for all theta; one-sided at the corners theta = +-pi/6).
template <typename T>
T McDmuDtheta(const T& s, double theta) {
  using std::cos;
  using std::sin;
  const T den = T(cos(theta)) + s * T(sin(theta) / kSqrt3);
  return s * (T(sin(theta)) - s * T(cos(theta) / kSqrt3)) / (den * den);
}

// ---- Matsuoka-Nakai and Lade-Duncan (envelopes.md §3.3-§3.5) -------------------------
// Both are mu = K / cos(omega) with omega = acos(beta x)/3, 0 <= beta < 1.

// beta_MN = s (9 - s^2) / (3 + s^2)^{3/2}
template <typename T>
T MnBeta(const T& s) {
  using std::sqrt;
  const T q = T(3.0) + s * s;
  return s * (T(9.0) - s * s) / (q * sqrt(q));
}
// beta_LD = 2 s sqrt(9 - 7 s) / (3 - s)^{3/2}
template <typename T>
T LdBeta(const T& s) {
  using std::sqrt;
  const T q = T(3.0) - s;
  return T(2.0) * s * sqrt(T(9.0) - T(7.0) * s) / (q * sqrt(q));
}

// omega = acos(beta x)/3 with beta x clamped (envelopes.md §5 item 5).
template <typename T>
T LodeOmega(const T& beta, double x) {
  using std::acos;
  return acos(ClampUnit(T(beta * T(x)))) / T(3.0);
}

template <typename T>
T MnMu(const T& s, double x) {
  using std::cos;
  using std::sqrt;
  return T(kSqrt3) * s / (sqrt(T(3.0) + s * s) * cos(LodeOmega(MnBeta(s), x)));
}
template <typename T>
T LdMu(const T& s, double x) {
  using std::cos;
  const T beta = LdBeta(s);
  return T(0.5 * kSqrt3) * beta / cos(LodeOmega(beta, x));
}

// dmu/dx for mu = K / cos(omega), omega = acos(beta x)/3:
//   dmu/dx = -(beta mu / 3) tan(omega) / sin(3 omega)
//          = -(beta mu / 3) / (cos(omega) (4 cos^2(omega) - 1))       (no 0/0 anywhere)
// Finite for |beta x| < 1, which holds for every s < 1.
template <typename T>
T CosineFormDmuDx(const T& beta, const T& mu, double x) {
  using std::cos;
  const T c = cos(LodeOmega(beta, x));
  return -(beta * mu / T(3.0)) / (c * (T(4.0) * c * c - T(1.0)));
}
template <typename T>
T MnDmuDx(const T& s, double x) {
  return CosineFormDmuDx(MnBeta(s), MnMu(s, x), x);
}
template <typename T>
T LdDmuDx(const T& s, double x) {
  return CosineFormDmuDx(LdBeta(s), LdMu(s, x), x);
}

// Lagioia-Panteghini form (envelopes.md §3.5): mu = M / (alpha cos(acos(beta x)/3 - gamma pi/6)).
// Provided for cross-checks; MC must not be differentiated through it (beta = 1).
template <typename T>
T LagioiaPanteghiniMu(const T& m_law, const T& alpha, const T& beta, const T& gamma, double x) {
  using std::cos;
  return m_law / (alpha * cos(LodeOmega(beta, x) - gamma * T(kPi / 6.0)));
}

// cos(acos(y)/3) for y in [-1, 1] (clamped), the largest root of 4c^3 - 3c = y, without
// acos/cos (both envelope families need it per point: MN/LD with y = beta x, WW with y = x).
// With t = sqrt((1 + y)/2) and c = 1/2 + t v, v solves F(v) = 2 t v^3 + 3 v^2 - 1 = 0,
// v in [1/2, 1/sqrt3]; F'(v) = 6 v (1 + t v) >= 3, so this is well conditioned at both ends,
// unlike the cubic in c, which has a double root at y = -1. A degree-6 fit of v(t) (error
// < 3e-7) and one Halley step (cubic convergence) give c within 2 ulp of the exact value
// (libm's cos(acos(y)/3): 1.7 ulp), exactly 1/2 at y = -1 and 1 at y = 1.
inline double CosThirdAcos(double y) {
  const double t = std::sqrt(0.5 + 0.5 * ClampUnitX(y));
  double v = 0.0015379675736719508;
  v = v * t - 0.007450809333680393;
  v = v * t + 0.01781077774604101;
  v = v * t - 0.03135893808497856;
  v = v * t + 0.05320487858032221;
  v = v * t - 0.11109363177543073;
  v = v * t + 0.5773499728973557;
  const double tv = t * v;
  const double f = (2.0 * tv + 3.0) * v * v - 1.0;
  const double f1 = 6.0 * v * (1.0 + tv);
  const double f2 = 12.0 * tv + 6.0;
  v -= 2.0 * f * f1 / (2.0 * f1 * f1 - f * f2);
  return 0.5 + t * v;
}

// ---- Willam-Warnke, Fossum-Brannon form (envelopes.md §3.6) --------------------------
// c = cos(alpha*) = cos(acos(x)/3): 1/2 at TXC, 1 at TXE. Pure double (x is data).
inline double WwCFromX(double x) {
  return CosThirdAcos(x);
}

// Gamma(c; Psi): ratio form for Psi <= 1, conjugate form for 1 < Psi < 2; R clamped >= 0
// (at Psi = 1/2 the radicand is exactly zero at TXC). Gamma(1/2) = 1, Gamma(1) = 1/Psi.
template <typename T>
T WwGamma(double c, const T& psi) {
  using std::sqrt;
  const T a1 = T(1.0) - psi * psi;
  const T a2 = T(2.0) * psi - T(1.0);
  const T a3 = T(5.0) * psi * psi - T(4.0) * psi;
  const T r = T(4.0 * c * c) * a1 + a3;
  const T sqrt_r = r > T(0.0) ? T(sqrt(r)) : T(0.0);
  if (psi <= T(1.0)) {
    return (T(4.0 * c * c) * a1 + a2 * a2) / (T(2.0 * c) * a1 + a2 * sqrt_r);
  }
  return (a2 * sqrt_r - T(2.0 * c) * a1) / a3;
}

// dGamma/dc (envelopes.md §3.6). Finite for c in [1/2, 1]: since R >= A2^2 for c >= 1/2, R = 0
// only at Psi = 1/2, c = 1/2, where A2 = 0 and the A2 dsqrt(R)/dc term is 0 (Gamma = 2c).
template <typename T>
T WwDgammaDc(double c, const T& psi) {
  using std::sqrt;
  const T a1 = T(1.0) - psi * psi;
  const T a2 = T(2.0) * psi - T(1.0);
  const T a3 = T(5.0) * psi * psi - T(4.0) * psi;
  const T r = T(4.0 * c * c) * a1 + a3;
  const T sqrt_r = r > T(0.0) ? T(sqrt(r)) : T(0.0);
  // A2 dsqrt(R)/dc = 4 A1 A2 c / sqrt(R)
  const T a2_dsqrt_r = sqrt_r > T(0.0) ? T(T(4.0 * c) * a1 * a2 / sqrt_r) : T(0.0);
  if (psi <= T(1.0)) {
    const T num = T(4.0 * c * c) * a1 + a2 * a2;
    const T den = T(2.0 * c) * a1 + a2 * sqrt_r;
    const T dnum = T(8.0 * c) * a1;
    const T dden = T(2.0) * a1 + a2_dsqrt_r;
    return (dnum * den - num * dden) / (den * den);
  }
  return (a2_dsqrt_r - T(2.0) * a1) / a3;
}

template <typename T>
T WwMu(const T& mu_txc, const T& psi, double x) {
  return mu_txc / WwGamma(WwCFromX(x), psi);
}

// Closed-form end limits of dmu/dx (envelopes.md §3.6), used where 1 - |x| < kWwEndBand:
//   TXE: -2 Psi (1 - Psi^2) / (9 (2 - Psi)) mu_TXC
//   TXC: -(1 - Psi^2) / (3 (2 Psi - 1)^2) mu_TXC    (-infinity at Psi = 1/2)
inline constexpr double kWwEndBand = 1e-8;
template <typename T>
T WwDmuDxTxe(const T& mu_txc, const T& psi) {
  return -T(2.0) * psi * (T(1.0) - psi * psi) / (T(9.0) * (T(2.0) - psi)) * mu_txc;
}
template <typename T>
T WwDmuDxTxc(const T& mu_txc, const T& psi) {
  const T a2 = T(2.0) * psi - T(1.0);
  return -(T(1.0) - psi * psi) / (T(3.0) * a2 * a2) * mu_txc;
}

// dmu/dx = -(mu_TXC / Gamma^2) Gamma'(c) dc/dx with dc/dx = 1 / (3 (4 c^2 - 1)).
template <typename T>
T WwDmuDx(const T& mu_txc, const T& psi, double x) {
  const double xc = ClampUnitX(x);
  if (1.0 - xc < kWwEndBand) return WwDmuDxTxe(mu_txc, psi);
  if (1.0 + xc < kWwEndBand) return WwDmuDxTxc(mu_txc, psi);
  const double c = WwCFromX(xc);
  const T g = WwGamma(c, psi);
  const double dc_dx = 1.0 / (3.0 * (4.0 * c * c - 1.0));
  return -(mu_txc / (g * g)) * WwDgammaDc(c, psi) * T(dc_dx);
}

// ---- rate law mu = mu_c + A I^alpha (envelopes.md §6) --------------------------------
// I is data (double). I <= 0 returns mu_c without touching log(0).
template <typename T>
T PowerLawMu(const T& mu_c, const T& a, const T& alpha, double inertial_number) {
  using std::exp;
  if (!(inertial_number > 0.0)) return mu_c;
  return mu_c + a * exp(alpha * T(std::log(inertial_number)));
}

}  // namespace lode::constitutive::kernels
