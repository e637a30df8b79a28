// The 1σ bands of the fitted curves in the figures (lode/calibration/figures/bands.hpp): their
// half-width is the delta-method σ of `lode eval --uncertainty` (constitutive::MuUncertainty)
// from each fit's covariance, a fit without covariance has no band, a power law's band widens
// outside the data's I range, and μ(I) draws the shared-α fit with its own band.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <numbers>
#include <string>
#include <vector>

#include "lode/calibration/figures/bands.hpp"
#include "lode/calibration/figures/figure_spec.hpp"
#include "lode/calibration/figures/mu_s_groups.hpp"
#include "lode/calibration/figures/report_markdown.hpp"
#include "lode/calibration/figures/study_figures.hpp"
#include "lode/calibration/synthetic.hpp"
#include "lode/constitutive/model_file.hpp"
#include "lode/constitutive/uncertainty.hpp"

namespace lc = lode::calibration;
namespace lf = lode::calibration::figures;
namespace cst = lode::constitutive;

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

double Material(double i, double theta, bool) {
  return (0.3 + 0.6 * std::pow(i, 0.5)) * (1 - 0.1 * (1 + std::sin(3 * theta)));
}

// One material, four I in [0.003, 0.1], five θ_D and simple shear, with noise (seeded).
lc::Dataset Data() {
  lc::Dataset d;
  d.path = "bands.csv";
  lc::SyntheticDatasetOptions o;
  o.noise = true;
  o.relative_mu_stderr = 0.01;
  d.rows = lc::MakeSyntheticDataset(o, Material);
  return d;
}

std::vector<lf::MuSGroup> Groups(bool covariance = true,
                                 lc::FitProtocol protocol = lc::FitProtocol::kLeastSquares) {
  lc::FitOptions o;
  o.cost_evaluations = 0;
  o.compute_covariance = covariance;
  o.protocol = protocol;
  return lf::AnalyseDataset(Data(), o, true);
}

const lf::FigureSpec& Named(const std::vector<lf::FigureSpec>& figures, const std::string& name) {
  for (const auto& f : figures)
    if (f.name == name) return f;
  throw std::runtime_error("no figure " + name);
}

// Lines of a figure with this colour and line style ("" solid).
std::vector<const lf::FigureSeries*> Lines(const lf::FigureSpec& f, const std::string& color,
                                           const std::string& linestyle) {
  std::vector<const lf::FigureSeries*> out;
  for (const auto& s : f.series)
    if (s.style == "line" && !s.x.empty() && s.color == color && s.linestyle == linestyle)
      out.push_back(&s);
  return out;
}

double HalfWidth(const lf::FigureSeries& s, std::size_t i) {
  return 0.5 * (s.y_hi.at(i) - s.y_lo.at(i));
}

// The covariance of a 3-parameter power-law estimate under the DP separable model's names,
// built here from the estimate's matrix in the given index order.
cst::ParameterCovariance Cov(const std::vector<std::vector<double>>& c, const std::size_t idx[3]) {
  cst::ParameterCovariance out;
  out.parameters = {"mu_txc.mu_c", "mu_txc.A", "mu_txc.alpha"};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) out.matrix.push_back(c.at(idx[i]).at(idx[j]));
  return out;
}

const lc::RateLawFit& TxcLaw(const lc::FitReport& fit) {
  for (const auto& r : fit.rate_laws)
    if (!r.simple_shear && std::abs(r.lode_angle_rate_deg + 30.0) < 1e-9) return r;
  throw std::runtime_error("no TXC rate law");
}

// mu_of_I, TXC (colour C3): the solid curve is the TXC power law, its band the MuUncertainty
// σ of that law with the fit's covariance, at every point of the curve.
TEST(FigureBands, MuOfIBandIsTheDeltaMethodSigmaOfThePowerLawFit) {
  const auto groups = Groups();
  const auto& fit = *groups.at(0).fit;
  const auto figures = lf::BuildFigures(groups, nullptr, lf::FigureOptions{}, "");
  const auto solid = Lines(Named(figures, "mu_of_I_mus0.3"), "C3", "");
  ASSERT_EQ(solid.size(), 1u);
  const auto& line = *solid[0];
  const auto& law = TxcLaw(fit);
  ASSERT_EQ(law.estimate.covariance.size(), 3u);
  const std::size_t order[3] = {0, 1, 2};
  const auto cov = Cov(law.estimate.covariance, order);
  const auto model = cst::RheologyModel::Separable(cst::EnvelopeKind::kDp, law.law);
  ASSERT_EQ(line.y_lo.size(), line.x.size());
  ASSERT_EQ(line.y_hi.size(), line.x.size());
  for (std::size_t i = 0; i < line.x.size(); i += 7) {
    const auto u = cst::MuUncertainty(model, cov, line.x[i], 0.3);
    EXPECT_GT(u.stddev, 0.0);
    EXPECT_NEAR(HalfWidth(line, i), u.stddev, 1e-12 * u.mu) << "I = " << line.x[i];
    EXPECT_NEAR(0.5 * (line.y_hi[i] + line.y_lo[i]), line.y[i], 1e-12);  // centred on μ
    EXPECT_NEAR(line.y[i], law.law.Mu(line.x[i]), 1e-15);
  }
}

// The shared-α fit is drawn (dashed) for the irrotational flow types of mu_of_I and not for
// simple shear; its band is the σ of the (μ_c[k], A[k], α) block of the joint covariance.
TEST(FigureBands, MuOfIDrawsTheSharedAlphaFitWithItsBand) {
  const auto groups = Groups();
  const auto& fit = *groups.at(0).fit;
  ASSERT_TRUE(fit.joint_rate_law_ok);
  const auto& joint = fit.joint_rate_law;
  const auto figures = lf::BuildFigures(groups, nullptr, lf::FigureOptions{}, "");
  const auto& f = Named(figures, "mu_of_I_mus0.3");
  for (const char* color : {"C0", "C2", "C3"})  // TXE, pure shear, TXC
    EXPECT_EQ(Lines(f, color, "--").size(), 1u) << color;
  EXPECT_TRUE(Lines(f, "C1", "--").empty());  // simple shear is not in the shared-α fit
  bool keyed = false;
  for (const auto& s : f.series) keyed = keyed || s.label.find("shared-") != std::string::npos;
  EXPECT_TRUE(keyed);

  const auto dashed = Lines(f, "C3", "--");
  ASSERT_EQ(dashed.size(), 1u);
  const auto& line = *dashed[0];
  std::size_t k = joint.flow_types.size();
  for (std::size_t j = 0; j < joint.flow_types.size(); ++j)
    if (joint.flow_types[j].flow_type == TxcLaw(fit).flow_type) k = j;
  ASSERT_LT(k, joint.flow_types.size());
  const auto& law = joint.flow_types[k].law;
  EXPECT_EQ(law.alpha, joint.alpha);
  const std::size_t order[3] = {1 + 2 * k, 2 + 2 * k, 0};  // (μ_c[k], A[k], α)
  const auto cov = Cov(joint.estimate.covariance, order);
  const auto model = cst::RheologyModel::Separable(cst::EnvelopeKind::kDp, law);
  ASSERT_EQ(line.y_lo.size(), line.x.size());
  for (std::size_t i = 0; i < line.x.size(); i += 9) {
    EXPECT_NEAR(line.y[i], law.Mu(line.x[i]), 1e-15);
    const auto u = cst::MuUncertainty(model, cov, line.x[i], 0.0);
    EXPECT_NEAR(HalfWidth(line, i), u.stddev, 1e-12 * u.mu) << "I = " << line.x[i];
  }
}

// A power law's band is narrowest inside the data and wider beyond the largest measured I
// (the α and A terms grow with I^α); a constant band fails this.
TEST(FigureBands, PowerLawBandWidensOutsideTheDataRange) {
  const auto groups = Groups();
  const auto& g = groups.at(0);
  const auto figures = lf::BuildFigures(groups, nullptr, lf::FigureOptions{}, "");
  const auto solid = Lines(Named(figures, "mu_of_I_mus0.3"), "C3", "");
  ASSERT_EQ(solid.size(), 1u);
  const auto& line = *solid[0];
  const double imax = g.fit->inertial_number_max, imin = g.fit->inertial_number_min;
  double inside_min = INFINITY, at_imax = 0;
  for (std::size_t i = 0; i < line.x.size(); ++i) {
    if (line.x[i] >= imin && line.x[i] <= imax)
      inside_min = std::min(inside_min, HalfWidth(line, i));
    if (line.x[i] <= imax) at_imax = HalfWidth(line, i);
  }
  const double beyond = HalfWidth(line, line.x.size() - 1);  // at 1.5 × the largest I
  ASSERT_GT(line.x.back(), imax);
  EXPECT_GT(beyond, 1.2 * at_imax);
  EXPECT_GT(beyond, 2.0 * inside_min);
}

// Without covariance no curve has a band: y_lo/y_hi are empty (and absent from the JSON, not
// zero-width), no band key, and the legend names the curves drawn without one. (mu_of_theta
// with the least-squares envelopes: the paper protocol's one-parameter standard errors are
// propagated in closed form, covariance or not.)
TEST(FigureBands, NoCovarianceNoBand) {
  const auto groups = Groups(/*covariance=*/false);
  lf::FigureOptions options;
  options.protocol = lc::FitProtocol::kLeastSquares;
  const auto figures = lf::BuildFigures(groups, nullptr, options, "");
  for (const char* name : {"mu_of_I_mus0.3", "mu_of_theta_mus0.3"}) {
    const auto& f = Named(figures, name);
    bool no_band_key = false;
    for (const auto& s : f.series) {
      EXPECT_TRUE(s.y_lo.empty() && s.y_hi.empty()) << name << " " << s.label;
      EXPECT_NE(s.style, "band") << name;
      no_band_key = no_band_key || (s.style == "key" &&
                                    s.label.find("no band (no covariance)") != std::string::npos);
    }
    EXPECT_TRUE(no_band_key) << name;
  }
  const auto j = nlohmann::json::parse(lf::FigureSpecJson(figures, "/out", "png"));
  for (const auto& fig : j["figures"]) {
    if (fig["name"].get<std::string>().rfind("envelope_polar", 0) == 0) continue;  // paper
    for (const auto& s : fig["series"]) EXPECT_FALSE(s.contains("y_lo")) << fig["name"];
  }
  // The band helpers say "none" rather than σ = 0.
  const auto& law = TxcLaw(*groups.at(0).fit);
  EXPECT_TRUE(lf::RateLawCovariance(law).Empty());
  EXPECT_FALSE(lf::PowerLawBand(law.law, lf::RateLawCovariance(law), 0.01).has_value());
}

// Envelopes fitted at one I (mu_of_theta, least squares: Ceres covariance). DP's band is the
// standard error of μ_TXC (μ = μ_TXC at every θ); MC's is |∂μ/∂s| σ_s; WW's equals
// MuUncertainty of the equivalent constant-in-I separable WW model with the covariance mapped
// from (μ_TXC, Ψ) to (μ_TXC, μ_TXE = Ψ μ_TXC).
TEST(FigureBands, EnvelopeBandIsTheDeltaMethodOfTheEnvelopeFit) {
  const auto groups = Groups();
  const auto& g = groups.at(0);
  lf::FigureOptions options;
  options.protocol = lc::FitProtocol::kLeastSquares;
  const auto figures = lf::BuildFigures(groups, nullptr, options, "");
  const auto& f = Named(figures, "mu_of_theta_mus0.3");
  auto envelope = [&](cst::EnvelopeKind kind) -> const lc::EnvelopeFitAtI& {
    for (const auto& e : g.fit->envelopes)
      if (e.kind == kind && e.protocol == lc::FitProtocol::kLeastSquares &&
          e.inertial_number_target == g.inertial_bins.front())
        return e;
    throw std::runtime_error("no envelope");
  };
  // The first curve of each model colour is the lowest I.
  auto curve = [&](const char* color, const char* ls) { return Lines(f, color, ls).at(0); };

  const auto& dp = envelope(cst::EnvelopeKind::kDp);
  const auto* dp_line = curve("C0", ":");
  ASSERT_EQ(dp_line->y_lo.size(), dp_line->x.size());
  for (std::size_t i = 0; i < dp_line->x.size(); i += 10)
    EXPECT_NEAR(HalfWidth(*dp_line, i), dp.estimate.parameters[0].standard_error, 1e-9 * dp.mu_txc);

  const auto& mc = envelope(cst::EnvelopeKind::kMc);
  const auto* mc_line = curve("C1", "-");
  const double s = mc.sin_phi, se = mc.estimate.parameters[0].standard_error, h = 1e-6;
  ASSERT_GT(se, 0.0);
  for (std::size_t i = 3; i < mc_line->x.size(); i += 10) {
    const double th = mc_line->x[i] * kDeg;
    const double d =
        (cst::Envelope::MohrCoulomb(s + h).Mu(th) - cst::Envelope::MohrCoulomb(s - h).Mu(th)) /
        (2 * h);
    EXPECT_NEAR(HalfWidth(*mc_line, i), std::abs(d) * se, 1e-6 * std::abs(d) * se);
  }

  const auto& ww = envelope(cst::EnvelopeKind::kWw);
  ASSERT_EQ(ww.estimate.covariance.size(), 2u);
  const auto* ww_line = curve("C2", "--");
  const double m = ww.mu_txc, psi = ww.psi;
  const auto& c = ww.estimate.covariance;
  // J = ∂(μ_TXC, μ_TXE)/∂(μ_TXC, Ψ) = [[1, 0], [Ψ, μ_TXC]]; C' = J C Jᵀ.
  const double c00 = c[0][0], c01 = c[0][1], c11 = c[1][1];
  const double e00 = c00, e01 = psi * c00 + m * c01,
               e11 = psi * psi * c00 + 2 * psi * m * c01 + m * m * c11;
  cst::ParameterCovariance cov;
  cov.parameters = cst::SeparableParameterNames(
      cst::RheologyModel::SeparableWillamWarnke({m, 0.0, 1.0}, {psi * m, 0.0, 1.0}));
  cov.matrix.assign(36, 0.0);
  cov.matrix[0] = e00;
  cov.matrix[3] = cov.matrix[18] = e01;
  cov.matrix[21] = e11;
  const auto model = cst::RheologyModel::SeparableWillamWarnke({m, 0.0, 1.0}, {psi * m, 0.0, 1.0});
  for (std::size_t i = 0; i < ww_line->x.size(); i += 10) {
    const double th = ww_line->x[i] * kDeg;
    const auto u = cst::MuUncertainty(model, cov, 0.01, th);
    EXPECT_NEAR(ww_line->y[i], u.mu, 1e-12);
    EXPECT_NEAR(HalfWidth(*ww_line, i), u.stddev, 1e-6 * u.stddev) << "theta = " << th;
  }
}

// The polar figure (paper protocol): DP, MC, MN, LD have a band from their one standard error,
// WW from the closed-form covariance of (μ_TXC, Ψ); no curve is listed as drawn without one.
// At TXC the WW band is σ(μ_TXC) alone, at TXE it is σ(μ_TXE) = σ(Ψ μ_TXC).
TEST(FigureBands, PolarWwPaperProtocolBandFromTheClosedFormCovariance) {
  const auto groups = Groups();
  const auto figures = lf::BuildFigures(groups, nullptr, lf::FigureOptions{}, "");
  const auto& f = Named(figures, "envelope_polar_mus0.3");
  int with = 0;
  for (const auto& s : f.series) {
    EXPECT_NE(s.style, "key") << s.label;
    if (s.style != "line") continue;
    EXPECT_FALSE(s.y_lo.empty()) << s.label;
    with += s.y_lo.empty() ? 0 : 1;
  }
  EXPECT_EQ(with, 10);

  // Every paper-protocol WW fit of the report, against the measured μ_TXC and μ_TXE it uses.
  const auto paper = Groups(true, lc::FitProtocol::kPaper);
  const auto& g = paper.at(0);
  int checked = 0;
  for (const auto& ww : g.fit->envelopes) {
    if (ww.kind != cst::EnvelopeKind::kWw || ww.protocol != lc::FitProtocol::kPaper) continue;
    ASSERT_TRUE(ww.ok) << ww.error;
    ASSERT_EQ(ww.estimate.covariance.size(), 2u);
    const auto measured = std::find_if(g.psi.begin(), g.psi.end(), [&](const auto& m) {
      return m.inertial_number_target == ww.inertial_number_target;
    });
    ASSERT_NE(measured, g.psi.end());
    const auto at_txc = lf::EnvelopeBand(ww, -std::numbers::pi / 6);
    const auto at_txe = lf::EnvelopeBand(ww, std::numbers::pi / 6);
    ASSERT_TRUE(at_txc && at_txe);
    EXPECT_NEAR(at_txc->stddev, measured->mu_txc_stderr, 1e-9);
    EXPECT_NEAR(at_txe->stddev, measured->mu_txe_stderr, 1e-9);
    ++checked;
  }
  EXPECT_EQ(checked, 4);  // one per I
}

// A model file with parameter_covariance gets the band of `lode eval --uncertainty`; the same
// model without it gets none, and the report's caption says so.
TEST(FigureBands, ModelFileBandIsTheEvalUncertainty) {
  const auto groups = Groups();
  const auto& fit = *groups.at(0).fit;
  const auto* ww = fit.Surface(cst::EnvelopeKind::kWw);
  ASSERT_NE(ww, nullptr);
  ASSERT_TRUE(ww->ok);
  lf::ModelOverlay overlay{cst::ParseModelJson(lc::ModelFileJson(*ww, fit, "test")),
                           "model file (ww)", 0.3};
  ASSERT_FALSE(overlay.model.covariance.Empty());
  const auto figures = lf::BuildFigures(groups, &overlay, lf::FigureOptions{}, "");
  const auto& g = groups[0];
  auto check = [&](const lf::FigureSeries& line, auto point) {
    ASSERT_EQ(line.y_lo.size(), line.x.size());
    for (std::size_t i = 0; i < line.x.size(); i += 11) {
      const auto [I, th] = point(line.x[i]);
      const auto u = cst::MuUncertainty(overlay.model.rheology, overlay.model.covariance, I, th);
      EXPECT_NEAR(line.y[i], u.mu, 1e-14);
      EXPECT_GT(u.stddev, 0.0);
      EXPECT_NEAR(HalfWidth(line, i), u.stddev, 1e-12 * u.mu);
    }
  };
  // mu_of_I: the TXC curve (the labelled one) at the TXC rows' mean θ_σ.
  double theta_sum = 0;
  int n = 0;
  for (const auto& r : g.data.rows)
    if (!r.IsSimpleShear() && std::abs(r.lode_angle_rate_deg + 30.0) < 1e-9)
      theta_sum += r.lode_angle_stress_deg, ++n;
  const double theta_txc = theta_sum / n * kDeg;
  int curves = 0;
  for (const auto* line : Lines(Named(figures, "mu_of_I_mus0.3"), "0.2", ":")) {
    if (line->label != overlay.label) continue;
    check(*line, [&](double x) { return std::pair{x, theta_txc}; });
    ++curves;
  }
  // mu_of_theta: the lowest and highest I bin at their mean measured I.
  const auto lines = Lines(Named(figures, "mu_of_theta_mus0.3"), "0.2", ":");
  ASSERT_EQ(lines.size(), 2u);
  for (std::size_t b = 0; b < 2; ++b) {
    const double target = b == 0 ? g.inertial_bins.front() : g.inertial_bins.back();
    double sum = 0;
    int m = 0;
    for (const auto& bin : g.bins)
      if (bin.inertial_number_target == target)
        for (int i : bin.rows) sum += g.data.rows[static_cast<std::size_t>(i)].inertial_number, ++m;
    const double inertial = sum / m;
    check(*lines[b], [&](double x) { return std::pair{inertial, x * kDeg}; });
    ++curves;
  }
  EXPECT_EQ(curves, 3);

  lf::ModelOverlay bare = overlay;
  bare.model.covariance = {};
  const auto plain = lf::BuildFigures(groups, &bare, lf::FigureOptions{}, "");
  for (const auto* line : Lines(Named(plain, "mu_of_I_mus0.3"), "0.2", ":"))
    EXPECT_TRUE(line->y_lo.empty());
  bool named = false;
  for (const auto& s : Named(plain, "mu_of_I_mus0.3").series)
    named = named || (s.style == "key" && s.label.find("model file") != std::string::npos);
  EXPECT_TRUE(named);

  lc::Dataset d = Data();
  lf::ReportInputs in;
  in.dataset = &d;
  in.groups = &groups;
  in.overlay = &bare;
  in.figure_files = {"figures/mu_of_I_mus0.3.png", "figures/envelope_polar_mus0.3.png"};
  const std::string md = lf::ReportMarkdown(in);
  EXPECT_NE(md.find("it has no parameter_covariance, so it is drawn without band"),
            std::string::npos);
  in.overlay = &overlay;
  EXPECT_NE(lf::ReportMarkdown(in).find("with the 1σ band of its parameter_covariance"),
            std::string::npos);
}

TEST(FigureSpecJson, WritesBandEdgesAndDropsNonFiniteOnes) {
  lf::FigureSpec f;
  f.name = "x";
  lf::FigureSeries s;
  s.style = "line";
  s.x = {1, 2, 3};
  s.y = {1, 2, 3};
  s.y_lo = {0.9, NAN, 2.9};
  s.y_hi = {1.1, 2.1, 3.1};
  f.series.push_back(s);
  lf::FigureSeries key;  // the legend's key for the shading: a band without points
  key.style = "band";
  key.label = "shaded";
  f.series.push_back(key);
  const auto j = nlohmann::json::parse(lf::FigureSpecJson({f}, "/out", "png"));
  const auto& js = j["figures"][0]["series"][0];
  EXPECT_EQ(js["x"], (std::vector<double>{1, 3}));
  EXPECT_EQ(js["y_lo"], (std::vector<double>{0.9, 2.9}));
  EXPECT_EQ(js["y_hi"], (std::vector<double>{1.1, 3.1}));
  const auto& jk = j["figures"][0]["series"][1];
  ASSERT_TRUE(jk.contains("y2"));  // plot.py reads a band's y2
  EXPECT_TRUE(jk["y2"].empty());
}

}  // namespace
