// Phases 1–3 of the steady-state protocol (see steady_state_run.hpp); the summary of phase 4
// is in run_summary.cpp, the checkpoint and state files in run_state_io.cpp.
#include "steady_state_run.hpp"

#include "lode/constitutive/invariants.hpp"
#include "lode/dem/cell.hpp"
#include "lode/dem/equilibration.hpp"

#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <numbers>
#include <sstream>
#include <vector>

namespace lode::dem {
namespace {

namespace lc = lode::constitutive;
constexpr double kDeg = std::numbers::pi / 180.0;

// Targeted runs: strain between two evaluations of the stopping rule, and the fewest
// effectively uncorrelated samples a window must hold before the rule may stop the run.
constexpr double kTargetCheckStrain = 0.1;
constexpr double kMinEffectiveSamples = 20.0;

Eigen::Matrix3d Sym(const Eigen::Matrix3d& t) {
  return 0.5 * (t + t.transpose());
}

std::string Num(double v) {
  std::ostringstream os;
  os.precision(17);
  os << v;
  return os.str();
}

}  // namespace

SteadyStateRun::SteadyStateRun(const RunOptions& o, const ProgressCallback& progress,
                               StepObserver observer)
    : o_(o),
      progress_(progress),
      observer_(std::move(observer)),
      wall_start_(std::chrono::steady_clock::now()) {
  std::string error;
  if (!o.IsValid(&error)) throw std::invalid_argument(error);
  const Fidelity& f = o.fidelity;
  lode_ = o.flow.IsIrrotational();
  rate_ = o.StrainRate();
  dt_ = f.timestep;
  // Velocity gradient in the flow frame: diagonal for Lode flows, L_xy = γ̇ for simple shear.
  if (lode_) {
    principal_ = PrincipalRates(rate_, o.flow.ThetaDeg() * kDeg);
    l_ = principal_.asDiagonal();
  } else {
    l_(0, 1) = 2.0 * rate_;
  }
  so_.particles = f.particles;
  so_.seed = o.seed;
  so_.contact.mu_s = o.mu_s;
  so_.contact_velocity = o.contact_velocity;
  so_.dt = dt_;
  so_.skin = o.skin;
  so_.near_skin = o.near_skin;
  so_.threads = o.threads;
  so_.max_overlap = o.max_overlap;
  so_.cell_policy = lode_ ? CellPolicy::kNone : CellPolicy::kLeesEdwards;
  if (lode_) so_.cell_shape = GkrLattice::UnitCell();
  if (!so_.IsValid(&error)) throw std::invalid_argument(error);

  BerendsenBarostat::Options bo;
  bo.target_pressure = f.target_pressure;
  bo.max_rate_factor = o.barostat_max_rate;
  bo.max_linear_step = o.barostat_max_step;
  barostat_.emplace(bo);
  go_.hysteresis = o.gkr_hysteresis;
  fingerprint_ = o.Fingerprint();
  steps_per_strain_ = 1.0 / (rate_ * dt_);
  // Estimated end of phase 2 (for the progress ETA until it is known exactly).
  eq_steps_estimate_ =
      std::max(f.equilibration_strain * steps_per_strain_, f.equilibration_time / dt_);
  next_progress_ = o.progress_interval;
  series_ = TimeSeries(SeriesStride(steps_per_strain_ / f.sample_interval));
}

double SteadyStateRun::WallNow() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start_).count();
}

double SteadyStateRun::Strain(std::int64_t step) const {
  return rate_ * dt_ * static_cast<double>(step - ps_.origin_step);
}

// ---- phase 1 ----------------------------------------------------------------------------
void SteadyStateRun::Initialize() {
  const bool have_checkpoint =
      o_.resume && !o_.checkpoint_path.empty() && std::filesystem::exists(o_.checkpoint_path);
  if (have_checkpoint) {
    Resume();
  } else if (!o_.from_state_path.empty()) {
    StartFromState(o_.from_state_path);
  } else {
    StartFresh();
  }
  FinishInitialization();
  if (have_checkpoint) last_checkpoint_step_ = system_->StepCount();
}

void SteadyStateRun::StartFresh() {
  system_ = std::make_unique<System>(so_);
  system_->SetVelocityGradient(l_);
  if (lode_) {
    gkr_.emplace(principal_, system_->Volume(), go_);
    system_->SetCell(gkr_->Basis(), true);  // snap to the exact GKR cell (round-off only)
    system_->SetupForces(false);
  }
}

void SteadyStateRun::FinishInitialization() {
  // Summed in sorted order: the particle order changes with spatial sorting and a resumed
  // run must give the same bits.
  std::vector<double> radii = system_->GetParticles().radius;
  std::sort(radii.begin(), radii.end());
  double s = 0.0;
  for (double r : radii) s += 2.0 * r;
  mean_diameter_ = s / static_cast<double>(system_->Size());
  seen_basis_changes_ = system_->Counters().basis_changes;
  seen_list_builds_ = system_->Counters().list_builds;
}

std::runtime_error SteadyStateRun::BlowUp(std::int64_t step, const std::string& what) const {
  std::ostringstream os;
  os << what;
  if (what.find("step") == std::string::npos) os << " (step " << step << ")";
  if (last_checkpoint_step_ >= 0) {
    os << "; last checkpoint kept: " << o_.checkpoint_path << " (step " << last_checkpoint_step_
       << ")";
  } else {
    os << "; no checkpoint was written";
  }
  return std::runtime_error(os.str());
}

// ---- one step of phases 2 and 3 ----------------------------------------------------------
void SteadyStateRun::Step() {
  System& sys = *system_;
  const std::int64_t k = sys.StepCount();
  const std::int64_t si = o_.fidelity.sample_interval;
  const bool sample = (k + 1 - ps_.origin_step) % si == 0;
  try {
    StepAndSample(sys, k, si, sample);
  } catch (const BlowUpError& e) {
    throw BlowUp(e.Step(), e.what());
  }
}

void SteadyStateRun::StepAndSample(System& sys, std::int64_t k, std::int64_t si, bool sample) {
  sys.Step(sample);
  const std::int64_t step = k + 1;
  ps_.basis_changes += sys.Counters().basis_changes - seen_basis_changes_;
  ps_.list_builds += sys.Counters().list_builds - seen_list_builds_;
  const double strain = Strain(step);
  double s = 1.0;
  if (sample) {
    const StressSample& st = sys.LastStress();
    const double p = st.Pressure();
    if (!std::isfinite(p) || !std::isfinite(st.total.sum())) {
      throw BlowUp(step, "DEM blow-up at step " + std::to_string(step) + ": non-finite stress");
    }
    ps_.max_overlap_seen = std::max(ps_.max_overlap_seen, st.max_overlap);
    const double tb = o_.schedule.TimeConstant(ps_.equilibrated, rate_);
    s = barostat_->LinearScale(p, dt_ * static_cast<double>(si), tb, rate_);
    const Eigen::Matrix3d t = st.Cauchy();
    const double sp = lc::Pressure(Sym(t));
    ps_.last_pressure = p;
    ps_.last_mu = sp != 0.0 ? lc::ShearMagnitude(Sym(t)) / sp : 0.0;
    const double phi = sys.VolumeFraction();
    const double kinetic_p = st.kinetic.trace() / 3.0;
    if (ps_.equilibrated && !o_.fidelity.Targeted()) {
      Eigen::VectorXd v(kRunComponents);
      for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b) v[kRunStress + 3 * a + b] = t(a, b);
      v[kRunKineticP] = kinetic_p;
      v[kRunCoordination] = st.coordination;
      v[kRunPhi] = phi;
      averager_.Add(strain, v);
    }
    series_.Add(step, strain, dt_ * static_cast<double>(step - ps_.origin_step), t, kinetic_p,
                st.coordination, phi);
    if (s != 1.0) sys.ScaleIsotropic(s);
  }
  if (lode_) {
    gkr_->Advance(dt_, s);
    if (const auto m = gkr_->Reduce()) {
      // The engine integrated H itself; it must still be our lattice (round-off only).
      const Eigen::Matrix3d before = gkr_->Basis() * m->cast<double>().inverse();
      const double drift = (sys.Cell() - before).norm() / before.norm();
      if (!(drift < 1e-8)) {
        throw std::runtime_error("GKR cell out of sync with the engine at step " +
                                 std::to_string(step) + " (relative drift " + Num(drift) + ")");
      }
      sys.ChangeBasis(*m);
      sys.SetCell(gkr_->Basis(), true);  // snap to the exact lattice
    }
  }
  seen_basis_changes_ = sys.Counters().basis_changes;
  seen_list_builds_ = sys.Counters().list_builds;
  const Eigen::Matrix3d& h = sys.Cell();
  ps_.min_width_ratio =
      std::min(ps_.min_width_ratio, CellMinWidth(h) / std::cbrt(std::abs(h.determinant())));
}

void SteadyStateRun::AfterStep() {
  const System& sys = *system_;
  const std::int64_t step = sys.StepCount();
  if (o_.checkpoint_every > 0 && step % o_.checkpoint_every == 0) WriteCheckpoint();
  if (observer_) observer_(step, Strain(step), sys, false);
  if (progress_ && WallNow() >= next_progress_) {
    next_progress_ = WallNow() + o_.progress_interval;
    RunProgress pr;
    pr.step = step;
    if (ps_.equilibrated) {
      pr.total_steps_estimate = ps_.end_step;
      if (o_.fidelity.Targeted() && step >= ps_.end_step) {
        pr.total_steps_estimate =
            ps_.origin_step +
            static_cast<std::int64_t>(std::ceil(o_.fidelity.max_strain * steps_per_strain_));
      }
    } else {
      const StrainWindow w = EffectiveWindow(o_.fidelity, eq_steps_estimate_ / steps_per_strain_);
      pr.total_steps_estimate =
          ps_.origin_step + static_cast<std::int64_t>(std::ceil(w.end * steps_per_strain_));
    }
    pr.strain = Strain(step);
    pr.equilibrated = ps_.equilibrated;
    pr.mu = ps_.last_mu;
    pr.pressure = ps_.last_pressure;
    pr.wall_seconds = ps_.wall_before + WallNow();
    const double done = static_cast<double>(step - ps_.start_step);
    const double left = static_cast<double>(pr.total_steps_estimate - step);
    pr.eta_seconds = done > 0 ? WallNow() * left / done : 0.0;
    progress_(pr);
  }
}

// ---- phase 2 ----------------------------------------------------------------------------
void SteadyStateRun::Equilibrate() {
  const Fidelity& f = o_.fidelity;
  while (!ps_.equilibrated) {
    Step();
    const std::int64_t step = system_->StepCount();
    const double strain = Strain(step);
    if (strain >= f.equilibration_strain &&
        static_cast<double>(step - ps_.origin_step) * dt_ >= f.equilibration_time) {
      BeginAveraging(strain);
    }
    AfterStep();
  }
}

void SteadyStateRun::BeginAveraging(double strain) {
  const Fidelity& f = o_.fidelity;
  ps_.equilibrated = true;
  ps_.equilibration_end_strain = strain;
  const StrainWindow w = EffectiveWindow(f, strain);
  ps_.window_start = w.start;
  ps_.window_end = w.end;
  ps_.end_step = ps_.origin_step + static_cast<std::int64_t>(std::ceil(w.end * steps_per_strain_));
  if (!f.Targeted()) averager_ = BlockAverager(f.blocks, kRunComponents, w.start, w.end);
}

// ---- phase 3 ----------------------------------------------------------------------------
void SteadyStateRun::Average() {
  if (!o_.fidelity.Targeted()) {
    while (system_->StepCount() < ps_.end_step) {
      Step();
      AfterStep();
    }
    return;
  }
  while (ps_.stop == 0) {
    Step();
    CheckTargets();
    AfterStep();
  }
}

std::optional<SteadyStateRun::DetectedErrors> SteadyStateRun::Detect(bool report_detection) const {
  DetectedErrors d;
  d.first_row = series_.FirstRowAtOrAfter(ps_.equilibration_end_strain);
  const std::vector<double> mu = series_.Mu();
  if (mu.size() < d.first_row + 4) return std::nullopt;
  const std::vector<double> theta = series_.LodeAngle();
  const bool from_floor = o_.fidelity.Targeted() && !o_.fidelity.detect_start;
  std::optional<EquilibrationResult> detected;
  if (!from_floor || report_detection) {
    detected = DetectEquilibration(mu, d.first_row);
    d.detected_row = detected->start;
    d.detected_mu_stderr = detected->standard_error;
    d.detected_theta_stderr = WindowStatistics(theta, detected->start).standard_error;
  }
  EquilibrationResult used;
  if (from_floor) {
    // The protocol's floor (the effective window start) instead of the detected start.
    const std::size_t floor_row = series_.FirstRowAtOrAfter(ps_.window_start);
    if (mu.size() < floor_row + 4) return std::nullopt;
    used = WindowStatistics(mu, floor_row);
  } else {
    used = *detected;
  }
  d.start_row = used.start;
  d.g = used.inefficiency;
  d.effective_samples = used.effective_samples;
  d.mu = used.mean;
  d.mu_stderr = used.standard_error;
  d.theta_stderr = detected && used.start == detected->start
                       ? d.detected_theta_stderr
                       : WindowStatistics(theta, used.start).standard_error;
  return d;
}

void SteadyStateRun::CheckTargets() {
  const Fidelity& f = o_.fidelity;
  const std::int64_t step = system_->StepCount();
  const std::int64_t cap =
      ps_.origin_step + static_cast<std::int64_t>(std::ceil(f.max_strain * steps_per_strain_));
  if (step < ps_.end_step) return;  // the minimum window comes first
  if (ps_.next_check_step == 0) ps_.next_check_step = ps_.end_step;
  if (step >= ps_.next_check_step) {
    ps_.next_check_step =
        step + std::max<std::int64_t>(
                   1, static_cast<std::int64_t>(std::ceil(kTargetCheckStrain * steps_per_strain_)));
    if (const auto d = Detect(/*report_detection=*/false)) {
      const bool mu_met =
          !(f.target_error_mu > 0.0) || d->mu_stderr <= f.target_error_mu * std::abs(d->mu);
      const bool theta_met =
          !(f.target_error_theta_deg > 0.0) || d->theta_stderr <= f.target_error_theta_deg * kDeg;
      if (mu_met && theta_met && d->effective_samples >= kMinEffectiveSamples) ps_.stop = 1;
    }
  }
  if (ps_.stop == 0 && step >= cap) ps_.stop = 2;
}

void SteadyStateRun::NotifyFinal() const {
  if (!observer_) return;
  const std::int64_t step = system_->StepCount();
  observer_(step, Strain(step), *system_, true);
}

}  // namespace lode::dem
