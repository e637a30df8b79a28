#pragma once
// Calibration of the rate law and the five stress-envelope models against a DEM dataset
// (docs/conventions.md §5, issue 6, docs/reference/envelopes.md §2.2, §6, §8).
//
// What is fitted (all weighted by the dataset's standard errors, residual r = (μ_model − μ)/se):
//   1. Rate law μ = μ_c + A I^α per flow type (simple shear is its own flow type), and jointly
//      over the irrotational flow types with a θ-dependent A (and μ_c) and one shared α.
//      α is the hard parameter (the source says so): for fixed α the problem is linear in
//      (μ_c, A), so NLopt searches the profiled cost over α globally (DIRECT-L on log α, then a
//      local polish), and Ceres refines all parameters and gives their covariance.
//   2. Each envelope model at each I bin (rows grouped by inertial_number_target):
//        paper protocol: DP = μ_TXC; MC/MN/LD through s = sin φ from μ_TXC; WW from μ_TXC and
//        Ψ = μ_TXE/μ_TXC (the measured values of the TXC and TXE flows, θ_D = ∓30°, by the
//        rule of measured_psi.hpp that lode report's Ψ(I) shares);
//        least squares over all θ: Ceres with bounds (0 ≤ s ≤ 0.999, μ_TXC > 0, ½ ≤ Ψ ≤ 1).
//   3. The joint μ(I, θ) surface per model: the envelope's parameters as functions of I
//      (RheologyModel::Separable: μ_TXC(I) power law; WW: μ_TXC(I) and μ_TXE(I)). The paper
//      protocol fits the power laws to the TXC (and TXE) rows (envelopes.md §8 step 3); least
//      squares fits all parameters to every row at once.
//
// Which Lode angle: every envelope/surface residual uses the *measured stress* Lode angle θ_σ
// (lode_angle_stress_deg), never θ_D. Simple-shear rows (θ_D = 0 by definition) enter envelope
// and surface fits by their measured θ_σ; for the rate law they are a separate flow type. The
// paper protocol reads μ_TXC (μ_TXE) from the rows of the θ_D = −30° (+30°) flow, whose θ_σ is
// close to (not exactly) ∓30°; the fitted envelope then has exactly that μ at θ = ∓π/6.
//
// Uncertainty: Ceres covariance of the parameters (unscaled: the weights are taken as true
// standard errors; reduced χ² is reported so that a misfit shows), correlations, and the
// standard error of a predicted μ(I, θ) by linear propagation (SurfaceFit::Predict).

#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "lode/calibration/dataset.hpp"
#include "lode/constitutive/envelope.hpp"
#include "lode/constitutive/rate_law.hpp"
#include "lode/constitutive/well_posedness.hpp"

namespace lode::calibration {

using constitutive::EnvelopeKind;

enum class FitProtocol { kPaper, kLeastSquares };
std::string_view ToString(FitProtocol protocol);           // "paper" | "least-squares"
FitProtocol FitProtocolFromString(std::string_view name);  // throws std::invalid_argument

enum class RobustLoss { kNone, kHuber, kCauchy };

// Information criterion that chooses between rate laws: AIC = χ² + 2k, BIC = χ² + k ln n
// (Gaussian errors with the stated standard errors, k parameters, n points; the constant
// terms are the same for every law and dropped).
enum class InformationCriterion { kAic, kBic };
std::string_view ToString(InformationCriterion c);                           // "AIC" | "BIC"
InformationCriterion InformationCriterionFromString(std::string_view name);  // aic | bic

using constitutive::RateLawKind;

struct FitOptions {
  std::vector<EnvelopeKind> models{EnvelopeKind::kDp, EnvelopeKind::kMc, EnvelopeKind::kWw,
                                   EnvelopeKind::kMn, EnvelopeKind::kLd};
  // Protocol of the joint surfaces (the model files). Per-I envelope fits report both.
  FitProtocol protocol = FitProtocol::kLeastSquares;

  // Ceres stopping rules. Defaults are tight enough to recover noise-free parameters to 1e-8
  // relative (Ceres' own defaults stop near 1e-6).
  double function_tolerance = 1e-15;
  double gradient_tolerance = 1e-15;
  double parameter_tolerance = 1e-14;
  int max_iterations = 500;

  RobustLoss robust_loss = RobustLoss::kNone;
  double robust_scale = 3.0;  // in standard errors

  // Weights: se = max(mu_stderr, min_relative_stderr · μ) so a zero error cannot blow up.
  double min_relative_stderr = 1e-6;

  // Power-law search range for α and the number of NLopt global evaluations.
  double alpha_min = 0.02;
  double alpha_max = 4.0;
  int alpha_global_evaluations = 200;
  // Jop law μ_1 + (μ_2 − μ_1)/(1 + I_0/I): search range of I_0 (same NLopt scheme as α).
  double i0_min = 1e-5;
  double i0_max = 100.0;

  // Rate laws fitted per flow type (and jointly); the information criterion chooses one and
  // the reports say which and why.
  std::vector<RateLawKind> rate_laws{RateLawKind::kPower, RateLawKind::kJop};
  InformationCriterion criterion = InformationCriterion::kAic;
  // The I-law of the μ(I, θ) surfaces (the model files): power (the source study's, the
  // default for reproduction) or jop; with surface_law_by_criterion, each envelope model is
  // fitted with both and the criterion picks one.
  RateLawKind surface_rate_law = RateLawKind::kPower;
  bool surface_law_by_criterion = false;

  // Rows whose inertial_number_target agree to this relative tolerance form one I bin.
  double inertial_bin_tolerance = 1e-6;

  bool compute_covariance = true;

  // Diagnostics (diagnostics.hpp): each fit gets a named warning when a parameter is at a
  // bound (within bound_tolerance · max(1, |bound|)), |correlation| > correlation_limit, a
  // relative standard error > relative_stderr_limit, χ² outside the [chi2_quantile,
  // 1 − chi2_quantile] quantiles of the χ² distribution with the fit's dof, or Ceres did not
  // converge.
  double bound_tolerance = 1e-8;
  double correlation_limit = 0.99;
  double relative_stderr_limit = 0.5;
  double chi2_quantile = 0.001;
  // Model selection (SelectModel, `lode fit` without --tolerance) skips fits with a warning
  // unless this is set.
  bool allow_warnings = false;

  // Well-posedness (Barker et al. 2015, well_posedness.hpp): when well_posed_min <
  // well_posed_max, every rate law and surface is fitted under a penalty that keeps it
  // well-posed on [well_posed_min, well_posed_max] (checked at well_posed_points points,
  // log-spaced, at TXC, pure shear and TXE for the surfaces).
  double well_posed_min = 0.0;
  double well_posed_max = 0.0;
  int well_posed_points = 41;
  bool ConstrainWellPosed() const { return well_posed_max > well_posed_min && well_posed_min > 0; }

  // The Lode map theta_sigma = g(theta_D; I) (lode_map_fit.hpp): whether to fit it, the
  // information criterion that chooses its form ("bic" or "aic"), and whether simple-shear
  // runs are fitted too (by default they are a reported check).
  bool fit_lode_map = true;
  std::string lode_map_criterion = "bic";
  bool lode_map_include_simple_shear = false;
  // Evaluations used to time each model (cost per evaluation); 0 skips the timing.
  int cost_evaluations = 20000;

  bool IsValid(std::string* error) const;
};

// Thrown for input that cannot be fitted (a single I, a single θ, no TXC run, ...). The message
// names the data (file:line of a row where it helps) and what is missing.
class FitError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A named diagnostic of one fit (FitOptions documents the thresholds).
enum class FitWarningKind {
  kAtBound,              // a parameter sits on a bound of the search box
  kHighCorrelation,      // |correlation| of two parameters above the limit
  kLargeRelativeStderr,  // standard error above the limit times |value|
  kChi2TooLow,           // χ² below the lower quantile: errors overestimated or overfit
  kChi2TooHigh,          // χ² above the upper quantile: the model misses the data
  kNotConverged,         // the solver stopped without meeting its tolerances
  kNoCovariance,         // the Jacobian is rank deficient: some parameter is not identified
  kIllPosed,             // the law is ill-posed (Barker et al. 2015) somewhere in a range
};
std::string_view ToString(FitWarningKind kind);  // "at_bound", "high_correlation", ...

struct FitWarning {
  FitWarningKind kind = FitWarningKind::kAtBound;
  std::string message;  // names the parameter(s) and the numbers
};
// Warnings that keep a fit out of model selection (every kind but ill_posed: the μ(I) laws
// fitted to DEM data are commonly ill-posed at small I, which the reports state; a well-posed
// law is obtained with FitOptions::well_posed_min/max).
bool BlocksSelection(FitWarningKind kind);

struct FittedParameter {
  std::string name;
  double value = 0.0;
  double standard_error = std::numeric_limits<double>::quiet_NaN();  // NaN when not computed
};

struct ParameterEstimate {
  std::vector<FittedParameter> parameters;
  std::vector<std::vector<double>> covariance;   // empty when not computed
  std::vector<std::vector<double>> correlation;  // empty when not computed
  double chi2 = 0.0;                             // Σ r², r = (μ_model − μ)/se
  int dof = 0;                                   // rows − parameters
  double ReducedChi2() const {
    return dof > 0 ? chi2 / dof : std::numeric_limits<double>::quiet_NaN();
  }
  bool converged = false;
  int iterations = 0;
  // The search box (±inf where unbounded; empty when the fit had none, e.g. a closed form).
  std::vector<double> lower;
  std::vector<double> upper;
  std::vector<FitWarning> warnings;  // set by Diagnose (diagnostics.hpp)
  int BlockingWarnings() const;      // warnings with BlocksSelection(kind)
  // The solvers' own account: Ceres' Summary::BriefReport() and NLopt's result, one per line.
  std::string solver_log;
  const FittedParameter& operator[](const std::string& name) const;  // throws if absent
  double Value(const std::string& name) const { return (*this)[name].value; }
};

// Misfit over a set of rows (μ units; pct values are relative to the measured μ_TXC, which for
// equal P is the same as relative to σ_TXC = μ_TXC P).
struct Misfit {
  int rows = 0;
  double rms_error = 0.0;  // sqrt(mean (μ_model − μ)²)
  double max_error = 0.0;  // max |μ_model − μ|
  double rms_error_pct_txc = std::numeric_limits<double>::quiet_NaN();  // 100 rms/μ_TXC
  double max_error_pct_txc = std::numeric_limits<double>::quiet_NaN();
  double max_relative_error_pct = 0.0;  // max 100 |μ_model − μ|/μ over the rows
};

// ---- 1. rate law ---------------------------------------------------------------------------

// μ = μ_1 + (μ_2 − μ_1)/(1 + I_0/I) fitted to one flow type (Jop, Forterre & Pouliquen 2006).
struct JopFit {
  bool ok = false;
  std::string error;  // why not fitted (ok == false)
  constitutive::JopLaw law;
  ParameterEstimate estimate;  // mu_1, delta_mu (= mu_2 − mu_1), I_0
  Misfit misfit;
  std::vector<constitutive::InertialRange> well_posed;
  double aic = std::numeric_limits<double>::quiet_NaN();
  double bic = std::numeric_limits<double>::quiet_NaN();
};

struct RateLawFit {
  std::string flow_type;  // DatasetRow::Flow().DatasetKey()
  bool simple_shear = false;
  double lode_angle_rate_deg = 0.0;         // θ_D
  double lode_angle_stress_deg_mean = 0.0;  // mean measured θ_σ of the rows
  int distinct_inertial_numbers = 0;
  constitutive::PowerLaw law;
  ParameterEstimate estimate;  // mu_c, A, alpha
  Misfit misfit;
  // Measured I range of the rows and the I ranges (within [1e-6, 10]) where the law is
  // well-posed by Barker et al. (2015) (set by Fit).
  double inertial_number_min = 0.0;
  double inertial_number_max = 0.0;
  std::vector<constitutive::InertialRange> well_posed;
  // Information criteria of the power law (above) and the Jop law, and the choice.
  double aic = std::numeric_limits<double>::quiet_NaN();
  double bic = std::numeric_limits<double>::quiet_NaN();
  JopFit jop;  // ok == false when not asked for (FitOptions::rate_laws) or not fitted
  RateLawKind chosen = RateLawKind::kPower;
  std::string choice;  // e.g. "jop: AIC 12.1 < 15.3 (power)"
};

// μ = μ_c(θ_k) + A(θ_k) I^α with one α over the irrotational flow types k (kind power), or
// μ = μ_1(θ_k) + Δμ(θ_k) I/(I + I_0) with one I_0 (kind jop; flow_types[k].jop holds the laws).
struct JointRateLawFit {
  RateLawKind kind = RateLawKind::kPower;
  double alpha = 0.0;  // the shared parameter: α (power) or I_0 (jop)
  double alpha_stderr = std::numeric_limits<double>::quiet_NaN();
  double aic = std::numeric_limits<double>::quiet_NaN();
  double bic = std::numeric_limits<double>::quiet_NaN();
  std::vector<RateLawFit> flow_types;  // law.alpha == alpha; estimate holds mu_c, A of each
  ParameterEstimate estimate;          // alpha, then mu_c[k], A[k]
  Misfit misfit;
  // The per-flow-type model (nodes at the mean measured θ_σ of each flow type); power only
  // (throws std::logic_error for jop: the per-flow-type form has power laws).
  constitutive::RheologyModel Model() const;
};

// Fits μ = μ_c + A I^α to (I, μ, se) points. Throws FitError with fewer than 3 distinct I.
RateLawFit FitPowerLaw(const std::vector<double>& inertial_numbers, const std::vector<double>& mu,
                       const std::vector<double>& stderrs, const FitOptions& options);
// Fits the Jop law to (I, μ, se) points (ok == true, or FitError with fewer than 3 distinct I).
JopFit FitJopLaw(const std::vector<double>& inertial_numbers, const std::vector<double>& mu,
                 const std::vector<double>& stderrs, const FitOptions& options);
// AIC/BIC of a fit with k parameters to n points.
double InformationCriterionValue(InformationCriterion c, double chi2, int parameters, int points);
// Sets fit->chosen and fit->choice from the criterion: the law with the smaller value among
// those without a fit warning (all of them, with options.allow_warnings or when every law has
// a warning, which the choice then says).
void ChooseRateLaw(RateLawFit* fit, const FitOptions& options);

// ---- 2. envelope at one I ------------------------------------------------------------------

struct EnvelopeFitAtI {
  EnvelopeKind kind = EnvelopeKind::kDp;
  FitProtocol protocol = FitProtocol::kPaper;
  double inertial_number_target = 0.0;
  double inertial_number = 0.0;  // mean measured I of the bin
  int rows = 0;
  bool ok = false;
  std::string error;  // why the fit is missing (ok == false), e.g. "no TXC run"
  // Valid when ok:
  double mu_txc = 0.0;
  double psi = 1.0;
  double sin_phi = std::numeric_limits<double>::quiet_NaN();  // MC/MN/LD
  ParameterEstimate estimate;  // DP: mu_txc; MC/MN/LD: sin_phi; WW: mu_txc, psi
  Misfit misfit;
  double mu_txc_measured = std::numeric_limits<double>::quiet_NaN();
  double mu_txe_measured = std::numeric_limits<double>::quiet_NaN();
  double mu_txe_predicted = std::numeric_limits<double>::quiet_NaN();
  double psi_measured = std::numeric_limits<double>::quiet_NaN();
  double psi_predicted = std::numeric_limits<double>::quiet_NaN();
  constitutive::Envelope Envelope() const;  // throws std::logic_error if !ok
};

// ---- 3. joint surface ----------------------------------------------------------------------

struct Prediction {
  double mu = 0.0;
  double standard_error = 0.0;  // linear propagation of the parameter covariance
};

struct SurfaceFit {
  EnvelopeKind kind = EnvelopeKind::kDp;
  FitProtocol protocol = FitProtocol::kLeastSquares;
  // The I-law of μ_TXC(I) (and μ_TXE(I)); parameters named by it (power: mu_c, A, alpha;
  // jop: mu_1, delta_mu, I_0; WW adds the same with suffix _txe).
  RateLawKind law = RateLawKind::kPower;
  double aic = std::numeric_limits<double>::quiet_NaN();
  double bic = std::numeric_limits<double>::quiet_NaN();
  std::string law_choice;  // with surface_law_by_criterion: which law and why
  bool ok = false;
  std::string error;
  // DP/MC/MN/LD: mu_c, A, alpha of μ_TXC(I). WW: + mu_c_txe, A_txe, alpha_txe of μ_TXE(I).
  ParameterEstimate estimate;
  Misfit misfit;                 // over every row of the dataset
  std::vector<double> model_mu;  // μ_model at each dataset row (same order as the rows)
  double cost_ns_per_evaluation = std::numeric_limits<double>::quiet_NaN();
  // I ranges (within [1e-6, 10]) where the TXC, pure-shear and TXE sections μ(I) are all
  // well-posed (Barker et al. 2015); set when ok.
  std::vector<constitutive::InertialRange> well_posed;
  constitutive::RheologyModel Model() const;  // throws std::logic_error if !ok
  // μ(I, θ) with a 1-σ band from the parameter covariance (θ in radians).
  Prediction Predict(double inertial_number, double lode_angle) const;
};

// ---- report --------------------------------------------------------------------------------

// A scene's range: which inertial numbers and stress Lode angles a simulation will see.
struct SceneRange {
  double inertial_number_min = 0.0;
  double inertial_number_max = std::numeric_limits<double>::infinity();
  double lode_angle_min_deg = -30.0;
  double lode_angle_max_deg = 30.0;
  bool IsValid(std::string* error) const;
};

struct ModelSelection {
  bool ok = false;
  std::string reason;  // why this model, or why none qualifies
  EnvelopeKind kind = EnvelopeKind::kDp;
  double tolerance_pct = 0.0;
  SceneRange range;
  int rows_in_range = 0;
  SurfaceFit surface;  // refitted on the rows in range
  // Per candidate (in options.models order): max relative error in range and cost.
  struct Candidate {
    EnvelopeKind kind;
    bool fitted = false;
    double max_relative_error_pct = 0.0;
    double rms_error_pct_txc = 0.0;
    double cost_ns_per_evaluation = 0.0;
    bool meets_tolerance = false;
    int warnings = 0;        // fit warnings of the refitted surface
    bool qualifies = false;  // meets_tolerance and (no warning or options.allow_warnings)
  };
  std::vector<Candidate> candidates;
};

struct LodeMapFit;  // lode_map_fit.hpp

struct FitReport {
  std::string dataset_path;
  double mu_s = 0.0;            // the (single) interparticle friction of the fitted rows
  std::string dataset_command;  // the sidecar's command
  FitOptions options;
  int rows = 0;
  int failed_rows = 0;
  double inertial_number_min = 0.0;  // measured I range of the rows
  double inertial_number_max = 0.0;
  std::vector<double> inertial_bins;  // targets
  std::vector<RateLawFit> rate_laws;  // per flow type (failures skipped, see warnings)
  JointRateLawFit joint_rate_law;
  bool joint_rate_law_ok = false;
  JointRateLawFit joint_jop_rate_law;  // shared I_0 (when jop is among options.rate_laws)
  bool joint_jop_rate_law_ok = false;
  std::string joint_choice;                    // which joint law the criterion prefers, and why
  std::vector<EnvelopeFitAtI> envelopes;       // per model × I bin × protocol
  std::vector<SurfaceFit> surfaces;            // per model (options.protocol)
  std::vector<EnvelopeKind> ranking;           // fitted surfaces by RMS error, best first
  std::shared_ptr<const LodeMapFit> lode_map;  // null when not fitted (fit_lode_map false)
  std::vector<std::string> warnings;
  double fit_seconds = 0.0;
  // Set by the caller (e.g. `lode fit --tolerance`) to include a model selection in reports.
  bool has_selection = false;
  ModelSelection selection;

  const SurfaceFit* Surface(EnvelopeKind kind) const;  // nullptr if absent
  std::string BriefReport() const;                     // the table `lode fit` prints
  std::string SolverLog() const;   // every fit's solver_log, labelled (`lode fit --verbose`)
  std::string FullReport() const;  // Markdown, every number
  std::string ToJson() const;      // machine-readable, same content as FullReport
};

// Distinct mu_s values of the dataset's ok rows (ascending), and a copy holding only the rows
// (ok and failed) with mu_s equal to `mu_s` (relative tolerance 1e-9).
std::vector<double> DistinctMuS(const Dataset& dataset);
Dataset FilterByMuS(const Dataset& dataset, double mu_s);

// Fits everything to the dataset's ok rows. Throws FitError when the dataset cannot support
// any surface (fewer than 3 distinct I, a single θ_σ, no rows) or mixes several mu_s (one
// material per fit: use FilterByMuS).
FitReport Fit(const Dataset& dataset, const FitOptions& options = {});

// Surface fit of one model to a subset of rows (used by Fit and SelectModel), with the law
// options.surface_rate_law, or both laws and the criterion's choice when
// options.surface_law_by_criterion.
SurfaceFit FitSurface(EnvelopeKind kind, const std::vector<DatasetRow>& rows,
                      const FitOptions& options);
// The same with a given law.
SurfaceFit FitSurface(EnvelopeKind kind, RateLawKind law, const std::vector<DatasetRow>& rows,
                      const FitOptions& options);

// The cheapest model (measured cost per evaluation) whose surface, refitted on the rows within
// `range`, has max relative error ≤ tolerance_pct on those rows. ok == false (with a reason) if
// none does; then `kind`/`surface` hold the most accurate candidate.
ModelSelection SelectModel(const Dataset& dataset, const FitOptions& options, double tolerance_pct,
                           const SceneRange& range = {});

// Model file text (constitutive model JSON, `lode eval --model-file` reads it) for a surface, with
// provenance (dataset, its command, protocol, version, misfit).
std::string ModelFileJson(const SurfaceFit& surface, const FitReport& report,
                          const std::string& fit_command);

}  // namespace lode::calibration
