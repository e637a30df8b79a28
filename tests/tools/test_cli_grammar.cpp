// The grammar every subcommand follows (docs/cli.md): usage errors, a missing input file
// included, exit with 2 and one line that names the subcommand's help; deprecated spellings
// still work for one release and warn; angles in human-readable output read "θ_D = −15°".
#include <gtest/gtest.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include <filesystem>
#include <string>
#include <vector>

#include "run_command.hpp"

namespace {

namespace fs = std::filesystem;
using lode::testing::CommandResult;
using lode::testing::LodeCommand;
using lode::testing::ReadTextFile;
using lode::testing::RunCommand;

const std::string kSource = LODE_SOURCE_DIR;
const std::string kModel = kSource + "/docs/examples/model_ww.json";
const std::string kPath = kSource + "/docs/examples/drive_drained_txc.csv";
const std::string kScene = kSource + "/docs/examples/scenes/chute.json";
const std::string kSweep = kSource + "/docs/examples/sweeps/smoke.json";
const std::string kMissing = "/nonexistent/lode-input.file";

int CountLines(const std::string& s) {
  int n = 0;
  for (char c : s) n += (c == '\n');
  return n;
}

// A folder of this test process (ctest runs cases as concurrent processes).
fs::path FreshDir(const std::string& name) {
  const fs::path dir =
      fs::path(LODE_TEST_BINARY_DIR) / ("cli_grammar_" + name + "_" + std::to_string(::getpid()));
  std::error_code ec;
  fs::remove_all(dir, ec);
  fs::create_directories(dir);
  return dir;
}

// Whether this build has the subcommand (tools/CMakeLists.txt leaves some out). The exit code
// cannot tell: for a subcommand that is not built, `--help` prints the top-level help and exits
// with 0; only the subcommand's own help has its usage line.
bool Built(const std::string& subcommand) {
  const auto r = RunCommand(LodeCommand() + " " + subcommand + " --help");
  return r.exit_code == 0 && r.out.find("Usage: lode " + subcommand + " ") != std::string::npos;
}

std::string Hint(const std::string& subcommand) {
  return "(run 'lode " + subcommand + " --help')";
}

void ExpectUsageError(const std::string& subcommand, const std::string& args,
                      const std::string& expected_text) {
  const CommandResult r = RunCommand(LodeCommand() + " " + subcommand + " " + args);
  const std::string what = "lode " + subcommand + " " + args + ": " + r.err;
  EXPECT_EQ(r.exit_code, 2) << what;
  EXPECT_EQ(CountLines(r.err), 1) << what;
  EXPECT_EQ(r.err.rfind("lode: ", 0), 0u) << what;
  EXPECT_NE(r.err.find(expected_text), std::string::npos) << what;
  EXPECT_NE(r.err.find(Hint(subcommand)), std::string::npos) << what;
}

struct Case {
  std::string subcommand;
  std::string args;
};

// One missing input file per subcommand that reads one (every input-file flag of docs/cli.md).
TEST(CliGrammar, AMissingInputFileIsAUsageErrorOfEverySubcommand) {
  const fs::path dir = FreshDir("missing");
  std::string out(1, '\'');  // built by append: GCC 12's -Wrestrict misfires on "'" + string&&
  out.append((dir / "out").string()).push_back('\'');
  const std::vector<Case> cases = {
      {"dem run", "--options " + kMissing + " --out " + out},
      {"dem run", "--inertial-number 0.1 --mu-s 0.1 --from-state " + kMissing + " --out " + out},
      {"dem bench", "--lammps-data " + kMissing},
      {"sweep", "--config " + kMissing + " --out " + out},
      {"sweep status", kMissing},
      {"sweep status", "--config " + kMissing + " " + kModel},
      {"sweep merge", kMissing + " --out " + out},
      {"fit", "--data " + kMissing + " --out " + out},
      {"eval", "--model-file " + kMissing + " --strain-rate 0,0,0,0.1,0,0 --pressure 1"},
      {"drive", "--model-file " + kMissing + " --path '" + kPath + "' --out " + out},
      {"drive", "--model-file '" + kModel + "' --path " + kMissing + " --out " + out},
      {"plot", "--data " + kMissing + " --out-dir " + out},
      {"report", "--data " + kMissing + " --out-dir " + out + " --no-figures"},
      {"lammps export",
       "--flow txc --inertial-number 0.1 --mu-s 0.1 --lammps-data " + kMissing + " --out " + out},
      {"lammps import", kMissing + " --out " + out},
      {"plan", "--scene " + kMissing + " --out " + out},
      {"calibrate", "--scene " + kMissing + " --out " + out},
  };
  for (const Case& c : cases) {
    if (!Built(c.subcommand)) continue;
    ExpectUsageError(c.subcommand, c.args, kMissing + ": No such file or directory");
  }
  EXPECT_FALSE(fs::exists(dir / "out"));
}

TEST(CliGrammar, AFolderGivenAsAnInputFileIsAUsageError) {
  ExpectUsageError("eval", "--model-file /tmp --strain-rate 0,0,0,0.1,0,0 --pressure 1",
                   "/tmp: is a directory");
}

// An unknown option (with the required ones given), a missing required option and a bad
// value, per subcommand.
TEST(CliGrammar, UsageErrorsOfEverySubcommandExitTwoNamingItsHelp) {
  const std::string m = "'" + kModel + "'";
  const std::vector<Case> cases = {
      {"dem run", "--out x.json"},
      {"dem bench", "--lammps-data " + m},
      {"sweep", ""},
      {"sweep status", m},
      {"sweep merge", m + " --out x.csv"},
      {"envelope", "--envelope ww --mu-txc 0.5 --theta-deg=0"},
      {"fit", "--data " + m + " --out x.json"},
      {"eval", "--model-file " + m + " --pressure 1"},
      {"drive", "--model-file " + m + " --path '" + kPath + "' --out x.csv"},
      {"plot", "--data " + m + " --out-dir x"},
      {"report", "--data " + m + " --out-dir x"},
      {"lammps export", "--flow txc --inertial-number 0.1 --mu-s 0.1 --out x.lode"},
      {"lammps import", m + " --out x.csv"},
      {"synthetic-dataset", "--out x.csv"},
      {"plan", "--scene '" + kScene + "' --out x.json"},
      {"calibrate", "--scene '" + kScene + "' --out x.json"},
  };
  for (const Case& c : cases) {
    if (!Built(c.subcommand)) continue;
    ExpectUsageError(c.subcommand, c.args + " --no-such-flag", "--no-such-flag");
  }
  ExpectUsageError("envelope", "--envelope vm --mu-txc 0.5 --theta-deg=0", "--envelope");
  ExpectUsageError("eval", "--model-file '" + kModel + "' --strain-rate 1,2 --pressure 1",
                   "--strain-rate");
  ExpectUsageError("drive", "--path '" + kPath + "' --out x.csv", "--model-file");
  if (Built("synthetic-dataset")) {
    ExpectUsageError("synthetic-dataset", "--out x.csv --relative-stderr 0", "--relative-stderr");
  }
  if (Built("dem run")) ExpectUsageError("dem run", "--out x.json", "--inertial-number");
}

// A misspelt flag is named even when a required one is missing too (CLI11 checks requiredness
// first; the message must not send the user after the wrong flag).
TEST(CliGrammar, AnUnknownFlagIsReportedBeforeAMissingRequiredOne) {
  for (const std::string sub : {"fit", "drive", "sweep", "plan", "synthetic-dataset", "dem run"}) {
    if (!Built(sub)) continue;
    const CommandResult r = RunCommand(LodeCommand() + " " + sub + " --no-such-flag");
    EXPECT_EQ(r.exit_code, 2) << sub << ": " << r.err;
    EXPECT_NE(r.err.find("not expected: --no-such-flag"), std::string::npos)
        << sub << ": " << r.err;
    EXPECT_EQ(r.err.find("required"), std::string::npos) << sub << ": " << r.err;
  }
  // With no unknown flag, the missing one is named as before.
  ExpectUsageError("drive", "--path '" + kPath + "' --out x.csv", "--model-file is required");
}

TEST(CliGrammar, AMissingSubcommandNamesTheParentsHelp) {
  auto r = RunCommand(LodeCommand());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("(run 'lode --help')"), std::string::npos) << r.err;
  if (!Built("dem run")) return;
  r = RunCommand(LodeCommand() + " dem");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(CountLines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("(run 'lode dem --help')"), std::string::npos) << r.err;
}

// A runtime failure (here: a model file that is no model) stays exit code 1, without a hint.
TEST(CliGrammar, ARuntimeFailureExitsOneWithoutAHelpHint) {
  const auto r = RunCommand(LodeCommand() + " eval --model-file '" + kPath +
                            "' --strain-rate 0,0,0,0.1,0,0 --pressure 1");
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_EQ(r.err.find("--help"), std::string::npos) << r.err;
}

std::string Warning(const std::string& old_flag, const std::string& subcommand,
                    const std::string& new_flag) {
  return "lode: warning: " + old_flag + " is deprecated for " + subcommand + ", use " + new_flag +
         "\n";
}

TEST(CliGrammar, DeprecatedEvalSpellingsWorkAndWarn) {
  const std::string point = " --strain-rate 0,0,0,0.01,0,0 --pressure 1";
  const auto now = RunCommand(LodeCommand() + " eval --model-file '" + kModel + "'" + point);
  ASSERT_EQ(now.exit_code, 0) << now.err;
  EXPECT_TRUE(now.err.empty()) << now.err;
  const auto old = RunCommand(LodeCommand() + " eval --model '" + kModel + "'" + point);
  ASSERT_EQ(old.exit_code, 0) << old.err;
  EXPECT_EQ(old.err, Warning("--model", "eval", "--model-file"));
  const auto a = nlohmann::json::parse(now.out), b = nlohmann::json::parse(old.out);
  EXPECT_EQ(a["stress"], b["stress"]);

  const std::string l = " 0.002,0.001,0,0,-0.001,0,0,0,-0.001 --pressure 0.5";
  const auto lg =
      RunCommand(LodeCommand() + " eval --model-file '" + kModel + "' --velocity-gradient" + l);
  const auto rate = RunCommand(LodeCommand() + " eval --model-file '" + kModel + "' --rate" + l);
  ASSERT_EQ(lg.exit_code, 0) << lg.err;
  ASSERT_EQ(rate.exit_code, 0) << rate.err;
  EXPECT_EQ(rate.err, Warning("--rate", "eval", "--velocity-gradient"));
  EXPECT_EQ(nlohmann::json::parse(lg.out)["stress"], nlohmann::json::parse(rate.out)["stress"]);

  // Both spellings at once: a usage error.
  ExpectUsageError("eval", "--model-file '" + kModel + "' --model '" + kModel + "'" + point,
                   "give only --model-file");
  // The alias keeps the new flag's checks: a missing file is still exit code 2.
  const auto missing = RunCommand(LodeCommand() + " eval --model " + kMissing + point);
  EXPECT_EQ(missing.exit_code, 2) << missing.err;
  EXPECT_NE(missing.err.find(kMissing + ": No such file or directory"), std::string::npos)
      << missing.err;
}

// eval's output keys: the unambiguous names, and the previous ones for one release.
TEST(CliGrammar, EvalOutputNamesTheStrainRateMagnitude) {
  const auto r = RunCommand(LodeCommand() + " eval --model-file '" + kModel +
                            "' --strain-rate 0,0,0,0.01,0,0 --pressure 1");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  // Simple shear D_xy = 0.01: ε̇_S = sqrt(J2(D)) = 0.01 (γ̇ = 0.02).
  EXPECT_NEAR(j["strain_rate_magnitude"].get<double>(), 0.01, 1e-15);
  EXPECT_EQ(j["strain_rate_tensor"].size(), 9u);
  EXPECT_EQ(j["model_file"], kModel);
  EXPECT_EQ(j["shear_rate"], j["strain_rate_magnitude"]);
  EXPECT_EQ(j["strain_rate"], j["strain_rate_tensor"]);
  EXPECT_EQ(j["deprecated_keys"]["shear_rate"], "strain_rate_magnitude");
}

TEST(CliGrammar, DeprecatedEnvelopeSpellingWorksAndWarns) {
  const std::string rest = " ww --mu-txc 0.6 --psi 0.75 --theta-deg=-30,0,30";
  const auto now = RunCommand(LodeCommand() + " envelope --envelope" + rest);
  const auto old = RunCommand(LodeCommand() + " envelope --model" + rest);
  ASSERT_EQ(now.exit_code, 0) << now.err;
  ASSERT_EQ(old.exit_code, 0) << old.err;
  EXPECT_EQ(now.out, old.out);
  EXPECT_EQ(old.err, Warning("--model", "envelope", "--envelope"));
}

TEST(CliGrammar, DeprecatedDriveSpellingWorksAndWarns) {
  const fs::path dir = FreshDir("drive");
  const auto r =
      RunCommand(LodeCommand() + " drive --model '" + kModel + "' --path '" + kPath + "' --out '" +
                 (dir / "o.csv").string() + "' --pressure 1e-3 --bulk-modulus 0.1");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err.rfind(Warning("--model", "drive", "--model-file"), 0), 0u) << r.err;
  EXPECT_TRUE(fs::exists(dir / "o.csv"));
}

TEST(CliGrammar, DeprecatedReportSpellingsWorkAndWarn) {
  if (!Built("report")) GTEST_SKIP() << "this build has no lode report";
  const fs::path dir = FreshDir("report");
  const std::string csv = (dir / "d.csv").string();
  const std::string model = (dir / "m.json").string();
  ASSERT_EQ(RunCommand(LodeCommand() + " synthetic-dataset --out '" + csv + "' --model-out '" +
                       model + "'")
                .exit_code,
            0);
  const auto r = RunCommand(LodeCommand() + " report --data '" + csv + "' --model '" + model +
                            "' --out '" + (dir / "rep").string() + "' --no-figures");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find(Warning("--model", "report", "--model-file")), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(Warning("--out", "report", "--out-dir")), std::string::npos) << r.err;
  EXPECT_TRUE(fs::exists(dir / "rep" / "README.md"));
}

TEST(CliGrammar, DeprecatedThroughputSpellingsWorkAndWarn) {
  if (Built("sweep")) {
    const fs::path dir = FreshDir("sweep");
    const std::string base = LodeCommand() + " sweep --dry-run --config '" + kSweep + "' --out '" +
                             (dir / "d.csv").string() + "'";
    const auto now = RunCommand(base + " --throughput 1e6");
    const auto old = RunCommand(base + " --rate 1e6");
    ASSERT_EQ(now.exit_code, 0) << now.err;
    ASSERT_EQ(old.exit_code, 0) << old.err;
    EXPECT_EQ(now.out, old.out);
    EXPECT_NE(now.out.find("(--throughput)"), std::string::npos) << now.out;
    EXPECT_EQ(old.err, Warning("--rate", "sweep", "--throughput"));
  }
  if (Built("plan")) {
    const fs::path dir = FreshDir("plan");
    const auto old = RunCommand(LodeCommand() + " plan --scene '" + kScene + "' --out '" +
                                (dir / "s.json").string() + "' --rate 4e6");
    ASSERT_EQ(old.exit_code, 0) << old.err;
    EXPECT_EQ(old.err, Warning("--rate", "plan", "--throughput"));
  }
  if (Built("calibrate")) {
    // Wired as aliases: given together with the new spelling they are refused before any run.
    ExpectUsageError("calibrate",
                     "--scene '" + kScene + "' --out x.json --throughput 1e6 --rate 1e6",
                     "give only --throughput");
    ExpectUsageError("calibrate", "--scene '" + kScene + "' --out x.json --work-dir w --work w",
                     "give only --work-dir");
  }
}

// Human-readable output prints angles as "θ_D = −15°" (never "theta_D=-15.000000" or "-0").
TEST(CliGrammar, FitReportLabelsFlowTypesByTheirAngle) {
  if (!Built("fit")) GTEST_SKIP() << "this build has no lode fit";
  const fs::path dir = FreshDir("labels");
  const std::string csv = (dir / "d.csv").string();
  ASSERT_EQ(RunCommand(LodeCommand() + " synthetic-dataset --out '" + csv + "'").exit_code, 0);
  const auto r =
      RunCommand(LodeCommand() + " fit --data '" + csv + "' --models ww --allow-warnings --out '" +
                 (dir / "m.json").string() + "' --report '" + (dir / "r.md").string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const std::string& text : {r.out, ReadTextFile(dir / "r.md")}) {
    EXPECT_NE(text.find("θ_D = \u221215°"), std::string::npos) << text;
    EXPECT_NE(text.find("θ_D = 0°"), std::string::npos) << text;
    EXPECT_NE(text.find("θ_D = 30°"), std::string::npos) << text;
    EXPECT_NE(text.find("simple shear"), std::string::npos) << text;
    EXPECT_EQ(text.find("theta_D=-15.000000"), std::string::npos) << text;
    EXPECT_EQ(text.find("θ_D = -0"), std::string::npos) << text;
    EXPECT_EQ(text.find("θ_D = \u22120°"), std::string::npos) << text;
  }
}

// A deprecated spelling of a list flag takes the whole list.
TEST(CliGrammar, DeprecatedListSpellingsOfSyntheticDatasetWorkAndWarn) {
  if (!Built("synthetic-dataset")) GTEST_SKIP() << "synthetic-dataset not built";
  const fs::path dir = FreshDir("synthetic_alias");
  const std::string lists = " --mu-s 0.1,0.3 --relative-stderr 0.01";
  const auto now =
      RunCommand(LodeCommand() + " synthetic-dataset --out '" + (dir / "a.csv").string() + "'" +
                 lists + " --inertial-number 0.01,0.1 --theta-deg=-30,0,30");
  ASSERT_EQ(now.exit_code, 0) << now.err;
  EXPECT_EQ(now.err.find("warning"), std::string::npos) << now.err;  // its summary only
  const auto old =
      RunCommand(LodeCommand() + " synthetic-dataset --out '" + (dir / "b.csv").string() + "'" +
                 lists + " --inertial-numbers 0.01,0.1 --lode-angles=-30,0,30");
  ASSERT_EQ(old.exit_code, 0) << old.err;
  EXPECT_EQ(old.err.rfind(Warning("--inertial-numbers", "synthetic-dataset", "--inertial-number") +
                              Warning("--lode-angles", "synthetic-dataset", "--theta-deg"),
                          0),
            0u)
      << old.err;
  // 2 mu_s x 2 I x (3 theta_D + simple shear) rows, the same in both; only the sidecars'
  // commands differ.
  const std::string a = ReadTextFile(dir / "a.csv"), b = ReadTextFile(dir / "b.csv");
  EXPECT_EQ(CountLines(a), 1 + 2 * 2 * 4);
  EXPECT_EQ(a, b);
  ExpectUsageError("synthetic-dataset", "--out x.csv --theta-deg=0 --lode-angles=0",
                   "give only --theta-deg");
}

}  // namespace
