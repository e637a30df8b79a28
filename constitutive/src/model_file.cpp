// Versioned JSON model file (schema "lode.model" v1; layout documented in model_file.hpp).
#include "lode/constitutive/model_file.hpp"
#include "lode/constitutive/uncertainty.hpp"

#include <cmath>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <set>

#include "lode/constitutive/file_io.hpp"
#include "lode/constitutive/version.hpp"

namespace lode::constitutive {

using json = nlohmann::ordered_json;

namespace {

// Rounding allowed on a Willam-Warnke Psi(0) at a bound of [1/2, 1] (see the ww case): a fit
// that holds Psi(0) at 1 writes mu_txe.mu_c = 1 * mu_txc.mu_c, read back to ~1e-16.
constexpr double kPsiTolerance = 1e-9;

[[noreturn]] void fail(const std::string& field, const std::string& reason) {
  throw ModelFileError(field, reason);
}

std::string join(const std::string& path, const std::string& key) {
  return path.empty() ? key : path + "." + key;
}

void check_keys(const json& obj, const std::string& path, std::set<std::string> allowed) {
  for (auto it = obj.begin(); it != obj.end(); ++it) {
    if (!allowed.count(it.key())) fail(join(path, it.key()), "unknown field");
  }
}

const json& require(const json& obj, const std::string& path, const std::string& key) {
  auto it = obj.find(key);
  if (it == obj.end()) fail(join(path, key), "missing (required)");
  return *it;
}

const json& require_object(const json& obj, const std::string& path, const std::string& key) {
  const json& v = require(obj, path, key);
  if (!v.is_object()) fail(join(path, key), "must be an object");
  return v;
}

double number(const json& v, const std::string& field) {
  if (!v.is_number()) fail(field, "must be a number");
  const double d = v.get<double>();
  if (!std::isfinite(d)) fail(field, "must be finite");
  return d;
}

double require_number(const json& obj, const std::string& path, const std::string& key) {
  return number(require(obj, path, key), join(path, key));
}

std::string require_string(const json& obj, const std::string& path, const std::string& key) {
  const json& v = require(obj, path, key);
  if (!v.is_string()) fail(join(path, key), "must be a string");
  return v.get<std::string>();
}

PowerLaw parse_power_law(const json& obj, const std::string& path) {
  if (!obj.is_object()) fail(path, "must be an object {mu_c, A, alpha}");
  check_keys(obj, path, {"mu_c", "A", "alpha"});
  PowerLaw law;
  law.mu_c = require_number(obj, path, "mu_c");
  law.A = require_number(obj, path, "A");
  law.alpha = require_number(obj, path, "alpha");
  if (law.mu_c < 0.0) fail(join(path, "mu_c"), "must be >= 0");
  if (law.A < 0.0) fail(join(path, "A"), "must be >= 0");
  if (!(law.alpha > 0.0)) fail(join(path, "alpha"), "must be > 0");
  return law;
}

JopLaw parse_jop_law(const json& obj, const std::string& path) {
  if (!obj.is_object()) fail(path, "must be an object {mu_1, mu_2, I_0}");
  check_keys(obj, path, {"mu_1", "mu_2", "I_0"});
  JopLaw law;
  law.mu_1 = require_number(obj, path, "mu_1");
  law.mu_2 = require_number(obj, path, "mu_2");
  law.I_0 = require_number(obj, path, "I_0");
  if (law.mu_1 < 0.0) fail(join(path, "mu_1"), "must be >= 0");
  if (!(law.mu_2 >= law.mu_1)) fail(join(path, "mu_2"), "must be >= mu_1");
  if (!(law.I_0 > 0.0)) fail(join(path, "I_0"), "must be > 0");
  return law;
}

EnvelopeKind parse_kind(const json& obj, const std::string& path, const std::string& key) {
  const std::string name = require_string(obj, path, key);
  try {
    return envelope_kind_from_string(name);
  } catch (const std::invalid_argument& e) {
    fail(join(path, key), e.what());
  }
}

// ENVELOPE = {"kind", "mu_txc" | "sin_phi", "psi" (ww)}; dp shapes may omit mu_txc.
Envelope parse_envelope(const json& obj, const std::string& path, bool shape) {
  if (!obj.is_object()) fail(path, "must be an object {kind, mu_txc, ...}");
  const EnvelopeKind kind = parse_kind(obj, path, "kind");
  try {
    switch (kind) {
      case EnvelopeKind::dp: {
        check_keys(obj, path, {"kind", "mu_txc"});
        if (shape && !obj.contains("mu_txc")) return Envelope::DruckerPrager(1.0);
        return Envelope::DruckerPrager(require_number(obj, path, "mu_txc"));
      }
      case EnvelopeKind::ww: {
        check_keys(obj, path, {"kind", "mu_txc", "psi"});
        const double m =
            shape && !obj.contains("mu_txc") ? 1.0 : require_number(obj, path, "mu_txc");
        const double psi = require_number(obj, path, "psi");
        // Granular range (docs/conventions.md §4): refused outside it, never clamped.
        if (!(psi >= 0.5 && psi <= 1.0)) fail(join(path, "psi"), "must be in [0.5, 1]");
        if (!(m > 0.0)) fail(join(path, "mu_txc"), "must be > 0");
        return Envelope::WillamWarnke(m, psi);
      }
      default: {
        check_keys(obj, path, {"kind", "mu_txc", "sin_phi"});
        if (obj.contains("mu_txc") == obj.contains("sin_phi")) {
          fail(join(path, "mu_txc"), "give exactly one of mu_txc and sin_phi");
        }
        if (obj.contains("sin_phi")) {
          const double s = require_number(obj, path, "sin_phi");
          if (!(s >= 0.0 && s < 1.0)) fail(join(path, "sin_phi"), "must be in [0, 1)");
          if (kind == EnvelopeKind::mc) return Envelope::MohrCoulomb(s);
          if (kind == EnvelopeKind::mn) return Envelope::MatsuokaNakai(s);
          return Envelope::LadeDuncan(s);
        }
        const double m = require_number(obj, path, "mu_txc");
        if (!(m >= 0.0 && m < kSqrt3)) fail(join(path, "mu_txc"), "must be in [0, sqrt(3))");
        return Envelope::FromMuTxc(kind, m);
      }
    }
  } catch (const std::invalid_argument& e) {
    fail(path, e.what());
  }
  return Envelope::DruckerPrager(1.0);
}

json envelope_to_json(const Envelope& e) {
  json j;
  j["kind"] = std::string(to_string(e.kind()));
  switch (e.kind()) {
    case EnvelopeKind::dp:
      j["mu_txc"] = e.mu_txc();
      break;
    case EnvelopeKind::ww:
      j["mu_txc"] = e.mu_txc();
      j["psi"] = e.psi();
      break;
    default:
      j["sin_phi"] = e.sin_phi();
      break;  // exact round trip of the natural parameter
  }
  return j;
}

json law_to_json(const PowerLaw& l) {
  return json{{"mu_c", l.mu_c}, {"A", l.A}, {"alpha", l.alpha}};
}

json law_to_json(const JopLaw& l) {
  return json{{"mu_1", l.mu_1}, {"mu_2", l.mu_2}, {"I_0", l.I_0}};
}

RheologyModel parse_rheology(const json& root) {
  const json& rl = require_object(root, "", "rate_law");
  const std::string path = "rate_law";
  const std::string form_name = require_string(rl, path, "form");
  RateLawForm form;
  try {
    form = rate_law_form_from_string(form_name);
  } catch (const std::invalid_argument& e) {
    fail("rate_law.form", e.what());
  }
  const bool has_env = root.contains("envelope");
  if (form != RateLawForm::separable && has_env) {
    fail("envelope", "only used with rate_law.form separable (remove it)");
  }
  try {
    switch (form) {
      case RateLawForm::separable: {
        const EnvelopeKind kind = parse_kind(root, "", "envelope");
        // "law" (schema version 3): power (the default, older files) or jop.
        RateLawKind law_kind = RateLawKind::power;
        if (rl.contains("law")) {
          try {
            law_kind = rate_law_kind_from_string(require_string(rl, path, "law"));
          } catch (const std::invalid_argument& e) {
            fail("rate_law.law", e.what());
          }
        }
        if (law_kind == RateLawKind::jop) {
          if (kind == EnvelopeKind::ww) {
            check_keys(rl, path, {"form", "law", "mu_txc", "mu_txe"});
            const JopLaw c = parse_jop_law(require(rl, path, "mu_txc"), "rate_law.mu_txc");
            const JopLaw e = parse_jop_law(require(rl, path, "mu_txe"), "rate_law.mu_txe");
            if (!(c.mu_1 > 0.0)) fail("rate_law.mu_txc.mu_1", "must be > 0 for ww");
            // Psi(0) = mu_1 ratio, in [1/2, 1] as for the power law below.
            const double psi0 = e.mu_1 / c.mu_1;
            if (!(psi0 >= 0.5 - kPsiTolerance && psi0 <= 1.0 + kPsiTolerance)) {
              fail("rate_law.mu_txe.mu_1",
                   "Psi = mu_txe.mu_1 / mu_txc.mu_1 = " + std::to_string(psi0) +
                       " must lie in [0.5, 1] for ww");
            }
            return RheologyModel::SeparableWillamWarnkeJop(c, e);
          }
          check_keys(rl, path, {"form", "law", "mu_txc"});
          const JopLaw c = parse_jop_law(require(rl, path, "mu_txc"), "rate_law.mu_txc");
          if (kind == EnvelopeKind::dp && !(c.mu_1 > 0.0)) {
            fail("rate_law.mu_txc.mu_1", "must be > 0 for dp");
          }
          return RheologyModel::SeparableJop(kind, c);
        }
        if (kind == EnvelopeKind::ww) {
          check_keys(rl, path, {"form", "law", "mu_txc", "mu_txe"});
          const PowerLaw c = parse_power_law(require(rl, path, "mu_txc"), "rate_law.mu_txc");
          const PowerLaw e = parse_power_law(require(rl, path, "mu_txe"), "rate_law.mu_txe");
          if (!(c.mu_c > 0.0)) fail("rate_law.mu_txc.mu_c", "must be > 0 for ww");
          // Psi(0) = mu_TXE(0)/mu_TXC(0) must lie in the Willam-Warnke range [1/2, 1] (lode fit
          // keeps it there, docs/calibration.md); at I > 0 the law clamps Psi(I) to that range
          // (rate_law.hpp).
          const double psi0 = e.mu_c / c.mu_c;
          if (!(psi0 >= 0.5 - kPsiTolerance && psi0 <= 1.0 + kPsiTolerance)) {
            fail("rate_law.mu_txe.mu_c", "Psi = mu_txe.mu_c / mu_txc.mu_c = " +
                                             std::to_string(psi0) + " must lie in [0.5, 1] for ww");
          }
          return RheologyModel::SeparableWillamWarnke(c, e);
        }
        check_keys(rl, path, {"form", "law", "mu_txc"});
        const PowerLaw c = parse_power_law(require(rl, path, "mu_txc"), "rate_law.mu_txc");
        if (kind == EnvelopeKind::dp && !(c.mu_c > 0.0)) {
          fail("rate_law.mu_txc.mu_c", "must be > 0 for dp");
        }
        return RheologyModel::Separable(kind, c);
      }
      case RateLawForm::per_flow_type: {
        check_keys(rl, path, {"form", "laws"});
        const json& laws = require(rl, path, "laws");
        if (!laws.is_array()) fail("rate_law.laws", "must be an array");
        if (laws.size() < 2) fail("rate_law.laws", "needs at least two flow types");
        std::vector<FlowTypeLaw> v;
        for (std::size_t i = 0; i < laws.size(); ++i) {
          const std::string p = "rate_law.laws[" + std::to_string(i) + "]";
          const json& o = laws[i];
          if (!o.is_object()) fail(p, "must be an object {theta, mu_c, A, alpha}");
          check_keys(o, p, {"theta", "mu_c", "A", "alpha"});
          FlowTypeLaw f;
          f.theta = require_number(o, p, "theta");
          if (!(std::abs(f.theta) <= kPiOver6 + 1e-12)) {
            fail(join(p, "theta"), "must be in [-pi/6, pi/6] (radians)");
          }
          json lj = o;
          lj.erase("theta");
          f.law = parse_power_law(lj, p);
          v.push_back(f);
        }
        return RheologyModel::PerFlowType(std::move(v));
      }
      case RateLawForm::lode_dependent_a: {
        check_keys(rl, path, {"form", "alpha", "mu_c", "A"});
        const double alpha = require_number(rl, path, "alpha");
        if (!(alpha > 0.0)) fail("rate_law.alpha", "must be > 0");
        const Envelope mu_c = parse_envelope(require(rl, path, "mu_c"), "rate_law.mu_c", false);
        const json& a = require_object(rl, path, "A");
        check_keys(a, "rate_law.A", {"txc", "shape"});
        const double a_txc = require_number(a, "rate_law.A", "txc");
        if (a_txc < 0.0) fail("rate_law.A.txc", "must be >= 0");
        const Envelope shape =
            parse_envelope(require(a, "rate_law.A", "shape"), "rate_law.A.shape", true);
        if (!(shape.mu_txc() > 0.0)) fail("rate_law.A.shape", "needs mu_txc > 0 (sin_phi > 0)");
        return RheologyModel::LodeDependentA(mu_c, a_txc, shape, alpha);
      }
    }
  } catch (const std::invalid_argument& e) {
    fail(path, e.what());
  }
  fail(path, "unreachable");
}

std::vector<double> number_array(const json& t, const std::string& key, std::size_t max_size) {
  const std::string field = "tensorial." + key;
  const json& v = t[key];
  if (!v.is_array()) fail(field, "must be an array of numbers");
  if (v.size() > max_size) fail(field, "at most " + std::to_string(max_size) + " entries");
  std::vector<double> out;
  for (std::size_t i = 0; i < v.size(); ++i) {
    out.push_back(number(v[i], field + "[" + std::to_string(i) + "]"));
  }
  return out;
}

// The polynomial Lode map (lode_map.hpp): "lode_map_coefficients" [c_0, ...] (required with
// lode_map polynomial), "lode_map_log_i_coefficients" [d_0, ...] (optional, at most as many),
// "lode_map_reference_inertial_number", "lode_map_inertial_number_range" [min, max].
void parse_lode_map_polynomial(const json& t, TensorialOptions* o) {
  const bool any = t.contains("lode_map_coefficients") ||
                   t.contains("lode_map_log_i_coefficients") ||
                   t.contains("lode_map_reference_inertial_number") ||
                   t.contains("lode_map_inertial_number_range");
  if (o->lode_map != LodeMap::polynomial) {
    if (any) fail("tensorial.lode_map", "the lode_map_* coefficients need lode_map polynomial");
    return;
  }
  if (!t.contains("lode_map_coefficients")) {
    fail("tensorial.lode_map_coefficients", "missing (required with lode_map polynomial)");
  }
  LodeAngleMap& m = o->lode_map_polynomial;
  const auto c = number_array(t, "lode_map_coefficients", kMaxLodeMapTerms);
  m.terms = static_cast<int>(c.size());
  for (std::size_t k = 0; k < c.size(); ++k) m.c[k] = c[k];
  if (t.contains("lode_map_log_i_coefficients")) {
    const auto d = number_array(t, "lode_map_log_i_coefficients", c.size());
    for (std::size_t k = 0; k < d.size(); ++k) m.c_log_i[k] = d[k];
  }
  if (t.contains("lode_map_reference_inertial_number")) {
    m.reference_inertial_number =
        require_number(t, "tensorial", "lode_map_reference_inertial_number");
  }
  if (t.contains("lode_map_inertial_number_range")) {
    const json& r = t["lode_map_inertial_number_range"];
    const std::string field = "tensorial.lode_map_inertial_number_range";
    if (!r.is_array() || r.size() != 2) fail(field, "must be [min, max]");
    m.inertial_number_min = number(r[0], field + "[0]");
    if (r[1].is_null()) {
      m.inertial_number_max = std::numeric_limits<double>::infinity();
    } else {
      m.inertial_number_max = number(r[1], field + "[1]");
    }
  }
}

TensorialOptions parse_tensorial(const json& root) {
  TensorialOptions o;
  auto it = root.find("tensorial");
  if (it == root.end()) return o;
  const json& t = *it;
  const std::string path = "tensorial";
  if (!t.is_object()) fail(path, "must be an object");
  check_keys(t, path,
             {"grain_diameter", "grain_density", "regularisation", "reference_rate", "lode_map",
              "lode_map_kappa", "lode_map_coefficients", "lode_map_log_i_coefficients",
              "lode_map_reference_inertial_number", "lode_map_inertial_number_range",
              "max_inertial_number", "tension_cutoff"});
  auto num = [&](const char* key, double* dst) {
    if (t.contains(key)) *dst = require_number(t, path, key);
  };
  num("grain_diameter", &o.grain_diameter);
  num("grain_density", &o.grain_density);
  num("reference_rate", &o.reference_rate);
  num("lode_map_kappa", &o.lode_map_kappa);
  num("max_inertial_number", &o.max_inertial_number);
  if (t.contains("regularisation")) {
    try {
      o.regularisation = regularisation_from_string(require_string(t, path, "regularisation"));
    } catch (const std::invalid_argument& e) {
      fail("tensorial.regularisation", e.what());
    }
  }
  if (t.contains("lode_map")) {
    try {
      o.lode_map = lode_map_from_string(require_string(t, path, "lode_map"));
    } catch (const std::invalid_argument& e) {
      fail("tensorial.lode_map", e.what());
    }
  }
  parse_lode_map_polynomial(t, &o);
  if (t.contains("tension_cutoff")) {
    if (!t["tension_cutoff"].is_boolean())
      fail("tensorial.tension_cutoff", "must be true or false");
    o.tension_cutoff = t["tension_cutoff"].get<bool>();
  }
  std::string err;
  if (!o.IsValid(&err)) {
    const auto colon = err.find(':');
    fail("tensorial." + err.substr(0, colon), err.substr(colon + 2));
  }
  return o;
}

// Keys that a schema version introduced are errors in a file that declares an older one (an
// older file is otherwise a valid file of every later version): 2 added the polynomial Lode map,
// 3 the separable form's "law" and "parameter_covariance".
void check_version_keys(const json& root, int version) {
  auto needs = [](const std::string& field, int v) {
    fail(field, "needs schema_version " + std::to_string(v) + " or later");
  };
  if (version < 2 && root.contains("tensorial") && root["tensorial"].is_object()) {
    const json& t = root["tensorial"];
    for (const char* key :
         {"lode_map_coefficients", "lode_map_log_i_coefficients",
          "lode_map_reference_inertial_number", "lode_map_inertial_number_range"}) {
      if (t.contains(key)) needs(std::string("tensorial.") + key, 2);
    }
    if (t.contains("lode_map") && t["lode_map"] == "polynomial") needs("tensorial.lode_map", 2);
  }
  if (version < 3) {
    if (root.contains("rate_law") && root["rate_law"].is_object() &&
        root["rate_law"].contains("law")) {
      needs("rate_law.law", 3);
    }
    if (root.contains("parameter_covariance")) needs("parameter_covariance", 3);
  }
}

}  // namespace

MaterialModel parse_model_json(std::string_view text) {
  json root;
  try {
    root = json::parse(text.begin(), text.end());
  } catch (const json::parse_error& e) {
    fail("", "JSON syntax error: " + io::WithoutLibraryTag(e.what()));
  } catch (const json::exception& e) {  // e.g. a number too large for a double
    fail("", "invalid JSON: " + io::WithoutLibraryTag(e.what()));
  }
  if (!root.is_object()) fail("", "the model file must be a JSON object");
  check_keys(root, "",
             {"schema", "schema_version", "conventions", "code_version", "name", "units",
              "envelope", "rate_law", "tensorial", "parameter_covariance", "provenance"});
  if (require_string(root, "", "schema") != kModelSchemaName) {
    fail("schema", "must be \"" + std::string(kModelSchemaName) + "\"");
  }
  const json& ver = require(root, "", "schema_version");
  if (!ver.is_number_integer()) fail("schema_version", "must be an integer");
  const int version = ver.get<int>();
  if (version < 1 || version > kModelSchemaVersion) {
    fail("schema_version", "unsupported version " + std::to_string(version) +
                               " (this build reads 1 to " + std::to_string(kModelSchemaVersion) +
                               ")");
  }
  check_version_keys(root, version);
  require_string(root, "", "conventions");
  MaterialModel model(parse_rheology(root));
  model.tensorial = parse_tensorial(root);
  if (root.contains("name")) model.name = require_string(root, "", "name");
  const json& units = require_object(root, "", "units");
  model.units.clear();
  for (auto it = units.begin(); it != units.end(); ++it) {
    if (!it.value().is_string()) fail("units." + it.key(), "must be a string");
    model.units.emplace_back(it.key(), it.value().get<std::string>());
  }
  if (root.contains("provenance")) {
    if (!root["provenance"].is_object()) fail("provenance", "must be an object");
    model.provenance_json = root["provenance"].dump();
  }
  if (root.contains("parameter_covariance")) {
    const std::string path = "parameter_covariance";
    const json& c = require_object(root, "", path);
    check_keys(c, path, {"parameters", "matrix"});
    const json& names = require(c, path, "parameters");
    if (!names.is_array()) fail(join(path, "parameters"), "must be an array of names");
    for (const auto& n : names) {
      if (!n.is_string()) fail(join(path, "parameters"), "must be an array of names");
      model.covariance.parameters.push_back(n.get<std::string>());
    }
    const json& mat = require(c, path, "matrix");
    const std::size_t n = model.covariance.parameters.size();
    if (!mat.is_array() || mat.size() != n)
      fail(join(path, "matrix"), "must be n rows of n numbers");
    for (std::size_t i = 0; i < n; ++i) {
      if (!mat[i].is_array() || mat[i].size() != n) {
        fail(join(path, "matrix"), "must be n rows of n numbers");
      }
      for (std::size_t k = 0; k < n; ++k) {
        model.covariance.matrix.push_back(
            number(mat[i][k], join(path, "matrix[" + std::to_string(i) + "]")));
      }
    }
    std::string err;
    if (!model.covariance.IsValid(&err)) fail(path, err);
    if (model.rheology.form() != RateLawForm::separable ||
        model.covariance.parameters != SeparableParameterNames(model.rheology)) {
      fail(join(path, "parameters"),
           "must name the separable model's parameters in order (see uncertainty.hpp)");
    }
  }
  return model;
}

MaterialModel load_model_file(const std::string& path) {
  std::string text;
  try {
    text = io::ReadFile(path, io::kMaxModelFileBytes, "model file");
  } catch (const io::FileError& e) {
    fail("", e.what());
  }
  try {
    return parse_model_json(text);
  } catch (const ModelFileError& e) {
    // "FILE: field: reason", the error style of every reader (docs/reliability.md).
    throw ModelFileError("", path + ": " + e.what());
  }
}

std::string to_json(const MaterialModel& model, std::string_view provenance_json) {
  json j = json::object();
  j["schema"] = std::string(kModelSchemaName);
  j["schema_version"] = kModelSchemaVersion;
  j["conventions"] = std::string(lode::conventions());
  j["code_version"] = std::string(lode::version());
  if (!model.name.empty()) j["name"] = model.name;
  json units = json::object();
  for (const auto& [k, v] : model.units) units[k] = v;
  j["units"] = units;
  const RheologyModel& r = model.rheology;
  json rl = json::object();
  rl["form"] = std::string(to_string(r.form()));
  switch (r.form()) {
    case RateLawForm::separable:
      j["envelope"] = std::string(to_string(r.envelope_kind()));
      rl["law"] = std::string(to_string(r.rate_law_kind()));
      if (r.rate_law_kind() == RateLawKind::jop) {
        rl["mu_txc"] = law_to_json(r.txc_jop());
        if (r.envelope_kind() == EnvelopeKind::ww) rl["mu_txe"] = law_to_json(r.txe_jop());
      } else {
        rl["mu_txc"] = law_to_json(r.txc_law());
        if (r.envelope_kind() == EnvelopeKind::ww) rl["mu_txe"] = law_to_json(r.txe_law());
      }
      break;
    case RateLawForm::per_flow_type: {
      json laws = json::array();
      for (const auto& f : r.flow_type_laws()) {
        json o = law_to_json(f.law);
        o["theta"] = f.theta;
        laws.push_back(o);
      }
      rl["laws"] = laws;
      break;
    }
    case RateLawForm::lode_dependent_a:
      rl["alpha"] = r.alpha();
      rl["mu_c"] = envelope_to_json(r.mu_c_envelope());
      rl["A"] = json{{"txc", r.a_txc()}, {"shape", envelope_to_json(r.a_shape())}};
      break;
  }
  j["rate_law"] = rl;
  const TensorialOptions& o = model.tensorial;
  j["tensorial"] = json{{"grain_diameter", o.grain_diameter},
                        {"grain_density", o.grain_density},
                        {"regularisation", std::string(to_string(o.regularisation))},
                        {"reference_rate", o.reference_rate},
                        {"lode_map", std::string(to_string(o.lode_map))},
                        {"lode_map_kappa", o.lode_map_kappa},
                        {"max_inertial_number", o.max_inertial_number},
                        {"tension_cutoff", o.tension_cutoff}};
  if (o.lode_map == LodeMap::polynomial) {
    const LodeAngleMap& m = o.lode_map_polynomial;
    json c = json::array(), d = json::array();
    for (int k = 0; k < m.terms; ++k) {
      c.push_back(m.c[k]);
      d.push_back(m.c_log_i[k]);
    }
    j["tensorial"]["lode_map_coefficients"] = c;
    j["tensorial"]["lode_map_log_i_coefficients"] = d;
    j["tensorial"]["lode_map_reference_inertial_number"] = m.reference_inertial_number;
    j["tensorial"]["lode_map_inertial_number_range"] = json::array(
        {m.inertial_number_min,
         std::isfinite(m.inertial_number_max) ? json(m.inertial_number_max) : json(nullptr)});
  }
  if (!model.covariance.empty()) {
    const auto& c = model.covariance;
    const std::size_t n = c.parameters.size();
    json rows = json::array();
    for (std::size_t i = 0; i < n; ++i) {
      rows.push_back(
          std::vector<double>(c.matrix.begin() + static_cast<std::ptrdiff_t>(i * n),
                              c.matrix.begin() + static_cast<std::ptrdiff_t>((i + 1) * n)));
    }
    j["parameter_covariance"] = json{{"parameters", c.parameters}, {"matrix", rows}};
  }
  const std::string_view prov =
      provenance_json.empty() ? std::string_view(model.provenance_json) : provenance_json;
  if (!prov.empty()) {
    json p;
    try {
      p = json::parse(prov.begin(), prov.end());
    } catch (const json::parse_error& e) {
      fail("provenance", std::string("JSON syntax error: ") + e.what());
    }
    if (!p.is_object()) fail("provenance", "must be an object");
    j["provenance"] = p;
  }
  return j.dump(2) + "\n";
}

TensorialLaw make_tensorial_law(const MaterialModel& model) {
  return TensorialLaw(model.rheology, model.tensorial);
}

}  // namespace lode::constitutive
