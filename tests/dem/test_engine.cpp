// Engine-level checks: random initial state (dem_methods.md §8), stress of a hand-built
// configuration (signs of docs/conventions.md §2), state save/load bit-identical continuation,
// blow-up detection, thread determinism.
#include "lode/dem/rng.hpp"
#include "lode/dem/system.hpp"

#include <gtest/gtest.h>
#include <Eigen/Dense>

#include <cmath>
#include <cstring>
#include <sstream>

namespace {

using lode::dem::BlowUpError;
using lode::dem::Particles;
using lode::dem::System;
using lode::dem::SystemOptions;
constexpr double kPi = 3.14159265358979323846;

TEST(Engine, RandomInitialStateIsRelaxedAtTargetVolumeFraction) {
  SystemOptions opt;
  opt.particles = 500;
  opt.seed = 3;
  opt.volume_fraction = 0.52;
  System sys(opt);
  EXPECT_NEAR(sys.VolumeFraction(), 0.52, 1e-12);
  EXPECT_LT(sys.MaxOverlap(), 1e-3);
  EXPECT_EQ(sys.KineticEnergy(), 0.0);
  double dmin = 10, dmax = 0, dmean = 0;
  for (int i = 0; i < sys.Size(); ++i) {
    const double d = 2 * sys.GetParticles().radius[i];
    dmin = std::min(dmin, d);
    dmax = std::max(dmax, d);
    dmean += d / sys.Size();
    EXPECT_NEAR(sys.GetParticles().mass[i], kPi / 6 * d * d * d, 1e-15);
  }
  EXPECT_GE(dmin, 0.9);
  EXPECT_LE(dmax, 1.1);
  EXPECT_NEAR(dmean, 1.0, 0.01);
  // Same seed, same state; another seed, another state.
  System again(opt);
  EXPECT_EQ(again.GetParticles().position[0], sys.GetParticles().position[0]);
  opt.seed = 4;
  System other(opt);
  EXPECT_NE(other.GetParticles().position[0], sys.GetParticles().position[0]);
  // Counter-based RNG: the value depends only on its key.
  EXPECT_EQ(lode::dem::CounterRng::Bits(1, lode::dem::RngPurpose::kPosition, 5, 2),
            lode::dem::CounterRng::Bits(1, lode::dem::RngPurpose::kPosition, 5, 2));
  EXPECT_NE(lode::dem::CounterRng::Bits(1, lode::dem::RngPurpose::kPosition, 5, 2),
            lode::dem::CounterRng::Bits(1, lode::dem::RngPurpose::kPosition, 6, 2));
}

// Two spheres overlapping along x by delta, at rest, plus a moving third far away:
// Pi_xx = (R1 + R2 - delta) kn delta / V (compression positive), kinetic m c c / V, T = -Pi.
TEST(Engine, StressOfHandBuiltConfiguration) {
  Particles p;
  p.Resize(3);
  const double d[3] = {1.0, 0.9, 1.1};
  for (int i = 0; i < 3; ++i) {
    p.id[i] = i;
    p.radius[i] = d[i] / 2;
    p.mass[i] = kPi / 6 * d[i] * d[i] * d[i];
  }
  const double delta = 0.01;
  const double dist = 0.95 - delta;
  // Along a tilted direction to exercise all 9 components.
  const Eigen::Vector3d n = Eigen::Vector3d(1.0, 2.0, -0.5).normalized();
  p.position[0] = Eigen::Vector3d(4, 4, 4);
  p.position[1] = p.position[0] + dist * n;
  p.position[2] = Eigen::Vector3d(8, 8, 8);
  p.velocity[2] = Eigen::Vector3d(0.01, -0.02, 0.03);
  SystemOptions opt;
  opt.contact.mu_s = 0.2;
  const Eigen::Matrix3d h = Eigen::Matrix3d::Identity() * 11.0;
  System sys(opt, p, h);
  sys.SetupForces(true);
  const auto& st = sys.LastStress();
  const double v = 11.0 * 11.0 * 11.0;
  // Pair r = x_0 - x_1 = -dist n, F on 0 = -kn delta n: r F^T = dist delta n n^T.
  const Eigen::Matrix3d vir = dist * delta * n * n.transpose() / v;
  const Eigen::Matrix3d kin = p.mass[2] * p.velocity[2] * p.velocity[2].transpose() / v;
  EXPECT_LT((st.virial - vir).norm(), 1e-12 * vir.norm());
  EXPECT_LT((st.kinetic - kin).norm(), 1e-12 * kin.norm());
  EXPECT_GT(st.Pressure(), 0.0);  // repulsion = compression = positive pressure
  EXPECT_LT((st.Cauchy() + st.total).norm(), 1e-30);
  EXPECT_NEAR(st.Pressure(), (vir + kin).trace() / 3, 1e-18);
  EXPECT_EQ(st.contacts, 1);
  EXPECT_NEAR(st.coordination, 2.0 / 3.0, 1e-15);
  EXPECT_NEAR(st.max_overlap, delta, 1e-12);
}

System Sheared(int threads, double mu, lode::dem::ContactVelocity mode) {
  SystemOptions opt;
  opt.particles = 200;
  opt.seed = 9;
  opt.volume_fraction = 0.53;
  opt.contact.mu_s = mu;
  opt.threads = threads;
  opt.contact_velocity = mode;
  System sys(opt);
  Eigen::Matrix3d l = Eigen::Matrix3d::Zero();
  l(0, 1) = 0.04;  // fast shear: list rebuilds and a LE flip within a few hundred steps
  sys.SetVelocityGradient(l);
  return sys;
}

bool SameState(const System& a, const System& b) {
  const auto& p = a.GetParticles();
  const auto& q = b.GetParticles();
  if (p.Size() != q.Size()) return false;
  auto same = [](const auto& x, const auto& y) {
    return std::memcmp(x.data(), y.data(), sizeof(x[0]) * x.size()) == 0;
  };
  return same(p.id, q.id) && same(p.position, q.position) && same(p.velocity, q.velocity) &&
         same(p.spin, q.spin) && same(p.force, q.force) && same(p.torque, q.torque) &&
         a.Cell() == b.Cell() && a.StepCount() == b.StepCount();
}

TEST(Engine, SaveLoadContinuesBitIdentically) {
  for (int threads : {1, 2}) {
    System a = Sheared(threads, 0.3, lode::dem::ContactVelocity::kPeculiar);
    a.Run(300);
    std::stringstream buf;
    a.SaveState(buf);
    a.Run(500, 100);
    System b = Sheared(threads, 0.3, lode::dem::ContactVelocity::kPeculiar);
    b.LoadState(buf);
    EXPECT_EQ(b.StepCount(), 300);
    b.Run(500, 100);
    EXPECT_TRUE(SameState(a, b)) << "threads " << threads;
    EXPECT_EQ(a.LastStress().total, b.LastStress().total);
    EXPECT_GT(a.Counters().list_builds, 2);
    EXPECT_GE(a.Counters().basis_changes, 1) << "the run should cross a Lees-Edwards flip";
    // The near list is rebuilt between Verlet rebuilds, and is part of the saved state.
    EXPECT_GT(a.Counters().near_builds, a.Counters().list_builds);
  }
}

TEST(Engine, DeterministicForAThreadCount) {
  System a = Sheared(2, 0.3, lode::dem::ContactVelocity::kFull);
  System b = Sheared(2, 0.3, lode::dem::ContactVelocity::kFull);
  a.Run(200, 50);
  b.Run(200, 50);
  EXPECT_TRUE(SameState(a, b));
  // 1 vs 2 threads differ only by the summation order (round-off, amplified by chaos).
  System c = Sheared(1, 0.3, lode::dem::ContactVelocity::kFull);
  c.Run(200, 50);
  EXPECT_NEAR(c.LastStress().Pressure(), a.LastStress().Pressure(),
              1e-6 * std::abs(a.LastStress().Pressure()));
}

TEST(Engine, BlowUpNaNNamesTheStep) {
  System sys = Sheared(1, 0.0, lode::dem::ContactVelocity::kPeculiar);
  sys.Run(10);
  sys.MutableParticles().velocity[5][1] = std::nan("");
  try {
    sys.Step();
    FAIL() << "no BlowUpError";
  } catch (const BlowUpError& e) {
    EXPECT_EQ(e.Step(), 11);
    EXPECT_NE(std::string(e.what()).find("step 11"), std::string::npos) << e.what();
  }
}

TEST(Engine, BlowUpOverlapBeyondBound) {
  System sys = Sheared(1, 0.1, lode::dem::ContactVelocity::kPeculiar);
  sys.Run(3);
  auto& p = sys.MutableParticles();
  // Push particle 1 half a diameter into particle 0.
  p.position[1] = p.position[0] + Eigen::Vector3d(0.5, 0, 0);
  EXPECT_THROW(sys.Step(), BlowUpError);
}

TEST(Engine, OptionsValidation) {
  SystemOptions opt;
  std::string err;
  EXPECT_TRUE(opt.IsValid(&err));
  opt.skin = -1;
  EXPECT_FALSE(opt.IsValid(&err));
  EXPECT_NE(err.find("skin"), std::string::npos);
  opt = SystemOptions();
  opt.contact.mu_s = -0.1;
  EXPECT_FALSE(opt.IsValid(&err));
  EXPECT_THROW(System s(opt), std::invalid_argument);
}

}  // namespace
