// Lees-Edwards simple shear as a tilted cell with flips (dem_methods.md §3): flip matrices, tilt
// growth, and that a flip (a basis change) changes nothing physical: histories survive and a
// run with flips follows a run without flips to round-off.
#include "lode/dem/cell.hpp"
#include "lode/dem/system.hpp"

#include <gtest/gtest.h>
#include <Eigen/Dense>

#include <cmath>
#include <map>

namespace {

using lode::dem::CellPolicy;
using lode::dem::System;
using lode::dem::SystemOptions;

TEST(LeesEdwards, FlipMatrices) {
  Eigen::Matrix3d h = Eigen::Matrix3d::Identity() * 10.0;
  EXPECT_EQ(lode::dem::LeesEdwardsFlip(h), Eigen::Matrix3i::Identity());
  h(0, 1) = 5.01;  // xy just beyond +Lx/2
  const Eigen::Matrix3i m = lode::dem::LeesEdwardsFlip(h);
  EXPECT_TRUE(lode::dem::IsUnimodular(m));
  const Eigen::Matrix3d hm = h * m.cast<double>();
  EXPECT_NEAR(hm(0, 1), 5.01 - 10.0, 1e-14);
  h(0, 1) = -5.01;
  EXPECT_NEAR((h * lode::dem::LeesEdwardsFlip(h).cast<double>())(0, 1), 4.99, 1e-14);
  // yz first (it changes xz).
  Eigen::Matrix3d g = Eigen::Matrix3d::Identity() * 10.0;
  g(0, 1) = 2.0;
  g(1, 2) = 6.0;
  g(0, 2) = 1.0;
  const Eigen::Matrix3d gm = g * lode::dem::LeesEdwardsFlip(g).cast<double>();
  EXPECT_NEAR(gm(1, 2), -4.0, 1e-14);
  EXPECT_NEAR(gm(0, 2), 1.0 - 2.0, 1e-14);
  EXPECT_LE(std::abs(gm(0, 1)), 5.0);
  // Simple-shear exponential is exactly I + L dt.
  Eigen::Matrix3d l = Eigen::Matrix3d::Zero();
  l(0, 1) = 0.3;
  EXPECT_EQ(lode::dem::MatrixExponential(l), Eigen::Matrix3d::Identity() + l);
  const Eigen::Matrix3d d = Eigen::Vector3d(0.1, -0.04, -0.06).asDiagonal();
  EXPECT_NEAR(lode::dem::MatrixExponential(d)(0, 0), std::exp(0.1), 1e-15);
}

System Shear(CellPolicy policy, double rate) {
  SystemOptions opt;
  opt.particles = 250;
  opt.seed = 17;
  opt.volume_fraction = 0.55;
  opt.contact.mu_s = 0.5;
  opt.cell_policy = policy;
  System sys(opt);
  Eigen::Matrix3d l = Eigen::Matrix3d::Zero();
  l(0, 1) = rate;
  sys.SetVelocityGradient(l);
  return sys;
}

std::map<std::int64_t, Eigen::Vector3d> ForcesById(const System& s) {
  std::map<std::int64_t, Eigen::Vector3d> m;
  for (int i = 0; i < s.Size(); ++i) m[s.GetParticles().id[i]] = s.GetParticles().force[i];
  return m;
}

TEST(LeesEdwards, FlipIsPhysicallyInvisible) {
  const double rate = 0.05;
  System a = Shear(CellPolicy::kLeesEdwards, rate);
  System b = Shear(CellPolicy::kNone, rate);
  // Tilt reaches Lx/2 after strain 0.5: 0.5 / (rate dt) = 500 steps. Run to strain 0.56.
  const int steps = 560;
  a.Run(steps, 0, true);
  b.Run(steps, 0, true);
  EXPECT_EQ(a.Counters().basis_changes, 1);
  EXPECT_EQ(b.Counters().basis_changes, 0);
  const double lx = a.Cell()(0, 0);
  EXPECT_LE(std::abs(a.Cell()(0, 1)), 0.5 * lx);
  EXPECT_NEAR(b.Cell()(0, 1), rate * 0.02 * steps * b.Cell()(1, 1), 1e-9);
  EXPECT_NEAR(a.Cell()(0, 1), b.Cell()(0, 1) - lx, 1e-9);
  // Same trajectory (only the summation order differs).
  const auto fa = ForcesById(a), fb = ForcesById(b);
  double err = 0, scale = 0;
  for (const auto& [id, f] : fa) {
    err = std::max(err, (f - fb.at(id)).norm());
    scale = std::max(scale, f.norm());
  }
  EXPECT_LT(err, 1e-8 * scale);
  EXPECT_NEAR(a.LastStress().total(0, 1), b.LastStress().total(0, 1),
              1e-8 * std::abs(b.LastStress().Pressure()));
}

TEST(LeesEdwards, HistorySurvivesFlip) {
  System a = Shear(CellPolicy::kNone, 0.01);
  a.Run(400);
  // Same state twice: setup pass before and after an explicit flip-like basis change.
  a.SetupForces();
  std::map<std::pair<std::int64_t, std::int64_t>, Eigen::Vector3d> before;
  const auto& p = a.GetParticles();
  for (int i = 0; i < a.Size(); ++i)
    for (int j = i + 1; j < a.Size(); ++j) {
      const Eigen::Vector3d h = a.History(p.id[i], p.id[j]);
      if (h.norm() > 0) before[{p.id[i], p.id[j]}] = h;
    }
  ASSERT_GT(before.size(), 30u);
  const auto f0 = ForcesById(a);
  Eigen::Matrix3i m = Eigen::Matrix3i::Identity();
  m(0, 1) = -1;  // a2 <- a2 - a1: the Lees-Edwards flip
  a.ChangeBasis(m);
  a.SetupForces();
  for (const auto& [key, h] : before)
    EXPECT_LT((a.History(key.first, key.second) - h).norm(), 1e-15 + 1e-12 * h.norm());
  const auto f1 = ForcesById(a);
  for (const auto& [id, f] : f0) EXPECT_LT((f - f1.at(id)).norm(), 1e-14 + 1e-12 * f.norm());
}

}  // namespace
