// The one rule for μ_TXC, μ_TXE and Ψ (lode/calibration/measured_psi.hpp): row weights, the
// weighted mean, which rows are TXC and TXE, the I bins, and that the fit's measured Ψ and the
// report's Ψ(I) are the same numbers.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "lode/calibration/dataset.hpp"
#include "lode/calibration/figures/mu_s_groups.hpp"
#include "lode/calibration/figures/report_markdown.hpp"
#include "lode/calibration/fit.hpp"
#include "lode/calibration/inertial_bins.hpp"
#include "lode/calibration/measured_psi.hpp"
#include "lode/calibration/synthetic.hpp"

namespace lc = lode::calibration;

namespace {

constexpr double kPressure = 1e-5;

// A row of θ_D = theta_rate_deg (or simple shear) whose measured θ_σ is theta_stress_deg.
lc::DatasetRow Row(double mu, double se, double target, double theta_rate_deg,
                   double theta_stress_deg, bool simple_shear = false) {
  lc::DatasetRow r = lc::MakeSyntheticRow(mu, se, theta_stress_deg, kPressure, target,
                                          theta_rate_deg, simple_shear, 0.3, 11);
  r.inertial_number = target * 1.01;
  return r;
}

std::vector<const lc::DatasetRow*> Pointers(const std::vector<lc::DatasetRow>& rows) {
  std::vector<const lc::DatasetRow*> p;
  for (const auto& r : rows) p.push_back(&r);
  return p;
}

TEST(MeasuredPsi, StandardErrorIsTheRowsErrorFlooredRelativeToMu) {
  const lc::FitOptions o;  // min_relative_stderr = 1e-6
  EXPECT_EQ(lc::MuStandardError(Row(0.4, 0.01, 0.01, -30, -30), o), 0.01);
  EXPECT_DOUBLE_EQ(lc::MuStandardError(Row(0.4, 0.0, 0.01, -30, -30), o), 0.4e-6);
  EXPECT_DOUBLE_EQ(lc::MuStandardError(Row(0.0, 0.0, 0.01, -30, -30), o), 1e-6);
}

TEST(MeasuredPsi, WeightedMeanIsInverseVariance) {
  const lc::FitOptions o;
  // Weights 1/0.1² = 100 and 1/0.2² = 25: mean (100·1 + 25·2)/125 = 1.2, error 1/√125.
  const std::vector<lc::DatasetRow> rows{Row(1.0, 0.1, 0.01, -30, -30),
                                         Row(2.0, 0.2, 0.01, -30, -30)};
  const lc::WeightedMu w = lc::WeightedMeanMu(Pointers(rows), o);
  EXPECT_EQ(w.rows, 2);
  EXPECT_NEAR(w.mean, 1.2, 1e-15);
  EXPECT_NEAR(w.standard_error, 1.0 / std::sqrt(125.0), 1e-15);
  EXPECT_NEAR(w.inertial_number, 0.0101, 1e-15);
  // No rows: NaN, not 0.
  const lc::WeightedMu none = lc::WeightedMeanMu({}, o);
  EXPECT_EQ(none.rows, 0);
  EXPECT_TRUE(std::isnan(none.mean));
}

TEST(MeasuredPsi, AZeroErrorRowDominatesLikeInTheFits) {
  // The replica without error carries weight 1/(1e-6 μ)²: the mean is that row's μ.
  const lc::FitOptions o;
  const std::vector<lc::DatasetRow> rows{Row(0.30, 0.0, 0.01, -30, -30),
                                         Row(0.40, 0.01, 0.01, -30, -30)};
  const lc::WeightedMu w = lc::WeightedMeanMu(Pointers(rows), o);
  EXPECT_NEAR(w.mean, 0.30, 1e-8);
  EXPECT_NEAR(w.standard_error, 0.3e-6, 1e-12);
}

TEST(MeasuredPsi, OnlyTheTxcAndTxeFlowsCountWhateverTheirStressLodeAngle) {
  const lc::FitOptions o;
  const std::vector<lc::DatasetRow> rows{
      Row(0.40, 0.01, 0.01, -30, -27),                       // TXC (θ_σ is not exactly −30°)
      Row(0.30, 0.01, 0.01, 30, 28),                         // TXE
      Row(0.90, 0.01, 0.01, 0, -30, /*simple_shear=*/true),  // simple shear at θ_σ = −30°
      Row(0.90, 0.01, 0.01, -15, -30),                       // θ_D = −15° at θ_σ = −30°
      Row(0.90, 0.01, 0.01, 29.9, 30),                       // θ_D = 29.9°: not TXE
  };
  const lc::MeasuredPsi p = lc::MeasurePsiAtI(rows, 0.01, o);
  EXPECT_EQ(p.txc_rows, 1);
  EXPECT_EQ(p.txe_rows, 1);
  EXPECT_EQ(p.mu_txc, 0.40);
  EXPECT_EQ(p.mu_txe, 0.30);
  EXPECT_EQ(p.psi, 0.30 / 0.40);
  EXPECT_EQ(p.inertial_number_target, 0.01);
  EXPECT_NEAR(p.inertial_number, 0.0101, 1e-15);
}

TEST(MeasuredPsi, ErrorOfPsiIsFirstOrderPropagation) {
  const lc::FitOptions o;
  const double mc = 0.40, sc = 0.008, me = 0.31, se = 0.005;
  const std::vector<lc::DatasetRow> rows{Row(mc, sc, 0.01, -30, -30), Row(me, se, 0.01, 30, 30)};
  const lc::MeasuredPsi p = lc::MeasurePsiAtI(rows, 0.01, o);
  // Central differences of Ψ = μ_TXE/μ_TXC in each mean.
  const double h = 1e-6;
  const double dc = ((me / (mc + h)) - (me / (mc - h))) / (2 * h);
  const double de = (((me + h) / mc) - ((me - h) / mc)) / (2 * h);
  EXPECT_NEAR(p.psi_stderr, std::hypot(dc * sc, de * se), 1e-9);
  EXPECT_EQ(p.mu_txc_stderr, sc);
  EXPECT_EQ(p.mu_txe_stderr, se);
}

TEST(MeasuredPsi, WithoutTxeThereIsNoPsi) {
  const lc::FitOptions o;
  const std::vector<lc::DatasetRow> rows{Row(0.4, 0.01, 0.01, -30, -30),
                                         Row(0.35, 0.01, 0.01, 0, 0)};
  const lc::MeasuredPsi p = lc::MeasurePsiAtI(rows, 0.01, o);
  EXPECT_TRUE(p.HasTxc());
  EXPECT_FALSE(p.HasTxe());
  EXPECT_FALSE(p.HasPsi());
  EXPECT_EQ(p.mu_txc, 0.4);
  EXPECT_TRUE(std::isnan(p.mu_txe));
  EXPECT_TRUE(std::isnan(p.psi));
  EXPECT_NEAR(p.inertial_number, 0.0101, 1e-15);
}

TEST(InertialBins, TargetsWithinTheRelativeToleranceShareABin) {
  const std::vector<lc::DatasetRow> rows{
      Row(0.5, 0.01, 0.03, -30, -30), Row(0.4, 0.01, 0.01, -30, -30),
      Row(0.3, 0.01, 0.01 * (1 + 5e-7), 30, 30), Row(0.3, 0.01, 0.01 * (1 + 5e-6), 30, 30)};
  const auto bins = lc::BinByInertialNumber(rows, 1e-6);
  ASSERT_EQ(bins.size(), 3u);
  EXPECT_EQ(bins[0].inertial_number_target, 0.01);
  EXPECT_EQ(bins[0].rows, (std::vector<int>{1, 2}));
  EXPECT_EQ(bins[1].rows, (std::vector<int>{3}));
  EXPECT_EQ(bins[2].inertial_number_target, 0.03);
  EXPECT_EQ(bins[2].rows, (std::vector<int>{0}));
  EXPECT_EQ(lc::BinByInertialNumber(rows, 1e-3).size(), 2u);
  EXPECT_TRUE(lc::BinByInertialNumber({}, 1e-6).empty());
}

TEST(MeasuredPsi, OfIKeepsTheBinsWithBothFlowsInAscendingI) {
  const lc::FitOptions o;
  const std::vector<lc::DatasetRow> rows{
      Row(0.5, 0.01, 0.1, -30, -30), Row(0.4, 0.01, 0.1, 30, 30),      // I = 0.1
      Row(0.45, 0.01, 0.03, -30, -30),                                 // I = 0.03: no TXE
      Row(0.35, 0.01, 0.01, -30, -30), Row(0.3, 0.01, 0.01, 30, 30)};  // I = 0.01
  const auto psi = lc::MeasurePsiOfI(rows, o);
  ASSERT_EQ(psi.size(), 2u);
  EXPECT_EQ(psi[0].inertial_number_target, 0.01);
  EXPECT_EQ(psi[0].psi, 0.3 / 0.35);
  EXPECT_EQ(psi[1].inertial_number_target, 0.1);
  EXPECT_EQ(psi[1].psi, 0.4 / 0.5);
}

// The fit's measured μ_TXC, μ_TXE and Ψ (EnvelopeFitAtI) and the report's Ψ(I) (MuSGroup::psi,
// the Ψ table) on one dataset: two replicas per flow with noise, and one replica whose error is
// zero (the case where a plain mean and the inverse-variance mean disagree).
TEST(MeasuredPsi, FitAndReportAgreeOnTheSameDataset) {
  lc::SyntheticDatasetOptions so;
  so.inertial_numbers = {0.003, 0.01, 0.03, 0.1};
  so.replicas = 2;
  so.noise = true;
  so.seed = 5;
  auto rows = lc::MakeSyntheticDataset(so, [](double i, double theta, bool) {
    return (0.3 + 0.6 * std::pow(i, 0.5)) * (1 - 0.1 * (1 + std::sin(3 * theta)));
  });
  bool zeroed = false;
  for (auto& r : rows) {
    if (!zeroed && r.Flow().IsTxe() && r.inertial_number_target == 0.01) {
      r.mu_stderr = 0.0;
      zeroed = true;
    }
  }
  ASSERT_TRUE(zeroed);
  lc::Dataset data;
  data.path = "replicas.csv";
  data.rows = rows;
  lc::FitOptions o;
  o.cost_evaluations = 0;
  const auto groups = lc::figures::AnalyseDataset(data, o, true);
  ASSERT_EQ(groups.size(), 1u);
  const auto& g = groups.front();
  ASSERT_TRUE(g.fit) << g.fit_error;
  ASSERT_EQ(g.psi.size(), 4u);
  for (const lc::MeasuredPsi& p : g.psi) {
    int compared = 0;
    for (const auto& e : g.fit->envelopes) {
      if (e.inertial_number_target != p.inertial_number_target) continue;
      EXPECT_EQ(e.mu_txc_measured, p.mu_txc) << "I = " << p.inertial_number_target;
      EXPECT_EQ(e.mu_txe_measured, p.mu_txe) << "I = " << p.inertial_number_target;
      EXPECT_EQ(e.psi_measured, p.psi) << "I = " << p.inertial_number_target;
      if (e.kind == lc::EnvelopeKind::kWw && e.protocol == lc::FitProtocol::kPaper && e.ok) {
        // The WW paper protocol fits through exactly this Ψ and its propagated error.
        EXPECT_EQ(e.estimate["psi"].value, p.psi);
        EXPECT_EQ(e.estimate["psi"].standard_error, p.psi_stderr);
        EXPECT_EQ(e.estimate["mu_txc"].standard_error, p.mu_txc_stderr);
      }
      ++compared;
    }
    EXPECT_EQ(compared, 10) << "5 models x 2 protocols at I = " << p.inertial_number_target;
  }
  // The zero-error TXE replica decides μ_TXE at I = 0.01 (weight 1/(1e-6 μ)²).
  const auto& p01 = g.psi[1];
  ASSERT_EQ(p01.inertial_number_target, 0.01);
  EXPECT_LT(p01.mu_txe_stderr, 1e-5);
  // And the report's table prints that Ψ.
  const std::string tables = lc::figures::ReportTables(groups);
  char psi_text[32];
  std::snprintf(psi_text, sizeof psi_text, "| %.6g ± ", p01.psi);
  EXPECT_NE(tables.find(psi_text), std::string::npos) << psi_text << " not in\n" << tables;
}

}  // namespace
