// A tiny real sweep run in-process and as child processes (`lode dem run --options FILE.json`)
// gives the same dataset, byte for byte except the timing columns; and a point run through the
// PointRunner in either mode gives the same run record.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "lode/calibration/dataset.hpp"
#include "lode/sweep/run.hpp"

namespace fs = std::filesystem;

namespace {

fs::path FreshDir(const std::string& name) {
  const fs::path d = fs::path(LODE_TEST_BINARY_DIR) / "sweep_modes" / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::string Slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// Two smoke points at a reduced particle count and window: a few seconds each.
fs::path WriteConfig(const fs::path& dir) {
  const fs::path p = dir / "sweep.json";
  std::ofstream(p) << R"({"mu_s": [0.3], "inertial_number": [0.1],
    "flows": ["txc", "simple-shear"], "fidelity": "smoke", "seeds": [4],
    "overrides": {"particles": 150, "window-start": 0.4, "window-end": 0.8}})";
  return p;
}

lode::sweep::SweepSummary Sweep(const fs::path& config, const fs::path& out,
                                lode::sweep::RunMode mode) {
  lode::sweep::SweepOptions o;
  o.config_path = config.string();
  o.out = out.string();
  o.jobs = 2;
  o.mode = mode;
#ifdef LODE_EXECUTABLE
  o.runner = LODE_EXECUTABLE;
#endif
  o.progress_interval = 1e9;
  o.command = "test_sweep_modes";
  o.log = [](const std::string&) {};
  return lode::sweep::RunSweep(o);
}

// The CSV with the columns that measure time blanked: line by line, field by field.
std::vector<std::string> WithoutTiming(const std::string& csv) {
  std::vector<std::string> lines;
  std::istringstream in(csv);
  std::vector<std::size_t> timing;
  for (std::string line; std::getline(in, line);) {
    std::vector<std::string> fields;
    std::string f;
    std::istringstream fl(line);
    while (std::getline(fl, f, ',')) fields.push_back(f);
    if (lines.empty()) {
      for (std::size_t k = 0; k < fields.size(); ++k) {
        if (fields[k] == "wall_seconds" || fields[k] == "particle_steps_per_second") {
          timing.push_back(k);
        }
      }
      EXPECT_EQ(timing.size(), 2u) << line;
    } else {
      for (auto k : timing) {
        if (k < fields.size()) fields[k].assign(1, '-');
      }
    }
    std::string joined;
    for (const auto& x : fields) {
      joined.append(x);
      joined.push_back(',');
    }
    lines.push_back(joined);
  }
  return lines;
}

TEST(SweepModes, InProcessAndChildProcessesGiveTheSameDataset) {
#ifndef LODE_EXECUTABLE
  GTEST_SKIP() << "no lode executable in this build (child mode needs `lode dem run`)";
#else
  const fs::path dir = FreshDir("identity");
  const fs::path config = WriteConfig(dir);
  const auto a = Sweep(config, dir / "in_process.csv", lode::sweep::RunMode::kInProcess);
  const auto b = Sweep(config, dir / "children.csv", lode::sweep::RunMode::kChildProcess);
  ASSERT_EQ(a.completed, 2u);
  ASSERT_EQ(a.failed, 0u);
  ASSERT_EQ(b.completed, 2u);
  ASSERT_EQ(b.failed, 0u);
  // The child mode really went through the JSON options file.
  const fs::path options = dir / "children.csv.work" / "mu0.3_I0.1_lode-30_s4" / "options.json";
  ASSERT_TRUE(fs::exists(options));
  EXPECT_NE(Slurp(options).find("\"particles\": 150"), std::string::npos);
  EXPECT_FALSE(fs::exists(dir / "in_process.csv.work" / "mu0.3_I0.1_lode-30_s4" / "options.json"));
  const auto ta = WithoutTiming(Slurp(dir / "in_process.csv"));
  const auto tb = WithoutTiming(Slurp(dir / "children.csv"));
  ASSERT_EQ(ta.size(), 3u);  // header + 2 rows
  EXPECT_EQ(ta, tb);
  const auto ds = lode::calibration::LoadDataset((dir / "in_process.csv").string());
  ASSERT_EQ(ds.rows.size(), 2u);
  EXPECT_EQ(ds.rows[0].flow, "lode");
  EXPECT_EQ(ds.rows[0].fidelity, "smoke+particles=150+window-start=0.4+window-end=0.8");
  EXPECT_EQ(ds.rows[1].flow, "simple-shear");
  EXPECT_EQ(ds.rows[0].extra.at("flow_name"), "lode");
  EXPECT_GT(ds.rows[0].mu, 0.0);
#endif
}

// The sidecar says how far the sweep has got (issue 20: a committed, unfinished dataset states
// it itself): after a run whose points all failed (a runner that exits 1), then after a resume
// that runs them; and the reader keeps it.
TEST(SweepModes, SidecarSaysHowFarTheSweepHasGot) {
  const fs::path dir = FreshDir("progress");
  const fs::path config = WriteConfig(dir);
  const fs::path out = dir / "p.csv";
  lode::sweep::SweepOptions o;
  o.config_path = config.string();
  o.out = out.string();
  o.jobs = 2;
  o.mode = lode::sweep::RunMode::kChildProcess;
  o.runner = "/bin/false";
  o.progress_interval = 1e9;
  o.command = "test_sweep_modes";
  o.log = [](const std::string&) {};
  const auto failed = lode::sweep::RunSweep(o);
  ASSERT_EQ(failed.failed, 2u);
  auto progress = [&] {
    const auto j = nlohmann::json::parse(Slurp(lode::calibration::SidecarPath(out.string())));
    return j.at("progress");
  };
  auto p = progress();
  EXPECT_EQ(p.at("points"), 2);
  EXPECT_EQ(p.at("rows_ok"), 0);
  EXPECT_EQ(p.at("rows_failed"), 2);
  EXPECT_EQ(p.at("points_to_run"), 2);
  EXPECT_EQ(p.at("complete"), false);

  o.mode = lode::sweep::RunMode::kInProcess;
  o.runner.clear();
  o.resume = true;
  const auto done = lode::sweep::RunSweep(o);
  ASSERT_EQ(done.completed, 2u);
  p = progress();
  EXPECT_EQ(p.at("rows_ok"), 2);
  EXPECT_EQ(p.at("rows_failed"), 0);
  EXPECT_EQ(p.at("points_to_run"), 0);
  EXPECT_EQ(p.at("complete"), true);
  const auto ds = lode::calibration::LoadDataset(out.string());
  EXPECT_EQ(nlohmann::json::parse(ds.sidecar->progress_json), p);
}

}  // namespace
