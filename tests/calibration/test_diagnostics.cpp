// Fit diagnostics on synthetic data made to be unconstrained (a narrow I range, a parameter
// pinned at its bound, errors misstated), the χ² quantiles, and model selection skipping fits
// with a warning.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "lode/calibration/diagnostics.hpp"
#include "lode/calibration/fit.hpp"
#include "lode/calibration/synthetic.hpp"
#include "lode/constitutive/rate_law.hpp"

namespace lc = lode::calibration;
namespace cst = lode::constitutive;
using lc::FitWarningKind;

namespace {

bool Has(const lc::ParameterEstimate& e, FitWarningKind k) {
  return std::any_of(e.warnings.begin(), e.warnings.end(),
                     [&](const lc::FitWarning& w) { return w.kind == k; });
}

std::string Lines(const lc::ParameterEstimate& e) {
  std::string s;
  for (const auto& l : lc::WarningLines(e)) s += l + "\n";
  return s.empty() ? "(no warnings)" : s;
}

// μ = 0.3 + 0.6 I^0.5 at the given I with 0.5 % standard errors, noise N(0, se) from `seed`
// scaled by `noise_scale` (1: errors stated truly).
struct Points {
  std::vector<double> inertial_numbers, mu, se;
};
Points PowerLawPoints(const std::vector<double>& inertial_numbers, double noise_scale,
                      unsigned seed, const cst::PowerLaw& truth = {0.3, 0.6, 0.5}) {
  Points p;
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n(0.0, 1.0);
  for (double i : inertial_numbers) {
    const double m = truth.Mu(i);
    const double se = 0.005 * m;
    p.inertial_numbers.push_back(i);
    p.mu.push_back(m + noise_scale * se * n(rng));
    p.se.push_back(se);
  }
  return p;
}

std::vector<double> LogSpaced(double lo, double hi, int n) {
  std::vector<double> v;
  for (int i = 0; i < n; ++i) v.push_back(lo * std::pow(hi / lo, i / double(n - 1)));
  return v;
}

}  // namespace

// χ² quantiles against tabulated values (10 dof: 1.479 and 29.588; 1 dof: 1.571e-6 and 10.828).
TEST(Diagnostics, Chi2QuantilesMatchTables) {
  const auto q10 = lc::Chi2Quantiles(10, 0.001);
  EXPECT_NEAR(q10.lower, 1.479, 1e-3);
  EXPECT_NEAR(q10.upper, 29.588, 1e-3);
  const auto q1 = lc::Chi2Quantiles(1, 0.001);
  EXPECT_NEAR(q1.lower, 1.571e-6, 1e-9);
  EXPECT_NEAR(q1.upper, 10.828, 1e-3);
  EXPECT_THROW(lc::Chi2Quantiles(0, 0.001), std::invalid_argument);
}

// A well-constrained fit (four decades of I, true errors) has no warning.
TEST(Diagnostics, WellConstrainedFitHasNoWarning) {
  const auto p = PowerLawPoints(LogSpaced(1e-4, 1.0, 16), 1.0, 7);
  const auto f = lc::FitPowerLaw(p.inertial_numbers, p.mu, p.se, {});
  EXPECT_TRUE(f.estimate.warnings.empty()) << Lines(f.estimate);
  EXPECT_NE(f.estimate.solver_log.find("ceres:"), std::string::npos);
  EXPECT_NE(f.estimate.solver_log.find("nlopt:"), std::string::npos);
}

// A narrow I range (a factor 1.5 in I): μ_c, A and α are not separately identified.
TEST(Diagnostics, NarrowInertialRangeWarnsCorrelationAndStderr) {
  const auto p = PowerLawPoints(LogSpaced(0.02, 0.03, 6), 1.0, 3);
  const auto f = lc::FitPowerLaw(p.inertial_numbers, p.mu, p.se, {});
  EXPECT_TRUE(Has(f.estimate, FitWarningKind::kHighCorrelation)) << Lines(f.estimate);
  EXPECT_TRUE(Has(f.estimate, FitWarningKind::kLargeRelativeStderr)) << Lines(f.estimate);
  // The same thresholds, loosened past what the fit shows, give no such warning.
  lc::FitOptions loose;
  loose.correlation_limit = 1.0;
  loose.relative_stderr_limit = 1e30;
  const auto g = lc::FitPowerLaw(p.inertial_numbers, p.mu, p.se, loose);
  EXPECT_FALSE(Has(g.estimate, FitWarningKind::kHighCorrelation)) << Lines(g.estimate);
  EXPECT_FALSE(Has(g.estimate, FitWarningKind::kLargeRelativeStderr)) << Lines(g.estimate);
}

// The data want α = 2 but the search box stops at α = 1: α is pinned at its bound.
TEST(Diagnostics, ParameterPinnedAtBound) {
  const auto p = PowerLawPoints(LogSpaced(1e-3, 1.0, 12), 1.0, 11, {0.3, 0.6, 2.0});
  lc::FitOptions o;
  o.alpha_max = 1.0;
  const auto f = lc::FitPowerLaw(p.inertial_numbers, p.mu, p.se, o);
  EXPECT_DOUBLE_EQ(f.law.alpha, 1.0);
  ASSERT_TRUE(Has(f.estimate, FitWarningKind::kAtBound)) << Lines(f.estimate);
  bool names_alpha = false;
  for (const auto& w : f.estimate.warnings) {
    if (w.kind == FitWarningKind::kAtBound && w.message.find("alpha") != std::string::npos &&
        w.message.find("upper") != std::string::npos)
      names_alpha = true;
  }
  EXPECT_TRUE(names_alpha) << Lines(f.estimate);
  // The model misses the data too: χ² far above its 99.9 % quantile.
  EXPECT_TRUE(Has(f.estimate, FitWarningKind::kChi2TooHigh)) << Lines(f.estimate);
}

// Errors overstated (noise-free data) and understated (noise 10x the stated error).
TEST(Diagnostics, ReducedChi2FarFromOne) {
  const auto inertial_numbers = LogSpaced(1e-4, 1.0, 16);
  const auto exact = PowerLawPoints(inertial_numbers, 0.0, 1);
  const auto f = lc::FitPowerLaw(exact.inertial_numbers, exact.mu, exact.se, {});
  EXPECT_TRUE(Has(f.estimate, FitWarningKind::kChi2TooLow)) << Lines(f.estimate);
  EXPECT_FALSE(Has(f.estimate, FitWarningKind::kChi2TooHigh));
  const auto loud = PowerLawPoints(inertial_numbers, 10.0, 1);
  const auto g = lc::FitPowerLaw(loud.inertial_numbers, loud.mu, loud.se, {});
  EXPECT_TRUE(Has(g.estimate, FitWarningKind::kChi2TooHigh)) << Lines(g.estimate);
  EXPECT_FALSE(Has(g.estimate, FitWarningKind::kChi2TooLow));
}

TEST(Diagnostics, NotConverged) {
  const auto p = PowerLawPoints(LogSpaced(1e-4, 1.0, 16), 1.0, 7);
  lc::FitOptions o;
  o.max_iterations = 1;
  o.alpha_global_evaluations = 10;
  const auto f = lc::FitPowerLaw(p.inertial_numbers, p.mu, p.se, o);
  EXPECT_FALSE(f.estimate.converged);
  EXPECT_TRUE(Has(f.estimate, FitWarningKind::kNotConverged)) << Lines(f.estimate);
}

// Diagnose alone, on a hand-made estimate: every rule and its threshold.
TEST(Diagnostics, RulesOnAHandMadeEstimate) {
  lc::ParameterEstimate e;
  e.parameters = {{"a", 1.0, 0.1}, {"b", 0.0, 0.01}, {"c", 2.0, 1.5}};
  e.lower = {0.0, 0.0, -1.0};
  e.upper = {5.0, 1.0, 3.0};
  e.correlation = {{1, 0.5, -0.995}, {0.5, 1, 0.2}, {-0.995, 0.2, 1}};
  e.covariance = e.correlation;  // not used by the rules, only its presence
  e.chi2 = 10.0;
  e.dof = 10;
  e.converged = true;
  lc::Diagnose(&e, {});
  // b at its lower bound (0), |corr(a, c)| = 0.995, c: 75 % and b: infinite relative stderr.
  int bound = 0, corr = 0, rel = 0;
  for (const auto& w : e.warnings) {
    bound += w.kind == FitWarningKind::kAtBound;
    corr += w.kind == FitWarningKind::kHighCorrelation;
    rel += w.kind == FitWarningKind::kLargeRelativeStderr;
  }
  EXPECT_EQ(bound, 1) << Lines(e);
  EXPECT_EQ(corr, 1) << Lines(e);
  EXPECT_EQ(rel, 2) << Lines(e);
  EXPECT_EQ(e.warnings.size(), 4u) << Lines(e);
  // No covariance although requested: named.
  e.covariance.clear();
  e.correlation.clear();
  lc::Diagnose(&e, {});
  EXPECT_TRUE(Has(e, FitWarningKind::kNoCovariance)) << Lines(e);
}

// Model selection skips fits with a warning unless allowed: noise-free data make every fit's
// χ² improbably small (chi2_too_low).
TEST(Diagnostics, SelectionSkipsFitsWithWarnings) {
  const auto truth = cst::RheologyModel::SeparableWillamWarnke({0.35, 0.7, 0.55}, {0.3, 0.45, 0.6});
  lc::SyntheticDatasetOptions so;
  lc::Dataset d;
  d.path = "synthetic.csv";
  d.rows = lc::MakeSyntheticDataset(so, [&](double i, double th, bool) { return truth.Mu(i, th); });
  lc::FitOptions o;
  o.cost_evaluations = 0;
  o.models = {cst::EnvelopeKind::kDp, cst::EnvelopeKind::kWw};
  const auto strict = lc::SelectModel(d, o, 1.0);
  EXPECT_FALSE(strict.ok) << strict.reason;
  EXPECT_NE(strict.reason.find("without a fit warning"), std::string::npos) << strict.reason;
  for (const auto& c : strict.candidates) {
    EXPECT_GT(c.warnings, 0);
    EXPECT_FALSE(c.qualifies);
  }
  o.allow_warnings = true;
  const auto allowed = lc::SelectModel(d, o, 1.0);
  EXPECT_TRUE(allowed.ok) << allowed.reason;
}
