#pragma once
// Internal building blocks of the fits: data points, templated model functions (Jet-ready,
// on top of lode::constitutive::kernels), a generic bounded Ceres fit with covariance.
#include <ceres/ceres.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <string>
#include <vector>

#include "lode/calibration/fit.hpp"
#include "lode/constitutive/envelope_kernels.hpp"

namespace lode::calibration::internal {

namespace k = constitutive::kernels;
constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

// One measured point as the fits see it.
struct Point {
  double inertial_number = 0.0;  // measured inertial number
  double theta = 0.0;            // measured θ_σ, radians
  double x = 0.0;                // sin 3θ_σ
  double mu = 0.0;
  double se = 1.0;  // weight 1/se
  int row = -1;     // index into the row list the point came from
};

std::vector<Point> PointsOf(const std::vector<DatasetRow>& rows, const FitOptions& options);

// Number of parameters of each surface model.
inline int SurfaceParameterCount(EnvelopeKind kind) {
  return kind == EnvelopeKind::kWw ? 6 : 3;
}
inline int EnvelopeParameterCount(EnvelopeKind kind) {
  return kind == EnvelopeKind::kWw ? 2 : 1;
}

// s = sin φ from μ_TXC with the same cap as RheologyModel::Separable (kMaxSinPhi), value-only.
template <typename T>
T CappedSinPhi(const T& mu_txc) {
  T s = k::SinPhiFromMuTxc(mu_txc);
  if (s > T(constitutive::kMaxSinPhi)) return T(constitutive::kMaxSinPhi);
  if (s < T(0.0)) return T(0.0);
  return s;
}

// Envelope at fixed I, parameters p: DP {μ_TXC}; MC/MN/LD {s}; WW {μ_TXC, Ψ}.
template <typename T>
T EnvelopeMu(EnvelopeKind kind, const T* p, double theta, double x) {
  switch (kind) {
    case EnvelopeKind::kDp:
      return k::DpMu(p[0]);
    case EnvelopeKind::kMc:
      return k::McMu(p[0], theta);
    case EnvelopeKind::kMn:
      return k::MnMu(p[0], x);
    case EnvelopeKind::kLd:
      return k::LdMu(p[0], x);
    case EnvelopeKind::kWw:
      return k::WwMu(p[0], p[1], x);
  }
  return T(0.0);
}

using constitutive::RateLawKind;

// A rate law as μ = c + a g(I; s): power, g = I^s (c = μ_c, a = A, s = α); jop, g = I/(I + s)
// (c = μ_1, a = μ_2 − μ_1, s = I_0). For a fixed s both are linear in (c, a).
template <typename T>
T RateLawMu(RateLawKind law, const T& c, const T& a, const T& s, double i) {
  if (law == RateLawKind::kPower) return k::PowerLawMu(c, a, s, i);
  if (!(i > 0.0)) return c;
  return c + a * (T(i) / (T(i) + s));
}
inline double RateLawShape(RateLawKind law, double s, double i) {
  if (!(i > 0.0)) return 0.0;
  return law == RateLawKind::kPower ? std::pow(i, s) : i / (i + s);
}
// Parameter names of a law ({c, a, s}) and with a suffix (e.g. "_txe").
std::vector<std::string> RateLawNames(RateLawKind law, const std::string& suffix = "");

// Separable surface (RheologyModel::Separable / SeparableWillamWarnke), parameters
// {c, a, s} of μ_TXC(I) [+ {c, a, s} of μ_TXE(I) for WW, Ψ clamped to [½, 1]].
template <typename T>
T SurfaceMu(EnvelopeKind kind, RateLawKind law, const T* p, double i, double theta, double x) {
  const T m = RateLawMu(law, p[0], p[1], p[2], i);
  switch (kind) {
    case EnvelopeKind::kDp:
      return m;
    case EnvelopeKind::kMc:
      return k::McMu(CappedSinPhi(m), theta);
    case EnvelopeKind::kMn:
      return k::MnMu(CappedSinPhi(m), x);
    case EnvelopeKind::kLd:
      return k::LdMu(CappedSinPhi(m), x);
    case EnvelopeKind::kWw: {
      const T e = RateLawMu(law, p[3], p[4], p[5], i);
      T psi = e / m;
      if (psi > T(1.0)) psi = T(1.0);
      if (psi < T(0.5)) psi = T(0.5);
      return k::WwMu(m, psi, x);
    }
  }
  return T(0.0);
}

// Penalty residual that vanishes where μ(I) (at fixed Lode angle) is well-posed by the
// criterion of Barker et al. (2015) (lode/constitutive/well_posedness.hpp):
// r = weight · max(0, D + margin), D = 4c² − 4c + μ²(1 − c/2)², c = I μ'/μ by a central
// difference in log I (step kStep). Mu: a functor T operator()(const T* p, double i).
template <class Mu>
struct WellPosedPenalty {
  Mu mu;
  double inertial_number = 0.0;
  double weight = 1e6;
  double margin = 1e-4;
  template <typename T>
  bool operator()(const T* p, T* r) const {
    constexpr double kStep = 1e-4;
    const T m0 = mu(p, inertial_number);
    const T mp = mu(p, inertial_number * std::exp(kStep));
    const T mm = mu(p, inertial_number * std::exp(-kStep));
    const T c = (mp - mm) / (T(2.0 * kStep) * m0);
    const T g = T(1.0) - T(0.5) * c;
    const T d = T(4.0) * c * c - T(4.0) * c + m0 * m0 * g * g + T(margin);
    r[0] = d > T(0.0) ? T(weight) * d : T(0.0);
    return true;
  }
};

// A model μ(point; p) for the generic fit: evaluates with double or ceres::Jet.
struct ModelFunction {
  int parameters = 0;
  std::function<double(const double*, const Point&)> value;
  // Residual functor factory: builds a Ceres cost function for one point.
  std::function<ceres::CostFunction*(const Point&)> cost;
  // Well-posedness penalty at (I, θ) (WellPosedPenalty); empty for models without an I law.
  std::function<ceres::CostFunction*(double i, double theta)> well_posed_penalty;
  std::vector<double> penalty_thetas{0.0};  // Lode angles of the penalised sections
};

// The log-spaced inertial numbers of FitOptions' well-posedness constraint.
std::vector<double> WellPosedPoints(const FitOptions& options);

// Ceres' BriefReport of a solve, as one "ceres: ..." line.
std::string CeresLine(const ceres::Solver::Summary& summary);

ModelFunction EnvelopeModelFunction(EnvelopeKind kind);
ModelFunction SurfaceModelFunction(EnvelopeKind kind, RateLawKind law = RateLawKind::kPower);
// Parameters {c, a, s} on Point::inertial_number.
ModelFunction RateLawModelFunction(RateLawKind law);

// Bounded weighted least squares with Ceres; fills values, chi2, dof, covariance/correlation.
ParameterEstimate CeresFit(const ModelFunction& model, const std::vector<Point>& points,
                           std::vector<double> initial, const std::vector<double>& lower,
                           const std::vector<double>& upper, const std::vector<std::string>& names,
                           const FitOptions& options);

// False when the weighted Jacobian at the current parameters is (near) rank deficient.
bool JacobianWellConditioned(ceres::Problem* problem);

double Chi2(const ModelFunction& model, const std::vector<double>& p,
            const std::vector<Point>& points);

// Misfit of model values against points (pct relative to mu_txc_ref if > 0).
Misfit MisfitOf(const std::vector<double>& model_mu, const std::vector<Point>& points,
                double mu_txc_ref);

// Same, with a reference μ_TXC per point (the surface's μ_TXC(I) at each row's I).
Misfit MisfitOf(const std::vector<double>& model_mu, const std::vector<Point>& points,
                const std::vector<double>& mu_txc_ref);

// Ψ(0) = μ_TXE(0)/μ_TXC(0) of a Willam–Warnke surface stays in [kWwPsiMin, kWwPsiMax]
// (docs/calibration.md "Ψ(0) of the Willam–Warnke surface", ww_psi_bound.cpp).
inline constexpr double kWwPsiMin = 0.5;
inline constexpr double kWwPsiMax = 1.0;
// c_e / c of a WW surface estimate (c, a, s, c_e, a_e, s_e); μ(0) = c for both laws.
double WwPsiAtZero(const ParameterEstimate& estimate);
// The WW surface refitted with Ψ(0) held at psi0 (c_e = psi0 · c): five free parameters
// (c, a, s, a_e, s_e) by CeresFit on fit_points, whose sections say which law each point is a
// residual of (−1 the TXC law, +1 the TXE law: paper protocol; 0 the surface: least squares),
// started from the six-parameter `start`. Returned as the six-parameter estimate named `names`:
// covariance J C₅ Jᵀ (J = ∂(c, a, s, c_e, a_e, s_e)/∂(c, a, s, a_e, s_e), rank 5), χ² over
// all_points with dof = all_points − 5, the five-parameter fit's diagnostics and an at_bound
// warning for Ψ(0) that names psi0_unconstrained.
ParameterEstimate FitWwAtPsiBound(RateLawKind law, double psi0, double psi0_unconstrained,
                                  const std::vector<Point>& fit_points,
                                  const std::vector<int>& sections,
                                  const std::vector<Point>& all_points,
                                  const std::vector<double>& start,
                                  const std::vector<std::string>& names, const FitOptions& options);

// Per flow type rate laws and the shared-α joint fit (rate_law_fit.cpp).
void FitRateLaws(const std::vector<DatasetRow>& rows, const FitOptions& options,
                 std::vector<RateLawFit>* per_type, JointRateLawFit* joint, bool* joint_ok,
                 JointRateLawFit* joint_jop, bool* joint_jop_ok,
                 std::vector<std::string>* warnings);

// Weighted mean of the μ of the given points and its standard error.
struct WeightedMean {
  double value = 0.0;
  double se = 0.0;
  int n = 0;
};
WeightedMean MeanOf(const std::vector<Point>& points);

std::string Fmt(double v, int significant = 6);
std::string FmtFixed(double v, int decimals);

}  // namespace lode::calibration::internal
