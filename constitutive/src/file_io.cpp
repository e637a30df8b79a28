// File input and output shared by every module (see file_io.hpp).
#include "lode/constitutive/file_io.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>

namespace lode::io {

namespace {

std::string ErrnoText(int err) {
  return std::strerror(err);
}

std::string FolderOf(const std::string& path) {
  const auto slash = path.find_last_of('/');
  if (slash == std::string::npos) return ".";
  if (slash == 0) return "/";
  return path.substr(0, slash);
}

// A name in the folder of `path` no other thread or process of this machine uses now.
std::string UniqueSibling(const std::string& path, const char* tag) {
  static std::atomic<unsigned long> counter{0};
  return path + tag + std::to_string(::getpid()) + "." + std::to_string(counter++);
}

void CloseQuietly(int fd) {
  if (fd >= 0) ::close(fd);
}

}  // namespace

FileError::FileError(const std::string& path, const std::string& message)
    : std::runtime_error(path + ": " + message), path_(path), message_(message) {}

void WriteFileAtomic(const std::string& path, std::string_view contents) {
  if (path.empty()) throw FileError("(empty path)", "no output file name given");
  struct stat st {};
  if (::stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode)) {
    throw FileError(path, "is a directory, not a file");
  }
  const std::string tmp = UniqueSibling(path, ".tmp.");
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
  if (fd < 0) {
    const int err = errno;
    throw FileError(
        path, "cannot create a temporary file in folder " + FolderOf(path) + ": " + ErrnoText(err));
  }
  auto fail = [&](const std::string& what, int err) {
    CloseQuietly(fd);
    ::unlink(tmp.c_str());
    throw FileError(path, what + ": " + ErrnoText(err) + " (nothing was written)");
  };
  std::size_t done = 0;
  while (done < contents.size()) {
    const ssize_t n = ::write(fd, contents.data() + done, contents.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      fail("write failed", errno);
    }
    if (n == 0) fail("write failed", EIO);
    done += static_cast<std::size_t>(n);
  }
  if (::fsync(fd) != 0) fail("fsync failed", errno);
  if (::close(fd) != 0) {
    const int err = errno;
    ::unlink(tmp.c_str());
    throw FileError(path, "close failed: " + ErrnoText(err) + " (nothing was written)");
  }
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    const int err = errno;
    ::unlink(tmp.c_str());
    throw FileError(path, "cannot rename the temporary file over it: " + ErrnoText(err));
  }
  // fsync of the folder makes the rename itself durable. Some file systems cannot fsync a
  // folder (EINVAL); the file is in place then and nothing more can be done.
  const int dfd = ::open(FolderOf(path).c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd >= 0) {
    const int rc = ::fsync(dfd);
    const int err = errno;
    ::close(dfd);
    if (rc != 0 && err != EINVAL && err != EROFS && err != ENOTSUP) {
      throw FileError(path, "fsync of folder " + FolderOf(path) + " failed: " + ErrnoText(err));
    }
  }
}

namespace {

// Opens and reads `path`; returns false only for a missing file when `missing_ok`.
bool ReadInto(const std::string& path, std::uint64_t max_bytes, std::string_view what,
              bool missing_ok, std::string* out) {
  out->clear();
  const std::string kind(what);
  // O_NONBLOCK: opening a FIFO must not wait for a writer; it is refused below.
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK);
  if (fd < 0) {
    const int err = errno;
    if (err == ENOENT) {
      if (missing_ok) return false;
      throw FileError(path, "cannot open " + kind + ": no such file");
    }
    throw FileError(path, "cannot open " + kind + ": " + ErrnoText(err));
  }
  struct stat st {};
  if (::fstat(fd, &st) != 0) {
    const int err = errno;
    CloseQuietly(fd);
    throw FileError(path, "cannot stat " + kind + ": " + ErrnoText(err));
  }
  if (S_ISDIR(st.st_mode)) {
    CloseQuietly(fd);
    throw FileError(path, "is a directory, not a " + kind);
  }
  if (!S_ISREG(st.st_mode)) {
    CloseQuietly(fd);
    throw FileError(path, "is not a regular file (device, FIFO or socket); a " + kind +
                              " must be a regular file");
  }
  const auto size = static_cast<std::uint64_t>(st.st_size);
  if (size > max_bytes) {
    CloseQuietly(fd);
    throw FileError(path, kind + " is " + std::to_string(size) + " bytes, above the limit of " +
                              std::to_string(max_bytes) + " bytes");
  }
  ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) & ~O_NONBLOCK);
  out->resize(static_cast<std::size_t>(size));
  std::size_t done = 0;
  for (;;) {
    if (done == out->size()) {
      // The file may have grown since fstat: keep reading up to the limit.
      if (out->size() >= max_bytes) {
        char probe;
        const ssize_t n = ::read(fd, &probe, 1);
        if (n > 0) {
          CloseQuietly(fd);
          throw FileError(path,
                          kind + " is above the limit of " + std::to_string(max_bytes) + " bytes");
        }
        if (n == 0) break;
        if (errno == EINTR) continue;
        const int err = errno;
        CloseQuietly(fd);
        throw FileError(path, "read failed: " + ErrnoText(err));
      }
      out->resize(std::min<std::uint64_t>(max_bytes, out->size() + 65536));
    }
    const ssize_t n = ::read(fd, out->data() + done, out->size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      const int err = errno;
      CloseQuietly(fd);
      throw FileError(path, "read failed: " + ErrnoText(err));
    }
    if (n == 0) break;
    done += static_cast<std::size_t>(n);
  }
  CloseQuietly(fd);
  out->resize(done);
  return true;
}

}  // namespace

std::string ReadFile(const std::string& path, std::uint64_t max_bytes, std::string_view what) {
  std::string out;
  ReadInto(path, max_bytes, what, false, &out);
  return out;
}

bool ReadFileIfExists(const std::string& path, std::uint64_t max_bytes, std::string* out,
                      std::string_view what) {
  return ReadInto(path, max_bytes, what, true, out);
}

void ProbeOutput(const std::string& path) {
  if (path.empty()) throw FileError("(empty path)", "no output file name given");
  struct stat st {};
  if (::stat(path.c_str(), &st) == 0) {
    if (S_ISDIR(st.st_mode)) throw FileError(path, "is a directory, not a file");
    if (!S_ISREG(st.st_mode)) throw FileError(path, "exists and is not a regular file");
  }
  const std::string folder = FolderOf(path);
  if (::stat(folder.c_str(), &st) != 0) {
    const int err = errno;
    throw FileError(path, "cannot write: folder " + folder + " " +
                              (err == ENOENT ? std::string("does not exist") : ErrnoText(err)));
  }
  if (!S_ISDIR(st.st_mode)) throw FileError(path, "cannot write: " + folder + " is not a folder");
  const std::string probe = UniqueSibling(path, ".probe.");
  const int fd = ::open(probe.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0600);
  if (fd < 0) {
    const int err = errno;
    throw FileError(path, "cannot write in folder " + folder + ": " + ErrnoText(err));
  }
  ::close(fd);
  ::unlink(probe.c_str());
}

FileLock::FileLock(const std::string& lock_path, bool wait) {
  fd_ = ::open(lock_path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) {
    const int err = errno;
    throw FileError(lock_path, "cannot open lock file: " + ErrnoText(err));
  }
  for (;;) {
    if (::flock(fd_, LOCK_EX | (wait ? 0 : LOCK_NB)) == 0) return;
    const int err = errno;
    if (err == EINTR) continue;
    ::close(fd_);
    fd_ = -1;
    if (err == EWOULDBLOCK) throw FileError(lock_path, "is locked by another process");
    throw FileError(lock_path, "cannot lock: " + ErrnoText(err));
  }
}

FileLock::~FileLock() {
  if (fd_ >= 0) {
    ::flock(fd_, LOCK_UN);
    ::close(fd_);
  }
}

OutputFolder::OutputFolder(const std::string& path) {
  namespace fs = std::filesystem;
  if (path.empty()) throw FileError("(empty path)", "no output folder name given");
  std::vector<fs::path> missing;
  std::error_code ec;
  for (fs::path p = fs::path(path).lexically_normal(); !p.empty(); p = p.parent_path()) {
    if (fs::exists(p, ec)) {
      if (!fs::is_directory(p, ec)) {
        throw FileError(path, p == fs::path(path).lexically_normal()
                                  ? "exists and is not a folder"
                                  : "cannot create folder: " + p.string() + " is not a folder");
      }
      break;
    }
    missing.push_back(p);
    if (p == p.parent_path()) break;
  }
  for (auto it = missing.rbegin(); it != missing.rend(); ++it) {
    if (!fs::create_directory(*it, ec) && ec) {
      const std::string why = ec.message();
      for (auto c = created_.rbegin(); c != created_.rend(); ++c) fs::remove(*c, ec);
      throw FileError(path, "cannot create folder " + it->string() + ": " + why);
    }
    created_.push_back(it->string());
  }
}

OutputFolder::~OutputFolder() {
  if (keep_) return;
  std::error_code ec;
  for (auto c = created_.rbegin(); c != created_.rend(); ++c) {
    if (std::filesystem::is_empty(*c, ec)) std::filesystem::remove(*c, ec);
  }
}

std::vector<std::string> SplitList(std::string_view text, char sep) {
  std::vector<std::string> items;
  if (text.empty()) return items;
  std::size_t start = 0;
  for (;;) {
    const std::size_t end = text.find(sep, start);
    std::string_view item = text.substr(start, end == std::string_view::npos ? end : end - start);
    auto blank = [](char c) { return c == ' ' || c == '\t' || c == '\r'; };
    while (!item.empty() && blank(item.front())) item.remove_prefix(1);
    while (!item.empty() && blank(item.back())) item.remove_suffix(1);
    items.emplace_back(item);
    if (end == std::string_view::npos) break;
    start = end + 1;
  }
  return items;
}

bool ParseNumber(std::string_view text, double* value, std::string* why) {
  auto fail = [&](const char* reason) {
    if (why) *why = reason;
    return false;
  };
  if (text.empty()) return fail("is empty, not a number");
  if (text.size() > 400) return fail("is not a number");
  const unsigned char c0 = static_cast<unsigned char>(text.front());
  if (c0 <= ' ' || text.find('\0') != std::string_view::npos) return fail("is not a number");
  const std::string copy(text);
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(copy.c_str(), &end);
  if (end == copy.c_str() || end != copy.c_str() + copy.size()) return fail("is not a number");
  // strtod's hexadecimal floats are not part of lode's formats.
  if (copy.find_first_of("xX") != std::string::npos) return fail("is not a number");
  if (errno == ERANGE) {
    if (std::isinf(v)) return fail("is out of the range of a double");
    if (v == 0.0) return fail("is too small for a double (underflows to 0)");
    // Subnormal: representable, accepted.
  }
  *value = v;
  return true;
}

std::string Excerpt(std::string_view value, std::size_t max_chars) {
  const bool cut = value.size() > max_chars;
  std::string out(value.substr(0, cut ? max_chars : value.size()));
  for (char& c : out) {
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) c = '?';
  }
  if (cut) out += "... (" + std::to_string(value.size()) + " characters)";
  return out;
}

std::string WithoutLibraryTag(std::string_view what) {
  if (what.size() > 1 && what.front() == '[') {
    const auto close = what.find("] ");
    if (close != std::string_view::npos && what.substr(1, 15) == "json.exception.") {
      what.remove_prefix(close + 2);
    }
  }
  // nlohmann's parse errors end with "; last read: '<the input read so far of the token>'",
  // which can be the whole of a long string value: cut like any echoed input.
  constexpr std::string_view kLastRead = "last read: '";
  const auto at = what.find(kLastRead);
  if (at != std::string_view::npos && what.size() > at + kLastRead.size() && what.back() == '\'') {
    const std::size_t from = at + kLastRead.size();
    const std::string_view token = what.substr(from, what.size() - 1 - from);
    return std::string(what.substr(0, from)) + Excerpt(token) + "'";
  }
  return std::string(what);
}

}  // namespace lode::io
