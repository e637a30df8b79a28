#pragma once
// Checkpoint files of a steady-state run and atomic file output.
//
// A checkpoint holds, bit for bit, everything later arithmetic depends on: the run's option
// fingerprint (a resumed run must be the same run), the engine state (System::save_state:
// particles, forces, cell, neighbour list and histories), the GKR cell state, the protocol
// phase and the block accumulators. Doubles are stored as raw IEEE-754 bytes, so a resumed
// run continues bit-identically for the same thread count.
// Files are written to "<path>.tmp" and renamed, so a kill never leaves a torn checkpoint.

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace lode::dem {

// Writes `contents` to `path` atomically (temporary file in the same folder + rename).
// Throws std::runtime_error naming the path on failure.
void WriteFileAtomic(const std::string& path, const std::string& contents);
// Whole file as bytes; throws std::runtime_error naming the path on failure.
std::string ReadFileBytes(const std::string& path);

class CheckpointWriter {
 public:
  void PutU64(std::uint64_t v);
  void PutI64(std::int64_t v) { PutU64(static_cast<std::uint64_t>(v)); }
  void PutDouble(double v);
  void PutBool(bool v) { PutU64(v ? 1 : 0); }
  void PutString(const std::string& s);
  void PutDoubles(const double* v, std::size_t n);
  const std::string& bytes() const { return bytes_; }

 private:
  std::string bytes_;
};

class CheckpointReader {
 public:
  explicit CheckpointReader(std::string bytes) : bytes_(std::move(bytes)) {}
  std::uint64_t GetU64();
  std::int64_t GetI64() { return static_cast<std::int64_t>(GetU64()); }
  double GetDouble();
  bool GetBool() { return GetU64() != 0; }
  std::string GetString();
  void GetDoubles(double* v, std::size_t n);
  bool AtEnd() const { return pos_ == bytes_.size(); }

 private:
  void Need(std::size_t n) const;
  std::string bytes_;
  std::size_t pos_ = 0;
};

}  // namespace lode::dem
