// `lode dem run` as a subprocess: exit code 2 naming the option for invalid input; a run
// killed with SIGKILL and resumed writes the same record as an uninterrupted one.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <chrono>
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

std::string TempDir() {
  const auto dir = fs::path(LODE_TEST_BINARY_DIR) / "run_cli_tmp";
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

TEST(DemRunCli, KilledAndResumedRunGivesTheSameRecord) {
  const std::string dir = TempDir();
  const std::vector<std::string> common = {
      "dem",          "run",    "--flow", "txe",        "--inertial-number",
      "0.1",          "--mu-s", "0.2",    "--fidelity", "smoke",
      "--window-end", "0.6",    "--seed", "9",          "--quiet"};
  // Uninterrupted reference.
  const std::string ref = dir + "/ref.json";
  fs::remove(ref);
  {
    std::vector<std::string> a = common;
    a.insert(a.end(), {"--out", ref});
    const auto [code, err] = RunLode(a);
    ASSERT_EQ(code, 0) << err;
  }
  // Same run with checkpoints, killed with SIGKILL after its second checkpoint.
  const std::string out = dir + "/killed.json";
  const std::string ckpt = out + ".ckpt";
  fs::remove(out);
  fs::remove(ckpt);
  std::vector<std::string> b = common;
  b.insert(b.end(), {"--checkpoint-every", "1500", "--resume", "--out", out});
  const Child child = Start(b, dir + "/killed_stderr.txt");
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
  EXPECT_EQ(Physics(out), Physics(ref));  // bit-identical numbers (same thread count)
  EXPECT_FALSE(fs::exists(ckpt));         // removed after success
}

}  // namespace
