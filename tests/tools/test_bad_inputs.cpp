// Bad and extreme inputs of the `lode` program (issue 19, docs/reliability.md): every output is
// checked and atomic, outputs are probed before work, readers refuse what they cannot hold, and
// every bad input gives one line "lode: FILE[:LINE[:COL]]: what is wrong" (exit 2 usage, 1 data),
// never a library's raw exception text. Each test names the case of the issue it covers.
//
// A full disk is simulated with the shell's file-size limit (`ulimit -f`, SIGXFSZ ignored):
// write() then fails with EFBIG past the limit, as it fails with ENOSPC on a full disk (the
// unit of `ulimit -f` is 512 bytes in dash, 1024 in bash).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "run_command.hpp"

namespace fs = std::filesystem;

namespace {

using lode::testing::CommandResult;
using lode::testing::LodeCommand;
using lode::testing::ReadTextFile;
using lode::testing::RunCommand;

const std::string kModelWW = std::string(LODE_SOURCE_DIR) + "/tests/capi/model_ww.json";
const std::string kDataset = std::string(LODE_SOURCE_DIR) + "/data/envelopes_smoke.csv";

// Commands a build may leave out (tools/CMakeLists.txt): `lode dem` needs the DEM engine,
// `lode sweep` and `lode lammps` also the calibration library. Their tests skip, saying why.
#ifdef LODE_TEST_HAVE_DEM
constexpr bool kHaveDem = true;
#else
constexpr bool kHaveDem = false;
#endif
#ifdef LODE_TEST_HAVE_SWEEP
constexpr bool kHaveSweep = true;
#else
constexpr bool kHaveSweep = false;
#endif
constexpr const char* kNoDem =
    "this build has no `lode dem` (configured with -DLODE_BUILD_DEM=OFF)";
constexpr const char* kNoSweep =
    "this build has no `lode sweep` and `lode lammps` (they need -DLODE_BUILD_DEM=ON and "
    "-DLODE_BUILD_CALIBRATION=ON)";

class BadInputs : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(LODE_TEST_BINARY_DIR) /
           ("bad_inputs_" +
            std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  fs::path Write(const std::string& name, const std::string& text) {
    const fs::path p = dir_ / name;
    std::ofstream(p, std::ios::binary) << text;
    return p;
  }
  // `args` of lode, with the file-size limit set to `kib` KiB (SIGXFSZ ignored).
  CommandResult RunLimited(int kib, const std::string& args) {
    return RunCommand("sh -c \"trap '' XFSZ; ulimit -f " + std::to_string(kib) + "; exec " +
                      LodeCommand() + " " + args + "\"");
  }
  // Names in dir_ other than the given inputs.
  int CountEntries() const {
    int n = 0;
    for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir_)) ++n;
    return n;
  }
  fs::path dir_;
};

// One line on stderr, starting "lode: ", with no library exception text, at most ~1000 chars.
void ExpectCleanMessage(const CommandResult& r) {
  EXPECT_EQ(r.err.rfind("lode: ", 0), 0u) << r.err.substr(0, 300);
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err.substr(0, 300);
  EXPECT_LT(r.err.size(), 1100u);
  for (const char* raw : {"stod", "stoll", "std::bad_alloc", "json.exception", "basic_filebuf",
                          "underflow", "what():"}) {
    EXPECT_EQ(r.err.find(raw), std::string::npos) << raw << " in: " << r.err.substr(0, 300);
  }
}

// A small LAMMPS data file: n^3 spheres of diameter 1 on a cubic lattice of spacing 1.2.
std::string LatticeData(int n, const std::string& box_x = "") {
  const double a = 1.2, l = a * n;
  std::string s = "LAMMPS data file (test lattice)\n\n" + std::to_string(n * n * n) +
                  " atoms\n1 atom types\n\n";
  s += box_x.empty() ? "0 " + std::to_string(l) + " xlo xhi\n" : box_x + " xlo xhi\n";
  s += "0 " + std::to_string(l) + " ylo yhi\n0 " + std::to_string(l) + " zlo zhi\n";
  s += "0 0 0 xy xz yz\n\nAtoms # sphere\n\n";
  int id = 1;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k) {
        char line[160];
        std::snprintf(line, sizeof line, "%d 1 1 1.909859 %.6f %.6f %.6f\n", id++, a * (i + 0.5),
                      a * (j + 0.5), a * (k + 0.5));
        s += line;
      }
  return s;
}

std::string ExportArgs(const fs::path& out) {
  return "lammps export --flow txc --inertial-number 0.1 --mu-s 0.1 --fidelity smoke --out '" +
         out.string() + "'";
}

// Case 1: `lode lammps export` on a full disk exited 0 and left a 0-byte deck.
TEST_F(BadInputs, LammpsExportOnAFullDiskFailsAndLeavesNothing) {
  if (!kHaveSweep) GTEST_SKIP() << kNoSweep;
  const fs::path deck = dir_ / "in.lode";
  const auto ok = RunCommand(LodeCommand() + " " + ExportArgs(deck));
  ASSERT_EQ(ok.exit_code, 0) << ok.err;
  ASSERT_GT(fs::file_size(deck), 1024u);  // so a 1 KiB limit cuts it
  fs::remove(deck);
  const auto r = RunLimited(1, ExportArgs(deck));
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find(deck.string() + ": write failed"), std::string::npos) << r.err;
  ExpectCleanMessage(r);
  EXPECT_EQ(CountEntries(), 0);  // neither the deck nor a temporary file
}

// Case 2: `lode dem bench --out/--series` on a full disk exited 0 with 0-byte files.
TEST_F(BadInputs, DemBenchOnAFullDiskFailsAndLeavesNothing) {
  if (!kHaveDem) GTEST_SKIP() << kNoDem;
  const fs::path data = Write("lattice.data", LatticeData(4));
  const std::string args = "dem bench --lammps-data '" + data.string() +
                           "' --steps 20 --warmup 0 --sample-every 2 --blocks 2 --out '" +
                           (dir_ / "b.json").string() + "' --series '" + (dir_ / "s.txt").string() +
                           "'";
  const auto ok = RunCommand(LodeCommand() + " " + args + " >/dev/null");
  ASSERT_EQ(ok.exit_code, 0) << ok.err;
  ASSERT_GT(fs::file_size(dir_ / "b.json"), 1024u);
  fs::remove(dir_ / "b.json");
  fs::remove(dir_ / "s.txt");
  const auto r = RunLimited(1, args + " >/dev/null");
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find(": write failed"), std::string::npos) << r.err;
  ExpectCleanMessage(r);
  EXPECT_FALSE(fs::exists(dir_ / "b.json"));
  EXPECT_EQ(CountEntries(), 1 + (fs::exists(dir_ / "s.txt") ? 1 : 0));  // the data (+ series)
  if (fs::exists(dir_ / "s.txt")) {  // the small series file fits; it must then be whole
    EXPECT_NE(ReadTextFile(dir_ / "s.txt").find("\n20 "), std::string::npos);
  }
}

// Case 4: `lode dem run` computed the whole run, then said it could not write --out.
TEST_F(BadInputs, DemRunRefusesAnUnwritableOutBeforeComputing) {
  if (!kHaveDem) GTEST_SKIP() << kNoDem;
  fs::create_directories(dir_ / "a_folder");
  Write("a_file", "x");
  for (const fs::path& out : {dir_ / "a_folder", dir_ / "a_file" / "r.json"}) {
    // The quick preset runs for minutes: only an early refusal finishes within the timeout.
    const auto r = RunCommand("timeout 60 " + LodeCommand() +
                              " dem run --flow txc --inertial-number 0.1 --mu-s 0.1 "
                              "--fidelity quick --quiet --out '" +
                              out.string() + "'");
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_NE(r.err.find("--out: " + out.string()), std::string::npos) << r.err;
    ExpectCleanMessage(r);
  }
}

// Case 5: `lode drive` wrote its CSV in place: a full disk left a truncated file, no sidecar.
TEST_F(BadInputs, DriveOnAFullDiskLeavesNoTruncatedOutput) {
  std::string path = "dt,L12\n";
  for (int k = 0; k < 400; ++k) path += "0.01,0.1\n";
  const fs::path p = Write("path.csv", path);
  const fs::path out = dir_ / "out.csv";
  const std::string args = "drive --model-file '" + kModelWW + "' --path '" + p.string() +
                           "' --out '" + out.string() + "' --pressure 1";
  const auto ok = RunCommand(LodeCommand() + " " + args);
  ASSERT_EQ(ok.exit_code, 0) << ok.err;
  ASSERT_GT(fs::file_size(out), 8192u);
  fs::remove(out);
  fs::remove(out.string() + ".json");
  const auto r = RunLimited(8, args);
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find(out.string() + ": write failed"), std::string::npos) << r.err;
  ExpectCleanMessage(r);
  EXPECT_FALSE(fs::exists(out));
  EXPECT_EQ(CountEntries(), 1);  // only the path file
}

// Cases 6 and 9: a LAMMPS data header claiming 5e6 atoms took 772 MB before the error; 4e9 gave
// std::bad_alloc.
TEST_F(BadInputs, LammpsDataClaimingMoreAtomsThanItHoldsIsRefusedBeforeAllocating) {
  if (!kHaveDem) GTEST_SKIP() << kNoDem;
  for (const char* claim : {"5000000", "4000000000"}) {
    std::string text = LatticeData(2);
    text.replace(text.find("8 atoms"), 1, claim);
    const fs::path data = Write("claim.data", text);
    const auto r = RunCommand("sh -c \"ulimit -v 1000000; exec " + LodeCommand() +
                              " dem bench --lammps-data '" + data.string() + "' --steps 1\"");
    EXPECT_EQ(r.exit_code, 1) << r.err;
    EXPECT_NE(r.err.find(data.string() + ":3: header claims " + claim + " atoms"),
              std::string::npos)
        << r.err;
    ExpectCleanMessage(r);
  }
}

// Case 7: /dev/zero as an input was read up to a 2 GB cap.
TEST_F(BadInputs, DeviceFilesAreRefusedAsInputs) {
  auto r = RunCommand("timeout 60 " + LodeCommand() +
                      " fit --data /dev/zero --allow-missing-sidecar --out '" +
                      (dir_ / "m.json").string() + "'");
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("/dev/zero: is not a regular file"), std::string::npos) << r.err;
  ExpectCleanMessage(r);
  r = RunCommand("timeout 60 " + LodeCommand() +
                 " eval --model-file /dev/zero --strain-rate 0,0,0,0.1,0,0 --pressure 1");
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("/dev/zero: is not a regular file"), std::string::npos) << r.err;
  ExpectCleanMessage(r);
}

// Case 8: a raw "stod" for a knob value that is not a number.
TEST_F(BadInputs, KnobThatIsNotANumberIsAUsageErrorNamingTheOption) {
  if (!kHaveSweep) GTEST_SKIP() << kNoSweep;
  const auto r = RunCommand(LodeCommand() + " " + ExportArgs(dir_ / "in.lode") + " --dt abc");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("--dt: 'abc' is not a number"), std::string::npos) << r.err;
  ExpectCleanMessage(r);
  EXPECT_EQ(CountEntries(), 0);
}

// Case 10: nlohmann's "[json.exception.out_of_range.406]" without the file's name.
TEST_F(BadInputs, JsonNumberOutOfRangeNamesTheFile) {
  std::string model = ReadTextFile(kModelWW);
  const auto at = model.find("\"mu_c\": ");
  ASSERT_NE(at, std::string::npos);
  model.replace(at, 8, "\"mu_c\": 1e400, \"x\": ");
  const fs::path m = Write("model.json", model);
  const auto r = RunCommand(LodeCommand() + " eval --model-file '" + m.string() +
                            "' --strain-rate 0,0,0,0.1,0,0 --pressure 1");
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find(m.string() + ": "), std::string::npos) << r.err;
  ExpectCleanMessage(r);
}

// Case 11: basic_filebuf::underflow for a directory given as a sweep config.
TEST_F(BadInputs, DirectoryAsSweepConfigIsNamedAsSuch) {
  if (!kHaveSweep) GTEST_SKIP() << kNoSweep;
  const auto r = RunCommand(LodeCommand() + " sweep --config '" + dir_.string() + "' --out '" +
                            (dir_ / "d.csv").string() + "' --dry-run");
  EXPECT_EQ(r.exit_code, 2) << r.err;  // a usage error, as a missing file (docs/cli.md)
  EXPECT_NE(r.err.find(dir_.string() + ": is a directory"), std::string::npos) << r.err;
  ExpectCleanMessage(r);
}

// Case 13: a 10 MB field was echoed whole to stderr.
TEST_F(BadInputs, HugeFieldsAreCutInMessages) {
  const std::string huge(10'000'000, 'q');
  // A drive path file with a huge non-number.
  const fs::path p = Write("path.csv", "dt,L12\n0.01," + huge + "\n");
  auto r = RunCommand(LodeCommand() + " drive --model-file '" + kModelWW + "' --path '" +
                      p.string() + "' --out '" + (dir_ / "o.csv").string() + "'");
  EXPECT_EQ(r.exit_code, 1);
  ExpectCleanMessage(r);
  // A model file with a huge envelope kind.
  std::string model = ReadTextFile(kModelWW);
  const auto at = model.find("\"ww\"");
  ASSERT_NE(at, std::string::npos);
  model.replace(at, 4, "\"" + huge + "\"");
  const fs::path m = Write("model.json", model);
  r = RunCommand(LodeCommand() + " eval --model-file '" + m.string() +
                 "' --strain-rate 0,0,0,0.1,0,0 --pressure 1");
  EXPECT_EQ(r.exit_code, 1);
  ExpectCleanMessage(r);
  if (!kHaveSweep) return;  // the sweep and LAMMPS parts need `lode sweep` / `lode lammps`
  // A sweep config with a huge flow name.
  const fs::path c = Write("c.json", "{\"mu_s\": 0.1, \"inertial_number\": 0.1, \"flows\": [\"" +
                                         huge + "\"], \"fidelity\": \"smoke\"}");
  r = RunCommand(LodeCommand() + " sweep --config '" + c.string() + "' --out '" +
                 (dir_ / "d.csv").string() + "' --dry-run");
  EXPECT_NE(r.exit_code, 0);
  ExpectCleanMessage(r);
  // A LAMMPS log with a huge block value.
  const fs::path log = Write("log.lammps", "LODE_INPUT flow=txc\nLODE_BLOCK pxx=" + huge + "\n");
  r = RunCommand(LodeCommand() + " lammps import '" + log.string() + "' --out '" +
                 (dir_ / "i.csv").string() + "'");
  EXPECT_EQ(r.exit_code, 1);
  ExpectCleanMessage(r);
}

// Case 14: a directory given as a dataset read as "empty file: no header row".
TEST_F(BadInputs, DirectoryAsDatasetIsNamedAsSuch) {
  const auto r = RunCommand(LodeCommand() + " fit --data '" + dir_.string() +
                            "' --allow-missing-sidecar --out '" + (dir_ / "m.json").string() + "'");
  EXPECT_EQ(r.exit_code, 2) << r.err;  // a usage error, as a missing file (docs/cli.md)
  EXPECT_NE(r.err.find(dir_.string() + ": is a directory"), std::string::npos) << r.err;
  ExpectCleanMessage(r);
}

// Case 15: D = 4.9e-324 (a subnormal double) read as "not a number".
TEST_F(BadInputs, SubnormalStrainRateIsANumber) {
  const auto r = RunCommand(LodeCommand() + " eval --model-file '" + kModelWW +
                            "' --strain-rate 0,0,0,4.9e-324,0,0 --pressure 1");
  EXPECT_EQ(r.err.find("not a number"), std::string::npos) << r.err;
  EXPECT_EQ(r.exit_code, 0) << r.err;
  const auto over = RunCommand(LodeCommand() + " eval --model-file '" + kModelWW +
                               "' --strain-rate 0,0,0,1e400,0,0 --pressure 1");
  EXPECT_EQ(over.exit_code, 2);
  EXPECT_NE(over.err.find("--strain-rate: '1e400' is out of the range of a double"),
            std::string::npos)
      << over.err;
}

// Case 17: a WW model file with Psi = 8.7 was accepted, Psi clamped to 1 without a word.
TEST_F(BadInputs, WillamWarnkePsiOutsideItsRangeIsRefused) {
  std::string model = ReadTextFile(kModelWW);
  // tests/capi/model_ww.json: mu_txc.mu_c = 0.62, mu_txe.mu_c = 0.47; mu_txe.mu_c = 5.4 makes
  // Psi(0) = 8.7.
  const auto txe = model.find("\"mu_txe\"");
  ASSERT_NE(txe, std::string::npos);
  const auto at = model.find("\"mu_c\": ", txe);
  const auto end = model.find_first_of(",}", at);
  model.replace(at, end - at, "\"mu_c\": 5.4");
  const fs::path m = Write("model.json", model);
  const auto r = RunCommand(LodeCommand() + " eval --model-file '" + m.string() +
                            "' --strain-rate 0,0,0,0.1,0,0 --pressure 1");
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find(m.string()), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("must lie in [0.5, 1] for ww"), std::string::npos) << r.err;
  ExpectCleanMessage(r);
}

// Case 18: a box with xlo > xhi and atoms outside the box were accepted.
TEST_F(BadInputs, LammpsBoxesAndAtomsOutsideThemAreRefused) {
  if (!kHaveDem) GTEST_SKIP() << kNoDem;
  const fs::path inverted = Write("inverted.data", LatticeData(2, "2.4 0"));
  auto r =
      RunCommand(LodeCommand() + " dem bench --lammps-data '" + inverted.string() + "' --steps 1");
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("xlo < xhi"), std::string::npos) << r.err;
  ExpectCleanMessage(r);
  const fs::path outside = Write("outside.data", LatticeData(2, "0 1.5"));  // x = 1.8 outside
  r = RunCommand(LodeCommand() + " dem bench --lammps-data '" + outside.string() + "' --steps 1");
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("is outside the box"), std::string::npos) << r.err;
  ExpectCleanMessage(r);
}

// Case 19: a NUL in a dataset's header and flow=banana were accepted.
TEST_F(BadInputs, DatasetWithNulInHeaderOrUnknownFlowIsRefused) {
  const std::string text = ReadTextFile(kDataset);
  std::string nul = text;
  nul.insert(nul.find(",mu_s,"), std::string("\0x", 2));
  const fs::path a = Write("nul.csv", nul);
  auto r = RunCommand(LodeCommand() + " fit --data '" + a.string() +
                      "' --allow-missing-sidecar --out '" + (dir_ / "m.json").string() + "'");
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find(a.string() + ":1:"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("control character (NUL)"), std::string::npos) << r.err;
  ExpectCleanMessage(r);
  std::string banana = text;
  banana.replace(banana.find("\nlode,") + 1, 4, "banana");
  const fs::path b = Write("banana.csv", banana);
  r = RunCommand(LodeCommand() + " fit --data '" + b.string() +
                 "' --allow-missing-sidecar --out '" + (dir_ / "m.json").string() + "'");
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find(b.string() + ":2:"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("unknown flow 'banana'"), std::string::npos) << r.err;
  ExpectCleanMessage(r);
}

// Case 21: with two LODE_INPUT lines in a LAMMPS log the last silently won.
TEST_F(BadInputs, LammpsLogWithTwoInputLinesIsRefused) {
  if (!kHaveSweep) GTEST_SKIP() << kNoSweep;
  const std::string input =
      "LODE_INPUT flow=txc theta_deg=-30 mu_s=0.1 inertial_number_target=0.1 strain_rate=0.001"
      " target_pressure=0.0001 seed=3 fidelity=quick point_id=p\n";
  const std::string block =
      "LODE_BLOCK block=1 pxx=1e-4 pyy=1e-4 pzz=1e-4 pxy=0 pxz=0 pyz=0 phi=0.6 "
      "coordination=4\n";
  const fs::path log = Write("log.lammps", input + block + block + input + "LODE_END\n");
  const auto r = RunCommand(LodeCommand() + " lammps import '" + log.string() + "' --out '" +
                            (dir_ / "i.csv").string() + "'");
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find(log.string() + ":4: a second LODE_INPUT line (the first is on line 1)"),
            std::string::npos)
      << r.err;
  ExpectCleanMessage(r);
  EXPECT_FALSE(fs::exists(dir_ / "i.csv"));
}

// Case 22: a failed `lode plot` or `lode report` left empty folders.
TEST_F(BadInputs, FailedPlotAndReportLeaveNoEmptyFolders) {
  const fs::path figs = dir_ / "new" / "figs";
  auto r = RunCommand(LodeCommand() + " plot --data '" + kDataset + "' --out-dir '" +
                      figs.string() + "' --python /nonexistent/python3");
  EXPECT_NE(r.exit_code, 0) << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "new")) << r.err;
  const fs::path rep = dir_ / "report";
  r = RunCommand(LodeCommand() + " report --data '" + kDataset + "' --out-dir '" + rep.string() +
                 "' --python /nonexistent/python3");
  EXPECT_NE(r.exit_code, 0) << r.err;
  EXPECT_FALSE(fs::exists(rep)) << r.err;
}

}  // namespace

namespace {

// Case 16 (part): I = 1e300 passed the config check, then every point failed.
TEST_F(BadInputs, SweepConfigWithAnInertialNumberOutOfRangeIsRefusedAtLoad) {
  if (!kHaveSweep) GTEST_SKIP() << kNoSweep;
  const fs::path c = Write("c.json",
                           "{\"mu_s\": 0.1, \"inertial_number\": [0.01, 1e300], \"flows\": "
                           "[\"txc\"], \"fidelity\": \"smoke\"}");
  const auto r = RunCommand(LodeCommand() + " sweep --config '" + c.string() + "' --out '" +
                            (dir_ / "d.csv").string() + "' --dry-run");
  EXPECT_NE(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find(c.string() +
                       ": mu_s=0.1 I=1e+300 txc seed=1: --inertial-number must lie in (0, 10]"),
            std::string::npos)
      << r.err;
  ExpectCleanMessage(r);
}

}  // namespace

namespace {

// Case 16 (part): sweep overrides with unknown keys passed the config check, then every point
// failed.
TEST_F(BadInputs, SweepOverrideThatIsNoDemRunOptionIsRefusedAtLoad) {
  if (!kHaveSweep) GTEST_SKIP() << kNoSweep;
  const fs::path c = Write("c.json",
                           "{\"mu_s\": 0.1, \"inertial_number\": 0.1, \"flows\": [\"txc\"], "
                           "\"fidelity\": \"smoke\", \"overrides\": {\"partcles\": 100}}");
  const auto r = RunCommand(LodeCommand() + " sweep --config '" + c.string() + "' --out '" +
                            (dir_ / "d.csv").string() + "' --dry-run");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find(c.string() + ": unknown override \"partcles\""), std::string::npos) << r.err;
  ExpectCleanMessage(r);
  // A real option passes.
  const fs::path ok = Write("ok.json",
                            "{\"mu_s\": 0.1, \"inertial_number\": 0.1, \"flows\": [\"txc\"], "
                            "\"fidelity\": \"smoke\", \"overrides\": {\"particles\": 100, "
                            "\"contact-velocity\": \"full\"}}");
  const auto g = RunCommand(LodeCommand() + " sweep --config '" + ok.string() + "' --out '" +
                            (dir_ / "d.csv").string() + "' --dry-run --throughput 1e6");
  EXPECT_EQ(g.exit_code, 0) << g.err;
}

// Case 20: I = 1e-9 started a run with an ETA of 270 days, without a warning.
TEST_F(BadInputs, SweepWarnsAboutPointsAboveTheCostLimit) {
  if (!kHaveSweep) GTEST_SKIP() << kNoSweep;
  const fs::path c = Write("c.json",
                           "{\"mu_s\": 0.1, \"inertial_number\": [1e-9, 0.1], \"flows\": "
                           "[\"txc\"], \"fidelity\": \"smoke\"}");
  const std::string base = LodeCommand() + " sweep --config '" + c.string() + "' --out '" +
                           (dir_ / "d.csv").string() + "' --dry-run --throughput 1e6";
  const auto r = RunCommand(base);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("warning: point"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("(I = 1e-09) is estimated at"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("above --warn-point-hours 24"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("(I = 0.1)"), std::string::npos) << r.err;  // the cheap point is not named
  const auto quiet = RunCommand(base + " --warn-point-hours 1e9");
  EXPECT_EQ(quiet.err.find("warning"), std::string::npos) << quiet.err;
}

}  // namespace
