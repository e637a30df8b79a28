// Statistical inefficiency and automated equilibration detection (equilibration.hpp) on
// synthetic AR(1) series, whose inefficiency g = (1 + φ)/(1 − φ) and standard error of the
// mean sqrt(σ² g / n), σ² = σ_e² / (1 − φ²), are known; time-series rows (time_series.hpp).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <vector>

#include "lode/dem/equilibration.hpp"
#include "lode/dem/time_series.hpp"

namespace {

using lode::dem::DetectEquilibration;
using lode::dem::StatisticalInefficiency;
using lode::dem::WindowStatistics;

// x_t = φ x_{t−1} + e_t, e ~ N(0, 1), started from the stationary distribution.
std::vector<double> Ar1(double phi, std::size_t n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> e(0.0, 1.0);
  std::vector<double> x(n);
  x[0] = e(rng) / std::sqrt(1.0 - phi * phi);
  for (std::size_t t = 1; t < n; ++t) x[t] = phi * x[t - 1] + e(rng);
  return x;
}

double TrueInefficiency(double phi) {
  return (1.0 + phi) / (1.0 - phi);
}
double TrueStandardError(double phi, std::size_t n) {
  return std::sqrt(TrueInefficiency(phi) / (1.0 - phi * phi) / static_cast<double>(n));
}

// The same estimator written the slow way: every autocovariance by direct summation.
double BruteForceInefficiency(const std::vector<double>& x) {
  const std::size_t n = x.size();
  double mean = 0.0;
  for (double v : x) mean += v;
  mean /= static_cast<double>(n);
  auto c = [&](std::size_t lag) {
    double s = 0.0;
    for (std::size_t i = 0; i + lag < n; ++i) s += (x[i] - mean) * (x[i + lag] - mean);
    return s / static_cast<double>(n);
  };
  const double c0 = c(0);
  double sum = 0.0, previous = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; 2 * k + 1 < n; ++k) {
    double gamma = (c(2 * k) + c(2 * k + 1)) / c0;
    if (!(gamma > 0.0)) break;
    gamma = std::min(gamma, previous);
    previous = gamma;
    sum += gamma;
  }
  return std::max(1.0, 2.0 * sum - 1.0);
}

TEST(StatisticalInefficiency, MatchesAr1Truth) {
  for (double phi : {0.0, 0.5, 0.9}) {
    const std::size_t n = 200000;
    const std::vector<double> x = Ar1(phi, n, 11);
    const double g = StatisticalInefficiency(x);
    EXPECT_NEAR(g, TrueInefficiency(phi), 0.1 * TrueInefficiency(phi)) << phi;
    const double se = WindowStatistics(x, 0).standard_error;
    EXPECT_NEAR(se, TrueStandardError(phi, n), 0.2 * TrueStandardError(phi, n)) << phi;
  }
}

TEST(StatisticalInefficiency, LongCorrelationThroughTheFftPath) {
  // g ≈ 199: the Geyer sequence runs past the directly computed lags.
  const double phi = 0.99;
  const std::size_t n = 400000;
  const std::vector<double> x = Ar1(phi, n, 5);
  EXPECT_NEAR(StatisticalInefficiency(x), TrueInefficiency(phi), 0.2 * TrueInefficiency(phi));
  const double se = WindowStatistics(x, 0).standard_error;
  EXPECT_NEAR(se, TrueStandardError(phi, n), 0.2 * TrueStandardError(phi, n));
}

TEST(StatisticalInefficiency, EqualsTheBruteForceEstimator) {
  for (double phi : {0.3, 0.995}) {  // short (direct lags) and long (FFT) Geyer sequences
    const std::vector<double> x = Ar1(phi, 6000, 3);
    EXPECT_NEAR(StatisticalInefficiency(x), BruteForceInefficiency(x), 1e-9) << phi;
  }
}

TEST(StatisticalInefficiency, Extremes) {
  EXPECT_EQ(StatisticalInefficiency(std::vector<double>{}), 1.0);
  EXPECT_EQ(StatisticalInefficiency(std::vector<double>{1.0, 2.0, 3.0}), 1.0);
  EXPECT_EQ(StatisticalInefficiency(std::vector<double>(100, 0.7)), 1.0);  // constant
  // Anticorrelated (true g < 1): reported as 1, never below.
  EXPECT_EQ(StatisticalInefficiency(Ar1(-0.9, 10000, 2)), 1.0);
  // A linear ramp is one long correlation: g of the order of n.
  std::vector<double> ramp(1000);
  for (std::size_t i = 0; i < ramp.size(); ++i) ramp[i] = static_cast<double>(i);
  EXPECT_GT(StatisticalInefficiency(ramp), 100.0);
}

TEST(DetectEquilibration, FindsTheEndOfAKnownTransient) {
  // AR(1) noise (φ = 0.8, σ = 1.67) on an exponential transient of amplitude 10 σ and decay
  // length τ = 400 samples.
  const double phi = 0.8, tau = 400.0;
  const std::size_t n = 40000;
  std::vector<double> x = Ar1(phi, n, 7);
  const double sigma = 1.0 / std::sqrt(1.0 - phi * phi);
  for (std::size_t t = 0; t < n; ++t)
    x[t] += 10.0 * sigma * std::exp(-static_cast<double>(t) / tau);
  const auto r = DetectEquilibration(x);
  // The transient left in the window biases the mean by less than one standard error …
  double bias = 0.0;
  for (std::size_t t = r.start; t < n; ++t)
    bias += 10.0 * sigma * std::exp(-static_cast<double>(t) / tau);
  bias /= static_cast<double>(n - r.start);
  EXPECT_LT(bias, r.standard_error) << r.start;
  // … and no more than a few decay lengths of good data are thrown away.
  EXPECT_GE(static_cast<double>(r.start), 2.0 * tau);
  EXPECT_LE(static_cast<double>(r.start), 12.0 * tau);
  // Standard error within 20 % of the AR(1) truth for the window kept.
  const double truth = TrueStandardError(phi, n - r.start);
  EXPECT_NEAR(r.standard_error, truth, 0.2 * truth);
  EXPECT_NEAR(r.inefficiency, TrueInefficiency(phi), 0.2 * TrueInefficiency(phi));
  EXPECT_NEAR(r.effective_samples, static_cast<double>(n - r.start) / r.inefficiency, 1e-9);
}

TEST(DetectEquilibration, StationarySeriesKeepsAlmostEverything) {
  const std::vector<double> x = Ar1(0.5, 20000, 9);
  const auto r = DetectEquilibration(x);
  EXPECT_LT(r.start, x.size() / 10);
}

TEST(DetectEquilibration, HonoursTheFloorAndRejectsShortSeries) {
  std::vector<double> x = Ar1(0.5, 2000, 4);
  const auto r = DetectEquilibration(x, 1500);
  EXPECT_GE(r.start, 1500u);
  EXPECT_THROW(DetectEquilibration(x, 1997), std::invalid_argument);
  EXPECT_THROW(DetectEquilibration(std::vector<double>{1.0, 2.0}), std::invalid_argument);
  EXPECT_THROW(WindowStatistics(x, x.size()), std::invalid_argument);
}

TEST(TimeSeries, RowsAreMeansOfStrideSamplesAndSurviveACheckpoint) {
  EXPECT_EQ(lode::dem::SeriesStride(100.0), 1);
  EXPECT_EQ(lode::dem::SeriesStride(1000.0), 1);
  EXPECT_EQ(lode::dem::SeriesStride(2500.0), 2);
  lode::dem::TimeSeries s(2);
  Eigen::Matrix3d t = -Eigen::Matrix3d::Identity();
  t(0, 1) = t(1, 0) = 0.3;
  s.Add(10, 0.1, 1.0, t, 0.01, 4.0, 0.6);
  EXPECT_TRUE(s.Rows().empty());
  s.Add(20, 0.2, 2.0, 3.0 * t, 0.03, 5.0, 0.62);
  ASSERT_EQ(s.Rows().size(), 1u);
  const auto& r = s.Rows()[0];
  EXPECT_EQ(r.step, 20);
  EXPECT_DOUBLE_EQ(r.strain, 0.15);
  EXPECT_DOUBLE_EQ(r.Pressure(), 2.0);
  EXPECT_DOUBLE_EQ(r.coordination, 4.5);
  // μ = sqrt(J2)/P of the mean stress: J2 = s_xy² = 0.36 → sqrt = 0.6, P = 2.
  EXPECT_NEAR(r.Mu(), 0.3, 1e-15);
  s.Add(30, 0.3, 3.0, t, 0.0, 4.0, 0.6);  // an open row
  lode::dem::TimeSeries copy;
  copy.SetState(s.GetState());
  copy.Add(40, 0.4, 4.0, t, 0.0, 4.0, 0.6);
  s.Add(40, 0.4, 4.0, t, 0.0, 4.0, 0.6);
  ASSERT_EQ(copy.Rows().size(), 2u);
  EXPECT_EQ(copy.GetState(), s.GetState());
  EXPECT_EQ(s.FirstRowAtOrAfter(0.2), 1u);
  const std::string csv = lode::dem::TimeSeriesCsv(s, "lode dem run ...");
  EXPECT_EQ(csv.rfind("# lode dem run time series", 0), 0u);
  EXPECT_NE(csv.find("\nstep,strain,time,mu,pressure,theta_sigma_deg,"), std::string::npos);
}

}  // namespace
