// Fidelity presets (docs/conventions.md §7). Costs per preset are measured in docs/flow_types.md.
#include "lode/dem/fidelity.hpp"

#include <algorithm>
#include <cmath>

namespace lode::dem {

bool Fidelity::IsValid(std::string* error) const {
  auto fail = [&](const std::string& msg) {
    if (error) *error = msg;
    return false;
  };
  if (particles < 8) return fail("--particles must be at least 8");
  if (!(target_pressure > 0.0 && std::isfinite(target_pressure))) {
    return fail("--target-pressure must be positive");
  }
  if (!(timestep > 0.0 && timestep <= 0.1)) return fail("--dt must lie in (0, 0.1]");
  if (!(equilibration_strain >= 0.0 && std::isfinite(equilibration_strain))) {
    return fail("--equilibration-strain must be >= 0");
  }
  if (!(equilibration_time >= 0.0 && std::isfinite(equilibration_time))) {
    return fail("--equilibration-time must be >= 0");
  }
  if (!(window_start >= equilibration_strain)) {
    return fail("--window-start must be >= --equilibration-strain");
  }
  if (!(window_end > window_start && std::isfinite(window_end))) {
    return fail("--window-end must be > --window-start");
  }
  if (blocks < 2) return fail("--blocks must be at least 2");
  if (sample_interval < 1) return fail("--sample-interval must be at least 1");
  if (!(target_error_mu >= 0.0 && target_error_mu < 1.0)) {
    return fail("--target-error-mu must lie in [0, 1) (relative; 0: no target)");
  }
  if (!(target_error_theta_deg >= 0.0 && target_error_theta_deg < 90.0)) {
    return fail("--target-error-theta-deg must lie in [0, 90) (degrees; 0: no target)");
  }
  if (!(max_strain >= 0.0 && std::isfinite(max_strain))) return fail("--max-strain must be >= 0");
  if (Targeted() && !(max_strain >= window_end)) {
    return fail("--max-strain must be given and >= --window-end when a target error is set");
  }
  return true;
}

namespace {

// Defined by its targets: quick's N and P_T; phase 2 to ε_S = 2, then averaging from ε_S = 2
// (the floor, not a detected start) over at least 2 strain units, until μ is known to 1 % (1σ,
// the window's statistical inefficiency), capped at ε_S = 20. Measured across seeds, this is
// the protocol whose stated errors match the scatter (docs/accuracy.md, "Error bars against
// the scatter across seeds"); phase 2 to 0.5 with a detected start stated them 2× too small.
Fidelity Targeted() {
  return Fidelity{.name = "targeted",
                  .particles = 1000,
                  .target_pressure = 1e-4,
                  .equilibration_strain = 2.0,
                  .window_start = 2.0,
                  .window_end = 4.0,
                  .blocks = 10,
                  .target_error_mu = 0.01,
                  .max_strain = 20.0,
                  .detect_start = false};
}

// The presets in the order listed; knobs not named keep the Fidelity defaults.
const std::vector<Fidelity>& Presets() {
  static const std::vector<Fidelity> kPresets = {
      // Seconds: small, soft-pressure (P_T = 1e-3: 10× fewer steps per strain than 1e-5).
      // N = 300 and a window of one strain unit: with fewer particles or a shorter window the
      // TXE stress Lode angle is pulled several degrees inward by slow fluctuations of the
      // lateral stresses (docs/flow_types.md).
      Fidelity{.name = "smoke",
               .particles = 300,
               .target_pressure = 1e-3,
               .equilibration_strain = 0.3,
               .window_start = 0.5,
               .window_end = 1.5,
               .blocks = 8},
      // A few CPU minutes per point at I = 0.1 (docs/flow_types.md).
      Fidelity{.name = "quick",
               .particles = 1000,
               .target_pressure = 1e-4,
               .equilibration_strain = 0.5,
               .window_start = 1.0,
               .window_end = 5.0,
               .blocks = 10},
      Fidelity{.name = "standard",
               .particles = 4000,
               .target_pressure = 1e-5,
               .equilibration_strain = 0.5,
               .equilibration_time = 1e4,
               .window_start = 1.0,
               .window_end = 6.0,
               .blocks = 20},
      // docs/conventions.md §3: N = 40000, P_T = 1e-5, phase 2 until strain 0.5 and 1e5 τ.
      Fidelity{.name = "paper",
               .particles = 40000,
               .target_pressure = 1e-5,
               .equilibration_strain = 0.5,
               .equilibration_time = 1e5,
               .window_start = 1.0,
               .window_end = 10.0,
               .blocks = 20},
      Targeted(),
      // The recommended preset of the reference data: targeted at standard's P_T. Measured at
      // I = 0.1 (docs/accuracy.md, "Bias budget"): N = 1000 against 4000 moves μ by less than
      // its error; P_T = 1e-4 against 1e-5 lowers it by 1.2 % (simple shear) to 2.7 % (TXC).
      [] {
        Fidelity f = Targeted();
        f.name = "reference";
        f.target_pressure = 1e-5;
        return f;
      }(),
  };
  return kPresets;
}

}  // namespace

std::optional<Fidelity> FidelityPreset(std::string_view name) {
  for (const Fidelity& f : Presets())
    if (f.name == name) return f;
  return std::nullopt;
}

std::vector<std::string> FidelityPresetNames() {
  std::vector<std::string> names;
  for (const Fidelity& f : Presets()) names.push_back(f.name);
  return names;
}

StrainWindow EffectiveWindow(const Fidelity& f, double equilibration_end_strain) {
  const double length = f.window_end - f.window_start;
  const double settle = f.window_start - f.equilibration_strain;
  StrainWindow w;
  w.start = std::max(f.window_start, equilibration_end_strain + settle);
  w.end = w.start + length;
  return w;
}

}  // namespace lode::dem
