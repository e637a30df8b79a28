// Scene files (scene.hpp).
#include "lode/scene/scene.hpp"

#include <nlohmann/json.hpp>

#include <cmath>
#include <limits>
#include <set>
#include <stdexcept>

#include "lode/constitutive/file_io.hpp"

namespace lode::scene {

namespace {

using Json = nlohmann::ordered_json;

[[noreturn]] void Fail(const std::string& origin, const std::string& what) {
  throw std::invalid_argument(origin + ": " + what);
}

void CheckKeys(const Json& j, const std::set<std::string>& known, const std::string& where,
               const std::string& origin) {
  if (!j.is_object()) Fail(origin, where + " must be a JSON object");
  for (const auto& [k, v] : j.items()) {
    if (!known.count(k)) Fail(origin, "unknown key \"" + where + k + "\"");
  }
}

double Number(const Json& j, const std::string& key, const std::string& where,
              const std::string& origin) {
  if (!j.contains(key)) Fail(origin, "missing key \"" + where + key + "\"");
  const Json& v = j.at(key);
  if (!v.is_number()) Fail(origin, "\"" + where + key + "\" must be a number");
  return v.get<double>();
}

FlowType FlowOf(const Json& e, const std::string& where, const std::string& origin) {
  if (e.is_number()) return FlowType::Irrotational(e.get<double>());
  if (e.is_string()) {
    std::string why;
    const auto f = FlowType::Parse(e.get<std::string>(), std::nullopt, &why);
    if (!f) Fail(origin, where + ": " + why);
    return *f;
  }
  Fail(origin, where + " must be a flow name or a Lode angle in degrees");
}

}  // namespace

double Scene::WeightOf(const FlowType& flow) const {
  if (weights.empty()) return 1.0;
  double best = std::numeric_limits<double>::infinity();
  double w = 0.0;
  for (const auto& s : weights) {
    if (s.flow.IsSimpleShear() != flow.IsSimpleShear()) continue;
    const double d = std::abs(s.flow.ThetaDeg() - flow.ThetaDeg());
    if (d < best) {
      best = d;
      w = s.weight;
    }
  }
  return w;  // 0 when no listed state is of this kind
}

bool Scene::IsValid(std::string* error) const {
  auto bad = [&](const std::string& m) {
    if (error) *error = m;
    return false;
  };
  if (!(std::isfinite(mu_s) && mu_s >= 0.0)) return bad("material.mu_s must be finite and >= 0");
  if (!(inertial_number_min > 0.0 && inertial_number_max >= inertial_number_min &&
        inertial_number_max <= 10.0)) {
    return bad("inertial_number needs 0 < min <= max <= 10");
  }
  if (has_theta_range) {
    if (!(theta_min_deg >= -30.0 && theta_max_deg <= 30.0 && theta_min_deg <= theta_max_deg)) {
      return bad("stress_states.theta_deg needs -30 <= min <= max <= 30");
    }
  } else if (flows.empty()) {
    return bad("stress_states names no flow");
  }
  for (const auto& f : flows) {
    std::string why;
    if (!f.IsValid(&why)) return bad("stress_states.flows: " + why);
  }
  for (const auto& s : weights) {
    if (!(std::isfinite(s.weight) && s.weight >= 0.0)) return bad("weights must be >= 0");
  }
  if (!(tolerance_pct > 0.0 && tolerance_pct < 100.0))
    return bad("tolerance_pct must lie in (0, 100)");
  if (!(std::isfinite(cpu_budget_hours) && cpu_budget_hours >= 0.0)) {
    return bad("cpu_budget_hours must be >= 0");
  }
  if (fidelity.empty()) return bad("fidelity is empty");
  return true;
}

Scene ParseScene(const std::string& json_text, const std::string& origin) {
  Json j;
  try {
    j = Json::parse(json_text);
  } catch (const nlohmann::json::exception& e) {
    Fail(origin, std::string("not valid JSON: ") + io::WithoutLibraryTag(e.what()));
  }
  CheckKeys(j,
            {"name", "comment", "material", "inertial_number", "stress_states", "tolerance_pct",
             "cpu_budget_hours", "fidelity"},
            "", origin);
  Scene s;
  try {
    s.source_json = j.dump();
    if (j.contains("name")) s.name = j.at("name").get<std::string>();
    if (!j.contains("material")) Fail(origin, "missing key \"material\"");
    const Json& m = j.at("material");
    CheckKeys(m, {"mu_s", "overrides"}, "material.", origin);
    s.mu_s = Number(m, "mu_s", "material.", origin);
    if (m.contains("overrides")) {
      if (!m.at("overrides").is_object()) Fail(origin, "\"material.overrides\" must be an object");
      s.overrides_json = m.at("overrides").dump();
    }
    if (!j.contains("inertial_number")) Fail(origin, "missing key \"inertial_number\"");
    const Json& i = j.at("inertial_number");
    CheckKeys(i, {"min", "max"}, "inertial_number.", origin);
    s.inertial_number_min = Number(i, "min", "inertial_number.", origin);
    s.inertial_number_max = Number(i, "max", "inertial_number.", origin);
    if (!j.contains("stress_states")) Fail(origin, "missing key \"stress_states\"");
    const Json& st = j.at("stress_states");
    CheckKeys(st, {"flows", "theta_deg", "weights"}, "stress_states.", origin);
    if (st.contains("flows") == st.contains("theta_deg")) {
      Fail(origin, "\"stress_states\" needs one of \"flows\" and \"theta_deg\"");
    }
    if (st.contains("flows")) {
      if (!st.at("flows").is_array()) Fail(origin, "\"stress_states.flows\" must be a list");
      for (const auto& e : st.at("flows")) {
        const FlowType f = FlowOf(e, "stress_states.flows", origin);
        bool seen = false;
        for (const auto& g : s.flows) seen = seen || g == f;
        if (!seen) s.flows.push_back(f);
      }
    } else {
      const Json& t = st.at("theta_deg");
      CheckKeys(t, {"min", "max"}, "stress_states.theta_deg.", origin);
      s.has_theta_range = true;
      s.theta_min_deg = Number(t, "min", "stress_states.theta_deg.", origin);
      s.theta_max_deg = Number(t, "max", "stress_states.theta_deg.", origin);
    }
    if (st.contains("weights")) {
      if (!st.at("weights").is_array()) Fail(origin, "\"stress_states.weights\" must be a list");
      for (const auto& w : st.at("weights")) {
        CheckKeys(w, {"flow", "theta_deg", "weight"}, "stress_states.weights[].", origin);
        if (w.contains("flow") == w.contains("theta_deg")) {
          Fail(origin, "each weight needs one of \"flow\" and \"theta_deg\"");
        }
        StateWeight sw;
        sw.flow = w.contains("flow") ? FlowOf(w.at("flow"), "stress_states.weights[].flow", origin)
                                     : FlowType::Irrotational(Number(
                                           w, "theta_deg", "stress_states.weights[].", origin));
        sw.weight = Number(w, "weight", "stress_states.weights[].", origin);
        s.weights.push_back(sw);
      }
    }
    s.tolerance_pct = Number(j, "tolerance_pct", "", origin);
    if (j.contains("cpu_budget_hours"))
      s.cpu_budget_hours = Number(j, "cpu_budget_hours", "", origin);
    if (j.contains("fidelity")) s.fidelity = j.at("fidelity").get<std::string>();
  } catch (const nlohmann::json::exception& e) {
    Fail(origin, io::WithoutLibraryTag(e.what()));
  }
  std::string error;
  if (!s.IsValid(&error)) Fail(origin, error);
  return s;
}

Scene LoadScene(const std::filesystem::path& path) {
  std::string text;
  try {
    text = io::ReadFile(path.string(), io::kMaxConfigBytes, "scene");
  } catch (const io::FileError& e) {
    throw std::invalid_argument(e.what());
  }
  return ParseScene(text, path.string());
}

}  // namespace lode::scene
