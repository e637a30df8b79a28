#pragma once
// Planning a scene (docs/scenes.md): from a scene's needs (scene.hpp) to the DEM points, the
// per-point error target, the candidate model families and the predicted CPU cost.
//
// Points. Training: inertial numbers log-spaced over [I_min, I_max], two per decade and at least
// four (a rate law has three parameters per flow type); flow types: the scene's named flows, or
// for a θ_D range its ends and evenly spaced angles at most 30° apart. States of zero weight
// are left out. Held out of the fit (validation): the geometric midpoints of the training I at
// the scene's heaviest flow, and for a θ_D range the midpoints of the training angles at the
// median training I. Only the scene's flow types are planned.
//
// Error budget. With T the tolerance (relative) and b the measured bias bound of the preset
// against the converged reference (PresetBiasBound), r = T − b is shared equally between the
// statistical error of the fitted model (its 2σ) and its model-form error (what the held-out
// points test). A fitted curve of p = 3 parameters through n points predicts with about
// σ_point·sqrt(p/n), so each point runs to the 1σ target σ_point = (r/4)·sqrt(n/p), at most r/2
// (so a held-out point resolves the tolerance) and at least 0.2 %.
//
// Model family. A scene that visits one flow type needs no Lode-angle dependence: DP fitted to
// that flow. Otherwise every family is a candidate, cheapest first, and the held-out points
// decide (calibrate.hpp).
//
// Preset. The scene's "fidelity", or with "auto" (the default) the cheaper of `targeted` and
// `reference` among those whose bias bound lies below the tolerance: a biased preset leaves less
// of the tolerance to statistics, so its points must run longer.
//
// Cost. sweep::EstimatePointCost with the target (its μ-scatter model prices the window a
// targeted run needs), at a measured or given throughput; wall time by list scheduling on
// `jobs` slots. A CPU budget that the plan exceeds is refused with the tolerance it would buy.

#include <stdexcept>
#include <string>
#include <vector>

#include "lode/constitutive/envelope.hpp"
#include "lode/constitutive/flow_type.hpp"
#include "lode/dem/fidelity.hpp"
#include "lode/scene/scene.hpp"
#include "lode/sweep/cost.hpp"

namespace lode::scene {

// Bias bounds against `standard` (N = 4000, P_T = 1e-5), |measured Δμ| + 1σ of the worst flow
// type (docs/accuracy.md, "Bias budget"): `targeted` and `quick` (N = 1000, P_T = 1e-4; TXC
// 3.35 + 0.41 %) and `reference` (N = 1000, P_T = 1e-5; simple shear at standard's physics,
// 0.96 + 0.35 %).
inline constexpr double kTargetedPresetBias = 0.038;
inline constexpr double kReferencePresetBias = 0.013;

// Relative bound of a preset's bias on μ against the converged reference (docs/accuracy.md,
// "Bias budget"); throws std::invalid_argument for a preset without a measured bound.
double PresetBiasBound(const std::string& fidelity);

struct ErrorBudget {
  double tolerance = 0.0;     // T, relative
  double preset_bias = 0.0;   // b
  double statistical = 0.0;   // allowance for the fitted model's 2σ
  double model_form = 0.0;    // allowance for the model-form error
  double point_target = 0.0;  // σ_point, relative 1σ of each DEM point
  int parameters_per_flow = 3;
  int points_per_flow = 0;
};

// One product grid of points (one sweep config): its inertial numbers × its flows.
struct PlannedSweep {
  std::string role;  // "train" or "validate"
  std::vector<double> inertial_numbers;
  std::vector<FlowType> flows;
  std::size_t Points() const { return inertial_numbers.size() * flows.size(); }
};

struct PlanOptions {
  double particle_steps_per_second = 0.0;  // per run; 0: kAssumedParticleStepsPerSecond
  int jobs = 1;                            // runs at a time, for the wall-time estimate
  double mu_scatter = sweep::kMuScatterAtN1000;
};

// The throughput the plan assumes without --throughput: N = 1000, P_T = 1e-4 on one core of the
// development machine (docs/scenes.md).
inline constexpr double kAssumedParticleStepsPerSecond = 8e6;

struct ScenePlan {
  Scene scene;
  std::string preset;                // the DEM preset of the points (the scene's, or chosen)
  dem::Fidelity fidelity;            // the preset with the target and the strain cap
  std::vector<PlannedSweep> sweeps;  // the training grid first, then the held-out grids
  ErrorBudget budget;
  std::vector<constitutive::EnvelopeKind> models;  // candidates, cheapest first
  std::string model_reason;
  double particle_steps = 0.0;
  double cpu_seconds = 0.0;
  double wall_seconds = 0.0;
  // The reference grid (8 I from 1e-3 to 0.2 × θ_D from −30° to 30° by 10° and simple shear)
  // at the same preset and target, for comparison.
  double full_grid_points = 0.0;
  double full_grid_particle_steps = 0.0;
  double full_grid_cpu_seconds = 0.0;
  sweep::ThroughputModel throughput;

  // The sweep config (SWEEP.json text, docs/sweeps.md) of one planned grid.
  std::string SweepConfigJson(const PlannedSweep& s) const;
  std::string Summary() const;  // the lines `lode plan` prints
  std::string ToJson() const;   // everything above, machine-readable
};

// A CPU budget the plan cannot meet.
class BudgetError : public std::runtime_error {
 public:
  BudgetError(const std::string& what, double affordable_tolerance_pct)
      : std::runtime_error(what), affordable_tolerance_pct_(affordable_tolerance_pct) {}
  // The smallest tolerance the budget buys (NaN if none does).
  double AffordableTolerancePct() const { return affordable_tolerance_pct_; }

 private:
  double affordable_tolerance_pct_;
};

// Deterministic. Throws std::invalid_argument (bad scene, tolerance at or below the preset's
// bias) or BudgetError.
ScenePlan PlanScene(const Scene& scene, const PlanOptions& options = {});

// Writes the plan: the training sweep config to `out` (a SWEEP.json), each held-out grid to
// STEM.validate-K.json and the whole plan to STEM.plan.json beside it (STEM: `out` without
// .json). Returns the paths written.
std::vector<std::string> WritePlanFiles(const ScenePlan& plan, const std::string& out);

// `x` to three significant digits, as planned inertial numbers and targets are written (they
// become point ids and sweep-config values, so they must round-trip through text).
double RoundSignificant(double x);

// The per-point cost of a planned grid (particle-steps), as PlanScene prices it.
double GridParticleSteps(const dem::Fidelity& f, const std::vector<double>& inertial_numbers,
                         std::size_t flows, double mu_scatter);

}  // namespace lode::scene
