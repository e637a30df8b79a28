// `lode plan --scene S --out sweep.json`: the cheapest DEM sweep and model family that can meet
// a scene's tolerance, with its predicted cost (lode/scene/plan.hpp, docs/scenes.md).
#include <cstdio>
#include <memory>
#include <string>

#include "cli_grammar.hpp"
#include "command.hpp"
#include "lode/scene/plan.hpp"

namespace {

using lode::tools::UsageError;

struct PlanCli {
  std::string scene;
  std::string out;
  lode::scene::PlanOptions options;
};

void Setup(CLI::App& parent) {
  auto c = std::make_shared<PlanCli>();
  auto* cmd = parent.add_subcommand(
      "plan",
      "Plan the DEM points, per-point error targets and model family a scene needs, with the "
      "predicted CPU cost; write the sweep configs (docs/scenes.md)");
  cmd->add_option("--scene", c->scene, "Scene file (JSON), see docs/scenes.md")
      ->required()
      ->check(lode::tools::InputFile());
  cmd->add_option("--out", c->out,
                  "Training sweep config to write; held-out grids and the plan go beside it "
                  "(STEM.validate-K.json, STEM.plan.json)")
      ->required();
  auto* throughput =
      cmd->add_option("--throughput", c->options.particle_steps_per_second,
                      "Particle-steps/s of one run for the cost (default: an assumed 8e6)");
  lode::tools::AddDeprecatedAlias(cmd, throughput, "--rate");
  cmd->add_option("--jobs", c->options.jobs, "Runs at a time, for the wall-time estimate")
      ->capture_default_str();
  cmd->callback([c]() {
    lode::scene::ScenePlan plan;
    try {
      plan = lode::scene::PlanScene(lode::scene::LoadScene(c->scene), c->options);
    } catch (const std::invalid_argument& e) {
      throw UsageError(e.what());
    } catch (const lode::scene::BudgetError& e) {
      throw UsageError(e.what());
    }
    const auto files = lode::scene::WritePlanFiles(plan, c->out);
    std::fputs(plan.Summary().c_str(), stdout);
    for (const auto& f : files) std::printf("  wrote %s\n", f.c_str());
  });
}

}  // namespace

LODE_REGISTER_COMMAND(Setup, 45);
