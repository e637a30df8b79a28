#pragma once
// What `lode plot` and `lode report` share: loading the dataset and an optional model file,
// fitting each μ_s (mu_s_groups.hpp), and drawing the figures (study_figures.hpp) into a folder
// with the renderer tools/plot.py (plotter.hpp). docs/figures.md describes the figures.

#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "lode/calibration/dataset.hpp"
#include "lode/calibration/figures/mu_s_groups.hpp"
#include "lode/calibration/figures/plotter.hpp"
#include "lode/calibration/figures/study_figures.hpp"

namespace lode::calibration::figures {

// A problem with the options themselves (not with a file): the command line reports it as a
// usage error.
struct FigureOptionsError : std::invalid_argument {
  using std::invalid_argument::invalid_argument;
};

struct FigureJobOptions {
  std::string data_path;
  std::string model_path;            // optional
  std::optional<double> model_mu_s;  // which μ_s the model file belongs to
  std::string format = "png";        // png, svg or pdf
  FigureOptions figures;
  PlotterOptions plotter;
  bool IsValid(std::string* error) const;
};

struct FigureJob {
  Dataset dataset;
  std::vector<MuSGroup> groups;
  std::unique_ptr<ModelOverlay> overlay;  // null without a model file
  std::string note;                       // provenance line printed under every figure
};

// Loads the dataset and the model file and fits every μ_s (no timings). The model's μ_s is
// options.model_mu_s, else its provenance.mu_s, else the data's only μ_s. Throws
// FigureOptionsError for bad options (also a model μ_s not in the data) and std::runtime_error
// for unreadable files or a dataset without successful rows.
FigureJob PrepareFigures(const FigureJobOptions& options);

// Draws the figures into out_dir (created; its figures_spec.json is the renderer's input) and
// returns the written file paths. Throws std::runtime_error when the renderer cannot run.
std::vector<std::string> DrawFigures(const FigureJob& job, const FigureJobOptions& options,
                                     const std::string& out_dir);

}  // namespace lode::calibration::figures
