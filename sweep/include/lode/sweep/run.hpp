#pragma once
// A sweep: runs the grid of a SWEEP.json (config.hpp) K points at a time (point_runner.hpp) and
// keeps DATASET.csv (calibration/dataset.hpp) valid after every finished point.
//
// Crash safety: each point works in DATASET.csv.work/<point id>/ (point_runner.hpp). The
// dataset is rewritten atomically after each finished point, so a SIGKILL leaves the dataset of
// the points finished so far; `resume` skips the points in the dataset, takes a record that was
// written but not yet added, and restarts the others from their last checkpoint. Failed points
// become status=failed rows and are retried by the next resume. Two sweeps on one dataset are
// refused (a lock in the work folder).
//
// Parallel forms: `jobs` points at a time on this machine; `shard`/`shards` for a job array
// (merge.hpp joins the shards); `mpi` shares the grid among the ranks of mpirun (mpi.hpp, when
// built with MPI), rank 0 writing the dataset. All give the same dataset.

#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include "lode/sweep/point_runner.hpp"

namespace lode::sweep {

// The order in which pending points start. Longest first keeps all jobs busy to the end of a
// sweep that runs to completion; cheapest first finishes the most rows by any moment, for a
// sweep that is stopped and resumed (a session, a batch-job time limit), so that whole
// envelopes at the cheaper inertial numbers are on disk early.
enum class QueueOrder { kLongestFirst, kCheapestFirst };

// "longest-first" / "cheapest-first"; throws std::invalid_argument for another name.
QueueOrder ParseQueueOrder(const std::string& name);
const char* QueueOrderName(QueueOrder order);

struct SweepOptions {
  std::string config_path;
  std::string out;  // dataset CSV
  int jobs = 0;     // parallel points; 0 = cores / threads_per_run
  bool resume = false;
  bool dry_run = false;
  int shard = 0;
  int shards = 1;
  bool mpi = false;
  RunMode mode = RunMode::kChildProcess;  // how each point runs
  std::string runner;      // child mode: executable run as `<runner> dem run ...` (default: self)
  double rate = 0.0;       // particle-steps/s per run for the cost model (0: measure or read)
  bool calibrate = false;  // measure the rate with a short run before estimating
  QueueOrder order = QueueOrder::kLongestFirst;
  bool keep_checkpoints = false;   // keep each point's checkpoint after it finished
  double progress_interval = 0.0;  // seconds between progress lines (0: 2 s on a tty, else 30 s)
  // A point estimated to run longer than this (hours) is named in a warning before the sweep
  // starts (and in --dry-run), with its estimate: e.g. I = 1e-9 takes months.
  double warn_point_hours = 24.0;
  std::string command;  // the command line, recorded in the dataset sidecar
  // Progress and per-point lines (default: stderr).
  std::function<void(const std::string&)> log;

  bool IsValid(std::string* error) const;
};

struct SweepSummary {
  std::size_t points = 0;        // points of this sweep (this shard)
  std::size_t already_done = 0;  // found in the dataset at the start
  std::size_t completed = 0;     // finished by this invocation
  std::size_t failed = 0;        // failed in this invocation
  double wall_seconds = 0.0;
  std::string dry_run_table;  // dry run: every point with its estimated cost, and the total
  std::string BriefReport() const;
};

// Runs (or with dry_run, estimates) the sweep. Throws std::invalid_argument for bad options or
// config, std::runtime_error for failures of the sweep itself (a point's failure is not one).
SweepSummary RunSweep(const SweepOptions& options);

// `lode sweep status`: the dataset, loaded (and so validated), and with a config the points
// still to run.
struct SweepStatus {
  std::string dataset;
  std::string fidelity;
  std::size_t rows = 0;
  std::vector<std::string> failed;  // "point id: error"
  bool have_config = false;
  std::vector<std::string> pending;  // point ids
  // "dataset D", "fidelity F", "rows N", "failed N", "failed ID: ERROR"..., and with a config
  // "pending N", "pending ID"..., one per line.
  std::string Format() const;
};
SweepStatus ReadSweepStatus(const std::string& csv_path, const std::string& config_path);

}  // namespace lode::sweep
