// `lode eval`: evaluate a model file's tensorial law at one (D, P): stress, I, Lode angles,
// mu and optionally the consistent tangent, as JSON on stdout (envelopes.md §7).
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "cli_grammar.hpp"
#include "command.hpp"
#include "lode/constitutive/model_file.hpp"
#include "lode/constitutive/tensorial.hpp"
#include "lode/constitutive/uncertainty.hpp"
#include "lode/constitutive/version.hpp"
#include "number_list.hpp"

namespace lode::tools {
namespace {

namespace lc = lode::constitutive;

struct EvalArgs {
  std::string model_path;
  std::string strain_rate;        // Dxx,Dyy,Dzz,Dxy,Dxz,Dyz
  std::string velocity_gradient;  // 9 components row-major (D or a velocity gradient L)
  double pressure = std::nan("");
  bool tangent = false;
  bool uncertainty = false;
};

std::vector<double> ParseNumbers(const std::string& flag, const std::string& list,
                                 std::size_t expected) {
  const std::vector<double> out = ParseNumberList(flag, list);
  if (out.size() != expected) {
    throw UsageError(flag + ": expected " + std::to_string(expected) +
                     " comma-separated numbers, got " + std::to_string(out.size()));
  }
  return out;
}

void Run(const EvalArgs& a) {
  if (a.strain_rate.empty() == a.velocity_gradient.empty()) {
    throw UsageError(
        "give exactly one of --strain-rate (6 components) and --velocity-gradient (9 components)");
  }
  lc::Mat3 rate;
  if (!a.strain_rate.empty()) {
    const auto v = ParseNumbers("--strain-rate", a.strain_rate, 6);
    rate << v[0], v[3], v[4], v[3], v[1], v[5], v[4], v[5], v[2];
  } else {
    const auto v = ParseNumbers("--velocity-gradient", a.velocity_gradient, 9);
    rate << v[0], v[1], v[2], v[3], v[4], v[5], v[6], v[7], v[8];
  }
  if (!rate.allFinite())
    throw UsageError("--strain-rate/--velocity-gradient: components must be finite");
  if (!std::isfinite(a.pressure)) throw UsageError("--pressure: must be a finite number");
  if (a.pressure < 0.0) throw UsageError("--pressure: must be >= 0 (compression positive)");

  const lc::MaterialModel model = lc::LoadModelFile(a.model_path);  // ModelFileError: exit 1
  const lc::TensorialLaw law = lc::MakeTensorialLaw(model);
  lc::Tangent9 tangent;
  lc::Mat3 dt_dp;
  const lc::PointResult r = law.Evaluate(rate, a.pressure, a.tangent ? &tangent : nullptr, &dt_dp);
  if (lc::IsError(r.status)) {
    throw std::runtime_error("evaluation failed: status " + std::string(lc::ToString(r.status)));
  }
  auto flat = [](const lc::Mat3& m) {
    std::vector<double> v;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) v.push_back(m(i, j));
    return v;
  };
  const double deg = 180.0 / lc::kPi;
  nlohmann::ordered_json j;
  j["command"] = Invocation();
  j["version"] = std::string(lode::Version());
  j["conventions"] = std::string(lode::Conventions());
  j["model_file"] = a.model_path;
  j["strain_rate_tensor"] = flat(0.5 * (rate + rate.transpose()));
  j["pressure"] = a.pressure;
  j["status"] = std::string(lc::ToString(r.status));
  j["stress"] = flat(r.stress);
  j["inertial_number"] = r.inertial_number;
  j["strain_rate_magnitude"] = r.shear_rate;  // ε̇_S = sqrt(J2(dev D)), docs/conventions.md
  j["lode_angle_rate"] = r.lode_angle_rate;
  j["lode_angle_rate_deg"] = r.lode_angle_rate * deg;
  j["lode_angle_stress"] = r.lode_angle_stress;
  j["lode_angle_stress_deg"] = r.lode_angle_stress * deg;
  j["mu"] = r.mu;
  if (a.uncertainty) {
    if (model.covariance.Empty()) {
      throw std::runtime_error(a.model_path +
                               ": no parameter_covariance in the model file (lode fit writes it); "
                               "--uncertainty needs it");
    }
    // 1σ of μ(I, θ_σ) from the parameter covariance (delta method, uncertainty.hpp).
    const auto u =
        lc::MuUncertainty(model.rheology, model.covariance, r.inertial_number, r.lode_angle_stress);
    j["mu_rate_law"] = u.mu;
    j["mu_stddev"] = u.stddev;
    j["mu_stddev_method"] =
        "delta method: linear propagation of the model file's parameter_covariance through "
        "mu(I, theta_sigma) of the rate law";
  }
  j["dstress_dpressure"] = flat(dt_dp);
  if (a.tangent) {
    j["tangent_layout"] = "9x9 row-major: entry [9*(3i+j) + 3k+l] = dT_ij/dD_kl of T(sym D)";
    j["tangent"] = std::vector<double>(tangent.data(), tangent.data() + 81);
    const lc::Mandel6 mandel = lc::TangentToMandel(tangent);  // row-major
    j["tangent_mandel_layout"] =
        "6x6 row-major Mandel (xx, yy, zz, sqrt2 xy, sqrt2 xz, sqrt2 yz): dT/dD as FEM codes use "
        "it";
    j["tangent_mandel"] = std::vector<double>(mandel.data(), mandel.data() + 36);
  }
  // The keys of the previous release, for one release (docs/cli.md "Deprecated spellings").
  j["model"] = a.model_path;
  j["strain_rate"] = j["strain_rate_tensor"];
  j["shear_rate"] = r.shear_rate;
  j["deprecated_keys"] = {{"model", "model_file"},
                          {"strain_rate", "strain_rate_tensor"},
                          {"shear_rate", "strain_rate_magnitude"}};
  std::printf("%s\n", j.dump(2).c_str());
}

void Setup(CLI::App& parent) {
  auto args = std::make_shared<EvalArgs>();
  CLI::App* cmd = parent.add_subcommand(
      "eval",
      "Evaluate a model file's tensorial law T(D, P) at one point; JSON on stdout with stress "
      "(9, row-major, tension positive), inertial_number, Lode angles, mu and the tangent");
  auto* model_file =
      cmd->add_option("--model-file", args->model_path, "Model file (JSON, schema lode.model)")
          ->required()
          ->check(InputFile());
  AddDeprecatedAlias(cmd, model_file, "--model");
  cmd->add_option("--strain-rate", args->strain_rate,
                  "Strain rate D (extension positive) as Dxx,Dyy,Dzz,Dxy,Dxz,Dyz (tensor "
                  "components, not engineering shear)");
  auto* velocity_gradient = cmd->add_option(
      "--velocity-gradient", args->velocity_gradient,
      "Alternative: 9 components L11,L12,L13,L21,...,L33 row-major of a velocity gradient L "
      "(or of D); only its symmetric part D = sym L is used");
  AddDeprecatedAlias(cmd, velocity_gradient, "--rate");
  cmd->add_option("--pressure", args->pressure, "Pressure P >= 0 (compression positive)")
      ->required();
  cmd->add_flag("--tangent", args->tangent,
                "Also print the consistent tangent dT/dD (81 numbers, and as a 6x6 Mandel matrix)");
  cmd->add_flag("--uncertainty", args->uncertainty,
                "Also print mu_stddev, the 1-sigma of mu(I, theta_sigma) from the model file's "
                "parameter covariance (delta method)");
  cmd->callback([args]() { Run(*args); });
}

}  // namespace

LODE_REGISTER_COMMAND(Setup, 21);

}  // namespace lode::tools
