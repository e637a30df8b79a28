#include "figures_cli.hpp"

#include "cli_grammar.hpp"
#include "command.hpp"

namespace lode::tools {

void AddFigureCliOptions(CLI::App* cmd, const std::shared_ptr<FigureJobOptions>& opts,
                         const std::shared_ptr<std::string>& protocol,
                         const std::shared_ptr<double>& model_mu_s) {
  cmd->add_option("--data", opts->data_path, "Dataset CSV (sidecar: same stem, .json)")
      ->required()
      ->check(InputFile());
  auto* model_file =
      cmd->add_option(
             "--model-file", opts->model_path,
             "Model file (lode fit) to overlay as a dotted line on mu_of_I and mu_of_theta")
          ->check(InputFile());
  AddDeprecatedAlias(cmd, model_file, "--model");
  cmd->add_option("--model-mu-s", *model_mu_s,
                  "mu_s the model file belongs to (default: its provenance.mu_s, or the data's "
                  "only mu_s)");
  cmd->add_option("--protocol", *protocol,
                  "Per-I envelope fits drawn in mu_of_theta: paper (through mu_TXC, WW also "
                  "Psi) or least-squares")
      ->default_val("paper");
  cmd->add_option("--python", opts->plotter.python,
                  "Python interpreter with matplotlib (default: Debian's /usr/bin/python3)")
      ->default_val("/usr/bin/python3");
}

void FinishFigureCliOptions(FigureJobOptions& opts, const std::string& protocol,
                            double model_mu_s) {
  try {
    opts.figures.protocol = calibration::FitProtocolFromString(protocol);
  } catch (const std::invalid_argument& e) {
    throw UsageError(std::string("--protocol: ") + e.what());
  }
  if (model_mu_s >= 0) opts.model_mu_s = model_mu_s;
}

FigureJob PrepareFigures(const FigureJobOptions& options) {
  try {
    return calibration::figures::PrepareFigures(options);
  } catch (const calibration::figures::FigureOptionsError& e) {
    throw UsageError(e.what());
  }
}

}  // namespace lode::tools
