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
LodeAngleMap test_map() {
  LodeAngleMap m;
  m.terms = 3;
  m.c = {-0.53, -0.28, 0.05};
  m.c_log_i = {-0.034, 0.02, 0.0};
  m.reference_inertial_number = 0.017;
  m.inertial_number_min = 1e-4;
  m.inertial_number_max = 1.0;
  return m;
}

std::vector<RheologyModel> models() {
  const PowerLaw c{0.3, 0.6, 0.5};
  return {
      RheologyModel::Separable(EnvelopeKind::kDp, c),
      RheologyModel::Separable(EnvelopeKind::kMn, c),
      RheologyModel::Separable(EnvelopeKind::kLd, c),
      RheologyModel::SeparableWillamWarnke(c, {0.24, 0.35, 0.6}),
      RheologyModel::PerFlowType(
          {{-kPiOver6, {0.3, 0.6, 0.5}}, {0.0, {0.26, 0.45, 0.55}}, {kPiOver6, {0.22, 0.3, 0.6}}})};
}

TensorialOptions mapped_options(Regularisation reg = Regularisation::kSqrtSum) {
  TensorialOptions o;
  o.lode_map = lc::LodeMap::kPolynomial;
  o.lode_map_polynomial = test_map();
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
    for (double I : {1e-5, 0.01, 10.0}) {
      EXPECT_EQ(m.XStress(-1.0, I), -1.0);
      EXPECT_EQ(m.XStress(1.0, I), 1.0);
      EXPECT_NEAR(m.ThetaStress(-kPiOver6, I), -kPiOver6, 1e-15);
      EXPECT_NEAR(m.ThetaStress(kPiOver6, I), kPiOver6, 1e-15);
    }
  }
  // the law: axisymmetric rates in random orientations give axisymmetric stress
  for (const RheologyModel& rh : models()) {
    const TensorialLaw law(rh, mapped_options());
    for (int t = 0; t < 50; ++t) {
      for (double th : {-kPiOver6, kPiOver6}) {
        const lc::PointResult r = law.Evaluate(lc::testing::random_rate(rng, 0.02, th), 0.8);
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
  const LodeAngleMap m = test_map();
  for (const RheologyModel& rh : models()) {
    const TensorialLaw law(rh, mapped_options());
    for (int t = 0; t < 100; ++t) {
      const double th = t == 0 ? 0.0 : ut(rng);
      const double e = std::pow(10.0, -3.5 + 3.0 * (t % 7) / 6.0);
      const Mat3 D = lc::testing::random_rate(rng, e, th);
      const lc::PointResult r = law.Evaluate(D, 0.7);
      ASSERT_FALSE(lc::IsError(r.status));
      const double ts = m.ThetaStress(th, r.inertial_number);
      const Mat3 s = lc::Deviator(r.stress);
      EXPECT_NEAR(r.lode_angle_stress, ts, 1e-9) << th;
      EXPECT_NEAR(lc::LodeAngleEigen(s), ts, 1e-8) << th;
      EXPECT_NEAR(r.mu, rh.Mu(r.inertial_number, ts), 1e-9 * r.mu);
      // |s| = mu P f(e) e (sqrt_sum: f e = e / sqrt(e^2 + er^2))
      EXPECT_NEAR(lc::ShearMagnitude(r.stress), r.mu * 0.7 * e / std::hypot(e, 1e-3), 1e-12 * r.mu);
      const Mat3 d = lc::Deviator(D);
      EXPECT_NEAR((s * d - d * s).norm() / (s.norm() * d.norm()), 0.0, 1e-10);  // coaxial
      EXPECT_GT((s.array() * d.array()).sum(), 0.0);  // dissipative (|theta_sigma - theta_D| < 60)
    }
  }
  // pure shear is shifted by the fitted amount, the sign the data show
  const TensorialLaw law(models()[1], mapped_options());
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
    for (const RheologyModel& rh : models()) {
      const TensorialLaw law(rh, mapped_options(reg));
      for (int t = 0; t < 10; ++t) {
        const double e = std::pow(10.0, -3.5 + 3.0 * t / 9.0);
        const double P = 0.3 + 0.2 * t;
        const double th = t == 0 ? 0.0 : ut(rng);  // t = 0: pure shear
        const Mat3 D = lc::testing::random_rate(rng, e, th);
        Tangent9 C;
        Mat3 dTdP;
        const lc::PointResult r = law.Evaluate(D, P, &C, &dTdP);
        ASSERT_FALSE(lc::IsError(r.status));
        const Tangent9 Cfd = lc::testing::fd_tangent(law, D, P, 1e-6 * D.cwiseAbs().maxCoeff());
        EXPECT_LT((C - Cfd).cwiseAbs().maxCoeff() / C.cwiseAbs().maxCoeff(), 2e-6)
            << lc::ToString(reg) << " e=" << e << " th=" << th;
        const double hp = 1e-6 * P;
        const Mat3 fdp =
            (law.Evaluate(D, P + hp).stress - law.Evaluate(D, P - hp).stress) / (2 * hp);
        EXPECT_LT((dTdP - fdp).cwiseAbs().maxCoeff(),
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
  for (const RheologyModel& rh : models()) {
    const TensorialLaw law(rh, mapped_options());
    for (double th : {-kPiOver6 + 1e-6, kPiOver6 - 1e-6, -kPiOver6 + 1e-4, kPiOver6 - 1e-4}) {
      const Mat3 D = lc::testing::random_rate(rng, 0.01, th);
      Tangent9 C;
      const lc::PointResult r = law.Evaluate(D, 1.0, &C);
      ASSERT_EQ(r.status, lc::PointStatus::kOk);
      ASSERT_TRUE(C.allFinite());
      const Tangent9 Cfd = lc::testing::fd_tangent(law, D, 1.0, 1e-9 * D.cwiseAbs().maxCoeff());
      EXPECT_LT((C - Cfd).cwiseAbs().maxCoeff() / C.cwiseAbs().maxCoeff(), 1e-5) << th;
    }
    for (double th : {-kPiOver6, kPiOver6}) {
      const Mat3 D = lc::testing::random_rate(rng, 0.01, th);
      Tangent9 C;
      law.Evaluate(D, 1.0, &C);
      ASSERT_TRUE(C.allFinite());
      const Tangent9 Cfd = lc::testing::fd_tangent(law, D, 1.0, 1e-8 * D.cwiseAbs().maxCoeff());
      EXPECT_LT((C - Cfd).cwiseAbs().maxCoeff() / C.cwiseAbs().maxCoeff(), 1e-5) << th;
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
  const TensorialLaw a(models()[1], q), b(models()[1], p);
  for (int t = 0; t < 20; ++t) {
    const Mat3 D = lc::testing::random_rate(rng, 0.01, -kPiOver6 + 0.05 * t);
    Tangent9 Ca, Cb;
    const lc::PointResult ra = a.Evaluate(D, 1.0, &Ca), rb = b.Evaluate(D, 1.0, &Cb);
    EXPECT_EQ(ra.stress, rb.stress);
    EXPECT_EQ(Ca, Cb);
    const double xd = std::sin(3 * ra.lode_angle_rate);
    EXPECT_NEAR(ra.lode_angle_stress, std::asin(xd - 0.4 * (1 - xd * xd)) / 3, 1e-12);
  }
}

TEST(LodeMap, InertialDependenceAndItsRange) {
  const LodeAngleMap m = test_map();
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
  LodeAngleMap m = test_map();
  EXPECT_TRUE(m.IsValid(&err)) << err;
  m.c[0] = -1.2;  // slope at x = -1 is 1 + 2 h(-1) < 0
  EXPECT_FALSE(m.IsValid(&err));
  EXPECT_NE(err.find("not monotone"), std::string::npos) << err;
  m = test_map();
  m.inertial_number_max = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(m.IsValid(&err));
  EXPECT_NE(err.find("inertial_number_range"), std::string::npos);
  m = test_map();
  m.c_log_i[0] = -0.3;  // monotone at I_ref, not at the ends of the range
  EXPECT_FALSE(m.IsValid(&err));
  EXPECT_TRUE(lc::QuadraticLodeMap(0.5).IsValid(&err));
  EXPECT_FALSE(lc::QuadraticLodeMap(0.51).IsValid(&err));
  TensorialOptions o = mapped_options();
  o.lode_map_polynomial.c[0] = -1.2;
  EXPECT_FALSE(o.IsValid(&err));
  EXPECT_THROW(TensorialLaw(models()[0], o), std::invalid_argument);
  EXPECT_EQ(lc::LodeMapFromString("polynomial"), lc::LodeMap::kPolynomial);
}

TEST(LodeMap, BatchEqualsSinglePoint) {
  std::mt19937_64 rng(36);
  const TensorialLaw law(models()[3], mapped_options());
  const std::size_t n = 70;
  std::vector<double> D(9 * n), P(n), T(9 * n), C(81 * n), CM(36 * n), ts(n);
  for (std::size_t p = 0; p < n; ++p) {
    const Mat3 d = lc::testing::random_rate(rng, 0.003 * (1 + p % 5),
                                            -kPiOver6 + kPiOver6 * 2.0 * p / (n - 1));
    for (int k = 0; k < 9; ++k) D[9 * p + k] = d(k / 3, k % 3);
    P[p] = 0.5 + 0.01 * p;
  }
  lc::BatchOutput out;
  out.stress = T.data();
  out.tangent = C.data();
  out.tangent_mandel = CM.data();
  out.lode_angle_stress = ts.data();
  EXPECT_EQ(law.EvaluateBatch(n, D.data(), P.data(), out), 0u);
  for (std::size_t p = 0; p < n; ++p) {
    Mat3 d;
    for (int k = 0; k < 9; ++k) d(k / 3, k % 3) = D[9 * p + k];
    Tangent9 c;
    const lc::PointResult r = law.Evaluate(d, P[p], &c);
    for (int k = 0; k < 9; ++k) EXPECT_EQ(T[9 * p + k], r.stress(k / 3, k % 3));
    for (int k = 0; k < 81; ++k) EXPECT_EQ(C[81 * p + k], c(k / 9, k % 9));
    const lc::Mandel6 m = lc::TangentToMandel(c);
    for (int k = 0; k < 36; ++k) EXPECT_EQ(CM[36 * p + k], m(k / 6, k % 6));
    EXPECT_EQ(ts[p], r.lode_angle_stress);
  }
}
