// Sweep config, grid and point identity (config.hpp).
#include "lode/sweep/config.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>

#include "lode/constitutive/file_io.hpp"
#include "lode/dem/run_options_json.hpp"
#include "lode/sweep/continuation.hpp"
#include "override.hpp"

namespace lode::sweep {

namespace {

using Json = nlohmann::ordered_json;

[[noreturn]] void Fail(const std::string& origin, const std::string& what) {
  throw std::invalid_argument(origin + ": " + what);
}

std::vector<double> NumberList(const Json& j, const std::string& key, const std::string& origin) {
  if (!j.contains(key)) Fail(origin, "missing key \"" + key + "\"");
  const Json& v = j.at(key);
  std::vector<double> out;
  if (v.is_number()) {
    out.push_back(v.get<double>());
  } else if (v.is_array()) {
    for (const auto& e : v) {
      if (!e.is_number()) Fail(origin, "\"" + key + "\" must hold numbers only");
      out.push_back(e.get<double>());
    }
  } else {
    Fail(origin, "\"" + key + "\" must be a number or a list of numbers");
  }
  if (out.empty()) Fail(origin, "\"" + key + "\" is empty");
  return out;
}

// A named flow of the config ("lode" alone has no angle: angles are given as numbers).
FlowType FlowFromName(const std::string& name, const std::string& origin) {
  if (name != "lode") {
    if (auto flow = FlowType::Parse(name)) return *flow;
  }
  Fail(origin, "unknown flow \"" + io::Excerpt(name) +
                   "\" (use txc, pure-shear, txe, simple-shear or a Lode angle in degrees)");
}

// Relative comparison: grid values come from JSON and from CSV text, so they may differ in
// the last bits.
int CompareValues(double a, double b) {
  const double tol = 1e-9 * std::max({1.0, std::fabs(a), std::fabs(b)});
  if (std::fabs(a - b) <= tol) return 0;
  return a < b ? -1 : 1;
}

std::string IdNumber(double v) {
  std::string s = FormatNumber(v);
  for (char& c : s) {
    if (c == '+') c = 'p';
  }
  return s;
}

// The preset, the overrides and threads_per_run as run options; the resolved fidelity keeps
// the preset's name. Throws std::invalid_argument naming the origin.
void ResolveRunOptions(SweepConfig& c, const std::string& origin) {
  const auto preset = dem::FidelityPreset(c.fidelity);
  if (!preset) {
    std::string names;
    for (const auto& n : dem::FidelityPresetNames()) names += (names.empty() ? "" : ", ") + n;
    Fail(origin, "unknown fidelity preset '" + c.fidelity + "' (known: " + names + ")");
  }
  dem::RunOptions o;
  o.fidelity = *preset;
  o.threads = c.threads_per_run;
  bool knob = false;
  for (const auto& ov : c.overrides) {
    try {
      o = dem::RunOptionsFromJson(ov.options_json, o, "override \"" + ov.name + "\"");
    } catch (const std::invalid_argument& e) {
      Fail(origin, e.what());
    }
    knob = knob || ov.fidelity_knob;
  }
  std::string error;
  if (!o.fidelity.IsValid(&error)) Fail(origin, "fidelity " + c.fidelity + ": " + error);
  c.resolved_fidelity = o.fidelity;
  if (knob) o.fidelity.name = c.fidelity + "+overrides";
  c.base_options = o;
}

}  // namespace

std::string FormatNumber(double value) {
  char buf[64];
  for (int precision = 6; precision <= 17; ++precision) {
    std::snprintf(buf, sizeof buf, "%.*g", precision, value);
    if (std::strtod(buf, nullptr) == value) break;
  }
  return buf;
}

std::string SweepConfig::FidelityLabel() const {
  std::string label = fidelity;
  for (const auto& ov : overrides) label += "+" + ov.name + "=" + ov.value_text;
  return label;
}

bool SweepConfig::IsValid(std::string* error) const {
  auto bad = [&](const std::string& m) {
    if (error) *error = m;
    return false;
  };
  if (mu_s.empty()) return bad("no mu_s values");
  if (inertial_numbers.empty()) return bad("no inertial numbers");
  if (flows.empty()) return bad("no flows");
  if (seeds.empty()) return bad("no seeds");
  for (double m : mu_s) {
    if (!std::isfinite(m) || m < 0.0) return bad("mu_s must be finite and >= 0");
  }
  for (double i : inertial_numbers) {
    if (!std::isfinite(i) || i <= 0.0) return bad("inertial numbers must be finite and > 0");
  }
  for (const auto& f : flows) {
    if (!f.IsValid()) return bad("theta_deg must lie in [-30, 30]");
  }
  // The grid is the product of the lists: bounded before anything is expanded.
  constexpr double kMaxGridPoints = 1e6;
  const double grid = static_cast<double>(mu_s.size()) *
                      static_cast<double>(inertial_numbers.size()) *
                      static_cast<double>(flows.size()) * static_cast<double>(seeds.size());
  if (grid > kMaxGridPoints) {
    return bad("the grid has " + FormatNumber(grid) + " points, more than " +
               FormatNumber(kMaxGridPoints) + "; split it into several configs");
  }
  if (fidelity.empty()) return bad("fidelity is empty");
  if (threads_per_run < 1) return bad("threads_per_run must be >= 1");
  return true;
}

SweepConfig ParseSweepConfig(const std::string& json_text, const std::string& origin) {
  Json j;
  try {
    j = Json::parse(json_text);
  } catch (const nlohmann::json::exception& e) {
    Fail(origin, std::string("not valid JSON: ") + io::WithoutLibraryTag(e.what()));
  }
  if (!j.is_object()) Fail(origin, "the config must be a JSON object");
  static const std::set<std::string> kKnown = {
      "name",         "mu_s",     "inertial_number", "flows",           "theta_deg",
      "seeds",        "fidelity", "overrides",       "threads_per_run", "checkpoint_every",
      "continuation", "comment"};
  for (const auto& [k, v] : j.items()) {
    if (!kKnown.count(k)) Fail(origin, "unknown key \"" + io::Excerpt(k) + "\"");
  }
  SweepConfig c;
  try {
    c.source_json = j.dump();
    if (j.contains("name")) c.name = j.at("name").get<std::string>();
    c.mu_s = NumberList(j, "mu_s", origin);
    c.inertial_numbers = NumberList(j, "inertial_number", origin);

    // Flows: a list of names and/or Lode angles in degrees, or an object
    // {"theta_deg": [...], "simple_shear": true}. A top-level "theta_deg" list adds angles.
    auto add_theta_list = [&](const Json& list) {
      for (double t : NumberList(Json{{"theta_deg", list}}, "theta_deg", origin)) {
        c.flows.push_back(FlowType::Irrotational(t));
      }
    };
    if (j.contains("flows")) {
      const Json& f = j.at("flows");
      if (f.is_array()) {
        for (const auto& e : f) {
          if (e.is_number()) {
            c.flows.push_back(FlowType::Irrotational(e.get<double>()));
          } else if (e.is_string()) {
            c.flows.push_back(FlowFromName(e.get<std::string>(), origin));
          } else {
            Fail(origin, "\"flows\" entries must be names or Lode angles in degrees");
          }
        }
      } else if (f.is_object()) {
        for (const auto& [k, v] : f.items()) {
          if (k == "theta_deg") {
            add_theta_list(v);
          } else if (k == "simple_shear") {
            if (!v.is_boolean()) Fail(origin, "\"flows.simple_shear\" must be true or false");
            if (v.get<bool>()) c.flows.push_back(FlowType::SimpleShear());
          } else {
            Fail(origin, "unknown key \"flows." + k + "\"");
          }
        }
      } else {
        Fail(origin, "\"flows\" must be a list or an object");
      }
    }
    if (j.contains("theta_deg")) add_theta_list(j.at("theta_deg"));
    if (c.flows.empty()) Fail(origin, "no flows given (\"flows\" or \"theta_deg\")");

    if (j.contains("seeds")) {
      c.seeds.clear();
      const Json& s = j.at("seeds");
      const Json list = s.is_array() ? s : Json::array({s});
      for (const auto& e : list) {
        if (!e.is_number_unsigned()) Fail(origin, "\"seeds\" must be non-negative integers");
        c.seeds.push_back(e.get<std::uint64_t>());
      }
    }
    if (j.contains("fidelity")) c.fidelity = j.at("fidelity").get<std::string>();
    if (j.contains("overrides")) {
      const Json& ov = j.at("overrides");
      if (!ov.is_object()) Fail(origin, "\"overrides\" must be an object");
      for (const auto& [k, v] : ov.items()) {
        try {
          c.overrides.push_back(TranslateOverride(k, v.dump()));
        } catch (const std::invalid_argument& e) {
          Fail(origin, e.what());
        }
      }
    }
    if (j.contains("threads_per_run")) c.threads_per_run = j.at("threads_per_run").get<int>();
    if (j.contains("checkpoint_every")) {
      const Json& v = j.at("checkpoint_every");
      if (v.is_number_unsigned() && v.get<std::uint64_t>() > 0) {
        c.checkpoint_every = v.dump();
      } else if (!(v.is_string() && v.get<std::string>() == "auto")) {
        Fail(origin, "\"checkpoint_every\" must be a positive step count or \"auto\"");
      }
    }
    if (j.contains("continuation")) {
      c.continuation = j.at("continuation").get<std::string>();
      try {
        ParseContinuation(c.continuation);
      } catch (const std::invalid_argument& e) {
        Fail(origin, e.what());
      }
    }
  } catch (const nlohmann::json::exception& e) {
    Fail(origin, e.what());
  }
  std::string error;
  if (!c.IsValid(&error)) Fail(origin, error);
  ResolveRunOptions(c, origin);
  // Every point's run options must be valid now, not when the point runs.
  for (const auto& p : ExpandGrid(c)) {
    const dem::RunOptions o = PointRunOptions(c, p, "", 0);
    if (!o.IsValid(&error)) Fail(origin, p.Describe() + ": " + error);
  }
  return c;
}

SweepConfig LoadSweepConfig(const std::filesystem::path& path) {
  std::string text;
  try {
    text = io::ReadFile(path.string(), io::kMaxConfigBytes, "sweep config");
  } catch (const io::FileError& e) {
    throw std::invalid_argument(e.what());
  }
  return ParseSweepConfig(text, path.string());
}

SweepConfig SinglePointConfig(const std::string& fidelity,
                              const std::vector<std::pair<std::string, double>>& knob_overrides) {
  Json j = {{"mu_s", 0.0},
            {"inertial_number", 0.1},
            {"flows", Json::array({"simple-shear"})},
            {"fidelity", fidelity}};
  if (!knob_overrides.empty()) {
    Json ov = Json::object();
    for (const auto& [k, v] : knob_overrides) ov[k] = v;
    j["overrides"] = ov;
  }
  return ParseSweepConfig(j.dump(), "options");
}

bool operator<(const PointKey& a, const PointKey& b) {
  if (int c = CompareValues(a.mu_s, b.mu_s)) return c < 0;
  if (int c = CompareValues(a.inertial_number, b.inertial_number)) return c < 0;
  if (a.flow.IsSimpleShear() != b.flow.IsSimpleShear()) return !a.flow.IsSimpleShear();
  if (!a.flow.IsSimpleShear()) {
    if (int c = CompareValues(a.flow.ThetaDeg(), b.flow.ThetaDeg())) return c < 0;
  }
  return a.seed < b.seed;
}

bool operator==(const PointKey& a, const PointKey& b) {
  return !(a < b) && !(b < a);
}

PointKey SweepPoint::Key() const {
  return {flow, inertial_number, mu_s, seed};
}

std::string SweepPoint::Describe() const {
  return "mu_s=" + FormatNumber(mu_s) + " I=" + FormatNumber(inertial_number) + " " + flow.Label() +
         " seed=" + std::to_string(seed);
}

std::vector<SweepPoint> ExpandGrid(const SweepConfig& config) {
  std::vector<SweepPoint> points;
  for (double m : config.mu_s) {
    for (double i : config.inertial_numbers) {
      for (const auto& f : config.flows) {
        for (auto s : config.seeds) {
          SweepPoint p;
          p.mu_s = m;
          p.inertial_number = i;
          p.flow = f;
          p.seed = s;
          points.push_back(p);
        }
      }
    }
  }
  std::stable_sort(points.begin(), points.end(),
                   [](const SweepPoint& a, const SweepPoint& b) { return a.Key() < b.Key(); });
  // Duplicates (the same angle listed twice, "txc" and -30) would run the same point twice.
  points.erase(
      std::unique(points.begin(), points.end(),
                  [](const SweepPoint& a, const SweepPoint& b) { return a.Key() == b.Key(); }),
      points.end());
  for (std::size_t k = 0; k < points.size(); ++k) {
    SweepPoint& p = points[k];
    p.index = k;
    const std::string flow =
        p.flow.IsSimpleShear() ? std::string("ss") : "lode" + IdNumber(p.flow.ThetaDeg());
    p.id = "mu" + IdNumber(p.mu_s) + "_I" + IdNumber(p.inertial_number) + "_" + flow + "_s" +
           std::to_string(p.seed);
  }
  return points;
}

std::vector<SweepPoint> SelectShard(const std::vector<SweepPoint>& points, int shard, int shards) {
  std::vector<SweepPoint> out;
  for (const auto& p : points) {
    if (static_cast<int>(p.index % static_cast<std::size_t>(shards)) == shard) out.push_back(p);
  }
  return out;
}

dem::RunOptions PointRunOptions(const SweepConfig& config, const SweepPoint& point,
                                const std::string& checkpoint_path, std::int64_t checkpoint_every) {
  dem::RunOptions o = config.base_options;
  o.flow = point.flow;
  o.flow_name = std::string(point.flow.KindName());
  o.inertial_number = point.inertial_number;
  o.mu_s = point.mu_s;
  o.seed = point.seed;
  o.checkpoint_path = checkpoint_path;
  o.checkpoint_every = checkpoint_every;
  o.resume = !checkpoint_path.empty();
  return o;
}

}  // namespace lode::sweep
