#pragma once
// Planning a sweep before it runs: the throughput the cost model uses (given, read from the
// dataset, or measured by a short calibration run), the checkpoint interval, the dry-run
// table, and the queue of pending points. Private to the sweep library.

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "lode/sweep/config.hpp"
#include "lode/sweep/cost.hpp"
#include "lode/sweep/point_runner.hpp"
#include "lode/sweep/run.hpp"
#include "state.hpp"

namespace lode::sweep {

// --throughput, else the median rate of the dataset's rows, else (calibrate) a short simple-shear
// run at the sweep's N, P_T and dt, else an assumed rate flagged as not measured.
ThroughputModel ChooseThroughput(const SweepOptions& options, const SweepConfig& config,
                                 const SweepState& state, const PointRunnerOptions& runner);

// The config's checkpoint_every, or for "auto" about 30 s of wall time (>= 1000 steps).
std::int64_t CheckpointInterval(const SweepConfig& config, const ThroughputModel& model);

// Every point with its estimated cost, and the total (the --dry-run output).
std::string DryRunTable(const std::vector<SweepPoint>& points, const SweepState& state,
                        const ThroughputModel& model, int jobs, int threads, int cores);

// Warning lines ("lode sweep: warning: ...") for the pending points estimated to run longer than
// `hours` each: the first five by name, then a count. Empty when there are none.
std::string LongPointWarnings(const std::vector<SweepPoint>& points, const SweepState& state,
                              const ThroughputModel& model, double hours);

// The pending points in `order` from the back (pop_back takes the next one to start), with their
// estimated seconds by grid index. Points of equal cost keep the grid order. Counts the points
// already done.
std::vector<SweepPoint> PendingQueue(const std::vector<SweepPoint>& points, const SweepState& state,
                                     const ThroughputModel& model, QueueOrder order,
                                     std::map<std::size_t, double>* estimate,
                                     std::size_t* already_done);

}  // namespace lode::sweep
