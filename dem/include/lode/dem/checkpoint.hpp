#pragma once
// Checkpoint files of a steady-state run and atomic file output.
//
// A checkpoint holds, bit for bit, everything later arithmetic depends on: the run's option
// fingerprint (a resumed run must be the same run), the engine state (System::SaveState:
// particles, forces, cell, neighbour list and histories), the GKR cell state, the protocol
// phase and the block accumulators. Doubles are stored as raw IEEE-754 bytes, so a resumed
// run continues bit-identically for the same thread count.
// Files are written through lode::io::WriteFileAtomic (temporary file, fsync, rename, fsync of
// the folder), so a kill or a full disk never leaves a torn checkpoint.

#include <cstdint>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace lode::dem {

// Writes `contents` to `path` atomically (lode::io::WriteFileAtomic).
// Throws lode::io::FileError (a std::runtime_error) naming the path on failure.
void WriteFileAtomic(const std::string& path, const std::string& contents);
// Whole file as bytes (bounded by lode::io::kMaxCheckpointBytes); throws lode::io::FileError
// naming the path on failure.
std::string ReadFileBytes(const std::string& path);

// Checkpoint files (format kCheckpointFormat): a header, then the payload that CheckpointWriter
// built. Header, little-endian: the 8 bytes "LODECKPT", u64 format version, u64 identity size
// and the identity (the run's options fingerprint), u64 payload size, u64 XXH3-64 checksum of
// the payload (xxHash, Debian's libxxhash-dev, header-only use). ReadCheckpointFile refuses,
// naming the file and the reason, a file that is not a lode checkpoint, has another format
// version, is truncated or longer than its header says, fails the checksum or belongs to
// another run (the first differing line of the identities is named).
inline constexpr std::uint64_t kCheckpointFormat = 2;

class CheckpointReader;

// Header + payload as bytes.
std::string SealCheckpoint(const std::string& identity, const std::string& payload);
// Writes SealCheckpoint(identity, payload) atomically (WriteFileAtomic).
void WriteCheckpointFile(const std::string& path, const std::string& identity,
                         const std::string& payload);
// Reads and verifies a checkpoint file; returns a reader over its payload whose errors name
// `path`. Throws CheckpointError.
CheckpointReader ReadCheckpointFile(const std::string& path, const std::string& identity);
// As ReadCheckpointFile, for bytes already in memory; `name` stands for the file in messages.
CheckpointReader OpenCheckpoint(std::string bytes, const std::string& identity,
                                const std::string& name);

// A checkpoint refused: what() is "FILE: reason".
class CheckpointError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class CheckpointWriter {
 public:
  void PutU64(std::uint64_t v);
  void PutI64(std::int64_t v) { PutU64(static_cast<std::uint64_t>(v)); }
  void PutDouble(double v);
  void PutBool(bool v) { PutU64(v ? 1 : 0); }
  void PutString(const std::string& s);
  void PutDoubles(const double* v, std::size_t n);
  const std::string& Bytes() const { return bytes_; }

 private:
  std::string bytes_;
};

class CheckpointReader {
 public:
  // `name` (a file name) prefixes the messages of a truncated or corrupt payload.
  explicit CheckpointReader(std::string bytes, std::string name = "checkpoint")
      : bytes_(std::move(bytes)), name_(std::move(name)) {}
  std::uint64_t GetU64();
  std::int64_t GetI64() { return static_cast<std::int64_t>(GetU64()); }
  double GetDouble();
  bool GetBool() { return GetU64() != 0; }
  std::string GetString();
  void GetDoubles(double* v, std::size_t n);
  bool AtEnd() const { return pos_ == bytes_.size(); }
  // An element count read from the payload, refused (CheckpointError) when `count` elements of
  // `element_bytes` each cannot fit in the bytes left: no allocation from a corrupt count.
  std::size_t GetCount(std::size_t element_bytes);
  std::size_t Remaining() const { return bytes_.size() - pos_; }
  // Throws CheckpointError "NAME: checkpoint is corrupt: WHAT".
  [[noreturn]] void Fail(const std::string& what) const;

 private:
  void Need(std::size_t n) const;
  std::string bytes_;
  std::string name_;
  std::size_t pos_ = 0;
};

}  // namespace lode::dem
