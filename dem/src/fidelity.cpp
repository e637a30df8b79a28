// Fidelity presets (SPEC §7). Costs per preset are measured in docs/flow_types.md.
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
  return true;
}

std::optional<Fidelity> FidelityPreset(std::string_view name) {
  Fidelity f;
  f.name = std::string(name);
  if (name == "smoke") {
    // Seconds: small, soft-pressure (P_T = 1e-3: 10× fewer steps per strain than 1e-5).
    // N = 300 and a window of one strain unit: with fewer particles or a shorter window the
    // TXE stress Lode angle is pulled several degrees inward by slow fluctuations of the
    // lateral stresses (docs/flow_types.md).
    f.particles = 300;
    f.target_pressure = 1e-3;
    f.equilibration_strain = 0.3;
    f.window_start = 0.5;
    f.window_end = 1.5;
    f.blocks = 8;
    return f;
  }
  if (name == "quick") {
    // A few CPU minutes per point at I = 0.1 (docs/flow_types.md).
    f.particles = 1000;
    f.target_pressure = 1e-4;
    f.equilibration_strain = 0.5;
    f.window_start = 1.0;
    f.window_end = 5.0;
    f.blocks = 10;
    return f;
  }
  if (name == "standard") {
    f.particles = 4000;
    f.target_pressure = 1e-5;
    f.equilibration_strain = 0.5;
    f.equilibration_time = 1e4;
    f.window_start = 1.0;
    f.window_end = 6.0;
    f.blocks = 20;
    return f;
  }
  if (name == "paper") {
    // SPEC §3 as written: N = 40000, P_T = 1e-5, phase 2 until strain 0.5 and 1e5 τ.
    f.particles = 40000;
    f.target_pressure = 1e-5;
    f.equilibration_strain = 0.5;
    f.equilibration_time = 1e5;
    f.window_start = 1.0;
    f.window_end = 10.0;
    f.blocks = 20;
    return f;
  }
  return std::nullopt;
}

std::vector<std::string> FidelityPresetNames() {
  return {"smoke", "quick", "standard", "paper"};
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
