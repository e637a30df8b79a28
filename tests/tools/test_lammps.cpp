// LAMMPS bridge: `lode lammps export` writes a deck that the Debian `lmp` parses and runs (a few
// steps on a tiny system; skipped when `lmp` is absent), and `lode lammps import` turns its log
// into a valid dataset row with the numbers of the log.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "run_command.hpp"

namespace fs = std::filesystem;

namespace {

using lode::testing::LodeCommand;
using lode::testing::ReadTextFile;
using lode::testing::RunCommand;

fs::path FreshDir(const std::string& name) {
  const fs::path d = fs::path(LODE_TEST_BINARY_DIR) / "lammps_tests" / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

bool HaveLmp() {
  return std::system("command -v lmp >/dev/null 2>&1") == 0;
}

// Header -> value of the first data row of a CSV without quoted fields in the used columns.
std::map<std::string, std::string> FirstRow(const fs::path& csv) {
  std::istringstream in(ReadTextFile(csv));
  std::string header, row;
  std::getline(in, header);
  std::getline(in, row);
  auto split = [](const std::string& s) {
    std::vector<std::string> v;
    std::string f;
    bool q = false;
    for (char c : s) {
      if (c == '"')
        q = !q;
      else if (c == ',' && !q) {
        v.push_back(f);
        f.clear();
      } else {
        f += c;
      }
    }
    v.push_back(f);
    return v;
  };
  const auto h = split(header), r = split(row);
  std::map<std::string, std::string> m;
  for (std::size_t k = 0; k < h.size() && k < r.size(); ++k) m[h[k]] = r[k];
  return m;
}

// Mean over the LODE_BLOCK lines of a log of one key.
double BlockMean(const fs::path& log, const std::string& key) {
  std::istringstream in(ReadTextFile(log));
  double sum = 0.0;
  int n = 0;
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("LODE_BLOCK ", 0) != 0) continue;
    const auto at = line.find(" " + key + "=");
    if (at == std::string::npos) continue;
    sum += std::stod(line.substr(at + key.size() + 2));
    ++n;
  }
  return n ? sum / n : NAN;
}

TEST(Lammps, ImportOfAKnownLogGivesTheBlockMeansAsTensionPositiveStress) {
  const auto dir = FreshDir("known_log");
  // Three blocks of a compression-positive pressure tensor p = P(1 + small deviator).
  std::ofstream(dir / "log.lammps")
      << "LAMMPS (29 Sep 2021)\n"
      << "print \"LODE_INPUT flow=...\"\n"  // LAMMPS echoes the command: must be ignored
      << "LODE_INPUT flow=txc theta_deg=-30 mu_s=0.1 inertial_number_target=0.1 strain_rate=0.001"
         " target_pressure=0.0001 pressure_control=constant-volume seed=3 fidelity=quick"
         " point_id=mu0.1_I0.1_lode-30_s3 blocks=3 block_steps=100 dt=0.02 phi_flow=0.6\n"
      << "LODE_BLOCK block=1 step=100 strain=0.002 natoms=1000 pxx=0.9e-4 pyy=0.9e-4 pzz=1.2e-4"
         " pxy=0 pxz=0 pyz=0 phi=0.6 coordination=4.0\n"
      << "LODE_BLOCK block=2 step=200 strain=0.004 natoms=1000 pxx=0.8e-4 pyy=0.8e-4 pzz=1.4e-4"
         " pxy=0 pxz=0 pyz=0 phi=0.6 coordination=4.2\n"
      << "LODE_BLOCK block=3 step=300 strain=0.006 natoms=1000 pxx=1.0e-4 pyy=1.0e-4 pzz=1.0e-4"
         " pxy=0 pxz=0 pyz=0 phi=0.6 coordination=4.4\n"
      << "LODE_END step=300\nTotal wall time: 0:00:02\n";
  const auto out = dir / "d.csv";
  const auto r = RunCommand(LodeCommand() + " lammps import '" + (dir / "log.lammps").string() +
                            "' --out '" + out.string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto row = FirstRow(out);
  // Mean p: xx = yy = 0.9e-4, zz = 1.2e-4 -> T = -p, P = 1.0e-4.
  EXPECT_NEAR(std::stod(row.at("stress_xx")), -0.9e-4, 1e-15);
  EXPECT_NEAR(std::stod(row.at("stress_zz")), -1.2e-4, 1e-15);
  EXPECT_NEAR(std::stod(row.at("pressure")), 1.0e-4, 1e-15);
  // sqrt(J2)/P: deviator (0.1, 0.1, -0.2)e-4 -> J2 = 0.5 * 0.06e-8 -> sqrt = 0.1732e-4.
  EXPECT_NEAR(std::stod(row.at("mu")), std::sqrt(0.03) / 1.0, 1e-9);
  // Most compressive along z, the other two equal: TXC in stress too.
  EXPECT_NEAR(std::stod(row.at("lode_angle_stress_deg")), -30.0, 1e-6);
  // Block standard error of stress_zz: values -1.2, -1.4, -1.0 (e-4): sd 0.2e-4 / sqrt(3).
  EXPECT_NEAR(std::stod(row.at("stress_zz_stderr")), 0.2e-4 / std::sqrt(3.0), 1e-12);
  EXPECT_EQ(row.at("flow"), "txc");
  EXPECT_EQ(row.at("point_id"), "mu0.1_I0.1_lode-30_s3");
  EXPECT_EQ(row.at("steps"), "300");
  EXPECT_EQ(row.at("wall_seconds"), "2");
  EXPECT_NEAR(std::stod(row.at("coordination")), 4.2, 1e-12);
  EXPECT_EQ(row.at("lammps_pressure_control"), "constant-volume");
  // The result is a dataset the reader accepts.
  const auto st = RunCommand(LodeCommand() + " sweep status '" + out.string() + "'");
  EXPECT_EQ(st.exit_code, 0) << st.err;
  EXPECT_NE(st.out.find("rows 1"), std::string::npos) << st.out;
}

TEST(Lammps, ImportRejectsAnUnfinishedLogNamingIt) {
  const auto dir = FreshDir("unfinished");
  std::ofstream(dir / "log.cut")
      << "LODE_INPUT flow=simple-shear theta_deg=0 mu_s=0.1 inertial_number_target=0.1"
         " strain_rate=0.001 target_pressure=0.0001 seed=1 fidelity=quick point_id=x blocks=3"
         " block_steps=10 dt=0.02\n"
      << "LODE_BLOCK block=1 step=10 strain=0.1 natoms=8 pxx=1 pyy=1 pzz=1 pxy=0 pxz=0 pyz=0\n";
  const auto r = RunCommand(LodeCommand() + " lammps import '" + (dir / "log.cut").string() +
                            "' --out '" + (dir / "d.csv").string() + "'");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("log.cut"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "d.csv"));
}

// The last block's step and natoms become the row's step and particle counts: a block without
// a step, or a count that is not a whole number, is refused with the line (a fuzzing finding:
// a missing step threw std::out_of_range from a map look-up).
TEST(Lammps, ImportRefusesABlockWithoutAStepOrWithABadCount) {
  const auto dir = FreshDir("bad_counts");
  const std::string head =
      "LODE_INPUT flow=simple-shear theta_deg=0 mu_s=0.1 inertial_number_target=0.1"
      " strain_rate=0.001 target_pressure=0.0001 seed=1 fidelity=quick point_id=x blocks=2"
      " block_steps=10 dt=0.02\n"
      "LODE_BLOCK block=1 step=10 strain=0.1 natoms=8 pxx=1 pyy=1 pzz=1 pxy=0 pxz=0 pyz=0\n";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"no_step", "LODE_BLOCK block=2 strain=0.2 natoms=8 pxx=1 pyy=1 pzz=1 pxy=0 pxz=0 pyz=0\n"},
      {"huge_natoms",
       "LODE_BLOCK block=2 step=20 strain=0.2 natoms=1e300 pxx=1 pyy=1 pzz=1 pxy=0 pxz=0 pyz=0\n"},
      {"negative_step",
       "LODE_BLOCK block=2 step=-20 strain=0.2 natoms=8 pxx=1 pyy=1 pzz=1 pxy=0 pxz=0 pyz=0\n"}};
  for (const auto& [name, last] : cases) {
    const fs::path log = dir / (name + ".lammps");
    std::ofstream(log) << head << last << "LODE_END step=20\nTotal wall time: 0:00:01\n";
    const auto r = RunCommand(LodeCommand() + " lammps import '" + log.string() + "' --out '" +
                              (dir / (name + ".csv")).string() + "'");
    EXPECT_EQ(r.exit_code, 1) << name << ": " << r.err;
    EXPECT_NE(r.err.find(name + ".lammps:3: block"), std::string::npos) << name << ": " << r.err;
    EXPECT_EQ(r.err.find("map::at"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(dir / (name + ".csv"))) << name;
  }
}

using Row = std::map<std::string, std::string>;

// Runs `lmp` on the deck dir/in.lode (log to `log`), imports the log into the dataset `out`
// and gives its first row.
void RunDeckAndImport(const fs::path& dir, const fs::path& log, const fs::path& out, Row* row) {
  const auto run = RunCommand("cd '" + dir.string() + "' && lmp -in in.lode -log '" + log.string() +
                              "' -screen none");
  ASSERT_EQ(run.exit_code, 0) << ReadTextFile(log).substr(0, 4000);
  const auto im = RunCommand(LodeCommand() + " lammps import '" + log.string() + "' --out '" +
                             out.string() + "'");
  ASSERT_EQ(im.exit_code, 0) << im.err;
  *row = FirstRow(out);
}

TEST(Lammps, ExportedSimpleShearDeckRunsAndItsLogRoundTrips) {
  if (!HaveLmp()) GTEST_SKIP() << "lmp (Debian package lammps) not installed";
  const auto dir = FreshDir("shear");
  const auto deck = dir / "in.lode";
  const auto ex = RunCommand(
      LodeCommand() +
      " lammps export --flow simple-shear --inertial-number 0.1 --mu-s 0.1 "
      "--fidelity smoke --particles 64 --equilibration-strain 0.001 --window-start 0.002 "
      "--window-end 0.006 --blocks 3 --setup-steps 200 --seed 5 --out '" +
      deck.string() + "'");
  ASSERT_EQ(ex.exit_code, 0) << ex.err;
  const std::string text = ReadTextFile(deck);
  EXPECT_NE(text.find("fix flow all deform 1 xy erate"), std::string::npos);
  EXPECT_NE(text.find("nph/sphere iso"), std::string::npos);
  const auto log = dir / "log.lammps";
  const auto out = dir / "d.csv";
  Row row;
  ASSERT_NO_FATAL_FAILURE(RunDeckAndImport(dir, log, out, &row));
  // Inputs survive the trip, and the pressure is the log's block mean of (pxx+pyy+pzz)/3.
  EXPECT_EQ(row.at("flow"), "simple-shear");
  EXPECT_EQ(row.at("mu_s"), "0.1");
  EXPECT_EQ(row.at("inertial_number_target"), "0.1");
  EXPECT_EQ(row.at("seed"), "5");
  EXPECT_EQ(row.at("point_id"), "mu0.1_I0.1_ss_s5");
  EXPECT_EQ(row.at("particles"), "64");
  const double p = (BlockMean(log, "pxx") + BlockMean(log, "pyy") + BlockMean(log, "pzz")) / 3;
  EXPECT_NEAR(std::stod(row.at("pressure")), p, 1e-9 * std::fabs(p));
  EXPECT_NEAR(std::stod(row.at("stress_xy")), -BlockMean(log, "pxy"), 1e-9 * std::fabs(p));
  EXPECT_EQ(RunCommand(LodeCommand() + " sweep status '" + out.string() + "'").exit_code, 0);
}

TEST(Lammps, TriaxialDeckSaysItsStrainIsLimitedAndRuns) {
  if (!HaveLmp()) GTEST_SKIP() << "lmp (Debian package lammps) not installed";
  const auto dir = FreshDir("txc");
  const auto deck = dir / "in.lode";
  const auto ex = RunCommand(
      LodeCommand() +
      " lammps export --flow txc --inertial-number 0.1 --mu-s 0.1 "
      "--fidelity smoke --particles 125 --blocks 2 --setup-steps 100 --min-box-length 3.5 "
      "--out '" +
      deck.string() + "'");
  ASSERT_EQ(ex.exit_code, 0) << ex.err;
  EXPECT_NE(ex.err.find("no generalized Kraynik-Reinelt cell"), std::string::npos) << ex.err;
  const std::string text = ReadTextFile(deck);
  EXPECT_NE(text.find("# WARNING: LAMMPS has no generalized Kraynik-Reinelt cell"),
            std::string::npos);
  EXPECT_NE(text.find("variable ez equal -"), std::string::npos) << "TXC must shorten z";
  const auto log = dir / "log.lammps";
  const auto out = dir / "d.csv";
  Row row;
  ASSERT_NO_FATAL_FAILURE(RunDeckAndImport(dir, log, out, &row));
  EXPECT_EQ(row.at("lode_angle_rate_deg"), "-30");
  EXPECT_EQ(row.at("lammps_pressure_control"), "constant-volume");
}

}  // namespace
