// Scene planning (plan.hpp).
#include "lode/scene/plan.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>

#include "lode/constitutive/angle_label.hpp"
#include "lode/constitutive/file_io.hpp"
#include "lode/sweep/config.hpp"

namespace lode::scene {

namespace {

using Json = nlohmann::ordered_json;
using constitutive::EnvelopeKind;

constexpr int kRateLawParameters = 3;
constexpr double kPointTargetFloor = 0.002;
constexpr double kDefaultMaxStrain = 20.0;
constexpr double kMaxThetaSpacingDeg = 30.0;

std::vector<double> LogSpaced(double lo, double hi, int n) {
  std::vector<double> v;
  for (int k = 0; k < n; ++k) {
    const double t = n == 1 ? 0.0 : static_cast<double>(k) / (n - 1);
    v.push_back(RoundSignificant(std::exp(std::log(lo) + t * (std::log(hi) - std::log(lo)))));
  }
  v.erase(std::unique(v.begin(), v.end()), v.end());
  return v;
}

std::vector<double> GeometricMidpoints(const std::vector<double>& v) {
  std::vector<double> m;
  for (std::size_t k = 0; k + 1 < v.size(); ++k)
    m.push_back(RoundSignificant(std::sqrt(v[k] * v[k + 1])));
  return m;
}

Json FlowJson(const FlowType& f) {
  if (f.IsSimpleShear()) return "simple-shear";
  return f.ThetaDeg();
}

// The training flows: named flows, or the θ_D range's ends and evenly spaced interior angles.
std::vector<FlowType> TrainingFlows(const Scene& s) {
  std::vector<FlowType> flows;
  if (s.has_theta_range) {
    const double width = s.theta_max_deg - s.theta_min_deg;
    const int n =
        width <= 1e-9 ? 1 : static_cast<int>(std::ceil(width / kMaxThetaSpacingDeg - 1e-9)) + 1;
    for (int k = 0; k < n; ++k) {
      const double t = n == 1 ? s.theta_min_deg : s.theta_min_deg + width * k / (n - 1);
      flows.push_back(FlowType::Irrotational(std::round(t * 1000.0) / 1000.0));
    }
  } else {
    flows = s.flows;
  }
  double wmax = 0.0;
  for (const auto& f : flows) wmax = std::max(wmax, s.WeightOf(f));
  std::vector<FlowType> kept;
  for (const auto& f : flows) {
    if (s.WeightOf(f) > 1e-3 * wmax) kept.push_back(f);
  }
  return kept;
}

std::string Percent(double relative) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g %%", 100.0 * relative);
  return buf;
}

std::string FlowList(const std::vector<FlowType>& flows) {
  std::string out;
  for (const auto& f : flows) out += (out.empty() ? "" : ", ") + f.Label();
  return out;
}

// The preset with the scene's overrides and the planned target, resolved by the sweep library
// (which also checks the overrides).
dem::Fidelity ResolveFidelity(const Scene& s, const std::string& preset, const Json& overrides) {
  Json j = {{"name", s.name},
            {"mu_s", Json::array({s.mu_s})},
            {"inertial_number", Json::array({s.inertial_number_min})},
            {"flows", Json::array({"simple-shear"})},
            {"fidelity", preset},
            {"overrides", overrides}};
  return sweep::ParseSweepConfig(j.dump(), "scene " + s.name).resolved_fidelity;
}

Json Overrides(const Scene& s, const dem::Fidelity& preset, double target) {
  Json o = Json::parse(s.overrides_json);
  o["target-error-mu"] = RoundSignificant(target);
  if (!o.contains("max-strain")) {
    o["max-strain"] = preset.max_strain > 0.0 ? preset.max_strain : kDefaultMaxStrain;
  }
  return o;
}

struct Priced {
  std::string preset;
  dem::Fidelity fidelity;
  ErrorBudget budget;
  double particle_steps = 0.0;
  std::vector<double> durations;  // seconds per point
};

Priced Price(const Scene& s, const std::string& preset_name,
             const std::vector<PlannedSweep>& sweeps, int n_per_flow, double tolerance,
             const PlanOptions& options, double rate) {
  Priced p;
  p.preset = preset_name;
  ErrorBudget& b = p.budget;
  b.tolerance = tolerance;
  b.preset_bias = PresetBiasBound(preset_name);
  const double r = b.tolerance - b.preset_bias;
  b.statistical = 0.5 * r;
  b.model_form = 0.5 * r;
  b.points_per_flow = n_per_flow;
  b.parameters_per_flow = kRateLawParameters;
  // Rounded as the sweep config writes it.
  b.point_target = RoundSignificant(std::clamp(
      0.5 * b.statistical * std::sqrt(static_cast<double>(n_per_flow) / kRateLawParameters),
      kPointTargetFloor, std::max(kPointTargetFloor, 0.5 * r)));
  const dem::Fidelity preset = ResolveFidelity(s, preset_name, Json::parse(s.overrides_json));
  p.fidelity = ResolveFidelity(s, preset_name, Overrides(s, preset, b.point_target));
  for (const auto& sw : sweeps) {
    for (double i : sw.inertial_numbers) {
      const double ps = sweep::EstimatePointCost(p.fidelity, i, options.mu_scatter).particle_steps;
      for (std::size_t f = 0; f < sw.flows.size(); ++f) {
        p.particle_steps += ps;
        p.durations.push_back(ps / rate);
      }
    }
  }
  return p;
}

// The presets a scene may use: its own, or for "auto" the error-targeted ones.
std::vector<std::string> CandidatePresets(const Scene& s) {
  if (s.fidelity == "auto") return {"targeted", "reference"};
  return {s.fidelity};
}

// The cheapest feasible preset (tolerance above its bias) at `tolerance`; nullopt if none is.
std::optional<Priced> Cheapest(const Scene& s, const std::vector<PlannedSweep>& sweeps,
                               int n_per_flow, double tolerance, const PlanOptions& options,
                               double rate) {
  std::optional<Priced> best;
  for (const auto& preset : CandidatePresets(s)) {
    if (!(tolerance > PresetBiasBound(preset))) continue;
    Priced p = Price(s, preset, sweeps, n_per_flow, tolerance, options, rate);
    if (!best || p.particle_steps < best->particle_steps) best = std::move(p);
  }
  return best;
}

}  // namespace

double RoundSignificant(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", x);
  return std::strtod(buf, nullptr);
}

double PresetBiasBound(const std::string& fidelity) {
  // docs/accuracy.md, "Bias budget": the converged presets are the reference; quick and
  // targeted share N = 1000 and P_T = 1e-4; smoke's P_T = 1e-3 alone lowers μ by 3–5 %.
  if (fidelity == "standard" || fidelity == "paper") return 0.0;
  if (fidelity == "quick" || fidelity == "targeted") return kTargetedPresetBias;
  if (fidelity == "reference") return kReferencePresetBias;
  if (fidelity == "smoke") return 0.06;
  throw std::invalid_argument(
      "preset '" + fidelity +
      "' has no measured bias bound (use targeted, quick, standard or paper)");
}

double GridParticleSteps(const dem::Fidelity& f, const std::vector<double>& inertial_numbers,
                         std::size_t flows, double mu_scatter) {
  double total = 0.0;
  for (double i : inertial_numbers) {
    total += static_cast<double>(flows) * sweep::EstimatePointCost(f, i, mu_scatter).particle_steps;
  }
  return total;
}

ScenePlan PlanScene(const Scene& scene, const PlanOptions& options) {
  std::string error;
  if (!scene.IsValid(&error)) throw std::invalid_argument("scene " + scene.name + ": " + error);
  if (!(scene.inertial_number_max > scene.inertial_number_min * 1.01)) {
    throw std::invalid_argument(
        "scene " + scene.name +
        ": inertial_number needs max > min (a rate law needs a range of I)");
  }
  ScenePlan plan;
  plan.scene = scene;
  const double rate = options.particle_steps_per_second > 0.0 ? options.particle_steps_per_second
                                                              : kAssumedParticleStepsPerSecond;
  plan.throughput = {rate, options.particle_steps_per_second > 0.0 ? "given" : "assumed",
                     options.particle_steps_per_second > 0.0};

  // Points.
  const double decades = std::log10(scene.inertial_number_max / scene.inertial_number_min);
  const int n_i = std::max(4, static_cast<int>(std::ceil(2.0 * decades - 1e-9)) + 1);
  PlannedSweep train{"train", LogSpaced(scene.inertial_number_min, scene.inertial_number_max, n_i),
                     TrainingFlows(scene)};
  if (train.flows.empty()) {
    throw std::invalid_argument("scene " + scene.name + ": every stress state has zero weight");
  }
  plan.sweeps.push_back(train);
  FlowType heaviest = train.flows.front();
  for (const auto& f : train.flows) {
    if (scene.WeightOf(f) > scene.WeightOf(heaviest)) heaviest = f;
  }
  plan.sweeps.push_back({"validate", GeometricMidpoints(train.inertial_numbers), {heaviest}});
  if (scene.has_theta_range && train.flows.size() > 1) {
    PlannedSweep mid{"validate", {train.inertial_numbers[train.inertial_numbers.size() / 2]}, {}};
    for (std::size_t k = 0; k + 1 < train.flows.size(); ++k) {
      mid.flows.push_back(FlowType::Irrotational(
          0.5 * (train.flows[k].ThetaDeg() + train.flows[k + 1].ThetaDeg())));
    }
    plan.sweeps.push_back(mid);
  }

  // Models.
  if (train.flows.size() == 1) {
    plan.models = {EnvelopeKind::kDp};
    plan.model_reason = "the scene visits one flow type (" + train.flows.front().Label() +
                        "): DP fitted to it has no Lode-angle dependence to get wrong";
  } else {
    plan.models = {EnvelopeKind::kDp, EnvelopeKind::kMc, EnvelopeKind::kWw, EnvelopeKind::kMn,
                   EnvelopeKind::kLd};
    plan.model_reason = "the scene visits " + std::to_string(train.flows.size()) +
                        " flow types: the cheapest family that meets the tolerance on the held-out "
                        "points is chosen (DP first)";
  }

  // Budget and cost.
  const double tolerance = scene.tolerance_pct / 100.0;
  std::optional<Priced> cheapest = Cheapest(scene, plan.sweeps, n_i, tolerance, options, rate);
  if (!cheapest) {
    std::string bounds;
    for (const auto& preset : CandidatePresets(scene)) {
      bounds += (bounds.empty() ? "" : ", ") + preset + " " + Percent(PresetBiasBound(preset));
    }
    throw std::invalid_argument("scene " + scene.name + ": tolerance " + Percent(tolerance) +
                                " is not above the bias bound of the preset (" + bounds +
                                "; use \"fidelity\": \"standard\")");
  }
  const Priced& priced = *cheapest;
  plan.preset = priced.preset;
  plan.fidelity = priced.fidelity;
  plan.budget = priced.budget;
  plan.particle_steps = priced.particle_steps;
  plan.cpu_seconds = priced.particle_steps / rate;
  plan.wall_seconds = sweep::MakespanSeconds(priced.durations, std::max(1, options.jobs));

  const std::vector<double> ref_i = {1e-3, 2e-3, 5e-3, 1e-2, 2e-2, 5e-2, 0.1, 0.2};
  plan.full_grid_points = static_cast<double>(ref_i.size() * 8);
  plan.full_grid_particle_steps = GridParticleSteps(plan.fidelity, ref_i, 8, options.mu_scatter);
  plan.full_grid_cpu_seconds = plan.full_grid_particle_steps / rate;

  if (scene.cpu_budget_hours > 0.0 && plan.cpu_seconds > scene.cpu_budget_hours * 3600.0) {
    // The cost falls as the tolerance grows: bisect for the smallest tolerance the budget buys.
    const double budget_s = scene.cpu_budget_hours * 3600.0;
    auto cost = [&](double t) {
      return Cheapest(scene, plan.sweeps, n_i, t, options, rate)->particle_steps / rate;
    };
    double lo = tolerance, hi = 0.5;
    double affordable = std::numeric_limits<double>::quiet_NaN();
    if (cost(hi) <= budget_s) {
      for (int it = 0; it < 60; ++it) {
        const double mid = 0.5 * (lo + hi);
        (cost(mid) <= budget_s ? hi : lo) = mid;
      }
      affordable = hi;
    }
    char buf[512];
    if (std::isfinite(affordable)) {
      std::snprintf(
          buf, sizeof buf,
          "scene %s: the plan needs %.3g CPU-hours at tolerance %.3g %%, above the budget "
          "of %.3g CPU-hours; that budget buys a tolerance of %.3g %%",
          scene.name.c_str(), plan.cpu_seconds / 3600.0, scene.tolerance_pct,
          scene.cpu_budget_hours, 100.0 * affordable);
    } else {
      std::snprintf(
          buf, sizeof buf,
          "scene %s: the plan needs %.3g CPU-hours at tolerance %.3g %%, above the budget "
          "of %.3g CPU-hours, and even at its minimum windows (a tolerance of 50 %%) it "
          "needs %.3g CPU-hours: raise the budget or narrow the range of I",
          scene.name.c_str(), plan.cpu_seconds / 3600.0, scene.tolerance_pct,
          scene.cpu_budget_hours, cost(0.5) / 3600.0);
    }
    throw BudgetError(buf, 100.0 * affordable);
  }
  return plan;
}

std::vector<std::string> WritePlanFiles(const ScenePlan& plan, const std::string& out) {
  std::string stem = out;
  if (stem.size() > 5 && stem.compare(stem.size() - 5, 5, ".json") == 0)
    stem.resize(stem.size() - 5);
  std::vector<std::string> written;
  io::WriteFileAtomic(out, plan.SweepConfigJson(plan.sweeps.front()));
  written.push_back(out);
  for (std::size_t k = 1; k < plan.sweeps.size(); ++k) {
    const std::string p = stem + ".validate-" + std::to_string(k) + ".json";
    io::WriteFileAtomic(p, plan.SweepConfigJson(plan.sweeps[k]));
    written.push_back(p);
  }
  io::WriteFileAtomic(stem + ".plan.json", plan.ToJson());
  written.push_back(stem + ".plan.json");
  return written;
}

std::string ScenePlan::SweepConfigJson(const PlannedSweep& s) const {
  Json flows = Json::array();
  for (const auto& f : s.flows) flows.push_back(FlowJson(f));
  Json overrides = Json::parse(scene.overrides_json);
  overrides["target-error-mu"] = fidelity.target_error_mu;
  overrides["max-strain"] = fidelity.max_strain;
  Json j = {{"name", scene.name + "-" + s.role},
            {"comment", "planned by lode plan from scene " + scene.name + " (" + s.role +
                            "): tolerance " + Percent(budget.tolerance) + ", each point to " +
                            Percent(budget.point_target) + " (1 sigma)"},
            {"mu_s", Json::array({scene.mu_s})},
            {"inertial_number", s.inertial_numbers},
            {"flows", flows},
            {"seeds", Json::array({1})},
            {"fidelity", preset},
            {"overrides", overrides}};
  return j.dump(2) + "\n";
}

std::string ScenePlan::Summary() const {
  char buf[1024];
  std::string out;
  const PlannedSweep& train = sweeps.front();
  std::size_t held_out = 0;
  for (std::size_t k = 1; k < sweeps.size(); ++k) held_out += sweeps[k].Points();
  std::string states = FlowList(scene.flows);
  if (scene.has_theta_range) {
    states =
        "θ_D " + DegreesText(scene.theta_min_deg) + "°.." + DegreesText(scene.theta_max_deg) + "°";
  }
  std::snprintf(buf, sizeof buf, "lode plan: scene %s: mu_s %g, I %g..%g, %s; tolerance %g %%\n",
                scene.name.c_str(), scene.mu_s, scene.inertial_number_min,
                scene.inertial_number_max, states.c_str(), scene.tolerance_pct);
  out += buf;
  out += "  preset " + preset +
         (scene.fidelity == "auto" ? " (the cheapest whose bias fits)" : "") +
         "; error budget: preset bias " + Percent(budget.preset_bias) + ", statistics " +
         Percent(budget.statistical) + " (2 sigma of the fit), model form " +
         Percent(budget.model_form) + "; every point to " + Percent(budget.point_target) +
         " (1 sigma), strain cap " + std::to_string(static_cast<int>(fidelity.max_strain)) + "\n";
  std::snprintf(buf, sizeof buf,
                "  training: %zu I x %zu flows (%s) = %zu points; held out: %zu points\n",
                train.inertial_numbers.size(), train.flows.size(), FlowList(train.flows).c_str(),
                train.Points(), held_out);
  out += buf;
  std::string names;
  for (auto k : models)
    names += (names.empty() ? "" : ", ") + std::string(constitutive::ToString(k));
  out += "  models: " + names + " (" + model_reason + ")\n";
  std::snprintf(buf, sizeof buf,
                "  cost: %.3g particle-steps, %s CPU (%s %.3g particle-steps/s per run), %s wall\n",
                particle_steps, sweep::FormatDuration(cpu_seconds).c_str(),
                throughput.source.c_str(), throughput.particle_steps_per_second,
                sweep::FormatDuration(wall_seconds).c_str());
  out += buf;
  std::snprintf(buf, sizeof buf,
                "  the full reference grid (%g points) at the same target: %.3g particle-steps, %s "
                "CPU (%.1fx)\n",
                full_grid_points, full_grid_particle_steps,
                sweep::FormatDuration(full_grid_cpu_seconds).c_str(),
                full_grid_particle_steps / particle_steps);
  out += buf;
  return out;
}

std::string ScenePlan::ToJson() const {
  Json j;
  j["scene"] = Json::parse(scene.source_json.empty() ? "{}" : scene.source_json);
  j["fidelity"] = preset;
  j["target_error_mu"] = fidelity.target_error_mu;
  j["max_strain"] = fidelity.max_strain;
  j["error_budget"] = {{"tolerance", budget.tolerance},
                       {"preset_bias", budget.preset_bias},
                       {"statistical", budget.statistical},
                       {"model_form", budget.model_form},
                       {"point_target", budget.point_target},
                       {"parameters_per_flow", budget.parameters_per_flow},
                       {"points_per_flow", budget.points_per_flow}};
  Json sw = Json::array();
  for (const auto& s : sweeps) {
    Json flows = Json::array();
    for (const auto& f : s.flows) flows.push_back(FlowJson(f));
    sw.push_back({{"role", s.role}, {"inertial_number", s.inertial_numbers}, {"flows", flows}});
  }
  j["sweeps"] = sw;
  Json model_names = Json::array();
  for (auto k : models) model_names.push_back(std::string(constitutive::ToString(k)));
  j["models"] = model_names;
  j["model_reason"] = model_reason;
  j["cost"] = {{"particle_steps", particle_steps},
               {"cpu_seconds", cpu_seconds},
               {"wall_seconds", wall_seconds},
               {"particle_steps_per_second", throughput.particle_steps_per_second},
               {"throughput_source", throughput.source}};
  j["full_reference_grid"] = {{"points", full_grid_points},
                              {"particle_steps", full_grid_particle_steps},
                              {"cpu_seconds", full_grid_cpu_seconds}};
  return j.dump(2) + "\n";
}

}  // namespace lode::scene
