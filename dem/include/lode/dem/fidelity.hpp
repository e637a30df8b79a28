#pragma once
// Fidelity presets (docs/conventions.md §7): the costly knobs of one steady-state DEM run, under a
// name, each overridable from the command line (`lode dem run --<option> VALUE`).
//
//   knob                      option                   unit
//   particles                 --particles              count
//   target_pressure           --target-pressure        k/a (P_T; cost ∝ P_T^{-1/2} at fixed I)
//   timestep                  --dt                     τ = sqrt(m/k)
//   equilibration_strain      --equilibration-strain   ε_S (phase 2 ends after this strain …)
//   equilibration_time        --equilibration-time     τ   (… and time; docs/conventions.md §3)
//   window_start              --window-start           ε_S (averaging starts here …)
//   window_end                --window-end             ε_S (… and ends here: the run's end)
//   blocks                    --blocks                 count (block averages, standard errors)
//   sample_interval           --sample-interval        steps between stress samples
//   target_error_mu           --target-error-mu        relative 1σ of μ (0: no target)
//   target_error_theta_deg    --target-error-theta-deg 1σ of θ_σ in degrees (0: no target)
//   max_strain                --max-strain             ε_S cap of a run with targets
//   detect_start              --detect-start           true/false (where a targeted run's
//                                                      window starts, below)
//
// A run with a target (target_error_mu or target_error_theta_deg > 0) is "targeted": it
// runs at least to the end of the window below, then goes on until every target is met on
// its averaging window or ε_S reaches max_strain (docs/accuracy.md). That window starts at the
// start detected from the μ series (equilibration.hpp; detect_start true) or at the protocol's
// floor, window_start (detect_start false: the detected start is then only reported). Measured
// across seeds, errors stated on a detected start of a short series are too small by about 2,
// those on the floor's window are right (docs/accuracy.md, "Error bars against the scatter
// across seeds"). The three target knobs and detect_start are listed by ForEachKnob only when
// they differ from their defaults, so the knob lists of earlier runs stay as they were.
//
// When the equilibration time floor ends phase 2 after window_start, the window is shifted
// so that it starts (window_start − equilibration_strain) after the end of phase 2 and keeps
// its length (see docs/flow_types.md); the record states the window actually used.

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace lode::dem {

struct Fidelity {
  std::string name = "custom";
  int particles = 1000;
  double target_pressure = 1e-4;
  double timestep = 0.02;
  double equilibration_strain = 0.5;
  double equilibration_time = 0.0;
  double window_start = 1.0;
  double window_end = 5.0;
  int blocks = 10;
  int sample_interval = 10;
  double target_error_mu = 0.0;
  double target_error_theta_deg = 0.0;
  double max_strain = 0.0;
  bool detect_start = true;

  bool Targeted() const { return target_error_mu > 0.0 || target_error_theta_deg > 0.0; }
  bool IsValid(std::string* error) const;
  bool operator==(const Fidelity&) const = default;
};

// Calls visit(key, value) for every knob in declaration order (name excluded), keys as in the
// run record's "fidelity_knobs": the one list that every writer of the knobs uses.
template <class Visit>
void ForEachKnob(const Fidelity& f, Visit&& visit) {
  visit("particles", f.particles);
  visit("target_pressure", f.target_pressure);
  visit("timestep", f.timestep);
  visit("equilibration_strain", f.equilibration_strain);
  visit("equilibration_time", f.equilibration_time);
  visit("window_start", f.window_start);
  visit("window_end", f.window_end);
  visit("blocks", f.blocks);
  visit("sample_interval", f.sample_interval);
  if (f.target_error_mu > 0.0) visit("target_error_mu", f.target_error_mu);
  if (f.target_error_theta_deg > 0.0) visit("target_error_theta_deg", f.target_error_theta_deg);
  if (f.max_strain > 0.0) visit("max_strain", f.max_strain);
  if (!f.detect_start) visit("detect_start", f.detect_start);
}

// The named presets: "smoke" (seconds, used by the tests), "quick", "standard", "paper", and
// "targeted" (quick's N and P_T, run until μ is known to 1 % or ε_S = 20; docs/accuracy.md), and
// "reference" (targeted at standard's P_T = 1e-5: the preset of the reference data).
std::optional<Fidelity> FidelityPreset(std::string_view name);
std::vector<std::string> FidelityPresetNames();

// Strain window actually averaged, given the strain at which phase 2 ended.
struct StrainWindow {
  double start = 0.0;
  double end = 0.0;
};
StrainWindow EffectiveWindow(const Fidelity& f, double equilibration_end_strain);

}  // namespace lode::dem
