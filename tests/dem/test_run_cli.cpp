// `lode dem run` as a subprocess: exit code 2 naming the option for invalid input; a run
// killed with SIGKILL and resumed writes the same record as an uninterrupted one.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#ifndef LODE_EXECUTABLE
#error "LODE_EXECUTABLE must be defined"
#endif

namespace {

namespace fs = std::filesystem;

// One folder per test: ctest runs the tests of this file in parallel, and a shared folder let
// one test read another's stderr.txt.
std::string TempDir() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const auto dir = fs::path(LODE_TEST_BINARY_DIR) / "run_cli_tmp" / (info ? info->name() : "none");
  fs::create_directories(dir);
  return dir.string();
}

struct Child {
  pid_t pid = -1;
  std::string err_path;
};

// Starts `lode args...` with stderr to a file.
Child Start(const std::vector<std::string>& args, const std::string& err_path) {
  std::vector<char*> argv;
  std::string exe = LODE_EXECUTABLE;
  argv.push_back(exe.data());
  std::vector<std::string> copy = args;
  for (auto& a : copy) argv.push_back(a.data());
  argv.push_back(nullptr);
  const pid_t pid = fork();
  if (pid == 0) {
    const int fd = ::open(err_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd >= 0) {
      ::dup2(fd, 2);
      ::dup2(fd, 1);
    }
    ::execv(exe.c_str(), argv.data());
    std::_Exit(127);
  }
  return {pid, err_path};
}

int Wait(const Child& c) {
  int status = 0;
  ::waitpid(c.pid, &status, 0);
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  return 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
}

std::string Slurp(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

std::pair<int, std::string> RunLode(const std::vector<std::string>& args) {
  const std::string err = TempDir() + "/stderr.txt";
  const int code = Wait(Start(args, err));
  return {code, Slurp(err)};
}

TEST(DemRunCli, InvalidOptionsExitTwoNamingTheOption) {
  const std::string out = TempDir() + "/bad.json";
  const std::vector<std::string> base = {"dem",    "run", "--inertial-number", "0.1",
                                         "--mu-s", "0.1", "--fidelity",        "smoke",
                                         "--out",  out};
  struct Case {
    std::vector<std::string> extra;
    std::string name;
  };
  const std::vector<Case> cases = {
      {{"--flow", "lode", "--theta-deg", "45"}, "--theta-deg"},
      {{"--flow", "lode"}, "--theta-deg"},
      {{"--flow", "sideways"}, "--flow"},
      {{"--particles", "3"}, "--particles"},
      {{"--fidelity", "heroic"}, "--fidelity"},
      {{"--window-end", "0.1"}, "--window-end"},
      {{"--dt", "-1"}, "--dt"},
      {{"--contact-velocity", "sideways"}, "--contact-velocity"},
      {{"--checkpoint-every", "-5"}, "--checkpoint-every"},
      {{"--no-such-option", "1"}, "--no-such-option"},
      {{"--flow", "txc", "--theta-deg", "10"}, "--theta-deg"},
  };
  for (const auto& c : cases) {
    std::vector<std::string> args = base;
    args.insert(args.end(), c.extra.begin(), c.extra.end());
    const auto [code, err] = RunLode(args);
    EXPECT_EQ(code, 2) << c.name << ": " << err;
    EXPECT_NE(err.find(c.name), std::string::npos) << err;
  }
  // A required option missing.
  const auto [code, err] = RunLode({"dem", "run", "--mu-s", "0.1", "--out", out});
  EXPECT_EQ(code, 2);
  EXPECT_NE(err.find("--inertial-number"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(out));
}

nlohmann::json Physics(const std::string& path) {
  nlohmann::json j = nlohmann::json::parse(Slurp(path));
  // Wall-clock and invocation fields legitimately differ between runs.
  for (const char* k : {"wall_seconds", "particle_steps_per_second", "command", "resumed"}) {
    j.erase(k);
  }
  return j;
}

// Runs `common` once uninterrupted and once with checkpoints, killed with SIGKILL after its
// second checkpoint and resumed; the records (and time series) must be the same.
void ExpectKilledAndResumedRunGivesTheSameRecord(const std::vector<std::string>& common,
                                                 const std::string& name) {
  const std::string dir = TempDir();
  // Uninterrupted reference.
  const std::string ref = dir + "/" + name + "_ref.json";
  fs::remove(ref);
  {
    std::vector<std::string> a = common;
    a.insert(a.end(), {"--out", ref});
    const auto [code, err] = RunLode(a);
    ASSERT_EQ(code, 0) << err;
  }
  // Same run with checkpoints, killed with SIGKILL after its second checkpoint.
  const std::string out = dir + "/" + name + "_killed.json";
  const std::string ckpt = out + ".ckpt";
  fs::remove(out);
  fs::remove(ckpt);
  std::vector<std::string> b = common;
  b.insert(b.end(), {"--checkpoint-every", "1500", "--resume", "--out", out});
  const Child child = Start(b, dir + "/" + name + "_killed_stderr.txt");
  fs::file_time_type first{};
  bool killed = false;
  for (int i = 0; i < 6000; ++i) {  // ≤ 60 s
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    if (fs::exists(ckpt)) {
      std::error_code ec;
      const auto t = fs::last_write_time(ckpt, ec);
      if (ec) continue;
      if (first == fs::file_time_type{}) {
        first = t;
      } else if (t != first) {
        ::kill(child.pid, SIGKILL);
        killed = true;
        break;
      }
    }
    int status = 0;
    if (::waitpid(child.pid, &status, WNOHANG) == child.pid) break;  // finished too early
  }
  ASSERT_TRUE(killed) << "the run ended before it could be killed";
  EXPECT_EQ(Wait(child), 128 + SIGKILL);
  EXPECT_FALSE(fs::exists(out));
  ASSERT_TRUE(fs::exists(ckpt));
  const auto [code, err] = RunLode(b);
  ASSERT_EQ(code, 0) << err;
  const nlohmann::json resumed_full = nlohmann::json::parse(Slurp(out));
  EXPECT_TRUE(resumed_full.at("resumed").get<bool>());
  nlohmann::json resumed = Physics(out), reference = Physics(ref);
  // The series file names differ with the record names; their contents must not (but for the
  // command in the header line).
  EXPECT_EQ(resumed.at("time_series"), name + "_killed.series.csv");
  resumed.erase("time_series");
  reference.erase("time_series");
  EXPECT_EQ(resumed, reference);  // bit-identical numbers (same thread count)
  auto body = [](const std::string& text) { return text.substr(text.find('\n')); };
  EXPECT_EQ(body(Slurp(dir + "/" + name + "_killed.series.csv")),
            body(Slurp(dir + "/" + name + "_ref.series.csv")));
  EXPECT_FALSE(fs::exists(ckpt));  // removed after success
}

TEST(DemRunCli, KilledAndResumedRunGivesTheSameRecord) {
  ExpectKilledAndResumedRunGivesTheSameRecord(
      {"dem", "run", "--flow", "txe", "--inertial-number", "0.1", "--mu-s", "0.2", "--fidelity",
       "smoke", "--window-end", "0.6", "--seed", "9", "--quiet"},
      "fixed");
}

TEST(DemRunCli, KilledAndResumedTargetedRunGivesTheSameRecord) {
  ExpectKilledAndResumedRunGivesTheSameRecord(
      {"dem", "run", "--flow", "txc", "--inertial-number", "0.1", "--mu-s", "0.2", "--fidelity",
       "smoke", "--window-end", "0.6", "--target-error-mu", "0.003", "--max-strain", "0.9",
       "--seed", "9", "--quiet"},
      "targeted");
}

// The same with the window from the floor (the targeted and reference presets' rule).
TEST(DemRunCli, KilledAndResumedFloorWindowRunGivesTheSameRecord) {
  ExpectKilledAndResumedRunGivesTheSameRecord({"dem",
                                               "run",
                                               "--flow",
                                               "txe",
                                               "--inertial-number",
                                               "0.1",
                                               "--mu-s",
                                               "0.2",
                                               "--fidelity",
                                               "smoke",
                                               "--window-end",
                                               "0.6",
                                               "--target-error-mu",
                                               "0.003",
                                               "--max-strain",
                                               "0.9",
                                               "--detect-start",
                                               "false",
                                               "--seed",
                                               "9",
                                               "--quiet"},
                                              "floor");
}

nlohmann::json RunRecord(const std::vector<std::string>& extra, const std::string& out) {
  std::vector<std::string> a = {"dem",   "run",     "--mu-s", "0.1", "--fidelity",
                                "smoke", "--quiet", "--out",  out};
  a.insert(a.end(), extra.begin(), extra.end());
  if (std::find(a.begin(), a.end(), "--inertial-number") == a.end()) {
    a.insert(a.end(), {"--inertial-number", "0.1"});
  }
  fs::remove(out);
  const auto [code, err] = RunLode(a);
  EXPECT_EQ(code, 0) << err;
  return code == 0 ? nlohmann::json::parse(Slurp(out)) : nlohmann::json();
}

TEST(DemRunCli, RecordCarriesDetectionAndItsTimeSeries) {
  const std::string out = TempDir() + "/fixed_series.json";
  const nlohmann::json j = RunRecord({}, out);
  ASSERT_TRUE(j.is_object());
  EXPECT_EQ(j.at("averaging"), "fixed-window");
  EXPECT_EQ(j.at("stop_reason"), "window-end");
  EXPECT_EQ(j.at("steady_state_method"), "chodera2016-geyer");
  const double eq_end = j.at("equilibration_end_strain").get<double>();
  EXPECT_GE(j.at("window_start_detected").get<double>(), eq_end);  // the protocol floor
  EXPECT_GE(j.at("statistical_inefficiency").get<double>(), 1.0);
  EXPECT_GT(j.at("effective_samples").get<double>(), 1.0);
  ASSERT_EQ(j.at("time_series"), "fixed_series.series.csv");
  const std::string csv = Slurp(TempDir() + "/fixed_series.series.csv");
  ASSERT_EQ(csv.rfind("# lode dem run time series", 0), 0u);
  // One row per sample (smoke is below the row limit): every step/sample_interval.
  std::size_t lines = 0;
  for (char ch : csv) lines += ch == '\n';
  const long steps = j.at("steps").get<long>();
  EXPECT_EQ(static_cast<long>(lines) - 2, steps / 10);
  // The last row's μ is a plausible value (0 < μ < 1).
  const std::string last = csv.substr(csv.rfind('\n', csv.size() - 2) + 1);
  std::istringstream row(last);
  std::string cell;
  std::vector<double> cells;
  while (std::getline(row, cell, ',')) cells.push_back(std::stod(cell));
  ASSERT_EQ(cells.size(), 15u);
  EXPECT_EQ(static_cast<long>(cells[0]), steps / 10 * 10);  // the last sample
  EXPECT_GT(cells[3], 0.0);
  EXPECT_LT(cells[3], 1.0);
}

TEST(DemRunCli, TargetedRunStopsWhenTheTargetIsMetOrAtTheCap) {
  // A loose target is met early, after the minimum window (window end 0.6).
  const nlohmann::json met =
      RunRecord({"--window-end", "0.6", "--target-error-mu", "0.05", "--max-strain", "3"},
                TempDir() + "/target_met.json");
  ASSERT_TRUE(met.is_object());
  EXPECT_EQ(met.at("averaging"), "detected-window");
  EXPECT_EQ(met.at("stop_reason"), "targets-met");
  EXPECT_LE(met.at("mu_relative_error").get<double>(), 0.05);
  EXPECT_LT(met.at("strain_window")[1].get<double>(), 3.0);
  EXPECT_GE(met.at("strain_window")[1].get<double>(), 0.6);
  EXPECT_GE(met.at("effective_samples").get<double>(), 20.0);
  EXPECT_DOUBLE_EQ(met.at("strain_window")[0].get<double>(),
                   met.at("window_start_detected").get<double>());
  // An unreachable target runs to the cap.
  const nlohmann::json capped =
      RunRecord({"--window-end", "0.6", "--target-error-mu", "0.0001", "--max-strain", "0.8"},
                TempDir() + "/target_capped.json");
  ASSERT_TRUE(capped.is_object());
  EXPECT_EQ(capped.at("stop_reason"), "max-strain");
  EXPECT_GT(capped.at("mu_relative_error").get<double>(), 0.0001);
  EXPECT_NEAR(capped.at("strain_window")[1].get<double>(), 0.8, 1e-3);
  EXPECT_EQ(capped.at("fidelity_knobs").at("max_strain"), 0.8);
  // A target without a cap is refused.
  const auto [code, err] =
      RunLode({"dem", "run", "--inertial-number", "0.1", "--mu-s", "0.1", "--fidelity", "smoke",
               "--target-error-mu", "0.01", "--out", TempDir() + "/nocap.json"});
  EXPECT_EQ(code, 2);
  EXPECT_NE(err.find("--max-strain"), std::string::npos) << err;
}

// --detect-start false: the window starts at the protocol's floor (here --window-start 0.5,
// after smoke's phase 2 to 0.3, where the detection starts looking), not at the detected start,
// which is still reported. The record's μ is that of the mean stress of the series rows from
// the floor on.
TEST(DemRunCli, TargetedRunCanAverageFromTheFloorInsteadOfTheDetectedStart) {
  const std::string out = TempDir() + "/floor.json";
  const nlohmann::json j =
      RunRecord({"--window-start", "0.5", "--window-end", "0.8", "--target-error-mu", "0.05",
                 "--max-strain", "2", "--detect-start", "false"},
                out);
  ASSERT_TRUE(j.is_object());
  EXPECT_EQ(j.at("averaging"), "floor-window");
  EXPECT_EQ(j.at("fidelity_knobs").at("detect_start"), false);
  const double start = j.at("strain_window")[0].get<double>();
  EXPECT_GE(start, 0.5);
  EXPECT_LT(start, 0.502);  // within a few series rows (0.0006 apart) of the floor
  EXPECT_GE(j.at("window_start_detected").get<double>(),
            j.at("equilibration_end_strain").get<double>());
  EXPECT_TRUE(j.at("mu_detected").is_number());
  // μ from the series rows at or after the window's start.
  std::istringstream csv(Slurp(TempDir() + "/floor.series.csv"));
  std::string line;
  double s[6] = {0, 0, 0, 0, 0, 0};
  int n = 0;
  while (std::getline(csv, line)) {
    if (line.empty() || line[0] == '#' || line[0] == 's') continue;
    std::vector<double> c;
    std::istringstream row(line);
    std::string cell;
    while (std::getline(row, cell, ',')) c.push_back(std::stod(cell));
    if (c[1] < start - 1e-6) continue;  // the CSV holds 10 significant digits
    for (int k = 0; k < 6; ++k) s[k] += c[9 + k];
    ++n;
  }
  ASSERT_GT(n, 4);
  for (double& v : s) v /= n;
  const double p = -(s[0] + s[1] + s[2]) / 3.0;
  const double d0 = s[0] + p, d1 = s[1] + p, d2 = s[2] + p;
  const double j2 = 0.5 * (d0 * d0 + d1 * d1 + d2 * d2) + s[3] * s[3] + s[4] * s[4] + s[5] * s[5];
  EXPECT_NEAR(j.at("mu").get<double>(), std::sqrt(j2) / p, 1e-7);
}

TEST(DemRunCli, ContinuedRunGivesTheSameMuAsAFreshOne) {
  const std::string dir = TempDir();
  const std::string state = dir + "/first.state";
  fs::remove(state);
  // A first run at I = 0.2 writes its final state; the continuation runs at I = 0.1.
  const nlohmann::json first =
      RunRecord({"--inertial-number", "0.2", "--write-state", state}, dir + "/first.json");
  ASSERT_TRUE(fs::exists(state));
  const nlohmann::json fresh = RunRecord({"--seed", "3"}, dir + "/fresh.json");
  const nlohmann::json continued = RunRecord({"--from-state", state}, dir + "/continued.json");
  ASSERT_TRUE(fresh.is_object() && continued.is_object() && first.is_object());
  EXPECT_EQ(continued.at("continued_from"), state);
  EXPECT_GT(continued.at("origin_step").get<long>(), 0);
  EXPECT_EQ(continued.at("particles"), fresh.at("particles"));
  const double mu_f = fresh.at("mu").get<double>(), se_f = fresh.at("mu_stderr").get<double>();
  const double mu_c = continued.at("mu").get<double>(),
               se_c = continued.at("mu_stderr").get<double>();
  EXPECT_GT(se_c, 0.0);
  EXPECT_LT(std::abs(mu_c - mu_f), 3.0 * std::hypot(se_f, se_c)) << mu_c << " vs " << mu_f;
  // The continuation's strain counts from its own start.
  EXPECT_NEAR(continued.at("strain_window")[1].get<double>(),
              fresh.at("strain_window")[1].get<double>(), 1e-3);
  // A state of another flow kind is refused.
  const auto [code, err] = RunLode({"dem", "run", "--flow", "txc", "--inertial-number", "0.1",
                                    "--mu-s", "0.1", "--fidelity", "smoke", "--from-state", state,
                                    "--quiet", "--out", dir + "/wrong.json"});
  EXPECT_NE(code, 0);
  EXPECT_NE(err.find("flow kind"), std::string::npos) << err;
}

}  // namespace
