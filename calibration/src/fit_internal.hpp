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
  double I = 0.0;      // measured inertial number
  double theta = 0.0;  // measured θ_σ, radians
  double x = 0.0;      // sin 3θ_σ
  double mu = 0.0;
  double se = 1.0;  // weight 1/se
  int row = -1;     // index into the row list the point came from
};

std::vector<Point> PointsOf(const std::vector<DatasetRow>& rows, const FitOptions& options);

// Number of parameters of each surface model.
inline int SurfaceParameterCount(EnvelopeKind kind) {
  return kind == EnvelopeKind::ww ? 6 : 3;
}
inline int EnvelopeParameterCount(EnvelopeKind kind) {
  return kind == EnvelopeKind::ww ? 2 : 1;
}

// s = sin φ from μ_TXC with the same cap as RheologyModel::Separable (kMaxSinPhi), value-only.
template <typename T>
T CappedSinPhi(const T& mu_txc) {
  T s = k::sin_phi_from_mu_txc(mu_txc);
  if (s > T(constitutive::kMaxSinPhi)) return T(constitutive::kMaxSinPhi);
  if (s < T(0.0)) return T(0.0);
  return s;
}

// Envelope at fixed I, parameters p: DP {μ_TXC}; MC/MN/LD {s}; WW {μ_TXC, Ψ}.
template <typename T>
T EnvelopeMu(EnvelopeKind kind, const T* p, double theta, double x) {
  switch (kind) {
    case EnvelopeKind::dp:
      return k::dp_mu(p[0]);
    case EnvelopeKind::mc:
      return k::mc_mu(p[0], theta);
    case EnvelopeKind::mn:
      return k::mn_mu(p[0], x);
    case EnvelopeKind::ld:
      return k::ld_mu(p[0], x);
    case EnvelopeKind::ww:
      return k::ww_mu(p[0], p[1], x);
  }
  return T(0.0);
}

// Separable surface (RheologyModel::Separable / SeparableWillamWarnke), parameters
// {mu_c, A, alpha} of μ_TXC(I) [+ {mu_c, A, alpha} of μ_TXE(I) for WW, Ψ clamped to [½, 1]].
template <typename T>
T SurfaceMu(EnvelopeKind kind, const T* p, double I, double theta, double x) {
  const T m = k::power_law_mu(p[0], p[1], p[2], I);
  switch (kind) {
    case EnvelopeKind::dp:
      return m;
    case EnvelopeKind::mc:
      return k::mc_mu(CappedSinPhi(m), theta);
    case EnvelopeKind::mn:
      return k::mn_mu(CappedSinPhi(m), x);
    case EnvelopeKind::ld:
      return k::ld_mu(CappedSinPhi(m), x);
    case EnvelopeKind::ww: {
      const T e = k::power_law_mu(p[3], p[4], p[5], I);
      T psi = e / m;
      if (psi > T(1.0)) psi = T(1.0);
      if (psi < T(0.5)) psi = T(0.5);
      return k::ww_mu(m, psi, x);
    }
  }
  return T(0.0);
}

// A model μ(point; p) for the generic fit: evaluates with double or ceres::Jet.
struct ModelFunction {
  int parameters = 0;
  std::function<double(const double*, const Point&)> value;
  // Residual functor factory: builds a Ceres cost function for one point.
  std::function<ceres::CostFunction*(const Point&)> cost;
};

ModelFunction EnvelopeModelFunction(EnvelopeKind kind);
ModelFunction SurfaceModelFunction(EnvelopeKind kind);
ModelFunction PowerLawModelFunction();  // parameters {mu_c, A, alpha} on Point::I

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

// Per flow type rate laws and the shared-α joint fit (rate_law_fit.cpp).
void FitRateLaws(const std::vector<DatasetRow>& rows, const FitOptions& options,
                 std::vector<RateLawFit>* per_type, JointRateLawFit* joint, bool* joint_ok,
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
