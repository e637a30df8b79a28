// Planning a sweep (plan.hpp).
#include "plan.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <stdexcept>

#include <nlohmann/json.hpp>

namespace lode::sweep {

namespace fs = std::filesystem;

namespace {

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// Measures particle-steps/s with one short run at the sweep's particle count and pressure.
ThroughputModel CalibrationRun(const SweepConfig& config, PointRunnerOptions runner) {
  const dem::Fidelity& f = config.resolved_fidelity;
  if (runner.work.empty()) runner.work = fs::temp_directory_path() / "lode-sweep-calibration";
  const double mu_s = *std::max_element(config.mu_s.begin(), config.mu_s.end());
  // ~1e3 steps of flow after a minimal equilibration: long enough to time the force loop.
  const double i_target = 0.1;
  const double rate = i_target * std::sqrt(f.target_pressure);
  const double end_strain = rate * f.timestep * 2000.0;
  dem::RunOptions o;
  o.flow = FlowType::SimpleShear();
  o.flow_name = "simple-shear";
  o.inertial_number = i_target;
  o.mu_s = mu_s;
  o.fidelity = *dem::FidelityPreset(config.fidelity);
  o.fidelity.name = config.fidelity + "+overrides";
  o.fidelity.particles = f.particles;
  o.fidelity.target_pressure = f.target_pressure;
  o.fidelity.timestep = f.timestep;
  o.fidelity.equilibration_strain = end_strain * 0.25;
  o.fidelity.equilibration_time = 0.0;
  o.fidelity.window_start = end_strain * 0.5;
  o.fidelity.window_end = end_strain;
  o.fidelity.blocks = 2;
  o.threads = config.threads_per_run;
  SweepPoint p;
  p.id = "calibration";
  runner.keep_checkpoints = false;
  PointRunner run(runner);
  const PointResult r = run.RunOne(p, o);
  if (!r.ok) throw std::runtime_error("calibration run failed (" + r.error + ")");
  const auto j = nlohmann::json::parse(r.record_text);
  ThroughputModel m;
  m.particle_steps_per_second = j.at("particle_steps_per_second").get<double>();
  m.source = "calibration run (" + std::to_string(f.particles) +
             " particles, simple shear, mu_s=" + FormatNumber(mu_s) + ")";
  m.measured = true;
  return m;
}

}  // namespace

ThroughputModel ChooseThroughput(const SweepOptions& options, const SweepConfig& config,
                                 const SweepState& state, const PointRunnerOptions& runner) {
  if (options.rate > 0) return {options.rate, "--throughput", true};
  if (auto rates = state.MeasuredRates(); !rates.empty()) {
    return {Median(rates), "median of " + std::to_string(rates.size()) + " rows of " + options.out,
            true};
  }
  if (options.calibrate) return CalibrationRun(config, runner);
  // LAMMPS runs this system at ~1.5e7 particle-steps/s on one core (docs/conventions.md §7);
  // assume a third of it until something is measured (and say so in the output).
  return {5e6, "assumed", false};
}

std::int64_t CheckpointInterval(const SweepConfig& config, const ThroughputModel& model) {
  if (config.checkpoint_every != "auto") return std::stoll(config.checkpoint_every);
  return std::max<std::int64_t>(1000, std::llround(30.0 * model.particle_steps_per_second /
                                                   config.resolved_fidelity.particles));
}

std::string DryRunTable(const std::vector<SweepPoint>& points, const SweepState& state,
                        const ThroughputModel& model, int jobs, int threads, int cores) {
  const dem::Fidelity& f = state.GetFidelity();
  std::string out;
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "# lode sweep --dry-run: fidelity %s (N=%d, P_T=%g, dt=%g, window eps_S %g..%g, "
                "equilibration eps_S>=%g and t>=%g tau)\n",
                state.Label().c_str(), f.particles, f.target_pressure, f.timestep, f.window_start,
                f.window_end, f.equilibration_strain, f.equilibration_time);
  out += buf;
  std::snprintf(buf, sizeof buf, "# throughput %.3g particle-steps/s per run (%s%s)\n",
                model.particle_steps_per_second, model.source.c_str(),
                model.measured ? "" : "; NOT MEASURED: pass --calibrate or --throughput");
  out += buf;
  std::snprintf(buf, sizeof buf, "%-5s %-30s %-13s %6s %8s %10s %10s %10s %9s %s\n", "#", "point",
                "flow", "mu_s", "I", "eps_rate", "end_strain", "steps", "p-steps", "est_time");
  out += buf;
  double total_ps = 0.0;
  std::vector<double> durations;
  std::size_t done = 0;
  for (const auto& p : points) {
    const PointCost c = EstimatePointCost(f, p.inertial_number);
    const bool is_done = state.IsDone(p);
    if (is_done) {
      ++done;
    } else {
      total_ps += c.particle_steps;
      durations.push_back(model.Seconds(c.particle_steps));
    }
    std::snprintf(buf, sizeof buf, "%-5zu %-30s %-13s %6s %8s %10.3g %10.3g %10.3g %9.3g %s\n",
                  p.index, p.id.c_str(), p.flow.Label().c_str(), FormatNumber(p.mu_s).c_str(),
                  FormatNumber(p.inertial_number).c_str(), c.strain_rate, c.end_strain, c.steps,
                  c.particle_steps,
                  is_done ? "done" : FormatDuration(model.Seconds(c.particle_steps)).c_str());
    out += buf;
  }
  // More busy threads than cores slows every run in proportion.
  const double oversubscription = std::max(1.0, double(jobs) * threads / cores);
  const double cpu = total_ps / model.particle_steps_per_second;
  const double wall = MakespanSeconds(durations, jobs) * oversubscription;
  std::snprintf(buf, sizeof buf,
                "# total: %zu points (%zu already done), %.3g particle-steps, %s of run time "
                "(x%d threads), wall ~%s with --jobs %d on %d cores\n",
                points.size(), done, total_ps, FormatDuration(cpu).c_str(), threads,
                FormatDuration(wall).c_str(), jobs, cores);
  out += buf;
  return out;
}

std::string LongPointWarnings(const std::vector<SweepPoint>& points, const SweepState& state,
                              const ThroughputModel& model, double hours) {
  constexpr std::size_t kNamed = 5;
  std::string out;
  std::size_t long_points = 0;
  for (const auto& p : points) {
    if (state.IsDone(p)) continue;
    const double s =
        model.Seconds(EstimatePointCost(state.GetFidelity(), p.inertial_number).particle_steps);
    if (s <= hours * 3600.0) continue;
    if (++long_points > kNamed) continue;
    char buf[512];
    std::snprintf(buf, sizeof buf,
                  "lode sweep: warning: point %s (I = %s) is estimated at %s of run time, above "
                  "--warn-point-hours %s (throughput %.3g particle-steps/s, %s)\n",
                  p.id.c_str(), FormatNumber(p.inertial_number).c_str(), FormatDuration(s).c_str(),
                  FormatNumber(hours).c_str(), model.particle_steps_per_second,
                  model.source.c_str());
    out += buf;
  }
  if (long_points > kNamed) {
    out += "lode sweep: warning: " + std::to_string(long_points) +
           " points in all are above --warn-point-hours\n";
  }
  return out;
}

std::vector<SweepPoint> PendingQueue(const std::vector<SweepPoint>& points, const SweepState& state,
                                     const ThroughputModel& model, QueueOrder order,
                                     std::map<std::size_t, double>* estimate,
                                     std::size_t* already_done) {
  std::vector<SweepPoint> queue;
  for (const auto& p : points) {
    if (state.IsDone(p)) {
      ++*already_done;
      continue;
    }
    (*estimate)[p.index] =
        model.Seconds(EstimatePointCost(state.GetFidelity(), p.inertial_number).particle_steps);
    queue.push_back(p);
  }
  const bool longest = order == QueueOrder::kLongestFirst;
  std::stable_sort(queue.begin(), queue.end(), [&](const SweepPoint& a, const SweepPoint& b) {
    const double ea = estimate->at(a.index);
    const double eb = estimate->at(b.index);
    return longest ? ea > eb : ea < eb;
  });
  std::reverse(queue.begin(), queue.end());  // pop_back takes the first in `order`
  return queue;
}

}  // namespace lode::sweep
