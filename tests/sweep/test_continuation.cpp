// Continuation in a sweep (lode/sweep/continuation.hpp): the chains, the choice of the start
// state (and its persistence across resumes), and a real in-process sweep whose lower-I point
// starts from the higher-I point's final state.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "lode/calibration/dataset.hpp"
#include "lode/sweep/config.hpp"
#include "lode/sweep/continuation.hpp"
#include "lode/sweep/run.hpp"

namespace fs = std::filesystem;
namespace ls = lode::sweep;

namespace {

fs::path FreshDir(const std::string& name) {
  const fs::path d = fs::path(LODE_TEST_BINARY_DIR) / "sweep_continuation" / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

ls::SweepConfig Config(const std::string& extra) {
  return ls::ParseSweepConfig(R"({"mu_s": [0.1, 0.3], "inertial_number": [0.1, 0.01, 0.03],
    "flows": ["txc", "simple-shear"], "seeds": [1, 2], "fidelity": "smoke")" +
                                  extra + "}",
                              "test");
}

TEST(SweepContinuation, ChainsJoinEqualMuSFlowAndSeedByDescendingI) {
  const auto points = ls::ExpandGrid(Config(R"(, "continuation": "descending-inertial-number")"));
  ASSERT_EQ(points.size(), 24u);
  const auto pred =
      ls::ContinuationPredecessors(points, ls::Continuation::kDescendingInertialNumber);
  ASSERT_EQ(pred.size(), points.size());
  int heads = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const auto& p = points[i];
    if (!pred[i]) {
      ++heads;
      EXPECT_DOUBLE_EQ(p.inertial_number, 0.1) << p.id;  // a chain starts at its highest I
      continue;
    }
    const auto& q = points[*pred[i]];
    EXPECT_EQ(q.mu_s, p.mu_s) << p.id;
    EXPECT_EQ(q.flow, p.flow) << p.id;
    EXPECT_EQ(q.seed, p.seed) << p.id;
    // The next-higher I: 0.1 -> 0.03 -> 0.01.
    EXPECT_DOUBLE_EQ(q.inertial_number, p.inertial_number == 0.01 ? 0.03 : 0.1) << p.id;
  }
  EXPECT_EQ(heads, 8);  // 2 mu_s x 2 flows x 2 seeds
  const auto none = ls::ContinuationPredecessors(points, ls::Continuation::kNone);
  EXPECT_TRUE(std::none_of(none.begin(), none.end(), [](const auto& p) { return p.has_value(); }));
}

TEST(SweepContinuation, ConfigNamesThePolicyAndRefusesAnUnknownOne) {
  EXPECT_EQ(Config("").continuation, "none");
  EXPECT_EQ(ls::ParseContinuation("descending-inertial-number"),
            ls::Continuation::kDescendingInertialNumber);
  try {
    Config(R"(, "continuation": "ascending")");
    FAIL() << "an unknown policy was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("ascending"), std::string::npos) << e.what();
  }
}

TEST(SweepContinuation, StartStateFollowsThePredecessorAndKeepsAFreshStartAcrossResumes) {
  const fs::path work = FreshDir("choose");
  ls::SweepPoint pred;
  pred.id = "hi";
  ls::SweepPoint p;
  p.id = "lo";
  const fs::path state = ls::FinalStatePath(work, pred);
  const fs::path checkpoint = work / "lo" / "checkpoint.bin";
  std::string note;

  // Predecessor failed: fresh, and the choice is recorded.
  EXPECT_EQ(ls::ChooseStartState(work, p, pred, false, checkpoint, &note), "");
  EXPECT_NE(note.find("failed"), std::string::npos) << note;
  EXPECT_TRUE(fs::exists(work / "lo" / "fresh-start"));
  // Once fresh, always fresh for this point, even when the predecessor's state appears.
  fs::create_directories(state.parent_path());
  std::ofstream(state) << "state";
  EXPECT_EQ(ls::ChooseStartState(work, p, pred, true, checkpoint, &note), "");
  fs::remove(work / "lo" / "fresh-start");

  // Predecessor done with its state: continued.
  EXPECT_EQ(ls::ChooseStartState(work, p, pred, true, checkpoint, &note), state.string());
  EXPECT_EQ(note, "");
  // State gone but the point has a checkpoint made from it: still continued (so that the
  // checkpoint's options match).
  fs::remove(state);
  std::ofstream(checkpoint) << "ckpt";
  EXPECT_EQ(ls::ChooseStartState(work, p, pred, true, checkpoint, &note), state.string());
  // State gone, no checkpoint: fresh, saying why.
  fs::remove(checkpoint);
  EXPECT_EQ(ls::ChooseStartState(work, p, pred, true, checkpoint, &note), "");
  EXPECT_NE(note.find("left no final state"), std::string::npos) << note;
}

ls::SweepOptions Options(const fs::path& config, const fs::path& out, std::string* log) {
  ls::SweepOptions o;
  o.config_path = config.string();
  o.out = out.string();
  o.jobs = 2;  // both points could start at once: the continued one must wait
  o.mode = ls::RunMode::kInProcess;
  o.progress_interval = 1e9;
  o.command = "test_continuation";
  o.log = [log](const std::string& line) { *log += line + "\n"; };
  return o;
}

TEST(SweepContinuation, LowerIPointStartsFromTheHigherIPointsFinalState) {
  const fs::path dir = FreshDir("sweep");
  const fs::path config = dir / "sweep.json";
  std::ofstream(config) << R"({"mu_s": [0.3], "inertial_number": [0.1, 0.05], "flows": ["txc"],
    "fidelity": "smoke", "seeds": [4], "continuation": "descending-inertial-number",
    "overrides": {"particles": 150, "window-start": 0.4, "window-end": 0.8}})";
  std::string log;
  const auto summary = ls::RunSweep(Options(config, dir / "c.csv", &log));
  ASSERT_EQ(summary.completed, 2u) << log;
  ASSERT_EQ(summary.failed, 0u) << log;
  const auto ds = lode::calibration::LoadDataset((dir / "c.csv").string());
  ASSERT_EQ(ds.rows.size(), 2u);
  // Canonical order: I = 0.05 first.
  const auto& lo = ds.rows[0];
  const auto& hi = ds.rows[1];
  ASSERT_DOUBLE_EQ(lo.inertial_number_target, 0.05);
  const fs::path hi_state = dir / "c.csv.work" / "mu0.3_I0.1_lode-30_s4" / "final.state";
  auto continued_from = [](const lode::calibration::DatasetRow& r) {
    const auto it = r.extra.find("continued_from");
    return it == r.extra.end() ? std::string() : it->second;
  };
  EXPECT_EQ(continued_from(lo), hi_state.string());
  EXPECT_EQ(continued_from(hi), "");
  EXPECT_NE(log.find("from the final state of mu0.3_I0.1_lode-30_s4"), std::string::npos) << log;
  EXPECT_FALSE(fs::exists(hi_state)) << "the state should be removed once its successor ended";
  EXPECT_GT(lo.mu, 0.0);

  // Shards would split the chain between processes.
  auto o = Options(config, dir / "shard.csv", &log);
  o.shards = 2;
  EXPECT_THROW(ls::RunSweep(o), std::invalid_argument);
}

}  // namespace
