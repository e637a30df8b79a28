// Units of the dataset columns (dataset.hpp, DatasetColumnUnit), written into every sidecar so
// that a dataset describes itself. Units as in docs/conventions.md §1: a (mean grain diameter),
// k/a (stress), τ (time), ε_S (strain measure sqrt(J2) of the accumulated strain).
#include <map>
#include <string>
#include <string_view>

#include "lode/calibration/dataset.hpp"

namespace lode::calibration {

namespace {

bool EndsWith(std::string_view s, std::string_view tail) {
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

const std::map<std::string, std::string, std::less<>>& Units() {
  static const std::map<std::string, std::string, std::less<>> kUnits = {
      // Columns of the format.
      {"flow", "name (simple-shear, lode)"},
      {"mu_s", "1"},
      {"inertial_number_target", "1"},
      {"strain_rate", "1/tau (eps_S rate, sqrt(J2(d)))"},
      {"target_pressure", "k/a"},
      {"mu", "1"},
      {"pressure", "k/a"},
      {"inertial_number", "1"},
      {"inertial_number_gamma", "1"},
      {"volume_fraction", "1"},
      {"coordination", "contacts per grain"},
      {"particles", "count"},
      {"steps", "count"},
      {"strain_window", "eps_S"},
      {"wall_seconds", "s"},
      {"particle_steps_per_second", "1/s"},
      {"seed", "integer"},
      {"fidelity", "text (preset[+overrides])"},
      {"status", "text (ok, failed)"},
      {"error", "text"},
      {"point_id", "text"},
      // Keys of the run record that become columns (dem/run_record.hpp).
      {"lode_angle_rate", "rad"},
      {"lode_angle_stress", "rad"},
      {"kinetic_share", "1"},
      {"list_builds", "count"},
      {"max_overlap", "a"},
      {"max_overlap_bound", "a (fraction of the smaller diameter)"},
      {"mean_diameter", "a"},
      {"near_skin", "a"},
      {"skin", "a"},
      {"samples", "count"},
      {"shear_rate", "1/tau"},
      {"time_step", "tau"},
      {"threads", "count"},
      {"version", "text (lode version)"},
      {"record_format", "text"},
      {"resumed", "true/false"},
      {"stress_antisymmetric_ratio", "1"},
      {"equilibration_end_strain", "eps_S"},
      {"cell_min_width_ratio", "1"},
      {"cell_reductions", "count"},
      {"contact_velocity", "text (peculiar, full)"},
      {"flow_name", "text"},
      {"kind", "text"},
      {"statistical_inefficiency", "series rows"},
      {"effective_samples", "count"},
      {"series_stride", "stress samples per series row"},
      {"mu_detected", "1"},
      {"mu_relative_error", "1"},
      {"target_error_mu", "1 (relative)"},
      {"time_series", "path, relative to the record"},
      {"steady_state_method", "text"},
      {"averaging", "text"},
      {"stop_reason", "text"},
      {"origin_step", "count"},
      {"continued_from", "path"},
      {"barostat_tb_equilibration", "tau"},
      {"barostat_tc_prefactor", "1"},
      {"barostat_tb_late_factor", "1"},
      {"barostat_max_rate_factor", "1"},
      {"barostat_max_linear_step", "1 (relative per step)"},
      {"mu_stderr_detected", "1 (1-sigma standard error)"},
      {"max_strain", "eps_S"},
      {"target_error_theta_deg", "deg (1-sigma)"},
      // The fidelity knobs of each row's run (dem/fidelity.hpp).
      {"fidelity_knobs_particles", "count"},
      {"fidelity_knobs_target_pressure", "k/a"},
      {"fidelity_knobs_timestep", "tau"},
      {"fidelity_knobs_equilibration_strain", "eps_S"},
      {"fidelity_knobs_equilibration_time", "tau"},
      {"fidelity_knobs_window_start", "eps_S"},
      {"fidelity_knobs_window_end", "eps_S"},
      {"fidelity_knobs_blocks", "count"},
      {"fidelity_knobs_sample_interval", "steps"},
      {"fidelity_knobs_target_error_mu", "1 (relative 1-sigma)"},
      {"fidelity_knobs_target_error_theta_deg", "deg (1-sigma)"},
      {"fidelity_knobs_max_strain", "eps_S"},
      {"fidelity_knobs_detect_start", "true/false"},
  };
  return kUnits;
}

}  // namespace

std::string DatasetColumnUnit(std::string_view name) {
  const auto& units = Units();
  if (auto it = units.find(name); it != units.end()) return it->second;
  if (name.rfind("stress_", 0) == 0 && name.size() >= 9) return "k/a (Cauchy, tension positive)";
  if (EndsWith(name, "_deg")) return "deg";
  if (EndsWith(name, "_stderr")) {
    const std::string base = DatasetColumnUnit(name.substr(0, name.size() - 7));
    return base + " (1-sigma standard error)";
  }
  if (EndsWith(name, "_strain") || name.find("window_") != std::string_view::npos) return "eps_S";
  if (name.rfind("fidelity_knobs_", 0) == 0) return "the preset knob's (docs/conventions.md §3)";
  return "as the run record's key (docs/conventions.md §6)";
}

}  // namespace lode::calibration
