#pragma once
// One steady-state DEM run = one point of a stress envelope (docs/conventions.md §3 protocol):
//   1. random initial state at φ ≈ 0.52, overlaps relaxed (engine, dem_methods.md §8);
//   2. flow at (ε̇_S, θ_D) with ε̇_S = I_target sqrt(P_T/ρ)/⟨d⟩ and the barostat at
//      T_B = 0.2 τ until ε_S ≥ equilibration_strain and t ≥ equilibration_time;
//   3. T_B = 0.1 T_c, T_c = 0.1 ε̇_S^{−3/2} (k/m)^{1/4};
//   4. block averages over the strain window (fidelity.hpp), then the run ends; or, for a run
//      with target errors (Fidelity::Targeted), averages over the window detected from the
//      run's own time series (equilibration.hpp) until every target is met or the strain
//      cap is reached.
// Every run keeps its time series (time_series.hpp) and reports the detected steady state.
// A run may start from another run's final state (from_state_path, written with
// write_state_path): continuation; its strains and times count from that state.
// The phases are implemented in dem/src/steady_state_run.hpp.
// Flows: simple shear (Lees–Edwards cell, u = γ̇ y x̂, γ̇ = 2 ε̇_S) or an irrotational flow of
// any Lode angle θ_D ∈ [−30°, 30°] in a generalized Kraynik–Reinelt cell (gkr_cell.hpp).
// ε_S = ε̇_S t is the strain measure of both (so simple shear at γ = 2 ε_S).
//
// Shaped like Ceres' Solver: RunOptions with defaults and IsValid(), RunSummary with
// BriefReport()/FullReport(), progress through a callback.

#include "lode/constitutive/flow_type.hpp"
#include "lode/dem/barostat.hpp"
#include "lode/dem/fidelity.hpp"
#include "lode/dem/system.hpp"
#include "lode/dem/time_series.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <functional>
#include <string>

namespace lode::dem {

struct RunOptions {
  FlowType flow = FlowType::SimpleShear();  // simple shear or irrotational at θ_D
  // The flow as the caller spelled it ("simple-shear", "lode", "txc", "pure-shear", "txe"),
  // echoed into the run record's "flow_name"; the physics depends on `flow` only.
  std::string flow_name = "simple-shear";
  double inertial_number = 0.1;  // target I
  double mu_s = 0.1;             // sliding friction
  Fidelity fidelity = *FidelityPreset("smoke");
  std::uint64_t seed = 1;
  int threads = 1;
  ContactVelocity contact_velocity = ContactVelocity::kPeculiar;
  double skin = 0.25;
  double near_skin = 0.03;          // second-level contact list (SystemOptions::near_skin)
  double max_overlap = 0.25;        // blow-up bound (fraction of the smaller diameter)
  double barostat_max_rate = 1.0;   // cap: |d ln L/dt| ≤ this × ε̇_S (barostat.hpp)
  double barostat_max_step = 1e-3;  // cap: |s − 1| ≤ this per barostat application
  BarostatSchedule schedule;
  double gkr_hysteresis = 0.01;

  // Checkpoints (checkpoint.hpp): every `checkpoint_every` steps to `checkpoint_path`
  // (0: never); with `resume`, continue from `checkpoint_path` when it exists.
  std::string checkpoint_path;
  std::int64_t checkpoint_every = 0;
  bool resume = false;
  // Continuation: start from the final state of another run (a file written with
  // write_state_path); empty = a fresh random state. The flow kind, N, μ_s, dt, skin and
  // contact-velocity mode must match; I, θ_D and P_T may differ.
  std::string from_state_path;
  // Write the final state here (atomically) when the run ends; empty = not written.
  std::string write_state_path;
  // Progress callback interval (wall seconds).
  double progress_interval = 5.0;

  bool IsValid(std::string* error) const;
  // The strain rate ε̇_S implied by the target I: I sqrt(P_T/ρ)/⟨d⟩ with ρ = 1, ⟨d⟩ = 1.
  double StrainRate() const;
  // Canonical "key=value" lines of everything that determines the result (for checkpoints).
  std::string Fingerprint() const;
  // Every field equal (run_options_json.hpp round-trips all of them).
  bool operator==(const RunOptions&) const = default;
};

struct RunProgress {
  std::int64_t step = 0;
  std::int64_t total_steps_estimate = 0;
  double strain = 0.0;        // ε_S
  bool equilibrated = false;  // phase 3 reached
  double mu = 0.0;            // instantaneous (last sample)
  double pressure = 0.0;      // instantaneous (last sample)
  double wall_seconds = 0.0;
  double eta_seconds = 0.0;
};

// A steady-state point. Angles: radians unless the name ends in _deg. Stress tension positive.
struct RunSummary {
  // Inputs echoed
  double strain_rate = 0.0;  // ε̇_S
  double shear_rate = 0.0;   // γ̇ (simple shear), 0 otherwise
  double target_pressure = 0.0;
  double mean_diameter = 1.0;
  int particles = 0;
  // Means and block standard errors over the window
  Eigen::Matrix3d stress = Eigen::Matrix3d::Zero();         // symmetric part of mean T
  Eigen::Matrix3d stress_stderr = Eigen::Matrix3d::Zero();  // per component
  double stress_antisymmetric_ratio = 0.0;                  // |skew(T)|_F / |dev sym(T)|_F
  double pressure = 0.0, pressure_stderr = 0.0;
  double mu = 0.0, mu_stderr = 0.0;
  double inertial_number = 0.0, inertial_number_stderr = 0.0;
  double lode_angle_stress = 0.0, lode_angle_stress_stderr = 0.0;
  double lode_angle_rate = 0.0;
  double lode_angle_difference_stderr = 0.0;             // of θ_σ − θ_D (= that of θ_σ)
  double misalignment = 0.0, misalignment_stderr = 0.0;  // angle of principal frames σ vs d
  Eigen::Vector3d stress_principal_values = Eigen::Vector3d::Zero();    // descending
  Eigen::Matrix3d stress_principal_axes = Eigen::Matrix3d::Identity();  // columns
  Eigen::Vector3d rate_principal_values = Eigen::Vector3d::Zero();
  Eigen::Matrix3d rate_principal_axes = Eigen::Matrix3d::Identity();
  Eigen::Matrix3d rate = Eigen::Matrix3d::Zero();  // D = sym(L)
  double kinetic_share = 0.0;                      // P_kin / P
  double volume_fraction = 0.0, coordination = 0.0;
  double max_overlap_seen = 0.0;
  // Run bookkeeping
  double window_start = 0.0, window_end = 0.0;  // ε_S averaged
  double equilibration_end_strain = 0.0;
  long samples = 0;
  std::int64_t steps = 0;
  double wall_seconds = 0.0;
  double particle_steps_per_second = 0.0;
  double cell_min_width_ratio = 1.0;  // min over the run of w_min / V^{1/3}
  std::int64_t cell_reductions = 0;   // GKR reductions or Lees–Edwards flips
  std::int64_t list_builds = 0;
  bool resumed = false;
  std::int64_t resumed_from_step = 0;
  // Averaging and stopping: "fixed-window" (block averages over window_start…window_end),
  // "detected-window" (targeted runs: series rows from window_start_detected to the end, errors
  // from each quantity's statistical inefficiency) or "floor-window" (targeted runs with
  // detect_start false: the same from the protocol's window start); stop_reason "window-end",
  // "targets-met" or "max-strain".
  std::string averaging;
  std::string stop_reason;
  // Steady state detected from the μ series after phase 2 (both kinds of run). g and the
  // effective samples are of the window averaged in a targeted run ("detected-window" or
  // "floor-window"), of the detected window in a fixed-window run:
  std::string steady_state_method;                     // "chodera2016-geyer" (equilibration.hpp)
  double window_start_detected = 0.0;                  // ε_S of the detected start
  double statistical_inefficiency = 1.0;               // g of μ, in series rows
  double statistical_inefficiency_strain = 0.0;        // g × ε_S per row
  double effective_samples = 0.0;                      // rows / g
  double mu_detected = 0.0, mu_stderr_detected = 0.0;  // μ of the mean stress there, error
  double lode_angle_stress_stderr_detected = 0.0;      // of θ_σ there (radians)
  int series_stride = 1;                               // stress samples per series row
  TimeSeries series;
  std::string continued_from;    // RunOptions::from_state_path
  std::int64_t origin_step = 0;  // engine step count at the start of the run

  std::string BriefReport() const;
  std::string FullReport() const;
};

using ProgressCallback = std::function<void(const RunProgress&)>;
// Sees the engine after every step (final = false) and once more after the last step
// (final = true, same step), e.g. to write particle dumps (particle_dump.hpp). strain is ε_S.
// It must not change the state; an exception it throws ends the run.
using StepObserver =
    std::function<void(std::int64_t step, double strain, const System& system, bool final)>;

// Runs the protocol. Throws std::invalid_argument for invalid options and
// std::runtime_error for failures (a blow-up names the step and the checkpoint kept).
RunSummary RunSteadyState(const RunOptions& options, const ProgressCallback& progress = {},
                          const StepObserver& observer = {});

}  // namespace lode::dem
