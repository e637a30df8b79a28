#pragma once
// The steady-state protocol of protocol.hpp as its phases (docs/conventions.md §3):
//   Initialize()  — phase 1: a fresh random state, a checkpoint (resume) or the final state of
//                   another run (continuation, RunOptions::from_state_path);
//   Equilibrate() — phase 2: flow with T_B = 0.2 τ until the strain and time floors;
//   Average()     — phase 3: the late barostat; a fixed window, or (targeted runs) until the
//                   target errors are met on the detected window or the strain cap;
//   Summarize()   — means, standard errors, steady-state detection and bookkeeping.
// Private to lode::dem; RunSteadyState (protocol.cpp) runs the four in order.

#include "lode/dem/barostat.hpp"
#include "lode/dem/block_average.hpp"
#include "lode/dem/gkr_cell.hpp"
#include "lode/dem/protocol.hpp"
#include "lode/dem/system.hpp"
#include "lode/dem/time_series.hpp"

#include <Eigen/Core>

#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>

namespace lode::dem {

// Sample vector layout of the block accumulator of fixed-window runs.
inline constexpr int kRunStress = 0;    // 9: Cauchy T (tension positive), row-major, full
inline constexpr int kRunKineticP = 9;  // kinetic pressure tr(Π_kin)/3
inline constexpr int kRunCoordination = 10;
inline constexpr int kRunPhi = 11;
inline constexpr int kRunComponents = 12;

// Everything of the protocol that is not in the engine (saved in checkpoints).
struct ProtocolState {
  bool equilibrated = false;
  double equilibration_end_strain = 0.0;
  double window_start = 0.0, window_end = 0.0;
  std::int64_t end_step = 0;  // fixed runs: the end; targeted runs: the earliest end
  double min_width_ratio = 1.0;
  double max_overlap_seen = 0.0;
  double last_mu = 0.0, last_pressure = 0.0;
  std::int64_t basis_changes = 0;  // Lees–Edwards flips (simple shear), accumulated
  std::int64_t list_builds = 0;    // accumulated over segments
  double wall_before = 0.0;        // wall seconds of earlier segments (resumed runs)
  std::int64_t start_step = 0;     // step count when this segment started
  bool resumed = false;
  // Step count at the start of the run (0, or that of the state a continued run starts from):
  // strains and times of this run are measured from it.
  std::int64_t origin_step = 0;
  // Targeted runs: next step at which the stopping rule is evaluated; 0 = not yet set.
  std::int64_t next_check_step = 0;
  int stop = 0;  // 0: running, 1: targets met, 2: strain cap (targeted runs)
};

class SteadyStateRun {
 public:
  SteadyStateRun(const RunOptions& options, const ProgressCallback& progress,
                 StepObserver observer = {});
  // The observer's last call (final = true) with the state at the end of the run.
  void NotifyFinal() const;
  SteadyStateRun(const SteadyStateRun&) = delete;
  SteadyStateRun& operator=(const SteadyStateRun&) = delete;

  void Initialize();
  void Equilibrate();
  void Average();
  RunSummary Summarize() const;
  // Final state for continuation (RunOptions::write_state_path).
  void WriteState(const std::string& path) const;

 private:
  void StartFresh();
  void Resume();
  void StartFromState(const std::string& path);
  void WriteCheckpoint();
  void FinishInitialization();

  // One step of phases 2 and 3: engine step, stress sample, barostat, cell, bookkeeping.
  void Step();
  void StepAndSample(System& sys, std::int64_t k, std::int64_t si, bool sample);
  // Checkpoint and progress after each step.
  void AfterStep();
  void BeginAveraging(double strain);
  // Targeted runs: evaluates the stopping rule at its check steps.
  void CheckTargets();
  std::runtime_error BlowUp(std::int64_t step, const std::string& what) const;
  double Strain(std::int64_t step) const;
  double WallNow() const;

  // Errors reached on the averaging window (targeted rule and summary), and the detection.
  struct DetectedErrors {
    std::size_t first_row = 0;  // first row at or after the equilibration end
    std::size_t start_row = 0;  // first row averaged: detected_row, or the floor's row
    double g = 1.0, effective_samples = 0.0;
    double mu = 0.0, mu_stderr = 0.0;  // mean and error of the row μ
    double theta_stderr = 0.0;         // radians
    std::size_t detected_row = 0;      // start detected from the μ series
    double detected_mu_stderr = 0.0, detected_theta_stderr = 0.0;  // on the detected window
  };
  // report_detection false (the stopping rule) skips the detection where the window starts at
  // the floor: only the summary reports it then.
  std::optional<DetectedErrors> Detect(bool report_detection = true) const;

  const RunOptions& o_;
  const ProgressCallback& progress_;
  StepObserver observer_;
  std::chrono::steady_clock::time_point wall_start_;
  bool lode_ = false;
  double rate_ = 0.0, dt_ = 0.0;
  Eigen::Matrix3d l_ = Eigen::Matrix3d::Zero();
  Eigen::Vector3d principal_ = Eigen::Vector3d::Zero();
  SystemOptions so_;
  std::optional<BerendsenBarostat> barostat_;
  GkrCell::Options go_;
  std::string fingerprint_;

  ProtocolState ps_;
  BlockAverager averager_;
  TimeSeries series_;
  std::unique_ptr<System> system_;
  std::optional<GkrCell> gkr_;
  std::int64_t last_checkpoint_step_ = -1;
  double steps_per_strain_ = 0.0;
  double eq_steps_estimate_ = 0.0;
  double next_progress_ = 0.0;
  double mean_diameter_ = 1.0;
  std::int64_t seen_basis_changes_ = 0, seen_list_builds_ = 0;
};

}  // namespace lode::dem
