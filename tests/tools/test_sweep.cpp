// `lode sweep`: the grid, the cost model of --dry-run, the scheduler, failure records, resume
// after SIGKILL, shards + merge, MPI, and a real `smoke` sweep through `lode dem run`.
//
// The scheduler tests run the points with this test executable as a stand-in for
// `lode dem run --options FILE.json` (hidden option `--runner`, env LODE_SWEEP_FAKE=1): it
// reads the RunOptions JSON the sweep wrote and writes a run record
// with a stress tensor that is consistent with its mu, P and Lode angle, can be slow (chunks
// with a checkpoint after each), can fail on request, and logs every start and finish, so that
// the tests can see what was (re)computed. The real end-to-end test uses the real command.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "run_command.hpp"

namespace fs = std::filesystem;

namespace {

// ---------------------------------------------------------------------------------------------
// The fake `lode dem run`.
std::vector<std::string> OwnArguments() {
  std::ifstream in("/proc/self/cmdline", std::ios::binary);
  std::vector<std::string> args;
  std::string a;
  while (std::getline(in, a, '\0')) args.push_back(a);
  return args;
}

void WriteAtomically(const fs::path& p, const std::string& text) {
  const fs::path tmp = p.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary);
    out << text;
  }
  fs::rename(tmp, p);
}

[[noreturn]] void FakeDemRun() {
  const auto args = OwnArguments();
  std::map<std::string, std::string> opt;
  for (std::size_t k = 1; k + 1 < args.size(); ++k) {
    if (args[k].rfind("--", 0) == 0 && args[k + 1].rfind("--", 0) != 0) opt[args[k]] = args[k + 1];
  }
  const auto env_int = [](const char* name, int fallback) {
    const char* v = std::getenv(name);
    return v ? std::atoi(v) : fallback;
  };
  // The run options come as RunOptions JSON (`lode dem run --options FILE`).
  std::ifstream options_file(opt["--options"]);
  const nlohmann::json o = nlohmann::json::parse(options_file);
  const bool ss = o.at("flow").at("kind") == "simple-shear";
  const double theta = o.at("flow").at("theta_deg").get<double>();
  const double inertial = o.at("inertial_number").get<double>();
  const double mu_s = o.at("mu_s").get<double>();
  const std::string who = o.at("flow").dump() + "/" + o.at("inertial_number").dump() + "/" +
                          o.at("mu_s").dump() + "/" + o.at("seed").dump();
  const char* log_path = std::getenv("LODE_FAKE_LOG");
  auto log = [&](const std::string& line) {
    if (!log_path) return;
    std::ofstream l(log_path, std::ios::app);
    l << who << ' ' << line << '\n';
  };
  const int chunks = env_int("LODE_FAKE_CHUNKS", 1);
  const int chunk_ms = env_int("LODE_FAKE_CHUNK_MS", 0);
  const fs::path ckpt = o.at("checkpoint_path").get<std::string>();
  int start = 0;
  if (fs::exists(ckpt)) {
    std::ifstream c(ckpt);
    c >> start;
  }
  log("start " + std::to_string(start) + " pid " + std::to_string(::getpid()));
  if (const char* f = std::getenv("LODE_FAKE_FAIL_THETA"); f && !ss && std::stod(f) == theta) {
    std::fprintf(stderr, "lode: error: blow-up at step 42: overlap beyond bound (fake)\n");
    std::_Exit(1);
  }
  for (int k = start; k < chunks; ++k) {
    std::this_thread::sleep_for(std::chrono::milliseconds(chunk_ms));
    WriteAtomically(ckpt, std::to_string(k + 1));
  }
  // A stress with mu, P and theta_sigma exactly consistent (docs/conventions.md §2).
  const double pt = 1e-4;
  const double p = pt * (1.0 + 0.5 * inertial);
  const double mu = 0.25 + 0.5 * mu_s + 0.3 * inertial - 0.001 * theta;
  const double th_sigma = ss ? -3.0 : 0.9 * theta;
  const double th = th_sigma * M_PI / 180.0;
  const double q = 2.0 / std::sqrt(3.0) * mu * p;
  const double s1 = q * std::cos(th - M_PI / 6), s2 = -q * std::sin(th),
               s3 = -q * std::cos(th + M_PI / 6);
  nlohmann::json r = {{"flow", ss ? "simple-shear" : "lode"},
                      {"mu_s", mu_s},
                      {"inertial_number_target", inertial},
                      {"strain_rate", inertial * std::sqrt(pt)},
                      {"target_pressure", pt},
                      {"lode_angle_rate_deg", theta},
                      {"seed", o.at("seed")},
                      {"fidelity", o.at("fidelity").at("name")},
                      {"mu", mu},
                      {"mu_stderr", 0.01},
                      {"pressure", p},
                      {"pressure_stderr", 1e-6},
                      {"inertial_number", inertial * std::sqrt(pt / p)},
                      {"lode_angle_stress_deg", th_sigma},
                      {"lode_angle_stress_stderr_deg", 0.5},
                      {"misalignment_deg", 0.1},
                      {"volume_fraction", 0.58},
                      {"coordination", 4.5},
                      {"stress", {-p + s1, 0, 0, 0, -p + s2, 0, 0, 0, -p + s3}},
                      {"stress_stderr", {1e-6, 1e-7, 1e-7, 1e-7, 1e-6, 1e-7, 1e-7, 1e-7, 1e-6}},
                      {"particles", 200},
                      {"steps", 1000 * chunks},
                      {"strain_window", {0.3, 0.8}},
                      {"wall_seconds", 1e-3 * chunk_ms * (chunks - start)},
                      {"particle_steps_per_second", 1e6},
                      {"version", "fake"},
                      {"command", "fake dem run"},
                      {"cell", {{"min_width_ratio", 0.8}, {"reductions", 3}}}};
  if (ss) r["inertial_number_gamma"] = 2.0 * r["inertial_number"].get<double>();
  WriteAtomically(opt["--out"], r.dump(2));
  log("finish");
  std::_Exit(0);
}

// Before gtest's main: act as the runner when the sweep started us as one.
[[maybe_unused]] const bool kIsFakeRunner = [] {
  const char* fake = std::getenv("LODE_SWEEP_FAKE");
  if (fake && std::string(fake) == "1") {
    const auto args = OwnArguments();
    if (args.size() > 2 && args[1] == "dem" && args[2] == "run") FakeDemRun();
  }
  return false;
}();

// ---------------------------------------------------------------------------------------------
using lode::testing::LodeCommand;
using lode::testing::ReadTextFile;
using lode::testing::RunCommand;

std::string SelfPath() {
  return fs::read_symlink("/proc/self/exe").string();
}

fs::path FreshDir(const std::string& name) {
  const fs::path d = fs::path(LODE_TEST_BINARY_DIR) / "sweep_tests" / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// Pins every cost knob so that the expected step counts do not depend on the presets.
constexpr const char* kPinnedOverrides =
    R"("overrides": {"particles": 100, "target-pressure": 1e-4, "dt": 0.02,
                     "equilibration-strain": 0.5, "equilibration-time": 0,
                     "window-start": 1, "window-end": 3})";

fs::path WriteConfig(const fs::path& dir, const std::string& body) {
  const fs::path p = dir / "sweep.json";
  std::ofstream(p) << body;
  return p;
}

std::string FakeEnv(const fs::path& dir, int chunks = 1, int chunk_ms = 0) {
  return "LODE_SWEEP_FAKE=1 LODE_FAKE_LOG='" + (dir / "runs.log").string() +
         "' LODE_FAKE_CHUNKS=" + std::to_string(chunks) +
         " LODE_FAKE_CHUNK_MS=" + std::to_string(chunk_ms) + " ";
}

std::string SweepCmd(const fs::path& config, const fs::path& out, const std::string& extra = "") {
  return LodeCommand() + " sweep --config '" + config.string() + "' --out '" + out.string() +
         "' --runner '" + SelfPath() + "' --progress-interval 0.5 " + extra;
}

// Minimal RFC 4180 reader for comparing datasets.
std::vector<std::map<std::string, std::string>> ReadCsv(const fs::path& p) {
  const std::string text = ReadTextFile(p);
  std::vector<std::vector<std::string>> records(1);
  std::string field;
  bool quoted = false;
  for (std::size_t k = 0; k < text.size(); ++k) {
    const char c = text[k];
    if (quoted) {
      if (c == '"' && k + 1 < text.size() && text[k + 1] == '"') {
        field += '"';
        ++k;
      } else if (c == '"') {
        quoted = false;
      } else {
        field += c;
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      records.back().push_back(field);
      field.clear();
    } else if (c == '\n') {
      records.back().push_back(field);
      field.clear();
      records.emplace_back();
    } else {
      field += c;
    }
  }
  if (records.back().empty()) records.pop_back();
  std::vector<std::map<std::string, std::string>> rows;
  for (std::size_t r = 1; r < records.size(); ++r) {
    std::map<std::string, std::string> row;
    for (std::size_t c = 0; c < records[0].size() && c < records[r].size(); ++c) {
      row[records[0][c]] = records[r][c];
    }
    rows.push_back(row);
  }
  return rows;
}

// Rows equal in every column except the timing ones.
void ExpectSameDataset(const fs::path& a, const fs::path& b) {
  const auto ra = ReadCsv(a), rb = ReadCsv(b);
  ASSERT_EQ(ra.size(), rb.size());
  const std::set<std::string> timing = {"wall_seconds", "particle_steps_per_second"};
  for (std::size_t k = 0; k < ra.size(); ++k) {
    for (const auto& [col, v] : ra[k]) {
      if (timing.count(col)) continue;
      ASSERT_TRUE(rb[k].count(col)) << col;
      EXPECT_EQ(v, rb[k].at(col)) << "row " << k << " column " << col;
    }
  }
}

std::map<std::string, std::string> StatusOf(const fs::path& dataset, const fs::path& config) {
  const auto r = RunCommand(LodeCommand() + " sweep status '" + dataset.string() + "' --config '" +
                            config.string() + "'");
  std::map<std::string, std::string> s;
  s["exit"] = std::to_string(r.exit_code);
  s["err"] = r.err;
  std::istringstream in(r.out);
  std::string key, value;
  while (in >> key && std::getline(in, value)) {
    if (!s.count(key)) s[key] = value.substr(value.find_first_not_of(' '));
  }
  return s;
}

int CountLinesWith(const std::string& text, const std::string& needle) {
  int n = 0;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) n += line.find(needle) != std::string::npos;
  return n;
}

constexpr const char* kSixPoints = R"({"mu_s": [0.1], "inertial_number": [0.01, 0.1],
  "flows": ["txc", "pure-shear", "simple-shear"], "fidelity": "smoke", )";

TEST(Sweep, DryRunPrintsEveryPointWithItsCostAndTheTotal) {
  const auto dir = FreshDir("dry_run");
  const auto cfg =
      WriteConfig(dir, std::string(R"({"mu_s": [0, 0.3], "inertial_number": [0.01, 0.1],
    "flows": {"theta_deg": [-30, 0, 30], "simple_shear": true}, "fidelity": "quick", )") +
                           kPinnedOverrides + "}");
  const auto r = RunCommand(
      LodeCommand() + " sweep --dry-run --throughput 1e6 --jobs 2 --config '" + cfg.string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // 2 mu_s x 2 I x 4 flows.
  EXPECT_EQ(CountLinesWith(r.out, "mu0"), 16) << r.out;
  // Steps = window end / (I sqrt(P_T) dt): I = 0.1 -> 3 / (1e-3 * 0.02) = 150000, x 100
  // particles = 1.5e7 particle-steps = 15 s at 1e6/s. I = 0.01: 1.5e8, 2m30s.
  EXPECT_NE(r.out.find("mu0_I0.1_ss_s1"), std::string::npos);
  EXPECT_EQ(CountLinesWith(r.out, " 1.5e+05 "), 8) << r.out;
  EXPECT_EQ(CountLinesWith(r.out, " 1.5e+07 15s"), 8) << r.out;
  EXPECT_EQ(CountLinesWith(r.out, " 1.5e+08 2m30s"), 8) << r.out;
  // Total 8 x (1.5e7 + 1.5e8) = 1.32e9 p-steps = 22 min of run time, 11 min on 2 jobs.
  EXPECT_NE(r.out.find("1.32e+09 particle-steps, 22m00s of run time"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("wall ~11m00s with --jobs 2"), std::string::npos) << r.out;
}

TEST(Sweep, BadConfigIsAOneLineUsageError) {
  const auto dir = FreshDir("bad_config");
  const auto cfg = WriteConfig(dir, R"({"mu_s": [0.1], "inertial_number": [0.1],
    "flows": ["txc"], "fidelty": "smoke"})");
  const auto r = RunCommand(LodeCommand() + " sweep --dry-run --config '" + cfg.string() + "'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("unknown key \"fidelty\""), std::string::npos) << r.err;
  EXPECT_EQ(CountLinesWith(r.err, "lode"), 1) << r.err;
  const auto cfg2 = WriteConfig(dir, R"({"mu_s": [0.1], "inertial_number": [0.1],
    "flows": ["txc"], "fidelity": "no-such-preset"})");
  const auto r2 = RunCommand(LodeCommand() + " sweep --dry-run --config '" + cfg2.string() + "'");
  EXPECT_EQ(r2.exit_code, 2);
  EXPECT_NE(r2.err.find("unknown fidelity preset"), std::string::npos) << r2.err;
}

TEST(Sweep, RunsEveryPointOnceIntoAValidSortedDataset) {
  const auto dir = FreshDir("run_all");
  const auto cfg = WriteConfig(dir, std::string(kSixPoints) + R"("seeds": [7]})");
  const auto out = dir / "d.csv";
  const auto r = RunCommand(FakeEnv(dir) + SweepCmd(cfg, out, "--jobs 2"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto st = StatusOf(out, cfg);
  EXPECT_EQ(st["exit"], "0") << st["err"];
  EXPECT_EQ(st["rows"], "6");
  EXPECT_EQ(st["failed"], "0");
  EXPECT_EQ(st["pending"], "0");
  const std::string runs = ReadTextFile(dir / "runs.log");
  EXPECT_EQ(CountLinesWith(runs, " start 0"), 6) << runs;
  EXPECT_EQ(CountLinesWith(runs, " finish"), 6) << runs;
  // Canonical order: I ascending, then TXC, pure shear, simple shear.
  const auto rows = ReadCsv(out);
  ASSERT_EQ(rows.size(), 6u);
  EXPECT_EQ(rows[0].at("point_id"), "mu0.1_I0.01_lode-30_s7");
  EXPECT_EQ(rows[2].at("flow"), "simple-shear");
  EXPECT_EQ(rows[5].at("point_id"), "mu0.1_I0.1_ss_s7");
  // Nested record scalars become extra columns.
  EXPECT_EQ(rows[0].at("cell_reductions"), "3");
  const auto sidecar = nlohmann::json::parse(ReadTextFile(dir / "d.json"));
  EXPECT_EQ(sidecar.at("fidelity"), "smoke");
  EXPECT_NE(sidecar.at("command").get<std::string>().find("lode sweep"), std::string::npos);
  // A second run without --resume refuses to touch the dataset; with --resume it has nothing
  // to do and computes nothing.
  EXPECT_EQ(RunCommand(FakeEnv(dir) + SweepCmd(cfg, out)).exit_code, 2);
  const auto again = RunCommand(FakeEnv(dir) + SweepCmd(cfg, out, "--resume"));
  EXPECT_EQ(again.exit_code, 0) << again.err;
  EXPECT_EQ(CountLinesWith(ReadTextFile(dir / "runs.log"), " start"), 6);
}

// With one job, the points start in the queue order: the default starts the costliest
// (I = 0.01) first, cheapest-first the I = 0.1 points; an unknown order is a usage error.
TEST(Sweep, QueueOrderDecidesWhichPointsStartFirst) {
  const auto first_started = [](const fs::path& dir, const std::string& extra) {
    const auto cfg = WriteConfig(dir, std::string(kSixPoints) + R"("seeds": [3]})");
    const auto r = RunCommand(FakeEnv(dir) + SweepCmd(cfg, dir / "d.csv", "--jobs 1 " + extra));
    EXPECT_EQ(r.exit_code, 0) << r.err;
    std::istringstream runs(ReadTextFile(dir / "runs.log"));
    std::vector<std::string> started;
    for (std::string line; std::getline(runs, line);) {
      if (line.find(" start 0") != std::string::npos) started.push_back(line);
    }
    EXPECT_EQ(started.size(), 6u);
    return started;
  };
  const auto longest = first_started(FreshDir("order_default"), "");
  const auto cheapest = first_started(FreshDir("order_cheapest"), "--order cheapest-first");
  ASSERT_EQ(longest.size(), 6u);
  ASSERT_EQ(cheapest.size(), 6u);
  for (int k = 0; k < 3; ++k) {
    EXPECT_NE(longest[k].find("/0.01/"), std::string::npos) << longest[k];
    EXPECT_NE(cheapest[k].find("/0.1/"), std::string::npos) << cheapest[k];
  }
  const auto dir = FreshDir("order_bad");
  const auto cfg = WriteConfig(dir, std::string(kSixPoints) + R"("seeds": [3]})");
  const auto bad = RunCommand(FakeEnv(dir) + SweepCmd(cfg, dir / "d.csv", "--order random"));
  EXPECT_EQ(bad.exit_code, 2) << bad.err;
}

TEST(Sweep, AFailedPointIsRecordedAndTheSweepGoesOn) {
  const auto dir = FreshDir("failed");
  const auto cfg = WriteConfig(dir, std::string(kSixPoints) + R"("seeds": [1]})");
  const auto out = dir / "d.csv";
  const auto r =
      RunCommand("LODE_FAKE_FAIL_THETA=-30 " + FakeEnv(dir) + SweepCmd(cfg, out, "--jobs 2"));
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("2 point(s) failed"), std::string::npos) << r.err;
  auto st = StatusOf(out, cfg);
  EXPECT_EQ(st["exit"], "0") << st["err"];
  EXPECT_EQ(st["rows"], "4");
  EXPECT_EQ(st["failed"], "2");
  EXPECT_EQ(st["pending"], "2");
  const std::string csv = ReadTextFile(out);
  EXPECT_NE(csv.find("blow-up at step 42"), std::string::npos) << csv;
  // --resume retries the failed points only; the failed rows are replaced.
  const auto r2 = RunCommand(FakeEnv(dir) + SweepCmd(cfg, out, "--resume"));
  EXPECT_EQ(r2.exit_code, 0) << r2.err;
  st = StatusOf(out, cfg);
  EXPECT_EQ(st["rows"], "6");
  EXPECT_EQ(st["failed"], "0");
  EXPECT_EQ(CountLinesWith(ReadTextFile(dir / "runs.log"), " finish"), 6);
}

// Starts a command in the background (exec'ed by sh, so the pid is the command's own).
pid_t StartBackground(const std::string& command, const fs::path& err) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    const std::string full = "exec env " + command + " 2>'" + err.string() + "' >/dev/null";
    ::execl("/bin/sh", "sh", "-c", full.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  return pid;
}

TEST(Sweep, SigkillLeavesAValidDatasetAndResumeCompletesWithoutRecomputing) {
  const auto dir = FreshDir("kill");
  const auto cfg = WriteConfig(dir, R"({"mu_s": [0.1], "inertial_number": [0.01, 0.1],
    "flows": ["txc", "txe"], "fidelity": "smoke", "checkpoint_every": 1000})");
  const auto out = dir / "d.csv";
  // 4 points, one at a time, each 20 chunks of 40 ms with a checkpoint after each chunk.
  const pid_t pid =
      StartBackground(FakeEnv(dir, 20, 40) + SweepCmd(cfg, out, "--jobs 1"), dir / "err1.txt");
  ASSERT_GT(pid, 0);
  // Kill once the first point is in the dataset and the second is half-way.
  bool ready = false;
  for (int k = 0; k < 300 && !ready; ++k) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    const std::string runs = fs::exists(dir / "runs.log") ? ReadTextFile(dir / "runs.log") : "";
    if (CountLinesWith(runs, " finish") < 1 || CountLinesWith(runs, " start") < 2) continue;
    for (const auto& e : fs::directory_iterator(dir / "d.csv.work")) {
      const auto ck = e.path() / "checkpoint.bin";
      if (fs::exists(ck) && std::stoi(ReadTextFile(ck)) >= 8) ready = true;
    }
  }
  ASSERT_TRUE(ready) << ReadTextFile(dir / "err1.txt");
  ASSERT_EQ(::kill(pid, SIGKILL), 0);
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status));

  // The dataset is valid and holds exactly the finished points.
  auto st = StatusOf(out, cfg);
  ASSERT_EQ(st["exit"], "0") << st["err"];
  const int rows_after_kill = std::stoi(st["rows"]);
  EXPECT_GE(rows_after_kill, 1);
  EXPECT_LE(rows_after_kill, 2);
  // The running point died with the sweep (no orphan writing into its checkpoint).
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  std::string runs = ReadTextFile(dir / "runs.log");
  std::istringstream in(runs);
  for (std::string line; std::getline(in, line);) {
    const auto at = line.find(" pid ");
    if (at == std::string::npos) continue;
    const std::string child = line.substr(at + 5);
    // Dead or a zombie (its new parent may not have reaped it yet), not running.
    const fs::path stat = fs::path("/proc") / child / "stat";
    if (!fs::exists(stat)) continue;
    const std::string text = ReadTextFile(stat);
    const auto close = text.rfind(')');
    ASSERT_NE(close, std::string::npos);
    EXPECT_EQ(text.substr(close + 2, 1), "Z") << "runner " << child << " outlived the sweep";
  }

  const auto r = RunCommand(FakeEnv(dir, 20, 40) + SweepCmd(cfg, out, "--resume --jobs 2"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  st = StatusOf(out, cfg);
  EXPECT_EQ(st["rows"], "4");
  EXPECT_EQ(st["pending"], "0");
  runs = ReadTextFile(dir / "runs.log");
  // Every point finished exactly once, and the interrupted one continued from its checkpoint.
  EXPECT_EQ(CountLinesWith(runs, " finish"), 4) << runs;
  int resumed = 0;
  std::istringstream in2(runs);
  for (std::string line; std::getline(in2, line);) {
    resumed +=
        line.find(" start ") != std::string::npos && line.find(" start 0 ") == std::string::npos;
  }
  EXPECT_GE(resumed, 1) << runs;
}

TEST(Sweep, ShardsMergedEqualTheSerialSweep) {
  const auto dir = FreshDir("shards");
  const auto cfg = WriteConfig(dir, std::string(kSixPoints) + R"("seeds": [1, 2]})");
  ASSERT_EQ(RunCommand(FakeEnv(dir) + SweepCmd(cfg, dir / "serial.csv")).exit_code, 0);
  const std::vector<std::string> shards = {"0/3", "1/3", "2/3"};
  const std::vector<std::string> files = {"s0.csv", "s1.csv", "s2.csv"};
  for (std::size_t s = 0; s < shards.size(); ++s) {
    const auto r = RunCommand(FakeEnv(dir) + SweepCmd(cfg, dir / files[s], "--shard " + shards[s]));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(ReadCsv(dir / files[s]).size(), 4u);
  }
  const auto m = RunCommand(LodeCommand() + " sweep merge --out '" + (dir / "m.csv").string() +
                            "' '" + (dir / "s2.csv").string() + "' '" + (dir / "s0.csv").string() +
                            "' '" + (dir / "s1.csv").string() + "'");
  ASSERT_EQ(m.exit_code, 0) << m.err;
  ExpectSameDataset(dir / "serial.csv", dir / "m.csv");
  EXPECT_EQ(StatusOf(dir / "m.csv", cfg)["pending"], "0");
}

TEST(Sweep, MpiSweepOnTwoRanksEqualsTheSerialOne) {
  if (std::system("command -v mpirun >/dev/null 2>&1") != 0) GTEST_SKIP() << "mpirun not found";
  const auto dir = FreshDir("mpi");
  const auto cfg = WriteConfig(dir, std::string(kSixPoints) + R"("seeds": [3]})");
  ASSERT_EQ(RunCommand(FakeEnv(dir) + SweepCmd(cfg, dir / "serial.csv")).exit_code, 0);
  const std::string mpirun =
      "OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 "
      "OMPI_MCA_rmaps_base_oversubscribe=1 "
      "mpirun --allow-run-as-root --oversubscribe -np 2 ";
  const auto r =
      RunCommand(FakeEnv(dir) + mpirun + SweepCmd(cfg, dir / "mpi.csv", "--mpi --jobs 1"));
  if (r.err.find("built without MPI") != std::string::npos) GTEST_SKIP() << r.err;
  ASSERT_EQ(r.exit_code, 0) << r.err;
  ExpectSameDataset(dir / "serial.csv", dir / "mpi.csv");
  // Both ranks ran points (the log records pids; rank 0 and rank 1 children differ anyway, so
  // check the dataset's points were shared: every point exactly once).
  EXPECT_EQ(CountLinesWith(ReadTextFile(dir / "runs.log"), " finish"), 12);
}

// The real thing: a few `smoke` points through `lode dem run`.
TEST(Sweep, RealSmokeSweepThroughLodeDemRun) {
  const auto help = RunCommand(LodeCommand() + " dem run --help");
  if (help.exit_code != 0 || help.out.find("--inertial-number") == std::string::npos) {
    GTEST_SKIP() << "`lode dem run` is not in this build";
  }
  const auto dir = FreshDir("real_smoke");
  const auto cfg = WriteConfig(dir, R"({"mu_s": [0.1], "inertial_number": [0.1],
    "flows": ["txc", "simple-shear"], "fidelity": "smoke", "seeds": [1]})");
  const auto out = dir / "d.csv";
  const auto r = RunCommand(LodeCommand() + " sweep --jobs 2 --config '" + cfg.string() +
                            "' --out '" + out.string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto st = StatusOf(out, cfg);
  EXPECT_EQ(st["exit"], "0") << st["err"];
  EXPECT_EQ(st["rows"], "2");
  const auto rows = ReadCsv(out);
  ASSERT_EQ(rows.size(), 2u);
  for (const auto& row : rows) {
    const double mu = std::stod(row.at("mu"));
    EXPECT_TRUE(mu > 0.0 && mu < 2.0) << mu;
    EXPECT_GT(std::stod(row.at("pressure")), 0.0);
  }
  EXPECT_LT(std::stod(rows[0].at("lode_angle_stress_deg")), -15.0);  // TXC: theta_sigma near -30
}

}  // namespace
