// `lode plot` end to end on a tiny synthetic dataset (issue 7): every figure file is written
// and non-empty, and the figure specification carries the right physics (three-fold symmetry
// of the envelope, TXC fit through the TXC data, the generator's non-codirectionality).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <string>

#include "test_plot_support.hpp"

namespace {

namespace fs = std::filesystem;
using lode::testing::FreshDir;
using lode::testing::LodeCommand;
using lode::testing::Quoted;
using lode::testing::ReadTextFile;
using lode::testing::RunCommand;
using nlohmann::json;

// Two μ_s, three I, TXC/shear/TXE (+ simple shear): the smallest grid every figure needs.
fs::path MakeDataset(const fs::path& dir, const std::string& extra = "") {
  const fs::path csv = dir / "data.csv";
  const auto r = RunCommand(LodeCommand() + " synthetic-dataset --out " + Quoted(csv) +
                            " --mu-s 0.2,0.4 --inertial-number 0.004,0.02,0.1 "
                            "--theta-deg -30,-15,0,15,30 --model-out " +
                            Quoted(dir / "model.json") + " " + extra);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return csv;
}

const json& Figure(const json& spec, const std::string& name) {
  for (const auto& f : spec["figures"])
    if (f["name"] == name) return f;
  throw std::runtime_error("no figure " + name);
}

// One `lode plot` run shared by the PNG tests (drawing takes seconds).
struct PngRun {
  fs::path dir, out;
  lode::testing::CommandResult result;
};
const PngRun& GetPngRun() {
  static const PngRun kRun = [] {
    PngRun r;
    r.dir = FreshDir("plot_png");
    const auto csv = MakeDataset(r.dir);
    r.out = r.dir / "fig";
    r.result = RunCommand(LodeCommand() + " plot --data " + Quoted(csv) + " --model-file " +
                          Quoted(r.dir / "model.json") + " --out-dir " + Quoted(r.out));
    return r;
  }();
  return kRun;
}

TEST(Plot, WritesEveryFigureNonEmpty) {
  if (!lode::testing::MatplotlibAvailable()) GTEST_SKIP() << lode::testing::kNoMatplotlib;
  const auto& run = GetPngRun();
  const auto& r = run.result;
  const auto& out = run.out;
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const std::string stem :
       {"envelope_polar_mus0.2", "mu_of_I_mus0.2", "mu_of_theta_mus0.2", "envelope_polar_mus0.4",
        "mu_of_I_mus0.4", "mu_of_theta_mus0.4", "psi_of_I", "codirectionality"}) {
    const auto png = out / (stem + ".png");
    ASSERT_TRUE(fs::exists(png)) << png;
    const std::string bytes = ReadTextFile(png);
    EXPECT_GT(bytes.size(), 10000u) << png;  // a 3.4 in, 300 dpi figure, not an empty canvas
    EXPECT_EQ(bytes.substr(1, 3), "PNG") << png;
    EXPECT_NE(r.out.find(png.string()), std::string::npos) << "printed list: " << r.out;
  }
}

TEST(Plot, SvgFormat) {
  if (!lode::testing::MatplotlibAvailable()) GTEST_SKIP() << lode::testing::kNoMatplotlib;
  const auto dir = FreshDir("plot_svg");
  const auto csv = MakeDataset(dir);
  const auto r = RunCommand(LodeCommand() + " plot --data " + Quoted(csv) + " --out-dir " +
                            Quoted(dir / "fig") + " --format svg");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string svg = ReadTextFile(dir / "fig" / "psi_of_I.svg");
  EXPECT_NE(svg.find("<svg"), std::string::npos);
  // Text stays text (svg.fonttype none), so labels can be edited.
  EXPECT_NE(svg.find("<text"), std::string::npos);
  // Every 1σ band of the spec (a line's y_lo/y_hi, and the "band" legend key) is one filled
  // area (matplotlib's fill_between: one PolyCollection each) in the drawing.
  const json spec = json::parse(ReadTextFile(dir / "fig" / "figures_spec.json"));
  for (const std::string stem : {"mu_of_I_mus0.2", "envelope_polar_mus0.2"}) {
    int bands = 0;
    for (const auto& s : Figure(spec, stem)["series"])
      bands += s.contains("y_lo") || s["style"] == "band";
    EXPECT_GT(bands, 1) << stem;
    const std::string drawn = ReadTextFile(dir / "fig" / (stem + ".svg"));
    int fills = 0;
    for (auto p = drawn.find("<g id=\"PolyCollection_"); p != std::string::npos;
         p = drawn.find("<g id=\"PolyCollection_", p + 1))
      ++fills;
    EXPECT_EQ(fills, bands) << stem;
  }
}

// The physics lives in the spec that lode writes next to the figures.
TEST(Plot, SpecHasTheSymmetryAndPhysics) {
  if (!lode::testing::MatplotlibAvailable()) GTEST_SKIP() << lode::testing::kNoMatplotlib;
  const auto& run = GetPngRun();
  ASSERT_EQ(run.result.exit_code, 0) << run.result.err;
  const json spec = json::parse(ReadTextFile(run.out / "figures_spec.json"));

  // envelope_polar: the measured sector lies in [0, 60°] from TXC; each curve is symmetric
  // under φ -> 120° - φ and φ -> φ + 120°; the five models fitted at TXC agree at TXC.
  const json& polar = Figure(spec, "envelope_polar_mus0.2");
  EXPECT_EQ(polar["kind"], "polar");
  const double third = 2 * std::numbers::pi / 3;
  int curves = 0;
  std::vector<double> at_txc;
  for (const auto& s : polar["series"]) {
    if (s["style"] == "points" && !s.contains("open")) {
      for (double phi : s["x"]) {
        EXPECT_GE(phi, -1e-12);
        EXPECT_LE(phi, std::numbers::pi / 3 + 1e-12);
      }
    }
    if (s["style"] != "line") continue;
    ++curves;
    const auto& x = s["x"];
    const auto& y = s["y"];
    ASSERT_EQ(x.size(), 721u);  // 0.5° steps over the full circle
    for (std::size_t i = 0; i + 240 < x.size(); i += 7) {
      EXPECT_NEAR(x[i + 240].get<double>() - x[i].get<double>(), third, 1e-12);
      EXPECT_NEAR(y[i + 240].get<double>(), y[i].get<double>(), 1e-12);  // period 120°
      if (i <= 240) {
        EXPECT_NEAR(y[240 - i].get<double>(), y[i].get<double>(), 1e-12);  // mirror
      }
    }
    at_txc.push_back(y[0].get<double>());
    // Not below the TXE radius at TXC: strength is largest in compression (DP: equal).
    EXPECT_GE(y[0].get<double>(), y[120].get<double>() - 1e-12);
  }
  EXPECT_EQ(curves, 10);  // DP, MC, WW, MN, LD at the lowest and highest I
  ASSERT_EQ(at_txc.size(), 10u);
  for (int k = 1; k < 5; ++k) {
    EXPECT_NEAR(at_txc[k], at_txc[0], 1e-9);  // all five through the same μ_TXC
    EXPECT_NEAR(at_txc[5 + k], at_txc[5], 1e-9);
  }
  EXPECT_GT(at_txc[5], at_txc[0]);  // rate strengthening: higher I, larger μ

  // codirectionality: θ_D − θ_σ of the generator, (1 + 20 √I)° cos 3θ_D (cmd_synthetic.cpp).
  const json& codir = Figure(spec, "codirectionality");
  int series = 0;
  for (const auto& s : codir["series"]) {
    ++series;
    EXPECT_EQ(s["x"].size(), 5u);
    for (std::size_t k = 0; k < s["x"].size(); ++k) {
      const double theta_d = s["x"][k];
      const double y = s["y"][k];
      if (std::abs(std::abs(theta_d) - 30.0) < 1e-9) {
        EXPECT_NEAR(y, 0.0, 1e-3);
      }
      if (std::abs(theta_d) < 1e-9) {
        EXPECT_GT(y, 1.0);
      }
    }
  }
  EXPECT_EQ(series, 6);  // 2 μ_s × 3 I

  // mu_of_theta: five model curves at each of the two I.
  int lines = 0;
  for (const auto& s : Figure(spec, "mu_of_theta_mus0.4")["series"]) lines += s["style"] == "line";
  EXPECT_EQ(lines, 10);
  // The model file (μ_s = 0.2, from its provenance) is overlaid on μ_s = 0.2 only.
  int overlays = 0;
  for (const auto& s : Figure(spec, "mu_of_theta_mus0.2")["series"])
    overlays += s.value("ls", "") == ":" && s.value("color", "") == "0.2";
  EXPECT_EQ(overlays, 2);
}

TEST(Plot, BadFormatIsAUsageError) {
  const auto dir = FreshDir("plot_bad");
  const auto csv = MakeDataset(dir);
  const auto r = RunCommand(LodeCommand() + " plot --data " + Quoted(csv) + " --out-dir " +
                            Quoted(dir / "fig") + " --format bmp");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("--format"), std::string::npos) << r.err;
}

TEST(Plot, MissingDatasetIsAUsageError) {
  const auto dir = FreshDir("plot_missing");
  const auto r = RunCommand(LodeCommand() + " plot --data " + Quoted(dir / "none.csv") +
                            " --out-dir " + Quoted(dir / "fig"));
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("none.csv"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("run 'lode plot --help'"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "fig"));
}

TEST(Plot, MissingMatplotlibSaysHowToInstall) {
  // An interpreter without matplotlib: the message names the Debian packages.
  const auto dir = FreshDir("plot_nompl");
  const auto csv = MakeDataset(dir);
  const fs::path fake = dir / "python-without-matplotlib";
  {
    std::ofstream f(fake);
    f << "#!/bin/sh\nexit 1\n";
  }
  fs::permissions(fake, fs::perms::owner_all);
  const auto r = RunCommand(LodeCommand() + " plot --data " + Quoted(csv) + " --out-dir " +
                            Quoted(dir / "fig") + " --python " + Quoted(fake));
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("python3-matplotlib"), std::string::npos) << r.err;
}

}  // namespace
