#pragma once
// The Markdown reproduction report of `lode report` (issue 7 item 2): figures, fit tables
// (parameters ± standard errors, RMS per model and I, Ψ(I)), conventions and the dataset's
// provenance. The fit tables sit between kTablesBegin and kTablesEnd so that a golden test can
// compare them (tests/tools/test_report.cpp).

#include <string>
#include <string_view>
#include <vector>

#include "figures_cli.hpp"

namespace lode::tools {

inline constexpr std::string_view kTablesBegin = "<!-- lode-report-tables:begin -->";
inline constexpr std::string_view kTablesEnd = "<!-- lode-report-tables:end -->";

struct ReportInputs {
  const FigureJob* job = nullptr;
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

}  // namespace lode::tools
