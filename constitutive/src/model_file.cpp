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

using Json = nlohmann::ordered_json;

namespace {

// Rounding allowed on a Willam-Warnke Psi(0) at a bound of [1/2, 1] (see the ww case): a fit
// that holds Psi(0) at 1 writes mu_txe.mu_c = 1 * mu_txc.mu_c, read back to ~1e-16.
constexpr double kPsiTolerance = 1e-9;

[[noreturn]] void Fail(const std::string& field, const std::string& reason) {
  throw ModelFileError(field, reason);
}

std::string Join(const std::string& path, const std::string& key) {
  return path.empty() ? key : path + "." + key;
}

void CheckKeys(const Json& obj, const std::string& path, std::set<std::string> allowed) {
  for (auto it = obj.begin(); it != obj.end(); ++it) {
    if (!allowed.count(it.key())) Fail(Join(path, it.key()), "unknown field");
  }
}

const Json& Require(const Json& obj, const std::string& path, const std::string& key) {
  auto it = obj.find(key);
  if (it == obj.end()) Fail(Join(path, key), "missing (required)");
  return *it;
}

const Json& RequireObject(const Json& obj, const std::string& path, const std::string& key) {
  const Json& v = Require(obj, path, key);
  if (!v.is_object()) Fail(Join(path, key), "must be an object");
  return v;
}

double Number(const Json& v, const std::string& field) {
  if (!v.is_number()) Fail(field, "must be a number");
  const double d = v.get<double>();
  if (!std::isfinite(d)) Fail(field, "must be finite");
  return d;
}

double RequireNumber(const Json& obj, const std::string& path, const std::string& key) {
  return Number(Require(obj, path, key), Join(path, key));
}

std::string RequireString(const Json& obj, const std::string& path, const std::string& key) {
  const Json& v = Require(obj, path, key);
  if (!v.is_string()) Fail(Join(path, key), "must be a string");
  return v.get<std::string>();
}

PowerLaw ParsePowerLaw(const Json& obj, const std::string& path) {
  if (!obj.is_object()) Fail(path, "must be an object {mu_c, A, alpha}");
  CheckKeys(obj, path, {"mu_c", "A", "alpha"});
  PowerLaw law;
  law.mu_c = RequireNumber(obj, path, "mu_c");
  law.a = RequireNumber(obj, path, "A");
  law.alpha = RequireNumber(obj, path, "alpha");
  if (law.mu_c < 0.0) Fail(Join(path, "mu_c"), "must be >= 0");
  if (law.a < 0.0) Fail(Join(path, "A"), "must be >= 0");
  if (!(law.alpha > 0.0)) Fail(Join(path, "alpha"), "must be > 0");
  return law;
}

JopLaw ParseJopLaw(const Json& obj, const std::string& path) {
  if (!obj.is_object()) Fail(path, "must be an object {mu_1, mu_2, I_0}");
  CheckKeys(obj, path, {"mu_1", "mu_2", "I_0"});
  JopLaw law;
  law.mu_1 = RequireNumber(obj, path, "mu_1");
  law.mu_2 = RequireNumber(obj, path, "mu_2");
  law.i_0 = RequireNumber(obj, path, "I_0");
  if (law.mu_1 < 0.0) Fail(Join(path, "mu_1"), "must be >= 0");
  if (!(law.mu_2 >= law.mu_1)) Fail(Join(path, "mu_2"), "must be >= mu_1");
  if (!(law.i_0 > 0.0)) Fail(Join(path, "I_0"), "must be > 0");
  return law;
}

EnvelopeKind ParseKind(const Json& obj, const std::string& path, const std::string& key) {
  const std::string name = RequireString(obj, path, key);
  try {
    return EnvelopeKindFromString(name);
  } catch (const std::invalid_argument& e) {
    Fail(Join(path, key), e.what());
  }
}

// ENVELOPE = {"kind", "mu_txc" | "sin_phi", "psi" (ww)}; dp shapes may omit mu_txc.
Envelope ParseEnvelope(const Json& obj, const std::string& path, bool shape) {
  if (!obj.is_object()) Fail(path, "must be an object {kind, mu_txc, ...}");
  const EnvelopeKind kind = ParseKind(obj, path, "kind");
  try {
    switch (kind) {
      case EnvelopeKind::kDp: {
        CheckKeys(obj, path, {"kind", "mu_txc"});
        if (shape && !obj.contains("mu_txc")) return Envelope::DruckerPrager(1.0);
        return Envelope::DruckerPrager(RequireNumber(obj, path, "mu_txc"));
      }
      case EnvelopeKind::kWw: {
        CheckKeys(obj, path, {"kind", "mu_txc", "psi"});
        const double m =
            shape && !obj.contains("mu_txc") ? 1.0 : RequireNumber(obj, path, "mu_txc");
        const double psi = RequireNumber(obj, path, "psi");
        // Granular range (docs/conventions.md §4): refused outside it, never clamped.
        if (!(psi >= 0.5 && psi <= 1.0)) Fail(Join(path, "psi"), "must be in [0.5, 1]");
        if (!(m > 0.0)) Fail(Join(path, "mu_txc"), "must be > 0");
        return Envelope::WillamWarnke(m, psi);
      }
      default: {
        CheckKeys(obj, path, {"kind", "mu_txc", "sin_phi"});
        if (obj.contains("mu_txc") == obj.contains("sin_phi")) {
          Fail(Join(path, "mu_txc"), "give exactly one of mu_txc and sin_phi");
        }
        if (obj.contains("sin_phi")) {
          const double s = RequireNumber(obj, path, "sin_phi");
          if (!(s >= 0.0 && s < 1.0)) Fail(Join(path, "sin_phi"), "must be in [0, 1)");
          if (kind == EnvelopeKind::kMc) return Envelope::MohrCoulomb(s);
          if (kind == EnvelopeKind::kMn) return Envelope::MatsuokaNakai(s);
          return Envelope::LadeDuncan(s);
        }
        const double m = RequireNumber(obj, path, "mu_txc");
        if (!(m >= 0.0 && m < kSqrt3)) Fail(Join(path, "mu_txc"), "must be in [0, sqrt(3))");
        return Envelope::FromMuTxc(kind, m);
      }
    }
  } catch (const std::invalid_argument& e) {
    Fail(path, e.what());
  }
  return Envelope::DruckerPrager(1.0);
}

Json EnvelopeToJson(const Envelope& e) {
  Json j;
  j["kind"] = std::string(ToString(e.Kind()));
  switch (e.Kind()) {
    case EnvelopeKind::kDp:
      j["mu_txc"] = e.MuTxc();
      break;
    case EnvelopeKind::kWw:
      j["mu_txc"] = e.MuTxc();
      j["psi"] = e.Psi();
      break;
    default:
      j["sin_phi"] = e.SinPhi();
      break;  // exact round trip of the natural parameter
  }
  return j;
}

Json LawToJson(const PowerLaw& l) {
  return Json{{"mu_c", l.mu_c}, {"A", l.a}, {"alpha", l.alpha}};
}

Json LawToJson(const JopLaw& l) {
  return Json{{"mu_1", l.mu_1}, {"mu_2", l.mu_2}, {"I_0", l.i_0}};
}

RheologyModel ParseRheology(const Json& root) {
  const Json& rl = RequireObject(root, "", "rate_law");
  const std::string path = "rate_law";
  const std::string form_name = RequireString(rl, path, "form");
  RateLawForm form;
  try {
    form = RateLawFormFromString(form_name);
  } catch (const std::invalid_argument& e) {
    Fail("rate_law.form", e.what());
  }
  const bool has_env = root.contains("envelope");
  if (form != RateLawForm::kSeparable && has_env) {
    Fail("envelope", "only used with rate_law.form separable (remove it)");
  }
  try {
    switch (form) {
      case RateLawForm::kSeparable: {
        const EnvelopeKind kind = ParseKind(root, "", "envelope");
        // "law" (schema version 3): power (the default, older files) or jop.
        RateLawKind law_kind = RateLawKind::kPower;
        if (rl.contains("law")) {
          try {
            law_kind = RateLawKindFromString(RequireString(rl, path, "law"));
          } catch (const std::invalid_argument& e) {
            Fail("rate_law.law", e.what());
          }
        }
        if (law_kind == RateLawKind::kJop) {
          if (kind == EnvelopeKind::kWw) {
            CheckKeys(rl, path, {"form", "law", "mu_txc", "mu_txe"});
            const JopLaw c = ParseJopLaw(Require(rl, path, "mu_txc"), "rate_law.mu_txc");
            const JopLaw e = ParseJopLaw(Require(rl, path, "mu_txe"), "rate_law.mu_txe");
            if (!(c.mu_1 > 0.0)) Fail("rate_law.mu_txc.mu_1", "must be > 0 for ww");
            // Psi(0) = mu_1 ratio, in [1/2, 1] as for the power law below.
            const double psi0 = e.mu_1 / c.mu_1;
            if (!(psi0 >= 0.5 - kPsiTolerance && psi0 <= 1.0 + kPsiTolerance)) {
              Fail("rate_law.mu_txe.mu_1",
                   "Psi = mu_txe.mu_1 / mu_txc.mu_1 = " + std::to_string(psi0) +
                       " must lie in [0.5, 1] for ww");
            }
            return RheologyModel::SeparableWillamWarnkeJop(c, e);
          }
          CheckKeys(rl, path, {"form", "law", "mu_txc"});
          const JopLaw c = ParseJopLaw(Require(rl, path, "mu_txc"), "rate_law.mu_txc");
          if (kind == EnvelopeKind::kDp && !(c.mu_1 > 0.0)) {
            Fail("rate_law.mu_txc.mu_1", "must be > 0 for dp");
          }
          return RheologyModel::SeparableJop(kind, c);
        }
        if (kind == EnvelopeKind::kWw) {
          CheckKeys(rl, path, {"form", "law", "mu_txc", "mu_txe"});
          const PowerLaw c = ParsePowerLaw(Require(rl, path, "mu_txc"), "rate_law.mu_txc");
          const PowerLaw e = ParsePowerLaw(Require(rl, path, "mu_txe"), "rate_law.mu_txe");
          if (!(c.mu_c > 0.0)) Fail("rate_law.mu_txc.mu_c", "must be > 0 for ww");
          // Psi(0) = mu_TXE(0)/mu_TXC(0) must lie in the Willam-Warnke range [1/2, 1] (lode fit
          // keeps it there, docs/calibration.md); at I > 0 the law clamps Psi(I) to that range
          // (rate_law.hpp).
          const double psi0 = e.mu_c / c.mu_c;
          if (!(psi0 >= 0.5 - kPsiTolerance && psi0 <= 1.0 + kPsiTolerance)) {
            Fail("rate_law.mu_txe.mu_c", "Psi = mu_txe.mu_c / mu_txc.mu_c = " +
                                             std::to_string(psi0) + " must lie in [0.5, 1] for ww");
          }
          return RheologyModel::SeparableWillamWarnke(c, e);
        }
        CheckKeys(rl, path, {"form", "law", "mu_txc"});
        const PowerLaw c = ParsePowerLaw(Require(rl, path, "mu_txc"), "rate_law.mu_txc");
        if (kind == EnvelopeKind::kDp && !(c.mu_c > 0.0)) {
          Fail("rate_law.mu_txc.mu_c", "must be > 0 for dp");
        }
        return RheologyModel::Separable(kind, c);
      }
      case RateLawForm::kPerFlowType: {
        CheckKeys(rl, path, {"form", "laws"});
        const Json& laws = Require(rl, path, "laws");
        if (!laws.is_array()) Fail("rate_law.laws", "must be an array");
        if (laws.size() < 2) Fail("rate_law.laws", "needs at least two flow types");
        std::vector<FlowTypeLaw> v;
        for (std::size_t i = 0; i < laws.size(); ++i) {
          const std::string p = "rate_law.laws[" + std::to_string(i) + "]";
          const Json& o = laws[i];
          if (!o.is_object()) Fail(p, "must be an object {theta, mu_c, A, alpha}");
          CheckKeys(o, p, {"theta", "mu_c", "A", "alpha"});
          FlowTypeLaw f;
          f.theta = RequireNumber(o, p, "theta");
          if (!(std::abs(f.theta) <= kPiOver6 + 1e-12)) {
            Fail(Join(p, "theta"), "must be in [-pi/6, pi/6] (radians)");
          }
          Json lj = o;
          lj.erase("theta");
          f.law = ParsePowerLaw(lj, p);
          v.push_back(f);
        }
        return RheologyModel::PerFlowType(std::move(v));
      }
      case RateLawForm::kLodeDependentA: {
        CheckKeys(rl, path, {"form", "alpha", "mu_c", "A"});
        const double alpha = RequireNumber(rl, path, "alpha");
        if (!(alpha > 0.0)) Fail("rate_law.alpha", "must be > 0");
        const Envelope mu_c = ParseEnvelope(Require(rl, path, "mu_c"), "rate_law.mu_c", false);
        const Json& a = RequireObject(rl, path, "A");
        CheckKeys(a, "rate_law.A", {"txc", "shape"});
        const double a_txc = RequireNumber(a, "rate_law.A", "txc");
        if (a_txc < 0.0) Fail("rate_law.A.txc", "must be >= 0");
        const Envelope shape =
            ParseEnvelope(Require(a, "rate_law.A", "shape"), "rate_law.A.shape", true);
        if (!(shape.MuTxc() > 0.0)) Fail("rate_law.A.shape", "needs mu_txc > 0 (sin_phi > 0)");
        return RheologyModel::LodeDependentA(mu_c, a_txc, shape, alpha);
      }
    }
  } catch (const std::invalid_argument& e) {
    Fail(path, e.what());
  }
  Fail(path, "unreachable");
}

std::vector<double> NumberArray(const Json& t, const std::string& key, std::size_t max_size) {
  const std::string field = "tensorial." + key;
  const Json& v = t[key];
  if (!v.is_array()) Fail(field, "must be an array of numbers");
  if (v.size() > max_size) Fail(field, "at most " + std::to_string(max_size) + " entries");
  std::vector<double> out;
  for (std::size_t i = 0; i < v.size(); ++i) {
    out.push_back(Number(v[i], field + "[" + std::to_string(i) + "]"));
  }
  return out;
}

// The polynomial Lode map (lode_map.hpp): "lode_map_coefficients" [c_0, ...] (required with
// lode_map polynomial), "lode_map_log_i_coefficients" [d_0, ...] (optional, at most as many),
// "lode_map_reference_inertial_number", "lode_map_inertial_number_range" [min, max].
void ParseLodeMapPolynomial(const Json& t, TensorialOptions* o) {
  const bool any = t.contains("lode_map_coefficients") ||
                   t.contains("lode_map_log_i_coefficients") ||
                   t.contains("lode_map_reference_inertial_number") ||
                   t.contains("lode_map_inertial_number_range");
  if (o->lode_map != LodeMap::kPolynomial) {
    if (any) Fail("tensorial.lode_map", "the lode_map_* coefficients need lode_map polynomial");
    return;
  }
  if (!t.contains("lode_map_coefficients")) {
    Fail("tensorial.lode_map_coefficients", "missing (required with lode_map polynomial)");
  }
  LodeAngleMap& m = o->lode_map_polynomial;
  const auto c = NumberArray(t, "lode_map_coefficients", kMaxLodeMapTerms);
  m.terms = static_cast<int>(c.size());
  for (std::size_t k = 0; k < c.size(); ++k) m.c[k] = c[k];
  if (t.contains("lode_map_log_i_coefficients")) {
    const auto d = NumberArray(t, "lode_map_log_i_coefficients", c.size());
    for (std::size_t k = 0; k < d.size(); ++k) m.c_log_i[k] = d[k];
  }
  if (t.contains("lode_map_reference_inertial_number")) {
    m.reference_inertial_number =
        RequireNumber(t, "tensorial", "lode_map_reference_inertial_number");
  }
  if (t.contains("lode_map_inertial_number_range")) {
    const Json& r = t["lode_map_inertial_number_range"];
    const std::string field = "tensorial.lode_map_inertial_number_range";
    if (!r.is_array() || r.size() != 2) Fail(field, "must be [min, max]");
    m.inertial_number_min = Number(r[0], field + "[0]");
    if (r[1].is_null()) {
      m.inertial_number_max = std::numeric_limits<double>::infinity();
    } else {
      m.inertial_number_max = Number(r[1], field + "[1]");
    }
  }
}

TensorialOptions ParseTensorial(const Json& root) {
  TensorialOptions o;
  auto it = root.find("tensorial");
  if (it == root.end()) return o;
  const Json& t = *it;
  const std::string path = "tensorial";
  if (!t.is_object()) Fail(path, "must be an object");
  CheckKeys(t, path,
            {"grain_diameter", "grain_density", "regularisation", "reference_rate", "lode_map",
             "lode_map_kappa", "lode_map_coefficients", "lode_map_log_i_coefficients",
             "lode_map_reference_inertial_number", "lode_map_inertial_number_range",
             "max_inertial_number", "tension_cutoff"});
  auto num = [&](const char* key, double* dst) {
    if (t.contains(key)) *dst = RequireNumber(t, path, key);
  };
  num("grain_diameter", &o.grain_diameter);
  num("grain_density", &o.grain_density);
  num("reference_rate", &o.reference_rate);
  num("lode_map_kappa", &o.lode_map_kappa);
  num("max_inertial_number", &o.max_inertial_number);
  if (t.contains("regularisation")) {
    try {
      o.regularisation = RegularisationFromString(RequireString(t, path, "regularisation"));
    } catch (const std::invalid_argument& e) {
      Fail("tensorial.regularisation", e.what());
    }
  }
  if (t.contains("lode_map")) {
    try {
      o.lode_map = LodeMapFromString(RequireString(t, path, "lode_map"));
    } catch (const std::invalid_argument& e) {
      Fail("tensorial.lode_map", e.what());
    }
  }
  ParseLodeMapPolynomial(t, &o);
  if (t.contains("tension_cutoff")) {
    if (!t["tension_cutoff"].is_boolean())
      Fail("tensorial.tension_cutoff", "must be true or false");
    o.tension_cutoff = t["tension_cutoff"].get<bool>();
  }
  std::string err;
  if (!o.IsValid(&err)) {
    const auto colon = err.find(':');
    Fail("tensorial." + err.substr(0, colon), err.substr(colon + 2));
  }
  return o;
}

// Keys that a schema version introduced are errors in a file that declares an older one (an
// older file is otherwise a valid file of every later version): 2 added the polynomial Lode map,
// 3 the separable form's "law" and "parameter_covariance".
void CheckVersionKeys(const Json& root, int version) {
  auto needs = [](const std::string& field, int v) {
    Fail(field, "needs schema_version " + std::to_string(v) + " or later");
  };
  if (version < 2 && root.contains("tensorial") && root["tensorial"].is_object()) {
    const Json& t = root["tensorial"];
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

MaterialModel ParseModelJson(std::string_view text) {
  Json root;
  try {
    root = Json::parse(text.begin(), text.end());
  } catch (const Json::parse_error& e) {
    Fail("", "JSON syntax error: " + io::WithoutLibraryTag(e.what()));
  } catch (const Json::exception& e) {  // e.g. a number too large for a double
    Fail("", "invalid JSON: " + io::WithoutLibraryTag(e.what()));
  }
  if (!root.is_object()) Fail("", "the model file must be a JSON object");
  CheckKeys(root, "",
            {"schema", "schema_version", "conventions", "code_version", "name", "units", "envelope",
             "rate_law", "tensorial", "parameter_covariance", "provenance"});
  if (RequireString(root, "", "schema") != kModelSchemaName) {
    Fail("schema", "must be \"" + std::string(kModelSchemaName) + "\"");
  }
  const Json& ver = Require(root, "", "schema_version");
  if (!ver.is_number_integer()) Fail("schema_version", "must be an integer");
  const int version = ver.get<int>();
  if (version < 1 || version > kModelSchemaVersion) {
    Fail("schema_version", "unsupported version " + std::to_string(version) +
                               " (this build reads 1 to " + std::to_string(kModelSchemaVersion) +
                               ")");
  }
  CheckVersionKeys(root, version);
  RequireString(root, "", "conventions");
  MaterialModel model(ParseRheology(root));
  model.tensorial = ParseTensorial(root);
  if (root.contains("name")) model.name = RequireString(root, "", "name");
  const Json& units = RequireObject(root, "", "units");
  model.units.clear();
  for (auto it = units.begin(); it != units.end(); ++it) {
    if (!it.value().is_string()) Fail("units." + it.key(), "must be a string");
    model.units.emplace_back(it.key(), it.value().get<std::string>());
  }
  if (root.contains("provenance")) {
    if (!root["provenance"].is_object()) Fail("provenance", "must be an object");
    model.provenance_json = root["provenance"].dump();
  }
  if (root.contains("parameter_covariance")) {
    const std::string path = "parameter_covariance";
    const Json& c = RequireObject(root, "", path);
    CheckKeys(c, path, {"parameters", "matrix"});
    const Json& names = Require(c, path, "parameters");
    if (!names.is_array()) Fail(Join(path, "parameters"), "must be an array of names");
    for (const auto& n : names) {
      if (!n.is_string()) Fail(Join(path, "parameters"), "must be an array of names");
      model.covariance.parameters.push_back(n.get<std::string>());
    }
    const Json& mat = Require(c, path, "matrix");
    const std::size_t n = model.covariance.parameters.size();
    if (!mat.is_array() || mat.size() != n)
      Fail(Join(path, "matrix"), "must be n rows of n numbers");
    for (std::size_t i = 0; i < n; ++i) {
      if (!mat[i].is_array() || mat[i].size() != n) {
        Fail(Join(path, "matrix"), "must be n rows of n numbers");
      }
      for (std::size_t k = 0; k < n; ++k) {
        model.covariance.matrix.push_back(
            Number(mat[i][k], Join(path, "matrix[" + std::to_string(i) + "]")));
      }
    }
    std::string err;
    if (!model.covariance.IsValid(&err)) Fail(path, err);
    if (model.rheology.Form() != RateLawForm::kSeparable ||
        model.covariance.parameters != SeparableParameterNames(model.rheology)) {
      Fail(Join(path, "parameters"),
           "must name the separable model's parameters in order (see uncertainty.hpp)");
    }
  }
  return model;
}

MaterialModel LoadModelFile(const std::string& path) {
  std::string text;
  try {
    text = io::ReadFile(path, io::kMaxModelFileBytes, "model file");
  } catch (const io::FileError& e) {
    Fail("", e.what());
  }
  try {
    return ParseModelJson(text);
  } catch (const ModelFileError& e) {
    // "FILE: field: reason", the error style of every reader (docs/reliability.md).
    throw ModelFileError("", path + ": " + e.what());
  }
}

std::string ToJson(const MaterialModel& model, std::string_view provenance_json) {
  Json j = Json::object();
  j["schema"] = std::string(kModelSchemaName);
  j["schema_version"] = kModelSchemaVersion;
  j["conventions"] = std::string(lode::Conventions());
  j["code_version"] = std::string(lode::Version());
  if (!model.name.empty()) j["name"] = model.name;
  Json units = Json::object();
  for (const auto& [k, v] : model.units) units[k] = v;
  j["units"] = units;
  const RheologyModel& r = model.rheology;
  Json rl = Json::object();
  rl["form"] = std::string(ToString(r.Form()));
  switch (r.Form()) {
    case RateLawForm::kSeparable:
      j["envelope"] = std::string(ToString(r.GetEnvelopeKind()));
      rl["law"] = std::string(ToString(r.GetRateLawKind()));
      if (r.GetRateLawKind() == RateLawKind::kJop) {
        rl["mu_txc"] = LawToJson(r.TxcJop());
        if (r.GetEnvelopeKind() == EnvelopeKind::kWw) rl["mu_txe"] = LawToJson(r.TxeJop());
      } else {
        rl["mu_txc"] = LawToJson(r.TxcLaw());
        if (r.GetEnvelopeKind() == EnvelopeKind::kWw) rl["mu_txe"] = LawToJson(r.TxeLaw());
      }
      break;
    case RateLawForm::kPerFlowType: {
      Json laws = Json::array();
      for (const auto& f : r.FlowTypeLaws()) {
        Json o = LawToJson(f.law);
        o["theta"] = f.theta;
        laws.push_back(o);
      }
      rl["laws"] = laws;
      break;
    }
    case RateLawForm::kLodeDependentA:
      rl["alpha"] = r.Alpha();
      rl["mu_c"] = EnvelopeToJson(r.MuCEnvelope());
      rl["A"] = Json{{"txc", r.ATxc()}, {"shape", EnvelopeToJson(r.AShape())}};
      break;
  }
  j["rate_law"] = rl;
  const TensorialOptions& o = model.tensorial;
  j["tensorial"] = Json{{"grain_diameter", o.grain_diameter},
                        {"grain_density", o.grain_density},
                        {"regularisation", std::string(ToString(o.regularisation))},
                        {"reference_rate", o.reference_rate},
                        {"lode_map", std::string(ToString(o.lode_map))},
                        {"lode_map_kappa", o.lode_map_kappa},
                        {"max_inertial_number", o.max_inertial_number},
                        {"tension_cutoff", o.tension_cutoff}};
  if (o.lode_map == LodeMap::kPolynomial) {
    const LodeAngleMap& m = o.lode_map_polynomial;
    Json c = Json::array(), d = Json::array();
    for (int k = 0; k < m.terms; ++k) {
      c.push_back(m.c[k]);
      d.push_back(m.c_log_i[k]);
    }
    j["tensorial"]["lode_map_coefficients"] = c;
    j["tensorial"]["lode_map_log_i_coefficients"] = d;
    j["tensorial"]["lode_map_reference_inertial_number"] = m.reference_inertial_number;
    j["tensorial"]["lode_map_inertial_number_range"] = Json::array(
        {m.inertial_number_min,
         std::isfinite(m.inertial_number_max) ? Json(m.inertial_number_max) : Json(nullptr)});
  }
  if (!model.covariance.Empty()) {
    const auto& c = model.covariance;
    const std::size_t n = c.parameters.size();
    Json rows = Json::array();
    for (std::size_t i = 0; i < n; ++i) {
      rows.push_back(
          std::vector<double>(c.matrix.begin() + static_cast<std::ptrdiff_t>(i * n),
                              c.matrix.begin() + static_cast<std::ptrdiff_t>((i + 1) * n)));
    }
    j["parameter_covariance"] = Json{{"parameters", c.parameters}, {"matrix", rows}};
  }
  const std::string_view prov =
      provenance_json.empty() ? std::string_view(model.provenance_json) : provenance_json;
  if (!prov.empty()) {
    Json p;
    try {
      p = Json::parse(prov.begin(), prov.end());
    } catch (const Json::parse_error& e) {
      Fail("provenance", std::string("JSON syntax error: ") + e.what());
    }
    if (!p.is_object()) Fail("provenance", "must be an object");
    j["provenance"] = p;
  }
  return j.dump(2) + "\n";
}

TensorialLaw MakeTensorialLaw(const MaterialModel& model) {
  return TensorialLaw(model.rheology, model.tensorial);
}

}  // namespace lode::constitutive
