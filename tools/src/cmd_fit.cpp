// `lode fit`: calibrate the rate law and the five envelope models against a dataset, print the
// brief report table, write the model file (constitutive library format, `lode eval --model-file`
// reads it) and optionally the full report (Markdown) and a JSON report.
//
// Which model goes into --out: with --tolerance, the cheapest model that meets it over the
// scene's (I, θ_σ) range (refitted on the runs in that range, least squares); if none meets it,
// the most accurate one, with a warning on stderr. Without --tolerance, the best-ranked surface.
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "cli_grammar.hpp"
#include "command.hpp"
#include "lode/calibration/dataset.hpp"
#include "lode/calibration/fit.hpp"
#include "lode/constitutive/envelope.hpp"
#include "lode/constitutive/file_io.hpp"

namespace {

using lode::tools::UsageError;
namespace cal = lode::calibration;
namespace con = lode::constitutive;

struct FitCliOptions {
  std::string data;
  std::string models = "dp,mc,ww,mn,ld";
  std::string protocol = "least-squares";
  double tolerance_pct = 0.0;
  double i_min = 0.0;
  double i_max = 1e300;
  double theta_min_deg = -30.0;
  double theta_max_deg = 30.0;
  double mu_s = -1.0;
  std::string robust = "none";
  std::string lode_map_criterion = "bic";
  bool no_lode_map = false;
  bool lode_map_simple_shear = false;
  bool allow_missing_sidecar = false;
  bool allow_warnings = false;
  bool verbose = false;
  std::string rate_law = "power";
  std::string criterion = "aic";
  double well_posed_min = 0.0;
  double well_posed_max = 0.0;
  std::string out;
  std::string report;
  std::string json;
};

void WriteFile(const std::string& path, const std::string& text) {
  lode::io::WriteFileAtomic(path, text);
}

void RunFit(const FitCliOptions& c) {
  cal::FitOptions o;
  o.models.clear();
  for (const std::string& m : lode::io::SplitList(c.models)) {
    try {
      o.models.push_back(con::EnvelopeKindFromString(m));
    } catch (const std::invalid_argument&) {
      throw UsageError("--models: unknown model '" + lode::io::Excerpt(m) +
                       "' (valid: dp, mc, ww, mn, ld)");
    }
  }
  try {
    o.protocol = cal::FitProtocolFromString(c.protocol);
  } catch (const std::invalid_argument& e) {
    throw UsageError(std::string("--protocol: ") + e.what());
  }
  if (c.robust == "huber") {
    o.robust_loss = cal::RobustLoss::kHuber;
  } else if (c.robust == "cauchy") {
    o.robust_loss = cal::RobustLoss::kCauchy;
  } else if (c.robust != "none") {
    throw UsageError("--robust-loss: must be none, huber or cauchy");
  }
  if (c.tolerance_pct < 0) throw UsageError("--tolerance: must be > 0 (percent)");
  o.allow_warnings = c.allow_warnings;
  if (c.rate_law == "auto") {
    o.surface_law_by_criterion = true;
  } else {
    try {
      o.surface_rate_law = con::RateLawKindFromString(c.rate_law);
    } catch (const std::invalid_argument&) {
      throw UsageError("--rate-law: must be power, jop or auto");
    }
  }
  try {
    o.criterion = cal::InformationCriterionFromString(c.criterion);
  } catch (const std::invalid_argument&) {
    throw UsageError("--criterion: must be aic or bic");
  }
  if (c.well_posed_min != 0.0 || c.well_posed_max != 0.0) {
    if (!(c.well_posed_min > 0 && c.well_posed_max > c.well_posed_min)) {
      throw UsageError("--well-posed-min/--well-posed-max: need 0 < min < max");
    }
    o.well_posed_min = c.well_posed_min;
    o.well_posed_max = c.well_posed_max;
  }
  if (c.lode_map_criterion != "bic" && c.lode_map_criterion != "aic") {
    throw UsageError("--lode-map-criterion: must be bic or aic");
  }
  o.fit_lode_map = !c.no_lode_map;
  o.lode_map_criterion = c.lode_map_criterion;
  o.lode_map_include_simple_shear = c.lode_map_simple_shear;
  cal::SceneRange range;
  range.inertial_number_min = c.i_min;
  range.inertial_number_max = c.i_max;
  range.lode_angle_min_deg = c.theta_min_deg;
  range.lode_angle_max_deg = c.theta_max_deg;
  std::string err;
  if (!range.IsValid(&err)) throw UsageError("scene range: " + err);

  lode::io::ProbeOutput(c.out);
  if (!c.report.empty()) lode::io::ProbeOutput(c.report);
  if (!c.json.empty()) lode::io::ProbeOutput(c.json);
  cal::DatasetLoadOptions lo;
  lo.require_sidecar = !c.allow_missing_sidecar;
  cal::Dataset data = cal::LoadDataset(c.data, lo);
  const auto mus = cal::DistinctMuS(data);
  if (c.mu_s >= 0) {
    data = cal::FilterByMuS(data, c.mu_s);
    if (data.rows.empty()) throw UsageError("--mu-s: no runs with that mu_s in " + c.data);
  } else if (mus.size() > 1) {
    std::string list;
    for (double m : mus) {
      char buf[32];
      std::snprintf(buf, sizeof buf, "%g", m);
      list += (list.empty() ? "" : ", ") + std::string(buf);
    }
    throw UsageError(c.data + " holds several mu_s (" + list + "): choose one with --mu-s");
  }
  cal::FitReport rep = cal::Fit(data, o);
  const cal::SurfaceFit* chosen = nullptr;
  if (c.tolerance_pct > 0) {
    rep.selection = cal::SelectModel(data, o, c.tolerance_pct, range);
    rep.has_selection = true;
    // The fallback (no model meets the tolerance) is written only without fit warnings, or
    // with --allow-warnings.
    if (rep.selection.surface.ok && (rep.selection.ok || c.allow_warnings ||
                                     rep.selection.surface.estimate.BlockingWarnings() == 0)) {
      chosen = &rep.selection.surface;
    }
    if (!rep.selection.ok)
      std::fprintf(stderr, "lode fit: warning: %s\n", rep.selection.reason.c_str());
  } else {
    // The best-ranked surface without a fit warning (any, with --allow-warnings).
    for (auto k : rep.ranking) {
      const cal::SurfaceFit* s = rep.Surface(k);
      if (c.allow_warnings || s->estimate.BlockingWarnings() == 0) {
        chosen = s;
        break;
      }
    }
  }
  std::fputs(rep.BriefReport().c_str(), stdout);
  if (c.verbose) std::fputs(("Solvers:\n" + rep.SolverLog()).c_str(), stdout);
  if (!chosen) {
    throw std::runtime_error(
        rep.ranking.empty()
            ? "no model could be fitted; nothing written to " + c.out
            : "every fitted model has a warning (listed above); nothing written to " + c.out +
                  " (--allow-warnings writes the best-ranked one anyway)");
  }
  WriteFile(c.out, cal::ModelFileJson(*chosen, rep, lode::tools::Invocation()));
  std::printf("model file: %s (%s, %s; %s)\n", c.out.c_str(),
              std::string(con::ToString(chosen->kind)).c_str(),
              std::string(cal::ToString(chosen->protocol)).c_str(),
              chosen->estimate.BlockingWarnings() == 0
                  ? (chosen->estimate.warnings.empty() ? "no fit warning"
                                                       : "ill-posed somewhere, see above")
                  : (std::to_string(chosen->estimate.warnings.size()) +
                     " fit warning(s), written because of --allow-warnings")
                        .c_str());
  if (!c.report.empty()) {
    WriteFile(c.report, rep.FullReport() + "\nCommand: `" + lode::tools::Invocation() + "`\n");
    std::printf("report: %s\n", c.report.c_str());
  }
  if (!c.json.empty()) {
    WriteFile(c.json, rep.ToJson());
    std::printf("json report: %s\n", c.json.c_str());
  }
}

void Setup(CLI::App& parent) {
  auto opts = std::make_shared<FitCliOptions>();
  CLI::App* cmd = parent.add_subcommand(
      "fit",
      "Calibrate the rate law and the DP, MC, WW, MN, LD envelope models against a dataset; "
      "print the report table and write a model file");
  cmd->add_option("--data", opts->data, "dataset CSV (with its .json sidecar)")
      ->required()
      ->check(lode::tools::InputFile());
  cmd->add_option("--models", opts->models, "comma-separated models to fit (dp,mc,ww,mn,ld)")
      ->capture_default_str();
  cmd->add_option("--protocol", opts->protocol,
                  "surface protocol: paper (through mu_TXC [and Psi for WW]) or least-squares")
      ->capture_default_str();
  cmd->add_option("--tolerance", opts->tolerance_pct,
                  "model selection: max relative error of mu in percent; --out gets the cheapest "
                  "model meeting it over the scene range");
  cmd->add_option("--i-min", opts->i_min, "scene range: smallest inertial number");
  cmd->add_option("--i-max", opts->i_max, "scene range: largest inertial number");
  cmd->add_option("--theta-min-deg", opts->theta_min_deg,
                  "scene range: smallest stress Lode angle [deg] (-30 = TXC)")
      ->capture_default_str();
  cmd->add_option("--theta-max-deg", opts->theta_max_deg,
                  "scene range: largest stress Lode angle [deg] (+30 = TXE)")
      ->capture_default_str();
  cmd->add_option("--mu-s", opts->mu_s, "fit only the runs with this interparticle friction");
  cmd->add_option("--robust-loss", opts->robust, "none, huber or cauchy (scale 3 standard errors)")
      ->capture_default_str();
  cmd->add_option("--lode-map-criterion", opts->lode_map_criterion,
                  "information criterion choosing the Lode map theta_sigma = g(theta_D; I): bic or "
                  "aic")
      ->capture_default_str();
  cmd->add_flag("--no-lode-map", opts->no_lode_map,
                "do not fit the Lode map (the model file keeps theta_sigma = theta_D)");
  cmd->add_flag("--lode-map-simple-shear", opts->lode_map_simple_shear,
                "fit the Lode map to the simple-shear runs too (by default they are a check)");
  cmd->add_flag("--allow-missing-sidecar", opts->allow_missing_sidecar,
                "accept a dataset without its metadata sidecar");
  cmd->add_flag("--allow-warnings", opts->allow_warnings,
                "let model selection pick a fit with a diagnostic warning (at a bound, "
                "|corr| > 0.99, relative stderr > 50 %, chi2 outside its 0.1-99.9 % quantiles, "
                "not converged, no covariance, ill-posed)");
  cmd->add_option("--rate-law", opts->rate_law,
                  "law of mu_TXC(I) (and mu_TXE(I)) in the surfaces and the model file: power "
                  "(mu_c + A I^alpha), jop (mu_1 + (mu_2 - mu_1)/(1 + I_0/I)) or auto (both, "
                  "chosen by --criterion)")
      ->capture_default_str();
  cmd->add_option("--criterion", opts->criterion,
                  "information criterion choosing between rate laws: aic or bic")
      ->capture_default_str();
  cmd->add_flag("--verbose", opts->verbose,
                "print every fit's solver account (Ceres BriefReport, NLopt result)");
  cmd->add_option("--well-posed-min", opts->well_posed_min,
                  "constrain every fit to be well-posed (Barker et al. 2015) for I in "
                  "[--well-posed-min, --well-posed-max]");
  cmd->add_option("--well-posed-max", opts->well_posed_max, "see --well-posed-min");
  cmd->add_option("--out", opts->out, "model file to write (lode.model JSON)")->required();
  cmd->add_option("--report", opts->report, "full report (Markdown) to write");
  cmd->add_option("--json", opts->json, "machine-readable report (JSON) to write");
  cmd->callback([opts] { RunFit(*opts); });
}

LODE_REGISTER_COMMAND(Setup, 40);

}  // namespace
