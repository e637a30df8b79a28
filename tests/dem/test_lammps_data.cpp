// LAMMPS data files (atom style sphere): read the golden conf512.data, write/read round trip
// of a general (non-triangular) cell, malformed input names the line.
#include "lode/dem/lammps_data.hpp"

#include <gtest/gtest.h>
#include <Eigen/Dense>

#include <cmath>
#include <filesystem>
#include <fstream>

namespace {

constexpr double kPi = 3.14159265358979323846;
const std::string kGolden = std::string(LODE_TEST_DATA_DIR) + "/lammps_golden";

TEST(LammpsData, ReadsGoldenConfiguration) {
  const std::string path = kGolden + "/conf512.data";
  ASSERT_TRUE(std::filesystem::exists(path)) << "golden file missing: " << path;
  const auto d = lode::dem::ReadLammpsData(path);
  ASSERT_EQ(d.particles.Size(), 512u);
  EXPECT_NEAR(d.cell(0, 0), 7.66234641252704, 1e-14);
  EXPECT_EQ(d.cell(0, 1), 0.0);
  // First atom line: 67 1 0.918816065788269 1 0.30223052594315664 ...
  EXPECT_EQ(d.particles.id[0], 67);
  EXPECT_NEAR(d.particles.radius[0], 0.918816065788269 / 2, 1e-16);
  const double r = 0.918816065788269 / 2;
  EXPECT_NEAR(d.particles.mass[0], 4.0 * kPi / 3.0 * r * r * r, 1e-16);
  EXPECT_NEAR(d.particles.position[0][0], 0.30223052594315664, 1e-16);
  EXPECT_NEAR(d.particles.velocity[0][0], -0.0018010295054299726, 1e-19);
  EXPECT_NEAR(d.particles.spin[0][2], 0.003917103317965296, 1e-18);
  double vol = 0;
  for (double rr : d.particles.radius) vol += 4.0 / 3.0 * kPi * rr * rr * rr;
  EXPECT_NEAR(vol / d.cell.determinant(), 0.60, 1e-3);
}

TEST(LammpsData, RoundTripOfGeneralCell) {
  lode::dem::Particles p;
  p.Resize(5);
  Eigen::Matrix3d h;
  h << 6.0, 1.0, -0.5, 0.0, 5.0, 0.7, 0.0, 0.0, 7.0;
  const Eigen::Matrix3d rot =
      Eigen::AngleAxisd(0.4, Eigen::Vector3d(0.3, -1, 2).normalized()).toRotationMatrix();
  h = rot * h;
  for (int i = 0; i < 5; ++i) {
    p.id[i] = 10 + i;
    p.radius[i] = 0.45 + 0.02 * i;
    p.mass[i] = kPi / 6 * std::pow(2 * p.radius[i], 3);
    p.position[i] = h * Eigen::Vector3d(0.1 + 0.2 * i, 0.9 - 0.15 * i, 0.33 * i - 0.2);
    p.velocity[i] = Eigen::Vector3d(0.01 * i, -0.02, 0.005);
    p.spin[i] = Eigen::Vector3d(0.001, 0.002 * i, -0.003);
  }
  const std::string path = std::string(LODE_TEST_BINARY_DIR) + "/roundtrip_sphere.data";
  lode::dem::WriteLammpsData(path, p, h);
  const auto d = lode::dem::ReadLammpsData(path);
  ASSERT_EQ(d.particles.Size(), 5u);
  // LAMMPS box is upper triangular with the same metric H^T H.
  EXPECT_EQ(d.cell(1, 0), 0.0);
  EXPECT_LT((d.cell.transpose() * d.cell - h.transpose() * h).norm(), 1e-12);
  // Positions agree up to the rotation and a lattice vector (wrapping).
  const Eigen::Matrix3d q = h * d.cell.inverse();  // rotation taking file frame to ours
  EXPECT_LT((q.transpose() * q - Eigen::Matrix3d::Identity()).norm(), 1e-12);
  for (int i = 0; i < 5; ++i) {
    const Eigen::Vector3d x = q * d.particles.position[i];
    Eigen::Vector3d ds = h.inverse() * (x - p.position[i]);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(ds[k], std::round(ds[k]), 1e-12);
    // Image counters keep the unwrapped position.
    const Eigen::Vector3d unwrapped = x + h * d.particles.image[i].cast<double>();
    EXPECT_LT((unwrapped - p.position[i]).norm(), 1e-12);
    EXPECT_LT((q * d.particles.velocity[i] - p.velocity[i]).norm(), 1e-15);
    EXPECT_LT((q * d.particles.spin[i] - p.spin[i]).norm(), 1e-16);
    EXPECT_NEAR(d.particles.mass[i], p.mass[i], 1e-14);
  }
}

TEST(LammpsData, MalformedInputNamesTheLine) {
  const std::string path = std::string(LODE_TEST_BINARY_DIR) + "/bad_sphere.data";
  {
    std::ofstream f(path);
    f << "header\n\n2 atoms\n1 atom types\n0 5 xlo xhi\n0 5 ylo yhi\n0 5 zlo zhi\n\n"
         "Atoms # sphere\n\n1 1 1.0 1.0 1 1 1\n2 1 oops\n";
  }
  try {
    lode::dem::ReadLammpsData(path);
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(":12:"), std::string::npos) << e.what();
  }
}

}  // namespace
