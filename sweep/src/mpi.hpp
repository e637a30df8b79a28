#pragma once
// MPI for a sweep (Open MPI; the only file with `#ifdef LODE_HAVE_MPI` is mpi.cpp). Rank 0
// keeps the queue and the dataset; every rank (rank 0 included) runs points with its own
// PointRunner. A worker asks rank 0 for a point whenever a slot is free and sends each result
// back (the record as text), so only rank 0 touches the dataset and no shared file system is
// needed for it. Private to the sweep library.

#include <cstddef>
#include <cstdint>
#include <map>
#include <memory>
#include <vector>

#include "lode/sweep/config.hpp"
#include "lode/sweep/point_runner.hpp"
#include "lode/sweep/run.hpp"

namespace lode::sweep {

// Whether this build has MPI.
bool MpiAvailable();

class MpiSweep {
 public:
  // Initialises MPI (unless already initialised). Throws std::invalid_argument without MPI.
  MpiSweep();
  // Rank 0: releases workers still waiting for the checkpoint interval (a stop), so that an
  // error on rank 0 does not leave mpirun hanging; finalises MPI if it initialised it.
  ~MpiSweep();
  MpiSweep(const MpiSweep&) = delete;
  MpiSweep& operator=(const MpiSweep&) = delete;

  int Rank() const;
  int Size() const;

  // Worker (rank > 0): waits for the checkpoint interval, then runs what rank 0 hands out
  // until it says there is no more. Returns what this rank ran.
  SweepSummary RunWorker(const SweepConfig& config, const std::vector<SweepPoint>& points,
                         const PointRunnerOptions& runner, int jobs);

  // Rank 0: sends the checkpoint interval to the workers (they start asking for points).
  void StartWorkers(std::int64_t checkpoint_every);
  // Rank 0: answers the workers' requests from the back of `queue` (recording when each
  // point left in *remote_started, seconds since the sweep's start = `now`) and returns the
  // results they sent.
  std::vector<PointResult> Serve(std::vector<SweepPoint>& queue,
                                 std::map<std::size_t, double>* remote_started, double now);
  // Rank 0: every worker has been told there is no more and every result has come back.
  bool AllWorkersDone() const;

 private:
  struct State;
  std::unique_ptr<State> state_;
};

}  // namespace lode::sweep
