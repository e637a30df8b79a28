// Tensorial law T = -P 1 + mu(I, theta) P d / eps_S and its tangent (envelopes.md §7, §7.1, T4).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "helpers.hpp"
#include "lode/constitutive/tensorial.hpp"

namespace lc = lode::constitutive;
using lc::Envelope;
using lc::EnvelopeKind;
using lc::kPiOver6;
using lc::Mat3;
using lc::PointStatus;
using lc::PowerLaw;
using lc::Regularisation;
using lc::RheologyModel;
using lc::Tangent9;
using lc::TensorialLaw;
using lc::TensorialOptions;
using lc::Vec3;

namespace {

struct Named {
  std::string name;
  RheologyModel model;
};

std::vector<Named> Models() {
  const PowerLaw c{0.3, 0.6, 0.5};
  std::vector<Named> v;
  v.push_back({"dp", RheologyModel::Separable(EnvelopeKind::kDp, c)});
  v.push_back({"mc", RheologyModel::Separable(EnvelopeKind::kMc, c)});
  v.push_back({"mn", RheologyModel::Separable(EnvelopeKind::kMn, c)});
  v.push_back({"ld", RheologyModel::Separable(EnvelopeKind::kLd, c)});
  v.push_back({"ww", RheologyModel::SeparableWillamWarnke(c, {0.24, 0.35, 0.6})});
  v.push_back({"per_flow_type", RheologyModel::PerFlowType({{-kPiOver6, {0.3, 0.6, 0.5}},
                                                            {0.0, {0.26, 0.45, 0.55}},
                                                            {kPiOver6, {0.22, 0.3, 0.6}}})});
  v.push_back({"lode_dependent_A",
               RheologyModel::LodeDependentA(Envelope::FromMuTxc(EnvelopeKind::kLd, 0.3), 0.6,
                                             Envelope::WillamWarnke(1.0, 0.7), 0.5)});
  return v;
}

double SigmaS(const Mat3& stress) {
  return lc::ShearMagnitude(stress);
}

}  // namespace

TEST(TensorialLaw, CodirectionalMagnitudeAndDissipation) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> ut(-kPiOver6, kPiOver6);
  TensorialOptions o;
  o.regularisation = Regularisation::kNone;
  o.grain_diameter = 1.3;
  o.grain_density = 2.0;
  for (const Named& m : Models()) {
    const TensorialLaw law(m.model, o);
    for (int t = 0; t < 200; ++t) {
      const double th = ut(rng);
      const double e = std::pow(10.0, -4.0 + 3.0 * (t % 7) / 6.0);
      const double pressure = 0.5 + (t % 5);
      const Mat3 rate = lc::testing::RandomRate(rng, e, th);
      const lc::PointResult r = law.Evaluate(rate, pressure);
      ASSERT_EQ(r.status, PointStatus::kOk) << m.name;
      const double inertial = e * 1.3 * std::sqrt(2.0 / pressure);
      EXPECT_NEAR(r.inertial_number, inertial, 1e-12 * inertial);
      EXPECT_NEAR(r.shear_rate, e, 1e-12 * e);
      EXPECT_NEAR(r.mu, m.model.Mu(inertial, th), 1e-7 * r.mu) << m.name;  // theta_D ~1e-8 accurate
      EXPECT_NEAR(lc::Pressure(r.stress), pressure, 1e-13 * pressure);
      EXPECT_NEAR(SigmaS(r.stress), r.mu * pressure, 1e-12 * r.mu * pressure)
          << m.name;  // sigma_S = mu P
      // theta_sigma = theta_D (eigenvalue routes), and coaxial (commuting) tensors
      const Mat3 s = lc::Deviator(r.stress), d = lc::Deviator(rate);
      EXPECT_NEAR(lc::LodeAngleEigen(s), lc::LodeAngleEigen(d), 1e-11) << m.name;
      EXPECT_NEAR((s * d - d * s).norm() / (s.norm() * d.norm()), 0.0, 1e-12);
      EXPECT_NEAR(r.lode_angle_rate, th, 1e-7);
      EXPECT_EQ(r.lode_angle_stress, r.lode_angle_rate);
      // dissipation T:D = -P tr D + 2 mu P eps_S, deviatoric part positive
      const double dev_power = (s.array() * d.array()).sum();
      EXPECT_NEAR(dev_power, 2.0 * r.mu * pressure * e, 1e-12 * r.mu * pressure * e);
      EXPECT_GT(dev_power, 0.0);
      EXPECT_NEAR((r.stress.array() * rate.array()).sum(), -pressure * rate.trace() + dev_power,
                  1e-12 * (pressure * std::abs(rate.trace()) + dev_power));
    }
  }
}

TEST(TensorialLaw, RegularisationTableT4) {
  // mu independent of I (A = 0) so sqrt(J2(sigma))/(mu P) isolates the regulariser.
  const RheologyModel dp = RheologyModel::Separable(EnvelopeKind::kDp, {0.5, 0.0, 1.0});
  const double er = 1e-3;
  const double rates[4] = {1e-6, 1e-4, 1e-3, 1e-2};
  const double sq[4] = {0.0010, 0.0995, 0.707, 0.995};
  const double pa[4] = {0.0010, 0.0952, 0.632, 1.000};
  for (int i = 0; i < 4; ++i) {
    TensorialOptions o;
    o.reference_rate = er;
    o.regularisation = Regularisation::kSqrtSum;
    const Mat3 rate = lc::DeviatorFromLode(rates[i], 0.1);
    const double r1 = SigmaS(TensorialLaw(dp, o).Evaluate(rate, 2.0).stress) / (0.5 * 2.0);
    EXPECT_NEAR(r1, sq[i], 6e-4) << rates[i];
    EXPECT_NEAR(r1, rates[i] / std::hypot(rates[i], er), 1e-12);
    o.regularisation = Regularisation::kPapanastasiou;
    const double r2 = SigmaS(TensorialLaw(dp, o).Evaluate(rate, 2.0).stress) / (0.5 * 2.0);
    EXPECT_NEAR(r2, pa[i], 6e-4) << rates[i];
    EXPECT_NEAR(r2, -std::expm1(-rates[i] / er), 1e-12);
    o.regularisation = Regularisation::kNone;
    EXPECT_NEAR(SigmaS(TensorialLaw(dp, o).Evaluate(rate, 2.0).stress) / (0.5 * 2.0), 1.0, 1e-13);
  }
  // status: rest below the reference rate, ok above
  TensorialOptions o;
  o.reference_rate = er;
  EXPECT_EQ(TensorialLaw(dp, o).Evaluate(lc::DeviatorFromLode(1e-4, 0.0), 1.0).status,
            PointStatus::kRest);
  EXPECT_EQ(TensorialLaw(dp, o).Evaluate(lc::DeviatorFromLode(1e-2, 0.0), 1.0).status,
            PointStatus::kOk);
}

TEST(TensorialLaw, TangentMatchesCentralDifferences) {
  // Bound: max |C - C_fd| <= 2e-6 max |C| (FD step 1e-6 |D|; truncation ~h^2, round-off ~eps/h).
  std::mt19937_64 rng(12);
  std::uniform_real_distribution<double> ut(-0.97 * kPiOver6, 0.97 * kPiOver6);
  double worst = 0.0;
  for (Regularisation reg :
       {Regularisation::kNone, Regularisation::kSqrtSum, Regularisation::kPapanastasiou}) {
    for (const Named& m : Models()) {
      TensorialOptions o;
      o.regularisation = reg;
      o.reference_rate = 1e-3;
      const TensorialLaw law(m.model, o);
      for (int t = 0; t < 12; ++t) {
        const double e = std::pow(10.0, -3.5 + 3.0 * t / 11.0);  // spans the regularised regime
        const double pressure = 0.3 + 0.2 * t;
        const Mat3 rate = lc::testing::RandomRate(rng, e, ut(rng));
        Tangent9 tangent;
        Mat3 dt_dp;
        const lc::PointResult r = law.Evaluate(rate, pressure, &tangent, &dt_dp);
        ASSERT_FALSE(lc::IsError(r.status));
        const Tangent9 c_fd =
            lc::testing::FdTangent(law, rate, pressure, 1e-6 * rate.cwiseAbs().maxCoeff());
        const double err = (tangent - c_fd).cwiseAbs().maxCoeff() / tangent.cwiseAbs().maxCoeff();
        worst = std::max(worst, err);
        EXPECT_LT(err, 2e-6) << m.name << " reg=" << lc::ToString(reg) << " e=" << e;
        const double hp = 1e-6 * pressure;
        const Mat3 fdp =
            (law.Evaluate(rate, pressure + hp).stress - law.Evaluate(rate, pressure - hp).stress) /
            (2 * hp);
        EXPECT_LT((dt_dp - fdp).cwiseAbs().maxCoeff(),
                  1e-6 * std::max(1.0, fdp.cwiseAbs().maxCoeff()))
            << m.name;
      }
    }
  }
  EXPECT_LT(worst, 2e-6);
}

TEST(TensorialLaw, TangentNearAndAtTheMeridians) {
  // MN, LD, WW are smooth at TXC/TXE: the tangent is finite there and matches FD just inside.
  std::mt19937_64 rng(13);
  for (const Named& m : Models()) {
    if (m.name == "mc") continue;  // MC has corners (subgradient), tested below
    const TensorialLaw law(m.model);
    for (double th : {-kPiOver6, kPiOver6, -kPiOver6 + 1e-6, kPiOver6 - 1e-6, -kPiOver6 + 1e-3}) {
      const Mat3 rate = lc::testing::RandomRate(rng, 0.01, th);
      Tangent9 tangent;
      const lc::PointResult r = law.Evaluate(rate, 1.0, &tangent);
      ASSERT_EQ(r.status, PointStatus::kOk);
      ASSERT_TRUE(tangent.allFinite()) << m.name << " " << th;
      if (std::abs(std::abs(th) - kPiOver6) > 1e-4) {
        const Tangent9 c_fd =
            lc::testing::FdTangent(law, rate, 1.0, 1e-7 * rate.cwiseAbs().maxCoeff());
        EXPECT_LT((tangent - c_fd).cwiseAbs().maxCoeff() / tangent.cwiseAbs().maxCoeff(), 1e-5)
            << m.name << " " << th;
      }
    }
  }
  // MC at an exact corner: finite tangent (Lode term dropped), stress exact.
  const TensorialLaw mc(Models()[1].model);
  Tangent9 tangent;
  const lc::PointResult r = mc.Evaluate(lc::DeviatorFromLode(0.01, -kPiOver6), 1.0, &tangent);
  EXPECT_TRUE(tangent.allFinite());
  EXPECT_NEAR(r.mu, Models()[1].model.Mu(r.inertial_number, -kPiOver6), 1e-7);
}

TEST(TensorialLaw, TangentSymmetriesAndMandel) {
  std::mt19937_64 rng(14);
  const TensorialLaw law(Models()[2].model);
  const Mat3 rate = lc::testing::RandomRate(rng, 0.02, 0.2);
  Tangent9 tangent;
  law.Evaluate(rate, 1.5, &tangent);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k)
        for (int l = 0; l < 3; ++l) {
          EXPECT_NEAR(tangent(3 * i + j, 3 * k + l), tangent(3 * i + j, 3 * l + k),
                      1e-14);  // minor (kl)
          EXPECT_NEAR(tangent(3 * i + j, 3 * k + l), tangent(3 * j + i, 3 * k + l),
                      1e-14);  // minor (ij)
        }
  // trace-free input direction gives no pressure change (P is held fixed)
  for (int k = 0; k < 9; ++k)
    EXPECT_NEAR(tangent(0, k) + tangent(4, k) + tangent(8, k), 0.0, 1e-13);
  // Mandel: dT_M = C_M dD_M for a symmetric increment
  const Mat3 rnd = Mat3::Random();
  const Mat3 delta_d = 0.5 * (rnd + rnd.transpose());
  Eigen::Matrix<double, 9, 1> dv;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) dv(3 * i + j) = delta_d(i, j);
  const Eigen::Matrix<double, 9, 1> delta_t = tangent * dv;
  const double r2 = std::sqrt(2.0);
  Eigen::Matrix<double, 6, 1> delta_dm, delta_tm;
  delta_dm << delta_d(0, 0), delta_d(1, 1), delta_d(2, 2), r2 * delta_d(0, 1), r2 * delta_d(0, 2),
      r2 * delta_d(1, 2);
  delta_tm << delta_t(0), delta_t(4), delta_t(8), r2 * delta_t(1), r2 * delta_t(2), r2 * delta_t(5);
  EXPECT_NEAR((lc::TangentToMandel(tangent) * delta_dm - delta_tm).norm(), 0.0, 1e-12);
}

TEST(TensorialLaw, StatusesAndExtremes) {
  const RheologyModel mn = Models()[2].model;
  const TensorialLaw law(mn);
  const Mat3 rate = lc::DeviatorFromLode(0.01, 0.1) + 0.001 * Mat3::Identity();
  Tangent9 tangent;
  Mat3 dt_dp;
  // eps_S = 0 (zero and purely volumetric rates): rest, T = -P 1, finite tangent
  for (const Mat3& d0 : {Mat3(Mat3::Zero()), Mat3(0.3 * Mat3::Identity())}) {
    const lc::PointResult r = law.Evaluate(d0, 2.0, &tangent, &dt_dp);
    EXPECT_EQ(r.status, PointStatus::kRest);
    EXPECT_NEAR((r.stress + 2.0 * Mat3::Identity()).norm(), 0.0, 1e-12);
    EXPECT_TRUE(tangent.allFinite());
    EXPECT_TRUE(dt_dp.allFinite());
    EXPECT_EQ(r.lode_angle_rate, 0.0);
  }
  TensorialOptions none;
  none.regularisation = Regularisation::kNone;
  const lc::PointResult rn = TensorialLaw(mn, none).Evaluate(Mat3::Zero(), 2.0, &tangent);
  EXPECT_EQ(rn.status, PointStatus::kRest);
  EXPECT_NEAR((rn.stress + 2.0 * Mat3::Identity()).norm(), 0.0, 1e-15);
  EXPECT_TRUE(tangent.allFinite());
  // P == 0: stress-free state
  lc::PointResult r = law.Evaluate(rate, 0.0, &tangent);
  EXPECT_EQ(r.status, PointStatus::kZeroPressure);
  EXPECT_EQ(r.stress.norm(), 0.0);
  EXPECT_FALSE(lc::IsError(r.status));
  // P -> 0+: I capped at max_inertial_number, everything finite, stress -> 0
  for (double pressure : {1e-12, 1e-100, 1e-300, std::numeric_limits<double>::denorm_min()}) {
    r = law.Evaluate(rate, pressure, &tangent, &dt_dp);
    EXPECT_EQ(r.status, PointStatus::kOk) << pressure;
    EXPECT_TRUE(r.stress.allFinite() && tangent.allFinite() && dt_dp.allFinite()) << pressure;
    EXPECT_LE(r.inertial_number, law.Options().max_inertial_number);
    EXPECT_LT(r.stress.norm(), 1e-9);
  }
  // P < 0: clear error, or the documented tension cut-off
  r = law.Evaluate(rate, -1.0, &tangent);
  EXPECT_EQ(r.status, PointStatus::kNegativePressure);
  EXPECT_TRUE(lc::IsError(r.status));
  EXPECT_EQ(r.stress.norm(), 0.0);
  EXPECT_EQ(tangent.norm(), 0.0);
  TensorialOptions cut;
  cut.tension_cutoff = true;
  r = TensorialLaw(mn, cut).Evaluate(rate, -1.0);
  EXPECT_EQ(r.status, PointStatus::kTensionCutoff);
  EXPECT_FALSE(lc::IsError(r.status));
  EXPECT_EQ(r.stress.norm(), 0.0);
  // NaN / Inf inputs: error statuses, never NaN outputs
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  for (double pressure : {nan, inf, -inf}) {
    r = law.Evaluate(rate, pressure, &tangent);
    EXPECT_EQ(r.status, PointStatus::kNonfinitePressure) << pressure;
    EXPECT_TRUE(r.stress.allFinite() && tangent.allFinite());
  }
  for (double bad : {nan, inf}) {
    Mat3 d_b = rate;
    d_b(1, 2) = bad;
    r = law.Evaluate(d_b, 1.0, &tangent);
    EXPECT_EQ(r.status, PointStatus::kNonfiniteRate);
    EXPECT_TRUE(r.stress.allFinite() && tangent.allFinite());
  }
  // huge and tiny rates: finite
  for (double s : {1e-300, 1e-150, 1e150, 1e300}) {
    r = law.Evaluate(s * rate, 1.0, &tangent);
    EXPECT_TRUE(r.stress.allFinite()) << s;
    EXPECT_TRUE(tangent.allFinite()) << s;
  }
  EXPECT_EQ(lc::ToString(PointStatus::kNegativePressure), "negative_pressure");
}

TEST(TensorialLaw, BatchEqualsSinglePoint) {
  std::mt19937_64 rng(15);
  const TensorialLaw law(Models()[4].model);
  const std::size_t n = 64;
  std::vector<double> rates(9 * n), pressures(n), stresses(9 * n), tangents(81 * n),
      dstress_dpressure(9 * n), inertial_numbers(n), mu(n), th(n);
  std::vector<PointStatus> st(n);
  for (std::size_t p = 0; p < n; ++p) {
    const Mat3 d = lc::testing::RandomRate(rng, 0.01 * (p + 1), -0.5 + 0.01 * p);
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) rates[9 * p + 3 * i + j] = d(i, j);
    pressures[p] = 0.5 + 0.1 * p;
  }
  pressures[3] = -1.0;
  pressures[7] = std::nan("");
  rates[9 * 9 + 4] = INFINITY;
  lc::BatchOutput out;
  out.stress = stresses.data();
  out.tangent = tangents.data();
  out.dstress_dpressure = dstress_dpressure.data();
  out.inertial_number = inertial_numbers.data();
  out.mu = mu.data();
  out.lode_angle_rate = th.data();
  out.status = st.data();
  EXPECT_EQ(law.EvaluateBatch(n, rates.data(), pressures.data(), out), 3u);
  for (std::size_t p = 0; p < n; ++p) {
    Mat3 d;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) d(i, j) = rates[9 * p + 3 * i + j];
    Tangent9 c;
    Mat3 dtdp;
    const lc::PointResult r = law.Evaluate(d, pressures[p], &c, &dtdp);
    EXPECT_EQ(st[p], r.status);
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) {
        EXPECT_EQ(stresses[9 * p + 3 * i + j], r.stress(i, j));
        EXPECT_EQ(dstress_dpressure[9 * p + 3 * i + j], dtdp(i, j));
      }
    for (int k = 0; k < 81; ++k) EXPECT_EQ(tangents[81 * p + k], c.data()[k]);
    EXPECT_EQ(inertial_numbers[p], r.inertial_number);
    EXPECT_EQ(mu[p], r.mu);
    EXPECT_EQ(th[p], r.lode_angle_rate);
  }
  EXPECT_EQ(st[3], PointStatus::kNegativePressure);
  EXPECT_EQ(st[7], PointStatus::kNonfinitePressure);
  EXPECT_EQ(st[9], PointStatus::kNonfiniteRate);
  // stress only
  lc::BatchOutput only;
  only.stress = stresses.data();
  EXPECT_EQ(law.EvaluateBatch(n, rates.data(), pressures.data(), only), 3u);
  EXPECT_THROW(law.EvaluateBatch(n, rates.data(), pressures.data(), lc::BatchOutput{}),
               std::invalid_argument);
}

TEST(TensorialLaw, QuadraticLodeMap) {
  std::mt19937_64 rng(16);
  TensorialOptions o;
  o.lode_map = lc::LodeMap::kQuadratic;
  o.lode_map_kappa = -0.3;
  o.regularisation = Regularisation::kNone;
  const RheologyModel mn = Models()[2].model;
  const TensorialLaw law(mn, o);
  std::uniform_real_distribution<double> ut(-kPiOver6, kPiOver6);
  for (int t = 0; t < 200; ++t) {
    const double th = ut(rng);
    const Mat3 rate = lc::testing::RandomRate(rng, 0.05, th);
    const lc::PointResult r = law.Evaluate(rate, 1.0);
    const double xd = std::sin(3 * th);
    const double ts = std::asin(xd - 0.3 * (1 - xd * xd)) / 3;
    const Mat3 s = lc::Deviator(r.stress);
    EXPECT_NEAR(lc::LodeAngleEigen(s), ts, 1e-7) << th;
    EXPECT_NEAR(r.lode_angle_stress, ts, 1e-7);
    EXPECT_NEAR(SigmaS(r.stress), r.mu * 1.0, 1e-12);
    EXPECT_NEAR(r.mu, mn.Mu(r.inertial_number, ts), 1e-6 * r.mu);
    const Mat3 d = lc::Deviator(rate);
    EXPECT_NEAR((s * d - d * s).norm() / (s.norm() * d.norm()), 0.0, 1e-10);  // coaxial
    EXPECT_GT((s.array() * d.array()).sum(), 0.0);                            // dissipative
  }
  // meridians are fixed, pure shear moves to asin(kappa)/3
  EXPECT_NEAR(law.Evaluate(lc::DeviatorFromLode(0.05, -kPiOver6), 1.0).lode_angle_stress, -kPiOver6,
              1e-7);
  EXPECT_NEAR(law.Evaluate(lc::DeviatorFromLode(0.05, kPiOver6), 1.0).lode_angle_stress, kPiOver6,
              1e-7);
  EXPECT_NEAR(law.Evaluate(lc::DeviatorFromLode(0.05, 0.0), 1.0).lode_angle_stress,
              std::asin(-0.3) / 3, 1e-12);
  // the (finite-difference) tangent is consistent with the stress
  const Mat3 rate = lc::testing::RandomRate(rng, 0.05, 0.2);
  Tangent9 tangent;
  law.Evaluate(rate, 1.0, &tangent);
  const Tangent9 c_fd = lc::testing::FdTangent(law, rate, 1.0, 1e-5 * rate.cwiseAbs().maxCoeff());
  EXPECT_LT((tangent - c_fd).cwiseAbs().maxCoeff() / tangent.cwiseAbs().maxCoeff(), 1e-5);
}

TEST(TensorialLaw, OptionsValidate) {
  std::string err;
  TensorialOptions o;
  EXPECT_TRUE(o.IsValid(&err));
  o.grain_diameter = 0.0;
  EXPECT_FALSE(o.IsValid(&err));
  EXPECT_NE(err.find("grain_diameter"), std::string::npos);
  o = TensorialOptions{};
  o.reference_rate = 0.0;
  EXPECT_FALSE(o.IsValid(&err));
  EXPECT_NE(err.find("reference_rate"), std::string::npos);
  o.regularisation = Regularisation::kNone;
  EXPECT_TRUE(o.IsValid(&err));
  o.lode_map_kappa = 0.6;
  EXPECT_FALSE(o.IsValid(&err));
  EXPECT_NE(err.find("lode_map_kappa"), std::string::npos);
  EXPECT_THROW(TensorialLaw(Models()[0].model, o), std::invalid_argument);
  EXPECT_EQ(lc::RegularisationFromString("papanastasiou"), Regularisation::kPapanastasiou);
  EXPECT_THROW(lc::RegularisationFromString("bingham"), std::invalid_argument);
  EXPECT_THROW(lc::LodeMapFromString("cubic"), std::invalid_argument);
}
