#include "sweep_cost.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <queue>
#include <stdexcept>

#include <nlohmann/json.hpp>

namespace lode::tools::sweep {

dem::Fidelity resolve_fidelity(const SweepConfig& config) {
  auto preset = dem::FidelityPreset(config.fidelity);
  if (!preset) {
    std::string names;
    for (const auto& n : dem::FidelityPresetNames()) names += (names.empty() ? "" : ", ") + n;
    throw std::invalid_argument("unknown fidelity preset '" + config.fidelity +
                                "' (known: " + names + ")");
  }
  dem::Fidelity f = *preset;
  for (const auto& [k, v] : config.overrides.items()) {
    auto num = [&]() {
      if (v.is_number()) return v.get<double>();
      if (v.is_string()) return std::stod(v.get<std::string>());
      throw std::invalid_argument("override '" + k + "' must be a number");
    };
    if (k == "particles")
      f.particles = static_cast<int>(num());
    else if (k == "target-pressure")
      f.target_pressure = num();
    else if (k == "dt")
      f.timestep = num();
    else if (k == "equilibration-strain")
      f.equilibration_strain = num();
    else if (k == "equilibration-time")
      f.equilibration_time = num();
    else if (k == "window-start")
      f.window_start = num();
    else if (k == "window-end")
      f.window_end = num();
    else if (k == "blocks")
      f.blocks = static_cast<int>(num());
    else if (k == "sample-interval")
      f.sample_interval = static_cast<int>(num());
    // Other overrides (e.g. contact-velocity) do not change the step count.
  }
  std::string error;
  if (!f.IsValid(&error)) throw std::invalid_argument("fidelity " + config.fidelity + ": " + error);
  return f;
}

std::string fidelity_knobs_json(const dem::Fidelity& f) {
  nlohmann::ordered_json j;
  j["name"] = f.name;
  dem::ForEachKnob(f, [&](const char* key, auto value) { j[key] = value; });
  return j.dump();
}

PointCost estimate_point_cost(const dem::Fidelity& f, double inertial_number) {
  PointCost c;
  c.strain_rate = inertial_number * std::sqrt(f.target_pressure);
  const double t_eq = std::max(f.equilibration_strain / c.strain_rate, f.equilibration_time);
  const dem::StrainWindow w = dem::EffectiveWindow(f, c.strain_rate * t_eq);
  c.end_strain = w.end;
  c.steps = std::ceil(w.end / c.strain_rate / f.timestep);
  c.particle_steps = c.steps * f.particles;
  return c;
}

double makespan_seconds(std::vector<double> durations, int slots) {
  if (slots < 1) slots = 1;
  std::sort(durations.begin(), durations.end(), std::greater<>());
  std::priority_queue<double, std::vector<double>, std::greater<>> free_at;
  for (int k = 0; k < slots; ++k) free_at.push(0.0);
  double end = 0.0;
  for (double d : durations) {
    const double start = free_at.top();
    free_at.pop();
    free_at.push(start + d);
    end = std::max(end, start + d);
  }
  return end;
}

std::string format_duration(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "?";
  char buf[64];
  const long s = std::lround(seconds);
  if (s >= 86400) {
    std::snprintf(buf, sizeof buf, "%ldd%02ldh", s / 86400, (s % 86400) / 3600);
  } else if (s >= 3600) {
    std::snprintf(buf, sizeof buf, "%ldh%02ldm", s / 3600, (s % 3600) / 60);
  } else if (s >= 60) {
    std::snprintf(buf, sizeof buf, "%ldm%02lds", s / 60, s % 60);
  } else {
    std::snprintf(buf, sizeof buf, "%lds", s);
  }
  return buf;
}

}  // namespace lode::tools::sweep
