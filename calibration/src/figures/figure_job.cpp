#include "lode/calibration/figures/figure_job.hpp"

#include <filesystem>
#include <nlohmann/json.hpp>

#include "lode/calibration/figures/labels.hpp"
#include "lode/constitutive/file_io.hpp"
#include "lode/constitutive/version.hpp"

namespace lode::calibration::figures {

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

namespace {

// The model's μ_s: the option, else the file's provenance.mu_s, else the data's only μ_s.
double OverlayMuS(const FigureJobOptions& options, const constitutive::MaterialModel& model,
                  const std::vector<MuSGroup>& groups) {
  std::optional<double> mu_s = options.model_mu_s;
  if (!mu_s && !model.provenance_json.empty()) {
    const auto prov = nlohmann::json::parse(model.provenance_json, nullptr, false);
    if (prov.is_object() && prov.contains("mu_s") && prov["mu_s"].is_number())
      mu_s = prov["mu_s"].get<double>();
  }
  if (!mu_s) {
    if (groups.size() != 1)
      throw FigureOptionsError("the model file " + options.model_path +
                               " does not say its mu_s (provenance.mu_s) and the data has " +
                               std::to_string(groups.size()) + " values: pass --model-mu-s");
    mu_s = groups.front().mu_s;
  }
  bool found = false;
  for (const auto& g : groups) found = found || g.mu_s == *mu_s;
  if (!found)
    throw FigureOptionsError("the model's mu_s = " + ShortNumber(*mu_s) + " is not in " +
                             options.data_path);
  return *mu_s;
}

}  // namespace

FigureJob PrepareFigures(const FigureJobOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw FigureOptionsError(error);
  FigureJob job;
  job.dataset = LoadDataset(options.data_path);
  if (job.dataset.rows.empty())
    throw std::runtime_error(options.data_path + ": no successful rows to plot");
  FitOptions fit_options;
  fit_options.cost_evaluations = 0;  // figures and tables show no timings
  job.groups = AnalyseDataset(job.dataset, fit_options, true);

  std::string fidelity = job.dataset.sidecar ? job.dataset.sidecar->fidelity : "";
  if (fidelity.empty()) fidelity = job.dataset.rows.front().fidelity;
  job.note = "data: " + std::filesystem::path(options.data_path).filename().string() + " (" +
             std::to_string(job.dataset.rows.size()) + " runs, fidelity " + fidelity + ") · lode " +
             std::string(lode::Version());

  if (!options.model_path.empty()) {
    auto model = constitutive::LoadModelFile(options.model_path);
    const double mu_s = OverlayMuS(options, model, job.groups);
    std::string label = "model file";
    if (model.rheology.Form() == constitutive::RateLawForm::kSeparable)
      label += " (" + std::string(constitutive::ToString(model.rheology.GetEnvelopeKind())) + ")";
    job.overlay = std::make_unique<ModelOverlay>(ModelOverlay{std::move(model), label, mu_s});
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

}  // namespace lode::calibration::figures
