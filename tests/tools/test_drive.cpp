// End-to-end tests of `lode drive` (tools/src/cmd_drive.cpp): TXC, TXE, simple-shear and rest
// paths with no NaN, the extreme-state flags, the pressure update with a bulk modulus, the
// stress against the law evaluated directly, and clear errors for bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "lode/constitutive/model_file.hpp"
#include "lode/constitutive/tensorial.hpp"
#include "run_command.hpp"

namespace {

namespace fs = std::filesystem;
using lode::testing::LodeCommand;
using lode::testing::RunCommand;

const std::string kModelWW = std::string(LODE_SOURCE_DIR) + "/tests/capi/model_ww.json";
const std::string kModelMC = std::string(LODE_SOURCE_DIR) + "/tests/capi/model_mc.json";

struct Table {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  int Col(const std::string& name) const {
    for (std::size_t i = 0; i < header.size(); ++i)
      if (header[i] == name) return static_cast<int>(i);
    ADD_FAILURE() << "no column " << name;
    return 0;
  }
  double Num(std::size_t r, const std::string& name) const {
    return std::stod(rows.at(r).at(Col(name)));
  }
  const std::string& Str(std::size_t r, const std::string& name) const {
    return rows.at(r).at(Col(name));
  }
};

std::vector<std::string> Split(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  std::string item;
  while (std::getline(ss, item, ',')) out.push_back(item);
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}

Table ReadTable(const fs::path& p) {
  Table t;
  std::ifstream in(p);
  std::string line;
  if (!std::getline(in, line)) return t;
  t.header = Split(line);
  while (std::getline(in, line)) t.rows.push_back(Split(line));
  return t;
}

class DriveTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ =
        fs::path(LODE_TEST_BINARY_DIR) /
        ("drive_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  fs::path Write(const std::string& name, const std::string& text) {
    const fs::path p = dir_ / name;
    std::ofstream(p) << text;
    return p;
  }
  lode::testing::CommandResult Drive(const std::string& model, const fs::path& path,
                                     const std::string& extra = "") {
    out_ = dir_ / "out.csv";
    return RunCommand(LodeCommand() + " drive --model-file '" + model + "' --path '" +
                      path.string() + "' --out '" + out_.string() + "' " + extra);
  }
  fs::path dir_, out_;
};

// Every numeric column of every row is finite (tangent_cond may be inf only when flagged).
void ExpectFinite(const Table& t) {
  for (std::size_t r = 0; r < t.rows.size(); ++r) {
    ASSERT_EQ(t.rows[r].size(), t.header.size()) << "row " << r;
    for (std::size_t c = 0; c < t.header.size(); ++c) {
      const std::string& v = t.rows[r][c];
      const std::string& name = t.header[c];
      if (name == "tangent_cond" || name == "status" || name == "flags") continue;
      EXPECT_TRUE(std::isfinite(std::stod(v))) << t.header[c] << " row " << r << " = " << v;
    }
  }
}

TEST_F(DriveTest, TxcTxeShearAndRestPathsHaveNoNaN) {
  const double a = 0.01 / std::sqrt(3.0);  // eps_S = 0.01
  std::ostringstream path;
  path.precision(17);
  path << "# TXC, TXE, simple shear, rest\n"
       << "dt,L11,L12,L13,L21,L22,L23,L31,L32,L33,steps\n"
       << "0.01," << a << ",0,0,0," << a << ",0,0,0," << -2 * a << ",5\n"
       << "0.01," << 2 * a << ",0,0,0," << -a << ",0,0,0," << -a << ",5\n"
       << "0.01,0,0.02,0,0,0,0,0,0,0,5\n"
       << "0.01,0,0,0,0,0,0,0,0,0,5\n";
  const auto r = Drive(kModelWW, Write("path.csv", path.str()), "--pressure 2");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Table t = ReadTable(out_);
  ASSERT_EQ(t.rows.size(), 20u);
  ExpectFinite(t);
  // Pressure held (K = 0); theta_D of the first three segments; TXC stronger than TXE.
  for (std::size_t i = 0; i < 20; ++i) EXPECT_DOUBLE_EQ(t.Num(i, "P"), 2.0);
  EXPECT_NEAR(t.Num(0, "theta_D_rad"), -M_PI / 6, 1e-7);
  EXPECT_NEAR(t.Num(5, "theta_D_rad"), M_PI / 6, 1e-7);
  EXPECT_NEAR(t.Num(10, "theta_D_rad"), 0.0, 1e-12);
  EXPECT_NEAR(t.Num(0, "eps_S"), 0.01, 1e-15);
  EXPECT_NEAR(t.Num(10, "eps_S"), 0.01, 1e-15);
  EXPECT_GT(t.Num(0, "mu"), t.Num(5, "mu"));
  EXPECT_NEAR(t.Num(0, "I"), 0.01 * std::sqrt(1.0 / 2.0), 1e-15);
  for (std::size_t i = 0; i < 15; ++i) {
    EXPECT_EQ(t.Str(i, "status"), "ok") << i;
    EXPECT_TRUE(std::isfinite(t.Num(i, "tangent_cond")) && t.Num(i, "tangent_cond") >= 1.0);
  }
  for (std::size_t i = 15; i < 20; ++i) {
    EXPECT_EQ(t.Str(i, "status"), "at_rest") << i;
    EXPECT_NE(t.Str(i, "flags").find("rest"), std::string::npos) << i;
    EXPECT_NEAR(t.Num(i, "T11"), -2.0, 1e-12);
    EXPECT_EQ(t.Num(i, "T12"), 0.0);
  }
  // Simple shear carries T12 > 0 (tension positive, v_x = gamma y, gamma > 0).
  EXPECT_GT(t.Num(10, "T12"), 0.0);

  // The sidecar records the command and the summary.
  std::ifstream side(out_.string() + ".json");
  std::stringstream ss;
  ss << side.rdbuf();
  EXPECT_NE(ss.str().find("\"rest\": 5"), std::string::npos) << ss.str();
  EXPECT_NE(ss.str().find(" drive --model"), std::string::npos);
}

TEST_F(DriveTest, StressEqualsTheLawAtEveryStep) {
  // Strain-increment form with a bulk modulus: P evolves as P - K tr(de).
  const auto path = Write("path.csv",
                          "dt,de11,de22,de33,de12,steps\n"
                          "0.02,1e-4,2e-4,-6e-4,3e-4,4\n");
  const auto r = Drive(kModelWW, path, "--pressure 1 --bulk-modulus 50");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Table t = ReadTable(out_);
  ASSERT_EQ(t.rows.size(), 4u);
  const auto law =
      lode::constitutive::MakeTensorialLaw(lode::constitutive::LoadModelFile(kModelWW));
  lode::constitutive::Mat3 rate;
  rate << 1e-4, 3e-4, 0, 3e-4, 2e-4, 0, 0, 0, -6e-4;
  rate /= 0.02;
  double p = 1.0;
  for (std::size_t i = 0; i < 4; ++i) {
    p -= 50.0 * (1e-4 + 2e-4 - 6e-4);
    EXPECT_NEAR(t.Num(i, "P"), p, 1e-13);
    const auto e = law.Evaluate(rate, p);
    EXPECT_NEAR(t.Num(i, "T11"), e.stress(0, 0), 1e-13);
    EXPECT_NEAR(t.Num(i, "T33"), e.stress(2, 2), 1e-13);
    EXPECT_NEAR(t.Num(i, "T12"), e.stress(0, 1), 1e-13);
    EXPECT_NEAR(t.Num(i, "I"), e.inertial_number, 1e-13);
  }
}

TEST_F(DriveTest, ModelWithALodeMapFollowsTheMappedLaw) {
  // Pure shear at constant P through a model with the polynomial Lode map: every step's stress
  // is the law's, whose Lode angle is g(0; I) = asin(-0.55 - 0.034 ln(I/0.0173))/3.
  const std::string model = std::string(LODE_SOURCE_DIR) + "/tests/capi/model_ww_mapped.json";
  const auto path = Write("ps.csv", "dt,L11,L33,steps\n0.01,0.02,-0.02,3\n");
  const auto r = Drive(model, path, "--pressure 1");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Table t = ReadTable(out_);
  ASSERT_EQ(t.rows.size(), 3u);
  lode::constitutive::Mat3 stress = lode::constitutive::Mat3::Zero();
  for (std::size_t i = 0; i < 3; ++i) {
    stress(0, 0) = t.Num(i, "T11");
    stress(1, 1) = t.Num(i, "T22");
    stress(2, 2) = t.Num(i, "T33");
    const double inertial = t.Num(i, "I");
    EXPECT_NEAR(lode::constitutive::LodeAngleEigen(lode::constitutive::Deviator(stress)),
                std::asin(-0.55 - 0.034 * std::log(inertial / 0.0173)) / 3, 1e-9);
  }
}

TEST_F(DriveTest, FlagsMohrCoulombCornersAndSeparation) {
  const double a = 0.01 / std::sqrt(3.0);
  std::ostringstream path;
  path.precision(17);
  path << "dt,L11,L22,L33,steps\n"
       << "0.01," << a << "," << a << "," << -2 * a << ",2\n"  // TXC: on an MC corner
       << "0.01,0.01,0,-0.01,2\n"                              // pure shear: a face
       << "0.01,1,1,1,1\n";                                    // strong expansion
  const auto r = Drive(kModelMC, Write("path.csv", path.str()), "--bulk-modulus 100");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Table t = ReadTable(out_);
  ASSERT_EQ(t.rows.size(), 5u);
  ExpectFinite(t);
  EXPECT_NE(t.Str(0, "flags").find("corner"), std::string::npos);
  EXPECT_EQ(t.Str(2, "flags").find("corner"), std::string::npos);
  EXPECT_EQ(t.Str(4, "status"), "separated");
  EXPECT_LT(t.Num(4, "P"), 0.0);
  EXPECT_EQ(t.Num(4, "T11"), 0.0);
}

TEST_F(DriveTest, BadInputGivesClearErrors) {
  auto r = Drive(kModelWW, Write("p1.csv", "dt,L11,L22\n0.01,0.1\n"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("p1.csv:2"), std::string::npos) << r.err;
  r = Drive(kModelWW, Write("p2.csv", "dt,L11,de11\n0.01,0.1,0\n"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("either"), std::string::npos) << r.err;
  r = Drive(kModelWW, Write("p3.csv", "dt,L11,Lxx\n0.01,0.1,0\n"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("Lxx"), std::string::npos) << r.err;
  r = Drive(kModelWW, Write("p4.csv", "dt,L11\n0.01,nan\n"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("column 2"), std::string::npos) << r.err;
  r = Drive("/nonexistent/model.json", Write("p5.csv", "dt,L11\n0.01,0.1\n"));
  EXPECT_EQ(r.exit_code, 2);  // a missing input file is a usage error (docs/cli.md)
  EXPECT_NE(r.err.find("/nonexistent/model.json"), std::string::npos) << r.err;
  r = Drive(kModelWW, Write("p6.csv", "dt,L11\n0.01,0.1\n"), "--pressure -1");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  r = RunCommand(LodeCommand() + " drive --model-file '" + kModelWW + "'");
  EXPECT_EQ(r.exit_code, 2) << r.err;
}

// Mixed control through the command line: the drained triaxial example holds its lateral
// stresses and records the solved rates; a component given both a rate and a stress is refused.
TEST_F(DriveTest, MixedControlDrainedTriaxialExample) {
  const std::string model = std::string(LODE_SOURCE_DIR) + "/docs/examples/model_ww.json";
  const fs::path path = fs::path(LODE_SOURCE_DIR) / "docs/examples/drive_drained_txc.csv";
  auto r = Drive(model, path, "--pressure 1e-3 --bulk-modulus 0.1");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Table t = ReadTable(out_);
  ASSERT_EQ(t.rows.size(), 600u);
  for (std::size_t i = 0; i < t.rows.size(); ++i) {
    ASSERT_NEAR(t.Num(i, "T22"), -1e-3, 1e-14);
    ASSERT_EQ(t.Str(i, "status"), "ok");
  }
  EXPECT_GT(t.Num(599, "D22"), 0.0);
  EXPECT_NE(r.err.find("mixed-control steps 600"), std::string::npos) << r.err;
  r = Drive(model, Write("both.csv", "dt,L22,T22\n0.1,1e-3,-1e-3\n"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("L22 and T22"), std::string::npos) << r.err;
}

}  // namespace
