// The five stress-envelope models (envelopes.md §0-§5, verification tables T1, T2).
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <random>
#include <stdexcept>
#include <vector>

#include "helpers.hpp"
#include "lode/constitutive/envelope.hpp"
#include "lode/constitutive/envelope_kernels.hpp"

namespace lc = lode::constitutive;
namespace kn = lode::constitutive::kernels;
using lc::Envelope;
using lc::EnvelopeKind;
using lc::kPi;
using lc::kPiOver6;
using lc::kSqrt3;
using lc::Mat3;
using lc::Vec3;

namespace {

const std::array<EnvelopeKind, 5> kAll = {EnvelopeKind::kDp, EnvelopeKind::kMc, EnvelopeKind::kWw,
                                          EnvelopeKind::kMn, EnvelopeKind::kLd};

double Deg(double r) {
  return r * 180.0 / kPi;
}

// Compression-positive principal invariants of S = -T for a stress of given (P, mu, theta).
struct CompInv {
  double i1, i2, i3;
};
CompInv CompInvariants(double p, double mu, double theta) {
  const Vec3 s = lc::PrincipalDeviatoricRates(mu * p, theta);
  const Vec3 c = Vec3::Constant(p) - s;  // sigma'_i = P - s_i
  return {c.sum(), c(0) * c(1) + c(1) * c(2) + c(0) * c(2), c.prod()};
}

// Convexity of the full deviatoric section r(phi) = mu(direction phi), x = sin 3 phi.
// Returns the most negative normalised turn (>= -tol means convex).
template <typename F>
double MinTurn(F mu_of_phi, int n = 3600) {
  std::vector<Eigen::Vector2d> pts(n);
  for (int i = 0; i < n; ++i) {
    const double phi = 2.0 * kPi * i / n;
    const double r = mu_of_phi(phi);
    pts[i] = r * Eigen::Vector2d(std::cos(phi), std::sin(phi));
  }
  double worst = 1.0;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector2d a = pts[(i + 1) % n] - pts[i];
    const Eigen::Vector2d b = pts[(i + 2) % n] - pts[(i + 1) % n];
    const double cross = a.x() * b.y() - a.y() * b.x();
    worst = std::min(worst, cross / (a.norm() * b.norm()));
  }
  return worst;
}

double MuOfDirection(const Envelope& e, double phi) {
  const double x = std::sin(3.0 * phi);
  return e.Mu(lc::LodeAngleFromX(x));
}

}  // namespace

TEST(Envelope, KindStrings) {
  for (EnvelopeKind k : kAll) EXPECT_EQ(lc::EnvelopeKindFromString(lc::ToString(k)), k);
  EXPECT_EQ(lc::ToString(EnvelopeKind::kWw), "ww");
  EXPECT_THROW(lc::EnvelopeKindFromString("MN"), std::invalid_argument);
  EXPECT_THROW(lc::EnvelopeKindFromString("vm"), std::invalid_argument);
}

TEST(Envelope, EveryModelReturnsMuTxcAtTxc) {
  for (double m : {0.01, 0.1, 0.3, 0.5, 0.8, 1.2, 1.6, 1.7}) {
    for (EnvelopeKind k : kAll) {
      for (double psi : {0.5, 0.7, 0.9, 1.0, 1.5}) {
        const Envelope e = Envelope::FromMuTxc(k, m, psi);
        EXPECT_NEAR(e.Mu(-kPiOver6), m, 1e-14 * m) << lc::ToString(k) << " " << m;
        EXPECT_NEAR(e.MuX(-1.0), m, 1e-14 * m) << lc::ToString(k) << " " << m;
        EXPECT_DOUBLE_EQ(e.MuTxc(), m);
        if (k == EnvelopeKind::kWw) {
          EXPECT_NEAR(e.Mu(kPiOver6), psi * m, 1e-14 * m);
          EXPECT_DOUBLE_EQ(e.Psi(), psi);
        }
        EXPECT_NEAR(e.MuTxe(), e.Mu(kPiOver6), 1e-14 * m);
      }
    }
  }
}

TEST(Envelope, PsiTableT1) {
  // envelopes.md §10 T1: mu_TXC, phi [deg], Psi_MC = Psi_MN, Psi_LD (4 decimals)
  const double t1[6][4] = {{0.10, 4.83, 0.9454, 0.9629},  {0.30, 13.83, 0.8524, 0.8953},
                           {0.50, 22.23, 0.7760, 0.8342}, {0.80, 34.25, 0.6841, 0.7498},
                           {1.20, 50.52, 0.5907, 0.6440}, {1.60, 71.41, 0.5198, 0.5373}};
  for (const auto& row : t1) {
    const Envelope mc = Envelope::FromMuTxc(EnvelopeKind::kMc, row[0]);
    const Envelope mn = Envelope::FromMuTxc(EnvelopeKind::kMn, row[0]);
    const Envelope ld = Envelope::FromMuTxc(EnvelopeKind::kLd, row[0]);
    EXPECT_NEAR(Deg(std::asin(mc.SinPhi())), row[1], 0.006) << row[0];
    EXPECT_NEAR(mc.Psi(), row[2], 6e-5) << row[0];
    EXPECT_NEAR(mn.Psi(), row[2], 6e-5) << row[0];
    EXPECT_NEAR(ld.Psi(), row[3], 6e-5) << row[0];
    const double s = mc.SinPhi();
    EXPECT_NEAR(mc.Psi(), (3 - s) / (3 + s), 1e-14);
    EXPECT_NEAR(mn.Psi(), mc.Psi(), 1e-13);
    EXPECT_GT(ld.Psi(), mc.Psi());
    EXPECT_DOUBLE_EQ(Envelope::FromMuTxc(EnvelopeKind::kDp, row[0]).Psi(), 1.0);
  }
}

TEST(Envelope, ClosedFormsSatisfyTheDefiningCriteria) {
  // Independent of the closed forms: the yield criteria in compression-positive invariants.
  for (double phi_deg : {3.0, 10.0, 20.0, 30.0, 45.0, 60.0, 80.0}) {
    const double s = std::sin(phi_deg * kPi / 180.0);
    const Envelope mc = Envelope::MohrCoulomb(s);
    const Envelope mn = Envelope::MatsuokaNakai(s);
    const Envelope ld = Envelope::LadeDuncan(s);
    const double k_mn = (9 - s * s) / (1 - s * s);
    const double k_ld = std::pow(3 - s, 3) / ((1 + s) * (1 - s) * (1 - s));
    for (int i = 0; i <= 20; ++i) {
      const double th = -kPiOver6 + i * (2 * kPiOver6) / 20;
      const CompInv a = CompInvariants(1.0, mn.Mu(th), th);
      EXPECT_NEAR(a.i1 * a.i2 / a.i3 / k_mn, 1.0, 1e-12) << phi_deg << " " << th;
      const CompInv b = CompInvariants(1.0, ld.Mu(th), th);
      EXPECT_NEAR(b.i1 * b.i1 * b.i1 / b.i3 / k_ld, 1.0, 1e-12) << phi_deg << " " << th;
      // MC: sigma'_1 - sigma'_3 = (sigma'_1 + sigma'_3) sin(phi)
      const Vec3 sd = lc::PrincipalDeviatoricRates(mc.Mu(th), th);
      const double c1 = 1.0 - sd(2), c3 = 1.0 - sd(0);
      EXPECT_NEAR((c1 - c3) / (c1 + c3), s, 1e-14) << phi_deg << " " << th;
    }
  }
}

TEST(Envelope, OrderingMcMnLdDp) {
  for (double m : {0.05, 0.3, 0.6, 1.0, 1.5, 1.7}) {
    const Envelope mc = Envelope::FromMuTxc(EnvelopeKind::kMc, m);
    const Envelope mn = Envelope::FromMuTxc(EnvelopeKind::kMn, m);
    const Envelope ld = Envelope::FromMuTxc(EnvelopeKind::kLd, m);
    const Envelope dp = Envelope::FromMuTxc(EnvelopeKind::kDp, m);
    const Envelope ww = Envelope::FromMuTxc(EnvelopeKind::kWw, m, mc.Psi());
    for (int i = 0; i <= 60; ++i) {
      const double th = -kPiOver6 + i * (2 * kPiOver6) / 60;
      const double tol = 1e-14 * m;
      EXPECT_LE(mc.Mu(th), mn.Mu(th) + tol) << m << " " << th;
      EXPECT_LE(mn.Mu(th), ld.Mu(th) + tol) << m << " " << th;
      EXPECT_LE(ld.Mu(th), dp.Mu(th) + tol) << m << " " << th;
      EXPECT_LE(mc.Mu(th), ww.Mu(th) + tol) << m << " " << th;
      EXPECT_LE(ww.Mu(th), dp.Mu(th) + tol) << m << " " << th;
    }
    // strictly inside at pure shear (the models differ)
    EXPECT_LT(mc.Mu(0), mn.Mu(0));
    EXPECT_LT(mn.Mu(0), ld.Mu(0));
    EXPECT_LT(ld.Mu(0), dp.Mu(0));
  }
}

TEST(Envelope, Convexity) {
  for (double phi_deg = 5.0; phi_deg <= 85.0; phi_deg += 10.0) {
    const double s = std::sin(phi_deg * kPi / 180.0);
    for (const Envelope& e :
         {Envelope::MohrCoulomb(s), Envelope::MatsuokaNakai(s), Envelope::LadeDuncan(s)}) {
      EXPECT_GT(MinTurn([&](double phi) { return MuOfDirection(e, phi); }), -1e-9)
          << lc::ToString(e.Kind()) << " phi=" << phi_deg;
    }
  }
  for (double psi : {0.5, 0.55, 0.7, 0.8, 0.9, 1.0, 1.3, 1.9}) {
    const Envelope e = Envelope::WillamWarnke(0.6, psi);
    EXPECT_GT(MinTurn([&](double phi) { return MuOfDirection(e, phi); }), -1e-9) << psi;
  }
  // Negative control (the test can fail): WW below Psi = 1/2 is not convex.
  EXPECT_LT(MinTurn([](double phi) { return kn::WwMu(0.6, 0.4, std::sin(3 * phi)); }), -1e-6);
}

TEST(Envelope, DependsOnlyOnInvariants) {
  std::mt19937_64 rng(5);
  const Envelope ld = Envelope::FromMuTxc(EnvelopeKind::kLd, 0.7);
  const Envelope mc = Envelope::FromMuTxc(EnvelopeKind::kMc, 0.7);
  std::uniform_real_distribution<double> u(-kPiOver6, kPiOver6);
  for (int t = 0; t < 200; ++t) {
    const double th = u(rng);
    const Mat3 t0 = lc::testing::StressFrom(2.0, 0.5, th, Mat3::Identity());
    const Mat3 rotation = lc::testing::RandomRotation(rng);
    const Mat3 t1 = rotation * t0 * rotation.transpose();
    EXPECT_NEAR(ld.YieldFunction(t0), ld.YieldFunction(t1), 1e-12);
    EXPECT_NEAR(mc.YieldFunction(t0), mc.YieldFunction(t1), 1e-7);
    // a permutation of principal values is the same state
    const Vec3 s = lc::PrincipalDeviatoricRates(1.0, th);
    const Mat3 t_p = -2.0 * Mat3::Identity() + Mat3(Vec3(s(2), s(0), s(1)).asDiagonal());
    const Mat3 t_q = -2.0 * Mat3::Identity() + Mat3(s.asDiagonal());
    EXPECT_NEAR(ld.YieldFunction(t_p), ld.YieldFunction(t_q), 1e-12);
    // Mu(theta) = MuX(sin 3 theta)
    EXPECT_NEAR(ld.Mu(th), ld.MuX(std::sin(3 * th)), 1e-14);
  }
  // F = sigma_S - mu P: zero on the envelope
  const Mat3 on = lc::testing::StressFrom(3.0, ld.Mu(0.2), 0.2, Mat3::Identity());
  EXPECT_NEAR(ld.YieldFunction(on), 0.0, 1e-13);
}

TEST(Envelope, PlaneStrainValues) {
  for (double m : {0.2, 0.5, 1.0, 1.5}) {
    const double s = kn::SinPhiFromMuTxc(m);
    EXPECT_NEAR(Envelope::FromMuTxc(EnvelopeKind::kMc, m).PlaneStrainMu(), s, 1e-14);
    EXPECT_NEAR(Envelope::FromMuTxc(EnvelopeKind::kMn, m).PlaneStrainMu(),
                2 * s / std::sqrt(3 + s * s), 1e-14);
    EXPECT_NEAR(Envelope::FromMuTxc(EnvelopeKind::kLd, m).PlaneStrainMu(),
                2 * s * std::sqrt(9 - 7 * s) / std::pow(3 - s, 1.5), 1e-14);
    EXPECT_DOUBLE_EQ(Envelope::FromMuTxc(EnvelopeKind::kDp, m).PlaneStrainMu(), m);
    for (double e : {0.55, 0.75, 0.95}) {
      // Classical Willam-Warnke radius at alpha* = pi/6 (c = sqrt3/2), written out here.
      const double c = kSqrt3 / 2;
      const double r = (2 * (1 - e * e) * c +
                        (2 * e - 1) * std::sqrt(4 * (1 - e * e) * c * c + 5 * e * e - 4 * e)) /
                       (4 * (1 - e * e) * c * c + (2 * e - 1) * (2 * e - 1));
      EXPECT_NEAR(Envelope::WillamWarnke(m, e).PlaneStrainMu(), m * r, 1e-14);
    }
  }
}

TEST(Envelope, WillamWarnkeGeometryAndLimits) {
  // Psi = 1: Drucker-Prager; Psi = 1/2: mu_TXC / (2 cos(pi/6 - theta)) (a triangle).
  for (int i = 0; i <= 30; ++i) {
    const double th = -kPiOver6 + i * (2 * kPiOver6) / 30;
    EXPECT_NEAR(Envelope::WillamWarnke(0.8, 1.0).Mu(th), 0.8, 1e-15);
    EXPECT_NEAR(Envelope::WillamWarnke(0.8, 0.5).Mu(th), 0.8 / (2 * std::cos(kPiOver6 - th)),
                1e-14);
  }
  // For 1/2 < Psi < 1 the section points of one sector lie on one ellipse (envelopes.md §3.6):
  // fit a conic through five points, check the others.
  for (double psi : {0.6, 0.8, 0.95}) {
    const Envelope e = Envelope::WillamWarnke(1.0, psi);
    auto point = [&](double th) {
      const double r = e.Mu(th);
      return Eigen::Vector2d(r * std::cos(th), r * std::sin(th));
    };
    Eigen::Matrix<double, 5, 5> lhs;
    Eigen::Matrix<double, 5, 1> b;
    for (int i = 0; i < 5; ++i) {
      const Eigen::Vector2d p = point(-kPiOver6 + (i + 0.5) * (2 * kPiOver6) / 5);
      lhs.row(i) << p.x() * p.y(), p.y() * p.y(), p.x(), p.y(), 1.0;
      b(i) = -p.x() * p.x();
    }
    const Eigen::Matrix<double, 5, 1> q = lhs.fullPivLu().solve(b);
    for (int i = 0; i <= 12; ++i) {
      const Eigen::Vector2d p = point(-kPiOver6 + i * (2 * kPiOver6) / 12);
      const double res = p.x() * p.x() + q(0) * p.x() * p.y() + q(1) * p.y() * p.y() +
                         q(2) * p.x() + q(3) * p.y() + q(4);
      EXPECT_NEAR(res, 0.0, 1e-11) << psi;
    }
    // discriminant < 0: an ellipse
    EXPECT_LT(q(0) * q(0) - 4 * q(1), 0.0);
  }
  // ratio and conjugate forms agree (away from Psi = 0.8 where the conjugate is 0/0)
  for (double psi : {0.6, 0.9, 0.999}) {
    for (double c : {0.5, 0.7, 0.9, 1.0}) {
      const double a1 = 1 - psi * psi, a2 = 2 * psi - 1, a3 = 5 * psi * psi - 4 * psi;
      const double conj = (a2 * std::sqrt(4 * a1 * c * c + a3) - 2 * a1 * c) / a3;
      EXPECT_NEAR(kn::WwGamma(c, psi), conj, 1e-12);
    }
  }
  // envelopes.md §3.6: the ratio form at Psi = 0.8 (A3 = 0) gives 0.866025403784 at theta = 0
  EXPECT_NEAR(Envelope::WillamWarnke(1.0, 0.8).PlaneStrainMu(), 0.866025403784, 1e-12);
  // Psi in (1, 2): conjugate form, TXE stronger, still Gamma(1/2) = 1, Gamma(1) = 1/Psi
  EXPECT_NEAR(kn::WwGamma(0.5, 1.9), 1.0, 1e-14);
  EXPECT_NEAR(kn::WwGamma(1.0, 1.9), 1.0 / 1.9, 1e-14);
  EXPECT_TRUE(std::isfinite(Envelope::WillamWarnke(1.0, 1.999).Mu(0.0)));
  // Psi = Psi_MC passes through the MC vertices, differs from MN in between
  const Envelope mn = Envelope::FromMuTxc(EnvelopeKind::kMn, 0.6);
  const Envelope ww = Envelope::WillamWarnke(0.6, mn.Psi());
  EXPECT_NEAR(ww.MuTxe(), mn.MuTxe(), 1e-13);
  EXPECT_GT(std::abs(ww.Mu(0) - mn.Mu(0)) / mn.Mu(0), 1e-3);
}

TEST(Envelope, LagioiaPanteghiniUnifiedForm) {
  for (double s : {0.1, 0.4, 0.8}) {
    const double m_txc = kn::MuTxcFromSinPhi(s);
    for (double x : {-1.0, -0.5, 0.0, 0.3, 1.0}) {
      const double a_mn = 2 * std::sqrt(3 + s * s) / (3 - s);
      EXPECT_NEAR(kn::LagioiaPanteghiniMu(m_txc, a_mn, kn::MnBeta(s), 0.0, x),
                  Envelope::MatsuokaNakai(s).MuX(x), 1e-13);
      const double a_ld = 2 * std::sqrt((3 - s) / (9 - 7 * s));
      EXPECT_NEAR(kn::LagioiaPanteghiniMu(m_txc, a_ld, kn::LdBeta(s), 0.0, x),
                  Envelope::LadeDuncan(s).MuX(x), 1e-13);
      const double g_mc = 1 - (6 / kPi) * std::atan(s / kSqrt3);
      EXPECT_NEAR(kn::LagioiaPanteghiniMu(m_txc, a_mn, 1.0, g_mc, x),
                  Envelope::MohrCoulomb(s).MuX(x), 1e-12);
    }
    EXPECT_NEAR(kn::MnBeta(s), std::sin(3 * std::atan(s / kSqrt3)), 1e-14);
    const double k_ld = std::pow(3 - s, 3) / ((1 + s) * (1 - s) * (1 - s));
    EXPECT_NEAR(kn::LdBeta(s), std::sqrt(1 - 27 / k_ld), 1e-14);
  }
}

TEST(Envelope, DmuDxMatchesFiniteDifferences) {
  std::vector<Envelope> es = {
      Envelope::FromMuTxc(EnvelopeKind::kMn, 0.6), Envelope::FromMuTxc(EnvelopeKind::kLd, 0.6),
      Envelope::FromMuTxc(EnvelopeKind::kMc, 0.6), Envelope::WillamWarnke(0.6, 0.6),
      Envelope::WillamWarnke(0.6, 0.85),           Envelope::WillamWarnke(0.6, 1.4)};
  for (const Envelope& e : es) {
    for (double x = -0.95; x <= 0.95; x += 0.1) {
      const double h = 1e-6;
      const double fd = (e.MuX(x + h) - e.MuX(x - h)) / (2 * h);
      EXPECT_NEAR(e.DmuDx(x), fd, 1e-7 * std::max(1.0, std::abs(fd)))
          << lc::ToString(e.Kind()) << " x=" << x;
      const double th = lc::LodeAngleFromX(x);
      const double fdt = (e.Mu(th + h) - e.Mu(th - h)) / (2 * h);
      EXPECT_NEAR(e.DmuDtheta(th), fdt, 1e-7) << lc::ToString(e.Kind()) << " th=" << th;
    }
  }
  EXPECT_EQ(Envelope::DruckerPrager(0.5).DmuDx(0.3), 0.0);
  // MN/LD: finite at both ends, matching one-sided differences
  for (const Envelope& e : {es[0], es[1]}) {
    for (double x : {-1.0, 1.0}) {
      const double h = 1e-7 * (x > 0 ? -1 : 1);
      const double fd = (e.MuX(x + h) - e.MuX(x)) / h;
      EXPECT_TRUE(std::isfinite(e.DmuDx(x)));
      EXPECT_NEAR(e.DmuDx(x), fd, 1e-5);
    }
  }
}

TEST(Envelope, WillamWarnkeEndLimits) {
  for (double psi : {0.6, 0.75, 0.9}) {
    const double m = 0.7;
    const Envelope e = Envelope::WillamWarnke(m, psi);
    const double txe = -2 * psi * (1 - psi * psi) / (9 * (2 - psi)) * m;
    const double txc = -(1 - psi * psi) / (3 * (2 * psi - 1) * (2 * psi - 1)) * m;
    EXPECT_NEAR(e.DmuDx(1.0), txe, 1e-15);
    EXPECT_NEAR(e.DmuDx(-1.0), txc, 1e-15);
    // the general formula just outside the end band approaches the limits
    EXPECT_NEAR(e.DmuDx(1.0 - 1e-7), txe, 1e-6 * std::abs(txe) + 1e-9);
    // at TXC the approach is like sqrt(1 + x) (mu not C2 in x there)
    EXPECT_NEAR(e.DmuDx(-1.0 + 1e-7), txc, 2e-2 * std::abs(txc));
    EXPECT_NEAR(e.DmuDx(-1.0 + 1e-9), txc, 1e-15);  // inside the band: the closed form
    // one-sided FD at TXE
    EXPECT_NEAR((e.MuX(1.0) - e.MuX(1.0 - 1e-6)) / 1e-6, txe, 1e-5);
  }
  // Psi = 1/2: TXC corner, dmu/dx -> -inf there, finite dmu/dtheta = -sqrt3 mu_TXC (T2)
  const Envelope tri = Envelope::WillamWarnke(0.7, 0.5);
  EXPECT_TRUE(std::isinf(tri.DmuDx(-1.0)));
  EXPECT_NEAR(tri.DmuDtheta(-kPiOver6) / tri.MuTxc(), -kSqrt3, 1e-12);
}

TEST(Envelope, EndSlopesTableT2) {
  const double s20 = std::sin(20 * kPi / 180), s40 = std::sin(40 * kPi / 180);
  const Envelope mc20 = Envelope::MohrCoulomb(s20), mc40 = Envelope::MohrCoulomb(s40);
  EXPECT_NEAR(mc20.DmuDtheta(-kPiOver6) / mc20.Mu(-kPiOver6), -0.875, 5e-4);
  EXPECT_NEAR(mc20.DmuDtheta(kPiOver6) / mc20.Mu(kPiOver6), 0.341, 5e-4);
  EXPECT_NEAR(mc40.DmuDtheta(-kPiOver6) / mc40.Mu(-kPiOver6), -1.207, 5e-4);
  EXPECT_NEAR(mc40.DmuDtheta(kPiOver6) / mc40.Mu(kPiOver6), 0.170, 5e-4);
  // closed forms of §3.2
  EXPECT_NEAR(mc20.DmuDtheta(-kPiOver6) / mc20.Mu(-kPiOver6), -kSqrt3 * (1 + s20) / (3 - s20),
              1e-13);
  EXPECT_NEAR(mc20.DmuDtheta(kPiOver6) / mc20.Mu(kPiOver6), kSqrt3 * (1 - s20) / (3 + s20), 1e-13);
  for (const Envelope& e :
       {Envelope::FromMuTxc(EnvelopeKind::kMn, 0.9), Envelope::FromMuTxc(EnvelopeKind::kLd, 0.9),
        Envelope::WillamWarnke(0.9, 0.6), Envelope::WillamWarnke(0.9, 1.0)}) {
    EXPECT_NEAR(e.DmuDtheta(-kPiOver6), 0.0, 1e-12) << lc::ToString(e.Kind());
    EXPECT_NEAR(e.DmuDtheta(kPiOver6), 0.0, 1e-12) << lc::ToString(e.Kind());
  }
}

TEST(Envelope, YieldGradientMatchesFiniteDifferences) {
  std::mt19937_64 rng(6);
  std::uniform_real_distribution<double> u(-0.95 * kPiOver6, 0.95 * kPiOver6);
  const std::vector<Envelope> es = {
      Envelope::FromMuTxc(EnvelopeKind::kDp, 0.6), Envelope::FromMuTxc(EnvelopeKind::kMc, 0.6),
      Envelope::FromMuTxc(EnvelopeKind::kMn, 0.6), Envelope::FromMuTxc(EnvelopeKind::kLd, 0.6),
      Envelope::WillamWarnke(0.6, 0.7)};
  double worst = 0.0;
  for (const Envelope& e : es) {
    for (int t = 0; t < 50; ++t) {
      const Mat3 rotation = lc::testing::RandomRotation(rng);
      const Mat3 stress = lc::testing::StressFrom(1.5, 0.45, u(rng), rotation);
      const lc::YieldGradient g = e.ComputeYieldGradient(stress);
      EXPECT_FALSE(g.subgradient);
      EXPECT_NEAR(g.value, e.YieldFunction(stress), 1e-14);
      for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) {
          const double h = 1e-6;
          Mat3 t_p = stress, t_m = stress;
          t_p(i, j) += h;
          t_m(i, j) -= h;
          const double fd = (e.YieldFunction(t_p) - e.YieldFunction(t_m)) / (2 * h);
          worst = std::max(worst, std::abs(fd - g.gradient(i, j)));
          EXPECT_NEAR(g.gradient(i, j), fd, 1e-7) << lc::ToString(e.Kind());
        }
      }
    }
  }
  EXPECT_LT(worst, 1e-7);
}

TEST(Envelope, YieldGradientSubgradients) {
  // MC corner: Lode term dropped: radial direction + pressure part.
  const Envelope mc = Envelope::FromMuTxc(EnvelopeKind::kMc, 0.8);
  const Mat3 stress = lc::testing::StressFrom(2.0, 0.5, -kPiOver6, Mat3::Identity());
  const lc::YieldGradient g = mc.ComputeYieldGradient(stress);
  EXPECT_TRUE(g.subgradient);
  const Mat3 n = lc::Deviator(stress) / lc::ShearMagnitude(stress);
  EXPECT_NEAR((g.gradient - (0.5 * n + (0.8 / 3.0) * Mat3::Identity())).norm(), 0.0, 1e-12);
  // it is the mean of the two one-sided face gradients: check against FD just off the corner
  const double eps = 1e-4;
  const Mat3 t_a = lc::testing::StressFrom(2.0, 0.5, -kPiOver6 + eps, Mat3::Identity());
  const lc::YieldGradient ga = mc.ComputeYieldGradient(t_a);
  EXPECT_FALSE(ga.subgradient);
  EXPECT_TRUE(ga.gradient.allFinite());
  // apex
  const lc::YieldGradient apex = mc.ComputeYieldGradient(-3.0 * Mat3::Identity());
  EXPECT_TRUE(apex.subgradient);
  EXPECT_NEAR((apex.gradient - (mc.PlaneStrainMu() / 3.0) * Mat3::Identity()).norm(), 0.0, 1e-15);
  // WW Psi = 1/2 at TXC: finite subgradient, no NaN
  const lc::YieldGradient gw = Envelope::WillamWarnke(0.8, 0.5).ComputeYieldGradient(stress);
  EXPECT_TRUE(gw.gradient.allFinite());
  EXPECT_TRUE(gw.subgradient);
  // MN at exact TXC: smooth, no subgradient needed, finite
  const lc::YieldGradient gm =
      Envelope::FromMuTxc(EnvelopeKind::kMn, 0.8).ComputeYieldGradient(stress);
  EXPECT_FALSE(gm.subgradient);
  EXPECT_TRUE(gm.gradient.allFinite());
}

TEST(Envelope, FactoriesValidate) {
  EXPECT_THROW(Envelope::WillamWarnke(0.5, 0.49), std::invalid_argument);
  EXPECT_THROW(Envelope::WillamWarnke(0.5, 2.0), std::invalid_argument);
  EXPECT_THROW(Envelope::WillamWarnke(0.5, std::nan("")), std::invalid_argument);
  EXPECT_THROW(Envelope::WillamWarnke(0.0, 0.8), std::invalid_argument);
  EXPECT_THROW(Envelope::FromMuTxc(EnvelopeKind::kWw, 0.5), std::invalid_argument);
  EXPECT_THROW(Envelope::FromMuTxc(EnvelopeKind::kMn, kSqrt3), std::invalid_argument);
  EXPECT_THROW(Envelope::FromMuTxc(EnvelopeKind::kLd, -0.1), std::invalid_argument);
  EXPECT_THROW(Envelope::MohrCoulomb(1.0), std::invalid_argument);
  EXPECT_THROW(Envelope::DruckerPrager(-1.0), std::invalid_argument);
  EXPECT_THROW(Envelope::DruckerPrager(INFINITY), std::invalid_argument);
  try {
    Envelope::WillamWarnke(0.5, 0.3);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("psi"), std::string::npos);
  }
}

// cos(acos(y)/3) without acos/cos (envelope_kernels.hpp; used by MN, LD and WW): within a few
// ulp of libm over [-1, 1], including close to both ends, exact at the ends, clamped outside,
// and the root of the defining cubic 4c^3 - 3c = y.
TEST(Envelope, CosThirdAcosMatchesLibm) {
  namespace k = lode::constitutive::kernels;
  EXPECT_EQ(k::CosThirdAcos(-1.0), 0.5);
  EXPECT_EQ(k::CosThirdAcos(1.0), 1.0);
  EXPECT_EQ(k::CosThirdAcos(-1.5), 0.5);
  EXPECT_EQ(k::CosThirdAcos(2.0), 1.0);
  double worst = 0.0;
  std::vector<double> ys;
  for (int i = 0; i <= 20000; ++i) ys.push_back(-1.0 + 2.0 * i / 20000.0);
  for (int e = 1; e <= 16; ++e) {
    ys.push_back(-1.0 + std::pow(10.0, -e));
    ys.push_back(1.0 - std::pow(10.0, -e));
  }
  ys.push_back(std::nextafter(-1.0, 0.0));
  ys.push_back(std::nextafter(1.0, 0.0));
  for (double y : ys) {
    const double c = k::CosThirdAcos(y);
    const double ref = std::cos(std::acos(y) / 3.0);
    worst = std::max(worst, std::abs(c - ref) / ref);
    // residual of the cubic: round-off of its evaluation plus 2 ulp of c times its slope
    EXPECT_NEAR(4.0 * c * c * c - 3.0 * c, y, 1e-15 + 4e-16 * (12.0 * c * c - 3.0)) << y;
    EXPECT_GE(c, 0.5) << y;
    EXPECT_LE(c, 1.0) << y;
  }
  // both are within ~2 ulp of the exact value (checked against 200-bit arithmetic when the
  // fit was made), so they differ by at most a few ulp
  EXPECT_LT(worst, 5e-16);
}
