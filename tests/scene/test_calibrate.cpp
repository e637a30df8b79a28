// The adaptive plan → sweep → fit → selection loop (lode/scene/calibrate.hpp), on a synthetic
// "DEM" injected as the sweep runner (synthetic_runner.hpp).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>
#include <string>

#include "lode/scene/calibrate.hpp"
#include "synthetic_runner.hpp"

namespace {

namespace fs = std::filesystem;
using lode::scene::Calibrate;
using lode::scene::CalibrateOptions;
using lode::scene::ParseScene;
using lode::scene::testing::SyntheticDem;

constexpr const char* kChute = R"({"name": "chute", "material": {"mu_s": 0.3},
  "inertial_number": {"min": 1e-3, "max": 0.3},
  "stress_states": {"flows": ["simple-shear"]}, "tolerance_pct": 5})";

double PowerLaw(double i, double, bool) {
  return 0.38 + 0.6 * std::pow(i, 0.7);
}

fs::path Fresh(const std::string& name) {
  const fs::path d = fs::path(LODE_TEST_BINARY_DIR) / "scene_tmp" / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::string Slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

CalibrateOptions Options(const fs::path& dir, SyntheticDem& dem) {
  CalibrateOptions o;
  o.out = (dir / "model.json").string();
  o.run_sweep = dem.Runner();
  o.command = "test";
  o.log = [](const std::string&) {};
  return o;
}

TEST(SceneCalibrate, StopsWhenTheToleranceIsMet) {
  const fs::path dir = Fresh("met");
  SyntheticDem dem{PowerLaw};
  const auto r = Calibrate(ParseScene(kChute, "chute"), Options(dir, dem));
  EXPECT_TRUE(r.met);
  EXPECT_EQ(r.passes, 1);
  EXPECT_EQ(r.kind, lode::constitutive::EnvelopeKind::kDp);
  EXPECT_GE(r.training_points, 4u);
  EXPECT_GE(r.held_out_points, 3u);
  EXPECT_TRUE(fs::exists(dir / "model.json"));
  EXPECT_NE(Slurp(dir / "model.json.md").find("**met**"), std::string::npos);
  // Every held-out point is within the tolerance less the preset's bias.
  for (const auto& c : r.candidates) {
    for (const auto& h : c.held_out) EXPECT_LE(h.relative_error, 0.05);
  }
}

TEST(SceneCalibrate, GoesOnWhenTheToleranceIsNotMet) {
  const fs::path dir = Fresh("not_met");
  // A rate law no power law follows: a 12 % wiggle in log I between the planned points.
  SyntheticDem dem{[](double i, double, bool) {
    return 0.5 * (1.0 + 0.12 * std::sin(2.0 * std::numbers::pi * 1.7 * std::log10(i)));
  }};
  CalibrateOptions o = Options(dir, dem);
  o.max_passes = 3;
  const auto r = Calibrate(ParseScene(kChute, "chute"), o);
  EXPECT_FALSE(r.met);
  EXPECT_EQ(r.passes, 3);
  // Each pass after the first ran new held-out points and moved one into the training set.
  const auto first_pass_points = 6 + 5;
  EXPECT_GT(dem.points_run, first_pass_points);
  EXPECT_GT(r.training_points, 6u);
  EXPECT_NE(Slurp(dir / "model.json.md").find("NOT met"), std::string::npos);
}

TEST(SceneCalibrate, LodeAngleDependenceRulesOutDp) {
  const fs::path dir = Fresh("silo");
  // μ falls by 20 % from TXC to TXE: DP (no Lode-angle dependence) cannot meet 3 %.
  SyntheticDem dem{[](double i, double theta_deg, bool) {
    return (0.4 + 0.6 * std::pow(i, 0.7)) * (1.0 - 0.2 * (theta_deg + 30.0) / 60.0);
  }};
  const auto scene = ParseScene(R"({"name": "silo", "material": {"mu_s": 0.3},
    "inertial_number": {"min": 1e-3, "max": 0.1},
    "stress_states": {"theta_deg": {"min": -30, "max": 30}}, "tolerance_pct": 3})",
                                "silo");
  CalibrateOptions o = Options(dir, dem);
  o.max_passes = 1;
  const auto r = Calibrate(scene, o);
  ASSERT_FALSE(r.candidates.empty());
  EXPECT_EQ(r.candidates.front().kind, lode::constitutive::EnvelopeKind::kDp);
  EXPECT_FALSE(r.candidates.front().meets);
  EXPECT_GT(r.candidates.front().max_relative_error, 0.03);
  EXPECT_NE(r.kind, lode::constitutive::EnvelopeKind::kDp);
}

TEST(SceneCalibrate, InterruptedCalibrateResumes) {
  const auto scene = ParseScene(kChute, "chute");
  const fs::path whole = Fresh("whole");
  SyntheticDem once{PowerLaw};
  (void)Calibrate(scene, Options(whole, once));

  const fs::path dir = Fresh("resumed");
  SyntheticDem first{PowerLaw};
  first.fail_after_points = 3;
  EXPECT_THROW((void)Calibrate(scene, Options(dir, first)), std::runtime_error);
  EXPECT_EQ(first.points_run, 3);
  SyntheticDem second{PowerLaw};
  const auto r = Calibrate(scene, Options(dir, second));
  EXPECT_TRUE(r.met);
  // Only the points the first call did not finish ran again, and the result is the same.
  EXPECT_EQ(first.points_run + second.points_run, once.points_run);
  EXPECT_EQ(Slurp(dir / "model.json"), Slurp(whole / "model.json"));
}

}  // namespace
