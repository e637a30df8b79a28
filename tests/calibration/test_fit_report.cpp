// Fit driver: paper protocol exactness, degenerate input, model selection, reports, and the
// model file read back (with the header-only testing helper).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "lode/calibration/dataset.hpp"
#include "lode/calibration/fit.hpp"
#include "lode/calibration/synthetic.hpp"
#include "lode/calibration/testing.hpp"
#include "lode/constitutive/model_file.hpp"

namespace lc = lode::calibration;
namespace cst = lode::constitutive;
namespace fs = std::filesystem;
using cst::EnvelopeKind;

namespace {

constexpr double kPi = 3.14159265358979323846;

lc::Dataset DatasetOf(std::vector<lc::DatasetRow> rows, const std::string& path = "synthetic.csv") {
  lc::Dataset d;
  d.path = path;
  int line = 2;
  for (auto& r : rows) r.source_line = line++;
  d.rows = std::move(rows);
  return d;
}

// A material whose envelope is none of the five models exactly: Psi(I) falls with I and the
// section bulges between TXC and TXE (so every model has a visible, different misfit).
double Material(double i, double theta) {
  const double mu_txc = 0.32 + 0.65 * std::pow(i, 0.55);
  const double psi = 0.86 - 0.5 * std::pow(i, 0.7);
  const double c = (1 + std::sin(3 * theta)) / 2;  // 0 at TXC, 1 at TXE
  return mu_txc * (1 - (1 - psi) * c) * (1 + 0.03 * std::sin(kPi * c));
}

std::vector<lc::DatasetRow> MaterialRows(bool noise = false, std::uint64_t seed = 3) {
  lc::SyntheticDatasetOptions o;
  o.inertial_numbers = {0.003, 0.01, 0.03, 0.1};
  o.noise = noise;
  o.seed = seed;
  return lc::MakeSyntheticDataset(o, [](double i, double th, bool) { return Material(i, th); });
}

lc::FitOptions FastOptions() {
  lc::FitOptions o;
  o.cost_evaluations = 2000;
  return o;
}

std::string TempDir(const std::string& name) {
  fs::path p = fs::path(LODE_TEST_BINARY_DIR) / "calibration_tmp" / name;
  fs::remove_all(p);
  fs::create_directories(p);
  return p.string();
}

}  // namespace

TEST(PaperProtocol, ReproducesMuTxcAndPsiExactly) {
  const auto rows = MaterialRows(true, 9);
  lc::FitOptions o = FastOptions();
  o.protocol = lc::FitProtocol::kPaper;
  const auto rep = lc::Fit(DatasetOf(rows), o);
  int checked = 0;
  for (const auto& e : rep.envelopes) {
    if (e.protocol != lc::FitProtocol::kPaper) continue;
    ASSERT_TRUE(e.ok) << e.error;
    // The measured μ of the TXC (θ_D = −30°) run at this I.
    double mu_txc = NAN, mu_txe = NAN;
    for (const auto& r : rows) {
      if (r.inertial_number_target != e.inertial_number_target || r.IsSimpleShear()) continue;
      if (r.lode_angle_rate_deg == -30) mu_txc = r.mu;
      if (r.lode_angle_rate_deg == 30) mu_txe = r.mu;
    }
    const auto env = e.Envelope();
    EXPECT_NEAR(env.Mu(-kPi / 6), mu_txc, 1e-14 * mu_txc) << cst::ToString(e.kind);
    if (e.kind == EnvelopeKind::kWw) {
      EXPECT_NEAR(env.Psi(), mu_txe / mu_txc, 1e-14) << "I = " << e.inertial_number_target;
      EXPECT_NEAR(env.Mu(kPi / 6), mu_txe, 1e-14 * mu_txe);
    }
    if (e.kind == EnvelopeKind::kDp) {
      EXPECT_EQ(env.Psi(), 1.0);
    }
    // Reported predicted vs measured μ_TXE and Ψ.
    EXPECT_NEAR(e.mu_txe_measured, mu_txe, 1e-15);
    EXPECT_NEAR(e.psi_predicted, env.Psi(), 1e-15);
    ++checked;
  }
  EXPECT_EQ(checked, 20);
  // The paper-protocol surfaces go through the TXC power law: every model has the same μ_TXC(I).
  const auto* dp = rep.Surface(EnvelopeKind::kDp);
  const auto* mn = rep.Surface(EnvelopeKind::kMn);
  ASSERT_TRUE(dp && mn && dp->ok && mn->ok);
  EXPECT_NEAR(dp->Model().Mu(0.02, -kPi / 6), mn->Model().Mu(0.02, -kPi / 6), 1e-12);
}

TEST(FitErrors, SingleInertialNumber) {
  auto rows = MaterialRows();
  std::vector<lc::DatasetRow> one;
  for (const auto& r : rows) {
    if (r.inertial_number_target == 0.01) one.push_back(r);
  }
  try {
    lc::Fit(DatasetOf(one, "data/one_I.csv"), FastOptions());
    FAIL();
  } catch (const lc::FitError& e) {
    const std::string w = e.what();
    EXPECT_NE(w.find("data/one_I.csv"), std::string::npos) << w;
    EXPECT_NE(w.find("inertial_number_target"), std::string::npos) << w;
    EXPECT_NE(w.find("lines 2-7"), std::string::npos) << w;
    EXPECT_NE(w.find("needs >= 3"), std::string::npos) << w;
  }
}

TEST(FitErrors, SingleLodeAngle) {
  std::vector<lc::DatasetRow> one;
  for (const auto& r : MaterialRows()) {
    if (!r.IsSimpleShear() && r.lode_angle_rate_deg == 0) one.push_back(r);
  }
  try {
    lc::Fit(DatasetOf(one, "pure_shear.csv"), FastOptions());
    FAIL();
  } catch (const lc::FitError& e) {
    const std::string w = e.what();
    EXPECT_NE(w.find("pure_shear.csv"), std::string::npos) << w;
    EXPECT_NE(w.find("lode_angle_stress_deg"), std::string::npos) << w;
    EXPECT_NE(w.find("single Lode angle"), std::string::npos) << w;
  }
}

TEST(FitErrors, MixedFrictionAndEmpty) {
  auto rows = MaterialRows();
  auto other = MaterialRows();
  for (auto& r : other) r.mu_s = 0.1;
  rows.insert(rows.end(), other.begin(), other.end());
  const auto d = DatasetOf(rows);
  EXPECT_THROW(lc::Fit(d, FastOptions()), lc::FitError);
  EXPECT_EQ(lc::DistinctMuS(d).size(), 2u);
  const auto rep = lc::Fit(lc::FilterByMuS(d, 0.1), FastOptions());
  EXPECT_EQ(rep.mu_s, 0.1);
  EXPECT_THROW(lc::Fit(DatasetOf({}), FastOptions()), lc::FitError);
  lc::FitOptions bad;
  bad.models.clear();
  EXPECT_THROW(lc::Fit(d, bad), std::invalid_argument);
}

TEST(FitErrors, BadDatasetFileGivesFileLineColumn) {
  // End to end: a NaN in the file stops the loader with file:line:column before any fit.
  const std::string dir = TempDir("fit_bad");
  const std::string csv = dir + "/d.csv";
  auto rows = MaterialRows();
  rows[3].mu = NAN;
  std::string text = lc::FormatDatasetHeader();
  for (const auto& r : rows) text += lc::FormatDatasetRow(r);
  std::ofstream(csv) << text;
  lc::DatasetSidecar s;
  s.FillMachineInfo();
  s.command = "test";
  lc::WriteDatasetSidecar(lc::SidecarPath(csv), s);
  try {
    lc::LoadDataset(csv);
    FAIL();
  } catch (const lc::DatasetError& e) {
    EXPECT_EQ(e.Line(), 5);
    EXPECT_GT(e.Column(), 0);
    EXPECT_EQ(e.ColumnName(), "mu");
  }
}

TEST(FitReport, RankingReportsAndTables) {
  const auto rep = lc::Fit(DatasetOf(MaterialRows(true, 4)), FastOptions());
  ASSERT_EQ(rep.surfaces.size(), 5u);
  ASSERT_EQ(rep.ranking.size(), 5u);
  for (size_t i = 1; i < rep.ranking.size(); ++i) {
    EXPECT_LE(rep.Surface(rep.ranking[i - 1])->misfit.rms_error,
              rep.Surface(rep.ranking[i])->misfit.rms_error);
  }
  // Ψ clearly below 1 and a smooth section: a Lode-dependent smooth model beats the circle.
  EXPECT_NE(rep.ranking.front(), EnvelopeKind::kDp);
  EXPECT_LT(rep.Surface(rep.ranking.front())->misfit.rms_error,
            0.5 * rep.Surface(EnvelopeKind::kDp)->misfit.rms_error);
  if (std::getenv("LODE_PRINT_REPORT")) std::puts(rep.BriefReport().c_str());
  for (const auto& s : rep.surfaces) {
    EXPECT_TRUE(std::isfinite(s.misfit.rms_error_pct_txc));
    EXPECT_GT(s.cost_ns_per_evaluation, 0.0);
    EXPECT_EQ(s.model_mu.size(), static_cast<size_t>(rep.rows));
  }
  EXPECT_EQ(rep.envelopes.size(), 5u * 4u * 2u);
  const std::string brief = rep.BriefReport();
  for (const char* s :
       {"dp", "mc", "ww", "mn", "ld", "Rate law", "simple shear", "θ_D = \u221230°"}) {
    EXPECT_NE(brief.find(s), std::string::npos) << s;
  }
  const std::string full = rep.FullReport();
  EXPECT_NE(full.find("Correlation matrix"), std::string::npos);
  EXPECT_NE(full.find("theta_sigma"), std::string::npos);
  const std::string json = rep.ToJson();
  EXPECT_NE(json.find("\"ranking\""), std::string::npos);
}

TEST(ModelSelection, CheapestWithinTolerance) {
  const auto truth = cst::RheologyModel::SeparableWillamWarnke({0.35, 0.7, 0.55}, {0.3, 0.45, 0.6});
  lc::SyntheticDatasetOptions so;
  const auto rows =
      lc::MakeSyntheticDataset(so, [&](double i, double th, bool) { return truth.Mu(i, th); });
  const auto d = DatasetOf(rows);
  lc::FitOptions o = FastOptions();
  // Noise-free rows: every fit's chi2 is improbably small (a chi2_too_low warning, see
  // test_diagnostics.cpp); this test is about the tolerance rule.
  o.allow_warnings = true;
  // Whole range, tight tolerance: only the true model (WW) meets it.
  const auto all = lc::SelectModel(d, o, 1e-4);
  ASSERT_TRUE(all.ok) << all.reason;
  EXPECT_EQ(all.kind, EnvelopeKind::kWw) << all.reason;
  EXPECT_EQ(all.rows_in_range, static_cast<int>(rows.size()));
  // A scene that only sees plane-strain flow (θ_σ in [−1°, 1°]): a 3-parameter model suffices.
  lc::SceneRange plane;
  plane.lode_angle_min_deg = -1;
  plane.lode_angle_max_deg = 1;
  const auto ps = lc::SelectModel(d, o, 0.5, plane);
  ASSERT_TRUE(ps.ok) << ps.reason;
  EXPECT_NE(ps.kind, EnvelopeKind::kWw) << ps.reason;
  EXPECT_EQ(ps.rows_in_range, 4);
  for (const auto& c : ps.candidates) {
    if (c.kind == ps.kind) {
      EXPECT_TRUE(c.meets_tolerance);
    }
  }
  // Impossible tolerance: no model, a reason, and the most accurate one is offered.
  lc::Dataset noisy = DatasetOf(MaterialRows(true, 11));
  const auto none = lc::SelectModel(noisy, o, 1e-6);
  EXPECT_FALSE(none.ok);
  EXPECT_NE(none.reason.find("no model meets"), std::string::npos);
}

TEST(ModelFile, ReadBackGivesFittedMuAtDataPoints) {
  const std::string dir = TempDir("model_file");
  const std::string csv = dir + "/d.csv";
  const auto rows = MaterialRows(true, 21);
  lc::WriteDatasetCsv(csv, rows);
  lc::DatasetSidecar sc;
  sc.FillMachineInfo();
  sc.command = "test_fit_report synthetic";
  lc::WriteDatasetSidecar(lc::SidecarPath(csv), sc);
  const auto data = lc::LoadDataset(csv);
  const auto rep = lc::Fit(data, FastOptions());
  for (const auto& s : rep.surfaces) {
    ASSERT_TRUE(s.ok) << s.error;
    const std::string text = lc::ModelFileJson(s, rep, "lode fit --data d.csv");
    const std::string path = dir + "/model_" + std::string(cst::ToString(s.kind)) + ".json";
    std::ofstream(path) << text;
    const auto model = cst::LoadModelFile(path);
    EXPECT_NE(model.provenance_json.find("test_fit_report synthetic"), std::string::npos);
    EXPECT_NE(model.provenance_json.find("\"mu_s\""), std::string::npos);
    for (size_t i = 0; i < data.rows.size(); ++i) {
      const auto& r = data.rows[i];
      const double mu = model.rheology.Mu(r.inertial_number, r.lode_angle_stress_deg * kPi / 180);
      EXPECT_NEAR(mu, s.model_mu[i], 1e-12 * s.model_mu[i])
          << cst::ToString(s.kind) << " line " << r.source_line;
    }
    // The testing helper agrees: each fitted model reproduces the data within its own max error.
    lc::testing::ReproductionOptions ro;
    ro.tolerance_pct = s.misfit.max_relative_error_pct * 1.0001 + 1e-9;
    EXPECT_TRUE(lc::testing::ModelReproducesDataset(path, csv, ro)) << cst::ToString(s.kind);
  }
  // ... and fails, naming file:line, I and θ, with a tolerance the worst model cannot meet.
  const auto* dp = rep.Surface(EnvelopeKind::kDp);
  const std::string dp_path = dir + "/model_dp.json";
  const auto res =
      lc::testing::ModelReproducesDataset(dp_path, csv, 0.5 * dp->misfit.max_relative_error_pct);
  EXPECT_FALSE(res);
  EXPECT_NE(std::string(res.message()).find(csv + ":"), std::string::npos) << res.message();
  EXPECT_NE(std::string(res.message()).find("theta_sigma"), std::string::npos);
  EXPECT_MODEL_REPRODUCES_DATASET(
      dir + "/model_" + std::string(cst::ToString(rep.ranking[0])) + ".json", csv, 100.0);
}
