// Self-describing datasets: the sidecar lists every column of its CSV with a unit
// (DatasetColumns, DatasetColumnUnit), including the run-record columns a sweep adds.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "lode/calibration/dataset.hpp"

namespace fs = std::filesystem;
namespace lc = lode::calibration;

namespace {

const std::string kFallback = "as the run record's key";

std::vector<std::string> HeaderOf(const fs::path& csv) {
  std::ifstream in(csv);
  std::string line;
  std::getline(in, line);
  std::vector<std::string> names;
  std::stringstream s(line);
  for (std::string f; std::getline(s, f, ',');) names.push_back(f);
  return names;
}

// The datasets lode ships.
std::vector<fs::path> ShippedDatasets() {
  const fs::path root(LODE_SOURCE_DIR);
  std::vector<fs::path> out = {root / "data" / "envelopes_smoke.csv"};
  // Sweep work folders (DATASET.csv.work, with their time series) are not datasets.
  for (auto it = fs::recursive_directory_iterator(root / "data" / "reference");
       it != fs::recursive_directory_iterator(); ++it) {
    if (it->is_directory() && it->path().extension() == ".work") {
      it.disable_recursion_pending();
    } else if (it->path().extension() == ".csv") {
      out.push_back(it->path());
    }
  }
  return out;
}

TEST(DatasetColumns, ListsTheDefaultHeaderThenEveryRowsExtrasInNameOrder) {
  lc::DatasetRow a;
  a.extra["zeta"] = "1";
  a.extra["alpha"] = "2";
  lc::DatasetRow b;
  b.extra["mid"] = "3";
  const auto cols = lc::DatasetColumns({a, b});
  const auto plain = lc::DatasetColumns({});
  ASSERT_EQ(cols.size(), plain.size() + 3);
  EXPECT_TRUE(std::equal(plain.begin(), plain.end(), cols.begin()));
  EXPECT_EQ(cols[plain.size()], "alpha");
  EXPECT_EQ(cols[plain.size() + 1], "mid");
  EXPECT_EQ(cols[plain.size() + 2], "zeta");
}

TEST(DatasetColumns, EveryColumnOfTheShippedDatasetsHasItsOwnUnit) {
  for (const auto& csv : ShippedDatasets()) {
    for (const auto& name : HeaderOf(csv)) {
      const std::string unit = lc::DatasetColumnUnit(name);
      EXPECT_EQ(unit.find(kFallback), std::string::npos)
          << csv.filename() << ": column " << name << " has no unit of its own";
    }
  }
}

TEST(DatasetColumns, TheShippedSidecarsDescribeEveryColumnOfTheirCsv) {
  for (const auto& csv : ShippedDatasets()) {
    std::ifstream in(lc::SidecarPath(csv.string()));
    ASSERT_TRUE(in) << csv;
    const auto j = nlohmann::json::parse(in);
    const auto& units = j.at("column_units");
    const auto header = HeaderOf(csv);
    EXPECT_EQ(j.at("columns").get<std::vector<std::string>>(), header) << csv.filename();
    for (const auto& name : header) {
      ASSERT_TRUE(units.contains(name)) << csv.filename() << ": no unit for column " << name;
      EXPECT_EQ(units.at(name).get<std::string>(), lc::DatasetColumnUnit(name)) << name;
    }
  }
}

}  // namespace
