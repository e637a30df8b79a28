#pragma once
// 1σ bands of the fitted curves in the figures (docs/figures.md "Uncertainty bands"): the delta
// method of lode/constitutive/uncertainty.hpp (the one `lode eval --uncertainty` uses) applied
// to each fit's parameter covariance (ParameterEstimate::covariance, unscaled, fit.hpp). A fit
// without a covariance gets no band (std::nullopt), never a band of zero width.

#include <cstddef>
#include <optional>

#include "lode/calibration/fit.hpp"
#include "lode/constitutive/model_file.hpp"
#include "lode/constitutive/uncertainty.hpp"

namespace lode::calibration::figures {

// The covariance of a power-law fit μ_c + A I^α (RateLawFit::estimate: mu_c, A, alpha) under
// the names of the separable DP model (mu_txc.mu_c, mu_txc.A, mu_txc.alpha), whose μ(I, θ) is
// that power law at every θ. Empty when the fit has no covariance.
constitutive::ParameterCovariance RateLawCovariance(const RateLawFit& fit);

// The same for flow type k of the shared-α fit: the (μ_c[k], A[k], α) block of the joint
// covariance (JointRateLawFit::estimate: alpha, then mu_c[k], A[k] per flow type). Empty when
// the joint fit has no covariance or is not a power law; throws std::out_of_range for a bad k.
constitutive::ParameterCovariance JointRateLawCovariance(const JointRateLawFit& joint,
                                                         std::size_t k);

// μ and its 1σ of a power law with that covariance at I: constitutive::MuUncertainty of the
// separable DP model. std::nullopt when the covariance is empty.
std::optional<constitutive::MuWithUncertainty> PowerLawBand(
    const constitutive::PowerLaw& law, const constitutive::ParameterCovariance& covariance,
    double inertial_number);

// μ(θ) and its 1σ of an envelope fitted at one I (EnvelopeFitAtI::estimate: DP mu_txc; MC, MN,
// LD sin_phi; WW mu_txc, psi), θ in radians: constitutive::DeltaMethodStddev over the fitted
// parameters. The covariance is the estimate's matrix (Ceres', or the WW paper protocol's
// closed form for μ_TXC and Ψ = μ_TXE/μ_TXC, which share μ_TXC's error) or, for a one-parameter
// estimate without one (the other paper-protocol closed forms), its standard error squared,
// which is the whole 1 x 1 covariance. std::nullopt otherwise and when !fit.ok.
std::optional<constitutive::MuWithUncertainty> EnvelopeBand(const EnvelopeFitAtI& fit,
                                                            double lode_angle);

// μ(I, θ) and its 1σ of a model file's model with its parameter_covariance (MuUncertainty);
// std::nullopt when the model has no covariance.
std::optional<constitutive::MuWithUncertainty> ModelBand(const constitutive::MaterialModel& model,
                                                         double inertial_number, double lode_angle);

}  // namespace lode::calibration::figures
