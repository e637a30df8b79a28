// Run record JSON (run_record.hpp; keys documented in docs/flow_types.md).
#include "lode/dem/run_record.hpp"

#include "lode/constitutive/version.hpp"
#include "lode/dem/checkpoint.hpp"

#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <numbers>
#include <string>

namespace lode::dem {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

nlohmann::json Row9(const Eigen::Matrix3d& m) {
  nlohmann::json a = nlohmann::json::array();
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) a.push_back(m(i, j));
  return a;
}

nlohmann::json Vec(const Eigen::Vector3d& v) {
  return {v[0], v[1], v[2]};
}

// Columns as a list of 3 vectors (axis k = entry k).
nlohmann::json Axes(const Eigen::Matrix3d& m) {
  return {Vec(m.col(0)), Vec(m.col(1)), Vec(m.col(2))};
}

// JSON has no NaN/Inf: write null for them.
nlohmann::json Number(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json();
}

}  // namespace

std::string RunRecordJson(const RunOptions& o, const RunSummary& s, const std::string& command,
                          const std::string& time_series) {
  const bool lode = o.flow.IsIrrotational();
  const Fidelity& f = o.fidelity;
  nlohmann::json j;
  j["record_format"] = kRunRecordFormat;
  j["kind"] = "lode-dem-run";
  // Inputs.
  j["flow"] = std::string(o.flow.KindName());
  j["flow_name"] = o.flow_name;
  j["mu_s"] = o.mu_s;
  j["inertial_number_target"] = o.inertial_number;
  j["strain_rate"] = s.strain_rate;
  j["shear_rate"] = lode ? nlohmann::json() : nlohmann::json(s.shear_rate);
  j["target_pressure"] = s.target_pressure;
  j["time_step"] = f.timestep;
  j["particles"] = s.particles;
  j["seed"] = o.seed;
  j["threads"] = o.threads;
  j["contact_velocity"] = ToString(o.contact_velocity);
  j["fidelity"] = f.name;
  nlohmann::json knobs = nlohmann::json::object();
  ForEachKnob(f, [&](const char* key, auto value) { knobs[key] = value; });
  j["fidelity_knobs"] = knobs;
  j["barostat"] = {{"tb_equilibration", o.schedule.equilibration_time_constant},
                   {"tb_late_factor", o.schedule.late_factor},
                   {"tc_prefactor", o.schedule.tc_prefactor},
                   {"max_rate_factor", o.barostat_max_rate},
                   {"max_linear_step", o.barostat_max_step}};
  j["skin"] = o.skin;
  j["near_skin"] = o.near_skin;
  j["max_overlap_bound"] = o.max_overlap;
  // Measurements.
  j["mu"] = Number(s.mu);
  j["mu_stderr"] = Number(s.mu_stderr);
  j["pressure"] = Number(s.pressure);
  j["pressure_stderr"] = Number(s.pressure_stderr);
  j["inertial_number"] = Number(s.inertial_number);
  j["inertial_number_stderr"] = Number(s.inertial_number_stderr);
  j["inertial_number_gamma"] = lode ? nlohmann::json() : Number(2.0 * s.inertial_number);
  j["lode_angle_stress"] = Number(s.lode_angle_stress);
  j["lode_angle_stress_deg"] = Number(s.lode_angle_stress / kDeg);
  j["lode_angle_stress_stderr_deg"] = Number(s.lode_angle_stress_stderr / kDeg);
  j["lode_angle_rate"] = Number(s.lode_angle_rate);
  j["lode_angle_rate_deg"] = Number(s.lode_angle_rate / kDeg);
  j["lode_angle_difference_deg"] = Number((s.lode_angle_stress - s.lode_angle_rate) / kDeg);
  j["lode_angle_difference_stderr_deg"] = Number(s.lode_angle_difference_stderr / kDeg);
  j["misalignment_deg"] = Number(s.misalignment / kDeg);
  j["misalignment_stderr_deg"] = Number(s.misalignment_stderr / kDeg);
  j["stress"] = Row9(s.stress);
  j["stress_stderr"] = Row9(s.stress_stderr);
  j["stress_principal_values"] = Vec(s.stress_principal_values);
  j["stress_principal_axes"] = Axes(s.stress_principal_axes);
  j["rate"] = Row9(s.rate);
  j["rate_principal_values"] = Vec(s.rate_principal_values);
  j["rate_principal_axes"] = Axes(s.rate_principal_axes);
  j["stress_antisymmetric_ratio"] = Number(s.stress_antisymmetric_ratio);
  j["kinetic_share"] = Number(s.kinetic_share);
  j["volume_fraction"] = Number(s.volume_fraction);
  j["coordination"] = Number(s.coordination);
  j["max_overlap"] = Number(s.max_overlap_seen);
  j["mean_diameter"] = s.mean_diameter;
  // Run bookkeeping.
  j["strain_window"] = {s.window_start, s.window_end};
  j["equilibration_end_strain"] = s.equilibration_end_strain;
  j["samples"] = s.samples;
  j["steps"] = s.steps;
  j["wall_seconds"] = s.wall_seconds;
  j["particle_steps_per_second"] = s.particle_steps_per_second;
  j["cell_min_width_ratio"] = s.cell_min_width_ratio;
  j["cell_reductions"] = s.cell_reductions;
  j["list_builds"] = s.list_builds;
  j["resumed"] = s.resumed;
  // Steady state and stopping (added in record format 1; docs/accuracy.md).
  j["averaging"] = s.averaging;
  j["stop_reason"] = s.stop_reason;
  j["steady_state_method"] = s.steady_state_method;
  j["window_start_detected"] = Number(s.window_start_detected);
  j["statistical_inefficiency"] = Number(s.statistical_inefficiency);
  j["statistical_inefficiency_strain"] = Number(s.statistical_inefficiency_strain);
  j["effective_samples"] = Number(s.effective_samples);
  j["mu_detected"] = Number(s.mu_detected);
  j["mu_stderr_detected"] = Number(s.mu_stderr_detected);
  j["lode_angle_stress_stderr_detected_deg"] = Number(s.lode_angle_stress_stderr_detected / kDeg);
  j["mu_relative_error"] = Number(s.mu != 0.0 ? s.mu_stderr / std::abs(s.mu) : NAN);
  j["target_error_mu"] =
      f.target_error_mu > 0.0 ? nlohmann::json(f.target_error_mu) : nlohmann::json();
  j["target_error_theta_deg"] =
      f.target_error_theta_deg > 0.0 ? nlohmann::json(f.target_error_theta_deg) : nlohmann::json();
  j["max_strain"] = f.max_strain > 0.0 ? nlohmann::json(f.max_strain) : nlohmann::json();
  j["series_stride"] = s.series_stride;
  j["time_series"] = time_series.empty() ? nlohmann::json() : nlohmann::json(time_series);
  j["continued_from"] =
      s.continued_from.empty() ? nlohmann::json() : nlohmann::json(s.continued_from);
  j["origin_step"] = s.origin_step;
  j["version"] = std::string(lode::Version());
  j["conventions"] =
      std::string(lode::Conventions()) +
      ". Record: angles in degrees where the key ends in _deg, otherwise radians; stress is "
      "the symmetric part of the mean Cauchy stress (tension positive), row-major "
      "[xx,xy,xz,yx,yy,yz,zx,zy,zz] in the flow frame; strains are eps_S = eps_dot_S t "
      "(simple shear: gamma = 2 eps_S); I = eps_dot_S <d> sqrt(rho/P), inertial_number_gamma = "
      "gamma_dot <d> sqrt(rho/P); misalignment = angle between the principal frames of the "
      "mean stress and of D; stderr = block standard errors; units k = m = a = 1.";
  j["command"] = command;
  return j.dump(2) + "\n";
}

std::string TimeSeriesPathFor(const std::string& record_path) {
  std::filesystem::path p(record_path);
  if (p.extension() == ".json") p.replace_extension();
  return p.string() + ".series.csv";
}

void WriteRunRecord(const RunOptions& o, const RunSummary& s, const std::string& command,
                    const std::string& record_path) {
  const std::string series_path = TimeSeriesPathFor(record_path);
  WriteFileAtomic(series_path, TimeSeriesCsv(s.series, command));
  const std::string relative = std::filesystem::path(series_path).filename().string();
  WriteFileAtomic(record_path, RunRecordJson(o, s, command, relative));
}

}  // namespace lode::dem
