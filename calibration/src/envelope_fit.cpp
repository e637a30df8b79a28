// Envelope fits at each I (paper protocol and least squares) and the joint μ(I, θ) surfaces
// (docs/reference/envelopes.md §2.2, §6a/b, §8).
#include <ceres/jet.h>

#include <chrono>
#include <set>

#include "fit_internal.hpp"
#include "lode/calibration/diagnostics.hpp"
#include "lode/calibration/measured_psi.hpp"

namespace lode::calibration {

using internal::Point;
namespace k = constitutive::kernels;

namespace {

constexpr double kMinPositive = 1e-12;
constexpr double kInf = std::numeric_limits<double>::infinity();

int DistinctFlowTypes(const std::vector<DatasetRow>& rows) {
  std::set<std::string> s;
  for (const auto& r : rows) s.insert(r.Flow().DatasetKey());
  return static_cast<int>(s.size());
}

std::string IText(double i) {
  return internal::Fmt(i, 4);
}

std::vector<double> ModelValues(const internal::ModelFunction& m, const std::vector<double>& p,
                                const std::vector<Point>& pts) {
  std::vector<double> v;
  v.reserve(pts.size());
  for (const auto& pt : pts) v.push_back(m.value(p.data(), pt));
  return v;
}

std::vector<double> Values(const ParameterEstimate& e) {
  std::vector<double> v;
  for (const auto& p : e.parameters) v.push_back(p.value);
  return v;
}

std::vector<std::string> EnvelopeNames(EnvelopeKind kind) {
  switch (kind) {
    case EnvelopeKind::kDp:
      return {"mu_txc"};
    case EnvelopeKind::kWw:
      return {"mu_txc", "psi"};
    default:
      return {"sin_phi"};
  }
}

}  // namespace

std::string_view ToString(FitProtocol p) {
  return p == FitProtocol::kPaper ? "paper" : "least-squares";
}

FitProtocol FitProtocolFromString(std::string_view name) {
  if (name == "paper") return FitProtocol::kPaper;
  if (name == "least-squares" || name == "least_squares") return FitProtocol::kLeastSquares;
  throw std::invalid_argument("unknown fit protocol '" + std::string(name) +
                              "' (valid: paper, least-squares)");
}

bool FitOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error) *error = m;
    return false;
  };
  if (models.empty()) return fail("models: at least one model is needed");
  if (!(function_tolerance > 0 && gradient_tolerance > 0 && parameter_tolerance > 0)) {
    return fail("tolerances must be > 0");
  }
  if (max_iterations < 1) return fail("max_iterations must be >= 1");
  if (!(robust_scale > 0)) return fail("robust_scale must be > 0");
  if (!(min_relative_stderr > 0)) return fail("min_relative_stderr must be > 0");
  if (!(alpha_min > 0 && alpha_max > alpha_min)) return fail("need 0 < alpha_min < alpha_max");
  if (alpha_global_evaluations < 10) return fail("alpha_global_evaluations must be >= 10");
  if (!(inertial_bin_tolerance >= 0)) return fail("inertial_bin_tolerance must be >= 0");
  if (cost_evaluations < 0) return fail("cost_evaluations must be >= 0");
  if (lode_map_criterion != "bic" && lode_map_criterion != "aic") {
    return fail("lode_map_criterion must be bic or aic");
  }
  return true;
}

const FittedParameter& ParameterEstimate::operator[](const std::string& name) const {
  for (const auto& p : parameters) {
    if (p.name == name) return p;
  }
  throw std::out_of_range("no fitted parameter named '" + name + "'");
}

constitutive::Envelope EnvelopeFitAtI::Envelope() const {
  if (!ok) throw std::logic_error("EnvelopeFitAtI::Envelope: fit failed: " + error);
  using E = constitutive::Envelope;
  switch (kind) {
    case EnvelopeKind::kDp:
      return E::DruckerPrager(mu_txc);
    case EnvelopeKind::kMc:
      return E::MohrCoulomb(sin_phi);
    case EnvelopeKind::kMn:
      return E::MatsuokaNakai(sin_phi);
    case EnvelopeKind::kLd:
      return E::LadeDuncan(sin_phi);
    case EnvelopeKind::kWw:
      return E::WillamWarnke(mu_txc, psi);
  }
  throw std::logic_error("unknown envelope kind");
}

namespace internal {

// One model, one I bin, one protocol. `rows` are the bin's rows, `pts` their points.
EnvelopeFitAtI FitEnvelopeAtI(EnvelopeKind kind, FitProtocol protocol,
                              const std::vector<DatasetRow>& rows, double i_target,
                              const FitOptions& o) {
  EnvelopeFitAtI f;
  f.kind = kind;
  f.protocol = protocol;
  f.inertial_number_target = i_target;
  f.rows = static_cast<int>(rows.size());
  const auto pts = PointsOf(rows, o);
  double i_sum = 0;
  for (const auto& p : pts) i_sum += p.inertial_number;
  f.inertial_number = pts.empty() ? i_target : i_sum / static_cast<double>(pts.size());
  // μ_TXC, μ_TXE and Ψ by the one rule of measured_psi.hpp (shared with lode report).
  const MeasuredPsi measured = MeasurePsiAtI(rows, i_target, o);
  const bool has_txc = measured.HasTxc(), has_txe = measured.HasTxe();
  f.mu_txc_measured = measured.mu_txc;
  f.mu_txe_measured = measured.mu_txe;
  f.psi_measured = measured.psi;
  const double mu_txc = measured.mu_txc, mu_txc_se = measured.mu_txc_stderr;
  const auto names = EnvelopeNames(kind);
  const auto model = EnvelopeModelFunction(kind);
  const std::string at = " at I = " + IText(i_target);

  if (protocol == FitProtocol::kPaper) {
    if (!has_txc) {
      f.error = "no TXC run (theta_D = -30 deg)" + at + ": the paper protocol fits through mu_TXC";
      return f;
    }
    std::vector<double> p;
    std::vector<double> se;
    if (kind == EnvelopeKind::kDp) {
      p = {mu_txc};
      se = {mu_txc_se};
    } else if (kind == EnvelopeKind::kWw) {
      if (!has_txe) {
        f.error = "no TXE run (theta_D = +30 deg)" + at + ": the WW paper protocol needs Psi";
        return f;
      }
      const double psi = measured.psi;
      if (!(psi >= 0.5 && psi < 2.0)) {
        f.error = "measured Psi = " + Fmt(psi) + at + " outside the WW range [1/2, 2)";
        return f;
      }
      p = {mu_txc, psi};
      se = {mu_txc_se, measured.psi_stderr};
      // Ψ = μ_TXE/μ_TXC shares μ_TXC's error: with independent TXC and TXE means the delta
      // method gives cov(μ_TXC, Ψ) = ∂Ψ/∂μ_TXC σ²_TXC = −(Ψ/μ_TXC) σ²_TXC, beside
      // var(Ψ) = psi_stderr² (measured_psi.cpp), a closed form like the standard errors.
      if (std::isfinite(mu_txc_se) && std::isfinite(measured.psi_stderr) && mu_txc > 0.0) {
        const double var_c = mu_txc_se * mu_txc_se;
        const double cov = -(psi / mu_txc) * var_c;
        f.estimate.covariance = {{var_c, cov}, {cov, measured.psi_stderr * measured.psi_stderr}};
      }
    } else {
      if (!(mu_txc < k::kSqrt3)) {
        f.error =
            "mu_TXC = " + Fmt(mu_txc) + at + " >= sqrt(3): no friction angle (envelopes.md §2.2)";
        return f;
      }
      const double s = k::SinPhiFromMuTxc(mu_txc);
      const double ds = 6.0 * k::kSqrt3 / std::pow(2.0 * k::kSqrt3 + mu_txc, 2);
      p = {s};
      se = {ds * mu_txc_se};
    }
    for (size_t i = 0; i < p.size(); ++i) f.estimate.parameters.push_back({names[i], p[i], se[i]});
    f.estimate.chi2 = Chi2(model, p, pts);
    f.estimate.dof = static_cast<int>(pts.size() - p.size());
    f.estimate.converged = true;
    FitOptions closed_form = o;  // closed forms by propagation, no Ceres covariance
    closed_form.compute_covariance = false;
    Diagnose(&f.estimate, closed_form);
  } else {
    if (DistinctFlowTypes(rows) < 2) {
      f.error = "a single flow type (Lode angle)" + at +
                ": an envelope's shape needs >= 2 distinct Lode angles";
      return f;
    }
    const WeightedMean all = MeanOf(pts);
    std::vector<double> init, lo, hi;
    if (kind == EnvelopeKind::kDp) {
      init = {all.value};
      lo = {kMinPositive};
      hi = {kInf};
    } else if (kind == EnvelopeKind::kWw) {
      double m0 = has_txc ? mu_txc : all.value;
      double psi0 = measured.HasPsi() ? std::clamp(measured.psi, 0.55, 0.99) : 0.8;
      init = {m0, psi0};
      lo = {kMinPositive, 0.5};
      hi = {kInf, 1.0};
    } else {
      const double m0 = std::min(has_txc ? mu_txc : all.value, 1.7);
      init = {k::SinPhiFromMuTxc(m0)};
      lo = {0.0};
      hi = {constitutive::kMaxSinPhi};
    }
    f.estimate = CeresFit(model, pts, init, lo, hi, names, o);
  }
  const auto p = Values(f.estimate);
  if (kind == EnvelopeKind::kDp) {
    f.mu_txc = p[0];
  } else if (kind == EnvelopeKind::kWw) {
    f.mu_txc = p[0];
    f.psi = p[1];
  } else {
    f.sin_phi = p[0];
    f.mu_txc = k::MuTxcFromSinPhi(p[0]);
  }
  f.ok = true;
  try {
    const auto env = f.Envelope();
    f.psi = env.Psi();
    f.mu_txe_predicted = env.MuTxe();
    f.psi_predicted = env.Psi();
  } catch (const std::invalid_argument& e) {
    f.ok = false;
    f.error = std::string("fitted parameters rejected by the envelope") + at + ": " + e.what();
    return f;
  }
  const double ref = has_txc ? mu_txc : f.mu_txc;
  f.misfit = MisfitOf(ModelValues(model, p, pts), pts, ref);
  return f;
}

}  // namespace internal

}  // namespace lode::calibration
