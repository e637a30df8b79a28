#pragma once
// File input and output shared by every lode module (std and POSIX only, no third-party code,
// so it sits in lode::constitutive without widening its Eigen-only interface).
//
// - WriteFileAtomic: every file lode writes goes through it. The bytes go to a temporary file in
//   the destination's folder; every write and the close are checked; the file is fsync'ed,
//   renamed over the destination and the folder is fsync'ed so the rename survives a crash.
//   On any failure the temporary file is removed, the destination keeps its old contents (or
//   stays absent) and a FileError naming the destination is thrown.
// - ReadFile: a whole regular file with an upper bound on its size, checked before anything is
//   allocated. Directories, devices (/dev/zero) and FIFOs are refused by name.
// - FileLock: an exclusive advisory flock() on a lock file, held for the object's lifetime.
// - ProbeOutput: checks before any work starts that an output can be written (its folder
//   exists and is writable, the path is not a directory), so a long run cannot fail at the end.
// - OutputFolder: creates an output folder, removed again when the command fails.
// - SplitList, ParseNumber: the one comma-list splitter and the one number parser of the
//   command line, configs and text readers.
// docs/reliability.md states the promises built on these.

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace lode::io {

// An I/O failure or a refused file. what() is "PATH: message" (the CLI prefixes "lode: ").
class FileError : public std::runtime_error {
 public:
  FileError(const std::string& path, const std::string& message);
  const std::string& Path() const { return path_; }
  const std::string& Message() const { return message_; }

 private:
  std::string path_;
  std::string message_;
};

// Size limits of the readers (bytes). A file above its limit is refused before it is read.
inline constexpr std::uint64_t kMaxModelFileBytes = 16ull << 20;   // model / sidecar JSON
inline constexpr std::uint64_t kMaxConfigBytes = 16ull << 20;      // sweep configs, options
inline constexpr std::uint64_t kMaxDatasetBytes = 2ull << 30;      // dataset CSV
inline constexpr std::uint64_t kMaxLammpsBytes = 4ull << 30;       // LAMMPS data and logs
inline constexpr std::uint64_t kMaxCheckpointBytes = 16ull << 30;  // checkpoints, DEM states

// Writes `contents` to `path` atomically (see above). Throws FileError naming `path`.
void WriteFileAtomic(const std::string& path, std::string_view contents);

// The whole regular file `path`, at most `max_bytes` long. Throws FileError naming `path` when it
// does not exist, is a directory or not a regular file, is larger than `max_bytes`, or a read
// fails. `what` names the kind of file in messages ("model file", "dataset").
std::string ReadFile(const std::string& path, std::uint64_t max_bytes,
                     std::string_view what = "file");

// As ReadFile, but a missing file gives false (and leaves `out` empty) instead of an error.
bool ReadFileIfExists(const std::string& path, std::uint64_t max_bytes, std::string* out,
                      std::string_view what = "file");

// Throws FileError naming `path` unless `path` can be written: the folder exists, is a folder,
// and a file can be created in it; `path` itself, when present, is a regular file. Creates and
// removes a probe file, so it also catches read-only mounts.
void ProbeOutput(const std::string& path);

// Exclusive advisory lock (flock) on `lock_path`, created when missing, held until destruction.
// With `wait` false, a lock held elsewhere throws FileError("... is locked by another process").
class FileLock {
 public:
  explicit FileLock(const std::string& lock_path, bool wait = true);
  ~FileLock();
  FileLock(const FileLock&) = delete;
  FileLock& operator=(const FileLock&) = delete;

 private:
  int fd_ = -1;
};

// Creates the output folder `path` and any missing parents. Unless Keep() is called, the
// destructor removes again the folders it created that are still empty, so a command that
// fails leaves no empty folders behind. Throws FileError naming the folder.
class OutputFolder {
 public:
  explicit OutputFolder(const std::string& path);
  ~OutputFolder();
  void Keep() { keep_ = true; }
  OutputFolder(const OutputFolder&) = delete;
  OutputFolder& operator=(const OutputFolder&) = delete;

 private:
  std::vector<std::string> created_;  // deepest last
  bool keep_ = false;
};

// Items of a separated list ("a, b,c" -> {"a","b","c"}), each trimmed of spaces, tabs and CR. An
// empty `text` gives no items; empty items are kept (as "") so callers can refuse them.
std::vector<std::string> SplitList(std::string_view text, char sep = ',');

// The one number parser of lode's text readers: the whole of `text` (no surrounding blanks) as a
// double. Subnormal values (4.9e-324) are numbers; overflow (1e400), underflow to zero (1e-400),
// an empty text or trailing characters are not: false, with `why` ("is not a number", "is out of
// the range of a double"). inf/nan are accepted here; callers check finiteness.
bool ParseNumber(std::string_view text, double* value, std::string* why = nullptr);

// `value` cut to at most `max_chars` characters (with "..." appended when cut), for echoing user
// input in messages. Control characters are shown as '?'.
std::string Excerpt(std::string_view value, std::size_t max_chars = 80);

// A library's exception text without its internal tag: nlohmann's "[json.exception.parse_error.101]
// parse error at line 1, ..." becomes "parse error at line 1, ...". The input it quotes after
// "last read: '" is cut as by Excerpt.
std::string WithoutLibraryTag(std::string_view what);

}  // namespace lode::io
