#pragma once
// The report folder of `lode report`: REPORT_DIR/README.md (report_markdown.hpp) and the figures
// in REPORT_DIR/figures/ (figure_job.hpp), written so that a failure leaves no folder behind.

#include <string>

#include "lode/calibration/figures/figure_job.hpp"

namespace lode::calibration::figures {

struct ReportFolderOptions {
  std::string command;       // the invocation that writes the report (its first line)
  bool draw_figures = true;  // false: tables only, no matplotlib needed
};

// Writes the report of a prepared job into out_dir (created) and returns the README.md path.
std::string WriteReportFolder(const FigureJob& job, const FigureJobOptions& options,
                              const std::string& out_dir, const ReportFolderOptions& report);

}  // namespace lode::calibration::figures
