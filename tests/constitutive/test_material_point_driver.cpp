// Material-point driver with mixed control (lode/constitutive/material_point_driver.hpp): the
// drained triaxial example (axial rate imposed, lateral stress held) reaches the closed-form
// steady state; imposed stresses are met at every step in a few Newton iterations (the
// consistent tangent); kinematic paths are unchanged by the mixed-control machinery; bad
// PATH.csv rows are refused naming the line.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "lode/constitutive/material_point_driver.hpp"
#include "lode/constitutive/model_file.hpp"

namespace {

namespace fs = std::filesystem;
namespace lc = lode::constitutive;

const std::string kModel = std::string(LODE_SOURCE_DIR) + "/docs/examples/model_ww.json";
const std::string kDrained = std::string(LODE_SOURCE_DIR) + "/docs/examples/drive_drained_txc.csv";

struct Csv {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  double Num(std::size_t r, const std::string& name) const {
    for (std::size_t c = 0; c < header.size(); ++c)
      if (header[c] == name) return std::stod(rows.at(r).at(c));
    ADD_FAILURE() << "no column " << name;
    return NAN;
  }
};

Csv Read(const fs::path& p) {
  Csv t;
  std::ifstream in(p);
  std::string line;
  auto split = [](const std::string& l) {
    std::vector<std::string> out;
    std::stringstream ss(l);
    std::string item;
    while (std::getline(ss, item, ',')) out.push_back(item);
    if (!l.empty() && l.back() == ',') out.emplace_back();
    return out;
  };
  std::getline(in, line);
  t.header = split(line);
  while (std::getline(in, line)) t.rows.push_back(split(line));
  return t;
}

fs::path Dir(const std::string& name) {
  const fs::path d = fs::path(LODE_TEST_BINARY_DIR) / "material_point_driver" / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

lc::DriveOptions Options(const fs::path& dir, const std::string& path, double p0, double k) {
  lc::DriveOptions o;
  o.model_path = kModel;
  o.path_csv = path;
  o.out_csv = (dir / "out.csv").string();
  o.command = "test";
  o.pressure = p0;
  o.bulk_modulus = k;
  return o;
}

// Steady drained TXC: tr D = 0, so D22 = D33 = -D11/2, eps_S = (sqrt3/2)|D11|; the stress is
// -P 1 + mu P n_TXC with n = diag(-2, 1, 1)/sqrt3, so T22 = -P (1 - mu/sqrt3) = -sigma_c:
// P = sigma_c / (1 - mu(I, TXC)/sqrt3) with I = eps_S d sqrt(rho/P), solved by bisection.
double SteadyPressure(const lc::MaterialModel& m, double d11, double sigma_c) {
  const double eps = std::sqrt(3.0) / 2.0 * std::abs(d11);
  const double eps_r = m.tensorial.reference_rate;
  auto g = [&](double p) {
    const double i = eps * m.tensorial.grain_diameter * std::sqrt(m.tensorial.grain_density / p);
    const double mu = m.rheology.Mu(i, -M_PI / 6) * eps / std::sqrt(eps * eps + eps_r * eps_r);
    return p * (1.0 - mu / std::sqrt(3.0)) - sigma_c;
  };
  double lo = sigma_c, hi = 100 * sigma_c;
  for (int k = 0; k < 200; ++k) {
    const double mid = 0.5 * (lo + hi);
    (g(mid) > 0 ? hi : lo) = mid;
  }
  return 0.5 * (lo + hi);
}

TEST(MaterialPointDriver, DrainedTriaxialReachesTheClosedFormSteadyState) {
  const fs::path dir = Dir("drained");
  const lc::DriveOptions o = Options(dir, kDrained, 1e-3, 0.1);
  const lc::DriveSummary s = lc::DriveMaterialPoint(o);
  EXPECT_EQ(s.failed, 0) << s.first_error;
  EXPECT_EQ(s.mixed_steps, s.steps);
  // Consistent tangent: Newton from the previous step's rates needs few iterations.
  EXPECT_LE(s.max_newton_iterations, 6);
  const Csv t = Read(o.out_csv);
  ASSERT_EQ(t.rows.size(), 600u);
  for (std::size_t r = 0; r < t.rows.size(); ++r) {
    ASSERT_NEAR(t.Num(r, "T22"), -1e-3, 1e-14) << "step " << r + 1;
    ASSERT_NEAR(t.Num(r, "T33"), -1e-3, 1e-14) << "step " << r + 1;
    ASSERT_EQ(t.Num(r, "D11"), -2e-3);
    ASSERT_EQ(t.Num(r, "T12"), 0.0);
  }
  const std::size_t last = t.rows.size() - 1;
  const double p_ss = SteadyPressure(lc::LoadModelFile(kModel), -2e-3, 1e-3);
  EXPECT_NEAR(t.Num(last, "P") / p_ss, 1.0, 1e-9) << "P = " << t.Num(last, "P");
  EXPECT_NEAR(t.Num(last, "D22"), 1e-3, 1e-11);
  EXPECT_NEAR(t.Num(last, "D33"), 1e-3, 1e-11);
  EXPECT_NEAR(t.Num(last, "theta_sigma_rad"), -M_PI / 6, 1e-9);
  // Axial stress of the steady state: -P (1 + 2 mu/sqrt3) = -(3 P - 2 sigma_c).
  EXPECT_NEAR(t.Num(last, "T11") / (-(3 * p_ss - 2e-3)), 1.0, 1e-9);
  // The transient is real: P started at 1e-3 and rose monotonically (to the solver's tolerance
  // at the end).
  EXPECT_GT(t.Num(last, "P"), 1.2e-3);  // from --pressure 1e-3
  for (std::size_t r = 1; r < t.rows.size(); ++r) {
    ASSERT_GE(t.Num(r, "P"), t.Num(r - 1, "P") * (1 - 1e-10)) << "step " << r + 1;
  }
}

// With P held (K = 0) and a lateral stress imposed, the deviatoric state is set by the stress:
// mu P / sqrt3 = P - sigma_c.
TEST(MaterialPointDriver, HeldPressureAndLateralStress) {
  const fs::path dir = Dir("held");
  const fs::path path = dir / "path.csv";
  std::ofstream(path) << "dt,steps,L11,T22,T33\n0.1,20,-1e-3,-0.8e-3,-0.8e-3\n";
  const lc::DriveOptions o = Options(dir, path.string(), 1e-3, 0.0);
  const lc::DriveSummary s = lc::DriveMaterialPoint(o);
  ASSERT_EQ(s.failed, 0) << s.first_error;
  const Csv t = Read(o.out_csv);
  const std::size_t last = t.rows.size() - 1;
  EXPECT_NEAR(t.Num(last, "mu"), std::sqrt(3.0) * (1e-3 - 0.8e-3) / 1e-3, 1e-10);
  EXPECT_NEAR(t.Num(last, "P"), 1e-3, 1e-18);
  EXPECT_NEAR(t.Num(last, "T22"), -0.8e-3, 1e-14);
}

// A shear stress imposed with the normal rates: the solved shear rate gives that stress.
TEST(MaterialPointDriver, ImposedShearStress) {
  const fs::path dir = Dir("shear");
  const fs::path path = dir / "path.csv";
  std::ofstream(path) << "dt,steps,T12\n0.1,5,0.45e-3\n";
  const lc::DriveOptions o = Options(dir, path.string(), 1e-3, 0.0);
  const lc::DriveSummary s = lc::DriveMaterialPoint(o);
  ASSERT_EQ(s.failed, 0) << s.first_error;
  const Csv t = Read(o.out_csv);
  EXPECT_NEAR(t.Num(4, "T12"), 0.45e-3, 1e-15);
  EXPECT_GT(t.Num(4, "D12"), 0.0);
  // mu = |T12| / P for pure shear stress at this P; I follows from inverting the rate law.
  EXPECT_NEAR(t.Num(4, "mu"), 0.45, 1e-9);
}

// A shear stress above what the law can carry at any rate (Mohr-Coulomb: mu < sqrt3) cannot
// be met.
TEST(MaterialPointDriver, UnreachableStressIsAFailedStep) {
  const fs::path dir = Dir("unreachable");
  const fs::path path = dir / "path.csv";
  std::ofstream(path) << "dt,T12\n0.1,-5e-3\n";
  lc::DriveOptions o = Options(dir, path.string(), 1e-3, 0.0);
  o.model_path = std::string(LODE_SOURCE_DIR) + "/tests/capi/model_mc.json";  // mu < sqrt3
  const lc::DriveSummary s = lc::DriveMaterialPoint(o);
  EXPECT_EQ(s.failed, 1);
  EXPECT_NE(s.first_error.find("mixed control"), std::string::npos) << s.first_error;
}

TEST(MaterialPointDriver, RateAndStressOfOneComponentIsRefused) {
  const fs::path dir = Dir("both");
  const fs::path path = dir / "path.csv";
  std::ofstream(path) << "dt,L22,T22\n0.1,1e-3,-1e-3\n";
  try {
    lc::ReadDrivePath(path.string());
    FAIL() << "accepted L22 and T22 together";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("path.csv:2"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("L22 and T22"), std::string::npos) << e.what();
  }
  std::ofstream(path) << "dt,L12,T12\n0.1,1e-3,\n";  // empty T: the rate is imposed
  const auto rows = lc::ReadDrivePath(path.string());
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_FALSE(rows[0].Mixed());
}

}  // namespace
