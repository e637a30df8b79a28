// Steady-state protocol of docs/conventions.md §3 for simple shear and GKR Lode flows (see
// protocol.hpp): options, their validation and fingerprint, and the run of the phases
// (steady_state_run.hpp).
#include "lode/dem/protocol.hpp"

#include "steady_state_run.hpp"

#include <cmath>
#include <iomanip>
#include <sstream>
#include <stdexcept>

namespace lode::dem {
namespace {

std::string Num(double v) {
  std::ostringstream os;
  os << std::setprecision(17) << v;
  return os.str();
}

}  // namespace

// ------------------------------------------------------------------------------------------
bool RunOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& msg) {
    if (error) *error = msg;
    return false;
  };
  if (!flow.IsValid()) {
    return fail("--theta-deg must lie in [-30, 30]");
  }
  if (!(inertial_number > 0.0 && inertial_number <= 10.0)) {
    return fail("--inertial-number must lie in (0, 10]");
  }
  if (!(mu_s >= 0.0 && std::isfinite(mu_s))) return fail("--mu-s must be >= 0 and finite");
  std::string e;
  if (!fidelity.IsValid(&e)) return fail(e);
  if (fidelity.particles < 50) return fail("--particles must be at least 50");
  if (threads < 1 || threads > 1024) return fail("--threads must lie in [1, 1024]");
  if (!(skin > 0.0 && skin <= 2.0)) return fail("--skin must lie in (0, 2]");
  if (!(near_skin >= 0.0 && near_skin <= skin)) return fail("--near-skin must lie in [0, --skin]");
  if (!(max_overlap > 0.0 && max_overlap <= 1.0)) return fail("--max-overlap must lie in (0, 1]");
  BerendsenBarostat::Options b;
  b.target_pressure = fidelity.target_pressure;
  b.max_rate_factor = barostat_max_rate;
  b.max_linear_step = barostat_max_step;
  if (!b.IsValid(&e)) {
    return fail(barostat_max_rate > 0.0 ? "--barostat-max-step must lie in (0, 0.1)"
                                        : "--barostat-max-rate must be positive");
  }
  if (!schedule.IsValid(&e)) return fail(e);
  if (checkpoint_every < 0) return fail("--checkpoint-every must be >= 0");
  if ((checkpoint_every > 0 || resume) && checkpoint_path.empty()) {
    return fail("--checkpoint needs a path when checkpointing or resuming");
  }
  if (!(gkr_hysteresis >= 0.0 && gkr_hysteresis < 0.5)) return fail("gkr hysteresis out of range");
  return true;
}

double RunOptions::StrainRate() const {
  // ε̇_S = I sqrt(P_T/ρ)/⟨d⟩ with ρ = 1 and ⟨d⟩ = a = 1 (docs/conventions.md §3).
  return inertial_number * std::sqrt(fidelity.target_pressure);
}

std::string RunOptions::Fingerprint() const {
  std::ostringstream os;
  os << "flow=" << flow.KindName() << "\n";
  if (flow.IsIrrotational()) os << "theta_deg=" << Num(flow.ThetaDeg()) << "\n";
  os << "inertial_number=" << Num(inertial_number) << "\n"
     << "mu_s=" << Num(mu_s) << "\n"
     << "particles=" << fidelity.particles << "\n"
     << "target_pressure=" << Num(fidelity.target_pressure) << "\n"
     << "dt=" << Num(fidelity.timestep) << "\n"
     << "equilibration_strain=" << Num(fidelity.equilibration_strain) << "\n"
     << "equilibration_time=" << Num(fidelity.equilibration_time) << "\n"
     << "window_start=" << Num(fidelity.window_start) << "\n"
     << "window_end=" << Num(fidelity.window_end) << "\n"
     << "blocks=" << fidelity.blocks << "\n"
     << "sample_interval=" << fidelity.sample_interval << "\n"
     << "seed=" << seed << "\n"
     << "threads=" << threads << "\n"
     << "contact_velocity=" << ToString(contact_velocity) << "\n"
     << "skin=" << Num(skin) << "\n"
     << "near_skin=" << Num(near_skin) << "\n"
     << "max_overlap=" << Num(max_overlap) << "\n"
     << "barostat_max_rate=" << Num(barostat_max_rate) << "\n"
     << "barostat_max_step=" << Num(barostat_max_step) << "\n"
     << "tb_equilibration=" << Num(schedule.equilibration_time_constant) << "\n"
     << "tb_late_factor=" << Num(schedule.late_factor) << "\n"
     << "tc_prefactor=" << Num(schedule.tc_prefactor) << "\n"
     << "gkr_hysteresis=" << Num(gkr_hysteresis) << "\n";
  // Knobs added later are listed only when set, so that earlier checkpoints keep matching.
  if (fidelity.target_error_mu > 0.0) {
    os << "target_error_mu=" << Num(fidelity.target_error_mu) << "\n";
  }
  if (fidelity.target_error_theta_deg > 0.0) {
    os << "target_error_theta_deg=" << Num(fidelity.target_error_theta_deg) << "\n";
  }
  if (fidelity.max_strain > 0.0) os << "max_strain=" << Num(fidelity.max_strain) << "\n";
  if (!fidelity.detect_start) os << "detect_start=false\n";
  if (!from_state_path.empty()) os << "from_state=" << from_state_path << "\n";
  return os.str();
}

// ------------------------------------------------------------------------------------------
RunSummary RunSteadyState(const RunOptions& o, const ProgressCallback& progress,
                          const StepObserver& observer) {
  SteadyStateRun run(o, progress, observer);
  run.Initialize();   // phase 1
  run.Equilibrate();  // phase 2
  run.Average();      // phase 3
  run.NotifyFinal();
  if (!o.write_state_path.empty()) run.WriteState(o.write_state_path);
  return run.Summarize();  // phase 4
}

}  // namespace lode::dem
