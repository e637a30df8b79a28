#pragma once
// The Markdown reproduction report of `lode report` (issue 7 item 2): figures, fit tables
// (parameters ± standard errors, RMS per model and I, Ψ(I)), conventions and the dataset's
// provenance. The fit tables sit between kTablesBegin and kTablesEnd so that a golden test can
// compare them (tests/tools/test_report.cpp, tests/calibration/test_report_markdown.cpp).

#include <string>
#include <string_view>
#include <vector>

#include "lode/calibration/dataset.hpp"
#include "lode/calibration/figures/mu_s_groups.hpp"
#include "lode/calibration/figures/study_figures.hpp"

namespace lode::calibration::figures {

inline constexpr std::string_view kTablesBegin = "<!-- lode-report-tables:begin -->";
inline constexpr std::string_view kTablesEnd = "<!-- lode-report-tables:end -->";

struct ReportInputs {
  const Dataset* dataset = nullptr;               // the whole dataset (every μ_s)
  const std::vector<MuSGroup>* groups = nullptr;  // AnalyseDataset of it
  const ModelOverlay* overlay = nullptr;          // the model file's section; null if none
  std::string data_path;
  std::string model_path;  // "" if none
  std::string command;     // the invocation that wrote the report
  // Figure files relative to the report folder (empty when figures were not drawn).
  std::vector<std::string> figure_files;
  std::string figures_missing_reason;  // why there are no figures
};

// The fit tables of every μ_s (deterministic: no timings, paths or dates).
std::string ReportTables(const std::vector<MuSGroup>& groups);

// The whole report (README.md of the report folder).
std::string ReportMarkdown(const ReportInputs& inputs);

}  // namespace lode::calibration::figures
