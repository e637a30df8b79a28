// Checkpoint files (checkpoint.hpp): format version, run identity and XXH3-64 checksum of the
// payload; every mismatch refused naming the file and the reason (issue 19 item 3; cases 3 and
// 12 of its list: a flipped byte was resumed silently, a corrupt checkpoint was reported without
// its path).
#include "lode/dem/checkpoint.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "lode/dem/fidelity.hpp"
#include "lode/dem/protocol.hpp"

namespace fs = std::filesystem;
using lode::dem::CheckpointError;
using lode::dem::CheckpointReader;

namespace {

std::string TempPath(const std::string& name) {
  const fs::path dir = fs::path(LODE_TEST_BINARY_DIR) / "checkpoint_file";
  fs::create_directories(dir);
  return (dir / name).string();
}

std::string Slurp(const std::string& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void Spit(const std::string& p, const std::string& bytes) {
  std::ofstream(p, std::ios::binary | std::ios::trunc) << bytes;
}

std::string Refusal(const std::string& bytes, const std::string& identity) {
  try {
    CheckpointReader r = lode::dem::OpenCheckpoint(bytes, identity, "the.ckpt");
    return "(opened)";
  } catch (const CheckpointError& e) {
    return e.what();
  }
}

const std::string kIdentity = "flow=lode\nmu_s=0.3\nseed=3\n";

std::string Payload() {
  lode::dem::CheckpointWriter w;
  w.PutString("engine bytes");
  w.PutDouble(0.25);
  w.PutI64(-7);
  w.PutBool(true);
  return w.Bytes();
}

TEST(CheckpointFile, RoundTrip) {
  const std::string path = TempPath("roundtrip.ckpt");
  lode::dem::WriteCheckpointFile(path, kIdentity, Payload());
  CheckpointReader r = lode::dem::ReadCheckpointFile(path, kIdentity);
  EXPECT_EQ(r.GetString(), "engine bytes");
  EXPECT_EQ(r.GetDouble(), 0.25);
  EXPECT_EQ(r.GetI64(), -7);
  EXPECT_TRUE(r.GetBool());
  EXPECT_TRUE(r.AtEnd());
}

TEST(CheckpointFile, EveryFlippedByteIsRefusedWithTheFileName) {
  const std::string sealed = lode::dem::SealCheckpoint(kIdentity, Payload());
  for (std::size_t k = 0; k < sealed.size(); ++k) {
    std::string bad = sealed;
    bad[k] = static_cast<char>(bad[k] ^ 0x10);
    const std::string m = Refusal(bad, kIdentity);
    EXPECT_EQ(m.rfind("the.ckpt: ", 0), 0u) << "byte " << k << ": " << m;
  }
  // A flip in the payload is caught by the checksum.
  std::string bad = sealed;
  bad[sealed.size() - 3] ^= 1;
  EXPECT_NE(Refusal(bad, kIdentity).find("checksum"), std::string::npos);
}

TEST(CheckpointFile, EveryTruncationIsRefused) {
  const std::string sealed = lode::dem::SealCheckpoint(kIdentity, Payload());
  for (std::size_t n = 0; n < sealed.size(); ++n) {
    const std::string m = Refusal(sealed.substr(0, n), kIdentity);
    EXPECT_EQ(m.rfind("the.ckpt: ", 0), 0u) << "length " << n << ": " << m;
  }
  EXPECT_NE(Refusal(sealed + "x", kIdentity).find("too long"), std::string::npos);
}

TEST(CheckpointFile, OtherRunsAndFormatsAreRefusedWithTheReason) {
  const std::string sealed = lode::dem::SealCheckpoint(kIdentity, Payload());
  const std::string other = "flow=lode\nmu_s=0.2\nseed=3\n";
  const std::string m = Refusal(sealed, other);
  EXPECT_NE(m.find("belongs to a different run (mu_s=0.3 there, mu_s=0.2 now)"), std::string::npos)
      << m;
  // A checkpoint of format 1 (lode before the checksum) began with a length-prefixed magic.
  lode::dem::CheckpointWriter old;
  old.PutString("lode-dem-run-checkpoint-v1");
  old.PutString(kIdentity);
  EXPECT_NE(Refusal(old.Bytes(), kIdentity).find("not a lode checkpoint"), std::string::npos);
  std::string v3 = sealed;
  v3[8] = 3;
  EXPECT_NE(Refusal(v3, kIdentity).find("checkpoint format 3, this lode reads format 2"),
            std::string::npos);
}

TEST(CheckpointFile, CorruptCountsAllocateNothing) {
  lode::dem::CheckpointWriter w;
  w.PutU64(std::uint64_t{1} << 60);  // an array of 2^60 doubles
  CheckpointReader r(w.Bytes(), "x.ckpt");
  try {
    (void)r.GetCount(8);
    ADD_FAILURE() << "expected a refusal";
  } catch (const CheckpointError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("x.ckpt: checkpoint is corrupt", 0), 0u) << e.what();
  }
}

TEST(CheckpointFile, ReadingAMissingOrDirectoryCheckpointNamesIt) {
  try {
    (void)lode::dem::ReadCheckpointFile(TempPath("."), kIdentity);
    ADD_FAILURE();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("is a directory, not a checkpoint"), std::string::npos)
        << e.what();
  }
}

lode::dem::RunOptions SmokeRun(const std::string& checkpoint) {
  lode::dem::RunOptions o;
  o.inertial_number = 0.1;
  o.mu_s = 0.3;
  o.fidelity = *lode::dem::FidelityPreset("smoke");
  o.seed = 3;
  o.progress_interval = 1e9;
  o.checkpoint_path = checkpoint;
  o.checkpoint_every = 500;
  return o;
}

// Cases 3 and 12: a resumed run refuses a checkpoint with a flipped byte or a cut tail, naming
// the file. (Before: the flipped byte gave a "successful" run with other results; the cut one
// "checkpoint is truncated or corrupt" without the path.)
TEST(CheckpointFile, ResumeRefusesACorruptedCheckpoint) {
  const std::string path = TempPath("run.ckpt");
  fs::remove(path);
  lode::dem::RunOptions o = SmokeRun(path);
  o.fidelity.window_end = 0.6;
  (void)lode::dem::RunSteadyState(o);
  ASSERT_TRUE(fs::exists(path));
  const std::string good = Slurp(path);
  ASSERT_GT(good.size(), 2000u);
  o.resume = true;
  std::string flipped = good;
  flipped[good.size() / 2] ^= 0x01;  // one bit in the particle data
  Spit(path, flipped);
  try {
    (void)lode::dem::RunSteadyState(o);
    ADD_FAILURE() << "a corrupted checkpoint was resumed";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()).rfind(path + ": ", 0), 0u) << e.what();
    EXPECT_NE(std::string(e.what()).find("checksum"), std::string::npos) << e.what();
  }
  Spit(path, good.substr(0, good.size() - 100));
  try {
    (void)lode::dem::RunSteadyState(o);
    ADD_FAILURE() << "a truncated checkpoint was resumed";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()).rfind(path + ": ", 0), 0u) << e.what();
    EXPECT_NE(std::string(e.what()).find("truncated"), std::string::npos) << e.what();
  }
}

}  // namespace
