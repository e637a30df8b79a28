// A sweep from its config to its dataset (run.hpp): plan (plan.hpp), then run the queue on the
// local PointRunner and, under MPI, on the other ranks (mpi.hpp), adding each finished point
// to the dataset (state.hpp).
#include "lode/sweep/run.hpp"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>
#include <set>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "lode/constitutive/file_io.hpp"
#include "lode/sweep/config.hpp"
#include "lode/sweep/continuation.hpp"
#include "lode/sweep/cost.hpp"
#include "lode/sweep/dataset.hpp"
#include "mpi.hpp"
#include "plan.hpp"
#include "progress.hpp"
#include "state.hpp"
#include "work_lock.hpp"

namespace lode::sweep {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {

std::atomic<int> g_stop_signal{0};

extern "C" void OnStopSignal(int sig) {
  g_stop_signal.store(sig);
}

double SecondsSince(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// A run record, or "" when it does not exist (bounded like every dataset-sized read).
std::string ReadText(const fs::path& p) {
  std::string text;
  io::ReadFileIfExists(p.string(), io::kMaxDatasetBytes, &text);
  return text;
}

int HardwareCores() {
  const unsigned n = std::thread::hardware_concurrency();
  return n == 0 ? 1 : static_cast<int>(n);
}

// SIGINT and SIGTERM set g_stop_signal while this lives.
class StopSignals {
 public:
  StopSignals() {
    g_stop_signal.store(0);
    old_int_ = std::signal(SIGINT, OnStopSignal);
    old_term_ = std::signal(SIGTERM, OnStopSignal);
  }
  ~StopSignals() {
    std::signal(SIGINT, old_int_);
    std::signal(SIGTERM, old_term_);
  }
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;
  int Received() const { return g_stop_signal.load(); }

 private:
  void (*old_int_)(int) = nullptr;
  void (*old_term_)(int) = nullptr;
};

// Everything the coordinating process (the serial sweep, or rank 0) works with.
struct Coordinator {
  const SweepOptions& options;
  const SweepConfig& config;
  const std::vector<SweepPoint>& points;
  PointRunnerOptions runner_options;
  int jobs = 1;
  Clock::time_point t0;
  MpiSweep* mpi = nullptr;  // null: no MPI
  std::function<void(const std::string&)> log;
  // Continuation (continuation.hpp), filled by Run: grid index -> the grid index it continues
  // from, and back (those points write their final state); the points by grid index.
  std::map<std::size_t, std::size_t> predecessor = {};
  std::map<std::size_t, std::size_t> successor = {};
  std::map<std::size_t, const SweepPoint*> by_index = {};

  SweepSummary Run();

 private:
  void PlanContinuation();
  // Whether `p` may start: its predecessor (if any) is neither queued nor running.
  bool Ready(const SweepPoint& p, const std::set<std::size_t>& unfinished) const;
  // The run options of `p`, with its continuation start and final state.
  dem::RunOptions StartOptions(const SweepPoint& p, const SweepState& state,
                               std::int64_t checkpoint_every) const;
  // After `index` ended with a row: its predecessor's final state is no longer needed.
  void ReleaseState(std::size_t index) const;
  // Points whose record was written by a run whose sweep died before adding it: added now
  // without rerunning them. Returns how many.
  std::size_t RecoverRecords(SweepState& state, std::vector<SweepPoint>& queue,
                             std::map<std::size_t, double>& estimate);
  // Runs the queue to its end (or a stop signal); adds each result to the state.
  void RunQueue(SweepState& state, std::vector<SweepPoint>& queue,
                std::map<std::size_t, double>& estimate, std::int64_t checkpoint_every,
                SweepProgress& progress, SweepSummary& summary);
};

void Coordinator::PlanContinuation() {
  const auto pred = ContinuationPredecessors(points, ParseContinuation(config.continuation));
  for (std::size_t i = 0; i < points.size(); ++i) {
    by_index[points[i].index] = &points[i];
    if (pred[i]) {
      predecessor[points[i].index] = points[*pred[i]].index;
      successor[points[*pred[i]].index] = points[i].index;
    }
  }
}

bool Coordinator::Ready(const SweepPoint& p, const std::set<std::size_t>& unfinished) const {
  const auto it = predecessor.find(p.index);
  return it == predecessor.end() || unfinished.count(it->second) == 0;
}

dem::RunOptions Coordinator::StartOptions(const SweepPoint& p, const SweepState& state,
                                          std::int64_t checkpoint_every) const {
  const fs::path& work = runner_options.work;
  const fs::path checkpoint = work / p.id / "checkpoint.bin";
  dem::RunOptions o = PointRunOptions(config, p, checkpoint.string(), checkpoint_every);
  if (successor.count(p.index)) o.write_state_path = FinalStatePath(work, p).string();
  const auto it = predecessor.find(p.index);
  if (it != predecessor.end()) {
    const SweepPoint& pred = *by_index.at(it->second);
    std::string note;
    o.from_state_path = ChooseStartState(work, p, pred, state.IsDone(pred), checkpoint, &note);
    log("sweep: start  " + p.Describe() +
        (o.from_state_path.empty() ? ": " + note : " from the final state of " + pred.id));
  }
  return o;
}

void Coordinator::ReleaseState(std::size_t index) const {
  const auto it = predecessor.find(index);
  if (it == predecessor.end() || runner_options.keep_checkpoints) return;
  std::error_code ec;
  fs::remove(FinalStatePath(runner_options.work, *by_index.at(it->second)), ec);
}

SweepSummary Coordinator::Run() {
  SweepSummary summary;
  PlanContinuation();
  summary.points = points.size();
  const std::string& out = options.out;
  SweepState state(out, options.command, config, points);
  if (!out.empty() && fs::exists(out) && !options.resume && !options.dry_run) {
    throw std::invalid_argument(out + " exists: pass --resume to continue it, or remove it");
  }
  std::optional<WorkDirLock> lock;
  if (!options.dry_run) lock.emplace(runner_options.work);
  if (!out.empty()) state.LoadExisting();

  const ThroughputModel model = ChooseThroughput(options, config, state, runner_options);
  // Costly points are named before any work: a run at I = 1e-9 would take months.
  const std::string warnings = LongPointWarnings(points, state, model, options.warn_point_hours);
  if (!warnings.empty()) std::fputs(warnings.c_str(), stderr);
  if (options.dry_run) {
    summary.dry_run_table =
        DryRunTable(points, state, model, jobs, config.threads_per_run, HardwareCores());
    summary.wall_seconds = SecondsSince(t0);
    return summary;  // ~MpiSweep stops the workers
  }
  const std::int64_t checkpoint_every = CheckpointInterval(config, model);

  std::map<std::size_t, double> estimate;  // grid index -> estimated seconds
  std::vector<SweepPoint> queue =
      PendingQueue(points, state, model, options.order, &estimate, &summary.already_done);
  state.WriteSidecarAndDataset();  // the dataset exists (possibly header-only) from now on
  const std::size_t recovered = RecoverRecords(state, queue, estimate);
  summary.completed += recovered;

  const double interval = options.progress_interval > 0 ? options.progress_interval
                          : ::isatty(STDERR_FILENO)     ? 2.0
                                                        : 30.0;
  const int ranks = mpi ? mpi->Size() : 1;
  SweepProgress progress(points.size(), jobs * ranks, interval, log);
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "sweep: %zu points, %zu already done, %zu to run with %d job(s)%s, %s; "
                "fidelity %s; throughput %.3g p-steps/s (%s)",
                points.size(), summary.already_done + recovered, queue.size(), jobs,
                mpi ? (" x " + std::to_string(ranks) + " MPI ranks").c_str() : "",
                QueueOrderName(options.order), state.Label().c_str(),
                model.particle_steps_per_second, model.source.c_str());
  log(buf);

  RunQueue(state, queue, estimate, checkpoint_every, progress, summary);
  summary.wall_seconds = SecondsSince(t0);
  progress.Print(estimate, {}, true);
  return summary;
}

std::size_t Coordinator::RecoverRecords(SweepState& state, std::vector<SweepPoint>& queue,
                                        std::map<std::size_t, double>& estimate) {
  std::size_t recovered = 0;
  for (auto it = queue.begin(); it != queue.end();) {
    const fs::path rec = runner_options.work / it->id / "record.json";
    if (fs::exists(rec)) {
      PointResult f;
      f.index = it->index;
      f.ok = true;
      f.record_text = ReadText(rec);
      bool ok = false;
      state.Accept(f, &ok);
      if (ok) {
        log("sweep: recovered " + it->Describe() + " from its record");
        ReleaseState(it->index);
        estimate.erase(it->index);
        it = queue.erase(it);
        ++recovered;
        continue;
      }
      std::error_code ec;
      fs::remove(rec, ec);
    }
    ++it;
  }
  return recovered;
}

void Coordinator::RunQueue(SweepState& state, std::vector<SweepPoint>& queue,
                           std::map<std::size_t, double>& estimate, std::int64_t checkpoint_every,
                           SweepProgress& progress, SweepSummary& summary) {
  StopSignals signals;
  PointRunner runner(runner_options);
  std::map<std::size_t, double> remote_started;  // index -> seconds since t0 (MPI)
  std::set<std::size_t> unfinished;  // queued or running here (continuation waits on them)
  for (const auto& p : queue) unfinished.insert(p.index);
  auto handle = [&](const PointResult& f) {
    bool ok = false;
    log("sweep: " + state.Accept(f, &ok));
    progress.Finished(estimate[f.index], f.wall_seconds, ok);
    estimate.erase(f.index);
    remote_started.erase(f.index);
    unfinished.erase(f.index);
    if (ok) ReleaseState(f.index);
    ++(ok ? summary.completed : summary.failed);
  };
  if (mpi) mpi->StartWorkers(checkpoint_every);

  while (signals.Received() == 0) {
    // The next point in queue order whose predecessor has ended (every point without
    // continuation); the head of each chain is always ready, so the queue cannot stall.
    while (runner.Count() < static_cast<std::size_t>(jobs)) {
      auto next = std::find_if(queue.rbegin(), queue.rend(),
                               [&](const SweepPoint& p) { return Ready(p, unfinished); });
      if (next == queue.rend()) break;
      runner.Start(*next, StartOptions(*next, state, checkpoint_every));
      queue.erase(std::next(next).base());
    }
    for (const auto& f : runner.Poll()) handle(f);
    if (mpi) {
      for (const auto& f : mpi->Serve(queue, &remote_started, SecondsSince(t0))) handle(f);
    }
    if (queue.empty() && runner.Count() == 0 && (!mpi || mpi->AllWorkersDone())) break;
    auto elapsed = runner.Elapsed();
    for (const auto& [idx, t] : remote_started) elapsed[idx] = SecondsSince(t0) - t;
    progress.Print(estimate, elapsed, false);
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  if (const int sig = signals.Received(); sig != 0) {
    runner.StopAll(SIGTERM);
    throw std::runtime_error(std::string("interrupted by signal ") + std::to_string(sig) + "; " +
                             std::to_string(summary.completed) +
                             " points added; continue with --resume");
  }
}

}  // namespace

QueueOrder ParseQueueOrder(const std::string& name) {
  if (name == "longest-first") return QueueOrder::kLongestFirst;
  if (name == "cheapest-first") return QueueOrder::kCheapestFirst;
  throw std::invalid_argument("unknown queue order '" + name +
                              "' (longest-first or cheapest-first)");
}

const char* QueueOrderName(QueueOrder order) {
  return order == QueueOrder::kLongestFirst ? "longest-first" : "cheapest-first";
}

bool SweepOptions::IsValid(std::string* error) const {
  auto bad = [&](const std::string& m) {
    if (error) *error = m;
    return false;
  };
  if (config_path.empty()) return bad("--config is required");
  if (out.empty() && !dry_run) return bad("--out is required");
  if (jobs < 0) return bad("--jobs must be >= 1");
  if (shards < 1 || shard < 0 || shard >= shards) return bad("--shard must be i/n with 0 <= i < n");
  if (mpi && shards > 1) return bad("--mpi and --shard are alternatives: use one");
  if (rate < 0) return bad("--throughput must be > 0");
  if (!(warn_point_hours > 0)) return bad("--warn-point-hours must be > 0");
  return true;
}

std::string SweepSummary::BriefReport() const {
  char buf[256];
  std::snprintf(buf, sizeof buf,
                "sweep: %zu points: %zu already done, %zu completed, %zu failed, in %s", points,
                already_done, completed, failed, FormatDuration(wall_seconds).c_str());
  return buf;
}

SweepSummary RunSweep(const SweepOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument(error);
  std::optional<MpiSweep> mpi;
  if (options.mpi) mpi.emplace();  // throws without MPI
  const auto t0 = Clock::now();
  const SweepConfig config = LoadSweepConfig(options.config_path);
  if (ParseContinuation(config.continuation) != Continuation::kNone &&
      (options.shards > 1 || options.mpi)) {
    throw std::invalid_argument(
        "continuation \"" + config.continuation +
        "\" needs one sweep process (its points wait on each other's final states): "
        "run it without --shard and --mpi");
  }
  const std::vector<SweepPoint> points =
      SelectShard(ExpandGrid(config), options.shard, options.shards);
  const int jobs = options.jobs > 0
                       ? options.jobs
                       : std::max(1, HardwareCores() / std::max(1, config.threads_per_run));
  PointRunnerOptions runner;
  runner.mode = options.mode;
  runner.executable = options.runner;
  runner.work = options.out.empty() ? fs::path() : fs::path(options.out + ".work");
  runner.keep_checkpoints = options.keep_checkpoints;
  runner.command = options.command;
  auto log = options.log ? options.log : [](const std::string& line) {
    std::fprintf(stderr, "%s\n", line.c_str());
  };

  if (mpi && mpi->Rank() != 0) {
    SweepSummary summary = mpi->RunWorker(config, points, runner, jobs);
    summary.wall_seconds = SecondsSince(t0);
    return summary;
  }
  Coordinator c{options, config, points, runner, jobs, t0, mpi ? &*mpi : nullptr, log};
  return c.Run();
}

SweepStatus ReadSweepStatus(const std::string& csv_path, const std::string& config_path) {
  const calibration::Dataset ds = calibration::LoadDataset(csv_path);
  SweepStatus s;
  s.dataset = csv_path;
  s.fidelity = ds.sidecar->fidelity;
  s.rows = ds.rows.size();
  for (const auto& r : ds.failed) s.failed.push_back(r.point_id + ": " + r.error);
  if (config_path.empty()) return s;
  s.have_config = true;
  const SweepConfig config = LoadSweepConfig(config_path);
  for (const auto& p : ExpandGrid(config)) {
    const bool done = std::any_of(ds.rows.begin(), ds.rows.end(),
                                  [&](const auto& r) { return KeyOf(r) == p.Key(); });
    if (!done) s.pending.push_back(p.id);
  }
  return s;
}

std::string SweepStatus::Format() const {
  std::string out = "dataset " + dataset + "\nfidelity " + fidelity + "\nrows " +
                    std::to_string(rows) + "\nfailed " + std::to_string(failed.size()) + "\n";
  for (const auto& f : failed) out += "failed " + f + "\n";
  if (!have_config) return out;
  out += "pending " + std::to_string(pending.size()) + "\n";
  for (const auto& id : pending) out += "pending " + id + "\n";
  return out;
}

}  // namespace lode::sweep
