// Phase 4 of the steady-state protocol: the run summary (steady_state_run.hpp), and its
// text reports (protocol.hpp).
#include "lode/constitutive/angle_label.hpp"
#include "lode/constitutive/invariants.hpp"
#include "lode/dem/equilibration.hpp"
#include "steady_state_run.hpp"

#include <cmath>
#include <iomanip>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace lode::dem {
namespace {

namespace lc = lode::constitutive;
constexpr double kDeg = std::numbers::pi / 180.0;

Eigen::Matrix3d StressOf(const Eigen::VectorXd& v) {
  Eigen::Matrix3d t;
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) t(a, b) = v[kRunStress + 3 * a + b];
  return t;
}

Eigen::Matrix3d Sym(const Eigen::Matrix3d& t) {
  return 0.5 * (t + t.transpose());
}

double PressureOf(const Eigen::VectorXd& v) {
  return -StressOf(v).trace() / 3.0;
}
double MuOf(const Eigen::VectorXd& v) {
  const Eigen::Matrix3d t = Sym(StressOf(v));
  return lc::ShearMagnitude(t) / lc::Pressure(t);
}
double LodeOf(const Eigen::VectorXd& v) {
  return lc::LodeAngleEigen(Sym(StressOf(v)));
}

// Standard error of the mean of f over rows [start, n) with its own inefficiency.
template <class F>
double RowError(const std::vector<SeriesRow>& rows, std::size_t start, F f) {
  std::vector<double> v;
  v.reserve(rows.size() - start);
  for (std::size_t i = start; i < rows.size(); ++i) v.push_back(f(rows[i]));
  return WindowStatistics(v, 0).standard_error;
}

}  // namespace

RunSummary SteadyStateRun::Summarize() const {
  const System& sys = *system_;
  const Fidelity& f = o_.fidelity;
  RunSummary r;
  r.strain_rate = rate_;
  r.shear_rate = lode_ ? 0.0 : 2.0 * rate_;
  r.target_pressure = f.target_pressure;
  r.mean_diameter = mean_diameter_;
  r.particles = sys.Size();
  r.rate = Sym(l_);
  const double density = so_.density;
  auto inertial = [&](double p) { return rate_ * mean_diameter_ * std::sqrt(density / p); };
  const std::optional<DetectedErrors> detected = Detect();
  const std::vector<SeriesRow>& rows = series_.Rows();

  if (!f.Targeted()) {
    if (averager_.Samples() == 0 || averager_.FilledBlocks() < 2) {
      throw std::runtime_error(
          "the averaging window holds fewer than two filled blocks; "
          "increase --window-end or lower --sample-interval");
    }
    const Eigen::VectorXd mean = averager_.Mean();
    const Eigen::Matrix3d t_full = StressOf(mean);
    r.stress = Sym(t_full);
    for (int a = 0; a < 3; ++a) {
      for (int b = 0; b < 3; ++b) {
        r.stress_stderr(a, b) = averager_.StandardError([a, b](const Eigen::VectorXd& v) {
          return 0.5 * (v[kRunStress + 3 * a + b] + v[kRunStress + 3 * b + a]);
        });
      }
    }
    const Eigen::Matrix3d dev = lc::Deviator(r.stress);
    r.stress_antisymmetric_ratio = 0.5 * (t_full - t_full.transpose()).norm() / dev.norm();
    r.pressure = lc::Pressure(r.stress);
    r.pressure_stderr = averager_.StandardError(PressureOf);
    r.mu = lc::ShearMagnitude(r.stress) / r.pressure;
    r.mu_stderr = averager_.StandardError(MuOf);
    r.inertial_number = inertial(r.pressure);
    r.inertial_number_stderr =
        averager_.StandardError([&](const Eigen::VectorXd& v) { return inertial(PressureOf(v)); });
    r.lode_angle_stress = lc::LodeAngleEigen(r.stress);
    r.lode_angle_stress_stderr = averager_.StandardError(LodeOf);
    r.misalignment = lc::PrincipalAxesAngle(r.stress, r.rate);
    r.misalignment_stderr = averager_.StandardError(
        [&](const Eigen::VectorXd& v) { return lc::PrincipalAxesAngle(Sym(StressOf(v)), r.rate); });
    r.kinetic_share = mean[kRunKineticP] / r.pressure;
    r.volume_fraction = mean[kRunPhi];
    r.coordination = mean[kRunCoordination];
    r.window_start = ps_.window_start;
    r.window_end = ps_.window_end;
    r.samples = averager_.Samples();
    r.averaging = "fixed-window";
    r.stop_reason = "window-end";
  } else {
    if (!detected) {
      throw std::runtime_error("the run holds fewer than 4 time-series rows after phase 2");
    }
    const std::size_t start = detected->start_row;
    Eigen::Matrix3d t_full = Eigen::Matrix3d::Zero();
    double kin = 0.0, z = 0.0, phi = 0.0;
    for (std::size_t i = start; i < rows.size(); ++i) {
      t_full += rows[i].stress;
      kin += rows[i].kinetic_pressure;
      z += rows[i].coordination;
      phi += rows[i].volume_fraction;
    }
    const double n = static_cast<double>(rows.size() - start);
    t_full /= n;
    r.stress = Sym(t_full);
    for (int a = 0; a < 3; ++a) {
      for (int b = 0; b < 3; ++b) {
        r.stress_stderr(a, b) = RowError(rows, start, [a, b](const SeriesRow& w) {
          return 0.5 * (w.stress(a, b) + w.stress(b, a));
        });
      }
    }
    const Eigen::Matrix3d dev = lc::Deviator(r.stress);
    r.stress_antisymmetric_ratio = 0.5 * (t_full - t_full.transpose()).norm() / dev.norm();
    r.pressure = lc::Pressure(r.stress);
    r.pressure_stderr = RowError(rows, start, [](const SeriesRow& w) { return w.Pressure(); });
    r.mu = lc::ShearMagnitude(r.stress) / r.pressure;
    r.mu_stderr = detected->mu_stderr;
    r.inertial_number = inertial(r.pressure);
    r.inertial_number_stderr =
        RowError(rows, start, [&](const SeriesRow& w) { return inertial(w.Pressure()); });
    r.lode_angle_stress = lc::LodeAngleEigen(r.stress);
    r.lode_angle_stress_stderr = detected->theta_stderr;
    r.misalignment = lc::PrincipalAxesAngle(r.stress, r.rate);
    r.misalignment_stderr = RowError(rows, start, [&](const SeriesRow& w) {
      return lc::PrincipalAxesAngle(Sym(w.stress), r.rate);
    });
    r.kinetic_share = kin / n / r.pressure;
    r.volume_fraction = phi / n;
    r.coordination = z / n;
    r.window_start = rows[start].strain;
    r.window_end = Strain(sys.StepCount());
    r.samples = static_cast<long>(rows.size() - start) * series_.Stride();
    r.averaging = f.detect_start ? "detected-window" : "floor-window";
    r.stop_reason = ps_.stop == 1 ? "targets-met" : "max-strain";
  }
  r.lode_angle_rate = lc::LodeAngleEigen(r.rate);
  r.lode_angle_difference_stderr = r.lode_angle_stress_stderr;
  const lc::PrincipalDecomposition ps_stress = lc::Principal(r.stress);
  r.stress_principal_values = ps_stress.values;
  r.stress_principal_axes = ps_stress.axes;
  const lc::PrincipalDecomposition ps_rate = lc::Principal(r.rate);
  r.rate_principal_values = ps_rate.values;
  r.rate_principal_axes = ps_rate.axes;
  r.max_overlap_seen = ps_.max_overlap_seen;
  r.equilibration_end_strain = ps_.equilibration_end_strain;
  r.steps = sys.StepCount() - ps_.origin_step;
  r.wall_seconds = ps_.wall_before + WallNow();
  r.particle_steps_per_second =
      r.wall_seconds > 0 ? static_cast<double>(r.steps) * r.particles / r.wall_seconds : 0.0;
  r.cell_min_width_ratio = ps_.min_width_ratio;
  r.cell_reductions = lode_ ? gkr_->Reductions() : ps_.basis_changes;
  r.list_builds = ps_.list_builds;
  r.resumed = ps_.resumed;
  r.resumed_from_step = ps_.start_step;

  // Steady state detected from the series (both modes).
  r.steady_state_method = "chodera2016-geyer";
  r.series_stride = series_.Stride();
  // g and the effective samples are those of the window averaged (targeted runs) or of the
  // detected window (fixed-window runs, whose errors come from blocks); the *_detected values
  // are always those of the detected window.
  if (detected) {
    const std::size_t start = detected->start_row;
    r.statistical_inefficiency = detected->g;
    const double span = rows.back().strain - rows[start].strain;
    const double per_row =
        rows.size() - start > 1 ? span / static_cast<double>(rows.size() - start - 1) : 0.0;
    r.statistical_inefficiency_strain = detected->g * per_row;
    r.effective_samples = detected->effective_samples;
    const std::size_t found = detected->detected_row;
    r.window_start_detected = rows[found].strain;
    // μ of the mean stress over the detected window (the mean of the row μ is biased upward
    // by the fluctuations of |dev σ|).
    Eigen::Matrix3d t = Eigen::Matrix3d::Zero();
    for (std::size_t i = found; i < rows.size(); ++i) t += rows[i].stress;
    const Eigen::Matrix3d sym = Sym(t / static_cast<double>(rows.size() - found));
    r.mu_detected = lc::ShearMagnitude(sym) / lc::Pressure(sym);
    r.mu_stderr_detected = detected->detected_mu_stderr;
    r.lode_angle_stress_stderr_detected = detected->detected_theta_stderr;
  }
  r.series = series_;
  r.continued_from = o_.from_state_path;
  r.origin_step = ps_.origin_step;
  return r;
}

// ------------------------------------------------------------------------------------------
std::string RunSummary::BriefReport() const {
  std::ostringstream os;
  os << std::setprecision(4) << "mu = " << mu << " ± " << mu_stderr << ", P = " << pressure << " ± "
     << pressure_stderr << ", I = " << inertial_number << ", "
     << AngleLabel("θ_σ", lode_angle_stress / kDeg, lode_angle_stress_stderr / kDeg) << ", "
     << AngleLabel("θ_D", lode_angle_rate / kDeg) << ", "
     << AngleLabel("misalignment", misalignment / kDeg, misalignment_stderr / kDeg)
     << ", phi = " << volume_fraction << ", Z = " << coordination << " (" << steps << " steps, "
     << wall_seconds << " s)";
  return os.str();
}

std::string RunSummary::FullReport() const {
  std::ostringstream os;
  os << BriefReport() << "\n" << std::setprecision(6);
  os << "  strain rate eps_S = " << strain_rate << ", P_T = " << target_pressure
     << ", N = " << particles << "\n";
  os << "  window eps_S in [" << window_start << ", " << window_end << "], " << samples
     << " samples; equilibration ended at eps_S = " << equilibration_end_strain << "\n";
  os << "  " << averaging << ", stop: " << stop_reason
     << "; detected start eps_S = " << window_start_detected << ", g = " << statistical_inefficiency
     << " rows (" << statistical_inefficiency_strain << " strain), N_eff = " << effective_samples
     << "\n";
  os << "  kinetic share " << kinetic_share << ", antisymmetric/deviatoric stress "
     << stress_antisymmetric_ratio << ", max overlap " << max_overlap_seen << "\n";
  os << "  cell: min width / V^(1/3) = " << cell_min_width_ratio << ", " << cell_reductions
     << " basis changes, " << list_builds << " list builds\n";
  os << "  " << particle_steps_per_second << " particle-steps/s";
  if (resumed) os << " (resumed from step " << resumed_from_step << ")";
  os << "\n";
  return os.str();
}

}  // namespace lode::dem
