#pragma once
// Runs a shell command in a test and captures its exit code, stdout and stderr.
// Used by the end-to-end tests of the `lode` program (tests/tools/).

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace lode::testing {

struct CommandResult {
  int exit_code = -1;
  std::string out;
  std::string err;
};

inline std::string ReadTextFile(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Runs `command` through /bin/sh; stderr goes to a temporary file so both streams are kept.
inline CommandResult RunCommand(const std::string& command) {
  namespace fs = std::filesystem;
  static int counter = 0;
  const fs::path err_path =
      fs::temp_directory_path() /
      ("lode_test_stderr_" + std::to_string(::getpid()) + "_" + std::to_string(counter++) + ".txt");
  CommandResult result;
  const std::string full = command + " 2>'" + err_path.string() + "'";
  FILE* pipe = ::popen(full.c_str(), "r");
  if (pipe == nullptr) return result;
  std::array<char, 4096> buffer{};
  std::size_t n = 0;
  while ((n = std::fread(buffer.data(), 1, buffer.size(), pipe)) > 0)
    result.out.append(buffer.data(), n);
  const int status = ::pclose(pipe);
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  result.err = ReadTextFile(err_path);
  std::error_code ec;
  fs::remove(err_path, ec);
  return result;
}

// The built `lode` executable, quoted for the shell.
inline std::string LodeCommand() {
#ifdef LODE_EXECUTABLE
  return std::string("'") + LODE_EXECUTABLE + "'";
#else
  return "lode";
#endif
}

}  // namespace lode::testing
