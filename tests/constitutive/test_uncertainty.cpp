// Delta-method 1σ of μ(I, θ) against sampling of the parameter covariance (Monte Carlo with a
// fixed seed), and the model file's parameter_covariance round trip.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Dense>
#include <cmath>
#include <random>

#include "lode/constitutive/model_file.hpp"
#include "lode/constitutive/uncertainty.hpp"

namespace cst = lode::constitutive;

namespace {

constexpr double kPi = 3.14159265358979323846;

// A covariance with relative standard deviations `rel` of the parameters and correlations from
// a fixed random matrix (symmetric positive definite by construction: A Aᵀ normalised).
cst::ParameterCovariance CovarianceFor(const cst::RheologyModel& m, double rel) {
  const auto p = cst::SeparableParameters(m);
  const int n = static_cast<int>(p.size());
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::MatrixXd factor(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) factor(i, j) = u(rng) + (i == j ? 1.5 : 0.0);
  Eigen::MatrixXd spd = factor * factor.transpose();
  Eigen::VectorXd d = spd.diagonal().cwiseSqrt();
  cst::ParameterCovariance c;
  c.parameters = cst::SeparableParameterNames(m);
  c.matrix.resize(n * n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      c.matrix[i * n + j] = spd(i, j) / (d(i) * d(j)) * rel * p[i] * rel * p[j];
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < i; ++j) c.matrix[j * n + i] = c.matrix[i * n + j];
  return c;
}

// Sample standard deviation of μ over `samples` parameter draws from N(p, C).
double SampledStddev(const cst::RheologyModel& m, const cst::ParameterCovariance& c,
                     double inertial, double theta, int samples, std::uint64_t seed) {
  const auto p = cst::SeparableParameters(m);
  const int n = static_cast<int>(p.size());
  Eigen::MatrixXd cov(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) cov(i, j) = c.matrix[i * n + j];
  const Eigen::MatrixXd chol = cov.llt().matrixL();
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> z(0.0, 1.0);
  double s = 0, ss = 0;
  for (int k = 0; k < samples; ++k) {
    Eigen::VectorXd e(n);
    for (int i = 0; i < n; ++i) e(i) = z(rng);
    const Eigen::VectorXd q = chol * e;
    std::vector<double> pk = p;
    for (int i = 0; i < n; ++i) pk[i] += q(i);
    const double mu = cst::WithSeparableParameters(m, pk).Mu(inertial, theta);
    s += mu;
    ss += mu * mu;
  }
  const double mean = s / samples;
  return std::sqrt((ss - samples * mean * mean) / (samples - 1));
}

}  // namespace

// N = 40000 draws: the sample standard deviation of a (near-)normal μ has a relative standard
// error 1/sqrt(2(N − 1)) = 0.35 %; the tolerance is 5 of those (1.8 %). The parameters' relative
// spread (1 %) keeps the second-order (non-linear) part of μ below 1e-3 of the first.
TEST(Uncertainty, DeltaMethodMatchesSampling) {
  const int draws = 40000;
  const double tol = 5.0 / std::sqrt(2.0 * (draws - 1));
  const std::vector<cst::RheologyModel> models{
      cst::RheologyModel::SeparableWillamWarnke({0.35, 0.7, 0.55}, {0.3, 0.45, 0.6}),
      cst::RheologyModel::Separable(cst::EnvelopeKind::kMn, cst::PowerLaw{0.3, 0.6, 0.5}),
      cst::RheologyModel::SeparableJop(cst::EnvelopeKind::kDp, cst::JopLaw{0.38, 0.65, 0.279}),
      cst::RheologyModel::SeparableWillamWarnkeJop(cst::JopLaw{0.4, 0.7, 0.2},
                                                   cst::JopLaw{0.33, 0.55, 0.3})};
  int k = 0;
  for (const auto& m : models) {
    const auto c = CovarianceFor(m, 0.01);
    for (double inertial : {0.003, 0.05}) {
      for (double th : {-kPi / 6, 0.1, kPi / 6}) {
        const auto u = cst::MuUncertainty(m, c, inertial, th);
        EXPECT_DOUBLE_EQ(u.mu, m.Mu(inertial, th));
        ASSERT_GT(u.stddev, 0.0);
        const double sampled = SampledStddev(m, c, inertial, th, draws, 1000 + k++);
        EXPECT_NEAR(u.stddev / sampled, 1.0, tol)
            << "model " << k << " I " << inertial << " th " << th;
      }
    }
  }
}

// A zero covariance gives 0; a covariance of another model is rejected.
TEST(Uncertainty, ZeroAndMismatchedCovariance) {
  const auto m =
      cst::RheologyModel::Separable(cst::EnvelopeKind::kDp, cst::PowerLaw{0.3, 0.6, 0.5});
  cst::ParameterCovariance c;
  c.parameters = cst::SeparableParameterNames(m);
  c.matrix.assign(9, 0.0);
  EXPECT_EQ(cst::MuUncertainty(m, c, 0.01, 0.0).stddev, 0.0);
  const auto jop =
      cst::RheologyModel::SeparableJop(cst::EnvelopeKind::kDp, cst::JopLaw{0.3, 0.6, 0.3});
  EXPECT_THROW(cst::MuUncertainty(jop, c, 0.01, 0.0), std::invalid_argument);
  c.matrix[1] = 1e-4;  // not symmetric
  EXPECT_THROW(cst::MuUncertainty(m, c, 0.01, 0.0), std::invalid_argument);
}

// The model file carries the covariance and the Jop law; both read back exactly.
TEST(Uncertainty, ModelFileRoundTrip) {
  const auto r = cst::RheologyModel::SeparableWillamWarnkeJop(cst::JopLaw{0.4, 0.7, 0.2},
                                                              cst::JopLaw{0.33, 0.55, 0.3});
  cst::MaterialModel m(r);
  m.covariance = CovarianceFor(r, 0.02);
  const std::string text = cst::ToJson(m);
  EXPECT_NE(text.find("\"law\": \"jop\""), std::string::npos);
  const auto back = cst::ParseModelJson(text);
  EXPECT_EQ(back.rheology.GetRateLawKind(), cst::RateLawKind::kJop);
  EXPECT_EQ(back.covariance.parameters, m.covariance.parameters);
  EXPECT_EQ(back.covariance.matrix, m.covariance.matrix);
  for (double inertial : {0.0, 1e-3, 0.1, 3.0}) {
    EXPECT_EQ(back.rheology.Mu(inertial, 0.2), r.Mu(inertial, 0.2));
  }
  // A covariance that names other parameters is an error naming the field.
  std::string bad = text;
  const auto pos = bad.find("mu_txc.mu_2");
  ASSERT_NE(pos, std::string::npos);
  bad.replace(pos, 11, "mu_txc.mu_9");
  try {
    cst::ParseModelJson(bad);
    FAIL() << "accepted a covariance with wrong names";
  } catch (const cst::ModelFileError& e) {
    EXPECT_EQ(e.Field(), "parameter_covariance.parameters");
  }
}
