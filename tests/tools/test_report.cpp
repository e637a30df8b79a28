// `lode report` end to end (issue 7): the report folder holds README.md with the figures, the
// conventions and the dataset's provenance, and its fit tables match a golden file.
//
// Golden file: tests/tools/golden/report_tables.md, the tables section of the report of a
// noisy synthetic dataset that `lode synthetic-dataset` makes (seeded, deterministic). It is
// regenerated, never typed, by running this test with LODE_UPDATE_GOLDEN=1 (then review the diff).
// Comparison: the text between numbers must match exactly; each number within
// |a − b| <= kAbsTol + kRelTol |b| (fits converge to ~1e-10 relative; the tolerance allows for
// other compilers/BLAS and Debug builds, and is far below any change a reader would notice).
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <string>
#include <vector>

#include "test_plot_support.hpp"

namespace {

namespace fs = std::filesystem;
using lode::testing::FreshDir;
using lode::testing::LodeCommand;
using lode::testing::Quoted;
using lode::testing::ReadTextFile;
using lode::testing::RunCommand;

constexpr double kRelTol = 1e-4;
constexpr double kAbsTol = 1e-7;

const fs::path kGolden =
    fs::path(LODE_SOURCE_DIR) / "tests" / "tools" / "golden" / "report_tables.md";

// One μ_s, four I, five θ_D + simple shear, noise N(0, se) with seed 7.
fs::path MakeDataset(const fs::path& dir) {
  const fs::path csv = dir / "data.csv";
  const auto r =
      RunCommand(LodeCommand() + " synthetic-dataset --out " + Quoted(csv) +
                 " --mu-s 0.3 --noise --seed 7 --model-out " + Quoted(dir / "model.json"));
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return csv;
}

std::string TablesOf(const std::string& report) {
  const std::string begin = "<!-- lode-report-tables:begin -->";
  const std::string end = "<!-- lode-report-tables:end -->";
  const auto b = report.find(begin);
  const auto e = report.find(end);
  if (b == std::string::npos || e == std::string::npos || e < b) return {};
  return report.substr(b, e + end.size() - b);
}

struct Tokens {
  std::vector<std::string> text;  // text between numbers (size = numbers + 1)
  std::vector<double> numbers;
};

Tokens Tokenize(const std::string& s) {
  static const std::regex kNumber(R"([-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?)");
  Tokens t;
  std::size_t last = 0;
  for (auto it = std::sregex_iterator(s.begin(), s.end(), kNumber); it != std::sregex_iterator();
       ++it) {
    t.text.push_back(s.substr(last, static_cast<std::size_t>(it->position()) - last));
    t.numbers.push_back(std::stod(it->str()));
    last = static_cast<std::size_t>(it->position() + it->length());
  }
  t.text.push_back(s.substr(last));
  return t;
}

TEST(Report, TablesMatchGolden) {
  const auto dir = FreshDir("report_golden");
  const auto csv = MakeDataset(dir);
  const auto r = RunCommand(LodeCommand() + " report --data " + Quoted(csv) + " --model-file " +
                            Quoted(dir / "model.json") + " --out-dir " + Quoted(dir / "report") +
                            " --no-figures");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string tables = TablesOf(ReadTextFile(dir / "report" / "README.md"));
  ASSERT_FALSE(tables.empty()) << "no tables section in the report";
  if (const char* update = std::getenv("LODE_UPDATE_GOLDEN"); update != nullptr && *update == '1') {
    std::ofstream(kGolden) << tables << '\n';
    GTEST_SKIP() << "golden file rewritten: " << kGolden << " (review the diff)";
  }
  ASSERT_TRUE(fs::exists(kGolden)) << kGolden << " missing; run with LODE_UPDATE_GOLDEN=1";
  std::string golden = ReadTextFile(kGolden);
  if (!golden.empty() && golden.back() == '\n') golden.pop_back();
  const Tokens got = Tokenize(tables), want = Tokenize(golden);
  ASSERT_EQ(got.numbers.size(), want.numbers.size()) << "table layout changed:\n" << tables;
  for (std::size_t i = 0; i < want.text.size(); ++i)
    ASSERT_EQ(got.text[i], want.text[i]) << "text differs before number " << i;
  int bad = 0;
  for (std::size_t i = 0; i < want.numbers.size(); ++i) {
    const double a = got.numbers[i], b = want.numbers[i];
    if (std::abs(a - b) > kAbsTol + kRelTol * std::abs(b)) {
      ADD_FAILURE() << "number " << i << " after '" << want.text[i] << "': got " << a << ", golden "
                    << b;
      if (++bad > 10) break;
    }
  }
}

TEST(Report, HasProvenanceConventionsAndFigures) {
  if (!lode::testing::MatplotlibAvailable()) GTEST_SKIP() << lode::testing::kNoMatplotlib;
  const auto dir = FreshDir("report_full");
  const auto csv = MakeDataset(dir);
  const auto r = RunCommand(LodeCommand() + " report --data " + Quoted(csv) + " --model-file " +
                            Quoted(dir / "model.json") + " --out-dir " + Quoted(dir / "report"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string md = ReadTextFile(dir / "report" / "README.md");
  EXPECT_NE(md.find("lode synthetic-dataset"), std::string::npos);  // the sidecar's command
  EXPECT_NE(md.find("| fidelity | synthetic |"), std::string::npos);
  EXPECT_NE(md.find("**This dataset is synthetic**"), std::string::npos);
  EXPECT_NE(md.find("## Conventions"), std::string::npos);
  EXPECT_NE(md.find("## Model file"), std::string::npos);
  EXPECT_NE(md.find(" report --data "), std::string::npos);  // the report's own command
  for (const std::string stem : {"envelope_polar_mus0.3", "mu_of_I_mus0.3", "mu_of_theta_mus0.3",
                                 "psi_of_I", "codirectionality"}) {
    const std::string rel = "figures/" + stem + ".png";
    EXPECT_NE(md.find("](" + rel + ")"), std::string::npos) << stem;
    const auto png = dir / "report" / rel;
    ASSERT_TRUE(fs::exists(png)) << png;
    EXPECT_GT(fs::file_size(png), 10000u) << png;
  }
}

TEST(Report, MissingModelFileIsAUsageError) {
  const auto dir = FreshDir("report_nomodel");
  const auto csv = MakeDataset(dir);
  const auto r = RunCommand(LodeCommand() + " report --data " + Quoted(csv) + " --model-file " +
                            Quoted(dir / "absent.json") + " --out-dir " + Quoted(dir / "report") +
                            " --no-figures");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_FALSE(fs::exists(dir / "report"));
  EXPECT_NE(r.err.find("absent.json"), std::string::npos) << r.err;
}

}  // namespace
