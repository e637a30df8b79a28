#pragma once
// Shared by test_plot.cpp and test_report.cpp (named test_plot_* so it sits with its owner): a
// temporary folder, a synthetic dataset made by `lode synthetic-dataset` (so no numbers are typed
// in), and the matplotlib check.
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <string>

#include "run_command.hpp"

namespace lode::testing {

// ctest runs each test case as its own process, several at a time: the folder name carries the
// process id so that concurrent cases never remove each other's files.
inline std::filesystem::path FreshDir(const std::string& name) {
  namespace fs = std::filesystem;
  const fs::path dir =
      fs::path(LODE_TEST_BINARY_DIR) / ("figures_" + name + "_" + std::to_string(::getpid()));
  std::error_code ec;
  fs::remove_all(dir, ec);
  fs::create_directories(dir);
  return dir;
}

// Built by append: GCC 12's -Wrestrict misfires on "'" + std::string&& at -O3.
inline std::string Quoted(const std::filesystem::path& p) {
  std::string q(1, '\'');
  q.append(p.string());
  q.push_back('\'');
  return q;
}

// Debian's interpreter is the one `lode plot` uses by default.
inline bool MatplotlibAvailable() {
  return RunCommand("/usr/bin/python3 -c 'import matplotlib, numpy' >/dev/null").exit_code == 0;
}

inline constexpr const char* kNoMatplotlib =
    "matplotlib is not importable by /usr/bin/python3, so `lode plot` cannot draw; install "
    "Debian's python3-matplotlib python3-numpy (tools/setup-deps.sh) to run this test";

}  // namespace lode::testing
