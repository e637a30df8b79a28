// What `lode plot` and `lode report` share (lode/calibration/figures/figure_job.hpp), called as a
// library: which option problems are usage errors, the fits and provenance note per μ_s, how the
// model file's μ_s is chosen, and the drawing into a folder. The command line on top of it is
// tested in tests/tools/test_plot.cpp and test_report.cpp.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "lode/calibration/dataset.hpp"
#include "lode/calibration/figures/figure_job.hpp"
#include "lode/calibration/figures/report_folder.hpp"
#include "lode/calibration/synthetic.hpp"
#include "lode/constitutive/file_io.hpp"
#include "lode/constitutive/model_file.hpp"
#include "lode/constitutive/version.hpp"

namespace lc = lode::calibration;
namespace lf = lode::calibration::figures;
namespace con = lode::constitutive;
namespace fs = std::filesystem;

namespace {

// ctest runs the cases as separate processes at once: the folder carries the process id.
fs::path FreshDir(const std::string& name) {
  const fs::path dir =
      fs::path(LODE_TEST_BINARY_DIR) / ("figure_job_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

double Material(double i, double theta, bool) {
  return (0.3 + 0.6 * std::pow(i, 0.5)) * (1 - 0.1 * (1 + std::sin(3 * theta)));
}

// Two materials (μ_s = 0.1 and 0.3), four I, five θ_D and simple shear, with a sidecar.
std::string WriteTwoMaterials(const fs::path& dir) {
  std::vector<lc::DatasetRow> rows;
  for (double mu_s : {0.3, 0.1}) {
    lc::SyntheticDatasetOptions o;
    o.mu_s = mu_s;
    for (auto& r : lc::MakeSyntheticDataset(o, Material)) rows.push_back(r);
  }
  const std::string csv = (dir / "two.csv").string();
  lc::WriteDatasetCsv(csv, rows);
  lc::DatasetSidecar sidecar;
  sidecar.fidelity = "synthetic";
  sidecar.fidelity_knobs_json = "{}";
  sidecar.config_json = "{}";
  sidecar.command = "test_figure_job";
  sidecar.FillMachineInfo();
  lc::WriteDatasetSidecar(lc::SidecarPath(csv), sidecar);
  return csv;
}

// A separable Willam–Warnke model file; provenance_mu_s < 0 leaves provenance.mu_s out.
std::string WriteModel(const fs::path& dir, double provenance_mu_s) {
  con::MaterialModel model(con::RheologyModel::SeparableWillamWarnke(
      con::PowerLaw{0.3, 0.6, 0.5}, con::PowerLaw{0.25, 0.6, 0.5}));
  const std::string prov = provenance_mu_s < 0
                               ? std::string("{\"synthetic\": true}")
                               : "{\"mu_s\": " + std::to_string(provenance_mu_s) + "}";
  const std::string path = (dir / "model.json").string();
  lode::io::WriteFileAtomic(path, con::ToJson(model, prov) + '\n');
  return path;
}

template <class F>
std::string OptionsErrorOf(F&& f) {
  try {
    f();
  } catch (const lf::FigureOptionsError& e) {
    return e.what();
  }
  return "(no FigureOptionsError)";
}

TEST(FigureJob, BadOptionsAreOptionErrors) {
  lf::FigureJobOptions o;
  EXPECT_EQ(OptionsErrorOf([&] { lf::PrepareFigures(o); }), "--data is required");
  o.data_path = "x.csv";
  o.format = "gif";
  EXPECT_EQ(OptionsErrorOf([&] { lf::PrepareFigures(o); }),
            "--format must be png, svg or pdf, got 'gif'");
  o.format = "svg";
  o.model_mu_s = -0.1;
  EXPECT_EQ(OptionsErrorOf([&] { lf::PrepareFigures(o); }), "--model-mu-s must be >= 0");
}

TEST(FigureJob, MissingDatasetIsAFileErrorNotAnOptionError) {
  lf::FigureJobOptions o;
  o.data_path = (FreshDir("missing") / "none.csv").string();
  bool runtime = false;
  try {
    lf::PrepareFigures(o);
  } catch (const lf::FigureOptionsError&) {
    ADD_FAILURE() << "a missing file is not a usage error";
  } catch (const std::exception&) {
    runtime = true;
  }
  EXPECT_TRUE(runtime);
}

TEST(FigureJob, FitsEachMuSAndNotesTheProvenance) {
  const auto dir = FreshDir("fits");
  lf::FigureJobOptions o;
  o.data_path = WriteTwoMaterials(dir);
  const auto job = lf::PrepareFigures(o);
  EXPECT_EQ(job.dataset.rows.size(), 2u * 4u * 6u);
  ASSERT_EQ(job.groups.size(), 2u);
  for (const auto& g : job.groups) {
    EXPECT_TRUE(g.fit_error.empty()) << g.fit_error;
    EXPECT_TRUE(g.mu_s == 0.1 || g.mu_s == 0.3) << g.mu_s;
  }
  EXPECT_NE(job.groups[0].mu_s, job.groups[1].mu_s);
  EXPECT_EQ(job.note,
            "data: two.csv (48 runs, fidelity synthetic) · lode " + std::string(lode::Version()));
  EXPECT_EQ(job.overlay, nullptr);
}

TEST(FigureJob, ModelMuSFromOptionElseProvenance) {
  const auto dir = FreshDir("model");
  lf::FigureJobOptions o;
  o.data_path = WriteTwoMaterials(dir);
  o.model_path = WriteModel(dir, 0.1);
  auto job = lf::PrepareFigures(o);
  ASSERT_NE(job.overlay, nullptr);
  EXPECT_EQ(job.overlay->mu_s, 0.1);
  EXPECT_EQ(job.overlay->label.rfind("model file (", 0), 0u) << job.overlay->label;
  o.model_mu_s = 0.3;  // the option wins over the provenance
  job = lf::PrepareFigures(o);
  ASSERT_NE(job.overlay, nullptr);
  EXPECT_EQ(job.overlay->mu_s, 0.3);
  o.model_mu_s = 0.2;
  EXPECT_NE(OptionsErrorOf([&] { lf::PrepareFigures(o); }).find("mu_s = 0.2 is not in"),
            std::string::npos);
}

TEST(FigureJob, ModelWithoutMuSNeedsTheOptionWhenTheDataHasSeveral) {
  const auto dir = FreshDir("nomus");
  lf::FigureJobOptions o;
  o.data_path = WriteTwoMaterials(dir);
  o.model_path = WriteModel(dir, -1);
  EXPECT_NE(OptionsErrorOf([&] { lf::PrepareFigures(o); }).find("pass --model-mu-s"),
            std::string::npos);
  o.model_mu_s = 0.1;
  EXPECT_EQ(lf::PrepareFigures(o).overlay->mu_s, 0.1);
}

TEST(FigureJob, DrawWithoutPythonFailsAndLeavesNoFolder) {
  const auto dir = FreshDir("nopython");
  lf::FigureJobOptions o;
  o.data_path = WriteTwoMaterials(dir);
  o.plotter.python = (dir / "no-such-python").string();
  const auto job = lf::PrepareFigures(o);
  const auto out = dir / "figures";
  EXPECT_THROW(lf::DrawFigures(job, o, out.string()), std::runtime_error);
  EXPECT_FALSE(fs::exists(out));
}

TEST(FigureJob, DrawsEveryFigureIntoTheFolder) {
  lf::PlotterOptions plotter;
  std::string why;
  if (!lf::PlotterAvailable(plotter, &why)) GTEST_SKIP() << why;
  const auto dir = FreshDir("draw");
  lf::FigureJobOptions o;
  o.data_path = WriteTwoMaterials(dir);
  o.format = "svg";
  const auto job = lf::PrepareFigures(o);
  const auto out = dir / "figures";
  const auto files = lf::DrawFigures(job, o, out.string());
  // Per μ_s envelope_polar, mu_of_I, mu_of_theta; over all μ_s psi_of_I and codirectionality.
  EXPECT_EQ(files.size(), 2u * 3u + 2u);
  for (const auto& f : files) {
    EXPECT_EQ(fs::path(f).parent_path(), out);
    EXPECT_EQ(fs::path(f).extension(), ".svg");
    EXPECT_TRUE(fs::exists(f) && fs::file_size(f) > 0) << f;
  }
  EXPECT_TRUE(fs::exists(out / "figures_spec.json"));
}

TEST(ReportFolder, TablesOnlyWithoutFiguresAndNoFolderOnFailure) {
  const auto dir = FreshDir("report");
  lf::FigureJobOptions o;
  o.data_path = WriteTwoMaterials(dir);
  o.plotter.python = (dir / "no-such-python").string();
  const auto job = lf::PrepareFigures(o);
  lf::ReportFolderOptions report;
  report.command = "lode report --test";
  const auto failed = dir / "failed";
  EXPECT_THROW(lf::WriteReportFolder(job, o, failed.string(), report), std::runtime_error);
  EXPECT_FALSE(fs::exists(failed));
  report.draw_figures = false;
  const auto out = dir / "tables";
  const auto readme = lf::WriteReportFolder(job, o, out.string(), report);
  EXPECT_EQ(fs::path(readme), out / "README.md");
  EXPECT_FALSE(fs::exists(out / "figures"));
  std::ostringstream text;
  text << std::ifstream(readme).rdbuf();
  EXPECT_NE(text.str().find("lode report --test"), std::string::npos);
  EXPECT_NE(text.str().find("--no-figures"), std::string::npos);
}

}  // namespace
