#pragma once
// Berendsen-type isotropic barostat on the cell size (docs/conventions.md §3, dem_methods.md §2.7):
//   V <- V (1 + (P − P_T)/P_T · Δt/T_B),  i.e. a linear factor s = (…)^{1/3} applied to the
// cell and to all positions about the origin, peculiar velocities unchanged.
// Near jamming d ln P / d ln V is 10²–10³ (§7), so with the early T_B = 0.2 τ the raw law
// would change the volume by tens of percent per step; the per-step change is therefore
// capped. The cap is tied to the flow: the barostat may not strain the cell faster than
// `max_rate_factor` × ε̇_S (linear), so it never outruns the imposed deformation, and an
// absolute ceiling `max_linear_step` guards very fast flows.

#include <string>

namespace lode::dem {

class BerendsenBarostat {
 public:
  struct Options {
    double target_pressure = 1e-5;  // P_T in k/a
    double max_rate_factor = 1.0;   // cap on |ds/dt| in units of ε̇_S
    double max_linear_step = 1e-3;  // absolute cap on |s − 1| per step
    bool IsValid(std::string* error) const;
  };

  BerendsenBarostat() = default;
  explicit BerendsenBarostat(Options options) : options_(options) {}

  // Linear scale factor for one step of length dt at measured pressure P, time constant
  // T_B and flow rate ε̇_S (for the cap). Returns 1 for non-finite P (the caller's blow-up
  // check reports those).
  double LinearScale(double pressure, double dt, double time_constant, double strain_rate) const;
  const Options& GetOptions() const { return options_; }

 private:
  Options options_;
};

// The barostat time constant's schedule (docs/conventions.md §3): T_B = 0.2 τ while equilibrating,
// then T_B = 0.1 T_c with T_c = 0.1 ε̇_S^{−3/2} (k/m)^{1/4} (units k = m = 1).
struct BarostatSchedule {
  double equilibration_time_constant = 0.2;  // τ
  double late_factor = 0.1;                  // T_B = late_factor · T_c
  double tc_prefactor = 0.1;                 // T_c = tc_prefactor · ε̇_S^{−3/2}
  double TimeConstant(bool equilibrated, double strain_rate) const;
  bool IsValid(std::string* error) const;
  bool operator==(const BarostatSchedule&) const = default;
};

}  // namespace lode::dem
