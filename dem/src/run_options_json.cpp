// RunOptions <-> JSON (run_options_json.hpp). One visitor per struct lists its fields once;
// the writer, the reader and the unknown-key check all walk that list.
#include "lode/dem/run_options_json.hpp"

#include <nlohmann/json.hpp>

#include <cstdint>
#include <limits>
#include <set>
#include <stdexcept>
#include <string>

namespace lode::dem {
namespace {

using Json = nlohmann::ordered_json;

template <class F, class V>
void VisitFidelity(F& f, V&& v) {
  v("name", f.name);
  v("particles", f.particles);
  v("target_pressure", f.target_pressure);
  v("timestep", f.timestep);
  v("equilibration_strain", f.equilibration_strain);
  v("equilibration_time", f.equilibration_time);
  v("window_start", f.window_start);
  v("window_end", f.window_end);
  v("blocks", f.blocks);
  v("sample_interval", f.sample_interval);
  v("target_error_mu", f.target_error_mu);
  v("target_error_theta_deg", f.target_error_theta_deg);
  v("max_strain", f.max_strain);
  v("detect_start", f.detect_start);
}

template <class S, class V>
void VisitSchedule(S& s, V&& v) {
  v("equilibration_time_constant", s.equilibration_time_constant);
  v("late_factor", s.late_factor);
  v("tc_prefactor", s.tc_prefactor);
}

template <class O, class V>
void VisitRunOptions(O& o, V&& v) {
  v("flow", o.flow);
  v("flow_name", o.flow_name);
  v("inertial_number", o.inertial_number);
  v("mu_s", o.mu_s);
  v("fidelity", o.fidelity);
  v("seed", o.seed);
  v("threads", o.threads);
  v("contact_velocity", o.contact_velocity);
  v("skin", o.skin);
  v("near_skin", o.near_skin);
  v("max_overlap", o.max_overlap);
  v("barostat_max_rate", o.barostat_max_rate);
  v("barostat_max_step", o.barostat_max_step);
  v("schedule", o.schedule);
  v("gkr_hysteresis", o.gkr_hysteresis);
  v("checkpoint_path", o.checkpoint_path);
  v("checkpoint_every", o.checkpoint_every);
  v("resume", o.resume);
  v("from_state_path", o.from_state_path);
  v("write_state_path", o.write_state_path);
  v("progress_interval", o.progress_interval);
}

// ---- writing ------------------------------------------------------------------------------
struct Writer {
  Json* out;
  template <class T>
  void operator()(const char* key, const T& value) {
    (*out)[key] = Encode(value);
  }

  static Json Encode(double v) { return v; }
  static Json Encode(int v) { return v; }
  static Json Encode(std::int64_t v) { return v; }
  static Json Encode(std::uint64_t v) { return v; }
  static Json Encode(bool v) { return v; }
  static Json Encode(const std::string& v) { return v; }
  static Json Encode(ContactVelocity v) { return ToString(v); }
  static Json Encode(const FlowType& f) {
    return Json{{"kind", std::string(f.KindName())}, {"theta_deg", f.ThetaDeg()}};
  }
  static Json Encode(const Fidelity& f) {
    Json j = Json::object();
    VisitFidelity(f, Writer{&j});
    return j;
  }
  static Json Encode(const BarostatSchedule& s) {
    Json j = Json::object();
    VisitSchedule(s, Writer{&j});
    return j;
  }
};

// ---- reading ------------------------------------------------------------------------------
[[noreturn]] void Refuse(const std::string& source, const std::string& key,
                         const std::string& what) {
  throw std::invalid_argument(source + ": key '" + key + "' " + what);
}

struct Reader {
  const Json* in;
  std::string prefix;  // "" or "fidelity." etc.
  const std::string* source;
  std::set<std::string> known;

  template <class T>
  void operator()(const char* key, T& field) {
    known.insert(key);
    if (!in->contains(key)) return;
    Decode(in->at(key), prefix + key, field);
  }

  // Refuses keys of `in` that no field has.
  void CheckUnknown() const {
    for (const auto& [k, v] : in->items()) {
      if (!known.count(k)) {
        throw std::invalid_argument(*source + ": unknown key '" + prefix + k + "'");
      }
    }
  }

  void Decode(const Json& v, const std::string& key, double& out) const {
    if (!v.is_number()) Refuse(*source, key, "must be a number, got " + v.dump());
    out = v.get<double>();
  }
  template <class I>
  I Integer(const Json& v, const std::string& key) const {
    if (!v.is_number_integer()) Refuse(*source, key, "must be an integer, got " + v.dump());
    if (v.is_number_unsigned()) {
      const auto u = v.get<std::uint64_t>();
      if (u > static_cast<std::uint64_t>(std::numeric_limits<I>::max())) {
        Refuse(*source, key, "is out of range: " + v.dump());
      }
      return static_cast<I>(u);
    }
    const auto s = v.get<std::int64_t>();
    if (s < static_cast<std::int64_t>(std::numeric_limits<I>::min()) ||
        (s > 0 && static_cast<std::uint64_t>(s) >
                      static_cast<std::uint64_t>(std::numeric_limits<I>::max()))) {
      Refuse(*source, key, "is out of range: " + v.dump());
    }
    return static_cast<I>(s);
  }
  void Decode(const Json& v, const std::string& key, int& out) const { out = Integer<int>(v, key); }
  void Decode(const Json& v, const std::string& key, std::int64_t& out) const {
    out = Integer<std::int64_t>(v, key);
  }
  void Decode(const Json& v, const std::string& key, std::uint64_t& out) const {
    if (!v.is_number_unsigned()) {
      Refuse(*source, key, "must be a non-negative integer, got " + v.dump());
    }
    out = v.get<std::uint64_t>();
  }
  void Decode(const Json& v, const std::string& key, bool& out) const {
    if (!v.is_boolean()) Refuse(*source, key, "must be true or false, got " + v.dump());
    out = v.get<bool>();
  }
  void Decode(const Json& v, const std::string& key, std::string& out) const {
    if (!v.is_string()) Refuse(*source, key, "must be a string, got " + v.dump());
    out = v.get<std::string>();
  }
  void Decode(const Json& v, const std::string& key, ContactVelocity& out) const {
    if (!v.is_string() || !ParseContactVelocity(v.get<std::string>(), &out)) {
      Refuse(*source, key, "must be \"peculiar\" or \"full\", got " + v.dump());
    }
  }
  void Decode(const Json& v, const std::string& key, FlowType& out) const {
    if (!v.is_object()) Refuse(*source, key, "must be an object {\"kind\", \"theta_deg\"}");
    std::string kind(out.KindName());
    double theta = out.ThetaDeg();
    for (const auto& [k, e] : v.items()) {
      if (k == "kind") {
        Decode(e, key + ".kind", kind);
      } else if (k == "theta_deg") {
        Decode(e, key + ".theta_deg", theta);
      } else {
        throw std::invalid_argument(*source + ": unknown key '" + key + "." + k + "'");
      }
    }
    if (kind == "simple-shear") {
      if (theta != 0.0) Refuse(*source, key + ".theta_deg", "applies to kind \"lode\" only");
      out = FlowType::SimpleShear();
    } else if (kind == "lode") {
      out = FlowType::Irrotational(theta);
    } else {
      Refuse(*source, key + ".kind", "must be \"simple-shear\" or \"lode\", got \"" + kind + "\"");
    }
  }
  void Decode(const Json& v, const std::string& key, Fidelity& out) const {
    Nested(v, key, [&](Reader& r) { VisitFidelity(out, r); });
  }
  void Decode(const Json& v, const std::string& key, BarostatSchedule& out) const {
    Nested(v, key, [&](Reader& r) { VisitSchedule(out, r); });
  }
  template <class Visit>
  void Nested(const Json& v, const std::string& key, Visit&& visit) const {
    if (!v.is_object()) Refuse(*source, key, "must be an object");
    Reader r{&v, key + ".", source, {}};
    visit(r);
    r.CheckUnknown();
  }
};

}  // namespace

std::string RunOptionsToJson(const RunOptions& options) {
  Json j = Json::object();
  VisitRunOptions(options, Writer{&j});
  return j.dump(2) + "\n";
}

RunOptions RunOptionsFromJson(std::string_view json, const RunOptions& base,
                              const std::string& source) {
  Json j;
  try {
    j = Json::parse(json);
  } catch (const nlohmann::json::parse_error& e) {
    throw std::invalid_argument(source + ": not valid JSON: " + e.what());
  }
  if (!j.is_object()) throw std::invalid_argument(source + ": run options must be a JSON object");
  RunOptions o = base;
  Reader r{&j, "", &source, {}};
  VisitRunOptions(o, r);
  r.CheckUnknown();
  return o;
}

RunOptions RunOptionsFromJson(std::string_view json, const std::string& source) {
  return RunOptionsFromJson(json, RunOptions{}, source);
}

}  // namespace lode::dem
