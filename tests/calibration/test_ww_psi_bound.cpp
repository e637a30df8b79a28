// Ψ(0) = μ_TXE(0)/μ_TXC(0) of the Willam–Warnke surface stays in [½, 1] (docs/calibration.md
// "Ψ(0) of the Willam–Warnke surface"): a WW fit whose unconstrained Ψ(0) leaves the range is
// refitted with Ψ(0) at the bound, says so (at_bound), and its covariance is that of the
// constrained parameters; the model files it writes are read back; the shipped data fit as
// tools/run-demo.sh fits them give readable files.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "lode/calibration/dataset.hpp"
#include "lode/calibration/fit.hpp"
#include "lode/calibration/synthetic.hpp"
#include "lode/constitutive/model_file.hpp"

namespace lc = lode::calibration;
namespace cst = lode::constitutive;

namespace {

// Rows of a separable WW material with these two power laws (θ_σ = θ_D), noise-free.
std::vector<lc::DatasetRow> WwRows(const cst::PowerLaw& txc, const cst::PowerLaw& txe,
                                   std::vector<double> inertial_numbers) {
  const auto m = cst::RheologyModel::SeparableWillamWarnke(txc, txe);
  lc::SyntheticDatasetOptions o;
  o.inertial_numbers = std::move(inertial_numbers);
  o.simple_shear = false;
  return lc::MakeSyntheticDataset(o, [&](double i, double th, bool) { return m.Mu(i, th); });
}

lc::FitOptions Options(lc::FitProtocol protocol) {
  lc::FitOptions o;
  o.cost_evaluations = 0;
  o.protocol = protocol;
  return o;
}

bool HasPsiBoundWarning(const lc::ParameterEstimate& e, const std::string& side) {
  for (const auto& w : e.warnings)
    if (w.kind == lc::FitWarningKind::kAtBound && w.message.rfind("Psi(0) = ", 0) == 0 &&
        w.message.find(side + " bound") != std::string::npos)
      return true;
  return false;
}

double Psi0(const lc::SurfaceFit& s) {
  return s.estimate.parameters[3].value / s.estimate.parameters[0].value;
}

// The covariance is J C5 Jᵀ with c_e = Ψ_b c: row and column of mu_c_txe are Ψ_b times those
// of mu_c, and the standard error follows.
void ExpectConstrainedCovariance(const lc::SurfaceFit& s, double psi_b) {
  const auto& c = s.estimate.covariance;
  ASSERT_EQ(c.size(), 6u);
  ASSERT_GT(c[0][0], 0.0);
  for (int j = 0; j < 6; ++j) {
    const double expected = j == 3 ? psi_b * psi_b * c[0][0] : psi_b * c[0][j];
    EXPECT_NEAR(c[3][j], expected, 1e-12 * std::abs(c[0][0])) << j;
    EXPECT_EQ(c[3][j], c[j][3]);
  }
  EXPECT_NEAR(s.estimate.parameters[3].standard_error,
              psi_b * s.estimate.parameters[0].standard_error,
              1e-12 * s.estimate.parameters[0].standard_error);
  EXPECT_EQ(s.estimate.dof, static_cast<int>(s.model_mu.size()) - 5);
}

// μ_c,TXE = 0.32 > μ_c,TXC = 0.30 (Ψ(0) = 1.067) while Ψ(I) < 1 over the data: the
// unconstrained fit recovers Ψ(0) = 1.067 (checked with the constraint out of reach: it is what
// an old lode wrote); the fit keeps Ψ(0) = 1, warns, and its model file reads back.
TEST(WwPsiBound, TxeMuCAboveTxcGivesPsiZeroOneAndTheWarning) {
  const cst::PowerLaw txc{0.30, 0.5, 0.5}, txe{0.32, 0.1, 0.5};
  const auto rows = WwRows(txc, txe, {0.003, 0.01, 0.03, 0.1});
  ASSERT_LT(txe.Mu(0.003) / txc.Mu(0.003), 1.0);
  for (auto protocol : {lc::FitProtocol::kLeastSquares, lc::FitProtocol::kPaper}) {
    SCOPED_TRACE(std::string(lc::ToString(protocol)));
    const auto s = lc::FitSurface(cst::EnvelopeKind::kWw, rows, Options(protocol));
    ASSERT_TRUE(s.ok) << s.error;
    EXPECT_NEAR(Psi0(s), 1.0, 1e-15);
    EXPECT_TRUE(HasPsiBoundWarning(s.estimate, "upper"));
    bool names_unconstrained = false;
    for (const auto& w : s.estimate.warnings)
      names_unconstrained = names_unconstrained || w.message.find("gave 1.06") != std::string::npos;
    EXPECT_TRUE(names_unconstrained);
    // The constraint costs: noise-free data the unconstrained law fits exactly are missed.
    EXPECT_GT(s.estimate.chi2, 1e-3);
    ExpectConstrainedCovariance(s, 1.0);

    lc::Dataset d;
    d.path = "ww.csv";
    d.rows = rows;
    lc::FitOptions o = Options(protocol);
    o.models = {cst::EnvelopeKind::kWw};
    o.fit_lode_map = false;
    const auto rep = lc::Fit(d, o);
    const auto* ww = rep.Surface(cst::EnvelopeKind::kWw);
    ASSERT_NE(ww, nullptr);
    const auto model = cst::ParseModelJson(lc::ModelFileJson(*ww, rep, "test"));
    EXPECT_EQ(model.rheology.TxeLaw().mu_c, model.rheology.TxcLaw().mu_c);
    EXPECT_EQ(model.covariance.parameters.size(), 6u);
  }
}

// Ψ(0) = 0.1/0.3 below ½ (Ψ(I) ≥ 0.6 over the data): held at ½, lower bound.
TEST(WwPsiBound, PsiZeroBelowOneHalfIsHeldAtOneHalf) {
  const cst::PowerLaw txc{0.30, 0.2, 0.5}, txe{0.10, 1.0, 0.5};
  const auto rows = WwRows(txc, txe, {0.01, 0.02, 0.05, 0.1});
  const auto s =
      lc::FitSurface(cst::EnvelopeKind::kWw, rows, Options(lc::FitProtocol::kLeastSquares));
  ASSERT_TRUE(s.ok) << s.error;
  EXPECT_NEAR(Psi0(s), 0.5, 1e-15);
  EXPECT_TRUE(HasPsiBoundWarning(s.estimate, "lower"));
  ExpectConstrainedCovariance(s, 0.5);
}

// Inside the range nothing changes: noise-free data of Ψ(0) = 0.9 are recovered exactly,
// with the six-parameter covariance and no Ψ warning.
TEST(WwPsiBound, PsiZeroInsideTheRangeIsNotConstrained) {
  const cst::PowerLaw txc{0.30, 0.5, 0.5}, txe{0.27, 0.3, 0.5};
  const auto rows = WwRows(txc, txe, {0.003, 0.01, 0.03, 0.1});
  const auto s =
      lc::FitSurface(cst::EnvelopeKind::kWw, rows, Options(lc::FitProtocol::kLeastSquares));
  ASSERT_TRUE(s.ok) << s.error;
  EXPECT_NEAR(Psi0(s), 0.9, 1e-7);
  EXPECT_FALSE(HasPsiBoundWarning(s.estimate, "upper"));
  EXPECT_FALSE(HasPsiBoundWarning(s.estimate, "lower"));
  EXPECT_EQ(s.estimate.dof, static_cast<int>(rows.size()) - 6);
}

// The shipped smoke data fitted as tools/run-demo.sh fits them (least squares, --rate-law
// auto, --allow-warnings, every μ_s): every WW surface has Ψ(0) in [½, 1] and every model file
// is read back (μ_s = 0 gave Ψ(0) = 1.03 before the constraint).
TEST(WwPsiBound, ShippedDataFitAsTheDemoGivesReadableModelFiles) {
  const lc::Dataset all =
      lc::LoadDataset(std::string(LODE_SOURCE_DIR) + "/data/envelopes_smoke.csv");
  lc::FitOptions o = Options(lc::FitProtocol::kLeastSquares);
  o.surface_law_by_criterion = true;
  o.allow_warnings = true;
  for (double mu_s : lc::DistinctMuS(all)) {
    SCOPED_TRACE("mu_s = " + std::to_string(mu_s));
    const auto d = lc::FilterByMuS(all, mu_s);
    const auto rep = lc::Fit(d, o);
    const auto* ww = rep.Surface(cst::EnvelopeKind::kWw);
    ASSERT_NE(ww, nullptr);
    ASSERT_TRUE(ww->ok) << ww->error;
    EXPECT_GE(Psi0(*ww), 0.5);
    EXPECT_LE(Psi0(*ww), 1.0);
    for (const auto& s : rep.surfaces) {
      if (!s.ok) continue;
      EXPECT_NO_THROW((void)cst::ParseModelJson(lc::ModelFileJson(s, rep, "test")))
          << cst::ToString(s.kind);
    }
    const auto sel = lc::SelectModel(d, o, 3.0);
    ASSERT_TRUE(sel.surface.ok);
    EXPECT_NO_THROW((void)cst::ParseModelJson(lc::ModelFileJson(sel.surface, rep, "test")));
  }
}

}  // namespace
