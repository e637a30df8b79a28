// Rate law mu = mu_c + A I^alpha and the three mu(I, theta) forms (envelopes.md §6, table T3).
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <vector>

#include "helpers.hpp"
#include "lode/constitutive/envelope_kernels.hpp"
#include "lode/constitutive/rate_law.hpp"

namespace lc = lode::constitutive;
using lc::Envelope;
using lc::EnvelopeKind;
using lc::FlowTypeLaw;
using lc::kPi;
using lc::kPiOver6;
using lc::PowerLaw;
using lc::RheologyModel;

namespace {

std::vector<RheologyModel> AllModels() {
  const PowerLaw c{0.3, 0.6, 0.5};
  const PowerLaw e{0.24, 0.35, 0.6};
  std::vector<RheologyModel> v;
  for (EnvelopeKind k :
       {EnvelopeKind::kDp, EnvelopeKind::kMc, EnvelopeKind::kMn, EnvelopeKind::kLd}) {
    v.push_back(RheologyModel::Separable(k, c));
  }
  v.push_back(RheologyModel::SeparableWillamWarnke(c, e));
  v.push_back(RheologyModel::PerFlowType({{-kPiOver6, {0.3, 0.6, 0.5}},
                                          {-0.2, {0.28, 0.5, 0.5}},
                                          {0.0, {0.26, 0.45, 0.55}},
                                          {kPiOver6, {0.22, 0.3, 0.6}}}));
  v.push_back(RheologyModel::LodeDependentA(Envelope::FromMuTxc(EnvelopeKind::kMn, 0.3), 0.6,
                                            Envelope::WillamWarnke(1.0, 0.7), 0.5));
  return v;
}

}  // namespace

TEST(PowerLaw, ValuesDerivativesInverse) {
  const PowerLaw p{0.3, 0.6, 0.5};
  EXPECT_DOUBLE_EQ(p.Mu(0.0), 0.3);
  EXPECT_DOUBLE_EQ(p.Mu(-1.0), 0.3);
  EXPECT_NEAR(p.Mu(0.01), 0.3 + 0.6 * 0.1, 1e-15);
  EXPECT_NEAR(p.Mu(1e3), 0.3 + 0.6 * std::sqrt(1e3), 1e-12);
  for (double inertial : {1e-6, 1e-3, 0.1, 1.0, 1e3}) {
    const double h = 1e-6 * inertial;
    const double fd = (p.Mu(inertial + h) - p.Mu(inertial - h)) / (2 * h);
    EXPECT_NEAR(p.DmuDi(inertial), fd, 1e-6 * std::abs(fd));
    EXPECT_NEAR(p.IDmuDi(inertial), inertial * p.DmuDi(inertial), 1e-14 * p.IDmuDi(inertial));
    EXPECT_NEAR(p.InertialNumber(p.Mu(inertial)), inertial, 1e-10 * inertial);
  }
  EXPECT_TRUE(std::isinf(p.DmuDi(0.0)));  // alpha < 1
  EXPECT_EQ(p.IDmuDi(0.0), 0.0);
  EXPECT_DOUBLE_EQ((PowerLaw{0.3, 0.6, 1.0}).DmuDi(0.0), 0.6);
  EXPECT_DOUBLE_EQ((PowerLaw{0.3, 0.6, 1.5}).DmuDi(0.0), 0.0);
  EXPECT_EQ(p.InertialNumber(0.3), 0.0);  // no flow at or below mu_c
  EXPECT_EQ(p.InertialNumber(0.1), 0.0);
  std::string err;
  EXPECT_TRUE(p.IsValid(&err));
  EXPECT_FALSE((PowerLaw{0.3, 0.6, 0.0}).IsValid(&err));
  EXPECT_NE(err.find("alpha"), std::string::npos);
  EXPECT_FALSE((PowerLaw{-0.1, 0.6, 0.5}).IsValid(&err));
  EXPECT_NE(err.find("mu_c"), std::string::npos);
  EXPECT_FALSE((PowerLaw{0.3, NAN, 0.5}).IsValid(&err));
  EXPECT_NE(err.find("A"), std::string::npos);
}

TEST(PowerLaw, KernelMatches) {
  EXPECT_DOUBLE_EQ(lc::kernels::PowerLawMu(0.3, 0.6, 0.5, 0.04),
                   PowerLaw({0.3, 0.6, 0.5}).Mu(0.04));
  EXPECT_DOUBLE_EQ(lc::kernels::PowerLawMu(0.3, 0.6, 0.5, 0.0), 0.3);
}

TEST(RheologyModel, SeparableTableT3) {
  // envelopes.md §10 T3 (illustrative mu_c = 0.30, A = 0.60, alpha = 0.5)
  const double t3[4][5] = {{1e-4, 0.306, 14.09, 0.850, 0.893},
                           {1e-2, 0.360, 16.41, 0.828, 0.876},
                           {1e-1, 0.490, 21.81, 0.780, 0.837},
                           {3e-1, 0.629, 27.44, 0.734, 0.797}};
  const PowerLaw law{0.3, 0.6, 0.5};
  const RheologyModel mc = RheologyModel::Separable(EnvelopeKind::kMc, law);
  const RheologyModel mn = RheologyModel::Separable(EnvelopeKind::kMn, law);
  const RheologyModel ld = RheologyModel::Separable(EnvelopeKind::kLd, law);
  for (const auto& r : t3) {
    const double inertial = r[0];
    EXPECT_NEAR(mn.Mu(inertial, -kPiOver6), r[1], 6e-4);
    EXPECT_NEAR(std::asin(mc.EnvelopeAt(inertial).SinPhi()) * 180 / kPi, r[2], 6e-3);
    EXPECT_NEAR(mc.EnvelopeAt(inertial).Psi(), r[3], 6e-4);
    EXPECT_NEAR(mn.Mu(inertial, kPiOver6) / mn.Mu(inertial, -kPiOver6), r[3], 6e-4);
    EXPECT_NEAR(ld.Mu(inertial, kPiOver6) / ld.Mu(inertial, -kPiOver6), r[4], 6e-4);
    // every form agrees with the fixed-I envelope
    for (double th : {-kPiOver6, -0.3, 0.0, 0.2, kPiOver6}) {
      EXPECT_NEAR(mn.Mu(inertial, th), mn.EnvelopeAt(inertial).Mu(th), 1e-14);
      EXPECT_NEAR(mc.Mu(inertial, th), mc.EnvelopeAt(inertial).Mu(th), 1e-14);
      EXPECT_NEAR(ld.Mu(inertial, th), ld.EnvelopeAt(inertial).Mu(th), 1e-14);
    }
  }
  // the phi-based models predict a Psi falling with I
  EXPECT_LT(mn.EnvelopeAt(0.3).Psi(), mn.EnvelopeAt(1e-4).Psi());
}

TEST(RheologyModel, PartialsMatchFiniteDifferences) {
  for (const RheologyModel& m : AllModels()) {
    for (double inertial : {1e-5, 1e-3, 0.05, 0.5}) {
      for (double x : {-0.999, -0.6, 0.0, 0.4, 0.97}) {
        const lc::RheologyPoint p = m.Evaluate(inertial, x);
        const double h_i = 1e-5 * inertial;
        const double fd_i = (m.MuX(inertial + h_i, x) - m.MuX(inertial - h_i, x)) / (2 * h_i);
        EXPECT_NEAR(p.dmu_di, fd_i, 1e-5 * std::abs(fd_i) + 1e-9)
            << lc::ToString(m.Form()) << " " << lc::ToString(m.GetEnvelopeKind())
            << " I=" << inertial << " x=" << x;
        EXPECT_NEAR(p.i_dmu_di, inertial * p.dmu_di, 1e-12);
        const double hx = 1e-7;
        const double fdx = (m.MuX(inertial, x + hx) - m.MuX(inertial, x - hx)) / (2 * hx);
        EXPECT_NEAR(p.dmu_dx, fdx, 1e-6 * std::max(1.0, std::abs(fdx)))
            << lc::ToString(m.Form()) << " " << lc::ToString(m.GetEnvelopeKind())
            << " I=" << inertial << " x=" << x;
      }
    }
  }
}

TEST(RheologyModel, ExtremeInertialNumbers) {
  for (const RheologyModel& m : AllModels()) {
    for (double inertial : {0.0, 1e-300, 1e-12, 1e3, 1e6}) {
      for (double x : {-1.0, -0.5, 0.0, 1.0}) {
        const lc::RheologyPoint p = m.Evaluate(inertial, x);
        EXPECT_TRUE(std::isfinite(p.mu)) << inertial;
        EXPECT_GT(p.mu, 0.0);
        EXPECT_TRUE(std::isfinite(p.i_dmu_di)) << inertial;
        EXPECT_FALSE(std::isnan(p.dmu_di)) << lc::ToString(m.Form()) << " I=" << inertial;
        EXPECT_FALSE(std::isnan(p.dmu_dx)) << lc::ToString(m.Form()) << " I=" << inertial;
      }
    }
  }
  // phi-based separable models saturate below sqrt3 (documented cut-off)
  const RheologyModel mn = RheologyModel::Separable(EnvelopeKind::kMn, {0.3, 0.6, 0.5});
  EXPECT_NEAR(mn.Mu(1e3, -kPiOver6), lc::kernels::MuTxcFromSinPhi(lc::kMaxSinPhi), 1e-12);
  EXPECT_EQ(mn.Evaluate(1e3, -1.0).dmu_di, 0.0);
  EXPECT_LT(mn.Mu(1e3, -kPiOver6), lc::kSqrt3);
  // DP is not capped
  EXPECT_NEAR(RheologyModel::Separable(EnvelopeKind::kDp, {0.3, 0.6, 0.5}).Mu(1e3, 0.0),
              0.3 + 0.6 * std::sqrt(1e3), 1e-12);
  // at I = 0 every model gives its quasi-static envelope
  EXPECT_NEAR(mn.Mu(0.0, 0.1), Envelope::FromMuTxc(EnvelopeKind::kMn, 0.3).Mu(0.1), 1e-15);
}

TEST(RheologyModel, SeparableWillamWarnkePsiClamped) {
  const RheologyModel ww = RheologyModel::SeparableWillamWarnke({0.3, 0.6, 0.5}, {0.25, 0.3, 0.5});
  const double inertial = 0.04;
  const double mc = 0.3 + 0.6 * 0.2, me = 0.25 + 0.3 * 0.2;
  EXPECT_NEAR(ww.Mu(inertial, -kPiOver6), mc, 1e-14);
  EXPECT_NEAR(ww.Mu(inertial, kPiOver6), me, 1e-14);
  EXPECT_NEAR(ww.EnvelopeAt(inertial).Psi(), me / mc, 1e-14);
  // TXE law above TXC law: Psi clamped to 1 (DP), dPsi/dI = 0 there
  const RheologyModel hi = RheologyModel::SeparableWillamWarnke({0.3, 0.1, 0.5}, {0.35, 0.6, 0.5});
  EXPECT_NEAR(hi.Mu(inertial, kPiOver6), hi.Mu(inertial, -kPiOver6), 1e-14);
  // TXE law far below: Psi clamped to 1/2 (triangle)
  const RheologyModel lo = RheologyModel::SeparableWillamWarnke({0.3, 0.6, 0.5}, {0.05, 0.0, 0.5});
  EXPECT_NEAR(lo.Mu(inertial, kPiOver6) / lo.Mu(inertial, -kPiOver6), 0.5, 1e-14);
  EXPECT_THROW(RheologyModel::SeparableWillamWarnke({0.0, 0.6, 0.5}, {0.2, 0.3, 0.5}),
               std::invalid_argument);
  EXPECT_THROW(RheologyModel::Separable(EnvelopeKind::kWw, {0.3, 0.6, 0.5}), std::invalid_argument);
}

TEST(RheologyModel, PerFlowTypeInterpolation) {
  const std::vector<FlowTypeLaw> laws = {
      {kPiOver6, {0.22, 0.3, 0.6}}, {-kPiOver6, {0.3, 0.6, 0.5}}, {0.0, {0.26, 0.45, 0.55}}};
  const RheologyModel m = RheologyModel::PerFlowType(laws);  // unsorted on input
  for (double inertial : {0.0, 1e-3, 0.1}) {
    for (const auto& l : laws) EXPECT_NEAR(m.Mu(inertial, l.theta), l.law.Mu(inertial), 1e-14);
    // monotone node values -> monotone interpolant, no overshoot
    double prev = m.Mu(inertial, -kPiOver6);
    for (int i = 1; i <= 200; ++i) {
      const double th = -kPiOver6 + i * (2 * kPiOver6) / 200;
      const double v = m.Mu(inertial, th);
      EXPECT_LE(v, prev + 1e-15) << inertial << " " << th;
      prev = v;
    }
    // dmu/dtheta = 3 cos(3 theta) dmu/dx vanishes at the meridians (smooth section)
    const double h = 1e-6;
    EXPECT_NEAR((m.Mu(inertial, -kPiOver6 + h) - m.Mu(inertial, -kPiOver6)) / h, 0.0, 1e-4);
    EXPECT_NEAR((m.Mu(inertial, kPiOver6) - m.Mu(inertial, kPiOver6 - h)) / h, 0.0, 1e-4);
  }
  // a local extremum at the middle node is kept (slope 0 there, no overshoot above it)
  const RheologyModel bump = RheologyModel::PerFlowType(
      {{-kPiOver6, {0.3, 0.0, 1.0}}, {0.0, {0.5, 0.0, 1.0}}, {kPiOver6, {0.3, 0.0, 1.0}}});
  for (int i = 0; i <= 100; ++i) {
    const double th = -kPiOver6 + i * (2 * kPiOver6) / 100;
    EXPECT_LE(bump.Mu(0.0, th), 0.5 + 1e-15);
    EXPECT_GE(bump.Mu(0.0, th), 0.3 - 1e-15);
  }
  // two nodes: linear in x = sin 3 theta
  const RheologyModel two =
      RheologyModel::PerFlowType({{-kPiOver6, {0.4, 0.0, 1.0}}, {kPiOver6, {0.2, 0.0, 1.0}}});
  EXPECT_NEAR(two.Mu(0.0, 0.0), 0.3, 1e-15);
  EXPECT_NEAR(two.MuX(0.0, 0.5), 0.25, 1e-15);
  // nodes not covering the range: constant beyond the end nodes
  const RheologyModel part =
      RheologyModel::PerFlowType({{-0.3, {0.4, 0.0, 1.0}}, {0.3, {0.2, 0.0, 1.0}}});
  EXPECT_NEAR(part.Mu(0.0, -kPiOver6), 0.4, 1e-15);
  EXPECT_NEAR(part.Mu(0.0, kPiOver6), 0.2, 1e-15);
  // validation
  EXPECT_THROW(RheologyModel::PerFlowType({{0.0, {0.3, 0.1, 0.5}}}), std::invalid_argument);
  EXPECT_THROW(RheologyModel::PerFlowType({{0.0, {0.3, 0.1, 0.5}}, {0.0, {0.3, 0.1, 0.5}}}),
               std::invalid_argument);
  EXPECT_THROW(RheologyModel::PerFlowType({{0.0, {0.3, 0.1, 0.5}}, {0.6, {0.3, 0.1, 0.5}}}),
               std::invalid_argument);
  EXPECT_THROW(RheologyModel::PerFlowType({{0.0, {0.3, 0.1, 0.5}}, {0.2, {0.3, 0.1, -0.5}}}),
               std::invalid_argument);
}

TEST(RheologyModel, LodeDependentA) {
  const Envelope mu_c = Envelope::FromMuTxc(EnvelopeKind::kMn, 0.3);
  const Envelope shape = Envelope::WillamWarnke(1.0, 0.7);
  const RheologyModel m = RheologyModel::LodeDependentA(mu_c, 0.6, shape, 0.5);
  const double inertial = 0.09;
  EXPECT_NEAR(m.Mu(inertial, -kPiOver6), 0.3 + 0.6 * 0.3, 1e-14);
  EXPECT_NEAR(m.Mu(inertial, kPiOver6), mu_c.MuTxe() + 0.6 * 0.7 * 0.3, 1e-14);
  EXPECT_NEAR(m.Mu(inertial, 0.1), mu_c.Mu(0.1) + 0.6 * shape.Mu(0.1) * 0.3, 1e-14);
  EXPECT_NEAR(m.Mu(0.0, 0.1), mu_c.Mu(0.1), 1e-15);
  EXPECT_EQ(m.ATxc(), 0.6);
  EXPECT_EQ(m.Alpha(), 0.5);
  EXPECT_THROW(RheologyModel::LodeDependentA(mu_c, -1.0, shape, 0.5), std::invalid_argument);
  EXPECT_THROW(RheologyModel::LodeDependentA(mu_c, 0.6, shape, 0.0), std::invalid_argument);
  EXPECT_THROW(RheologyModel::LodeDependentA(mu_c, 0.6, Envelope::MatsuokaNakai(0.0), 0.5),
               std::invalid_argument);
}

TEST(RheologyModel, InverseForStressControl) {
  for (const RheologyModel& m : AllModels()) {
    for (double inertial : {1e-6, 1e-3, 0.1, 2.0}) {
      for (double x : {-1.0, 0.0, 0.7}) {
        const double mu = m.MuX(inertial, x);
        EXPECT_NEAR(m.InertialNumber(mu, x), inertial, 1e-9 * inertial) << lc::ToString(m.Form());
      }
    }
    EXPECT_EQ(m.InertialNumber(0.01, 0.0), 0.0);  // below mu_c: no flow
  }
}

TEST(RheologyModel, FormStrings) {
  for (auto f : {lc::RateLawForm::kSeparable, lc::RateLawForm::kPerFlowType,
                 lc::RateLawForm::kLodeDependentA}) {
    EXPECT_EQ(lc::RateLawFormFromString(lc::ToString(f)), f);
  }
  EXPECT_EQ(lc::ToString(lc::RateLawForm::kLodeDependentA), "lode_dependent_A");
  EXPECT_THROW(lc::RateLawFormFromString("powerlaw"), std::invalid_argument);
  EXPECT_THROW(
      RheologyModel::PerFlowType({{0.0, {0.3, 0.1, 0.5}}, {0.2, {0.3, 0.1, 0.5}}}).EnvelopeAt(0.1),
      std::logic_error);
}

// The batched evaluation (used by the batched tensorial API) is the scalar one, bit for bit,
// for every form, at random (I, x), the meridians, I = 0 and beyond the x range.
TEST(RheologyModel, EvaluateNEqualsEvaluate) {
  std::vector<RheologyModel> models = AllModels();
  models.push_back(RheologyModel::Separable(EnvelopeKind::kLd, {0.3, 0.6, 1.0}));   // alpha = 1
  models.push_back(RheologyModel::Separable(EnvelopeKind::kMn, {0.3, 0.6, 0.37}));  // pow
  models.push_back(RheologyModel::Separable(EnvelopeKind::kMn, {1.6, 0.6, 0.5}));   // s capped
  const std::size_t n = 77;  // more than one internal chunk, not a multiple of it
  std::vector<double> inertial_numbers, x;
  lc::testing::RateLawStates(n, &inertial_numbers, &x);
  x[3] = std::nextafter(1.0, 2.0);
  x[4] = -1.5;
  std::vector<lc::RheologyPoint> out(n);
  for (const RheologyModel& m : models) {
    m.EvaluateN(n, inertial_numbers.data(), x.data(), out.data());
    for (std::size_t i = 0; i < n; ++i) {
      const lc::RheologyPoint r = m.Evaluate(inertial_numbers[i], x[i]);
      EXPECT_EQ(out[i].mu, r.mu) << i;
      EXPECT_EQ(out[i].i_dmu_di, r.i_dmu_di) << i;
      EXPECT_EQ(out[i].dmu_dx, r.dmu_dx) << i;
      if (std::isfinite(r.dmu_di)) {
        EXPECT_EQ(out[i].dmu_di, r.dmu_di) << i;
      } else {
        EXPECT_EQ(std::isinf(out[i].dmu_di), std::isinf(r.dmu_di)) << i;
      }
    }
  }
}

// The separable laws' mu(I, x) (the vectorised kernel behind evaluate and evaluate_n) against
// the envelope built from mu_TXC(I) (and Psi = mu_TXE(I)/mu_TXC(I) for WW, clamped to [1/2, 1])
// with libm's pow: WW with two exponents, with one (I^alpha computed once for both laws) and
// with alpha = 1/2.
TEST(RheologyModel, SeparableMatchesEnvelopeOfPowerLaws) {
  const PowerLaw c{0.3, 0.6, 0.8};
  struct Case {
    RheologyModel model;
    PowerLaw txc, txe;
  };
  std::vector<Case> cases;
  for (EnvelopeKind k : {EnvelopeKind::kDp, EnvelopeKind::kMn, EnvelopeKind::kLd}) {
    cases.push_back({RheologyModel::Separable(k, c), c, c});
  }
  for (const PowerLaw& e : {PowerLaw{0.24, 0.35, 0.6}, PowerLaw{0.24, 0.35, 0.8},
                            PowerLaw{0.2, 0.1, 0.8}}) {  // (the last: Psi clamped at 1/2)
    cases.push_back({RheologyModel::SeparableWillamWarnke(c, e), c, e});
  }
  const PowerLaw h{0.3, 0.6, 0.5}, he{0.24, 0.35, 0.5};
  cases.push_back({RheologyModel::SeparableWillamWarnke(h, he), h, he});
  for (const Case& k : cases) {
    const EnvelopeKind kind = k.model.GetEnvelopeKind();
    for (double inertial : {0.0, 1e-6, 1e-3, 0.05, 0.5}) {
      const double mt = k.txc.Mu(inertial);
      const double psi = std::clamp(k.txe.Mu(inertial) / mt, 0.5, 1.0);
      const Envelope env = kind == EnvelopeKind::kWw ? Envelope::FromMuTxc(kind, mt, psi)
                                                     : Envelope::FromMuTxc(kind, mt);
      for (double x : {-1.0, -0.6, 0.0, 0.4, 1.0}) {
        const double want = env.MuX(x);
        EXPECT_NEAR(k.model.Evaluate(inertial, x).mu, want, 1e-13 * want)
            << lc::ToString(kind) << " alpha " << k.txe.alpha << " I=" << inertial << " x=" << x;
      }
    }
  }
}
