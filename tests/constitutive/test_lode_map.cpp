// The non-codirectional flow rule theta_sigma = g(theta_D; I) (lode_map.hpp) in the tensorial
// law: exactness at TXC/TXE, the stress direction, the analytic tangent against central
// differences (generic states, near and at the meridians, pure shear), dT/dP, validation.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "helpers.hpp"
#include "lode/constitutive/lode_map.hpp"
#include "lode/constitutive/tensorial.hpp"

namespace lc = lode::constitutive;
using lc::EnvelopeKind;
using lc::kPiOver6;
using lc::LodeAngleMap;
using lc::Mat3;
using lc::PowerLaw;
using lc::Regularisation;
using lc::RheologyModel;
using lc::Tangent9;
using lc::TensorialLaw;
using lc::TensorialOptions;

namespace {

// A three-term map with I-dependence in two coefficients, monotone over its range; its
// shift at pure shear is about -12 deg at I = 0.1 (what the DEM data show at mu_s = 0.3).
LodeAngleMap TestMap() {
  LodeAngleMap m;
  m.terms = 3;
  m.c = {-0.53, -0.28, 0.05};
  m.c_log_i = {-0.034, 0.02, 0.0};
  m.reference_inertial_number = 0.017;
  m.inertial_number_min = 1e-4;
  m.inertial_number_max = 1.0;
  return m;
}

std::vector<RheologyModel> Models() {
  const PowerLaw c{0.3, 0.6, 0.5};
  return {
      RheologyModel::Separable(EnvelopeKind::kDp, c),
      RheologyModel::Separable(EnvelopeKind::kMn, c),
      RheologyModel::Separable(EnvelopeKind::kLd, c),
      RheologyModel::SeparableWillamWarnke(c, {0.24, 0.35, 0.6}),
      RheologyModel::PerFlowType(
          {{-kPiOver6, {0.3, 0.6, 0.5}}, {0.0, {0.26, 0.45, 0.55}}, {kPiOver6, {0.22, 0.3, 0.6}}})};
}

TensorialOptions MappedOptions(Regularisation reg = Regularisation::kSqrtSum) {
  TensorialOptions o;
  o.lode_map = lc::LodeMap::kPolynomial;
  o.lode_map_polynomial = TestMap();
  o.regularisation = reg;
  o.reference_rate = 1e-3;
  return o;
}

}  // namespace

TEST(LodeMap, FixesTxcAndTxeExactlyForAnyCoefficients) {
  std::mt19937_64 rng(31);
  std::uniform_real_distribution<double> u(-0.3, 0.3);
  for (int t = 0; t < 200; ++t) {
    LodeAngleMap m;
    m.terms = 1 + t % 3;
    for (int k = 0; k < m.terms; ++k) m.c[k] = u(rng);
    for (double inertial : {1e-5, 0.01, 10.0}) {
      EXPECT_EQ(m.XStress(-1.0, inertial), -1.0);
      EXPECT_EQ(m.XStress(1.0, inertial), 1.0);
      EXPECT_NEAR(m.ThetaStress(-kPiOver6, inertial), -kPiOver6, 1e-15);
      EXPECT_NEAR(m.ThetaStress(kPiOver6, inertial), kPiOver6, 1e-15);
    }
  }
  // the law: axisymmetric rates in random orientations give axisymmetric stress
  for (const RheologyModel& rh : Models()) {
    const TensorialLaw law(rh, MappedOptions());
    for (int t = 0; t < 50; ++t) {
      for (double th : {-kPiOver6, kPiOver6}) {
        const lc::PointResult r = law.Evaluate(lc::testing::RandomRate(rng, 0.02, th), 0.8);
        ASSERT_EQ(r.status, lc::PointStatus::kOk);
        EXPECT_NEAR(r.lode_angle_stress, th, 2e-8);
        EXPECT_NEAR(lc::LodeAngleEigen(lc::Deviator(r.stress)), th, 2e-8);
      }
    }
  }
}

TEST(LodeMap, StressTakesTheMappedLodeAngleCoaxially) {
  std::mt19937_64 rng(32);
  std::uniform_real_distribution<double> ut(-kPiOver6, kPiOver6);
  const LodeAngleMap m = TestMap();
  for (const RheologyModel& rh : Models()) {
    const TensorialLaw law(rh, MappedOptions());
    for (int t = 0; t < 100; ++t) {
      const double th = t == 0 ? 0.0 : ut(rng);
      const double e = std::pow(10.0, -3.5 + 3.0 * (t % 7) / 6.0);
      const Mat3 rate = lc::testing::RandomRate(rng, e, th);
      const lc::PointResult r = law.Evaluate(rate, 0.7);
      ASSERT_FALSE(lc::IsError(r.status));
      const double ts = m.ThetaStress(th, r.inertial_number);
      const Mat3 s = lc::Deviator(r.stress);
      EXPECT_NEAR(r.lode_angle_stress, ts, 1e-9) << th;
      EXPECT_NEAR(lc::LodeAngleEigen(s), ts, 1e-8) << th;
      EXPECT_NEAR(r.mu, rh.Mu(r.inertial_number, ts), 1e-9 * r.mu);
      // |s| = mu P f(e) e (sqrt_sum: f e = e / sqrt(e^2 + er^2))
      EXPECT_NEAR(lc::ShearMagnitude(r.stress), r.mu * 0.7 * e / std::hypot(e, 1e-3), 1e-12 * r.mu);
      const Mat3 d = lc::Deviator(rate);
      EXPECT_NEAR((s * d - d * s).norm() / (s.norm() * d.norm()), 0.0, 1e-10);  // coaxial
      EXPECT_GT((s.array() * d.array()).sum(), 0.0);  // dissipative (|theta_sigma - theta_D| < 60)
    }
  }
  // pure shear is shifted by the fitted amount, the sign the data show
  const TensorialLaw law(Models()[1], MappedOptions());
  const lc::PointResult r = law.Evaluate(lc::DeviatorFromLode(0.01, 0.0), 1.0);
  EXPECT_NEAR(r.lode_angle_stress, m.ThetaStress(0.0, r.inertial_number), 1e-12);
  EXPECT_LT(r.lode_angle_stress, -0.15);
}

TEST(LodeMap, TangentMatchesCentralDifferences) {
  // Generic states: max |C - C_fd| <= 2e-6 max |C| (FD step 1e-6 |D|), as for the identity map.
  std::mt19937_64 rng(33);
  std::uniform_real_distribution<double> ut(-0.97 * kPiOver6, 0.97 * kPiOver6);
  for (Regularisation reg :
       {Regularisation::kNone, Regularisation::kSqrtSum, Regularisation::kPapanastasiou}) {
    for (const RheologyModel& rh : Models()) {
      const TensorialLaw law(rh, MappedOptions(reg));
      for (int t = 0; t < 10; ++t) {
        const double e = std::pow(10.0, -3.5 + 3.0 * t / 9.0);
        const double pressure = 0.3 + 0.2 * t;
        const double th = t == 0 ? 0.0 : ut(rng);  // t = 0: pure shear
        const Mat3 rate = lc::testing::RandomRate(rng, e, th);
        Tangent9 tangent;
        Mat3 dt_dp;
        const lc::PointResult r = law.Evaluate(rate, pressure, &tangent, &dt_dp);
        ASSERT_FALSE(lc::IsError(r.status));
        const Tangent9 c_fd =
            lc::testing::FdTangent(law, rate, pressure, 1e-6 * rate.cwiseAbs().maxCoeff());
        EXPECT_LT((tangent - c_fd).cwiseAbs().maxCoeff() / tangent.cwiseAbs().maxCoeff(), 2e-6)
            << lc::ToString(reg) << " e=" << e << " th=" << th;
        const double hp = 1e-6 * pressure;
        const Mat3 fdp =
            (law.Evaluate(rate, pressure + hp).stress - law.Evaluate(rate, pressure - hp).stress) /
            (2 * hp);
        EXPECT_LT((dt_dp - fdp).cwiseAbs().maxCoeff(),
                  1e-6 * std::max(1.0, fdp.cwiseAbs().maxCoeff()))
            << lc::ToString(reg) << " e=" << e;
      }
    }
  }
}

TEST(LodeMap, TangentNearAndAtTxcAndTxe) {
  // theta_D within 1e-6 of -+pi/6 (FD step 1e-9 |D|, which keeps every perturbed state on the
  // same side of the meridian) and exactly on it (the law is C1 there: central differences
  // straddle the meridian and are first-order accurate, step 1e-8 |D|).
  std::mt19937_64 rng(34);
  for (const RheologyModel& rh : Models()) {
    const TensorialLaw law(rh, MappedOptions());
    for (double th : {-kPiOver6 + 1e-6, kPiOver6 - 1e-6, -kPiOver6 + 1e-4, kPiOver6 - 1e-4}) {
      const Mat3 rate = lc::testing::RandomRate(rng, 0.01, th);
      Tangent9 tangent;
      const lc::PointResult r = law.Evaluate(rate, 1.0, &tangent);
      ASSERT_EQ(r.status, lc::PointStatus::kOk);
      ASSERT_TRUE(tangent.allFinite());
      const Tangent9 c_fd =
          lc::testing::FdTangent(law, rate, 1.0, 1e-9 * rate.cwiseAbs().maxCoeff());
      EXPECT_LT((tangent - c_fd).cwiseAbs().maxCoeff() / tangent.cwiseAbs().maxCoeff(), 1e-5) << th;
    }
    for (double th : {-kPiOver6, kPiOver6}) {
      const Mat3 rate = lc::testing::RandomRate(rng, 0.01, th);
      Tangent9 tangent;
      law.Evaluate(rate, 1.0, &tangent);
      ASSERT_TRUE(tangent.allFinite());
      const Tangent9 c_fd =
          lc::testing::FdTangent(law, rate, 1.0, 1e-8 * rate.cwiseAbs().maxCoeff());
      EXPECT_LT((tangent - c_fd).cwiseAbs().maxCoeff() / tangent.cwiseAbs().maxCoeff(), 1e-5) << th;
    }
  }
}

TEST(LodeMap, QuadraticMapIsTheOneTermCase) {
  std::mt19937_64 rng(35);
  TensorialOptions q;
  q.lode_map = lc::LodeMap::kQuadratic;
  q.lode_map_kappa = -0.4;
  TensorialOptions p;
  p.lode_map = lc::LodeMap::kPolynomial;
  p.lode_map_polynomial = lc::QuadraticLodeMap(-0.4);
  const TensorialLaw a(Models()[1], q), b(Models()[1], p);
  for (int t = 0; t < 20; ++t) {
    const Mat3 rate = lc::testing::RandomRate(rng, 0.01, -kPiOver6 + 0.05 * t);
    Tangent9 c_a, c_b;
    const lc::PointResult ra = a.Evaluate(rate, 1.0, &c_a), rb = b.Evaluate(rate, 1.0, &c_b);
    EXPECT_EQ(ra.stress, rb.stress);
    EXPECT_EQ(c_a, c_b);
    const double xd = std::sin(3 * ra.lode_angle_rate);
    EXPECT_NEAR(ra.lode_angle_stress, std::asin(xd - 0.4 * (1 - xd * xd)) / 3, 1e-12);
  }
}

TEST(LodeMap, InertialDependenceAndItsRange) {
  const LodeAngleMap m = TestMap();
  // coefficients linear in ln I inside the range, constant outside it
  EXPECT_NE(m.ThetaStress(0.0, 1e-3), m.ThetaStress(0.0, 0.1));
  EXPECT_EQ(m.ThetaStress(0.0, 1e-6), m.ThetaStress(0.0, m.inertial_number_min));
  EXPECT_EQ(m.ThetaStress(0.0, 50.0), m.ThetaStress(0.0, m.inertial_number_max));
  const double l = std::log(0.1 / 0.017);
  const double h = (m.c[0] + m.c_log_i[0] * l);  // x_D = 0
  EXPECT_NEAR(m.XStress(0.0, 0.1), h, 1e-15);
}

TEST(LodeMap, Validation) {
  std::string err;
  LodeAngleMap m = TestMap();
  EXPECT_TRUE(m.IsValid(&err)) << err;
  m.c[0] = -1.2;  // slope at x = -1 is 1 + 2 h(-1) < 0
  EXPECT_FALSE(m.IsValid(&err));
  EXPECT_NE(err.find("not monotone"), std::string::npos) << err;
  m = TestMap();
  m.inertial_number_max = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(m.IsValid(&err));
  EXPECT_NE(err.find("inertial_number_range"), std::string::npos);
  m = TestMap();
  m.c_log_i[0] = -0.3;  // monotone at I_ref, not at the ends of the range
  EXPECT_FALSE(m.IsValid(&err));
  EXPECT_TRUE(lc::QuadraticLodeMap(0.5).IsValid(&err));
  EXPECT_FALSE(lc::QuadraticLodeMap(0.51).IsValid(&err));
  TensorialOptions o = MappedOptions();
  o.lode_map_polynomial.c[0] = -1.2;
  EXPECT_FALSE(o.IsValid(&err));
  EXPECT_THROW(TensorialLaw(Models()[0], o), std::invalid_argument);
  EXPECT_EQ(lc::LodeMapFromString("polynomial"), lc::LodeMap::kPolynomial);
}

TEST(LodeMap, BatchEqualsSinglePoint) {
  std::mt19937_64 rng(36);
  const TensorialLaw law(Models()[3], MappedOptions());
  const std::size_t n = 70;
  std::vector<double> rates(9 * n), pressures(n), stresses(9 * n), tangents(81 * n),
      mandel_tangents(36 * n), ts(n);
  for (std::size_t p = 0; p < n; ++p) {
    const Mat3 d =
        lc::testing::RandomRate(rng, 0.003 * (1 + p % 5), -kPiOver6 + kPiOver6 * 2.0 * p / (n - 1));
    for (int k = 0; k < 9; ++k) rates[9 * p + k] = d(k / 3, k % 3);
    pressures[p] = 0.5 + 0.01 * p;
  }
  lc::BatchOutput out;
  out.stress = stresses.data();
  out.tangent = tangents.data();
  out.tangent_mandel = mandel_tangents.data();
  out.lode_angle_stress = ts.data();
  EXPECT_EQ(law.EvaluateBatch(n, rates.data(), pressures.data(), out), 0u);
  for (std::size_t p = 0; p < n; ++p) {
    Mat3 d;
    for (int k = 0; k < 9; ++k) d(k / 3, k % 3) = rates[9 * p + k];
    Tangent9 c;
    const lc::PointResult r = law.Evaluate(d, pressures[p], &c);
    for (int k = 0; k < 9; ++k) EXPECT_EQ(stresses[9 * p + k], r.stress(k / 3, k % 3));
    for (int k = 0; k < 81; ++k) EXPECT_EQ(tangents[81 * p + k], c(k / 9, k % 9));
    const lc::Mandel6 m = lc::TangentToMandel(c);
    for (int k = 0; k < 36; ++k) EXPECT_EQ(mandel_tangents[36 * p + k], m(k / 6, k % 6));
    EXPECT_EQ(ts[p], r.lode_angle_stress);
  }
}
