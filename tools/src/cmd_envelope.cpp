// `lode envelope`: mu(theta) of one stress-envelope model at fixed I, fitted by the source's
// protocol (MC/MN/LD through phi from mu_TXC; WW from mu_TXC and Psi; DP = mu_TXC), as CSV
// `theta_deg,mu` on stdout (docs/reference/envelopes.md §0, §2.2).
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <vector>

#include "cli_grammar.hpp"
#include "command.hpp"
#include "lode/constitutive/envelope.hpp"
#include "number_list.hpp"

namespace lode::tools {
namespace {

namespace lc = lode::constitutive;

struct EnvelopeArgs {
  std::string envelope;
  double mu_txc = 0.0;
  double psi = std::nan("");
  std::string theta_list;
};

std::vector<double> ParseDegrees(const std::string& list) {
  return ParseNumberList(
      "--theta-deg", list, " (expected e.g. -30,0,30)", true,
      [](const std::string& item, double v) {
        if (v < -30.0 || v > 30.0) {
          throw UsageError("--theta-deg: " + item + " is outside [-30, 30] degrees");
        }
      });
}

void Run(const EnvelopeArgs& a) {
  lc::EnvelopeKind kind;
  try {
    kind = lc::EnvelopeKindFromString(a.envelope);
  } catch (const std::invalid_argument& e) {
    throw UsageError(std::string("--envelope: ") + e.what());
  }
  if (kind == lc::EnvelopeKind::kWw && std::isnan(a.psi)) {
    throw UsageError("--psi is required for --envelope ww");
  }
  const std::vector<double> thetas = ParseDegrees(a.theta_list);
  lc::Envelope env = lc::Envelope::DruckerPrager(1.0);
  try {
    env = lc::Envelope::FromMuTxc(kind, a.mu_txc, a.psi);
  } catch (const std::invalid_argument& e) {
    throw UsageError(e.what());
  }
  std::printf("theta_deg,mu\n");
  for (double t : thetas) std::printf("%.10g,%.12g\n", t, env.Mu(t * lc::kPi / 180.0));
}

void Setup(CLI::App& parent) {
  auto args = std::make_shared<EnvelopeArgs>();
  CLI::App* cmd = parent.add_subcommand(
      "envelope",
      "Print mu(theta) of one stress-envelope model as CSV theta_deg,mu (theta = -30 is TXC, "
      "+30 TXE; MC/MN/LD fitted through phi from mu_TXC, WW from mu_TXC and Psi)");
  auto* envelope =
      cmd->add_option("--envelope", args->envelope, "Envelope model: dp, mc, ww, mn or ld")
          ->required();
  AddDeprecatedAlias(cmd, envelope, "--model");
  cmd->add_option("--mu-txc", args->mu_txc, "Stress ratio at triaxial compression, mu_TXC")
      ->required();
  cmd->add_option("--psi", args->psi,
                  "Strength ratio Psi = mu_TXE/mu_TXC (required for ww, in [0.5, 2); ignored by "
                  "the other models, which predict it)");
  cmd->add_option("--theta-deg", args->theta_list,
                  "Comma-separated Lode angles in degrees within [-30, 30] (use "
                  "--theta-deg=-30,0,30 for a leading minus sign)")
      ->required();
  cmd->callback([args]() { Run(*args); });
}

}  // namespace

LODE_REGISTER_COMMAND(Setup, 20);

}  // namespace lode::tools
