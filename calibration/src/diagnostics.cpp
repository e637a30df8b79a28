// Fit diagnostics (diagnostics.hpp).
#include "lode/calibration/diagnostics.hpp"

#include <algorithm>
#include <boost/math/distributions/chi_squared.hpp>
#include <cmath>
#include <functional>
#include <stdexcept>

#include "fit_internal.hpp"

namespace lode::calibration {

using internal::Fmt;

std::string_view ToString(FitWarningKind kind) {
  switch (kind) {
    case FitWarningKind::kAtBound:
      return "at_bound";
    case FitWarningKind::kHighCorrelation:
      return "high_correlation";
    case FitWarningKind::kLargeRelativeStderr:
      return "large_relative_stderr";
    case FitWarningKind::kChi2TooLow:
      return "chi2_too_low";
    case FitWarningKind::kChi2TooHigh:
      return "chi2_too_high";
    case FitWarningKind::kNotConverged:
      return "not_converged";
    case FitWarningKind::kNoCovariance:
      return "no_covariance";
    case FitWarningKind::kIllPosed:
      return "ill_posed";
  }
  return "?";
}

bool BlocksSelection(FitWarningKind kind) {
  return kind != FitWarningKind::kIllPosed;
}

int ParameterEstimate::BlockingWarnings() const {
  int n = 0;
  for (const auto& w : warnings) n += BlocksSelection(w.kind) ? 1 : 0;
  return n;
}

Chi2Interval Chi2Quantiles(int dof, double q) {
  if (dof < 1 || !(q > 0.0 && q < 0.5)) {
    throw std::invalid_argument("Chi2Quantiles: need dof >= 1 and 0 < q < 0.5");
  }
  const boost::math::chi_squared_distribution<double> d(static_cast<double>(dof));
  return {boost::math::quantile(d, q), boost::math::quantile(d, 1.0 - q)};
}

void Diagnose(ParameterEstimate* e, const FitOptions& o) {
  auto& w = e->warnings;
  // Keep warnings added by others (ill_posed); recompute the estimate's own.
  std::erase_if(w, [](const FitWarning& x) { return x.kind != FitWarningKind::kIllPosed; });
  const size_t n = e->parameters.size();
  for (size_t i = 0; i < n; ++i) {
    const auto& p = e->parameters[i];
    for (int side = 0; side < 2; ++side) {
      const auto& bounds = side == 0 ? e->lower : e->upper;
      if (bounds.size() != n || !std::isfinite(bounds[i])) continue;
      const double b = bounds[i];
      if (std::fabs(p.value - b) <= o.bound_tolerance * std::max(1.0, std::fabs(b))) {
        w.push_back({FitWarningKind::kAtBound, p.name + " = " + Fmt(p.value, 6) + " is at its " +
                                                   (side == 0 ? "lower" : "upper") + " bound " +
                                                   Fmt(b, 6)});
      }
    }
  }
  if (e->correlation.size() == n) {
    for (size_t i = 0; i < n; ++i) {
      for (size_t j = i + 1; j < n; ++j) {
        const double r = e->correlation[i][j];
        if (std::fabs(r) > o.correlation_limit) {
          w.push_back({FitWarningKind::kHighCorrelation,
                       "corr(" + e->parameters[i].name + ", " + e->parameters[j].name +
                           ") = " + internal::FmtFixed(r, 4) + " (|corr| > " +
                           Fmt(o.correlation_limit, 4) + ")"});
        }
      }
    }
  }
  for (const auto& p : e->parameters) {
    if (std::isfinite(p.standard_error) &&
        p.standard_error > o.relative_stderr_limit * std::fabs(p.value)) {
      const std::string rel = p.value != 0.0
                                  ? Fmt(100.0 * p.standard_error / std::fabs(p.value), 3) + " %"
                                  : "infinite";
      w.push_back({FitWarningKind::kLargeRelativeStderr,
                   p.name + " = " + Fmt(p.value, 5) + " ± " + Fmt(p.standard_error, 3) +
                       " (relative standard error " + rel + " > " +
                       Fmt(100.0 * o.relative_stderr_limit, 3) + " %)"});
    }
  }
  if (e->dof >= 1 && std::isfinite(e->chi2)) {
    const auto q = Chi2Quantiles(e->dof, o.chi2_quantile);
    const std::string where = "chi2 = " + Fmt(e->chi2, 4) + " for " + std::to_string(e->dof) +
                              " dof (reduced " + Fmt(e->ReducedChi2(), 3) + ") outside [" +
                              Fmt(q.lower, 4) + ", " + Fmt(q.upper, 4) + "], the " +
                              Fmt(100.0 * o.chi2_quantile, 3) + " %-" +
                              Fmt(100.0 * (1.0 - o.chi2_quantile), 4) + " % quantiles";
    if (e->chi2 < q.lower) w.push_back({FitWarningKind::kChi2TooLow, where});
    if (e->chi2 > q.upper) w.push_back({FitWarningKind::kChi2TooHigh, where});
  }
  if (!e->converged) {
    w.push_back({FitWarningKind::kNotConverged, "the solver stopped without convergence after " +
                                                    std::to_string(e->iterations) + " iterations"});
  }
  if (o.compute_covariance && e->dof > 0 && e->covariance.empty() && n > 0) {
    w.push_back({FitWarningKind::kNoCovariance,
                 "no covariance: the weighted Jacobian is rank deficient (a parameter "
                 "combination is not identified by the data)"});
  }
}

std::vector<constitutive::InertialRange> WellPosedRangesOf(const constitutive::PowerLaw& law) {
  return constitutive::WellPosedRanges(
      [&](double i, double* mu, double* n) {
        *mu = law.Mu(i);
        *n = law.IDmuDi(i);
      },
      kWellPosedScanMin, kWellPosedScanMax);
}

std::vector<constitutive::InertialRange> WellPosedRangesOf(const constitutive::JopLaw& law) {
  return constitutive::WellPosedRanges(
      [&](double i, double* mu, double* n) {
        *mu = law.Mu(i);
        *n = law.IDmuDi(i);
      },
      kWellPosedScanMin, kWellPosedScanMax);
}

std::vector<constitutive::InertialRange> WellPosedRangesOf(const SurfaceFit& s) {
  if (!s.ok) return {};
  std::vector<double> p;
  for (const auto& q : s.estimate.parameters) p.push_back(q.value);
  const auto model = internal::SurfaceModelFunction(s.kind, s.law);
  auto ok = [&](double i) {
    for (double th : {-internal::kPi / 6, 0.0, internal::kPi / 6}) {
      // I μ' by a central difference in log I (the surface has kinks only where the sin φ cap
      // or the Ψ clamp engage).
      constexpr double kStep = 1e-5;
      internal::Point pt;
      pt.theta = th;
      pt.x = std::clamp(std::sin(3.0 * th), -1.0, 1.0);
      pt.inertial_number = i;
      const double m0 = model.value(p.data(), pt);
      pt.inertial_number = i * std::exp(kStep);
      const double mp = model.value(p.data(), pt);
      pt.inertial_number = i * std::exp(-kStep);
      const double mm = model.value(p.data(), pt);
      if (!constitutive::IsWellPosed(m0, (mp - mm) / (2.0 * kStep))) return false;
    }
    return true;
  };
  return constitutive::WellPosedRanges(std::function<bool(double)>(ok), kWellPosedScanMin,
                                       kWellPosedScanMax);
}

bool CheckWellPosed(ParameterEstimate* e, const std::vector<constitutive::InertialRange>& ranges,
                    double lo, double hi, const std::string& what) {
  if (constitutive::RangeCovers(ranges, lo, hi)) return true;
  const std::string where = ranges.empty()
                                ? "well-posed nowhere in I in [" + Fmt(kWellPosedScanMin, 3) +
                                      ", " + Fmt(kWellPosedScanMax, 3) + "]"
                                : "well-posed for I in " + constitutive::FormatRanges(ranges);
  e->warnings.push_back({FitWarningKind::kIllPosed, "ill-posed (Barker et al. 2015) somewhere in " +
                                                        what + " I in [" + Fmt(lo, 3) + ", " +
                                                        Fmt(hi, 3) + "]; " + where});
  return false;
}

std::vector<std::string> WarningLines(const ParameterEstimate& e) {
  std::vector<std::string> out;
  for (const auto& x : e.warnings) out.push_back(std::string(ToString(x.kind)) + ": " + x.message);
  return out;
}

}  // namespace lode::calibration
