// Dataset CSV + sidecar: round trip, atomic concurrent append, and clear errors (file, line,
// column) on malformed or physically impossible input (issue 5 item 3, issue 6 tests).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "lode/calibration/dataset.hpp"
#include "lode/calibration/synthetic.hpp"

namespace lc = lode::calibration;
namespace fs = std::filesystem;

namespace {

std::string TempDir(const std::string& name) {
  fs::path p = fs::path(LODE_TEST_BINARY_DIR) / "calibration_tmp" / name;
  fs::remove_all(p);
  fs::create_directories(p);
  return p.string();
}

std::string ReadText(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void WriteText(const std::string& path, const std::string& text) {
  std::ofstream(path) << text;
}

std::vector<lc::DatasetRow> SmallRows() {
  lc::SyntheticDatasetOptions o;
  o.inertial_numbers = {0.01, 0.1};
  o.lode_angles_deg = {-30, 0, 30};
  return lc::MakeSyntheticDataset(
      o, [](double i, double theta, bool) { return 0.4 + 0.5 * std::sqrt(i) - 0.2 * theta; });
}

lc::DatasetSidecar Sidecar() {
  lc::DatasetSidecar s;
  s.FillMachineInfo();
  s.fidelity = "synthetic";
  s.command = "test_dataset";
  return s;
}

// Writes a valid dataset + sidecar and returns the CSV path.
std::string WriteGood(const std::string& dir) {
  const std::string csv = dir + "/good.csv";
  lc::WriteDatasetCsv(csv, SmallRows());
  lc::WriteDatasetSidecar(lc::SidecarPath(csv), Sidecar());
  return csv;
}

// Replaces field `column` of data row `row` (0-based, after the header) in CSV text without
// quoted commas; returns the 1-based character column where the field starts.
int ReplaceField(std::string* text, int row, const std::string& column, const std::string& value) {
  std::vector<std::string> lines;
  std::stringstream ss(*text);
  for (std::string l; std::getline(ss, l);) lines.push_back(l);
  auto split = [](const std::string& l) {
    std::vector<std::string> f;
    std::stringstream ls(l);
    for (std::string x; std::getline(ls, x, ',');) f.push_back(x);
    if (!l.empty() && l.back() == ',') f.push_back("");
    return f;
  };
  auto head = split(lines[0]);
  auto fields = split(lines[row + 1]);
  size_t k = 0;
  while (k < head.size() && head[k] != column) ++k;
  EXPECT_LT(k, head.size()) << column;
  int char_col = 1;
  for (size_t i = 0; i < k; ++i) char_col += static_cast<int>(fields[i].size()) + 1;
  fields[k] = value;
  std::string joined;
  for (size_t i = 0; i < fields.size(); ++i) joined += (i ? "," : "") + fields[i];
  lines[row + 1] = joined;
  text->clear();
  for (auto& l : lines) *text += l + "\n";
  return char_col;
}

// Expects LoadDataset to throw a DatasetError at (line, column) naming `column_name`.
void ExpectError(const std::string& csv, int line, int column, const std::string& column_name,
                 const std::string& fragment) {
  try {
    lc::LoadDataset(csv);
    FAIL() << "no error for " << fragment;
  } catch (const lc::DatasetError& e) {
    EXPECT_EQ(e.File(), csv);
    EXPECT_EQ(e.Line(), line) << e.what();
    if (column >= 0) {
      EXPECT_EQ(e.Column(), column) << e.what();
    }
    EXPECT_EQ(e.ColumnName(), column_name) << e.what();
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
    EXPECT_EQ(std::string(e.what()).rfind(csv + ":" + std::to_string(line), 0), 0u) << e.what();
  }
}

}  // namespace

TEST(Dataset, RoundTripIsExact) {
  const std::string dir = TempDir("roundtrip");
  const auto rows = SmallRows();
  const std::string csv = dir + "/d.csv";
  for (const auto& r : rows) lc::AppendDatasetRow(csv, r);
  lc::WriteDatasetSidecar(lc::SidecarPath(csv), Sidecar());
  const lc::Dataset ds = lc::LoadDataset(csv);
  ASSERT_EQ(ds.rows.size(), rows.size());
  ASSERT_TRUE(ds.sidecar.has_value());
  EXPECT_EQ(ds.sidecar->command, "test_dataset");
  EXPECT_EQ(ds.sidecar->schema_version, lc::kDatasetSchemaVersion);
  for (size_t i = 0; i < rows.size(); ++i) {
    EXPECT_EQ(ds.rows[i].flow, rows[i].flow);
    EXPECT_EQ(ds.rows[i].mu, rows[i].mu);  // shortest round-trip formatting: bit exact
    EXPECT_EQ(ds.rows[i].lode_angle_stress_deg, rows[i].lode_angle_stress_deg);
    EXPECT_EQ(ds.rows[i].stress, rows[i].stress);
    EXPECT_EQ(ds.rows[i].seed, rows[i].seed);
    EXPECT_EQ(ds.rows[i].source_line, static_cast<int>(i) + 2);
    EXPECT_EQ(std::isnan(ds.rows[i].inertial_number_gamma), !rows[i].IsSimpleShear());
  }
  EXPECT_EQ(ds.rows.back().Flow().DatasetKey(), "simple-shear");
  EXPECT_EQ(ds.rows.front().Flow().DatasetKey(), "theta_D=-30.000000");
}

// The sidecar sits under the dataset's stem (DATA.csv -> DATA.json, docs/conventions.md §6);
// one under the older name DATA.csv.json is still found.
TEST(Dataset, SidecarNameAndOlderName) {
  EXPECT_EQ(lc::SidecarPath("data/envelopes.csv"), "data/envelopes.json");
  EXPECT_EQ(lc::SidecarPath("runs.dat"), "runs.dat.json");
  const std::string dir = TempDir("sidecar_name");
  const std::string csv = WriteGood(dir);
  EXPECT_TRUE(fs::exists(dir + "/good.json"));
  lc::DatasetLoadOptions o;
  o.require_sidecar = true;
  EXPECT_TRUE(lc::LoadDataset(csv, o).sidecar.has_value());
  fs::rename(dir + "/good.json", dir + "/good.csv.json");
  EXPECT_TRUE(lc::LoadDataset(csv, o).sidecar.has_value());
  fs::remove(dir + "/good.csv.json");
  EXPECT_THROW(lc::LoadDataset(csv, o), lc::DatasetError);
}

TEST(Dataset, QuotedFieldsFailedRowsAndExtras) {
  const std::string dir = TempDir("quoted");
  const std::string csv = dir + "/d.csv";
  auto row = SmallRows()[0];
  row.fidelity = "quick,particles=500";
  row.extra["note"] = "say \"hi\"";
  lc::AppendDatasetRow(csv, row);
  lc::DatasetRow failed;
  failed.flow = "lode";
  failed.mu_s = 0.1;
  failed.inertial_number_target = 0.1;
  failed.strain_rate = 1e-3;
  failed.target_pressure = 1e-5;
  failed.lode_angle_rate_deg = 15;
  failed.fidelity = "quick";
  failed.status = "failed";
  failed.error = "blow-up at step 120,\nNaN force";
  failed.extra["note"] = "";
  lc::AppendDatasetRow(csv, failed);
  lc::DatasetLoadOptions opt;
  opt.require_sidecar = false;
  const auto ds = lc::LoadDataset(csv, opt);
  ASSERT_EQ(ds.rows.size(), 1u);
  ASSERT_EQ(ds.failed.size(), 1u);
  EXPECT_EQ(ds.rows[0].fidelity, "quick,particles=500");
  EXPECT_EQ(ds.rows[0].extra.at("note"), "say \"hi\"");
  EXPECT_EQ(ds.failed[0].error, "blow-up at step 120,\nNaN force");
  EXPECT_TRUE(std::isnan(ds.failed[0].mu));
  // A row with a column the existing header lacks is refused.
  row.extra["other"] = "x";
  EXPECT_THROW(lc::AppendDatasetRow(csv, row), lc::DatasetError);
}

TEST(Dataset, ConcurrentAppendsAllLand) {
  const std::string dir = TempDir("concurrent");
  const std::string csv = dir + "/d.csv";
  const auto rows = SmallRows();
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&, t] {
      for (int i = 0; i < 5; ++i) {
        auto r = rows[(t * 5 + i) % rows.size()];
        char id[32];
        std::snprintf(id, sizeof(id), "t%d_%d", t,
                      i);  // (GCC 12 -Wrestrict false positive on "t" + to_string)
        r.point_id = id;
        lc::AppendDatasetRow(csv, r);
      }
    });
  }
  for (auto& th : threads) th.join();
  lc::DatasetLoadOptions opt;
  opt.require_sidecar = false;
  EXPECT_EQ(lc::LoadDataset(csv, opt).rows.size(), 20u);
  for (const auto& e : fs::directory_iterator(dir)) {
    EXPECT_EQ(e.path().string().find(".tmp."), std::string::npos) << "leftover " << e.path();
  }
}

TEST(Dataset, HeaderOnlyFileIsAValidEmptyDataset) {
  // A sweep writes the header before its first point finishes.
  const std::string dir = TempDir("header_only");
  const std::string csv = dir + "/d.csv";
  lc::WriteDatasetCsv(csv, {});
  lc::WriteDatasetSidecar(lc::SidecarPath(csv), Sidecar());
  const auto ds = lc::LoadDataset(csv);
  EXPECT_TRUE(ds.rows.empty());
  EXPECT_EQ(ds.header.size(),
            lc::DatasetRequiredColumns().size() + lc::DatasetOptionalColumns().size());
  lc::AppendDatasetRow(csv, SmallRows()[0]);
  EXPECT_EQ(lc::LoadDataset(csv).rows.size(), 1u);
}

TEST(Dataset, RefusesToAppendInvalidRow) {
  const std::string dir = TempDir("refuse");
  auto r = SmallRows()[0];
  r.pressure = -1e-5;
  EXPECT_THROW(lc::AppendDatasetRow(dir + "/d.csv", r), lc::DatasetError);
  EXPECT_FALSE(fs::exists(dir + "/d.csv"));
}

TEST(DatasetErrors, MissingColumn) {
  const std::string dir = TempDir("missing_col");
  const std::string csv = WriteGood(dir);
  std::string text = ReadText(csv);
  text.replace(text.find(",mu_stderr,"), 11, ",mu_stderrX,");
  WriteText(csv, text);
  ExpectError(csv, 1, -1, "mu_stderr", "required column missing");
}

TEST(DatasetErrors, NaNValue) {
  const std::string dir = TempDir("nan");
  const std::string csv = WriteGood(dir);
  std::string text = ReadText(csv);
  const int col = ReplaceField(&text, 2, "mu", "nan");
  WriteText(csv, text);
  ExpectError(csv, 4, col, "mu", "NaN");
}

TEST(DatasetErrors, NegativePressure) {
  const std::string dir = TempDir("negp");
  const std::string csv = WriteGood(dir);
  std::string text = ReadText(csv);
  const int col = ReplaceField(&text, 0, "pressure", "-1e-05");
  WriteText(csv, text);
  ExpectError(csv, 2, col, "pressure", "must be > 0");
}

TEST(DatasetErrors, NotANumberAndFieldCount) {
  const std::string dir = TempDir("nan2");
  const std::string csv = WriteGood(dir);
  std::string text = ReadText(csv);
  const int col = ReplaceField(&text, 1, "volume_fraction", "0.6x");
  WriteText(csv, text);
  ExpectError(csv, 3, col, "volume_fraction", "is not a number");
  text = ReadText(csv);
  text.insert(text.find('\n') + 1, "lode,0.3\n");
  WriteText(csv, text);
  ExpectError(csv, 2, -1, "", "row has 2 fields");
}

TEST(DatasetErrors, CompressionPositiveStressIsCaught) {
  const std::string dir = TempDir("sign");
  const std::string csv = dir + "/d.csv";
  auto rows = SmallRows();
  for (auto& v : rows[1].stress) v = -v;  // Π = −T written by mistake
  std::string text = lc::FormatDatasetHeader();
  for (const auto& r : rows) text += lc::FormatDatasetRow(r);
  WriteText(csv, text);
  lc::WriteDatasetSidecar(lc::SidecarPath(csv), Sidecar());
  ExpectError(csv, 3, -1, "stress_xx", "tension positive");
}

TEST(DatasetErrors, MirroredLodeAngleIsCaught) {
  const std::string dir = TempDir("mirror");
  const std::string csv = WriteGood(dir);
  std::string text = ReadText(csv);
  // Row 0 is TXC (θ_σ = −30°); claiming +30° (the mirror-image convention) must fail.
  const int col = ReplaceField(&text, 0, "lode_angle_stress_deg", "30");
  WriteText(csv, text);
  ExpectError(csv, 2, col, "lode_angle_stress_deg", "disagrees");
}

TEST(DatasetErrors, LodeAngleOutOfRange) {
  const std::string dir = TempDir("range");
  const std::string csv = WriteGood(dir);
  std::string text = ReadText(csv);
  const int col = ReplaceField(&text, 0, "lode_angle_rate_deg", "45");
  WriteText(csv, text);
  ExpectError(csv, 2, col, "lode_angle_rate_deg", "[-30, 30]");
}

TEST(DatasetErrors, WrongSchemaVersion) {
  const std::string dir = TempDir("schema");
  const std::string csv = WriteGood(dir);
  const std::string sc = lc::SidecarPath(csv);
  std::string text = ReadText(sc);
  const auto pos = text.find("\"schema_version\": 1");
  ASSERT_NE(pos, std::string::npos);
  text.replace(pos, 19, "\"schema_version\": 7");
  WriteText(sc, text);
  int line = 1;
  for (size_t i = 0; i < pos; ++i) line += text[i] == '\n';
  try {
    lc::LoadDataset(csv);
    FAIL();
  } catch (const lc::DatasetError& e) {
    EXPECT_EQ(e.File(), sc);
    EXPECT_EQ(e.Line(), line) << e.what();
    EXPECT_GT(e.Column(), 0);
    EXPECT_EQ(e.ColumnName(), "schema_version");
    EXPECT_NE(std::string(e.what()).find("unsupported dataset schema version 7"),
              std::string::npos);
  }
}

TEST(DatasetErrors, MissingOrBrokenSidecar) {
  const std::string dir = TempDir("sidecar");
  const std::string csv = WriteGood(dir);
  fs::remove(lc::SidecarPath(csv));
  EXPECT_THROW(lc::LoadDataset(csv), lc::DatasetError);
  WriteText(lc::SidecarPath(csv), "{\n  \"schema\": \"lode-dataset\",\n  oops\n}\n");
  try {
    lc::LoadDataset(csv);
    FAIL();
  } catch (const lc::DatasetError& e) {
    EXPECT_EQ(e.Line(), 3) << e.what();
    EXPECT_NE(std::string(e.what()).find("invalid JSON"), std::string::npos);
  }
  EXPECT_THROW(lc::LoadDataset(dir + "/absent.csv"), lc::DatasetError);
}

TEST(Dataset, RowFromRunRecord) {
  const auto ref = SmallRows()[4];
  std::ostringstream j;
  j.precision(17);
  j << "{\"flow\":\"" << ref.flow << "\",\"mu_s\":" << ref.mu_s
    << ",\"inertial_number_target\":" << ref.inertial_number_target
    << ",\"strain_rate\":" << ref.strain_rate << ",\"target_pressure\":" << ref.target_pressure
    << ",\"lode_angle_rate_deg\":" << ref.lode_angle_rate_deg << ",\"mu\":" << ref.mu
    << ",\"mu_stderr\":" << ref.mu_stderr << ",\"pressure\":" << ref.pressure
    << ",\"pressure_stderr\":" << ref.pressure_stderr
    << ",\"inertial_number\":" << ref.inertial_number << ",\"inertial_number_gamma\":null"
    << ",\"lode_angle_stress_deg\":" << ref.lode_angle_stress_deg
    << ",\"lode_angle_stress_stderr_deg\":0.2,\"misalignment_deg\":0.5"
    << ",\"volume_fraction\":0.58,\"coordination\":4.1,\"particles\":1000,\"steps\":5000"
    << ",\"strain_window\":1.5,\"wall_seconds\":3.5,\"particle_steps_per_second\":1.4e6"
    << ",\"seed\":3,\"fidelity\":\"smoke\",\"version\":\"x\",\"command\":\"lode dem run\""
    << ",\"stress\":[";
  const auto& s = ref.stress;
  const double full[9] = {s[0], s[5], s[4], s[5], s[1], s[3], s[4], s[3], s[2]};
  for (int k = 0; k < 9; ++k) j << (k ? "," : "") << full[k];
  j << "],\"stress_stderr\":[[1e-8,0,0],[0,1e-8,0],[0,0,1e-8]]}";
  const auto row = lc::DatasetRowFromRunRecord(j.str(), "record.json");
  EXPECT_EQ(row.mu, ref.mu);
  EXPECT_EQ(row.particles, 1000);
  EXPECT_EQ(row.fidelity, "smoke");
  for (int k = 0; k < 6; ++k) EXPECT_DOUBLE_EQ(row.stress[k], ref.stress[k]);
  EXPECT_EQ(row.stress_stderr[lc::kXX], 1e-8);
  std::string col, err;
  EXPECT_TRUE(lc::ValidateDatasetRow(row, {}, &col, &err)) << col << ": " << err;
  std::string bad = j.str();
  bad.replace(bad.find("\"mu_stderr\""), 11, "\"mu_stderrX\"");
  try {
    lc::DatasetRowFromRunRecord(bad, "record.json");
    FAIL();
  } catch (const lc::DatasetError& e) {
    EXPECT_EQ(e.ColumnName(), "mu_stderr");
  }
}

// The sidecar names its dataset and puts the provenance first: the command line, then the code
// version, before the long config and column list.
TEST(Dataset, SidecarNamesItsDatasetAndStartsWithItsCommand) {
  const std::string dir = TempDir("sidecar_order");
  const std::string csv = dir + "/named.csv";
  lc::WriteDatasetCsv(csv, SmallRows());
  lc::DatasetSidecar s = Sidecar();
  s.dataset_file = "named.csv";
  lc::WriteDatasetSidecar(lc::SidecarPath(csv), s);
  std::ifstream in(lc::SidecarPath(csv));
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto at = [&](const char* key) { return text.find(std::string("\"") + key + "\""); };
  ASSERT_NE(at("command"), std::string::npos);
  EXPECT_LT(at("dataset"), at("command"));
  EXPECT_LT(at("command"), at("code_version"));
  EXPECT_LT(at("code_version"), at("config"));
  EXPECT_LT(at("config"), at("columns"));
  const lc::Dataset ds = lc::LoadDataset(csv);
  ASSERT_TRUE(ds.sidecar.has_value());
  EXPECT_EQ(ds.sidecar->dataset_file, "named.csv");
  EXPECT_EQ(ds.sidecar->command, "test_dataset");
}
