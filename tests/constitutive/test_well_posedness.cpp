// Well-posedness criterion of Barker et al. (2015) and the Jop, Forterre & Pouliquen (2006)
// rate law: values computed by hand for the GDR MiDi glass-bead parameters, extremes.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "lode/constitutive/rate_law.hpp"
#include "lode/constitutive/well_posedness.hpp"

namespace cst = lode::constitutive;

namespace {

constexpr double kPi = 3.14159265358979323846;

// GDR MiDi (2004) / Jop et al. (2006) glass beads: mu_1 = tan 21°, mu_2 = tan 33°, I_0 = 0.279.
cst::JopLaw GlassBeads() {
  return {std::tan(21.0 * kPi / 180.0), std::tan(33.0 * kPi / 180.0), 0.279};
}

void Eval(const cst::JopLaw& l, double i, double* mu, double* n) {
  *mu = l.Mu(i);
  *n = l.IDmuDi(i);
}

}  // namespace

// Hand computation (outside lode, with a calculator):
//   mu_1 = tan 21° = 0.3838640, mu_2 = tan 33° = 0.6494076, Δμ = 0.2655436.
//   At I = 0.1: I/(I + I_0) = 0.1/0.379 = 0.2638522, mu = 0.3838640 + 0.2655436·0.2638522
//   = 0.4539283; I mu' = Δμ I I_0/(I + I_0)² = 0.2655436·0.0279/0.143641 = 0.0515775;
//   c = I mu'/mu = 0.1136251; D = 4c² − 4c + mu²(1 − c/2)²
//   = 0.0516428 − 0.4545004 + 0.2060509·0.8895961 = −0.2195544 < 0: well-posed.
//   At I = 0.001: mu = 0.3848124, c = 0.0024557, D = 0.1379185 > 0: ill-posed.
//   At I = 10: mu = 0.6422000, c = 0.0109186, D = 0.3647325 > 0: ill-posed.
//   Edges: D(I) = 0 solved by bisection in log I: I = 0.0194017 and I = 0.840272 (both where
//   c falls to the lower root c₋(mu) of the quadratic; c stays far below c₊ ≈ 0.95).
TEST(WellPosedness, JopGlassBeadsHandComputed) {
  const auto l = GlassBeads();
  double mu = 0, n = 0;
  Eval(l, 0.1, &mu, &n);
  EXPECT_NEAR(mu, 0.4539283, 1e-6);
  EXPECT_NEAR(n / mu, 0.1136251, 1e-6);
  EXPECT_NEAR(cst::BarkerDiscriminant(mu, n), -0.2195544, 1e-6);
  EXPECT_TRUE(cst::IsWellPosed(mu, n));
  Eval(l, 0.001, &mu, &n);
  EXPECT_NEAR(cst::BarkerDiscriminant(mu, n), 0.1379185, 1e-6);
  EXPECT_FALSE(cst::IsWellPosed(mu, n));
  Eval(l, 10.0, &mu, &n);
  EXPECT_NEAR(cst::BarkerDiscriminant(mu, n), 0.3647325, 1e-6);
  EXPECT_FALSE(cst::IsWellPosed(mu, n));

  const auto r =
      cst::WellPosedRanges([&](double i, double* m, double* d) { Eval(l, i, m, d); }, 1e-6, 10.0);
  ASSERT_EQ(r.size(), 1u);
  EXPECT_NEAR(r[0].min, 0.0194017, 1e-6);
  EXPECT_NEAR(r[0].max, 0.840272, 1e-5);
  EXPECT_TRUE(cst::RangeCovers(r, 0.02, 0.8));
  EXPECT_FALSE(cst::RangeCovers(r, 0.01, 0.8));
}

// The window of c = I mu'/mu: the roots of (4 + mu²/4) c² − (4 + mu²) c + mu² (exact at
// mu = 1: c± = (5 ± 4/√2)/8.5); none for mu >= √2; a Coulomb law (c = 0) is never well-posed.
TEST(WellPosedness, SlopeWindowRoots) {
  double lo = 0, hi = 0;
  ASSERT_TRUE(cst::BarkerSlopeWindow(1.0, &lo, &hi));
  EXPECT_NEAR(lo, (5.0 - 4.0 / std::sqrt(2.0)) / 8.5, 1e-14);
  EXPECT_NEAR(hi, (5.0 + 4.0 / std::sqrt(2.0)) / 8.5, 1e-14);
  EXPECT_NEAR(cst::BarkerDiscriminant(1.0, lo), 0.0, 1e-14);
  EXPECT_NEAR(cst::BarkerDiscriminant(1.0, hi), 0.0, 1e-14);
  // small mu: c₋ ≈ mu²/4 (no cancellation)
  ASSERT_TRUE(cst::BarkerSlopeWindow(1e-4, &lo, &hi));
  EXPECT_NEAR(lo / 2.5e-9, 1.0, 1e-6);
  EXPECT_FALSE(cst::BarkerSlopeWindow(std::sqrt(2.0) + 1e-9, &lo, &hi));
  EXPECT_FALSE(cst::IsWellPosed(0.5, 0.0));
  EXPECT_FALSE(cst::IsWellPosed(0.0, 0.1));
}

// A law well-posed nowhere, everywhere, and one with two windows are reported as such.
TEST(WellPosedness, RangesEdgeCases) {
  auto none = cst::WellPosedRanges(
      [](double, double* m, double* n) {
        *m = 0.5;
        *n = 0.0;
      },
      1e-3, 1.0);
  EXPECT_TRUE(none.empty());
  EXPECT_EQ(cst::FormatRanges(none), "none");
  // c = 0.2 at mu = 0.5 for every I: inside the window (c₋ ≈ 0.063, c₊ ≈ 0.94).
  auto all = cst::WellPosedRanges(
      [](double, double* m, double* n) {
        *m = 0.5;
        *n = 0.1;
      },
      1e-3, 1.0);
  ASSERT_EQ(all.size(), 1u);
  EXPECT_DOUBLE_EQ(all[0].min, 1e-3);
  EXPECT_DOUBLE_EQ(all[0].max, 1.0);
  EXPECT_THROW(cst::WellPosedRanges([](double, double*, double*) {}, 0.0, 1.0),
               std::invalid_argument);
}

// Jop law extremes: I -> 0, I >> 1, I_0 -> 0, and the inverse.
TEST(JopLaw, Extremes) {
  const auto l = GlassBeads();
  const double dm = l.mu_2 - l.mu_1;
  EXPECT_EQ(l.Mu(0.0), l.mu_1);
  EXPECT_EQ(l.Mu(-1.0), l.mu_1);
  EXPECT_NEAR(l.DmuDi(0.0), dm / l.i_0, 1e-15);
  EXPECT_EQ(l.IDmuDi(0.0), 0.0);
  EXPECT_NEAR(l.Mu(1e-12), l.mu_1 + dm * 1e-12 / l.i_0, 1e-18);
  EXPECT_NEAR(l.Mu(1e12), l.mu_2, 1e-12);
  EXPECT_NEAR(l.IDmuDi(1e12) * 1e12, dm * l.i_0, 1e-6);
  EXPECT_EQ(l.Mu(std::numeric_limits<double>::infinity()), l.mu_2);
  EXPECT_EQ(l.DmuDi(std::numeric_limits<double>::infinity()), 0.0);
  // I_0 -> 0: a step from mu_1 to mu_2 at I = 0+, derivatives finite.
  const cst::JopLaw step{0.3, 0.6, 1e-300};
  EXPECT_DOUBLE_EQ(step.Mu(1e-10), 0.6);
  EXPECT_TRUE(std::isfinite(step.IDmuDi(1e-10)));
  EXPECT_LT(step.IDmuDi(1e-10), 1e-280);
  // inverse
  for (double inertial : {1e-6, 1e-3, 0.1, 0.279, 3.0, 100.0}) {
    EXPECT_NEAR(l.InertialNumber(l.Mu(inertial)) / inertial, 1.0, 1e-9) << inertial;
  }
  EXPECT_EQ(l.InertialNumber(l.mu_1), 0.0);
  EXPECT_TRUE(std::isinf(l.InertialNumber(l.mu_2)));
  std::string err;
  EXPECT_TRUE(l.IsValid(&err));
  EXPECT_FALSE((cst::JopLaw{0.5, 0.4, 0.1}.IsValid(&err)));
  EXPECT_NE(err.find("mu_2"), std::string::npos);
  EXPECT_FALSE((cst::JopLaw{0.3, 0.4, 0.0}.IsValid(&err)));
}

// Analytic derivatives against central differences.
TEST(JopLaw, DerivativesMatchFiniteDifferences) {
  const auto l = GlassBeads();
  for (double inertial : {1e-5, 1e-3, 0.05, 0.279, 2.0, 50.0}) {
    const double h = 1e-4 * std::max(inertial, 1e-2);  // roundoff ~1e-16 mu/(h mu') below 1e-9
    const double fd = (l.Mu(inertial + h) - l.Mu(inertial - h)) / (2 * h);
    EXPECT_NEAR(l.DmuDi(inertial) / fd, 1.0, 1e-6) << inertial;
    EXPECT_NEAR(l.IDmuDi(inertial), inertial * l.DmuDi(inertial), 1e-15) << inertial;
  }
}
