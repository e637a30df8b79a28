// Stability at the extremes (docs/conventions.md §4): exact meridians, one ulp beyond, Psi = 1/2
// and 1, phi -> 0, mu_TXC -> sqrt3, I = 0 and 1e3, eps_S = 0, P -> 0, P < 0, NaN/Inf, and a
// randomized sweep of 1e5+ inputs that asserts zero NaN anywhere in the outputs.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "helpers.hpp"
#include "lode/constitutive/envelope.hpp"
#include "lode/constitutive/tensorial.hpp"

namespace lc = lode::constitutive;
using lc::Envelope;
using lc::EnvelopeKind;
using lc::kPiOver6;
using lc::kSqrt3;
using lc::Mat3;
using lc::PointStatus;
using lc::RheologyModel;
using lc::Vec3;

namespace {

const double kNaN = std::numeric_limits<double>::quiet_NaN();
const double kInf = std::numeric_limits<double>::infinity();

std::vector<Envelope> ExtremeEnvelopes() {
  return {Envelope::FromMuTxc(EnvelopeKind::kDp, 0.5),
          Envelope::FromMuTxc(EnvelopeKind::kMc, 0.5),
          Envelope::FromMuTxc(EnvelopeKind::kMn, 0.5),
          Envelope::FromMuTxc(EnvelopeKind::kLd, 0.5),
          Envelope::WillamWarnke(0.5, 0.5),
          Envelope::WillamWarnke(0.5, 1.0),
          Envelope::WillamWarnke(0.5, 0.5 + 1e-12),
          Envelope::WillamWarnke(0.5, 1.0 - 1e-12),
          Envelope::WillamWarnke(0.5, 1.0 + 1e-12),
          Envelope::MohrCoulomb(0.0),
          Envelope::MatsuokaNakai(1e-300),
          Envelope::LadeDuncan(1e-12),
          Envelope::FromMuTxc(EnvelopeKind::kMn, std::nextafter(kSqrt3, 0.0)),
          Envelope::FromMuTxc(EnvelopeKind::kLd, std::nextafter(kSqrt3, 0.0)),
          Envelope::FromMuTxc(EnvelopeKind::kMc, std::nextafter(kSqrt3, 0.0)),
          Envelope::MatsuokaNakai(std::nextafter(1.0, 0.0)),
          Envelope::LadeDuncan(std::nextafter(1.0, 0.0))};
}

}  // namespace

TEST(Extremes, EnvelopesAtAndBeyondTheMeridians) {
  const double thetas[] = {-kPiOver6,
                           kPiOver6,
                           std::nextafter(-kPiOver6, -1.0),
                           std::nextafter(kPiOver6, 1.0),
                           std::nextafter(-kPiOver6, 0.0),
                           std::nextafter(kPiOver6, 0.0),
                           -1.0,
                           1.0};
  const double xs[] = {-1.0,
                       1.0,
                       std::nextafter(-1.0, -2.0),
                       std::nextafter(1.0, 2.0),
                       std::nextafter(-1.0, 0.0),
                       std::nextafter(1.0, 0.0),
                       -5.0,
                       5.0};
  for (const Envelope& e : ExtremeEnvelopes()) {
    for (double th : thetas) {
      const double mu = e.Mu(th);
      ASSERT_TRUE(std::isfinite(mu)) << lc::ToString(e.Kind()) << " " << th;
      ASSERT_GE(mu, 0.0);
      ASSERT_FALSE(std::isnan(e.DmuDtheta(th))) << lc::ToString(e.Kind()) << " " << th;
    }
    for (double x : xs) {
      ASSERT_TRUE(std::isfinite(e.MuX(x))) << lc::ToString(e.Kind()) << " " << x;
      ASSERT_FALSE(std::isnan(e.DmuDx(x))) << lc::ToString(e.Kind()) << " " << x;
    }
    // one ulp beyond an end gives the end value
    EXPECT_DOUBLE_EQ(e.Mu(std::nextafter(-kPiOver6, -1.0)), e.Mu(-kPiOver6));
    EXPECT_DOUBLE_EQ(e.MuX(std::nextafter(1.0, 2.0)), e.MuX(1.0));
    // phi -> 90 deg: beta x -> -1 where acos has infinite slope: ~sqrt(eps) accuracy there
    const double tol = e.SinPhi() > 0.999999 ? 1e-7 : 1e-12;
    EXPECT_NEAR(e.Mu(-kPiOver6), e.MuTxc(), tol * std::max(e.MuTxc(), 1e-300));
    EXPECT_TRUE(std::isfinite(e.Psi()));
  }
  // phi -> 0: everything tends to 0 and Psi -> 1; mu_TXC -> sqrt3: Psi -> 1/2 for MC/MN
  EXPECT_EQ(Envelope::MohrCoulomb(0.0).Mu(0.1), 0.0);
  EXPECT_EQ(Envelope::MohrCoulomb(0.0).Psi(), 1.0);
  EXPECT_NEAR(Envelope::LadeDuncan(1e-12).Psi(), 1.0, 1e-11);
  EXPECT_NEAR(Envelope::FromMuTxc(EnvelopeKind::kMn, std::nextafter(kSqrt3, 0.0)).Psi(), 0.5, 1e-9);
  EXPECT_NEAR(Envelope::FromMuTxc(EnvelopeKind::kLd, std::nextafter(kSqrt3, 0.0)).Psi(), 0.5, 1e-6);
}

TEST(Extremes, ExactMeridianTensorsInRandomOrientations) {
  // No NaN anywhere; the gradient exists (smooth models) or is a flagged subgradient (MC,
  // WW Psi = 1/2). The eigenvalue route overshot -pi/6 in 15 % of such trials and
  // the unclamped WW radicand then gave NaN (envelopes.md §3.6, §10 group 7).
  std::mt19937_64 rng(21);
  const std::vector<Envelope> es = ExtremeEnvelopes();
  for (int t = 0; t < 4000; ++t) {
    const Mat3 rotation = lc::testing::RandomRotation(rng);
    const Vec3 v = t % 2 ? Vec3(1, 1, -2) : Vec3(2, -1, -1);
    const Mat3 stress = -3.0 * Mat3::Identity() + 0.4 * lc::testing::RotatedDiag(rotation, v);
    const double th = lc::LodeAngleEigen(stress);
    for (const Envelope& e : es) {
      ASSERT_TRUE(std::isfinite(e.Mu(th)));
      ASSERT_TRUE(std::isfinite(e.YieldFunction(stress)));
      const lc::YieldGradient g = e.ComputeYieldGradient(stress);
      ASSERT_TRUE(g.gradient.allFinite()) << lc::ToString(e.Kind()) << " psi=" << e.Psi();
    }
  }
}

TEST(Extremes, RandomizedSweepHasNoNaN) {
  std::mt19937_64 rng(22);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  std::uniform_int_distribution<int> pick(0, 1 << 30);
  const lc::PowerLaw c{0.3, 0.6, 0.5};
  std::vector<RheologyModel> models = {
      RheologyModel::Separable(EnvelopeKind::kDp, c),
      RheologyModel::Separable(EnvelopeKind::kMc, c),
      RheologyModel::Separable(EnvelopeKind::kMn, c),
      RheologyModel::Separable(EnvelopeKind::kLd, c),
      RheologyModel::Separable(EnvelopeKind::kMn, {1e-12, 0.0, 1.0}),  // phi -> 0
      RheologyModel::Separable(EnvelopeKind::kLd, {1.7, 0.5, 0.5}),    // mu_TXC -> sqrt3 and beyond
      RheologyModel::SeparableWillamWarnke(c, {0.24, 0.35, 0.6}),
      RheologyModel::SeparableWillamWarnke(c, {0.15, 0.0, 0.5}),  // Psi = 1/2 (clamped)
      RheologyModel::SeparableWillamWarnke(c, {0.3, 0.6, 0.5}),   // Psi = 1
      RheologyModel::PerFlowType(
          {{-kPiOver6, c}, {0.0, {0.26, 0.45, 0.55}}, {kPiOver6, {0.22, 0.3, 0.6}}}),
      RheologyModel::LodeDependentA(Envelope::WillamWarnke(0.3, 0.5), 0.6,
                                    Envelope::FromMuTxc(EnvelopeKind::kMc, 0.4), 0.5)};
  std::vector<lc::TensorialOptions> opts(4);
  opts[1].regularisation = lc::Regularisation::kNone;
  opts[2].regularisation = lc::Regularisation::kPapanastasiou;
  opts[2].reference_rate = 1e-4;
  opts[3].lode_map = lc::LodeMap::kQuadratic;
  opts[3].lode_map_kappa = 0.25;
  opts[3].tension_cutoff = true;

  const int n = 1024;
  std::vector<double> rates(9 * n), batch_pressures(n), stresses(9 * n), tangents(81 * n),
      dstress_dpressure(9 * n), inertial_numbers(n), mu(n), th(n);
  std::vector<PointStatus> st(n);
  std::vector<bool> bad_input(n);
  const double magnitudes[] = {0.0, 1e-300, 1e-200, 1e-12, 1e-3, 1.0, 1e150, 1e300};
  const double pressures[] = {0.0, -1.0, -1e-300, 1e-300, 1e-12, 1.0, 1e12, 1e300};
  long points = 0, nan_count = 0, mismatched = 0, overflows = 0;
  for (int batch = 0; batch < 100; ++batch) {
    const RheologyModel& model = models[batch % models.size()];
    const lc::TensorialOptions& o = opts[(batch / models.size()) % opts.size()];
    const lc::TensorialLaw law(model, o);
    for (int p = 0; p < n; ++p) {
      const int kind = pick(rng);
      double theta;
      switch (kind % 6) {
        case 0:
          theta = -kPiOver6;
          break;
        case 1:
          theta = kPiOver6;
          break;
        case 2:
          theta = std::nextafter(-kPiOver6, -1.0);
          break;
        case 3:
          theta = std::nextafter(kPiOver6, 1.0);
          break;
        default:
          theta = (2.0 * u01(rng) - 1.0) * kPiOver6;
      }
      const double e =
          (kind / 6) % 3 == 0 ? magnitudes[(kind / 18) % 8] : std::pow(10.0, -8.0 + 8.0 * u01(rng));
      const Mat3 rotation = lc::testing::RandomRotation(rng);
      Mat3 d_m = lc::testing::RotatedDiag(rotation, lc::PrincipalDeviatoricRates(e, theta)) +
                 (e * (u01(rng) - 0.5)) * Mat3::Identity();
      double pr = (kind / 144) % 4 == 0 ? pressures[(kind / 576) % 8]
                                        : std::pow(10.0, -8.0 + 10.0 * u01(rng));
      bool bad = false;
      if ((kind / 4608) % 50 == 0) {  // ~2 %: NaN / Inf somewhere
        const int which = (kind / 230400) % 4;
        if (which == 0) d_m(pick(rng) % 3, pick(rng) % 3) = kNaN;
        if (which == 1) d_m(pick(rng) % 3, pick(rng) % 3) = -kInf;
        if (which == 2) pr = kNaN;
        if (which == 3) pr = kInf;
        bad = true;
      }
      if (!bad && pr < 0.0 && !o.tension_cutoff) bad = true;
      bad_input[p] = bad;
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) rates[9 * p + 3 * i + j] = d_m(i, j);
      batch_pressures[p] = pr;
    }
    lc::BatchOutput out{stresses.data(),
                        tangents.data(),
                        dstress_dpressure.data(),
                        inertial_numbers.data(),
                        mu.data(),
                        th.data(),
                        st.data()};
    law.EvaluateBatch(n, rates.data(), batch_pressures.data(), out);
    for (int p = 0; p < n; ++p) {
      ++points;
      bool finite =
          std::isfinite(inertial_numbers[p]) && std::isfinite(mu[p]) && std::isfinite(th[p]);
      for (int k = 0; k < 9; ++k)
        finite = finite && std::isfinite(stresses[9 * p + k]) &&
                 std::isfinite(dstress_dpressure[9 * p + k]);
      for (int k = 0; k < 81; ++k) finite = finite && std::isfinite(tangents[81 * p + k]);
      if (!finite && nan_count++ < 3) {
        ADD_FAILURE() << "non-finite output: batch " << batch << " point " << p
                      << " P=" << batch_pressures[p] << " D00=" << rates[9 * p]
                      << " D01=" << rates[9 * p + 1] << " status=" << lc::ToString(st[p])
                      << " mu=" << mu[p] << " I=" << inertial_numbers[p]
                      << " T00=" << stresses[9 * p] << " C00=" << tangents[81 * p]
                      << " dP00=" << dstress_dpressure[9 * p];
      }
      // overflow (a finite input whose result is not representable) is only allowed for
      // absurd magnitudes: |D| or P >= 1e150, or a viscosity P/max(|D|, eps_r) >= 1e250
      double dmax = 0.0;
      for (int k = 0; k < 9; ++k) dmax = std::max(dmax, std::abs(rates[9 * p + k]));
      const double visc =
          batch_pressures[p] /
          std::max(dmax, o.regularisation == lc::Regularisation::kNone ? 0.0 : o.reference_rate);
      const bool huge = batch_pressures[p] >= 1e150 || dmax >= 1e150 || visc >= 1e250;
      bool mismatch = false;
      if (st[p] == PointStatus::kOverflow) {
        ++overflows;
        mismatch = !huge || bad_input[p];
      } else {
        mismatch = lc::IsError(st[p]) != bad_input[p];
      }
      if (mismatch && mismatched++ < 3) {
        ADD_FAILURE() << "status " << lc::ToString(st[p]) << " for P=" << batch_pressures[p]
                      << " D00=" << rates[9 * p] << " D01=" << rates[9 * p + 1]
                      << " bad_input=" << bad_input[p];
      }
    }
  }
  EXPECT_GE(points, 100000);
  EXPECT_EQ(nan_count, 0) << "non-finite outputs among " << points << " points";
  EXPECT_EQ(mismatched, 0) << "error status does not match invalid input";
  EXPECT_LT(overflows, points / 20);
}

TEST(Extremes, RestAndZeroPressureAcrossModels) {
  const lc::PowerLaw c{0.3, 0.6, 0.5};
  for (const RheologyModel& m : {RheologyModel::Separable(EnvelopeKind::kMc, c),
                                 RheologyModel::SeparableWillamWarnke(c, c)}) {
    for (auto reg : {lc::Regularisation::kNone, lc::Regularisation::kSqrtSum,
                     lc::Regularisation::kPapanastasiou}) {
      lc::TensorialOptions o;
      o.regularisation = reg;
      const lc::TensorialLaw law(m, o);
      lc::Tangent9 tangent;
      const lc::PointResult r = law.Evaluate(Mat3::Zero(), 1.0, &tangent);
      EXPECT_EQ(r.status, PointStatus::kRest);
      EXPECT_TRUE(r.stress.allFinite() && tangent.allFinite());
      EXPECT_EQ(r.inertial_number, 0.0);
      // I = 1e3 (fast flow) is fine too
      const double e = 1e3 / 1.0;  // d = rho = P = 1
      const lc::PointResult f = law.Evaluate(lc::DeviatorFromLode(e, 0.3), 1.0, &tangent);
      EXPECT_NEAR(f.inertial_number, 1e3, 1e-9);
      EXPECT_TRUE(f.stress.allFinite() && tangent.allFinite());
    }
  }
}
