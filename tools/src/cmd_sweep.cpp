// `lode sweep`: a grid of DEM runs (mu_s x I x flow type) as one resumable, parallel command,
// and `lode sweep merge` for the shards of a cluster job array (docs/sweeps.md).
#include <cstdio>
#include <memory>
#include <regex>
#include <stdexcept>
#include <string>
#include <vector>

#include "cli_grammar.hpp"
#include "command.hpp"
#include "lode/sweep/merge.hpp"
#include "lode/sweep/run.hpp"

namespace {

using lode::tools::AddDeprecatedAlias;
using lode::tools::InputFile;
using lode::tools::UsageError;

void Setup(CLI::App& parent) {
  auto opts = std::make_shared<lode::sweep::SweepOptions>();
  auto shard = std::make_shared<std::string>();
  auto in_process = std::make_shared<bool>(false);
  auto* cmd = parent.add_subcommand(
      "sweep",
      "Run a grid of DEM points (mu_s x I x flow type x seed) from a SWEEP.json config into one "
      "dataset, in parallel, resumable after any crash (docs/sweeps.md)");
  cmd->add_option("--config", opts->config_path, "Sweep config (JSON), see docs/sweeps.md")
      ->check(InputFile());
  cmd->add_option("--out", opts->out, "Dataset CSV to write (sidecar: same stem, .json)");
  cmd->add_option("--jobs", opts->jobs,
                  "Points run at the same time (default: cores / threads_per_run)");
  cmd->add_flag("--resume", opts->resume,
                "Continue an existing dataset: skip finished points, resume interrupted ones "
                "from their checkpoints, retry failed ones");
  cmd->add_flag("--dry-run", opts->dry_run,
                "Print every point with its estimated particle-steps and time, and the total");
  cmd->add_option("--shard", *shard,
                  "Run only shard i of n (i/n, 0-based), e.g. one task of a job array; "
                  "combine the shards with `lode sweep merge`");
  cmd->add_flag("--mpi", opts->mpi,
                "Share the grid among the ranks of mpirun; rank 0 writes the dataset");
  auto* throughput =
      cmd->add_option("--throughput", opts->rate,
                      "Particle-steps/s of one run for the cost model (default: measured from "
                      "earlier rows, or by --calibrate)");
  AddDeprecatedAlias(cmd, throughput, "--rate");
  cmd->add_flag("--calibrate", opts->calibrate,
                "Measure the throughput with a short run before estimating");
  cmd->add_option_function<std::string>(
         "--order",
         [opts](const std::string& name) { opts->order = lode::sweep::ParseQueueOrder(name); },
         "Which pending points start first: longest-first (default; keeps every job busy to the "
         "end) or cheapest-first (the most finished rows by any moment, for a sweep that is "
         "stopped and resumed)")
      ->check(CLI::IsMember({"longest-first", "cheapest-first"}));
  cmd->add_flag("--keep-checkpoints", opts->keep_checkpoints,
                "Keep each point's checkpoint after it finished");
  cmd->add_option("--progress-interval", opts->progress_interval,
                  "Seconds between progress lines (default 2 on a terminal, else 30)");
  cmd->add_option("--warn-point-hours", opts->warn_point_hours,
                  "Warn (before starting) about points estimated to run longer than this")
      ->capture_default_str();
  cmd->add_flag("--in-process", *in_process,
                "Run the points in this process (a thread each) instead of one `lode dem run` "
                "child process each; a crash then ends the sweep, not just the point");
  // For the scheduler's own tests: run points with another executable (same arguments).
  cmd->add_option("--runner", opts->runner)->group("");

  auto merge_inputs = std::make_shared<std::vector<std::string>>();
  auto merge_out = std::make_shared<std::string>();
  auto* merge = cmd->add_subcommand(
      "merge", "Merge the datasets of sweep shards (or any datasets of one fidelity) into one");
  merge->add_option("inputs", *merge_inputs, "Dataset CSVs to merge")
      ->required()
      ->check(InputFile());
  merge->add_option("--out", *merge_out, "Merged dataset CSV")->required();
  merge->callback([merge_inputs, merge_out]() {
    const std::size_t n =
        lode::sweep::MergeDatasets(*merge_inputs, *merge_out, lode::tools::Invocation());
    std::fprintf(stderr, "sweep merge: %zu rows from %zu datasets -> %s\n", n, merge_inputs->size(),
                 merge_out->c_str());
  });

  auto status_csv = std::make_shared<std::string>();
  auto status_config = std::make_shared<std::string>();
  auto* status = cmd->add_subcommand(
      "status",
      "Validate a sweep's dataset and count its finished and failed points (with --config: "
      "and list the points still to run)");
  status->add_option("dataset", *status_csv, "Dataset CSV")->required()->check(InputFile());
  status->add_option("--config", *status_config, "Sweep config to compare with")
      ->check(InputFile());
  status->callback([status_csv, status_config]() {
    lode::sweep::SweepStatus st;
    try {
      st = lode::sweep::ReadSweepStatus(*status_csv, *status_config);
    } catch (const std::invalid_argument& e) {
      throw UsageError(e.what());
    }
    std::fputs(st.Format().c_str(), stdout);
  });

  cmd->callback([merge, status, opts, shard, in_process]() {
    if (merge->parsed() || status->parsed()) return;
    if (opts->config_path.empty()) throw UsageError("sweep: --config is required");
    if (!shard->empty()) {
      static const std::regex kShardPattern(R"(^(\d+)/(\d+)$)");
      std::smatch m;
      if (!std::regex_match(*shard, m, kShardPattern))
        throw UsageError("--shard must look like i/n, e.g. 0/4");
      opts->shard = std::stoi(m[1]);
      opts->shards = std::stoi(m[2]);
    }
    opts->mode =
        *in_process ? lode::sweep::RunMode::kInProcess : lode::sweep::RunMode::kChildProcess;
    opts->command = lode::tools::Invocation();
    lode::sweep::SweepSummary summary;
    try {
      summary = lode::sweep::RunSweep(*opts);
    } catch (const std::invalid_argument& e) {
      throw UsageError(e.what());
    }
    if (opts->dry_run) {
      std::fputs(summary.dry_run_table.c_str(), stdout);
      return;
    }
    std::fprintf(stderr, "%s\n", summary.BriefReport().c_str());
    if (summary.failed > 0) {
      throw std::runtime_error(std::to_string(summary.failed) +
                               " point(s) failed: see the status=failed rows of " + opts->out +
                               "; `--resume` retries them");
    }
  });
}

}  // namespace

LODE_REGISTER_COMMAND(Setup, 40);
