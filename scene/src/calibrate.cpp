// Plan → sweeps → fit → selection, adaptive and resumable (calibrate.hpp).
#include "lode/scene/calibrate.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <optional>
#include <stdexcept>

#include "lode/calibration/dataset.hpp"
#include "lode/calibration/fit.hpp"
#include "lode/constitutive/file_io.hpp"
#include "lode/sweep/run.hpp"

namespace lode::scene {

namespace {

namespace fs = std::filesystem;
namespace cal = lode::calibration;
using constitutive::EnvelopeKind;

constexpr double kPi = 3.14159265358979323846;

// A point of the (I, flow) plane.
struct PointKey {
  double inertial_number = 0.0;
  FlowType flow;
  bool operator==(const PointKey& o) const {
    return flow == o.flow && std::abs(inertial_number - o.inertial_number) <=
                                 1e-6 * std::max(inertial_number, o.inertial_number);
  }
};

PointKey KeyOf(const cal::DatasetRow& r) {
  return {r.inertial_number_target, r.Flow()};
}

bool Contains(const std::vector<PointKey>& v, const PointKey& k) {
  return std::find(v.begin(), v.end(), k) != v.end();
}

std::string Pct(double relative) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f %%", 100.0 * relative);
  return buf;
}

// The grids of new points, one per flow (a sweep config is a product grid).
std::vector<PlannedSweep> GridsOf(const std::vector<PointKey>& points, const std::string& role) {
  std::vector<PlannedSweep> grids;
  for (const auto& p : points) {
    auto it = std::find_if(grids.begin(), grids.end(),
                           [&](const PlannedSweep& g) { return g.flows.front() == p.flow; });
    if (it == grids.end()) {
      grids.push_back({role, {p.inertial_number}, {p.flow}});
    } else {
      it->inertial_numbers.push_back(p.inertial_number);
    }
  }
  for (auto& g : grids) std::sort(g.inertial_numbers.begin(), g.inertial_numbers.end());
  return grids;
}

struct Pass {
  std::vector<PlannedSweep> grids;
};

// Candidates fitted to the training rows and judged on the held-out rows.
std::vector<CandidateResult> Judge(const std::vector<EnvelopeKind>& models,
                                   const std::vector<cal::DatasetRow>& training,
                                   const std::vector<cal::DatasetRow>& held_out, double allowed,
                                   std::vector<cal::SurfaceFit>* surfaces) {
  std::vector<CandidateResult> out;
  cal::FitOptions fo;
  fo.models = models;
  for (EnvelopeKind kind : models) {
    CandidateResult c;
    c.kind = kind;
    cal::SurfaceFit s;
    try {
      s = cal::FitSurface(kind, training, fo);
    } catch (const std::exception& e) {
      s.ok = false;
      s.error = e.what();
    }
    c.fitted = s.ok;
    c.error = s.error;
    if (s.ok) {
      for (const auto& r : held_out) {
        HeldOutPoint h;
        h.inertial_number = r.inertial_number_target;
        h.flow = r.Flow();
        h.mu = r.mu;
        h.mu_stderr = r.mu_stderr;
        const cal::Prediction p =
            s.Predict(r.inertial_number, r.lode_angle_stress_deg * kPi / 180.0);
        h.mu_model = p.mu;
        h.model_stderr = p.standard_error;
        h.relative_error = std::abs(p.mu - r.mu) / r.mu;
        c.max_relative_error = std::max(c.max_relative_error, h.relative_error);
        c.held_out.push_back(h);
      }
      c.meets = !held_out.empty() && c.max_relative_error <= allowed;
    }
    out.push_back(c);
    surfaces->push_back(s);
  }
  return out;
}

// Loads a grid's dataset (empty when it has no rows yet).
std::vector<cal::DatasetRow> RowsOf(const std::string& csv) {
  if (!fs::exists(csv)) return {};
  cal::DatasetLoadOptions lo;
  return cal::LoadDataset(csv, lo).rows;
}

std::string ReportMarkdown(const Scene& scene, const ScenePlan& plan, const CalibrateResult& r,
                           const std::vector<cal::DatasetRow>& training,
                           const std::string& command) {
  std::string md = "# lode calibrate: scene " + scene.name + "\n\n";
  md += "Command: `" + command + "`\n\n";
  md += "## Plan\n\n```\n" + plan.Summary() + "```\n\n";
  char buf[512];
  std::snprintf(
      buf, sizeof buf,
      "## Result\n\nTolerance %g %% on μ over I %g..%g: **%s** with %s after %d pass(es); "
      "%zu training points, %zu held-out points.\n\n",
      scene.tolerance_pct, scene.inertial_number_min, scene.inertial_number_max,
      r.met ? "met" : "NOT met", std::string(constitutive::ToString(r.kind)).c_str(), r.passes,
      r.training_points, r.held_out_points);
  md += buf;
  std::snprintf(buf, sizeof buf,
                "Cost: %.3g particle-steps in %.0f run-seconds (the runs' wall times summed, one "
                "thread each; the plan predicted %.3g particle-steps for pass 1).\n\n",
                r.particle_steps, r.run_seconds, plan.particle_steps);
  md += buf;
  md += "## Candidates (fitted to the training points, judged on the held-out points)\n\n";
  md += "| model | fitted | max error held out | meets " +
        Pct(plan.budget.tolerance - plan.budget.preset_bias) + " |\n|---|---|---|---|\n";
  for (const auto& c : r.candidates) {
    md += "| " + std::string(constitutive::ToString(c.kind)) + " | " +
          (c.fitted ? "yes" : "no: " + c.error) + " | " +
          (c.fitted ? Pct(c.max_relative_error) : "–") + " | " + (c.meets ? "yes" : "no") + " |\n";
  }
  for (const auto& c : r.candidates) {
    if (c.kind != r.kind || !c.fitted) continue;
    md += "\n## Held-out points, model " + std::string(constitutive::ToString(c.kind)) + "\n\n";
    md += "| I | flow | μ DEM | μ model | error |\n|---|---|---|---|---|\n";
    for (const auto& h : c.held_out) {
      std::snprintf(buf, sizeof buf, "| %g | %s | %.4f ± %.4f | %.4f ± %.4f | %s |\n",
                    h.inertial_number, h.flow.Label().c_str(), h.mu, h.mu_stderr, h.mu_model,
                    h.model_stderr, Pct(h.relative_error).c_str());
      md += buf;
    }
  }
  md +=
      "\n## Training points\n\n| I | flow | μ | relative 1σ | strain window "
      "|\n|---|---|---|---|---|\n";
  for (const auto& t : training) {
    std::snprintf(buf, sizeof buf, "| %g | %s | %.4f ± %.4f | %s | %.3g |\n",
                  t.inertial_number_target, t.Flow().Label().c_str(), t.mu, t.mu_stderr,
                  Pct(t.mu_stderr / t.mu).c_str(), t.strain_window);
    md += buf;
  }
  return md;
}

}  // namespace

std::string CalibrateResult::Summary() const {
  char buf[512];
  std::snprintf(
      buf, sizeof buf,
      "lode calibrate: tolerance %s with %s after %d pass(es): %zu training and %zu "
      "held-out points, %.3g particle-steps, %.0f run-seconds\n  model: %s\n  report: %s\n",
      met ? "met" : "NOT met", std::string(constitutive::ToString(kind)).c_str(), passes,
      training_points, held_out_points, particle_steps, run_seconds, model_path.c_str(),
      report_path.c_str());
  return buf;
}

CalibrateResult Calibrate(const Scene& scene, const CalibrateOptions& options) {
  if (options.out.empty()) throw std::invalid_argument("--out is required");
  if (options.max_passes < 1) throw std::invalid_argument("--max-passes must be >= 1");
  auto log = options.log ? options.log : [](const std::string& line) {
    std::fprintf(stderr, "%s\n", line.c_str());
  };
  const ScenePlan plan = PlanScene(scene, options.plan);
  const fs::path work =
      options.work.empty() ? fs::path(options.out + ".work") : fs::path(options.work);
  fs::create_directories(work);
  io::WriteFileAtomic((work / "plan.json").string(), plan.ToJson());
  const std::string summary = plan.Summary();
  for (std::size_t p = 0; p < summary.size();) {
    const std::size_t e = summary.find('\n', p);
    log(summary.substr(p, e - p));
    p = e + 1;
  }

  SweepRunner run = options.run_sweep;
  if (!run) {
    run = [&](const std::string& config, const std::string& csv, bool resume) {
      sweep::SweepOptions so;
      so.config_path = config;
      so.out = csv;
      so.resume = resume;
      so.jobs = options.jobs;
      so.mode = options.mode;
      so.command = options.command;
      so.log = options.log;
      sweep::RunSweep(so);
    };
  }

  const double allowed = plan.budget.tolerance - plan.budget.preset_bias;
  std::vector<PointKey> training_keys;
  for (double i : plan.sweeps.front().inertial_numbers)
    for (const auto& f : plan.sweeps.front().flows) training_keys.push_back({i, f});
  std::vector<PointKey> all_keys = training_keys;
  for (std::size_t k = 1; k < plan.sweeps.size(); ++k)
    for (double i : plan.sweeps[k].inertial_numbers)
      for (const auto& f : plan.sweeps[k].flows) all_keys.push_back({i, f});

  std::vector<std::string> datasets;
  std::vector<PlannedSweep> grids = plan.sweeps;
  CalibrateResult result;
  std::vector<cal::DatasetRow> training, held_out;
  std::vector<cal::SurfaceFit> surfaces;
  double spent_estimate = 0.0;
  for (int pass = 1; pass <= options.max_passes; ++pass) {
    // Run this pass's grids.
    double pass_steps = 0.0;
    for (const auto& g : grids) {
      pass_steps += GridParticleSteps(plan.fidelity, g.inertial_numbers, g.flows.size(),
                                      options.plan.mu_scatter);
    }
    char buf[256];
    std::snprintf(
        buf, sizeof buf, "lode calibrate: pass %d: %zu grid(s), estimated %s CPU", pass,
        grids.size(),
        sweep::FormatDuration(pass_steps / plan.throughput.particle_steps_per_second).c_str());
    log(buf);
    int index = 0;
    for (const auto& g : grids) {
      const std::string stem =
          "pass-" + std::to_string(pass) + "-" + g.role + "-" + std::to_string(++index);
      // Not STEM.json: that is the dataset's sidecar.
      const std::string config = (work / (stem + ".sweep.json")).string();
      const std::string csv = (work / (stem + ".csv")).string();
      io::WriteFileAtomic(config, plan.SweepConfigJson(g));
      run(config, csv, fs::exists(csv));
      datasets.push_back(csv);
    }
    spent_estimate += pass_steps;
    result.passes = pass;

    // Fit and judge.
    training.clear();
    held_out.clear();
    result.particle_steps = 0.0;
    result.run_seconds = 0.0;
    for (const auto& csv : datasets) {
      for (const auto& r : RowsOf(csv)) {
        (Contains(training_keys, KeyOf(r)) ? training : held_out).push_back(r);
        result.particle_steps += static_cast<double>(r.steps) * static_cast<double>(r.particles);
        if (std::isfinite(r.wall_seconds)) result.run_seconds += r.wall_seconds;
      }
    }
    surfaces.clear();
    result.candidates = Judge(plan.models, training, held_out, allowed, &surfaces);
    result.training_points = training.size();
    result.held_out_points = held_out.size();
    const CandidateResult* chosen = nullptr;
    for (const auto& c : result.candidates) {
      if (c.meets) {
        chosen = &c;
        break;
      }
    }
    if (chosen) {
      result.met = true;
      result.kind = chosen->kind;
      std::snprintf(buf, sizeof buf,
                    "lode calibrate: pass %d: %s meets the tolerance (max error %s held out)", pass,
                    std::string(constitutive::ToString(chosen->kind)).c_str(),
                    Pct(chosen->max_relative_error).c_str());
      log(buf);
      break;
    }
    // The most accurate candidate so far; refine where it errs most.
    const CandidateResult* best = nullptr;
    for (const auto& c : result.candidates) {
      if (c.fitted && (!best || c.max_relative_error < best->max_relative_error)) best = &c;
    }
    if (!best)
      throw std::runtime_error("scene " + scene.name +
                               ": no model could be fitted to the training points");
    result.kind = best->kind;
    std::snprintf(buf, sizeof buf,
                  "lode calibrate: pass %d: tolerance not met (best: %s, max error %s held out)",
                  pass, std::string(constitutive::ToString(best->kind)).c_str(),
                  Pct(best->max_relative_error).c_str());
    log(buf);
    if (pass == options.max_passes || best->held_out.empty()) break;
    const HeldOutPoint* worst = nullptr;
    double worst_score = -1.0;
    for (const auto& h : best->held_out) {
      const double score = std::max(h.relative_error, 2.0 * h.model_stderr / h.mu);
      if (score > worst_score) {
        worst_score = score;
        worst = &h;
      }
    }
    const PointKey promoted{worst->inertial_number, worst->flow};
    training_keys.push_back(promoted);
    // New held-out points: midpoints between the promoted point and its nearest training
    // neighbours along I at its flow (and along θ_D at its I, for an irrotational flow).
    std::vector<PointKey> fresh;
    auto add = [&](const PointKey& k) {
      if (!Contains(all_keys, k) && !Contains(fresh, k)) fresh.push_back(k);
    };
    double below = 0.0, above = std::numeric_limits<double>::infinity();
    for (const auto& t : training_keys) {
      if (!(t.flow == promoted.flow) || t == promoted) continue;
      if (t.inertial_number < promoted.inertial_number) below = std::max(below, t.inertial_number);
      if (t.inertial_number > promoted.inertial_number) above = std::min(above, t.inertial_number);
    }
    if (below > 0.0)
      add({RoundSignificant(std::sqrt(below * promoted.inertial_number)), promoted.flow});
    if (std::isfinite(above))
      add({RoundSignificant(std::sqrt(above * promoted.inertial_number)), promoted.flow});
    if (promoted.flow.IsIrrotational()) {
      double lo = -std::numeric_limits<double>::infinity(),
             hi = std::numeric_limits<double>::infinity();
      for (const auto& t : training_keys) {
        if (!t.flow.IsIrrotational() || t.flow == promoted.flow) continue;
        if (std::abs(t.inertial_number - promoted.inertial_number) >
            1e-6 * promoted.inertial_number)
          continue;
        const double th = t.flow.ThetaDeg();
        if (th < promoted.flow.ThetaDeg()) lo = std::max(lo, th);
        if (th > promoted.flow.ThetaDeg()) hi = std::min(hi, th);
      }
      if (std::isfinite(lo))
        add({promoted.inertial_number,
             FlowType::Irrotational(0.5 * (lo + promoted.flow.ThetaDeg()))});
      if (std::isfinite(hi))
        add({promoted.inertial_number,
             FlowType::Irrotational(0.5 * (hi + promoted.flow.ThetaDeg()))});
    }
    for (const auto& k : fresh) all_keys.push_back(k);
    grids = GridsOf(fresh, "validate");
    double next = 0.0;
    for (const auto& g : grids)
      next += GridParticleSteps(plan.fidelity, g.inertial_numbers, g.flows.size(),
                                options.plan.mu_scatter);
    if (scene.cpu_budget_hours > 0.0 &&
        (spent_estimate + next) / plan.throughput.particle_steps_per_second >
            scene.cpu_budget_hours * 3600.0) {
      log("lode calibrate: the next pass would exceed the CPU budget: stopping");
      break;
    }
  }

  // The model file and the report.
  const auto it = std::find_if(result.candidates.begin(), result.candidates.end(),
                               [&](const CandidateResult& c) { return c.kind == result.kind; });
  const cal::SurfaceFit& surface =
      surfaces[static_cast<std::size_t>(it - result.candidates.begin())];
  cal::FitReport report;
  // Relative to the model file, so that the file does not depend on where the work was done.
  const fs::path out_dir = fs::absolute(fs::path(options.out)).parent_path();
  report.dataset_path = (fs::relative(fs::absolute(work), out_dir) / "pass-*.csv").string();
  report.dataset_command = options.command;
  report.rows = static_cast<int>(training.size());
  report.mu_s = scene.mu_s;
  std::string model_text;
  {
    // With several θ_σ and I, the full fit adds the flow rule (Lode map) to the model file.
    cal::Dataset ds;
    ds.path = report.dataset_path;
    ds.rows = training;
    cal::FitOptions fo;
    fo.models = {result.kind};
    std::optional<cal::FitReport> full;
    try {
      full = cal::Fit(ds, fo);
    } catch (const std::exception&) {
      full.reset();
    }
    if (full && full->Surface(result.kind) && full->Surface(result.kind)->ok) {
      full->dataset_command = options.command;
      model_text = cal::ModelFileJson(*full->Surface(result.kind), *full, options.command);
    } else {
      model_text = cal::ModelFileJson(surface, report, options.command);
    }
  }
  io::WriteFileAtomic(options.out, model_text);
  result.model_path = options.out;
  result.report_path = options.out + ".md";
  result.report = ReportMarkdown(scene, plan, result, training, options.command);
  io::WriteFileAtomic(result.report_path, result.report);
  return result;
}

}  // namespace lode::scene
