// Checkpoint byte streams and atomic file writes (see checkpoint.hpp).
#include "lode/dem/checkpoint.hpp"

#include <unistd.h>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace lode::dem {

void WriteFileAtomic(const std::string& path, const std::string& contents) {
  const std::string tmp = path + ".tmp." + std::to_string(::getpid());
  {
    std::FILE* f = std::fopen(tmp.c_str(), "wb");
    if (!f) throw std::runtime_error("cannot write " + tmp);
    const bool ok = std::fwrite(contents.data(), 1, contents.size(), f) == contents.size() &&
                    std::fflush(f) == 0 && ::fsync(::fileno(f)) == 0;
    if (std::fclose(f) != 0 || !ok) {
      std::remove(tmp.c_str());
      throw std::runtime_error("cannot write " + tmp);
    }
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::remove(tmp.c_str());
    throw std::runtime_error("cannot rename " + tmp + " to " + path);
  }
}

std::string ReadFileBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read " + path);
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

void CheckpointWriter::PutU64(std::uint64_t v) {
  char b[8];
  for (int k = 0; k < 8; ++k) b[k] = static_cast<char>((v >> (8 * k)) & 0xff);
  bytes_.append(b, 8);
}

void CheckpointWriter::PutDouble(double v) {
  std::uint64_t u;
  std::memcpy(&u, &v, sizeof u);
  PutU64(u);
}

void CheckpointWriter::PutString(const std::string& s) {
  PutU64(s.size());
  bytes_.append(s);
}

void CheckpointWriter::PutDoubles(const double* v, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) PutDouble(v[i]);
}

void CheckpointReader::Need(std::size_t n) const {
  if (bytes_.size() - pos_ < n) throw std::runtime_error("checkpoint is truncated or corrupt");
}

std::uint64_t CheckpointReader::GetU64() {
  Need(8);
  std::uint64_t v = 0;
  for (int k = 0; k < 8; ++k) {
    v |= static_cast<std::uint64_t>(static_cast<unsigned char>(bytes_[pos_ + k])) << (8 * k);
  }
  pos_ += 8;
  return v;
}

double CheckpointReader::GetDouble() {
  const std::uint64_t u = GetU64();
  double v;
  std::memcpy(&v, &u, sizeof v);
  return v;
}

std::string CheckpointReader::GetString() {
  const std::uint64_t n = GetU64();
  Need(n);
  std::string s = bytes_.substr(pos_, n);
  pos_ += n;
  return s;
}

void CheckpointReader::GetDoubles(double* v, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) v[i] = GetDouble();
}

}  // namespace lode::dem
