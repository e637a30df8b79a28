// The figures of `lode plot` built by the library (lode/calibration/figures): which figures,
// the three-fold symmetry of the polar plot, Ψ(I) from the shared rule, the labels and the JSON
// the renderer reads. The rendering itself (tools/plot.py) is tested in tests/tools/test_plot.cpp.
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <numbers>
#include <set>
#include <string>
#include <vector>

#include "lode/calibration/figures/figure_spec.hpp"
#include "lode/calibration/figures/labels.hpp"
#include "lode/calibration/figures/mu_s_groups.hpp"
#include "lode/calibration/figures/study_figures.hpp"
#include "lode/calibration/synthetic.hpp"

namespace lc = lode::calibration;
namespace lf = lode::calibration::figures;

namespace {

double Material(double i, double theta, bool) {
  return (0.3 + 0.6 * std::pow(i, 0.5)) * (1 - 0.1 * (1 + std::sin(3 * theta)));
}

// Two materials (μ_s = 0.1 and 0.3), four I, five θ_D and simple shear.
lc::Dataset TwoMaterials() {
  lc::Dataset d;
  d.path = "two.csv";
  for (double mu_s : {0.3, 0.1}) {
    lc::SyntheticDatasetOptions o;
    o.mu_s = mu_s;
    for (auto& r : lc::MakeSyntheticDataset(o, Material)) d.rows.push_back(r);
  }
  return d;
}

std::vector<lf::MuSGroup> Groups(const lc::Dataset& d, bool fit = true) {
  lc::FitOptions o;
  o.cost_evaluations = 0;
  return lf::AnalyseDataset(d, o, fit);
}

const lf::FigureSpec* Named(const std::vector<lf::FigureSpec>& figures, const std::string& name) {
  for (const auto& f : figures)
    if (f.name == name) return &f;
  return nullptr;
}

TEST(FigureLabels, FlowsTagsAndNumbers) {
  auto row = [](double theta_d, bool ss) {
    return lc::MakeSyntheticRow(0.4, 0.01, theta_d, 1e-5, 0.01, theta_d, ss, 0.3, 1);
  };
  EXPECT_EQ(lf::FlowLabel(row(-30, false)), "TXC");
  EXPECT_EQ(lf::FlowLabel(row(30, false)), "TXE");
  EXPECT_EQ(lf::FlowLabel(row(0, false)), "pure shear");
  EXPECT_EQ(lf::FlowLabel(row(0, true)), "simple shear");
  EXPECT_EQ(lf::FlowLabel(row(-15, false)), "");
  EXPECT_EQ(lf::MuSTag(0.3), "mus0.3");
  EXPECT_EQ(lf::MuSTag(0), "mus0");
  EXPECT_EQ(lf::ShortNumber(0.1), "0.1");
  EXPECT_EQ(lf::ShortNumber(1e-7), "1e-07");
}

TEST(MuSGroups, SplitByMuSAscendingWithBinsPsiAndFits) {
  const auto groups = Groups(TwoMaterials());
  ASSERT_EQ(groups.size(), 2u);
  EXPECT_EQ(groups[0].mu_s, 0.1);
  EXPECT_EQ(groups[1].mu_s, 0.3);
  for (const auto& g : groups) {
    EXPECT_EQ(g.data.rows.size(), 24u);  // 4 I x (5 θ_D + simple shear)
    EXPECT_EQ(g.data.path, "two.csv");
    EXPECT_EQ(g.inertial_bins, (std::vector<double>{0.003, 0.01, 0.03, 0.1}));
    ASSERT_EQ(g.bins.size(), 4u);
    for (const auto& b : g.bins) EXPECT_EQ(b.rows.size(), 6u);
    ASSERT_EQ(g.psi.size(), 4u);
    // Noise-free rows at θ_σ = θ_D: Ψ = μ(I, +30°)/μ(I, −30°) = 0.8 of the material.
    for (const auto& p : g.psi) EXPECT_NEAR(p.psi, 0.8, 1e-12);
    EXPECT_TRUE(g.fit.has_value()) << g.fit_error;
  }
}

TEST(MuSGroups, AFailedFitKeepsTheDataAndSaysWhy) {
  lc::Dataset d;
  d.path = "few.csv";
  lc::SyntheticDatasetOptions o;
  o.inertial_numbers = {0.01, 0.1};  // the rate law needs three I
  d.rows = lc::MakeSyntheticDataset(o, Material);
  const auto groups = Groups(d);
  ASSERT_EQ(groups.size(), 1u);
  EXPECT_FALSE(groups[0].fit.has_value());
  EXPECT_NE(groups[0].fit_error.find("distinct inertial number"), std::string::npos)
      << groups[0].fit_error;
  EXPECT_EQ(groups[0].psi.size(), 2u);
}

TEST(StudyFigures, FiveKindsOfFigureNamedByMuS) {
  const auto groups = Groups(TwoMaterials());
  const auto figures = lf::BuildFigures(groups, nullptr, lf::FigureOptions{}, "note");
  std::vector<std::string> names;
  for (const auto& f : figures) names.push_back(f.name);
  EXPECT_EQ(names, (std::vector<std::string>{"envelope_polar_mus0.1", "mu_of_I_mus0.1",
                                             "mu_of_theta_mus0.1", "envelope_polar_mus0.3",
                                             "mu_of_I_mus0.3", "mu_of_theta_mus0.3", "psi_of_I",
                                             "codirectionality"}));
  for (const auto& f : figures) EXPECT_EQ(f.note.rfind("note", 0), 0u) << f.name;
}

TEST(StudyFigures, PsiOfIDrawsTheMeasuredPsiOfEachMuS) {
  const auto groups = Groups(TwoMaterials());
  const auto figures = lf::BuildFigures(groups, nullptr, lf::FigureOptions{}, "");
  const auto* f = Named(figures, "psi_of_I");
  ASSERT_NE(f, nullptr);
  int point_series = 0;
  for (const auto& s : f->series) {
    if (s.style != "points") continue;
    const auto& g = groups[static_cast<std::size_t>(point_series++)];
    ASSERT_EQ(s.y.size(), g.psi.size());
    for (std::size_t i = 0; i < s.y.size(); ++i) {
      EXPECT_EQ(s.x[i], g.psi[i].inertial_number);
      EXPECT_EQ(s.y[i], g.psi[i].psi);
      EXPECT_EQ(s.yerr[i], g.psi[i].psi_stderr);
    }
  }
  EXPECT_EQ(point_series, 2);
}

TEST(StudyFigures, PolarPlotHasTheThreeFoldImagesOfEachPoint) {
  const auto groups = Groups(TwoMaterials(), /*fit=*/false);
  const auto figures = lf::BuildFigures(groups, nullptr, lf::FigureOptions{}, "");
  const auto* f = Named(figures, "envelope_polar_mus0.3");
  ASSERT_NE(f, nullptr);
  EXPECT_EQ(f->kind, "polar");
  // Lowest and highest I: a measured series and its images each.
  ASSERT_EQ(f->series.size(), 4u);
  const auto& measured = f->series[0];
  const auto& images = f->series[1];
  EXPECT_TRUE(images.open);
  // θ_σ = −30 and +30 lie on meridians (3 images in all, 2 more each); the others 6 (5 more).
  // 6 rows: TXC, −15, 0, 15, TXE, simple shear at θ_σ = −3.
  ASSERT_EQ(measured.x.size(), 6u);
  EXPECT_EQ(images.x.size(), 2u + 5u + 5u + 5u + 2u + 5u);
  // Every image has the radius of a measured point and is a symmetry image of its angle.
  const double deg = std::numbers::pi / 180.0;
  EXPECT_NEAR(measured.x[0], 0.0, 1e-12);         // TXC at the top (φ = 0)
  EXPECT_NEAR(measured.x[4], 60.0 * deg, 1e-12);  // TXE at φ = 60°
  std::set<long> radii;
  for (double r : measured.y) radii.insert(std::lround(r * 1e9));
  for (double r : images.y) EXPECT_EQ(radii.count(std::lround(r * 1e9)), 1u) << r;
}

TEST(FigureSpecJson, DropsNonFinitePointsAndZeroesNonFiniteErrors) {
  lf::FigureSpec f;
  f.name = "x";
  lf::FigureSeries s;
  s.x = {1, 2, 3};
  s.y = {1, NAN, 3};
  s.yerr = {INFINITY, 0.1, 0.2};
  f.series.push_back(s);
  const auto j = nlohmann::json::parse(lf::FigureSpecJson({f}, "/out", "svg"));
  EXPECT_EQ(j["out_dir"], "/out");
  EXPECT_EQ(j["format"], "svg");
  const auto& js = j["figures"][0]["series"][0];
  EXPECT_EQ(js["x"], (std::vector<double>{1, 3}));
  EXPECT_EQ(js["y"], (std::vector<double>{1, 3}));
  EXPECT_EQ(js["yerr"], (std::vector<double>{0, 0.2}));
}

}  // namespace
