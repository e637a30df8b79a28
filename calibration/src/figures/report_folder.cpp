#include "lode/calibration/figures/report_folder.hpp"

#include <filesystem>

#include "lode/calibration/figures/report_markdown.hpp"
#include "lode/constitutive/file_io.hpp"

namespace lode::calibration::figures {

std::string WriteReportFolder(const FigureJob& job, const FigureJobOptions& options,
                              const std::string& out_dir, const ReportFolderOptions& report) {
  namespace fs = std::filesystem;
  io::OutputFolder folder(out_dir);
  ReportInputs in;
  in.dataset = &job.dataset;
  in.groups = &job.groups;
  in.overlay = job.overlay.get();
  in.data_path = options.data_path;
  in.model_path = options.model_path;
  in.command = report.command;
  if (!report.draw_figures) {
    in.figures_missing_reason = "the report was written with --no-figures.";
  } else {
    const auto files = DrawFigures(job, options, (fs::path(out_dir) / "figures").string());
    for (const auto& f : files) in.figure_files.push_back(fs::relative(f, out_dir).string());
  }
  const auto path = fs::path(out_dir) / "README.md";
  io::WriteFileAtomic(path.string(), ReportMarkdown(in));
  folder.Keep();
  return path.string();
}

}  // namespace lode::calibration::figures
