// Berendsen barostat law, its cap and the docs/conventions.md §3 T_B schedule; block averages.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "lode/dem/barostat.hpp"
#include "lode/dem/block_average.hpp"

namespace {

using lode::dem::BarostatSchedule;
using lode::dem::BerendsenBarostat;
using lode::dem::BlockAverager;

TEST(BerendsenBarostat, FollowsTheSpecLawBelowTheCap) {
  BerendsenBarostat::Options o;
  o.target_pressure = 1e-5;
  o.max_rate_factor = 1e9;  // cap out of the way
  o.max_linear_step = 0.05;
  BerendsenBarostat b(o);
  const double dt = 0.02, tb = 50.0;
  for (double ratio : {0.5, 0.9, 1.0, 1.1, 2.0}) {
    const double s = b.LinearScale(ratio * 1e-5, dt, tb, 1.0);
    EXPECT_NEAR(s * s * s, 1.0 + (ratio - 1.0) * dt / tb, 1e-14) << ratio;
  }
  // Over-pressure expands, under-pressure compresses.
  EXPECT_GT(b.LinearScale(2e-5, dt, tb, 1.0), 1.0);
  EXPECT_LT(b.LinearScale(0.5e-5, dt, tb, 1.0), 1.0);
  EXPECT_EQ(b.LinearScale(1e-5, dt, tb, 1.0), 1.0);
}

TEST(BerendsenBarostat, CapsThePerStepChange) {
  BerendsenBarostat::Options o;
  o.target_pressure = 1e-5;
  o.max_rate_factor = 2.0;
  o.max_linear_step = 1e-3;
  BerendsenBarostat b(o);
  const double dt = 0.02, rate = 3e-4;
  // Huge over-pressure at T_B = 0.2 τ: raw law would expand by tens of percent.
  EXPECT_DOUBLE_EQ(b.LinearScale(1e-2, dt, 0.2, rate), 1.0 + 2.0 * rate * dt);
  // Zero pressure (loose start) compresses at the cap, never flips sign or NaNs.
  EXPECT_DOUBLE_EQ(b.LinearScale(0.0, dt, 0.01, rate), 1.0 - 2.0 * rate * dt);
  // Absolute ceiling for very fast flows.
  EXPECT_DOUBLE_EQ(b.LinearScale(1e-2, dt, 0.2, 10.0), 1.0 + 1e-3);
  EXPECT_EQ(b.LinearScale(std::nan(""), dt, 0.2, rate), 1.0);
  std::string err;
  o.max_linear_step = 0.5;
  EXPECT_FALSE(o.IsValid(&err));
  EXPECT_FALSE(err.empty());
}

// The barostat drives a model "granular" pressure response P(V) = P_T (V0/V)^40 to target.
TEST(BerendsenBarostat, ConvergesOnAStiffModelResponse) {
  BerendsenBarostat::Options o;
  o.target_pressure = 1e-4;
  BerendsenBarostat b(o);
  BarostatSchedule sched;
  const double rate = 1e-3, dt = 0.02;
  double v = 1.2;  // start 20 % too loose: P ≈ 7e-4 P_T
  for (int step = 0; step < 200000; ++step) {
    const double p = 1e-4 * std::pow(1.0 / v, 40.0);
    const double s = b.LinearScale(p, dt, sched.TimeConstant(step > 50000, rate), rate);
    v *= s * s * s;
  }
  EXPECT_NEAR(v, 1.0, 1e-3);
}

TEST(BarostatSchedule, MatchesSpec) {
  BarostatSchedule s;
  EXPECT_DOUBLE_EQ(s.TimeConstant(false, 3e-4), 0.2);
  // T_B = 0.1 T_c, T_c = 0.1 ε̇^{-3/2}: ε̇ = 1e-4 → T_c = 1e5, T_B = 1e4.
  EXPECT_NEAR(s.TimeConstant(true, 1e-4), 1e4, 1e-6);
}

TEST(BlockAverager, MeanAndStandardErrorOfIndependentBlocks) {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> g(2.0, 0.5);
  const int blocks = 20, per_block = 400;
  BlockAverager avg(blocks, 2, 1.0, 3.0);
  for (int i = 0; i < blocks * per_block; ++i) {
    const double x = 1.0 + 2.0 * (i + 0.5) / (blocks * per_block);
    Eigen::VectorXd v(2);
    v << g(rng), 5.0;
    EXPECT_TRUE(avg.Add(x, v));
  }
  Eigen::VectorXd outside(2);
  outside << 1e9, 1e9;
  EXPECT_FALSE(avg.Add(3.0, outside));
  EXPECT_FALSE(avg.Add(0.99, outside));
  EXPECT_EQ(avg.Samples(), blocks * per_block);
  EXPECT_EQ(avg.FilledBlocks(), blocks);
  const Eigen::VectorXd m = avg.Mean();
  const Eigen::VectorXd se = avg.ComponentStandardErrors();
  const double expected_se = 0.5 / std::sqrt(blocks * per_block);
  EXPECT_NEAR(m[0], 2.0, 4.0 * expected_se);
  EXPECT_NEAR(se[0], expected_se, 0.4 * expected_se);  // sd of a 20-sample sd estimate ≈ 16 %
  EXPECT_DOUBLE_EQ(se[1], 0.0);
  // A derived quantity: ratio of the two components.
  const double se_ratio = avg.StandardError([](const Eigen::VectorXd& v) { return v[0] / v[1]; });
  EXPECT_NEAR(se_ratio, se[0] / 5.0, 1e-12);

  BlockAverager copy;
  copy.SetState(avg.GetState());
  EXPECT_EQ(copy.Mean(), avg.Mean());
}

}  // namespace
