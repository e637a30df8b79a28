// Recovery of known parameters from synthetic data: noise-free to 1e-8 relative, and with
// noise at the error level within 3 standard errors in >= 95 % of seeded trials (issue 6).
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "lode/calibration/dataset.hpp"
#include "lode/calibration/fit.hpp"
#include "lode/calibration/synthetic.hpp"
#include "lode/constitutive/rate_law.hpp"

namespace lc = lode::calibration;
namespace cst = lode::constitutive;
using cst::EnvelopeKind;

namespace {

constexpr double kPi = 3.14159265358979323846;

lc::Dataset DatasetOf(std::vector<lc::DatasetRow> rows) {
  lc::Dataset d;
  d.path = "synthetic.csv";
  int line = 2;
  for (auto& r : rows) r.source_line = line++;
  d.rows = std::move(rows);
  return d;
}

// The truth: a separable model of each kind (WW with two power laws, Psi within [1/2, 1]).
cst::RheologyModel Truth(EnvelopeKind kind) {
  if (kind == EnvelopeKind::kWw) {
    return cst::RheologyModel::SeparableWillamWarnke({0.35, 0.7, 0.55}, {0.3, 0.45, 0.6});
  }
  return cst::RheologyModel::Separable(kind, {0.3, 0.6, 0.5});
}

std::vector<double> TrueParameters(EnvelopeKind kind) {
  if (kind == EnvelopeKind::kWw) return {0.35, 0.7, 0.55, 0.3, 0.45, 0.6};
  return {0.3, 0.6, 0.5};
}

std::vector<lc::DatasetRow> SyntheticRows(const cst::RheologyModel& truth, bool noise,
                                          std::uint64_t seed, int replicas = 1) {
  lc::SyntheticDatasetOptions o;
  o.inertial_numbers = {0.003, 0.01, 0.03, 0.1};
  o.noise = noise;
  o.seed = seed;
  o.replicas = replicas;
  return lc::MakeSyntheticDataset(o,
                                  [&](double i, double theta, bool) { return truth.Mu(i, theta); });
}

}  // namespace

TEST(RateLawFit, NoiseFreeRecoveryTo1e8) {
  const cst::PowerLaw truth{0.35, 0.7, 0.6};
  std::vector<double> inertial_numbers{0.001, 0.003, 0.01, 0.03, 0.1, 0.3}, mu, se;
  for (double i : inertial_numbers) {
    mu.push_back(truth.Mu(i));
    se.push_back(0.005 * mu.back());
  }
  const auto f = lc::FitPowerLaw(inertial_numbers, mu, se, {});
  EXPECT_TRUE(f.estimate.converged);
  EXPECT_NEAR(f.law.mu_c / truth.mu_c, 1.0, 1e-8);
  EXPECT_NEAR(f.law.a / truth.a, 1.0, 1e-8);
  EXPECT_NEAR(f.law.alpha / truth.alpha, 1.0, 1e-8);
  EXPECT_LT(f.estimate.chi2, 1e-12);
  ASSERT_EQ(f.estimate.correlation.size(), 3u);
  EXPECT_NEAR(f.estimate.correlation[0][0], 1.0, 1e-12);
  // α is strongly correlated with μ_c and A (why it is hard): |ρ| well above 0.5.
  EXPECT_GT(std::fabs(f.estimate.correlation[0][2]), 0.5);
}

TEST(RateLawFit, NeedsThreeDistinctInertialNumbers) {
  EXPECT_THROW(lc::FitPowerLaw({0.01, 0.01, 0.1}, {0.4, 0.41, 0.5}, {0.01, 0.01, 0.01}, {}),
               lc::FitError);
  EXPECT_THROW(lc::FitPowerLaw({0.01, 0.1}, {0.4, 0.5}, {0.01, 0.01}, {}), lc::FitError);
  EXPECT_THROW(lc::FitPowerLaw({0.01, 0.1, 0.2}, {0.4, NAN, 0.5}, {0.01, 0.01, 0.01}, {}),
               lc::FitError);
}

TEST(RateLawFit, NoisyRecoveryWithinThreeStandardErrors) {
  const cst::PowerLaw truth{0.35, 0.7, 0.6};
  const std::vector<double> inertial_numbers{0.001, 0.003, 0.01, 0.03, 0.1, 0.3};
  const int trials = 40;
  int inside[3] = {0, 0, 0};
  for (int t = 0; t < trials; ++t) {
    // Noise from the synthetic generator (seeded): one pure-shear row per I.
    lc::SyntheticDatasetOptions o;
    o.inertial_numbers = inertial_numbers;
    o.lode_angles_deg = {0};
    o.simple_shear = false;
    o.noise = true;
    o.relative_mu_stderr = 0.01;
    o.seed = 100 + t;
    const auto rows =
        lc::MakeSyntheticDataset(o, [&](double i, double, bool) { return truth.Mu(i); });
    std::vector<double> ii, mu, se;
    for (const auto& r : rows) {
      ii.push_back(r.inertial_number);
      mu.push_back(r.mu);
      se.push_back(r.mu_stderr);
    }
    const auto f = lc::FitPowerLaw(ii, mu, se, {});
    const double truth_v[3] = {truth.mu_c, truth.a, truth.alpha};
    for (int k = 0; k < 3; ++k) {
      const auto& p = f.estimate.parameters[k];
      ASSERT_TRUE(std::isfinite(p.standard_error)) << p.name;
      if (std::fabs(p.value - truth_v[k]) <= 3 * p.standard_error) ++inside[k];
    }
  }
  for (int k = 0; k < 3; ++k) EXPECT_GE(inside[k], 0.95 * trials) << "parameter " << k;
}

class SurfaceRecovery : public ::testing::TestWithParam<EnvelopeKind> {};

TEST_P(SurfaceRecovery, NoiseFreeTo1e8) {
  const EnvelopeKind kind = GetParam();
  const auto rows = SyntheticRows(Truth(kind), false, 1);
  const auto s = lc::FitSurface(kind, rows, {});
  ASSERT_TRUE(s.ok) << s.error;
  const auto truth = TrueParameters(kind);
  ASSERT_EQ(s.estimate.parameters.size(), truth.size());
  for (size_t i = 0; i < truth.size(); ++i) {
    EXPECT_NEAR(s.estimate.parameters[i].value / truth[i], 1.0, 1e-8)
        << s.estimate.parameters[i].name;
  }
  EXPECT_LT(s.misfit.max_error, 1e-9);
  // The band is finite and small for noise-free data with 0.5 % errors.
  const auto p = s.Predict(0.03, -kPi / 6);
  EXPECT_NEAR(p.mu, Truth(kind).Mu(0.03, -kPi / 6), 1e-9);
  EXPECT_GT(p.standard_error, 0.0);
  EXPECT_LT(p.standard_error, 0.01 * p.mu);
}

TEST_P(SurfaceRecovery, PerIEnvelopesNoiseFreeTo1e8) {
  const EnvelopeKind kind = GetParam();
  const auto truth = Truth(kind);
  lc::FitOptions o;
  o.models = {kind};
  o.cost_evaluations = 0;
  const auto rep = lc::Fit(DatasetOf(SyntheticRows(truth, false, 2)), o);
  int checked = 0;
  for (const auto& e : rep.envelopes) {
    if (e.protocol != lc::FitProtocol::kLeastSquares) continue;
    ASSERT_TRUE(e.ok) << e.error;
    const auto env = truth.EnvelopeAt(e.inertial_number);
    EXPECT_NEAR(e.mu_txc / env.MuTxc(), 1.0, 1e-8) << "I = " << e.inertial_number;
    EXPECT_NEAR(e.psi / env.Psi(), 1.0, 1e-8) << "I = " << e.inertial_number;
    EXPECT_LT(e.misfit.max_error, 1e-9);
    ++checked;
  }
  EXPECT_EQ(checked, 4);
}

std::string KindLabel(const ::testing::TestParamInfo<EnvelopeKind>& p) {
  return std::string(cst::ToString(p.param));
}

INSTANTIATE_TEST_SUITE_P(AllModels, SurfaceRecovery,
                         ::testing::Values(EnvelopeKind::kDp, EnvelopeKind::kMc, EnvelopeKind::kWw,
                                           EnvelopeKind::kMn, EnvelopeKind::kLd),
                         KindLabel);

TEST(NoisySurfaceRecovery, WithinThreeStandardErrors) {
  // MN and WW surfaces, noise at the stated error level: each parameter within 3 standard
  // errors in >= 95 % of the trials, and the propagated band covers the true μ as often.
  for (EnvelopeKind kind : {EnvelopeKind::kMn, EnvelopeKind::kWw}) {
    const auto truth = Truth(kind);
    const auto tp = TrueParameters(kind);
    const int trials = 20;
    std::vector<int> inside(tp.size(), 0);
    int band_inside = 0;
    lc::FitOptions o;
    o.cost_evaluations = 0;
    for (int t = 0; t < trials; ++t) {
      const auto s = lc::FitSurface(kind, SyntheticRows(truth, true, 500 + t), o);
      ASSERT_TRUE(s.ok) << s.error;
      for (size_t k = 0; k < tp.size(); ++k) {
        const auto& p = s.estimate.parameters[k];
        if (std::fabs(p.value - tp[k]) <= 3 * p.standard_error) ++inside[k];
      }
      const auto pr = s.Predict(0.02, 0.1);
      if (std::fabs(pr.mu - truth.Mu(0.02, 0.1)) <= 3 * pr.standard_error) ++band_inside;
    }
    for (size_t k = 0; k < tp.size(); ++k) {
      EXPECT_GE(inside[k], 0.95 * trials) << cst::ToString(kind) << " parameter " << k;
    }
    EXPECT_GE(band_inside, 0.95 * trials) << cst::ToString(kind);
  }
}

TEST(JointRateLaw, SharedAlphaRecovered) {
  // μ = μ_c(θ) + A(θ) I^α with one α: the joint fit recovers α and every (μ_c, A).
  const double alpha = 0.45;
  auto mu_c = [](double th) { return 0.3 - 0.1 * std::sin(3 * th); };
  auto a = [](double th) { return 0.8 - 0.3 * std::sin(3 * th); };
  lc::SyntheticDatasetOptions o;
  o.inertial_numbers = {0.001, 0.003, 0.01, 0.03, 0.1};
  const auto rows = lc::MakeSyntheticDataset(
      o, [&](double i, double th, bool) { return mu_c(th) + a(th) * std::pow(i, alpha); });
  lc::FitOptions fo;
  fo.models = {EnvelopeKind::kDp};
  fo.cost_evaluations = 0;
  const auto rep = lc::Fit(DatasetOf(rows), fo);
  ASSERT_TRUE(rep.joint_rate_law_ok);
  EXPECT_NEAR(rep.joint_rate_law.alpha / alpha, 1.0, 1e-8);
  ASSERT_EQ(rep.joint_rate_law.flow_types.size(), 5u);
  for (const auto& f : rep.joint_rate_law.flow_types) {
    const double th = f.lode_angle_stress_deg_mean * kPi / 180;
    EXPECT_NEAR(f.law.mu_c / mu_c(th), 1.0, 1e-8) << f.flow_type;
    EXPECT_NEAR(f.law.a / a(th), 1.0, 1e-8) << f.flow_type;
  }
  // Per flow type fits include simple shear as its own flow type.
  bool have_ss = false;
  for (const auto& r : rep.rate_laws) have_ss |= r.simple_shear;
  EXPECT_TRUE(have_ss);
  // The per-flow-type model reproduces the nodes.
  const auto m = rep.joint_rate_law.Model();
  EXPECT_NEAR(m.Mu(0.01, -kPi / 6), mu_c(-kPi / 6) + a(-kPi / 6) * std::pow(0.01, alpha), 1e-8);
}
