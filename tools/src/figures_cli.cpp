#include "figures_cli.hpp"

#include <filesystem>
#include <nlohmann/json.hpp>

#include "cli_grammar.hpp"
#include "command.hpp"
#include "lode/constitutive/file_io.hpp"
#include "lode/constitutive/version.hpp"

namespace lode::tools {

bool FigureJobOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error != nullptr) *error = m;
    return false;
  };
  if (data_path.empty()) return fail("--data is required");
  if (format != "png" && format != "svg" && format != "pdf")
    return fail("--format must be png, svg or pdf, got '" + format + "'");
  if (model_mu_s && !(*model_mu_s >= 0)) return fail("--model-mu-s must be >= 0");
  return figures.IsValid(error);
}

FigureJob PrepareFigures(const FigureJobOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw UsageError(error);
  FigureJob job;
  job.dataset = calibration::LoadDataset(options.data_path);
  if (job.dataset.rows.empty())
    throw std::runtime_error(options.data_path + ": no successful rows to plot");
  calibration::FitOptions fit_options;
  fit_options.cost_evaluations = 0;  // figures and tables show no timings
  job.groups = AnalyseDataset(job.dataset, fit_options, true);

  std::string fidelity = job.dataset.sidecar ? job.dataset.sidecar->fidelity : "";
  if (fidelity.empty() && !job.dataset.rows.empty()) fidelity = job.dataset.rows.front().fidelity;
  job.note = "data: " + std::filesystem::path(options.data_path).filename().string() + " (" +
             std::to_string(job.dataset.rows.size()) + " runs, fidelity " + fidelity + ") · lode " +
             std::string(lode::version());

  if (!options.model_path.empty()) {
    auto model = constitutive::load_model_file(options.model_path);
    std::optional<double> mu_s = options.model_mu_s;
    if (!mu_s && !model.provenance_json.empty()) {
      const auto prov = nlohmann::json::parse(model.provenance_json, nullptr, false);
      if (prov.is_object() && prov.contains("mu_s") && prov["mu_s"].is_number())
        mu_s = prov["mu_s"].get<double>();
    }
    if (!mu_s) {
      if (job.groups.size() != 1)
        throw UsageError("the model file " + options.model_path +
                         " does not say its mu_s (provenance.mu_s) and the data has " +
                         std::to_string(job.groups.size()) + " values: pass --model-mu-s");
      mu_s = job.groups.front().mu_s;
    }
    bool found = false;
    for (const auto& g : job.groups) found = found || g.mu_s == *mu_s;
    if (!found)
      throw UsageError("the model's mu_s = " + ShortNumber(*mu_s) + " is not in " +
                       options.data_path);
    std::string label = "model file";
    if (model.rheology.form() == constitutive::RateLawForm::separable)
      label += " (" + std::string(constitutive::to_string(model.rheology.envelope_kind())) + ")";
    job.overlay = std::make_unique<ModelOverlay>(ModelOverlay{std::move(model), label, *mu_s});
  }
  return job;
}

std::vector<std::string> DrawFigures(const FigureJob& job, const FigureJobOptions& options,
                                     const std::string& out_dir) {
  namespace fs = std::filesystem;
  io::OutputFolder folder(out_dir);
  std::string why;
  if (!PlotterAvailable(options.plotter, &why)) throw std::runtime_error(why);
  const auto figures = BuildFigures(job.groups, job.overlay.get(), options.figures, job.note);
  const std::string spec = (fs::path(out_dir) / "figures_spec.json").string();
  RunPlotter(figures, out_dir, options.format, spec, options.plotter);
  std::vector<std::string> files;
  for (const auto& f : figures)
    files.push_back((fs::path(out_dir) / (f.name + "." + options.format)).string());
  folder.Keep();
  return files;
}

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
    opts.figures.protocol = calibration::fit_protocol_from_string(protocol);
  } catch (const std::invalid_argument& e) {
    throw UsageError(std::string("--protocol: ") + e.what());
  }
  if (model_mu_s >= 0) opts.model_mu_s = model_mu_s;
}

}  // namespace lode::tools
