// `lode report`: the reproduction report (Markdown) with the figures, the fit tables, the
// conventions and the dataset's provenance (issue 7 item 2, docs/figures.md).
#include <cstdio>
#include <memory>
#include <string>

#include "cli_grammar.hpp"
#include "command.hpp"
#include "figures_cli.hpp"
#include "lode/calibration/figures/report_folder.hpp"

namespace {

using lode::tools::FigureJobOptions;

void Setup(CLI::App& parent) {
  auto opts = std::make_shared<FigureJobOptions>();
  auto out_dir = std::make_shared<std::string>();
  auto protocol = std::make_shared<std::string>("paper");
  auto model_mu_s = std::make_shared<double>(-1.0);
  auto no_figures = std::make_shared<bool>(false);
  auto* cmd = parent.add_subcommand(
      "report",
      "Write a Markdown report (REPORT_DIR/README.md, figures in REPORT_DIR/figures/): fit "
      "tables, Psi(I), the five figures, conventions and the dataset's provenance");
  lode::tools::AddFigureCliOptions(cmd, opts, protocol, model_mu_s);
  auto* out_dir_option =
      cmd->add_option("--out-dir", *out_dir, "Report folder (created)")->required();
  lode::tools::AddDeprecatedAlias(cmd, out_dir_option, "--out");
  cmd->add_flag("--no-figures", *no_figures, "Tables only (no matplotlib needed)");
  cmd->callback([opts, out_dir, protocol, model_mu_s, no_figures]() {
    lode::tools::FinishFigureCliOptions(*opts, *protocol, *model_mu_s);
    const auto job = lode::tools::PrepareFigures(*opts);
    lode::calibration::figures::ReportFolderOptions report;
    report.command = lode::tools::Invocation();
    report.draw_figures = !*no_figures;
    const auto path = lode::calibration::figures::WriteReportFolder(job, *opts, *out_dir, report);
    std::printf("%s\n", path.c_str());
  });
}

}  // namespace

LODE_REGISTER_COMMAND(Setup, 85);
