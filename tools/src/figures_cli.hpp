#pragma once
// The flags `lode plot` and `lode report` share. What they run, loading the dataset and the
// model file, fitting each μ_s and drawing the figures, is the library's
// lode/calibration/figures/figure_job.hpp.

#include <memory>
#include <string>

#include <CLI/CLI.hpp>

#include "lode/calibration/figures/figure_job.hpp"
#include "lode/calibration/figures/labels.hpp"

namespace lode::tools {

using calibration::figures::FigureJob;
using calibration::figures::FigureJobOptions;
using calibration::figures::ShortNumber;

// CLI options shared by `lode plot` and `lode report` (--data, --model-file, --model-mu-s,
// --protocol, --python); FinishFigureCliOptions applies the parsed strings (UsageError if bad).
void AddFigureCliOptions(CLI::App* cmd, const std::shared_ptr<FigureJobOptions>& opts,
                         const std::shared_ptr<std::string>& protocol,
                         const std::shared_ptr<double>& model_mu_s);
void FinishFigureCliOptions(FigureJobOptions& opts, const std::string& protocol, double model_mu_s);

// calibration::figures::PrepareFigures with its option errors reported as UsageError.
FigureJob PrepareFigures(const FigureJobOptions& options);

}  // namespace lode::tools
