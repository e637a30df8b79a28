// Step-by-step comparison with the golden LAMMPS trajectories (tests/data/lammps_golden/README.md):
// 512 spheres, mu_s = 0.1, simple shear 3e-4, `remap x` (peculiar contact velocity) and
// `remap v` (full contact velocity). The golden deck runs `run 0; run 1; run 9; run 90`, and every
// `run` starts with a LAMMPS setup force pass (no history increment, current full-step
// velocities); System::SetupForces() reproduces that pass.
#include "lode/dem/lammps_data.hpp"
#include "lode/dem/system.hpp"

#include <gtest/gtest.h>
#include <Eigen/Dense>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace {

using lode::dem::ContactVelocity;
using lode::dem::System;

const std::string kGolden = std::string(LODE_TEST_DATA_DIR) + "/lammps_golden";
constexpr double kRate = 3e-4;

// id -> 18 columns: id diameter mass x y z vx vy vz wx wy wz fx fy fz tx ty tz (index 0 = id).
std::map<long, std::vector<double>> ReadDump(const std::string& path) {
  std::ifstream in(path);
  std::map<long, std::vector<double>> rows;
  std::string line;
  bool atoms = false;
  while (std::getline(in, line)) {
    if (line.rfind("ITEM: ATOMS", 0) == 0) {
      atoms = true;
      continue;
    }
    if (!atoms) continue;
    std::istringstream is(line);
    std::vector<double> v;
    double x;
    while (is >> x) v.push_back(x);
    if (v.size() == 18) rows[static_cast<long>(v[0])] = v;
  }
  return rows;
}

// Thermo lines of log.<mode>: step, pxx, pyy, pzz, pxy, pxz, pyz (virial only), xy.
std::vector<std::vector<double>> ReadLog(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::vector<double>> out;
  std::string line;
  bool thermo = false;
  while (std::getline(in, line)) {
    if (line.rfind("Step c_pv[1]", 0) == 0) {
      thermo = true;
      continue;
    }
    if (line.rfind("Loop time", 0) == 0) thermo = false;
    if (!thermo) continue;
    std::istringstream is(line);
    std::vector<double> v;
    double x;
    while (is >> x) v.push_back(x);
    if (v.size() == 8) out.push_back(v);
  }
  return out;
}

struct Diff {
  double force = 0, torque = 0, position = 0, velocity = 0, spin = 0;  // max abs difference
  double force_scale = 0, torque_scale = 0;                            // max abs reference
};

Diff Compare(const System& sys, const std::map<long, std::vector<double>>& ref, bool lab) {
  Diff d;
  const auto& p = sys.GetParticles();
  const Eigen::Matrix3d h = sys.Cell();
  const Eigen::Matrix3d hinv = h.inverse();
  for (int i = 0; i < sys.Size(); ++i) {
    const auto it = ref.find(static_cast<long>(p.id[i]));
    if (it == ref.end()) {
      ADD_FAILURE() << "id " << p.id[i] << " missing in dump";
      continue;
    }
    const std::vector<double>& r = it->second;
    const Eigen::Vector3d xr(r[3], r[4], r[5]), vr(r[6], r[7], r[8]), wr(r[9], r[10], r[11]);
    const Eigen::Vector3d fr(r[12], r[13], r[14]), tr(r[15], r[16], r[17]);
    // Positions modulo the lattice.
    Eigen::Vector3d ds = hinv * (p.position[i] - xr);
    for (int k = 0; k < 3; ++k) ds[k] -= std::round(ds[k]);
    d.position = std::max(d.position, (h * ds).cwiseAbs().maxCoeff());
    // LAMMPS remap v stores lab velocities of its own image: peculiar = v - L x_ref.
    Eigen::Vector3d c_ref = vr;
    if (lab) c_ref[0] -= kRate * xr[1];
    d.velocity = std::max(d.velocity, (p.velocity[i] - c_ref).cwiseAbs().maxCoeff());
    d.spin = std::max(d.spin, (p.spin[i] - wr).cwiseAbs().maxCoeff());
    d.force = std::max(d.force, (p.force[i] - fr).cwiseAbs().maxCoeff());
    d.torque = std::max(d.torque, (p.torque[i] - tr).cwiseAbs().maxCoeff());
    d.force_scale = std::max(d.force_scale, fr.cwiseAbs().maxCoeff());
    d.torque_scale = std::max(d.torque_scale, tr.cwiseAbs().maxCoeff());
  }
  return d;
}

double VirialDiff(const System& sys, const std::vector<double>& row) {
  const Eigen::Matrix3d& v = sys.LastStress().virial;
  const double ours[6] = {v(0, 0), v(1, 1), v(2, 2), v(0, 1), v(0, 2), v(1, 2)};
  double d = 0;
  for (int k = 0; k < 6; ++k) d = std::max(d, std::abs(ours[k] - row[1 + k]));
  return d / std::abs(row[1]);  // relative to pxx
}

void Report(const char* what, const Diff& d) {
  std::cout << "[golden] " << what << ": |df|/max|f| = " << d.force / d.force_scale
            << ", |dt|/max|t| = " << d.torque / d.torque_scale << ", |dx| = " << d.position
            << ", |dv| = " << d.velocity << ", |dw| = " << d.spin << "\n";
}

void RunGolden(ContactVelocity mode, const char* tag) {
  ASSERT_TRUE(std::filesystem::exists(kGolden + "/conf512.data"))
      << "golden LAMMPS files missing from " << kGolden;
  const bool lab = mode == ContactVelocity::kFull;
  lode::dem::LammpsData data = lode::dem::ReadLammpsData(kGolden + "/conf512.data");
  ASSERT_EQ(data.particles.Size(), 512u);
  lode::dem::SystemOptions opt;
  opt.contact.mu_s = 0.1;
  opt.contact_velocity = mode;
  opt.skin = 0.25;
  opt.dt = 0.02;
  opt.threads = 1;
  for (auto& w : data.particles.spin) w = Eigen::Vector3d(0.003, -0.002, 0.001);
  // `velocity ramp` in remap v adds the streaming profile: the peculiar velocity is the file's.
  System sys(opt, data.particles, data.cell);
  Eigen::Matrix3d l = Eigen::Matrix3d::Zero();
  l(0, 1) = kRate;
  sys.SetVelocityGradient(l);
  const auto log = ReadLog(kGolden + std::string("/log.") + tag);
  ASSERT_GE(log.size(), 100u);
  auto log_row = [&](int step, int occurrence) -> const std::vector<double>& {
    int seen = 0;
    for (const auto& r : log)
      if (static_cast<int>(r[0]) == step && seen++ == occurrence) return r;
    throw std::runtime_error("step not in log");
  };
  const std::string dump = kGolden + std::string("/dump.") + tag + ".";

  // Step 0: setup pass (history zero, no increment: the s0 = 0 quirk applies).
  sys.SetupForces(true);
  if (!lab) {
    Diff d0 = Compare(sys, ReadDump(dump + "0"), lab);
    Report((std::string(tag) + " step 0").c_str(), d0);
    EXPECT_LT(d0.force / d0.force_scale, 1e-10);
    EXPECT_LT(d0.torque / d0.torque_scale, 1e-10);
    EXPECT_LT(VirialDiff(sys, log_row(0, 0)), 1e-12);
  } else {
    // dump.v.0 comes from `run 0`, during which LAMMPS's fix deform has h_rate = 0 (its rate is
    // (end - start)/delt with delt = 0), so ghost images carry NO velocity offset: contacts see
    // plain lab velocity differences. Reproduce that pass with lab velocities stored as
    // peculiar ones and L = 0; the first real run's setup (log line 2) is the full mode.
    EXPECT_LT(VirialDiff(sys, log_row(0, 1)), 1e-12);
    lode::dem::Particles lab_particles = sys.GetParticles();
    for (int i = 0; i < sys.Size(); ++i)
      lab_particles.velocity[i][0] += kRate * lab_particles.position[i][1];
    lode::dem::SystemOptions o2 = opt;
    o2.contact_velocity = ContactVelocity::kPeculiar;
    System run0(o2, lab_particles, sys.Cell());
    run0.SetupForces(true);
    Diff d0 = Compare(run0, ReadDump(dump + "0"), false);
    d0.velocity = 0;  // velocities are lab ones here by construction
    Report((std::string(tag) + " step 0 (run 0, no image velocity offset)").c_str(), d0);
    EXPECT_LT(d0.force / d0.force_scale, 1e-10);
    EXPECT_LT(d0.torque / d0.torque_scale, 1e-10);
    EXPECT_LT(VirialDiff(run0, log_row(0, 0)), 1e-12);
  }

  // Step 1 (one real step: history increment, Coulomb cap, remap).
  sys.Step(true);
  Diff d1 = Compare(sys, ReadDump(dump + "1"), lab);
  Report((std::string(tag) + " step 1").c_str(), d1);
  EXPECT_LT(d1.force / d1.force_scale, 1e-10);
  EXPECT_LT(d1.torque / d1.torque_scale, 1e-10);
  EXPECT_LT(d1.position, 1e-13);
  EXPECT_LT(d1.velocity, 1e-15);
  EXPECT_LT(VirialDiff(sys, log_row(1, 0)), 1e-11);
  EXPECT_NEAR(sys.Cell()(0, 1), log_row(1, 0)[7], 1e-15);
  // LAMMPS's next `run` starts with a setup pass at step 1.
  sys.SetupForces(true);
  EXPECT_LT(VirialDiff(sys, log_row(1, 1)), 1e-11);

  // Steps 10 and 100: round-off grows along the trajectory (measured 2026-12-14: force
  // differences 5e-12 and 1.4e-11 of max|f|, virial 4e-14 and 2e-13); bounds leave 10-100x room.
  sys.Run(9, 0, true);
  Diff d10 = Compare(sys, ReadDump(dump + "10"), lab);
  Report((std::string(tag) + " step 10").c_str(), d10);
  std::cout << "[golden] " << tag << " step 10 virial rel diff " << VirialDiff(sys, log_row(10, 0))
            << "\n";
  EXPECT_LT(d10.force / d10.force_scale, 1e-10);
  EXPECT_LT(VirialDiff(sys, log_row(10, 0)), 1e-11);
  sys.SetupForces(false);
  sys.Run(90, 0, true);
  Diff d100 = Compare(sys, ReadDump(dump + "100"), lab);
  Report((std::string(tag) + " step 100").c_str(), d100);
  std::cout << "[golden] " << tag << " step 100 virial rel diff "
            << VirialDiff(sys, log_row(100, 0)) << "\n";
  EXPECT_LT(d100.force / d100.force_scale, 1e-9);
  EXPECT_LT(VirialDiff(sys, log_row(100, 0)), 1e-11);
}

TEST(GoldenLammps, RemapXPeculiarContactVelocity) {
  RunGolden(ContactVelocity::kPeculiar, "x");
}
TEST(GoldenLammps, RemapVFullContactVelocity) {
  RunGolden(ContactVelocity::kFull, "v");
}

}  // namespace
