// Scene files and planning (lode/scene/scene.hpp, plan.hpp).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>

#include "lode/scene/plan.hpp"
#include "lode/sweep/config.hpp"

namespace {

using lode::FlowType;
using lode::scene::ParseScene;
using lode::scene::PlanScene;

constexpr const char* kChute = R"({"name": "chute", "material": {"mu_s": 0.3},
  "inertial_number": {"min": 1e-3, "max": 0.3},
  "stress_states": {"flows": ["simple-shear"]}, "tolerance_pct": 5})";

constexpr const char* kSilo = R"({"name": "silo", "material": {"mu_s": 0.3},
  "inertial_number": {"min": 1e-3, "max": 0.1},
  "stress_states": {"theta_deg": {"min": -30, "max": 30}}, "tolerance_pct": 5})";

TEST(ScenePlan, IsDeterministicAndCoversTheRange) {
  for (const char* text : {kChute, kSilo}) {
    const auto scene = ParseScene(text, "scene");
    const auto a = PlanScene(scene);
    const auto b = PlanScene(scene);
    EXPECT_EQ(a.ToJson(), b.ToJson());
    const auto& train = a.sweeps.front();
    ASSERT_GE(train.inertial_numbers.size(), 4u);
    EXPECT_DOUBLE_EQ(train.inertial_numbers.front(), scene.inertial_number_min);
    EXPECT_DOUBLE_EQ(train.inertial_numbers.back(), scene.inertial_number_max);
    // Two per decade at least.
    const double decades = std::log10(scene.inertial_number_max / scene.inertial_number_min);
    EXPECT_GE(static_cast<double>(train.inertial_numbers.size()), 2.0 * decades);
    // Held-out I lie strictly between training I.
    for (std::size_t k = 1; k < a.sweeps.size(); ++k) {
      for (double i : a.sweeps[k].inertial_numbers) {
        EXPECT_GT(i, scene.inertial_number_min);
        EXPECT_LT(i, scene.inertial_number_max);
      }
    }
    EXPECT_GT(a.particle_steps, 0.0);
    EXPECT_GT(a.full_grid_particle_steps, a.particle_steps);
  }
}

TEST(ScenePlan, ThetaRangeIsCoveredEndToEnd) {
  const auto plan = PlanScene(ParseScene(kSilo, "silo"));
  const auto& flows = plan.sweeps.front().flows;
  ASSERT_EQ(flows.size(), 3u);
  EXPECT_TRUE(flows.front().IsTxc());
  EXPECT_TRUE(flows.back().IsTxe());
  // Consecutive training angles at most 30 degrees apart; held-out angles between them.
  for (std::size_t k = 0; k + 1 < flows.size(); ++k) {
    EXPECT_LE(flows[k + 1].ThetaDeg() - flows[k].ThetaDeg(), 30.0 + 1e-9);
  }
  ASSERT_EQ(plan.sweeps.size(), 3u);
  for (const auto& f : plan.sweeps[2].flows) {
    EXPECT_GT(f.ThetaDeg(), -30.0);
    EXPECT_LT(f.ThetaDeg(), 30.0);
  }
  EXPECT_EQ(plan.models.size(), 5u);  // several flow types: every family competes
}

TEST(ScenePlan, AutoPresetIsTheCheapestWhoseBiasFits) {
  auto scene = ParseScene(kChute, "chute");
  ASSERT_EQ(scene.fidelity, "auto");
  const auto chosen = PlanScene(scene);
  for (const char* preset : {"targeted", "reference"}) {
    scene.fidelity = preset;
    const auto fixed = PlanScene(scene);
    EXPECT_LE(chosen.particle_steps, fixed.particle_steps) << preset;
    if (fixed.preset == chosen.preset) {
      EXPECT_EQ(fixed.particle_steps, chosen.particle_steps);
    }
  }
  // Below targeted's bias bound only reference is feasible.
  scene.fidelity = "auto";
  scene.tolerance_pct = 100.0 * lode::scene::kTargetedPresetBias * 0.9;
  EXPECT_EQ(PlanScene(scene).preset, "reference");
  scene.fidelity = "targeted";
  EXPECT_THROW((void)PlanScene(scene), std::invalid_argument);
}

TEST(ScenePlan, OneFlowTypePlansNoOtherAndPicksDp) {
  const char* txc = R"({"name": "triaxial", "material": {"mu_s": 0.3},
    "inertial_number": {"min": 1e-3, "max": 1e-2},
    "stress_states": {"flows": ["txc"]}, "tolerance_pct": 5})";
  for (const char* text : {kChute, txc}) {
    const auto scene = ParseScene(text, "scene");
    const auto plan = PlanScene(scene);
    for (const auto& s : plan.sweeps) {
      for (const auto& f : s.flows) EXPECT_TRUE(f == scene.flows.front()) << f.Label();
    }
    ASSERT_EQ(plan.models.size(), 1u);
    EXPECT_EQ(plan.models.front(), lode::constitutive::EnvelopeKind::kDp);
  }
}

TEST(ScenePlan, ZeroWeightStatesAreNotPlanned) {
  const char* weighted = R"({"name": "w", "material": {"mu_s": 0.1},
    "inertial_number": {"min": 1e-2, "max": 0.1},
    "stress_states": {"flows": ["txc", "txe", "simple-shear"],
                      "weights": [{"flow": "txc", "weight": 3}, {"flow": "txe", "weight": 0},
                                  {"flow": "simple-shear", "weight": 1}]},
    "tolerance_pct": 5})";
  const auto plan = PlanScene(ParseScene(weighted, "w"));
  for (const auto& s : plan.sweeps) {
    for (const auto& f : s.flows) EXPECT_FALSE(f.IsTxe());
  }
  // The held-out I midpoints sit at the heaviest state.
  ASSERT_GE(plan.sweeps.size(), 2u);
  EXPECT_TRUE(plan.sweeps[1].flows.front().IsTxc());
}

TEST(ScenePlan, SweepConfigsAreValidAndCarryTheTarget) {
  const auto plan = PlanScene(ParseScene(kSilo, "silo"));
  for (const auto& s : plan.sweeps) {
    const auto c = lode::sweep::ParseSweepConfig(plan.SweepConfigJson(s), "planned");
    EXPECT_EQ(lode::sweep::ExpandGrid(c).size(), s.Points());
    EXPECT_NEAR(c.resolved_fidelity.target_error_mu, plan.budget.point_target,
                1e-3 * plan.budget.point_target);
    EXPECT_GT(c.resolved_fidelity.max_strain, 0.0);
  }
  // A tighter tolerance runs every point to a tighter target and costs more.
  auto scene = ParseScene(kSilo, "silo");
  scene.tolerance_pct = 3.5;
  const auto tight = PlanScene(scene);
  EXPECT_LT(tight.budget.point_target, plan.budget.point_target);
  EXPECT_GT(tight.particle_steps, plan.particle_steps);
}

TEST(ScenePlan, TooSmallBudgetSaysWhatItBuys) {
  auto scene = ParseScene(kChute, "chute");
  const double needed_hours = PlanScene(scene).cpu_seconds / 3600.0;
  scene.tolerance_pct = 2.0;
  const double tight_hours = PlanScene(scene).cpu_seconds / 3600.0;
  ASSERT_GT(tight_hours, needed_hours);
  scene.cpu_budget_hours = 0.5 * (needed_hours + tight_hours);
  try {
    (void)PlanScene(scene);
    FAIL() << "a budget below the plan's cost was accepted";
  } catch (const lode::scene::BudgetError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("budget"), std::string::npos) << what;
    EXPECT_NE(what.find("buys a tolerance"), std::string::npos) << what;
    EXPECT_GT(e.AffordableTolerancePct(), 2.0);
    EXPECT_LT(e.AffordableTolerancePct(), 5.0);
    // That tolerance does fit the budget.
    scene.tolerance_pct = e.AffordableTolerancePct() * 1.001;
    EXPECT_NO_THROW((void)PlanScene(scene));
  }
  // Even the minimum windows do not fit a tiny budget: a different message.
  scene.cpu_budget_hours = 1e-6;
  try {
    (void)PlanScene(scene);
    FAIL();
  } catch (const lode::scene::BudgetError& e) {
    EXPECT_NE(std::string(e.what()).find("minimum windows"), std::string::npos) << e.what();
    EXPECT_TRUE(std::isnan(e.AffordableTolerancePct()));
  }
}

TEST(ScenePlan, RefusesBadScenes) {
  auto bad = [](const std::string& text) {
    EXPECT_THROW((void)PlanScene(ParseScene(text, "bad")), std::invalid_argument) << text;
  };
  bad(R"({"material": {"mu_s": 0.3}, "inertial_number": {"min": 1e-3, "max": 0.3},
          "stress_states": {"flows": ["simple-shear"]}, "tolerance_pct": 5, "typo": 1})");
  bad(R"({"material": {"mu_s": 0.3}, "inertial_number": {"min": 1e-2, "max": 1e-3},
          "stress_states": {"flows": ["txc"]}, "tolerance_pct": 5})");
  bad(R"({"material": {"mu_s": 0.3}, "inertial_number": {"min": 1e-3, "max": 0.3},
          "stress_states": {"flows": ["txc"], "theta_deg": {"min": 0, "max": 1}}, "tolerance_pct": 5})");
  bad(R"({"material": {"mu_s": 0.3}, "inertial_number": {"min": 1e-3, "max": 0.3},
          "stress_states": {"flows": ["sideways"]}, "tolerance_pct": 5})");
  // At or below the preset's measured bias: refused, naming the preset.
  try {
    (void)PlanScene(
        ParseScene(R"({"material": {"mu_s": 0.3}, "inertial_number": {"min": 1e-3, "max": 0.3},
          "stress_states": {"flows": ["txc"]}, "tolerance_pct": 0.1})",
                   "tight"));
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("bias"), std::string::npos) << e.what();
  }
}

TEST(ScenePlan, ExampleScenesPlan) {
  for (const char* name : {"chute", "triaxial", "silo"}) {
    const std::filesystem::path p = std::filesystem::path(LODE_SOURCE_DIR) /
                                    "docs/examples/scenes" / (std::string(name) + ".json");
    EXPECT_NO_THROW((void)PlanScene(lode::scene::LoadScene(p))) << p;
  }
}

}  // namespace
