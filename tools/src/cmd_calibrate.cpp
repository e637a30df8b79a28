// `lode calibrate --scene S --out model.json`: plan → DEM sweeps → fit → selection → model file
// and report, adaptive and resumable (lode/scene/calibrate.hpp, docs/scenes.md).
#include <cstdio>
#include <memory>
#include <string>

#include "cli_grammar.hpp"
#include "command.hpp"
#include "lode/scene/calibrate.hpp"

namespace {

using lode::tools::UsageError;

void Setup(CLI::App& parent) {
  auto scene = std::make_shared<std::string>();
  auto o = std::make_shared<lode::scene::CalibrateOptions>();
  auto in_process = std::make_shared<bool>(false);
  auto* cmd = parent.add_subcommand(
      "calibrate",
      "Calibrate a model for a scene: plan, run the DEM points, fit, check on held-out points, "
      "add points until the tolerance is met; resumable (docs/scenes.md)");
  cmd->add_option("--scene", *scene, "Scene file (JSON), see docs/scenes.md")
      ->required()
      ->check(lode::tools::InputFile());
  cmd->add_option("--out", o->out, "Model file to write (report: OUT.md)")->required();
  auto* work_dir = cmd->add_option("--work-dir", o->work,
                                   "Work folder (default OUT.work): plan, sweep configs, datasets");
  lode::tools::AddDeprecatedAlias(cmd, work_dir, "--work");
  cmd->add_option("--jobs", o->jobs, "DEM points at a time (default: cores)");
  cmd->add_option("--max-passes", o->max_passes, "Passes of the adaptive loop")
      ->capture_default_str();
  auto* throughput =
      cmd->add_option("--throughput", o->plan.particle_steps_per_second,
                      "Particle-steps/s of one run for the cost (default: an assumed 8e6)");
  lode::tools::AddDeprecatedAlias(cmd, throughput, "--rate");
  cmd->add_flag("--in-process", *in_process, "Run the DEM points in this process (threads)");
  cmd->callback([scene, o, in_process]() {
    o->mode = *in_process ? lode::sweep::RunMode::kInProcess : lode::sweep::RunMode::kChildProcess;
    o->command = lode::tools::Invocation();
    o->plan.jobs = o->jobs > 0 ? o->jobs : 1;
    lode::scene::CalibrateResult r;
    try {
      r = lode::scene::Calibrate(lode::scene::LoadScene(*scene), *o);
    } catch (const std::invalid_argument& e) {
      throw UsageError(e.what());
    } catch (const lode::scene::BudgetError& e) {
      throw UsageError(e.what());
    }
    std::fputs(r.Summary().c_str(), stdout);
  });
}

}  // namespace

LODE_REGISTER_COMMAND(Setup, 46);
