// Jop-law fits (recovery, joint fit with a shared I_0), the information-criterion choice
// between the power and Jop laws, and the well-posedness constraint of the fits.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "lode/calibration/diagnostics.hpp"
#include "lode/calibration/fit.hpp"
#include "lode/calibration/synthetic.hpp"
#include "lode/constitutive/rate_law.hpp"
#include "lode/constitutive/well_posedness.hpp"

namespace lc = lode::calibration;
namespace cst = lode::constitutive;

namespace {

std::vector<double> LogSpaced(double lo, double hi, int n) {
  std::vector<double> v;
  for (int i = 0; i < n; ++i) v.push_back(lo * std::pow(hi / lo, i / double(n - 1)));
  return v;
}

struct Points {
  std::vector<double> inertial_numbers, mu, se;
};
template <class Law>
Points Sample(const Law& law, const std::vector<double>& inertial_numbers, double noise,
              unsigned seed) {
  Points p;
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n(0.0, 1.0);
  for (double i : inertial_numbers) {
    const double m = law.Mu(i);
    p.inertial_numbers.push_back(i);
    p.se.push_back(0.003 * m);
    p.mu.push_back(m + noise * 0.003 * m * n(rng));
  }
  return p;
}

}  // namespace

TEST(JopFit, NoiseFreeRecovery) {
  const cst::JopLaw truth{0.38, 0.65, 0.279};
  const auto p = Sample(truth, LogSpaced(1e-3, 3.0, 14), 0.0, 1);
  const auto f = lc::FitJopLaw(p.inertial_numbers, p.mu, p.se, {});
  ASSERT_TRUE(f.ok);
  EXPECT_NEAR(f.law.mu_1 / truth.mu_1, 1.0, 1e-7);
  EXPECT_NEAR(f.law.mu_2 / truth.mu_2, 1.0, 1e-7);
  EXPECT_NEAR(f.law.i_0 / truth.i_0, 1.0, 1e-6);
  EXPECT_EQ(f.estimate.parameters[1].name, "delta_mu");
  EXPECT_THROW(lc::FitJopLaw({0.1, 0.1, 0.2}, {0.4, 0.4, 0.5}, {0.01, 0.01, 0.01}, {}),
               lc::FitError);
}

// Data from a Jop law are better fitted by it (smaller AIC) and the reverse for a power law;
// BIC makes the same choice here (both laws have 3 parameters: the criteria differ by a
// constant and the choice is by χ²).
TEST(RateLawChoice, CriterionPicksTheTrueLaw) {
  const auto inertial_numbers = LogSpaced(1e-3, 1.0, 16);
  const auto pj = Sample(cst::JopLaw{0.38, 0.65, 0.1}, inertial_numbers, 1.0, 5);
  const auto pp = Sample(cst::PowerLaw{0.3, 0.6, 0.5}, inertial_numbers, 1.0, 5);
  for (auto crit : {lc::InformationCriterion::kAic, lc::InformationCriterion::kBic}) {
    lc::FitOptions o;
    o.criterion = crit;
    o.allow_warnings = true;  // the choice rule alone
    auto fj = lc::FitPowerLaw(pj.inertial_numbers, pj.mu, pj.se, o);
    fj.jop = lc::FitJopLaw(pj.inertial_numbers, pj.mu, pj.se, o);
    lc::ChooseRateLaw(&fj, o);
    EXPECT_EQ(fj.chosen, cst::RateLawKind::kJop) << fj.choice;
    EXPECT_NE(fj.choice.find(std::string(lc::ToString(crit))), std::string::npos) << fj.choice;
    auto fp = lc::FitPowerLaw(pp.inertial_numbers, pp.mu, pp.se, o);
    fp.jop = lc::FitJopLaw(pp.inertial_numbers, pp.mu, pp.se, o);
    lc::ChooseRateLaw(&fp, o);
    EXPECT_EQ(fp.chosen, cst::RateLawKind::kPower) << fp.choice;
  }
  EXPECT_DOUBLE_EQ(lc::InformationCriterionValue(lc::InformationCriterion::kAic, 10.0, 3, 20),
                   16.0);
  EXPECT_NEAR(lc::InformationCriterionValue(lc::InformationCriterion::kBic, 10.0, 3, 20),
              10.0 + 3 * std::log(20.0), 1e-12);
}

// Without allow_warnings, a law with a fit warning loses to one without.
TEST(RateLawChoice, WarningsDecideFirst) {
  lc::FitOptions o;
  lc::RateLawFit f;
  f.aic = 10;
  f.jop.ok = true;
  f.jop.aic = 20;
  f.estimate.warnings.push_back({lc::FitWarningKind::kHighCorrelation, "x"});
  lc::ChooseRateLaw(&f, o);
  EXPECT_EQ(f.chosen, cst::RateLawKind::kJop) << f.choice;
  EXPECT_NE(f.choice.find("power has fit warnings"), std::string::npos) << f.choice;
  o.allow_warnings = true;
  lc::ChooseRateLaw(&f, o);
  EXPECT_EQ(f.chosen, cst::RateLawKind::kPower) << f.choice;
}

// Joint Jop fit: one I_0 over flow types with their own mu_1, mu_2 (noise-free: exact).
TEST(JopFit, JointSharedI0Recovered) {
  const double i0 = 0.2;
  lc::SyntheticDatasetOptions so;
  so.inertial_numbers = {0.002, 0.01, 0.05, 0.2, 0.8};
  auto mu_of = [&](double i, double th, bool) {
    const double m1 = 0.38 + 0.1 * std::sin(3 * th), m2 = 0.65 + 0.05 * std::sin(3 * th);
    return cst::JopLaw{m1, m2, i0}.Mu(i);
  };
  lc::Dataset d;
  d.path = "synthetic.csv";
  d.rows = lc::MakeSyntheticDataset(so, mu_of);
  lc::FitOptions o;
  o.cost_evaluations = 0;
  o.models = {cst::EnvelopeKind::kDp};
  const auto rep = lc::Fit(d, o);
  ASSERT_TRUE(rep.joint_jop_rate_law_ok);
  EXPECT_NEAR(rep.joint_jop_rate_law.alpha / i0, 1.0, 1e-6);
  EXPECT_EQ(rep.joint_jop_rate_law.kind, cst::RateLawKind::kJop);
  EXPECT_EQ(rep.joint_jop_rate_law.flow_types.size(), 5u);
  EXPECT_NE(rep.joint_choice.find("jop"), std::string::npos) << rep.joint_choice;
  for (const auto& r : rep.rate_laws) {
    if (r.simple_shear) continue;
    EXPECT_EQ(r.chosen, cst::RateLawKind::kJop) << r.flow_type << ": " << r.choice;
  }
  EXPECT_NE(rep.BriefReport().find("joint jop"), std::string::npos);
  EXPECT_NE(rep.ToJson().find("\"joint_jop_rate_law\""), std::string::npos);
}

// A power law μ = 0.3 + 0.2 I is ill-posed (Barker et al. 2015) below I ≈ 0.03: fitted as is
// to data in [1e-3, 0.3] it warns ill_posed; constrained to be well-posed on that range, the
// fit is well-posed there (and pays in χ²).
TEST(WellPosedConstraint, FitIsWellPosedOnTheRange) {
  const cst::PowerLaw truth{0.3, 0.2, 1.0};
  const auto inertial_numbers = LogSpaced(1e-3, 0.3, 12);
  const auto p = Sample(truth, inertial_numbers, 0.0, 1);
  ASSERT_FALSE(cst::RangeCovers(lc::WellPosedRangesOf(truth), 1e-3, 0.3));
  lc::FitOptions o;
  const auto free_fit = lc::FitPowerLaw(p.inertial_numbers, p.mu, p.se, o);
  EXPECT_FALSE(cst::RangeCovers(lc::WellPosedRangesOf(free_fit.law), 1e-3, 0.3));
  o.well_posed_min = 1e-3;
  o.well_posed_max = 0.3;
  const auto held = lc::FitPowerLaw(p.inertial_numbers, p.mu, p.se, o);
  const auto r = lc::WellPosedRangesOf(held.law);
  EXPECT_TRUE(cst::RangeCovers(r, 1e-3, 0.3)) << cst::FormatRanges(r);
  EXPECT_GT(held.estimate.chi2, free_fit.estimate.chi2);
}
