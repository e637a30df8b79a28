#pragma once
// Child processes of a sweep: each DEM point runs as its own `lode dem run` process, so a
// crash (or a blow-up, or the OOM killer) ends that point only. A child dies with its
// parent (PR_SET_PDEATHSIG): after a SIGKILL of the sweep no orphan keeps writing into a
// checkpoint that the resumed sweep is about to reuse.

#include <sys/types.h>

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace lode::sweep {

struct ChildExit {
  bool exited = false;           // normal exit (else killed by a signal)
  int code = 0;                  // exit code, or the signal number
  std::string Describe() const;  // "exit code 1" / "killed by signal 9 (Killed)"
  bool Success() const { return exited && code == 0; }
};

class ChildProcess {
 public:
  // Starts `executable args...` with stdout and stderr appended to `log_path`.
  // Throws std::runtime_error if the process cannot be started.
  static ChildProcess Start(const std::string& executable, const std::vector<std::string>& args,
                            const std::filesystem::path& log_path);

  // Non-blocking: the exit status once the child has ended, else nullopt.
  std::optional<ChildExit> Poll();
  void Kill(int signal_number);
  pid_t Pid() const { return pid_; }

 private:
  pid_t pid_ = -1;
};

// The running executable itself (/proc/self/exe), so the children are the same `lode`.
std::string SelfExecutable();

// Last non-empty line of a text file (the one-line error of a failed `lode` run), at most
// `max_chars` long.
std::string LastLineOf(const std::filesystem::path& path, std::size_t max_chars = 400);

}  // namespace lode::sweep
