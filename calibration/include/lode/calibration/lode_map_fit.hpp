#pragma once
// Calibration of the non-codirectional flow rule theta_sigma = g(theta_D; I)
// (constitutive/lode_map.hpp; docs/calibration.md "Lode map", docs/conventions.md §5).
//
// The form: x_sigma = x_D + (1 - x_D^2) sum_{k < terms} (c_k + d_k ell) x_D^k, x = sin 3 theta,
// ell = ln(clamp(I, I_min, I_max)/I_ref) with [I_min, I_max] the range of the fitted runs and
// I_ref their geometric mean; d_k = 0 for k >= log_terms.
//
// Data: the irrotational, non-axisymmetric runs (|theta_D| < 30 deg): the measured theta_sigma
// with its block standard error against the imposed theta_D (exact, no error) and the measured
// I. Residual r = (theta_model - theta_sigma)/se. TXC and TXE runs carry no information about
// the coefficients (the form fixes them) and simple-shear runs are a rotational flow the law
// does not distinguish from pure shear: both are reported as checks (residuals in units of
// their standard errors), not fitted (FitOptions::lode_map_include_simple_shear fits the
// latter too).
//
// Candidates (nested): identity (0 parameters) and terms = 1, 2, 3 with log_terms = 0, 1 or
// terms (at most rows - 1 parameters); each is a bounded Ceres fit (|c_k| <= 3, |d_k| <= 1,
// from 0). A candidate whose fitted map is not monotone over [I_min, I_max] is refused. The
// chosen one minimises the criterion (FitOptions::lode_map_criterion): BIC = chi2 + k ln n
// (default) or AIC = chi2 + 2k.

#include <memory>
#include <string>
#include <vector>

#include "lode/calibration/dataset.hpp"
#include "lode/calibration/fit.hpp"
#include "lode/constitutive/lode_map.hpp"

namespace lode::calibration {

struct LodeMapResidual {
  int source_line = 0;
  std::string flow_type;  // DatasetRow::Flow().DatasetKey()
  bool simple_shear = false;
  bool axisymmetric = false;
  bool fitted = false;
  double inertial_number = 0.0;
  double lode_angle_rate_deg = 0.0;
  double lode_angle_stress_deg = 0.0;         // measured
  double lode_angle_stress_stderr_deg = 0.0;  // as used (floored at 1e-6 rad)
  double model_deg = 0.0;                     // g(theta_D; I)
  double z = 0.0;                             // (measured - model)/stderr
};

struct LodeMapCandidate {
  std::string name;  // e.g. "terms 2, log-I terms 1"
  int terms = 0;
  int log_terms = 0;
  int parameters = 0;
  bool ok = false;
  std::string note;            // why refused (ok == false)
  ParameterEstimate estimate;  // c0.., d0..
  double aic = 0.0;
  double bic = 0.0;
  constitutive::LodeAngleMap map;
};

struct LodeMapFit {
  bool ok = false;
  std::string error;      // why no map could be fitted (ok == false)
  std::string criterion;  // "bic" or "aic"
  int rows_fitted = 0;
  std::vector<LodeMapCandidate> candidates;  // identity first
  int chosen = -1;                           // index into candidates
  constitutive::LodeAngleMap map;            // the chosen map (identity: terms = 0)
  double chi2 = 0.0;                         // of the chosen map over the fitted runs
  int dof = 0;
  double ReducedChi2() const;
  double max_abs_z = 0.0;  // over the fitted runs
  // Checks on the runs not fitted: chi2 and count.
  double chi2_axisymmetric = 0.0;
  int rows_axisymmetric = 0;
  double chi2_simple_shear = 0.0;
  int rows_simple_shear = 0;
  std::vector<LodeMapResidual> residuals;  // every ok run, dataset order
};

// Throws nothing for data that cannot be fitted: ok == false with the reason.
LodeMapFit FitLodeMap(const std::vector<DatasetRow>& rows, const FitOptions& options);

std::string LodeMapBriefReport(const LodeMapFit& fit);  // lines for `lode fit`'s table
std::string LodeMapMarkdown(const LodeMapFit& fit);     // a section of the full report
std::string LodeMapJsonText(const LodeMapFit& fit);     // a JSON object (report, provenance)

}  // namespace lode::calibration
