#include "lode/calibration/figures/bands.hpp"

#include <cmath>
#include <stdexcept>

namespace lode::calibration::figures {
namespace {

using constitutive::EnvelopeKind;
using constitutive::ParameterCovariance;

ParameterCovariance PowerLawCovariance(const double c[3][3]) {
  ParameterCovariance out;
  out.parameters = {"mu_txc.mu_c", "mu_txc.A", "mu_txc.alpha"};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) out.matrix.push_back(c[i][j]);
  return out;
}

constitutive::Envelope EnvelopeOf(EnvelopeKind kind, const std::vector<double>& p) {
  using E = constitutive::Envelope;
  switch (kind) {
    case EnvelopeKind::kDp:
      return E::DruckerPrager(p.at(0));
    case EnvelopeKind::kMc:
      return E::MohrCoulomb(p.at(0));
    case EnvelopeKind::kMn:
      return E::MatsuokaNakai(p.at(0));
    case EnvelopeKind::kLd:
      return E::LadeDuncan(p.at(0));
    case EnvelopeKind::kWw:
      return E::WillamWarnke(p.at(0), p.at(1));
  }
  throw std::logic_error("unknown envelope kind");
}

}  // namespace

ParameterCovariance RateLawCovariance(const RateLawFit& fit) {
  const auto& cov = fit.estimate.covariance;
  if (cov.size() != 3) return {};
  double c[3][3];
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) c[i][j] = cov[i][j];
  return PowerLawCovariance(c);
}

ParameterCovariance JointRateLawCovariance(const JointRateLawFit& joint, std::size_t k) {
  if (k >= joint.flow_types.size()) {
    throw std::out_of_range("JointRateLawCovariance: no flow type " + std::to_string(k));
  }
  const auto& cov = joint.estimate.covariance;
  const std::size_t n = 1 + 2 * joint.flow_types.size();
  if (joint.kind != RateLawKind::kPower || cov.size() != n) return {};
  // (μ_c[k], A[k], α) in the joint order (α, μ_c[0], A[0], μ_c[1], A[1], ...).
  const std::size_t idx[3] = {1 + 2 * k, 2 + 2 * k, 0};
  double c[3][3];
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) c[i][j] = cov[idx[i]][idx[j]];
  return PowerLawCovariance(c);
}

std::optional<constitutive::MuWithUncertainty> PowerLawBand(const constitutive::PowerLaw& law,
                                                            const ParameterCovariance& covariance,
                                                            double inertial_number) {
  if (covariance.Empty()) return std::nullopt;
  return constitutive::MuUncertainty(constitutive::RheologyModel::Separable(EnvelopeKind::kDp, law),
                                     covariance, inertial_number, 0.0);
}

std::optional<constitutive::MuWithUncertainty> EnvelopeBand(const EnvelopeFitAtI& fit,
                                                            double lode_angle) {
  if (!fit.ok) return std::nullopt;
  const auto& est = fit.estimate;
  const std::size_t n = est.parameters.size();
  std::vector<double> p, cov;
  for (const auto& q : est.parameters) p.push_back(q.value);
  if (est.covariance.size() == n && n > 0) {
    for (const auto& row : est.covariance) cov.insert(cov.end(), row.begin(), row.end());
  } else if (n == 1 && std::isfinite(est.parameters[0].standard_error)) {
    cov = {est.parameters[0].standard_error * est.parameters[0].standard_error};
  } else {
    return std::nullopt;
  }
  constitutive::MuWithUncertainty out;
  out.mu = fit.Envelope().Mu(lode_angle);
  out.stddev = constitutive::DeltaMethodStddev(
      [&](const std::vector<double>& q) { return EnvelopeOf(fit.kind, q).Mu(lode_angle); }, p, cov);
  return out;
}

std::optional<constitutive::MuWithUncertainty> ModelBand(const constitutive::MaterialModel& model,
                                                         double inertial_number,
                                                         double lode_angle) {
  if (model.covariance.Empty()) return std::nullopt;
  return constitutive::MuUncertainty(model.rheology, model.covariance, inertial_number, lode_angle);
}

}  // namespace lode::calibration::figures
