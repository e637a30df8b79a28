// Config overrides as RunOptions JSON (override.hpp).
#include "override.hpp"

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <map>
#include <set>
#include <stdexcept>

#include "lode/dem/run_options_json.hpp"

namespace lode::sweep {
namespace {

using Json = nlohmann::ordered_json;

// `lode dem run` option names -> RunOptions JSON paths.
const std::map<std::string, std::string>& CliNames() {
  static const std::map<std::string, std::string> kNames = {
      {"particles", "fidelity.particles"},
      {"target-pressure", "fidelity.target_pressure"},
      {"dt", "fidelity.timestep"},
      {"equilibration-strain", "fidelity.equilibration_strain"},
      {"equilibration-time", "fidelity.equilibration_time"},
      {"window-start", "fidelity.window_start"},
      {"window-end", "fidelity.window_end"},
      {"blocks", "fidelity.blocks"},
      {"sample-interval", "fidelity.sample_interval"},
      {"target-error-mu", "fidelity.target_error_mu"},
      {"target-error-theta-deg", "fidelity.target_error_theta_deg"},
      {"max-strain", "fidelity.max_strain"},
      {"detect-start", "fidelity.detect_start"},
      {"contact-velocity", "contact_velocity"},
      {"skin", "skin"},
      {"near-skin", "near_skin"},
      {"max-overlap", "max_overlap"},
      {"barostat-max-rate", "barostat_max_rate"},
      {"barostat-max-step", "barostat_max_step"},
      {"progress-interval", "progress_interval"},
  };
  return kNames;
}

// What the sweep sets for every point itself, by either spelling.
bool OwnedBySweep(const std::string& path) {
  static const std::set<std::string> kOwned = {"flow",
                                               "theta-deg",
                                               "inertial-number",
                                               "mu-s",
                                               "seed",
                                               "out",
                                               "resume",
                                               "fidelity",
                                               "threads",
                                               "checkpoint",
                                               "checkpoint-every",
                                               "flow_name",
                                               "inertial_number",
                                               "mu_s",
                                               "checkpoint_path",
                                               "checkpoint_every",
                                               "fidelity.name"};
  return kOwned.count(path) > 0 || path.rfind("flow.", 0) == 0;
}

std::string ValueText(const Json& v) {
  if (v.is_string()) return v.get<std::string>();
  if (v.is_boolean()) return v.get<bool>() ? "true" : "false";
  if (v.is_number_float()) return FormatNumber(v.get<double>());
  return v.dump();
}

// A number given as a string ("0.02") as a JSON number; nullopt if it is not one.
bool NumberFromString(const std::string& s, double* out) {
  if (s.empty()) return false;
  char* end = nullptr;
  *out = std::strtod(s.c_str(), &end);
  return end == s.c_str() + s.size();
}

}  // namespace

SweepOverride TranslateOverride(const std::string& name, const std::string& value_json) {
  const Json value = Json::parse(value_json);
  if (name.empty() || name.front() == '-') {
    throw std::invalid_argument("override names are given without dashes");
  }
  if (OwnedBySweep(name)) {
    throw std::invalid_argument("override \"" + name + "\" is set by the sweep itself");
  }
  if (!(value.is_number() || value.is_string() || value.is_boolean())) {
    throw std::invalid_argument("override \"" + name + "\" must be a number, string or boolean");
  }
  const auto cli = CliNames().find(name);
  const std::string path = cli != CliNames().end() ? cli->second : name;
  // The field's default tells its JSON type.
  const Json defaults = Json::parse(dem::RunOptionsToJson(dem::RunOptions{}));
  std::string pointer = "/" + path;
  for (char& c : pointer) {
    if (c == '.') c = '/';
  }
  const Json::json_pointer ptr(pointer);
  if (!defaults.contains(ptr) || defaults.at(ptr).is_object()) {
    throw std::invalid_argument("unknown override \"" + name +
                                "\" (use a `lode dem run` option without dashes, e.g. "
                                "\"dt\", or a run-options key, e.g. \"fidelity.timestep\")");
  }
  const Json& like = defaults.at(ptr);
  Json v = value;
  double number = 0.0;
  if (like.is_number() && v.is_string() && NumberFromString(v.get<std::string>(), &number)) {
    v = number;
  }
  if (like.is_number_integer() && v.is_number_float()) {
    const double d = v.get<double>();
    if (std::isfinite(d) && d == std::floor(d) && std::fabs(d) < 9e15) {
      v = static_cast<std::int64_t>(d);
    }
  }
  Json patch = Json::object();
  patch[ptr] = v;
  SweepOverride o;
  o.name = name;
  o.value_text = ValueText(value);
  o.options_json = patch.dump();
  o.fidelity_knob = path.rfind("fidelity.", 0) == 0;
  // The type is checked here, the range with the whole point (config.cpp).
  dem::RunOptionsFromJson(o.options_json, "override \"" + name + "\"");
  return o;
}

}  // namespace lode::sweep
