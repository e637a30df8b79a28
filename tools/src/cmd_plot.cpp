// `lode plot`: the five figures of the source study from a dataset (and optionally a model
// file), drawn by tools/plot.py with Debian's matplotlib (issue 7, docs/figures.md).
#include <cstdio>
#include <memory>
#include <string>

#include "command.hpp"
#include "figures_cli.hpp"

namespace {

using lode::tools::FigureJobOptions;

void Setup(CLI::App& parent) {
  auto opts = std::make_shared<FigureJobOptions>();
  auto out_dir = std::make_shared<std::string>();
  auto protocol = std::make_shared<std::string>("paper");
  auto model_mu_s = std::make_shared<double>(-1.0);
  auto* cmd = parent.add_subcommand(
      "plot",
      "Draw the source study's figures from a dataset: per mu_s envelope_polar, mu_of_I, "
      "mu_of_theta; over all mu_s psi_of_I and codirectionality (docs/figures.md)");
  lode::tools::AddFigureCliOptions(cmd, opts, protocol, model_mu_s);
  cmd->add_option("--out-dir", *out_dir, "Folder for the figures (created)")->required();
  cmd->add_option("--format", opts->format, "png, svg or pdf")->default_val("png");
  cmd->callback([opts, out_dir, protocol, model_mu_s]() {
    lode::tools::FinishFigureCliOptions(*opts, *protocol, *model_mu_s);
    const auto job = lode::tools::PrepareFigures(*opts);
    for (const auto& g : job.groups) {
      if (!g.fit_error.empty())
        std::fprintf(stderr, "plot: mu_s = %s: no fit (%s); drawing the data only\n",
                     lode::tools::ShortNumber(g.mu_s).c_str(), g.fit_error.c_str());
    }
    for (const auto& f : lode::calibration::figures::DrawFigures(job, *opts, *out_dir))
      std::printf("%s\n", f.c_str());
  });
}

}  // namespace

LODE_REGISTER_COMMAND(Setup, 80);
