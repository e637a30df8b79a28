#pragma once
// What `lode plot` and `lode report` share: loading the dataset and the model file, fitting each
// μ_s, and drawing the figures into a folder (issue 7).

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "lode/calibration/figures/labels.hpp"
#include "lode/calibration/figures/mu_s_groups.hpp"
#include "lode/calibration/figures/plotter.hpp"
#include "lode/calibration/figures/study_figures.hpp"

namespace lode::tools {

// The analysis lives in lode::calibration::figures.
using calibration::figures::AnalyseDataset;
using calibration::figures::BuildFigures;
using calibration::figures::FigureOptions;
using calibration::figures::ModelOverlay;
using calibration::figures::MuSGroup;
using calibration::figures::PlotterAvailable;
using calibration::figures::PlotterOptions;
using calibration::figures::RunPlotter;
using calibration::figures::ShortNumber;

struct FigureJobOptions {
  std::string data_path;
  std::string model_path;            // optional
  std::optional<double> model_mu_s;  // which μ_s the model file belongs to
  std::string format = "png";
  FigureOptions figures;
  PlotterOptions plotter;
  bool IsValid(std::string* error) const;
};

struct FigureJob {
  calibration::Dataset dataset;
  std::vector<MuSGroup> groups;
  std::unique_ptr<ModelOverlay> overlay;  // null without --model-file
  std::string note;                       // provenance line printed under every figure
};

// Loads and fits; throws UsageError for bad options, std::runtime_error for bad files.
FigureJob PrepareFigures(const FigureJobOptions& options);

// Draws the figures into out_dir (creates it); returns the written file paths.
std::vector<std::string> DrawFigures(const FigureJob& job, const FigureJobOptions& options,
                                     const std::string& out_dir);

// CLI options shared by `lode plot` and `lode report` (--data, --model-file, --model-mu-s,
// --protocol, --python); FinishFigureCliOptions applies the parsed strings (UsageError if bad).
void AddFigureCliOptions(CLI::App* cmd, const std::shared_ptr<FigureJobOptions>& opts,
                         const std::shared_ptr<std::string>& protocol,
                         const std::shared_ptr<double>& model_mu_s);
void FinishFigureCliOptions(FigureJobOptions& opts, const std::string& protocol, double model_mu_s);

}  // namespace lode::tools
