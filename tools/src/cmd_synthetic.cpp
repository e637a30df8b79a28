// `lode synthetic-dataset`: a dataset whose μ(I, θ) is known exactly, built by the calibration
// library's synthetic row maker, for developing and testing `lode fit`, `lode plot` and
// `lode report` before DEM data exist. Every row has fidelity "synthetic", so it is never
// mistaken for DEM data; the sidecar records this command.
//
// The material (made up, chosen only to exercise every figure): per μ_s a separable
// Willam–Warnke rheology, μ_TXC(I) = 0.42 + 0.5 μ_s + 0.9 I^0.6 and
// μ_TXE(I) = 0.33 + 0.3 μ_s + 0.9 I^0.6, so Ψ(I) rises towards 1 with I; and a
// non-codirectionality θ_D − θ_σ = δ(I) cos 3θ_D with δ = 1° + 20° I^0.5 (zero at TXC and TXE
// by symmetry). Simple-shear rows have θ_D = 0 and θ_σ = −δ(I).
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "cli_grammar.hpp"
#include "command.hpp"
#include "lode/calibration/dataset.hpp"
#include "lode/calibration/synthetic.hpp"
#include "lode/constitutive/file_io.hpp"
#include "lode/constitutive/model_file.hpp"

namespace {

using lode::tools::AddDeprecatedAlias;
using lode::tools::UsageError;
namespace cal = lode::calibration;
namespace con = lode::constitutive;

struct SyntheticOptions {
  std::string out;
  std::string model_out;
  std::vector<double> mu_s{0.3};
  std::vector<double> inertial_numbers{0.003, 0.01, 0.03, 0.1};
  std::vector<double> lode_angles_deg{-30, -15, 0, 15, 30};
  double relative_mu_stderr = 0.005;
  bool noise = false;
  std::uint64_t seed = 1;
};

con::RheologyModel MaterialOf(double mu_s) {
  return con::RheologyModel::SeparableWillamWarnke(con::PowerLaw{0.42 + 0.5 * mu_s, 0.9, 0.6},
                                                   con::PowerLaw{0.33 + 0.3 * mu_s, 0.9, 0.6});
}

double DeltaDeg(double inertial_number) {
  return 1.0 + 20.0 * std::sqrt(inertial_number);
}

// Counter-based normal deviates (SplitMix64 + Box–Muller): row k's noise does not depend on
// the libstdc++ distribution implementation or on the order rows are made in.
std::uint64_t Mix(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}
double Normal(std::uint64_t key) {
  const double u1 = (static_cast<double>(Mix(2 * key + 1) >> 11) + 0.5) / 9007199254740992.0;
  const double u2 = (static_cast<double>(Mix(2 * key + 2) >> 11) + 0.5) / 9007199254740992.0;
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
}

void Run(const SyntheticOptions& o) {
  if (o.out.empty()) throw UsageError("synthetic-dataset: --out is required");
  for (double m : o.mu_s)
    if (!(m >= 0)) throw UsageError("--mu-s values must be >= 0");
  for (double i : o.inertial_numbers)
    if (!(i > 0)) throw UsageError("--inertial-number must be > 0");
  for (double t : o.lode_angles_deg)
    if (!(std::abs(t) <= 30)) throw UsageError("--theta-deg must lie in [-30, 30] deg");
  if (!(o.relative_mu_stderr > 0)) throw UsageError("--relative-stderr must be > 0");
  constexpr double kPressure = 1e-4;
  std::vector<cal::DatasetRow> rows;
  std::uint64_t counter = 0;
  for (double mu_s : o.mu_s) {
    const auto material = MaterialOf(mu_s);
    for (double inertial : o.inertial_numbers) {
      auto add = [&](double theta_d, double theta_s, bool simple_shear) {
        const std::uint64_t key = Mix(o.seed * 1000003ull + counter++);
        const double mu_true = material.Mu(inertial, theta_s * std::numbers::pi / 180.0);
        const double se = o.relative_mu_stderr * mu_true;
        const double mu = o.noise ? mu_true + se * Normal(key) : mu_true;
        auto row = cal::MakeSyntheticRow(mu, se, theta_s, kPressure, inertial, theta_d,
                                         simple_shear, mu_s, key);
        row.seed = static_cast<std::int64_t>(o.seed);
        rows.push_back(std::move(row));
      };
      const double delta = DeltaDeg(inertial);
      for (double t : o.lode_angles_deg)
        add(t, t - delta * std::cos(3.0 * t * std::numbers::pi / 180.0), false);
      add(0.0, -delta, true);
    }
  }
  cal::WriteDatasetCsv(o.out, rows);
  cal::DatasetSidecar sidecar;
  sidecar.fidelity = "synthetic";
  sidecar.fidelity_knobs_json = "{}";
  std::ostringstream config;
  config
      << "{\"generator\": \"lode synthetic-dataset\", \"material\": \"separable WW, mu_TXC = "
         "0.42 + 0.5 mu_s + 0.9 I^0.6, mu_TXE = 0.33 + 0.3 mu_s + 0.9 I^0.6\", "
         "\"non_codirectionality\": \"theta_D - theta_sigma = (1 + 20 I^0.5) deg cos 3 theta_D\", "
         "\"noise\": "
      << (o.noise ? "true" : "false") << ", \"seed\": " << o.seed << "}";
  sidecar.config_json = config.str();
  sidecar.command = lode::tools::Invocation();
  sidecar.columns = cal::DatasetColumns(rows);
  sidecar.FillMachineInfo();
  cal::WriteDatasetSidecar(cal::SidecarPath(o.out), sidecar);
  std::fprintf(stderr, "synthetic-dataset: %zu rows -> %s\n", rows.size(), o.out.c_str());
  if (!o.model_out.empty()) {
    con::MaterialModel model(MaterialOf(o.mu_s.front()));
    model.name =
        "synthetic material (lode synthetic-dataset), mu_s = " + std::to_string(o.mu_s.front());
    std::ostringstream prov;
    prov << "{\"synthetic\": true, \"mu_s\": " << o.mu_s.front() << ", \"command\": \""
         << lode::tools::Invocation() << "\"}";
    lode::io::WriteFileAtomic(o.model_out, con::ToJson(model, prov.str()) + '\n');
  }
}

void Setup(CLI::App& parent) {
  auto o = std::make_shared<SyntheticOptions>();
  auto* cmd = parent.add_subcommand(
      "synthetic-dataset",
      "Write a dataset with an exactly known mu(I, theta) (fidelity \"synthetic\", never DEM "
      "data) for testing fit, plot and report");
  cmd->add_option("--out", o->out, "Dataset CSV to write (sidecar: <out>.json)")->required();
  cmd->add_option("--model-out", o->model_out,
                  "Also write the generating rheology of the first mu_s as a model file");
  cmd->add_option("--mu-s", o->mu_s, "Sliding friction values")->delimiter(',')->default_str("0.3");
  CLI::Option* inertial =
      cmd->add_option("--inertial-number", o->inertial_numbers, "Target I values (a list)")
          ->delimiter(',')
          ->default_str("0.003,0.01,0.03,0.1");
  AddDeprecatedAlias(cmd, inertial, "--inertial-numbers");
  CLI::Option* theta = cmd->add_option("--theta-deg", o->lode_angles_deg,
                                       "theta_D of the irrotational flows (deg, a list)")
                           ->delimiter(',')
                           ->default_str("-30,-15,0,15,30");
  AddDeprecatedAlias(cmd, theta, "--lode-angles");
  cmd->add_option("--relative-stderr", o->relative_mu_stderr, "mu_stderr / mu")->default_val(0.005);
  cmd->add_flag("--noise", o->noise, "Add Gaussian noise N(0, mu_stderr) to mu (seeded)");
  cmd->add_option("--seed", o->seed, "Noise seed")->default_val(1);
  cmd->callback([o]() { Run(*o); });
}

}  // namespace

LODE_REGISTER_COMMAND(Setup, 95);
