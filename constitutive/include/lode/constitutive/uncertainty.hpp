#pragma once
// Parameter covariance of a separable μ(I, θ) model and the 1σ of μ at a point by the delta
// method (linear propagation, docs/conventions.md §5):
//   σ_μ² = gᵀ C g,  g_i = ∂μ(I, θ)/∂p_i,
// with g by central differences in each parameter (step 1e-6 max(|p_i|, 1e-3), one-sided where
// the parameter sits at 0). The parameters are the model file's, in this order:
//   power: mu_txc.mu_c, mu_txc.A, mu_txc.alpha [, mu_txe.mu_c, mu_txe.A, mu_txe.alpha (WW)]
//   jop:   mu_txc.mu_1, mu_txc.mu_2, mu_txc.I_0 [, mu_txe.mu_1, mu_txe.mu_2, mu_txe.I_0 (WW)]
// Only the separable form has them (what `lode fit` writes).

#include <functional>
#include <string>
#include <vector>

#include "lode/constitutive/rate_law.hpp"

namespace lode::constitutive {

struct ParameterCovariance {
  std::vector<std::string> parameters;  // names as above
  std::vector<double> matrix;           // n x n, row-major, symmetric
  bool Empty() const { return parameters.empty(); }
  // n names, n² finite entries, symmetric to 1e-12 relative, non-negative diagonal.
  bool IsValid(std::string* error) const;
};

// Names and values of a separable model's parameters (throws std::logic_error otherwise).
std::vector<std::string> SeparableParameterNames(const RheologyModel& model);
std::vector<double> SeparableParameters(const RheologyModel& model);
// The same model with other parameter values (throws std::invalid_argument if rejected).
RheologyModel WithSeparableParameters(const RheologyModel& model, const std::vector<double>& p);

// The delta method itself, for any scalar function f of parameters p with covariance C (n x n,
// row-major): sqrt(gᵀ C g) with g = ∂f/∂p by the differences above; a step that makes f throw
// std::invalid_argument (a parameter at the edge of its domain) is not taken (one-sided, or
// g_i = 0 when neither step is valid). MuUncertainty and the figures' 1σ bands
// of `lode report` use it. Throws std::invalid_argument when C is not n x n.
double DeltaMethodStddev(const std::function<double(const std::vector<double>&)>& f,
                         const std::vector<double>& parameters,
                         const std::vector<double>& covariance);

struct MuWithUncertainty {
  double mu = 0.0;
  double stddev = 0.0;  // 1σ of μ from the covariance
};
// Throws std::invalid_argument when the covariance's names differ from the model's.
MuWithUncertainty MuUncertainty(const RheologyModel& model, const ParameterCovariance& covariance,
                                double inertial_number, double lode_angle);

}  // namespace lode::constitutive
