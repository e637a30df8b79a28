// `lode fit` end to end: a dataset made by `lode synthetic-dataset` (recorded command in its
// sidecar), fitted, the model file reloaded and checked against the data with the testing
// helper; bad arguments and bad files give exit codes 2 and 1 with one clear line.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "lode/calibration/dataset.hpp"
#include "lode/calibration/testing.hpp"
#include "lode/constitutive/model_file.hpp"

namespace fs = std::filesystem;

namespace {

struct Run {
  int status = -1;
  std::string output;  // stdout + stderr
};

Run Lode(const std::string& args) {
#ifdef LODE_EXECUTABLE
  Run r;
  const std::string cmd = std::string("\"") + LODE_EXECUTABLE + "\" " + args + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return r;
  std::array<char, 4096> buf{};
  size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) r.output.append(buf.data(), n);
  const int st = pclose(p);
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
#else
  (void)args;
  return {};
#endif
}

std::string Dir() {
  fs::path p = fs::path(LODE_TEST_BINARY_DIR) / "calibration_tmp" / "cli";
  fs::create_directories(p);
  return p.string();
}

}  // namespace

class FitCli : public ::testing::Test {
 protected:
  void SetUp() override {
#ifndef LODE_EXECUTABLE
    GTEST_SKIP() << "the lode executable is not built in this configuration";
#endif
    dir_ = Dir();
    csv_ = dir_ + "/synthetic.csv";
    const auto r = Lode("synthetic-dataset --out " + csv_ + " --noise --seed 5");
    ASSERT_EQ(r.status, 0) << r.output;
  }
  std::string dir_, csv_;
};

TEST_F(FitCli, FitsWritesLoadableModelAndReports) {
  const std::string model = dir_ + "/model.json";
  const auto r = Lode("fit --data " + csv_ + " --out " + model + " --report " + dir_ +
                      "/report.md --json " + dir_ + "/report.json");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("rank model"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("model file: " + model), std::string::npos) << r.output;
  const auto m = lode::constitutive::LoadModelFile(model);
  EXPECT_NE(m.provenance_json.find("synthetic-dataset"), std::string::npos)
      << "the dataset's command is recorded in the model's provenance";
  EXPECT_NE(m.provenance_json.find("lode fit"), std::string::npos);
  // `lode eval --model` loads the fitted file directly (TXC flow at I ~ 0.03).
  const auto ev = Lode("eval --model-file " + model +
                       " --strain-rate -0.0001,0.00005,0.00005,0,0,0 --pressure 1e-5");
  EXPECT_EQ(ev.status, 0) << ev.output;
  EXPECT_NE(ev.output.find("\"mu\""), std::string::npos) << ev.output;
  EXPECT_TRUE(fs::file_size(dir_ + "/report.md") > 1000);
  EXPECT_TRUE(fs::file_size(dir_ + "/report.json") > 1000);
  // The synthetic material is a separable WW law, so the best model reproduces it to the noise.
  lode::calibration::testing::ReproductionOptions o;
  o.tolerance_pct = 0.1;
  o.stderr_multiple = 4.0;
  EXPECT_TRUE(lode::calibration::testing::ModelReproducesDataset(model, csv_, o));
}

TEST_F(FitCli, ToleranceSelectsAModelForTheScene) {
  const std::string model = dir_ + "/model_ps.json";
  const auto r = Lode("fit --data " + csv_ + " --out " + model +
                      " --tolerance 3 --theta-min-deg -6 --theta-max-deg 0 --protocol paper");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("Model selection:"), std::string::npos) << r.output;
  EXPECT_NO_THROW(lode::constitutive::LoadModelFile(model));
}

TEST_F(FitCli, BadInputGivesClearErrors) {
  auto r = Lode("fit --data " + dir_ + "/absent.csv --out " + dir_ + "/x.json");
  EXPECT_EQ(r.status, 2) << r.output;  // a missing input file is a usage error (docs/cli.md)
  EXPECT_NE(r.output.find("absent.csv"), std::string::npos) << r.output;
  r = Lode("fit --data " + csv_ + " --models dp,xx --out " + dir_ + "/x.json");
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("unknown model 'xx'"), std::string::npos) << r.output;
  r = Lode("fit --data " + csv_ + " --protocol fancy --out " + dir_ + "/x.json");
  EXPECT_EQ(r.status, 2) << r.output;
  // A physically impossible row: negative pressure → file:line:column.
  std::ifstream in(csv_);
  std::stringstream ss;
  ss << in.rdbuf();
  std::string text = ss.str();
  const std::string bad = dir_ + "/bad.csv";
  // Flip the sign of the pressure column of the first data row.
  std::vector<std::string> lines;
  std::istringstream all(text);
  for (std::string l; std::getline(all, l);) lines.push_back(l);
  size_t col = 0;
  {
    std::istringstream h(lines[0]);
    std::string f;
    while (std::getline(h, f, ',') && f != "pressure") ++col;
  }
  std::vector<std::string> fields(1);
  for (char ch : lines[1]) {
    if (ch == ',') {
      fields.emplace_back();
    } else {
      fields.back() += ch;
    }
  }
  fields[col] = "-" + fields[col];
  lines[1].clear();
  for (size_t i = 0; i < fields.size(); ++i) lines[1] += (i ? "," : "") + fields[i];
  {
    std::ofstream out(bad);
    for (const auto& l : lines) out << l << "\n";
  }
  fs::copy_file(lode::calibration::SidecarPath(csv_), lode::calibration::SidecarPath(bad),
                fs::copy_options::overwrite_existing);
  r = Lode("fit --data " + bad + " --out " + dir_ + "/x.json");
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_NE(r.output.find(bad + ":2:"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("pressure"), std::string::npos) << r.output;
}
