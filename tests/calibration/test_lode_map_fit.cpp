// Fit of the non-codirectional flow rule theta_sigma = g(theta_D; I) (lode_map_fit.hpp):
// recovery of a known map from synthetic data (noise-free and noisy), the identity when the
// data are codirectional, the shipped DEM data reproduced within their errors, and the map
// carried into the model file.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "lode/calibration/dataset.hpp"
#include "lode/calibration/fit.hpp"
#include "lode/calibration/lode_map_fit.hpp"
#include "lode/calibration/synthetic.hpp"
#include "lode/constitutive/lode_map.hpp"
#include "lode/constitutive/model_file.hpp"

namespace lc = lode::calibration;
namespace cst = lode::constitutive;

namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

// A made-up map of the size the DEM data show (g(0) about -11 deg), over the synthetic I range.
cst::LodeAngleMap TruthMap() {
  cst::LodeAngleMap m;
  m.terms = 2;
  m.c = {-0.5, -0.3, 0.0};
  m.c_log_i = {-0.04, 0.0, 0.0};
  m.reference_inertial_number = std::sqrt(0.003 * 0.1);
  m.inertial_number_min = 0.003;
  m.inertial_number_max = 0.1;
  return m;
}

std::vector<lc::DatasetRow> Rows(const cst::LodeAngleMap* map, bool noise, std::uint64_t seed,
                                 int replicas = 1) {
  lc::SyntheticDatasetOptions o;
  o.inertial_numbers = {0.003, 0.01, 0.03, 0.1};
  o.lode_angles_deg = {-30, -20, -10, 0, 10, 20, 30};
  o.noise = noise;
  o.seed = seed;
  o.replicas = replicas;
  o.lode_angle_stress_stderr_deg = 0.5;
  if (map) o.lode_angle_stress = [map](double i, double th) { return map->ThetaStress(th, i); };
  const auto truth = cst::RheologyModel::Separable(cst::EnvelopeKind::kMn, {0.3, 0.6, 0.5});
  auto rows =
      lc::MakeSyntheticDataset(o, [&](double i, double th, bool) { return truth.Mu(i, th); });
  int line = 2;
  for (auto& r : rows) r.source_line = line++;
  return rows;
}

double MaxDifferenceDeg(const cst::LodeAngleMap& a, const cst::LodeAngleMap& b) {
  double worst = 0.0;
  for (double inertial : {0.003, 0.01, 0.03, 0.1}) {
    for (int i = 0; i <= 60; ++i) {
      const double th = (-30.0 + i) * kDeg;
      worst = std::max(worst,
                       std::fabs(a.ThetaStress(th, inertial) - b.ThetaStress(th, inertial)) / kDeg);
    }
  }
  return worst;
}

// Upper quantile of chi2(k) (Wilson-Hilferty), z the normal quantile.
double Chi2Quantile(int k, double z) {
  const double a = 2.0 / (9.0 * k);
  return k * std::pow(1.0 - a + z * std::sqrt(a), 3.0);
}

}  // namespace

TEST(LodeMapFit, RecoversAKnownMapNoiseFree) {
  const cst::LodeAngleMap truth = TruthMap();
  const lc::LodeMapFit f = lc::FitLodeMap(Rows(&truth, false, 1), lc::FitOptions{});
  ASSERT_TRUE(f.ok) << f.error;
  EXPECT_EQ(f.rows_fitted, 20);  // 5 non-axisymmetric flows x 4 I
  const auto& c = f.candidates[f.chosen];
  EXPECT_EQ(c.terms, 2);
  EXPECT_EQ(c.log_terms, 1);
  for (int k = 0; k < 2; ++k) EXPECT_NEAR(f.map.c[k], truth.c[k], 1e-7);
  EXPECT_NEAR(f.map.c_log_i[0], truth.c_log_i[0], 1e-7);
  EXPECT_NEAR(f.map.reference_inertial_number, truth.reference_inertial_number, 1e-15);
  EXPECT_LT(f.chi2, 1e-10);
  EXPECT_LT(MaxDifferenceDeg(f.map, truth), 1e-6);
  // TXC and TXE runs are checks: exact there
  EXPECT_EQ(f.rows_axisymmetric, 8);
  EXPECT_LT(f.chi2_axisymmetric, 1e-20);
}

TEST(LodeMapFit, RecoversAKnownMapWithinItsErrors) {
  const cst::LodeAngleMap truth = TruthMap();
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    const lc::LodeMapFit f = lc::FitLodeMap(Rows(&truth, true, seed, 2), lc::FitOptions{});
    ASSERT_TRUE(f.ok);
    // The data's error is 0.5 deg per run (40 runs): the fitted map stays within it.
    EXPECT_LT(MaxDifferenceDeg(f.map, truth), 0.5) << "seed " << seed;
    // chi2 of the chosen map is what noise of that size gives (99 % quantile)
    EXPECT_LT(f.chi2, Chi2Quantile(f.dof, 2.326)) << "seed " << seed;
    const auto& c = f.candidates[f.chosen];
    if (c.terms == 2 && c.log_terms == 1) {  // the true form: parameters within 4 errors
      for (int k = 0; k < 3; ++k) {
        const double t = k < 2 ? truth.c[k] : truth.c_log_i[0];
        const auto& p = c.estimate.parameters[k];
        EXPECT_LT(std::fabs(p.value - t), 4 * p.standard_error) << p.name << " seed " << seed;
      }
    }
  }
}

TEST(LodeMapFit, CodirectionalDataGiveTheIdentity) {
  const lc::LodeMapFit f = lc::FitLodeMap(Rows(nullptr, false, 3), lc::FitOptions{});
  ASSERT_TRUE(f.ok);
  EXPECT_EQ(f.candidates[f.chosen].name, "identity");
  EXPECT_TRUE(f.map.IsIdentity());
  const lc::LodeMapFit g = lc::FitLodeMap(Rows(nullptr, true, 3, 2), lc::FitOptions{});
  EXPECT_LT(MaxDifferenceDeg(g.map, cst::LodeAngleMap{}), 0.5);
}

TEST(LodeMapFit, ShippedSmokeDataReproducedWithinError) {
  // data/envelopes_smoke.csv at mu_s = 0.3: the chosen map reproduces the measured theta_sigma
  // of the fitted runs: chi2 below the 99 % quantile of chi2(dof), every run within 3 sigma.
  const lc::Dataset all =
      lc::LoadDataset(std::string(LODE_SOURCE_DIR) + "/data/envelopes_smoke.csv");
  const lc::Dataset d = lc::FilterByMuS(all, 0.3);
  const lc::LodeMapFit f = lc::FitLodeMap(d.rows, lc::FitOptions{});
  ASSERT_TRUE(f.ok) << f.error;
  std::printf("%s\n%s", lc::LodeMapBriefReport(f).c_str(), lc::LodeMapMarkdown(f).c_str());
  EXPECT_EQ(f.rows_fitted, 12);
  EXPECT_FALSE(f.map.IsIdentity());
  EXPECT_LT(f.chi2, Chi2Quantile(f.dof, 2.326));
  EXPECT_LT(f.max_abs_z, 3.0);
  // the identity is far off (chi2 > 500 for 12 runs)
  EXPECT_GT(f.candidates[0].estimate.chi2, 100.0);
  // pure shear is shifted towards compression by about the measured amount (-8 to -13 deg)
  const double g0 = f.map.ThetaStress(0.0, 0.1) / kDeg;
  EXPECT_LT(g0, -7.0);
  EXPECT_GT(g0, -15.0);
}

TEST(LodeMapFit, ModelFileCarriesTheMap) {
  const cst::LodeAngleMap truth = TruthMap();
  lc::Dataset d;
  d.path = "synthetic.csv";
  d.rows = Rows(&truth, false, 4);
  lc::FitOptions o;
  o.models = {cst::EnvelopeKind::kMn};
  o.cost_evaluations = 0;
  const lc::FitReport rep = lc::Fit(d, o);
  ASSERT_TRUE(rep.lode_map && rep.lode_map->ok);
  const std::string text = lc::ModelFileJson(rep.surfaces.front(), rep, "test");
  const cst::MaterialModel m = cst::ParseModelJson(text);
  EXPECT_EQ(m.tensorial.lode_map, cst::LodeMap::kPolynomial);
  const cst::TensorialLaw law = cst::MakeTensorialLaw(m);
  const auto r = law.Evaluate(cst::DeviatorFromLode(0.01, 0.0), 1.0);  // I = 0.01
  EXPECT_NEAR(r.lode_angle_stress, truth.ThetaStress(0.0, 0.01), 1e-7);
  EXPECT_NE(text.find("\"lode_map\""), std::string::npos);
  EXPECT_NE(rep.BriefReport().find("Lode map"), std::string::npos);
  EXPECT_NE(rep.FullReport().find("## Lode map"), std::string::npos);
  EXPECT_NE(rep.ToJson().find("\"lode_map\""), std::string::npos);
}
