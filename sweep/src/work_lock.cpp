// The sweep's work-folder lock (work_lock.hpp).
#include "work_lock.hpp"

#include <stdexcept>

namespace lode::sweep {

WorkDirLock::WorkDirLock(const std::filesystem::path& work) : lock_(Acquire(work)) {}

io::FileLock WorkDirLock::Acquire(const std::filesystem::path& work) {
  std::filesystem::create_directories(work);
  try {
    return io::FileLock((work / "lock").string(), /*wait=*/false);
  } catch (const io::FileError& e) {
    throw std::runtime_error(e.Path() + ": another lode sweep is writing " + work.string() +
                             " (lock held); wait for it or stop it first (" + e.Message() + ")");
  }
}

}  // namespace lode::sweep
