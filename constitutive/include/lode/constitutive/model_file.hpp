#pragma once
// Versioned JSON model file: written by the calibrator, loaded by FEM/MPM (docs/conventions.md §6).
//
// API summary (namespace lode::constitutive):
//   struct MaterialModel {name, rheology, tensorial, units, provenance_json}
//   MaterialModel ParseModelJson(std::string_view text)       throws ModelFileError
//   MaterialModel LoadModelFile(const std::string& path)       throws ModelFileError
//   std::string   ToJson(const MaterialModel&, std::string_view provenance_json = {})
//   TensorialLaw  MakeTensorialLaw(const MaterialModel&)
//   class ModelFileError : std::runtime_error — what() is "<field>: <reason>" where <field> is
//     the dotted JSON path of the offending field (e.g. "rate_law.mu_txc.alpha: must be > 0",
//     "rate_law.laws[2].theta: must be in [-pi/6, pi/6]"); Field() returns the path alone
//     ("" for whole-file problems: unreadable file, JSON syntax error with byte offset).
//
// Schema "lode.model", schema_version 3 (1 and 2 are read too; angles in radians; unknown keys
// are errors so that typos are caught, and so are keys newer than the file's version):
//   {
//     "schema": "lode.model", "schema_version": 3 (or 2, 1),  required
//     "conventions": "<text>",                                 required (lode::conventions())
//     "code_version": "<text>",                                optional (written: lode::version())
//     "name": "<text>",                                        optional
//     "units": {"<quantity>": "<text>", ...},                  required, strings only
//     "envelope": "dp"|"mc"|"ww"|"mn"|"ld",                   required iff form is separable
//     "rate_law": one of
//       {"form": "separable", "law": "power"|"jop", "mu_txc": LAW, "mu_txe": LAW}
//                                                    mu_txe only (and required) for ww,
//                                                    with Psi(0) = mu_txe(0)/mu_txc(0) in
//                                                    [1/2, 1] (1e-9 rounding); "law"
//                                                    (version 3) optional (default power),
//                                                    written always
//       {"form": "per_flow_type", "laws": [{"theta": t, "mu_c": .., "A": .., "alpha": ..}, ...]}
//       {"form": "lode_dependent_A", "alpha": a,
//        "mu_c": ENVELOPE, "A": {"txc": A_txc, "shape": ENVELOPE}}
//       where LAW = {"mu_c": .., "A": .., "alpha": ..} (power: mu_c + A I^alpha) or
//       {"mu_1": .., "mu_2": .., "I_0": ..} (jop: mu_1 + (mu_2 - mu_1)/(1 + I_0/I)), and
//       ENVELOPE = {"kind": k, "mu_txc": m} (+ "psi" for ww; "sin_phi" may replace "mu_txc"
//       for mc/mn/ld; a dp shape may omit "mu_txc").
//     "tensorial": {"grain_diameter", "grain_density", "regularisation", "reference_rate",
//                   "lode_map", "lode_map_kappa", "max_inertial_number", "tension_cutoff",
//                   with "lode_map": "polynomial" (version 2): "lode_map_coefficients"
//                   [c_0, ..] (required, 1-3 entries), "lode_map_log_i_coefficients" [d_0, ..],
//                   "lode_map_reference_inertial_number", "lode_map_inertial_number_range"
//                   [min, max or null] (LodeAngleMap, lode_map.hpp)}
//                   optional, every key optional (defaults of TensorialOptions)
//     "parameter_covariance": {"parameters": [names], "matrix": [[..], ..]}
//                   optional (version 3), the covariance of the separable model's parameters
//                   in the order of uncertainty.hpp (lode fit writes it)
//     "provenance": { ... }                                    optional, any JSON object
//   }
// nlohmann-json is used inside the library only; no JSON type appears in this header.

#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "lode/constitutive/rate_law.hpp"
#include "lode/constitutive/tensorial.hpp"
#include "lode/constitutive/uncertainty.hpp"

namespace lode::constitutive {

inline constexpr std::string_view kModelSchemaName = "lode.model";
// Written: 3. Read: 1, 2 and 3; each version adds keys and an older file is a valid file of
// every later version. 2 added the polynomial Lode map (tensorial.lode_map_*), 3 the separable
// form's "law" ("power" | "jop"; absent: power) and "parameter_covariance".
inline constexpr int kModelSchemaVersion = 3;

class ModelFileError : public std::runtime_error {
 public:
  ModelFileError(std::string field, const std::string& reason)
      : std::runtime_error(field.empty() ? reason : field + ": " + reason),
        field_(std::move(field)) {}
  const std::string& Field() const { return field_; }

 private:
  std::string field_;
};

struct MaterialModel {
  explicit MaterialModel(RheologyModel r) : rheology(std::move(r)) {}

  std::string name;
  RheologyModel rheology;
  TensorialOptions tensorial;
  // (quantity, description) pairs, written in this order.
  std::vector<std::pair<std::string, std::string>> units = {
      {"length", "mean grain diameter a"},
      {"density", "grain density rho"},
      {"time", "tau = sqrt(m/k), m = rho a^3"},
      {"stress", "k/a"}};
  std::string provenance_json;  // raw JSON text of the "provenance" object; "" if none
  // Covariance of the separable model's parameters (uncertainty.hpp); empty if none.
  ParameterCovariance covariance;
};

MaterialModel ParseModelJson(std::string_view text);
MaterialModel LoadModelFile(const std::string& path);
// provenance_json (a JSON object's text) overrides model.provenance_json when non-empty.
std::string ToJson(const MaterialModel& model, std::string_view provenance_json = {});
TensorialLaw MakeTensorialLaw(const MaterialModel& model);

}  // namespace lode::constitutive
