// lode::io (file_io.hpp): atomic writes, bounded reads, output probes, locks, list and number
// parsing (docs/reliability.md).
#include "lode/constitutive/file_io.hpp"

#include <gtest/gtest.h>
#include <sys/resource.h>
#include <unistd.h>

#include <csignal>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>

namespace fs = std::filesystem;
using lode::io::FileError;

namespace {

fs::path Scratch(const std::string& name) {
  const fs::path dir = fs::path(LODE_TEST_BINARY_DIR) / "file_io_scratch" / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

std::string Slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

int CountEntries(const fs::path& dir) {
  int n = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir)) ++n;
  return n;
}

std::string MessageOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const FileError& e) {
    return e.what();
  }
  return "(no error)";
}

}  // namespace

TEST(FileIo, AtomicWriteCreatesAndReplacesLeavingNoTemporary) {
  const fs::path dir = Scratch("write");
  const std::string p = (dir / "out.txt").string();
  lode::io::WriteFileAtomic(p, "first\n");
  EXPECT_EQ(Slurp(p), "first\n");
  lode::io::WriteFileAtomic(p, std::string(100000, 'x'));
  EXPECT_EQ(Slurp(p), std::string(100000, 'x'));
  lode::io::WriteFileAtomic(p, "");
  EXPECT_EQ(Slurp(p), "");
  EXPECT_EQ(CountEntries(dir), 1);
}

TEST(FileIo, AtomicWriteIntoMissingFolderNamesTheFile) {
  const fs::path dir = Scratch("missing");
  const std::string p = (dir / "no" / "out.txt").string();
  const std::string m = MessageOf([&] { lode::io::WriteFileAtomic(p, "x"); });
  EXPECT_EQ(m.rfind(p + ": ", 0), 0u) << m;
  EXPECT_FALSE(fs::exists(dir / "no"));
}

TEST(FileIo, AtomicWriteOverADirectoryIsRefused) {
  const fs::path dir = Scratch("overdir");
  fs::create_directories(dir / "d");
  const std::string m = MessageOf([&] { lode::io::WriteFileAtomic((dir / "d").string(), "x"); });
  EXPECT_NE(m.find("is a directory"), std::string::npos) << m;
}

// A full disk, simulated by the file-size limit (write() fails with EFBIG past it): the command
// must fail, name the file, keep the old contents and leave no temporary file.
TEST(FileIo, AtomicWriteFailingMidwayLeavesOldContentsAndNoTemporary) {
  const fs::path dir = Scratch("full");
  const std::string p = (dir / "out.txt").string();
  lode::io::WriteFileAtomic(p, "old contents\n");
  struct rlimit old {};
  ASSERT_EQ(::getrlimit(RLIMIT_FSIZE, &old), 0);
  auto* previous = std::signal(SIGXFSZ, SIG_IGN);
  struct rlimit small = old;
  small.rlim_cur = 4096;
  ASSERT_EQ(::setrlimit(RLIMIT_FSIZE, &small), 0);
  const std::string m = MessageOf([&] { lode::io::WriteFileAtomic(p, std::string(65536, 'y')); });
  ::setrlimit(RLIMIT_FSIZE, &old);
  std::signal(SIGXFSZ, previous);
  EXPECT_EQ(m.rfind(p + ": write failed", 0), 0u) << m;
  EXPECT_EQ(Slurp(p), "old contents\n");
  EXPECT_EQ(CountEntries(dir), 1);
}

TEST(FileIo, ReadFileRefusesDirectoriesDevicesAndOversizedFiles) {
  const fs::path dir = Scratch("read");
  const std::string p = (dir / "in.txt").string();
  lode::io::WriteFileAtomic(p, "0123456789");
  EXPECT_EQ(lode::io::ReadFile(p, 10), "0123456789");
  std::string m = MessageOf([&] { lode::io::ReadFile(p, 9, "model file"); });
  EXPECT_NE(m.find("model file is 10 bytes, above the limit of 9 bytes"), std::string::npos) << m;
  m = MessageOf([&] { lode::io::ReadFile(dir.string(), 100, "dataset file"); });
  EXPECT_EQ(m, dir.string() + ": is a directory, not a dataset file");
  m = MessageOf([&] { lode::io::ReadFile("/dev/zero", 1u << 30, "dataset file"); });
  EXPECT_NE(m.find("/dev/zero: is not a regular file"), std::string::npos) << m;
  m = MessageOf([&] { lode::io::ReadFile((dir / "nope").string(), 100, "model file"); });
  EXPECT_NE(m.find("nope: cannot open model file: no such file"), std::string::npos) << m;
  std::string text = "unchanged";
  EXPECT_FALSE(lode::io::ReadFileIfExists((dir / "nope").string(), 100, &text));
  EXPECT_TRUE(text.empty());
  EXPECT_TRUE(lode::io::ReadFileIfExists(p, 100, &text));
  EXPECT_EQ(text, "0123456789");
}

TEST(FileIo, ReadFileOfAFifoIsRefusedWithoutBlocking) {
  const fs::path dir = Scratch("fifo");
  const std::string p = (dir / "pipe").string();
  ASSERT_EQ(::mkfifo(p.c_str(), 0600), 0);
  const std::string m = MessageOf([&] { lode::io::ReadFile(p, 100); });
  EXPECT_NE(m.find("is not a regular file"), std::string::npos) << m;
}

TEST(FileIo, ProbeOutputFindsUnwritableOutputsBeforeWork) {
  const fs::path dir = Scratch("probe");
  EXPECT_NO_THROW(lode::io::ProbeOutput((dir / "out.json").string()));
  EXPECT_EQ(CountEntries(dir), 0);  // the probe file is removed again
  std::string m = MessageOf([&] { lode::io::ProbeOutput((dir / "none" / "out.json").string()); });
  EXPECT_NE(m.find("folder " + (dir / "none").string() + " does not exist"), std::string::npos)
      << m;
  lode::io::WriteFileAtomic((dir / "file").string(), "x");
  m = MessageOf([&] { lode::io::ProbeOutput((dir / "file" / "out.json").string()); });
  EXPECT_NE(m.find("is not a folder"), std::string::npos) << m;
  m = MessageOf([&] { lode::io::ProbeOutput(dir.string()); });
  EXPECT_NE(m.find("is a directory"), std::string::npos) << m;
  if (::geteuid() != 0) {  // root writes anywhere
    fs::create_directories(dir / "ro");
    fs::permissions(dir / "ro", fs::perms::owner_read | fs::perms::owner_exec);
    m = MessageOf([&] { lode::io::ProbeOutput((dir / "ro" / "out.json").string()); });
    EXPECT_NE(m.find("cannot write in folder"), std::string::npos) << m;
    fs::permissions(dir / "ro", fs::perms::owner_all);
  }
  m = MessageOf([&] { lode::io::ProbeOutput("/proc/version"); });
  EXPECT_NE(m, "(no error)");
}

TEST(FileIo, FileLockIsExclusive) {
  const fs::path dir = Scratch("lock");
  const std::string p = (dir / "lock").string();
  {
    lode::io::FileLock a(p);
    const std::string m = MessageOf([&] { lode::io::FileLock b(p, /*wait=*/false); });
    EXPECT_EQ(m, p + ": is locked by another process");
  }
  EXPECT_NO_THROW(lode::io::FileLock c(p, /*wait=*/false));
}

TEST(FileIo, OutputFolderIsRemovedWhenTheCommandFails) {
  const fs::path dir = Scratch("folder");
  {
    lode::io::OutputFolder f((dir / "a" / "b").string());
    EXPECT_TRUE(fs::is_directory(dir / "a" / "b"));
  }
  EXPECT_FALSE(fs::exists(dir / "a"));
  {
    lode::io::OutputFolder f((dir / "a" / "b").string());
    f.Keep();
  }
  EXPECT_TRUE(fs::is_directory(dir / "a" / "b"));
  {
    // A folder that existed before is never removed; one that got files is kept.
    lode::io::OutputFolder f((dir / "a" / "b" / "c").string());
    lode::io::WriteFileAtomic((dir / "a" / "b" / "c" / "x").string(), "x");
  }
  EXPECT_TRUE(fs::exists(dir / "a" / "b" / "c" / "x"));
  lode::io::WriteFileAtomic((dir / "plain").string(), "x");
  const std::string m = MessageOf([&] { lode::io::OutputFolder f((dir / "plain").string()); });
  EXPECT_NE(m.find("exists and is not a folder"), std::string::npos) << m;
}

TEST(FileIo, SplitListTrimsAndKeepsEmptyItems) {
  using V = std::vector<std::string>;
  EXPECT_EQ(lode::io::SplitList(""), V{});
  EXPECT_EQ(lode::io::SplitList("a"), V{"a"});
  EXPECT_EQ(lode::io::SplitList(" a ,b\t,\r c "), (V{"a", "b", "c"}));
  EXPECT_EQ(lode::io::SplitList("a,,b,"), (V{"a", "", "b", ""}));
  EXPECT_EQ(lode::io::SplitList("a;b", ';'), (V{"a", "b"}));
}

TEST(FileIo, ParseNumberAcceptsSubnormalsAndRefusesOverflow) {
  double v = 0.0;
  std::string why;
  EXPECT_TRUE(lode::io::ParseNumber("4.9e-324", &v, &why));
  EXPECT_GT(v, 0.0);
  EXPECT_TRUE(lode::io::ParseNumber("-2.5e3", &v));
  EXPECT_EQ(v, -2500.0);
  EXPECT_TRUE(lode::io::ParseNumber("inf", &v));
  EXPECT_FALSE(lode::io::ParseNumber("1e400", &v, &why));
  EXPECT_EQ(why, "is out of the range of a double");
  EXPECT_FALSE(lode::io::ParseNumber("1e-400", &v, &why));
  EXPECT_NE(why.find("underflows"), std::string::npos);
  for (const char* bad : {"", " 1", "1 ", "1x", "x", "0x10", "1,2", "--1"}) {
    EXPECT_FALSE(lode::io::ParseNumber(bad, &v, &why)) << bad;
  }
  EXPECT_FALSE(lode::io::ParseNumber(std::string_view("1\0", 2), &v));
}

TEST(FileIo, ExcerptCutsAtEightyCharacters) {
  EXPECT_EQ(lode::io::Excerpt("short"), "short");
  const std::string longer(10'000'000, 'z');
  const std::string e = lode::io::Excerpt(longer);
  EXPECT_EQ(e.substr(0, 80), std::string(80, 'z'));
  EXPECT_LT(e.size(), 120u);
  EXPECT_EQ(lode::io::Excerpt(std::string("a\nb\0c", 5)), "a?b?c");
}

// nlohmann quotes the token it was reading when it failed ("last read: '...'"), which can be a
// whole long string value of the input (a fuzzing finding of the sidecar reader): the quote is
// cut like any echoed input, the rest of the message kept.
TEST(FileIo, LibraryMessageQuotesAtMostEightyCharactersOfTheInput) {
  const std::string head =
      "[json.exception.parse_error.101] parse error at line 10, column 0: syntax error while "
      "parsing value - invalid string: control character U+000A (LF) must be escaped; last read: '";
  const std::string what = head + "\"" + std::string(5000, 'x') + "<U+000A>'";
  const std::string clean = lode::io::WithoutLibraryTag(what);
  EXPECT_EQ(clean.rfind("parse error at line 10, column 0: syntax error", 0), 0u) << clean;
  EXPECT_LT(clean.size(), 300u) << clean;
  EXPECT_NE(clean.find("last read: '\"xxxx"), std::string::npos) << clean;
  EXPECT_NE(clean.find("(5009 characters)'"), std::string::npos) << clean;
  // A message without a quote is only untagged.
  EXPECT_EQ(lode::io::WithoutLibraryTag("[json.exception.type_error.302] type must be number"),
            "type must be number");
}
