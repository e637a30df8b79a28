#pragma once
// Cost model of a sweep (docs/conventions.md §7): the steps of
// one point follow from its fidelity knobs and target I exactly as the run protocol schedules
// them; seconds follow from a particle-steps/s rate that is measured, not assumed (earlier rows
// of the dataset, records of earlier runs, or a short calibration run), and a sweep's wall time
// from scheduling its points on the job slots (longest first, as the sweep runs them).

#include <string>
#include <vector>

#include "lode/dem/fidelity.hpp"

namespace lode::sweep {

// The knobs of a fidelity (its name included) as a JSON object text: the dataset sidecar's
// "fidelity_knobs", compared on --resume.
std::string FidelityKnobsJson(const dem::Fidelity& f);

struct PointCost {
  double strain_rate =
      0.0;  // eps_S = I sqrt(P_T / rho) / <d>, rho = <d> = 1 (docs/conventions.md §3)
  double end_strain = 0.0;  // eps_S at the end of the run (end of the averaging window)
  double steps = 0.0;
  double particle_steps = 0.0;
};

// Scatter of μ in a steady state: the relative 1σ error of a window's mean μ times the square
// root of the window's strain, at N = 1000 (it scales as 1/sqrt(N)). Measured on
// `lode dem run` records (μ_s = 0.1, I = 0.1, windows of about 16 strain units; docs/accuracy.md,
// "Pricing targeted runs"): 0.0145–0.0158 in simple shear, 0.0122–0.0125 in TXC (N = 1000 and
// 4000, P_T = 1e-4 and 1e-5). The cost model uses the largest, rounded up; a caller with
// records of its own passes their value.
inline constexpr double kMuScatterAtN1000 = 0.016;

// Steps of one run: phase 2 lasts until eps_S reaches equilibration_strain and t reaches
// equilibration_time, whichever is later; the averaging window (dem::EffectiveWindow) then runs
// to its end. Simple shear counts strain the same way (eps_S = gamma/2). A run with a target on
// μ (f.target_error_mu > 0) runs its window at least to its end and then until the relative
// error mu_scatter·sqrt(1000/N)/sqrt(window) reaches the target, capped at f.max_strain; a
// target on θ_σ alone is priced at the minimum window.
PointCost EstimatePointCost(const dem::Fidelity& f, double inertial_number,
                            double mu_scatter = kMuScatterAtN1000);

// Throughput of one run, particle-steps per second per run, and where it came from.
struct ThroughputModel {
  double particle_steps_per_second = 0.0;
  std::string source;  // e.g. "median of 12 rows of data/x.csv", "calibration run", "--throughput"
  bool measured = false;

  double Seconds(double particle_steps) const { return particle_steps / particle_steps_per_second; }
};

// Wall time of running jobs with these durations on `slots` parallel slots, longest first
// (list scheduling, the order the sweep uses).
double MakespanSeconds(std::vector<double> durations, int slots);

// "1h02m", "4m10s", "12s".
std::string FormatDuration(double seconds);

}  // namespace lode::sweep
