// Neighbour list in a deforming cell (dem_methods.md §5): minimum image and completeness in a
// strongly tilted, non-triangular cell against brute force; history survives rebuilds.
#include "lode/dem/cell.hpp"
#include "lode/dem/rng.hpp"
#include "lode/dem/system.hpp"

#include <gtest/gtest.h>
#include <Eigen/Dense>

#include <cmath>

namespace {

using lode::dem::CounterRng;
using lode::dem::Particles;
using lode::dem::RngPurpose;
using lode::dem::System;
using lode::dem::SystemOptions;
constexpr double kPi = 3.14159265358979323846;

// Random overlapping spheres (no relaxation) in cell h.
Particles RandomParticles(int n, const Eigen::Matrix3d& h, std::uint64_t seed) {
  Particles p;
  p.Resize(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    const double d = 0.9 + 0.2 * CounterRng::Uniform(seed, RngPurpose::kDiameter, i);
    p.id[i] = 1000 + 7 * i;
    p.radius[i] = d / 2;
    p.mass[i] = kPi / 6 * d * d * d;
    Eigen::Vector3d s;
    for (int k = 0; k < 3; ++k) s[k] = CounterRng::Uniform(seed, RngPurpose::kPosition, i, k);
    // Some particles far outside the cell: the list must wrap them.
    Eigen::Vector3d img(static_cast<double>(i % 3) - 1.0, static_cast<double>(i % 5) - 2.0, 0.0);
    p.position[i] = h * (s + img);
  }
  return p;
}

// Brute-force Hookean repulsion (zero velocities) over an explicit image search, no rounding.
std::vector<Eigen::Vector3d> BruteForce(const Particles& p, const Eigen::Matrix3d& h) {
  std::vector<Eigen::Vector3d> f(p.Size(), Eigen::Vector3d::Zero());
  for (std::size_t i = 0; i < p.Size(); ++i)
    for (std::size_t j = i + 1; j < p.Size(); ++j)
      for (int a = -3; a <= 3; ++a)
        for (int b = -3; b <= 3; ++b)
          for (int c = -3; c <= 3; ++c) {
            const Eigen::Vector3d r = p.position[i] - p.position[j] - h * Eigen::Vector3d(a, b, c);
            const double rs = p.radius[i] + p.radius[j];
            if (r.squaredNorm() >= rs * rs) continue;
            const Eigen::Vector3d fij = (rs - r.norm()) * r.normalized();
            f[i] += fij;
            f[j] -= fij;
          }
  return f;
}

TEST(Neighbor, MinimumImageInStronglyTiltedGeneralCell) {
  // Upper-triangular with large tilts, then rotated: a general (non-triangular) H.
  Eigen::Matrix3d h;
  h << 1.0, 0.5, -0.45, 0.0, 1.0, 0.5, 0.0, 0.0, 1.0;
  const Eigen::Matrix3d rot =
      Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  h = rot * h * 8.0;
  ASSERT_GT(lode::dem::CellMinWidth(h), 2 * 1.35);
  Particles p = RandomParticles(250, h, 5);
  SystemOptions opt;
  opt.contact.mu_s = 0.0;
  System sys(opt, p, h);
  // Reference forces with the particles as stored by the system (sorted, wrapped).
  const auto ref = BruteForce(sys.GetParticles(), h);
  double scale = 0, err = 0;
  for (int i = 0; i < sys.Size(); ++i) {
    scale = std::max(scale, ref[i].norm());
    err = std::max(err, (sys.GetParticles().force[i] - ref[i]).norm());
  }
  EXPECT_GT(scale, 0.01);
  EXPECT_LT(err, 1e-13 * scale * 100);
  // Same after a pure shear-free deformation of the same lattice (basis change).
  Eigen::Matrix3i m;
  m << 1, 1, 0, 0, 1, 0, 0, 0, 1;
  sys.ChangeBasis(m);
  sys.SetupForces();
  err = 0;
  const auto ref2 = BruteForce(sys.GetParticles(), sys.Cell());
  for (int i = 0; i < sys.Size(); ++i)
    err = std::max(err, (sys.GetParticles().force[i] - ref2[i]).norm());
  EXPECT_LT(err, 1e-13 * scale * 100);
}

TEST(Neighbor, CellTooThinIsAnError) {
  Eigen::Matrix3d h = Eigen::Matrix3d::Identity() * 8.0;
  Particles p = RandomParticles(50, h, 2);
  h(2, 2) = 2.0;  // w_min = 2 < 2 r_list
  SystemOptions opt;
  EXPECT_THROW(System(opt, p, h), std::runtime_error);
}

System ShearedFrictional(bool sort) {
  SystemOptions opt;
  opt.particles = 400;
  opt.seed = 21;
  opt.volume_fraction = 0.6;
  opt.contact.mu_s = 0.5;
  opt.spatial_sort = sort;
  System sys(opt);
  Eigen::Matrix3d l = Eigen::Matrix3d::Zero();
  l(0, 1) = 5e-3;
  sys.SetVelocityGradient(l);
  sys.Run(300);
  return sys;
}

// A forced extra rebuild (re-sort, new pair slots) must not change the dynamics beyond
// round-off: histories are carried by particle identity. Losing them would change forces at
// the 1e-2 level within a few steps.
TEST(Neighbor, HistorySurvivesRebuild) {
  System a = ShearedFrictional(true);
  System b = ShearedFrictional(true);
  // Histories of all touching pairs before/after a forced rebuild.
  std::vector<std::pair<std::int64_t, std::int64_t>> pairs;
  const auto& p = b.GetParticles();
  for (int i = 0; i < b.Size(); ++i)
    for (int j = i + 1; j < b.Size(); ++j)
      if (b.History(p.id[i], p.id[j]).norm() > 0) pairs.emplace_back(p.id[i], p.id[j]);
  ASSERT_GT(pairs.size(), 50u);
  const std::int64_t builds = b.Counters().list_builds;
  b.SetCell(b.Cell(), false);  // forces a rebuild with nothing else changed
  b.SetupForces();             // rebuild happens here (setup: no history increment)
  ASSERT_EQ(b.Counters().list_builds, builds + 1);
  // setup may apply the Coulomb reset with full-step velocities; compare to a, which gets the
  // same setup pass without the rebuild.
  a.SetupForces();
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    const Eigen::Vector3d ha = a.History(pairs[k].first, pairs[k].second);
    const Eigen::Vector3d hb = b.History(pairs[k].first, pairs[k].second);
    if (ha.norm() > 0) {
      EXPECT_GT(hb.norm(), 0.0) << k;
    }
    EXPECT_LT((ha - hb).norm(), 1e-15 + 1e-12 * ha.norm()) << k;
  }
  a.Run(200, 0, true);
  b.Run(200, 0, true);
  const double pa = a.LastStress().Pressure(), pb = b.LastStress().Pressure();
  EXPECT_NEAR(pa, pb, 1e-8 * pa);
}

TEST(Neighbor, SortingDoesNotChangeThePhysics) {
  System a = ShearedFrictional(true);
  System b = ShearedFrictional(false);
  a.Run(100, 0, true);
  b.Run(100, 0, true);
  EXPECT_NEAR(a.LastStress().Pressure(), b.LastStress().Pressure(),
              1e-8 * a.LastStress().Pressure());
}

// The near list (SystemOptions::near_skin) is a pure speed device: run in lockstep from the
// same state, a system with a thin near list (rebuilt every few steps at this strong shear)
// and one without it must have the same contacts and the same forces on every step. A contact
// the near list missed would change a force at O(1) and the contact count at once; the two
// differ otherwise only by round-off (Verlet rebuilds on different steps re-sort the
// particles, so the summation order differs).
TEST(Neighbor, NearListSeesEveryContact) {
  for (double mu : {0.0, 0.5}) {
    SystemOptions opt;
    opt.particles = 300;
    opt.seed = 4;
    opt.volume_fraction = 0.6;
    opt.contact.mu_s = mu;
    opt.near_skin = 0.004;
    System a(opt);
    opt.near_skin = 0.0;
    System b(opt);
    Eigen::Matrix3d l = Eigen::Matrix3d::Zero();
    l(0, 1) = 2e-2;  // strong shear: many near-list builds
    l(1, 2) = 5e-3;
    a.SetVelocityGradient(l);
    b.SetVelocityGradient(l);
    double worst = 0.0;
    for (int s = 0; s < 400; ++s) {
      a.Step(true);
      b.Step(true);
      ASSERT_EQ(a.LastStress().contacts, b.LastStress().contacts) << "step " << s;
      // Forces by particle id (index orders differ after rebuilds on different steps).
      std::vector<Eigen::Vector3d> fb(static_cast<std::size_t>(b.Size()));
      for (int i = 0; i < b.Size(); ++i) fb[b.GetParticles().id[i]] = b.GetParticles().force[i];
      double fmax = 0.0, dmax = 0.0;
      for (int i = 0; i < a.Size(); ++i) {
        const Eigen::Vector3d& fa = a.GetParticles().force[i];
        fmax = std::max(fmax, fa.norm());
        dmax = std::max(dmax, (fa - fb[a.GetParticles().id[i]]).norm());
      }
      worst = std::max(worst, dmax / fmax);
    }
    EXPECT_LT(worst, 1e-8) << "mu_s " << mu;
    EXPECT_GT(a.Counters().near_builds, 40) << "the near list should have been rebuilt often";
    EXPECT_LT(a.Counters().near_pairs, a.Counters().listed_pairs / 2)
        << "a thin near list holds far fewer pairs than the Verlet list";
  }
}

}  // namespace
