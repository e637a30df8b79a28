#pragma once
// `lode calibrate --scene`: plan (plan.hpp) → DEM sweeps → fit → selection → model file and
// report, adaptive and resumable (docs/scenes.md).
//
// Pass 1 runs the plan's training and held-out grids. Each candidate family (cheapest first)
// is fitted to the training rows only; it meets the tolerance when, at every held-out point,
// |μ_model − μ_DEM| / μ_DEM ≤ T − b (the tolerance less the preset's bias bound: the held-out
// point's own noise only makes this harder). The first family that meets it is written. If
// none does, the held-out point with the largest error (or the largest 2σ of the model there)
// joins the training set and new held-out points are planned at the geometric midpoints
// between it and its neighbours, and the next pass runs them, until the tolerance is met, the
// CPU budget would be exceeded, or max_passes is reached; then the most accurate family is
// written and the report says that the tolerance was not met.
//
// Work folder (default OUT.work/): plan.json, and per pass and grid pass-K-ROLE-J.sweep.json (the
// sweep config) and pass-K-ROLE-J.csv (its dataset, sidecar pass-K-ROLE-J.json). Every grid is a
// resumable sweep: running `lode calibrate` again with the same scene continues where it stopped
// (the passes are deterministic functions of the data, so they are planned again alike).

#include <functional>
#include <string>
#include <vector>

#include "lode/constitutive/envelope.hpp"
#include "lode/scene/plan.hpp"
#include "lode/sweep/point_runner.hpp"

namespace lode::scene {

// Runs one sweep: config file → dataset CSV (resume: continue an existing dataset).
using SweepRunner = std::function<void(const std::string& config_path,
                                       const std::string& dataset_path, bool resume)>;

struct CalibrateOptions {
  std::string out;   // the model file
  std::string work;  // default: out + ".work"
  PlanOptions plan;
  int max_passes = 4;
  int jobs = 0;  // points at a time (0: cores); the default runner only
  sweep::RunMode mode = sweep::RunMode::kChildProcess;
  std::string command;                          // recorded in the model file and the report
  std::function<void(const std::string&)> log;  // progress lines (default: stderr)
  SweepRunner run_sweep;                        // default: sweep::RunSweep
};

struct HeldOutPoint {
  double inertial_number = 0.0;  // target
  FlowType flow;
  double mu = 0.0;
  double mu_stderr = 0.0;
  double mu_model = 0.0;
  double model_stderr = 0.0;  // 1σ of the model's prediction (parameter covariance)
  double relative_error = 0.0;
};

struct CandidateResult {
  constitutive::EnvelopeKind kind = constitutive::EnvelopeKind::kDp;
  bool fitted = false;
  std::string error;  // why the fit failed
  double max_relative_error = 0.0;
  bool meets = false;
  std::vector<HeldOutPoint> held_out;
};

struct CalibrateResult {
  bool met = false;
  constitutive::EnvelopeKind kind = constitutive::EnvelopeKind::kDp;
  int passes = 0;
  std::size_t training_points = 0;
  std::size_t held_out_points = 0;
  std::vector<CandidateResult> candidates;  // of the last pass
  double particle_steps = 0.0;              // of every DEM point run
  // The runs' wall seconds, summed. Each run has one thread, so this is their CPU time when
  // every run had a core to itself; contention (more jobs than cores) inflates it.
  double run_seconds = 0.0;
  std::string model_path;
  std::string report_path;
  std::string report;  // the Markdown report written to report_path
  std::string Summary() const;
};

// Throws std::invalid_argument (bad scene or options), BudgetError (plan over budget) or
// std::runtime_error (a sweep or the fit failed).
CalibrateResult Calibrate(const Scene& scene, const CalibrateOptions& options);

}  // namespace lode::scene
