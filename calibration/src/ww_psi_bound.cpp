// Ψ(0) of the Willam–Warnke surface kept in [½, 1] (docs/calibration.md, "Ψ(0) of the
// Willam–Warnke surface"): the refit with Ψ(0) held at the bound the unconstrained fit crossed.
#include <Eigen/Dense>

#include "fit_internal.hpp"
#include "lode/calibration/diagnostics.hpp"

namespace lode::calibration::internal {

namespace {

constexpr double kMinPositive = 1e-12;
constexpr double kInf = std::numeric_limits<double>::infinity();

// The six surface parameters (c, a, s, c_e, a_e, s_e) of the five free ones (c, a, s, a_e, s_e)
// with c_e = psi0 · c.
template <typename T>
void Expand(const T* q, double psi0, T* p) {
  p[0] = q[0];
  p[1] = q[1];
  p[2] = q[2];
  p[3] = T(psi0) * q[0];
  p[4] = q[3];
  p[5] = q[4];
}

// μ of one point: the TXC law (section −1), the TXE law (+1) or the WW surface (0).
template <typename T>
T SectionMu(RateLawKind law, const T* p, const Point& pt, int section) {
  if (section < 0) return RateLawMu(law, p[0], p[1], p[2], pt.inertial_number);
  if (section > 0) return RateLawMu(law, p[3], p[4], p[5], pt.inertial_number);
  return SurfaceMu(EnvelopeKind::kWw, law, p, pt.inertial_number, pt.theta, pt.x);
}

struct BoundResidual {
  RateLawKind law;
  double psi0;
  Point pt;
  int section;
  template <typename T>
  bool operator()(const T* q, T* r) const {
    T p[6];
    Expand(q, psi0, p);
    r[0] = (SectionMu(law, p, pt, section) - T(pt.mu)) / T(pt.se);
    return true;
  }
};

struct BoundSurfaceAt {
  RateLawKind law;
  double psi0;
  double theta;
  double x;
  template <typename T>
  T operator()(const T* q, double i) const {
    T p[6];
    Expand(q, psi0, p);
    return SurfaceMu(EnvelopeKind::kWw, law, p, i, theta, x);
  }
};

}  // namespace

double WwPsiAtZero(const ParameterEstimate& e) {
  return e.parameters.at(3).value / e.parameters.at(0).value;
}

ParameterEstimate FitWwAtPsiBound(RateLawKind law, double psi0, double psi0_unconstrained,
                                  const std::vector<Point>& fit_points,
                                  const std::vector<int>& sections,
                                  const std::vector<Point>& all_points,
                                  const std::vector<double>& start,
                                  const std::vector<std::string>& names, const FitOptions& o) {
  if (sections.size() != fit_points.size() || start.size() != 6 || names.size() != 6) {
    throw std::logic_error("FitWwAtPsiBound: sizes");
  }
  // The residual of a point is looked up by its position in fit_points (Point::row indexes
  // the caller's rows, so it is replaced here by that position).
  std::vector<Point> pts = fit_points;
  for (std::size_t i = 0; i < pts.size(); ++i) pts[i].row = static_cast<int>(i);
  ModelFunction m;
  m.parameters = 5;
  m.value = [law, psi0, sections](const double* q, const Point& pt) {
    double p[6];
    Expand(q, psi0, p);
    return SectionMu(law, p, pt, sections[static_cast<std::size_t>(pt.row)]);
  };
  m.cost = [law, psi0, sections](const Point& pt) -> ceres::CostFunction* {
    return new ceres::AutoDiffCostFunction<BoundResidual, 1, 5>(
        new BoundResidual{law, psi0, pt, sections[static_cast<std::size_t>(pt.row)]});
  };
  m.penalty_thetas = {-kPi / 6, 0.0, kPi / 6};
  m.well_posed_penalty = [law, psi0](double i, double theta) -> ceres::CostFunction* {
    using P = WellPosedPenalty<BoundSurfaceAt>;
    const BoundSurfaceAt f{law, psi0, theta, std::clamp(std::sin(3.0 * theta), -1.0, 1.0)};
    return new ceres::AutoDiffCostFunction<P, 1, 5>(new P{f, i});
  };
  const bool jop = law == RateLawKind::kJop;
  const double s_min = jop ? o.i0_min : o.alpha_min, s_max = jop ? o.i0_max : o.alpha_max;
  const std::vector<double> lo{kMinPositive, 0.0, s_min, 0.0, s_min};
  const std::vector<double> hi{kInf, kInf, s_max, kInf, s_max};
  const std::vector<std::string> free{names[0], names[1], names[2], names[4], names[5]};
  ParameterEstimate e5 =
      CeresFit(m, pts, {start[0], start[1], start[2], start[4], start[5]}, lo, hi, free, o);

  // χ², dof and diagnostics over every row, as the unconstrained surface reports them.
  std::vector<double> q;
  for (const auto& x : e5.parameters) q.push_back(x.value);
  double p[6];
  Expand(q.data(), psi0, p);
  e5.chi2 =
      Chi2(SurfaceModelFunction(EnvelopeKind::kWw, law), std::vector<double>(p, p + 6), all_points);
  e5.dof = static_cast<int>(all_points.size()) - 5;
  Diagnose(&e5, o);

  // The six parameters and their covariance C6 = J C5 Jᵀ, J = ∂p/∂q (rank 5: c_e moves with c).
  ParameterEstimate e;
  for (int i = 0; i < 6; ++i) e.parameters.push_back({names[i], p[i], kNotAvailable});
  e.chi2 = e5.chi2;
  e.dof = e5.dof;
  e.converged = e5.converged;
  e.iterations = e5.iterations;
  e.lower = {lo[0], lo[1], lo[2], psi0 * lo[0], lo[3], lo[4]};
  e.upper = {hi[0], hi[1], hi[2], psi0 * hi[0], hi[3], hi[4]};
  if (e5.covariance.size() == 5) {
    Eigen::Matrix<double, 5, 5> c5;
    for (int i = 0; i < 5; ++i)
      for (int j = 0; j < 5; ++j) c5(i, j) = e5.covariance[i][j];
    Eigen::Matrix<double, 6, 5> jac = Eigen::Matrix<double, 6, 5>::Zero();
    jac(0, 0) = jac(1, 1) = jac(2, 2) = jac(4, 3) = jac(5, 4) = 1.0;
    jac(3, 0) = psi0;
    Eigen::Matrix<double, 6, 6> c6 = jac * c5 * jac.transpose();
    c6 = 0.5 * (c6 + c6.transpose()).eval();
    e.covariance.assign(6, std::vector<double>(6));
    e.correlation.assign(6, std::vector<double>(6));
    for (int i = 0; i < 6; ++i) {
      e.parameters[i].standard_error = std::sqrt(std::max(0.0, c6(i, i)));
      for (int j = 0; j < 6; ++j) {
        e.covariance[i][j] = c6(i, j);
        const double d = std::sqrt(c6(i, i) * c6(j, j));
        e.correlation[i][j] = d > 0 ? c6(i, j) / d : (i == j ? 1.0 : 0.0);
      }
    }
  }
  // The five-parameter fit's own diagnostics (the pair (c, c_e) is correlated by construction,
  // not by the data, so it is not a high_correlation finding), and the bound itself.
  e.warnings = e5.warnings;
  const bool upper = psi0 >= kWwPsiMax;
  e.warnings.push_back(
      {FitWarningKind::kAtBound, "Psi(0) = " + names[3] + " / " + names[0] + " = " + Fmt(psi0, 6) +
                                     " is at its " + (upper ? "upper" : "lower") + " bound " +
                                     Fmt(upper ? kWwPsiMax : kWwPsiMin, 3) +
                                     " (the unconstrained fit gave " + Fmt(psi0_unconstrained, 6) +
                                     "; refitted with it held there, 5 free parameters)"});
  e.solver_log = e5.solver_log;
  return e;
}

}  // namespace lode::calibration::internal
