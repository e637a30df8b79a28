// Invariants, Lode angle conventions and principal decomposition (docs/conventions.md §2,
// docs/reference/envelopes.md §1-§2.1).
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <limits>
#include <random>

#include "helpers.hpp"
#include "lode/constitutive/invariants.hpp"

namespace lc = lode::constitutive;
using lc::kPiOver6;
using lc::kSqrt3;
using lc::Mat3;
using lc::Vec3;

TEST(Invariants, BasicValues) {
  Mat3 a;
  a << 1, 2, 0, 2, 3, 0, 0, 0, 5;
  EXPECT_DOUBLE_EQ(lc::Pressure(a), -3.0);
  const Mat3 d = lc::Deviator(a);
  EXPECT_NEAR(d.trace(), 0.0, 1e-15);
  EXPECT_DOUBLE_EQ(d(0, 0), -2.0);
  // dev = [[-2,2,0],[2,0,0],[0,0,2]]: J2 = (4 + 0 + 4 + 2*4)/2 = 8, J3 = det = -8.
  EXPECT_NEAR(lc::J2(a), 8.0, 1e-14);
  EXPECT_NEAR(lc::J3(a), -8.0, 1e-13);
  EXPECT_NEAR(lc::ShearMagnitude(a), std::sqrt(8.0), 1e-14);
  // x = (3 sqrt3/2) J3 / J2^{3/2}
  EXPECT_NEAR(lc::Sin3theta(a), 1.5 * kSqrt3 * (-8.0) / std::pow(8.0, 1.5), 1e-14);
}

TEST(Invariants, ConventionTxcTxe) {
  // docs/conventions.md §2: diag(1, 1, -2) (rates) gives theta = -pi/6 (TXC); TXE +pi/6.
  const Mat3 txc_rate = Vec3(1, 1, -2).asDiagonal();
  EXPECT_NEAR(lc::LodeAngle(txc_rate), -kPiOver6, 1e-7);
  EXPECT_DOUBLE_EQ(lc::LodeAngleEigen(txc_rate), -kPiOver6);
  EXPECT_DOUBLE_EQ(lc::Sin3theta(txc_rate), -1.0);
  // the matching stress: axial the most compressive (envelopes.md §1 unit test)
  const Mat3 txc_stress = Vec3(-0.75, -0.75, -1.5).asDiagonal();
  EXPECT_NEAR(lc::LodeAngle(txc_stress), -kPiOver6, 1e-7);
  EXPECT_NEAR(lc::LodeAngleEigen(txc_stress), -kPiOver6, 1e-15);
  const Mat3 txe_rate = Vec3(2, -1, -1).asDiagonal();
  EXPECT_NEAR(lc::LodeAngle(txe_rate), kPiOver6, 1e-7);
  EXPECT_NEAR(lc::LodeAngleEigen(txe_rate), kPiOver6, 1e-15);
  const Mat3 shear = Vec3(1, -1, 0).asDiagonal();
  EXPECT_NEAR(lc::LodeAngle(shear), 0.0, 1e-15);
  EXPECT_NEAR(lc::LodeAngleEigen(shear), 0.0, 1e-15);
  // simple shear velocity gradient v_x = gdot y: D = sym(L) is pure shear, eps_S = gdot/2
  Mat3 vel_grad = Mat3::Zero();
  vel_grad(0, 1) = 2.0;
  const Mat3 rate = 0.5 * (vel_grad + vel_grad.transpose());
  EXPECT_NEAR(lc::ShearMagnitude(rate), 1.0, 1e-15);
  EXPECT_NEAR(lc::LodeAngle(rate), 0.0, 1e-15);
}

TEST(Invariants, PrincipalDeviatoricRates) {
  const Vec3 txc = lc::PrincipalDeviatoricRates(1.0, -kPiOver6);
  EXPECT_NEAR(txc(0), 1.0 / kSqrt3, 1e-15);
  EXPECT_NEAR(txc(1), 1.0 / kSqrt3, 1e-15);
  EXPECT_NEAR(txc(2), -2.0 / kSqrt3, 1e-15);
  for (double th = -kPiOver6; th <= kPiOver6 + 1e-12; th += kPiOver6 / 7) {
    const Vec3 d = lc::PrincipalDeviatoricRates(2.5, th);
    EXPECT_NEAR(d.sum(), 0.0, 1e-14);
    EXPECT_GE(d(0), d(1) - 1e-14);
    EXPECT_GE(d(1), d(2) - 1e-14);
    const Mat3 m = lc::DeviatorFromLode(2.5, th);
    EXPECT_NEAR(lc::ShearMagnitude(m), 2.5, 1e-13);
    EXPECT_NEAR(lc::LodeAngleEigen(m), th, 1e-14);
    EXPECT_NEAR(lc::LodeAngle(m), th, 1e-7);
  }
}

TEST(Invariants, RoundTripRandomOrientations) {
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> u(-kPiOver6, kPiOver6);
  for (int t = 0; t < 2000; ++t) {
    const double th = u(rng);
    const Mat3 rotation = lc::testing::RandomRotation(rng);
    const Mat3 tensor = lc::testing::StressFrom(0.7, 0.4, th, rotation);
    EXPECT_NEAR(lc::LodeAngleEigen(tensor), th, 2e-14);
    // invariant route: accurate to ~1e-12 away from the ends, ~sqrt(eps) at them
    const double tol = std::abs(std::abs(th) - kPiOver6) > 1e-3 ? 1e-11 : 1e-7;
    EXPECT_NEAR(lc::LodeAngle(tensor), th, tol);
    EXPECT_NEAR(lc::Pressure(tensor), 0.7, 1e-14);
    EXPECT_NEAR(lc::ShearMagnitude(tensor), 0.28, 1e-14);
  }
}

TEST(Invariants, ExactTxcTxeInRandomOrientationsNeverNaN) {
  // The note found |x| > 1 in 42 % of such trials without clamping (§2.1).
  std::mt19937_64 rng(2);
  int outside_before_clamp = 0;
  for (int t = 0; t < 20000; ++t) {
    const bool txc = t % 2 == 0;
    const Mat3 rotation = lc::testing::RandomRotation(rng);
    const Mat3 tensor = lc::testing::RotatedDiag(rotation, txc ? Vec3(1, 1, -2) : Vec3(2, -1, -1));
    const Mat3 s = lc::Deviator(tensor);
    const double raw =
        1.5 * kSqrt3 * s.determinant() / std::pow(0.5 * (s.array() * s.array()).sum(), 1.5);
    if (std::abs(raw) > 1.0) ++outside_before_clamp;
    const double x = lc::Sin3theta(tensor);
    ASSERT_TRUE(std::isfinite(x));
    ASSERT_LE(std::abs(x), 1.0);
    const double th1 = lc::LodeAngle(tensor);
    const double th2 = lc::LodeAngleEigen(tensor);
    ASSERT_TRUE(std::isfinite(th1) && std::isfinite(th2));
    ASSERT_LE(std::abs(th1), kPiOver6);
    ASSERT_LE(std::abs(th2), kPiOver6);
    const double expect = txc ? -kPiOver6 : kPiOver6;
    EXPECT_NEAR(th1, expect, 1e-7);
    EXPECT_NEAR(th2, expect, 1e-7);
  }
  // Demonstrates the pitfall is real for this input set (so the clamp is what is tested).
  EXPECT_GT(outside_before_clamp, 1000);
}

TEST(Invariants, ScaleInvarianceAndIsotropicGuard) {
  const Mat3 tensor = lc::DeviatorFromLode(1.0, 0.3) + 0.2 * Mat3::Identity();
  const double x = lc::Sin3theta(tensor);
  EXPECT_NEAR(lc::Sin3theta(1e-200 * tensor), x, 1e-14);
  EXPECT_NEAR(lc::Sin3theta(1e+200 * tensor), x, 1e-14);
  EXPECT_NEAR(lc::ShearMagnitude(1e-200 * tensor) / 1e-200, 1.0, 1e-13);
  EXPECT_NEAR(lc::ShearMagnitude(1e+200 * tensor) / 1e+200, 1.0, 1e-13);
  // isotropic with round-off noise: theta must be exactly 0, no random angle
  Mat3 iso = 3.0 * Mat3::Identity();
  iso(0, 1) = iso(1, 0) = 1e-16;
  iso(2, 2) += 4e-16;
  const lc::LodeInvariants inv = lc::ComputeLodeInvariants(iso);
  EXPECT_TRUE(inv.isotropic);
  EXPECT_EQ(inv.x, 0.0);
  EXPECT_EQ(lc::LodeAngle(iso), 0.0);
  EXPECT_EQ(lc::LodeAngleEigen(iso), 0.0);
  EXPECT_EQ(lc::LodeAngle(Mat3::Zero()), 0.0);
  EXPECT_EQ(lc::ShearMagnitude(Mat3::Zero()), 0.0);
  EXPECT_FALSE(lc::ComputeLodeInvariants(tensor).isotropic);
}

TEST(Invariants, OddUnderNegation) {
  std::mt19937_64 rng(3);
  for (int t = 0; t < 100; ++t) {
    const Mat3 rotation = lc::testing::RandomRotation(rng);
    const Mat3 tensor = lc::testing::StressFrom(1.0, 0.5, 0.37 * kPiOver6, rotation);
    EXPECT_NEAR(lc::LodeAngleEigen(-tensor), -lc::LodeAngleEigen(tensor), 1e-14);
  }
}

TEST(Invariants, Principal) {
  std::mt19937_64 rng(4);
  for (int t = 0; t < 200; ++t) {
    const Mat3 rotation = lc::testing::RandomRotation(rng);
    const Mat3 tensor = lc::testing::RotatedDiag(rotation, Vec3(-0.3, 2.0, 0.7));
    const lc::PrincipalDecomposition p = lc::Principal(tensor);
    EXPECT_NEAR(p.values(0), 2.0, 1e-13);
    EXPECT_NEAR(p.values(1), 0.7, 1e-13);
    EXPECT_NEAR(p.values(2), -0.3, 1e-13);
    EXPECT_NEAR(p.axes.determinant(), 1.0, 1e-13);
    EXPECT_NEAR((p.axes.transpose() * p.axes - Mat3::Identity()).norm(), 0.0, 1e-13);
    EXPECT_NEAR((p.axes * p.values.asDiagonal() * p.axes.transpose() - tensor).norm(), 0.0, 1e-12);
  }
}

TEST(Invariants, PrincipalAxesAngle) {
  const Mat3 tensor = Vec3(3, 1, -4).asDiagonal();
  for (double phi : {0.0, 0.1, 0.5, 1.0}) {
    const Mat3 rz = Eigen::AngleAxisd(phi, Vec3::UnitZ()).toRotationMatrix();
    EXPECT_NEAR(lc::PrincipalAxesAngle(tensor, rz * tensor * rz.transpose()), phi, 1e-7) << phi;
    // coaxial tensors with other eigenvalues: the angle depends only on the frames
    const Mat3 b = rz * Mat3(Vec3(5, -2, -3).asDiagonal()) * rz.transpose();
    EXPECT_NEAR(lc::PrincipalAxesAngle(tensor, b), phi, 1e-7) << phi;
  }
  // a general rotation: angle of the rotation itself
  const Mat3 rg = Eigen::AngleAxisd(0.4, Vec3(1, 2, 3).normalized()).toRotationMatrix();
  EXPECT_NEAR(lc::PrincipalAxesAngle(tensor, rg * tensor * rg.transpose()), 0.4, 1e-7);
  // axisymmetric (TXC): rotating about the unique axis changes nothing
  const Mat3 stress = Vec3(1, 1, -2).asDiagonal();
  const Mat3 rz = Eigen::AngleAxisd(0.8, Vec3::UnitZ()).toRotationMatrix();
  EXPECT_NEAR(lc::PrincipalAxesAngle(stress, rz * stress * rz.transpose()), 0.0, 1e-7);
  // tilting the unique axis by phi
  const Mat3 rx = Eigen::AngleAxisd(0.3, Vec3::UnitX()).toRotationMatrix();
  EXPECT_NEAR(lc::PrincipalAxesAngle(stress, rx * stress * rx.transpose()), 0.3, 1e-7);
  // one axisymmetric, one not: angle between unique axis and the matching axis of the other
  EXPECT_NEAR(lc::PrincipalAxesAngle(stress, rx * tensor * rx.transpose()), 0.3, 1e-7);
  EXPECT_NEAR(lc::PrincipalAxesAngle(rx * tensor * rx.transpose(), stress), 0.3, 1e-7);
  // isotropic
  EXPECT_EQ(lc::PrincipalAxesAngle(Mat3::Identity(), tensor), 0.0);
}
