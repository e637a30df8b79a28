// Contact law (docs/reference/dem_methods.md §1): binary collisions vs the analytic damped
// oscillator (§1.6), energy and momentum conservation, Coulomb cap + spring reset, the s0 = 0
// quirk.
#include "lode/dem/system.hpp"

#include <gtest/gtest.h>
#include <Eigen/Dense>

#include <cmath>

namespace {

using lode::dem::Particles;
using lode::dem::System;
using lode::dem::SystemOptions;
constexpr double kPi = 3.14159265358979323846;

Particles Pair(double d1, double d2, const Eigen::Vector3d& x1, const Eigen::Vector3d& x2,
               const Eigen::Vector3d& v1, const Eigen::Vector3d& v2) {
  Particles p;
  p.Resize(2);
  const double d[2] = {d1, d2};
  for (int i = 0; i < 2; ++i) {
    p.id[i] = i + 1;
    p.radius[i] = 0.5 * d[i];
    p.mass[i] = kPi / 6.0 * d[i] * d[i] * d[i];
  }
  p.position[0] = x1;
  p.position[1] = x2;
  p.velocity[0] = v1;
  p.velocity[1] = v2;
  return p;
}

struct Collision {
  double restitution;
  double contact_time;
};

// Head-on collision along x in a 20^3 box; returns e and the contact duration.
Collision Collide(double d1, double d2, double dt) {
  SystemOptions opt;
  opt.dt = dt;
  opt.contact.mu_s = 0.1;
  const double gap = 0.05;
  const double v = 1e-2;
  const double rs = 0.5 * (d1 + d2);
  Particles p =
      Pair(d1, d2, {5.0, 10.0, 10.0}, {5.0 + rs + gap, 10.0, 10.0}, {v / 2, 0, 0}, {-v / 2, 0, 0});
  System sys(opt, p, Eigen::Matrix3d::Identity() * 20.0);
  int in_contact = 0;
  bool touched = false;
  for (int k = 0; k < 200000; ++k) {
    sys.Step();
    const bool now = sys.Coordination() > 0.0;
    if (now) {
      touched = true;
      ++in_contact;
    } else if (touched) {
      break;
    }
  }
  const auto& q = sys.GetParticles();
  const int a = q.id[0] == 1 ? 0 : 1;
  const double vrel = q.velocity[1 - a][0] - q.velocity[a][0];
  return {vrel / v, in_contact * dt};
}

struct Analytic {
  double e, tc;
};
Analytic DampedOscillator(double d1, double d2) {
  const double m1 = kPi / 6 * d1 * d1 * d1, m2 = kPi / 6 * d2 * d2 * d2;
  const double meff = m1 * m2 / (m1 + m2);
  const double kn = 1.0, gn = 0.5;
  const double zeta = meff * gn / (2.0 * std::sqrt(kn * meff));
  const double w0 = std::sqrt(kn / meff);
  return {std::exp(-kPi * zeta / std::sqrt(1 - zeta * zeta)),
          kPi / (w0 * std::sqrt(1 - zeta * zeta))};
}

TEST(Contact, BinaryCollisionMatchesDampedOscillator) {
  const double sizes[3] = {0.9, 1.0, 1.1};
  for (double d1 : sizes)
    for (double d2 : sizes) {
      const Analytic an = DampedOscillator(d1, d2);
      // Small dt: velocity Verlet converges to the analytic oscillator.
      const Collision fine = Collide(d1, d2, 0.0005);
      EXPECT_NEAR(fine.restitution, an.e, 5e-4 * an.e) << d1 << "-" << d2;
      EXPECT_NEAR(fine.contact_time, an.tc, 2 * 0.0005 + 1e-3 * an.tc) << d1 << "-" << d2;
      // Production dt = 0.02: within 1.5 % (dem_methods.md §1.6 table: 0.714 vs 0.708 for 0.9-0.9).
      const Collision prod = Collide(d1, d2, 0.02);
      EXPECT_NEAR(prod.restitution, an.e, 0.015 * an.e) << d1 << "-" << d2;
      EXPECT_GT(prod.restitution, an.e) << "VV at dt = 0.02 is slightly less dissipative";
      EXPECT_NEAR(prod.contact_time, an.tc, 2 * 0.02) << d1 << "-" << d2;
    }
  // Reference §1.6 values (rho = 1): e(0.9-0.9) = 0.708, e(1.1-1.1) = 0.626.
  EXPECT_NEAR(DampedOscillator(0.9, 0.9).e, 0.708, 1e-3);
  EXPECT_NEAR(DampedOscillator(1.1, 1.1).e, 0.626, 1e-3);
}

// Random dilute-ish packing with random velocities, built directly (overlaps allowed).
System RandomGas(double mu, double gamma_n, double gamma_t, int n, std::uint64_t seed) {
  SystemOptions opt;
  opt.particles = n;
  opt.seed = seed;
  opt.volume_fraction = 0.45;
  opt.contact.mu_s = mu;
  opt.contact.gamma_n = gamma_n;
  opt.contact.gamma_t = gamma_t;
  System sys(opt);
  auto& p = sys.MutableParticles();
  for (int i = 0; i < sys.Size(); ++i) {
    const double a = std::sin(12.9898 * (i + 1)) * 43758.5453;
    const double b = std::sin(78.233 * (i + 1)) * 12345.678;
    const double c = std::sin(39.425 * (i + 1)) * 24634.634;
    p.velocity[i] = 0.05 * Eigen::Vector3d(a - std::floor(a) - 0.5, b - std::floor(b) - 0.5,
                                           c - std::floor(c) - 0.5);
    p.spin[i] = 0.02 * Eigen::Vector3d(b - std::floor(b) - 0.5, c - std::floor(c) - 0.5,
                                       a - std::floor(a) - 0.5);
  }
  sys.SetupForces();
  return sys;
}

// Elastic energy sum 1/2 kn delta^2 by brute force over all pairs and the 27 nearest images.
double ElasticEnergy(const System& sys) {
  const auto& p = sys.GetParticles();
  const Eigen::Matrix3d h = sys.Cell();
  double e = 0.0;
  for (int i = 0; i < sys.Size(); ++i)
    for (int j = i + 1; j < sys.Size(); ++j)
      for (int a = -1; a <= 1; ++a)
        for (int b = -1; b <= 1; ++b)
          for (int c = -1; c <= 1; ++c) {
            const Eigen::Vector3d r = p.position[i] - p.position[j] - h * Eigen::Vector3d(a, b, c);
            const double delta = p.radius[i] + p.radius[j] - r.norm();
            if (delta > 0) e += 0.5 * delta * delta;
          }
  return e;
}

TEST(Contact, EnergyConservedWithoutDampingOrFriction) {
  System sys = RandomGas(0.0, 0.0, 0.0, 150, 7);
  const double e0 = sys.KineticEnergy() + ElasticEnergy(sys);
  double worst = 0.0;
  for (int k = 0; k < 20; ++k) {
    sys.Run(100);
    const double e = sys.KineticEnergy() + ElasticEnergy(sys);
    worst = std::max(worst, std::abs(e - e0) / e0);
  }
  EXPECT_GT(sys.Counters().list_builds, 1);
  EXPECT_LT(worst, 2e-3);
  // With damping the energy must drop (the check above can fail).
  System damped = RandomGas(0.0, 0.5, 0.25, 150, 7);
  const double d0 = damped.KineticEnergy() + ElasticEnergy(damped);
  damped.Run(2000);
  EXPECT_LT(damped.KineticEnergy() + ElasticEnergy(damped), 0.9 * d0);
}

TEST(Contact, MomentumConservedWithFrictionAndShear) {
  for (auto mode : {lode::dem::ContactVelocity::kPeculiar}) {
    System sys = RandomGas(0.5, 0.5, 0.25, 150, 11);
    (void)mode;
    Eigen::Matrix3d l = Eigen::Matrix3d::Zero();
    l(0, 1) = 1e-3;
    sys.SetVelocityGradient(l);
    const Eigen::Vector3d p0 = sys.TotalMomentum();
    sys.Run(2000);
    const Eigen::Vector3d p1 = sys.TotalMomentum();
    EXPECT_LT((p1 - p0).norm(), 1e-14) << p0.transpose() << " -> " << p1.transpose();
  }
}

// Two overlapping spheres sliding past each other (no tangential damping, so the reset spring
// alone carries the capped force): |F_t| <= mu |F_n| always, |F_t| = mu |F_n| and
// kt s = -F_t once sliding.
TEST(Contact, CoulombCapAndSpringReset) {
  SystemOptions opt;
  opt.contact.mu_s = 0.3;
  opt.contact.gamma_t = 0.0;
  opt.contact.gamma_n = 0.0;
  const double overlap = 0.02;
  Particles p = Pair(1.0, 1.0, {5, 5, 5}, {5 + 1.0 - overlap, 5, 5}, {0, 2e-3, 0}, {0, -2e-3, 0});
  p.mass[0] = p.mass[1] = 1e6;  // heavy: the overlap stays nearly constant while sliding
  System sys(opt, p, Eigen::Matrix3d::Identity() * 12.0);
  int sliding_steps = 0, sticking_steps = 0;
  for (int k = 0; k < 400; ++k) {
    sys.Step();
    const auto& q = sys.GetParticles();
    const int a = q.id[0] == 1 ? 0 : 1;
    const Eigen::Vector3d r = q.position[a] - q.position[1 - a];
    const Eigen::Vector3d n = r.normalized();
    const Eigen::Vector3d f = q.force[a];
    const double fn = f.dot(n);
    const Eigen::Vector3d ft = f - fn * n;
    ASSERT_LE(ft.norm(), opt.contact.mu_s * std::abs(fn) * (1 + 1e-12)) << "step " << k;
    const Eigen::Vector3d s = sys.History(1, 2);
    if (ft.norm() > opt.contact.mu_s * std::abs(fn) * (1 - 1e-12)) {
      ++sliding_steps;
      EXPECT_NEAR((opt.contact.kt * s + ft).norm(), 0.0, 1e-12 * ft.norm()) << "step " << k;
    } else {
      ++sticking_steps;
      EXPECT_NEAR((opt.contact.kt * s + ft).norm(), 0.0, 1e-9 * ft.norm() + 1e-18);
    }
    // Torque on each sphere: -R n x F_t.
    EXPECT_NEAR((q.torque[a] + 0.5 * n.cross(ft)).norm(), 0.0, 1e-12 * (ft.norm() + 1e-30));
  }
  EXPECT_GT(sticking_steps, 0);
  EXPECT_GT(sliding_steps, 100);
}

// LAMMPS quirk (§1.3 step 5): a fresh contact whose dashpot alone exceeds the cap gets no
// tangential force at all on its first evaluation (history still zero).
TEST(Contact, ZeroHistoryQuirkGivesNoTangentialForce) {
  SystemOptions opt;
  opt.contact.mu_s = 0.1;
  opt.contact.gamma_t = 0.25;
  Particles p = Pair(1.0, 1.0, {5, 5, 5}, {5 + 0.999, 5, 5}, {0, 0.5, 0}, {0, -0.5, 0});
  System sys(opt, p, Eigen::Matrix3d::Identity() * 12.0);  // constructor: setup pass
  const auto& q = sys.GetParticles();
  EXPECT_NEAR(q.force[0][1], 0.0, 0.0);
  EXPECT_EQ(q.torque[0].norm(), 0.0);
  sys.Step();  // real step: history increments, the cap applies with the spring reset
  const int a = q.id[0] == 1 ? 0 : 1;
  EXPECT_NE(q.force[a][1], 0.0);
  EXPECT_GT(q.torque[a].norm(), 0.0);
}

}  // namespace
