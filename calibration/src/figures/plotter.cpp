#include "lode/calibration/figures/plotter.hpp"

#include <unistd.h>

#include <sys/wait.h>
#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <stdexcept>

#include "lode/constitutive/file_io.hpp"

namespace lode::calibration::figures {
namespace {

namespace fs = std::filesystem;

std::string ShellQuote(const std::string& s) {
  std::string q = "'";
  for (char c : s) {
    if (c == '\'')
      q += "'\\''";
    else
      q += c;
  }
  return q + "'";
}

struct Captured {
  int exit_code = -1;
  std::string output;
};

Captured RunCaptured(const std::string& command) {
  Captured r;
  FILE* pipe = ::popen((command + " 2>&1").c_str(), "r");
  if (pipe == nullptr) return r;
  std::array<char, 4096> buffer{};
  std::size_t n = 0;
  while ((n = std::fread(buffer.data(), 1, buffer.size(), pipe)) > 0)
    r.output.append(buffer.data(), n);
  const int status = ::pclose(pipe);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  return r;
}

fs::path ExecutableDir() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  return ec ? fs::path() : exe.parent_path();
}

}  // namespace

std::string FindPlotScript() {
  if (const char* env = std::getenv("LODE_PLOT_SCRIPT"); env != nullptr && *env != '\0') {
    if (!fs::exists(env))
      throw std::runtime_error(std::string("LODE_PLOT_SCRIPT=") + env + " does not exist");
    return env;
  }
  std::vector<fs::path> candidates;
  const fs::path dir = ExecutableDir();
  if (!dir.empty()) {
    candidates.push_back(dir / ".." / "share" / "lode" / "plot.py");  // installed layout
    candidates.push_back(dir / "plot.py");
  }
  // The source tree this library was built from (calibration/CMakeLists.txt).
  candidates.push_back(fs::path(LODE_SOURCE_PLOT_SCRIPT));
  for (const auto& c : candidates) {
    std::error_code ec;
    if (fs::is_regular_file(c, ec)) return fs::weakly_canonical(c, ec).string();
  }
  throw std::runtime_error(
      "cannot find plot.py (looked in <bin>/../share/lode, <bin> and the source tree); set "
      "LODE_PLOT_SCRIPT=/path/to/tools/plot.py");
}

bool PlotterAvailable(const PlotterOptions& options, std::string* why) {
  const auto r = RunCaptured(ShellQuote(options.python) + " -c 'import matplotlib, numpy'");
  if (r.exit_code == 0) return true;
  if (why != nullptr) {
    *why = "matplotlib/numpy are not importable by " + options.python +
           " (install Debian's packages: apt-get install -y python3-matplotlib python3-numpy)";
  }
  return false;
}

void RunPlotter(const std::vector<FigureSpec>& figures, const std::string& out_dir,
                const std::string& format, const std::string& spec_path,
                const PlotterOptions& options) {
  io::WriteFileAtomic(spec_path, FigureSpecJson(figures, out_dir, format) + '\n');
  const std::string script = options.script.empty() ? FindPlotScript() : options.script;
  const auto r = RunCaptured(ShellQuote(options.python) + " " + ShellQuote(script) + " " +
                             ShellQuote(spec_path));
  if (r.exit_code == 0) return;
  std::string message = r.output;
  while (!message.empty() && (message.back() == '\n' || message.back() == ' ')) message.pop_back();
  for (auto& c : message) {
    if (c == '\n') c = ' ';
  }
  if (r.exit_code == 3) {
    throw std::runtime_error("plot.py: matplotlib missing: " + message);
  }
  if (r.exit_code == 127) {
    throw std::runtime_error("cannot run " + options.python +
                             " (Debian: apt-get install -y python3 python3-matplotlib "
                             "python3-numpy; or pass --python)");
  }
  throw std::runtime_error("plot.py failed (exit " + std::to_string(r.exit_code) + ") on " +
                           spec_path + ": " +
                           message.substr(message.size() > 600 ? message.size() - 600 : 0));
}

}  // namespace lode::calibration::figures
