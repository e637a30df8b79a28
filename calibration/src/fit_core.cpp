// Generic pieces of the fits: points, residual functors, bounded Ceres solve with covariance.
#include <Eigen/SVD>
#include <cstdio>
#include <stdexcept>

#include "fit_internal.hpp"
#include "lode/calibration/diagnostics.hpp"
#include "lode/calibration/measured_psi.hpp"

namespace lode::calibration::internal {

std::vector<Point> PointsOf(const std::vector<DatasetRow>& rows, const FitOptions& options) {
  std::vector<Point> pts;
  pts.reserve(rows.size());
  for (size_t i = 0; i < rows.size(); ++i) {
    const auto& r = rows[i];
    Point p;
    p.inertial_number = r.inertial_number;
    p.theta = std::clamp(r.lode_angle_stress_deg * kDeg, -kPi / 6, kPi / 6);
    p.x = std::clamp(std::sin(3.0 * p.theta), -1.0, 1.0);
    p.mu = r.mu;
    p.se = MuStandardError(r, options);
    p.row = static_cast<int>(i);
    pts.push_back(p);
  }
  return pts;
}

namespace {

template <int N>
struct EnvelopeResidual {
  EnvelopeKind kind;
  Point pt;
  template <typename T>
  bool operator()(const T* p, T* r) const {
    r[0] = (EnvelopeMu(kind, p, pt.theta, pt.x) - T(pt.mu)) / T(pt.se);
    return true;
  }
};

template <int N>
struct SurfaceResidual {
  EnvelopeKind kind;
  RateLawKind law;
  Point pt;
  template <typename T>
  bool operator()(const T* p, T* r) const {
    r[0] = (SurfaceMu(kind, law, p, pt.inertial_number, pt.theta, pt.x) - T(pt.mu)) / T(pt.se);
    return true;
  }
};

struct LawMu {
  RateLawKind law;
  template <typename T>
  T operator()(const T* p, double i) const {
    return RateLawMu(law, p[0], p[1], p[2], i);
  }
};

struct SurfaceMuAt {
  EnvelopeKind kind;
  RateLawKind law;
  double theta;
  double x;
  template <typename T>
  T operator()(const T* p, double i) const {
    return SurfaceMu(kind, law, p, i, theta, x);
  }
};

struct RateLawResidual {
  RateLawKind law;
  Point pt;
  template <typename T>
  bool operator()(const T* p, T* r) const {
    r[0] = (RateLawMu(law, p[0], p[1], p[2], pt.inertial_number) - T(pt.mu)) / T(pt.se);
    return true;
  }
};

}  // namespace

ModelFunction EnvelopeModelFunction(EnvelopeKind kind) {
  ModelFunction m;
  m.parameters = EnvelopeParameterCount(kind);
  m.value = [kind](const double* p, const Point& pt) {
    return EnvelopeMu(kind, p, pt.theta, pt.x);
  };
  if (kind == EnvelopeKind::kWw) {
    m.cost = [kind](const Point& pt) -> ceres::CostFunction* {
      return new ceres::AutoDiffCostFunction<EnvelopeResidual<2>, 1, 2>(
          new EnvelopeResidual<2>{kind, pt});
    };
  } else {
    m.cost = [kind](const Point& pt) -> ceres::CostFunction* {
      return new ceres::AutoDiffCostFunction<EnvelopeResidual<1>, 1, 1>(
          new EnvelopeResidual<1>{kind, pt});
    };
  }
  return m;
}

std::vector<std::string> RateLawNames(RateLawKind law, const std::string& suffix) {
  if (law == RateLawKind::kJop) return {"mu_1" + suffix, "delta_mu" + suffix, "I_0" + suffix};
  if (suffix.empty()) return {"mu_c", "A", "alpha"};
  return {"mu_c" + suffix, "A" + suffix, "alpha" + suffix};
}

ModelFunction SurfaceModelFunction(EnvelopeKind kind, RateLawKind law) {
  ModelFunction m;
  m.parameters = SurfaceParameterCount(kind);
  m.value = [kind, law](const double* p, const Point& pt) {
    return SurfaceMu(kind, law, p, pt.inertial_number, pt.theta, pt.x);
  };
  m.penalty_thetas = {-kPi / 6, 0.0, kPi / 6};
  if (kind == EnvelopeKind::kWw) {
    m.cost = [kind, law](const Point& pt) -> ceres::CostFunction* {
      return new ceres::AutoDiffCostFunction<SurfaceResidual<6>, 1, 6>(
          new SurfaceResidual<6>{kind, law, pt});
    };
  } else {
    m.cost = [kind, law](const Point& pt) -> ceres::CostFunction* {
      return new ceres::AutoDiffCostFunction<SurfaceResidual<3>, 1, 3>(
          new SurfaceResidual<3>{kind, law, pt});
    };
  }
  m.well_posed_penalty = [kind, law](double i, double theta) -> ceres::CostFunction* {
    using P = WellPosedPenalty<SurfaceMuAt>;
    const SurfaceMuAt f{kind, law, theta, std::clamp(std::sin(3.0 * theta), -1.0, 1.0)};
    if (kind == EnvelopeKind::kWw) {
      return new ceres::AutoDiffCostFunction<P, 1, 6>(new P{f, i});
    }
    return new ceres::AutoDiffCostFunction<P, 1, 3>(new P{f, i});
  };
  return m;
}

ModelFunction RateLawModelFunction(RateLawKind law) {
  ModelFunction m;
  m.parameters = 3;
  m.value = [law](const double* p, const Point& pt) {
    return RateLawMu(law, p[0], p[1], p[2], pt.inertial_number);
  };
  m.cost = [law](const Point& pt) -> ceres::CostFunction* {
    return new ceres::AutoDiffCostFunction<RateLawResidual, 1, 3>(new RateLawResidual{law, pt});
  };
  m.well_posed_penalty = [law](double i, double) -> ceres::CostFunction* {
    using P = WellPosedPenalty<LawMu>;
    return new ceres::AutoDiffCostFunction<P, 1, 3>(new P{LawMu{law}, i});
  };
  return m;
}

std::vector<double> WellPosedPoints(const FitOptions& o) {
  std::vector<double> v;
  if (!o.ConstrainWellPosed()) return v;
  const int n = std::max(2, o.well_posed_points);
  for (int i = 0; i < n; ++i) {
    v.push_back(o.well_posed_min *
                std::pow(o.well_posed_max / o.well_posed_min, static_cast<double>(i) / (n - 1)));
  }
  return v;
}

std::string CeresLine(const ceres::Solver::Summary& summary) {
  return "ceres: " + summary.BriefReport() + "\n";
}

double Chi2(const ModelFunction& model, const std::vector<double>& p,
            const std::vector<Point>& points) {
  double c = 0;
  for (const auto& pt : points) {
    const double r = (model.value(p.data(), pt) - pt.mu) / pt.se;
    c += r * r;
  }
  return c;
}

bool JacobianWellConditioned(ceres::Problem* problem) {
  // Ceres' covariance logs an error (through glog, on stderr) when J is rank deficient; check
  // the condition number first so an unidentifiable fit just reports NaN standard errors.
  ceres::CRSMatrix crs;
  ceres::Problem::EvaluateOptions eo;
  eo.apply_loss_function = true;
  if (!problem->Evaluate(eo, nullptr, nullptr, nullptr, &crs)) return false;
  Eigen::MatrixXd jacobian = Eigen::MatrixXd::Zero(crs.num_rows, crs.num_cols);
  for (int r = 0; r < crs.num_rows; ++r) {
    for (int k = crs.rows[r]; k < crs.rows[r + 1]; ++k) jacobian(r, crs.cols[k]) = crs.values[k];
  }
  if (jacobian.rows() < jacobian.cols() || !jacobian.allFinite()) return false;
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(jacobian);
  const auto& sv = svd.singularValues();
  if (sv.size() == 0 || !(sv(0) > 0)) return false;
  // Ceres' default min_reciprocal_condition_number (1e-14) applies to J^T J, i.e. to sv^2.
  const double rc = sv(sv.size() - 1) / sv(0);
  return rc * rc > 1e-13;
}

ParameterEstimate CeresFit(const ModelFunction& model, const std::vector<Point>& points,
                           std::vector<double> p, const std::vector<double>& lower,
                           const std::vector<double>& upper, const std::vector<std::string>& names,
                           const FitOptions& options) {
  const int n = model.parameters;
  if (static_cast<int>(p.size()) != n) throw std::logic_error("CeresFit: parameter count");
  for (int i = 0; i < n; ++i) p[i] = std::clamp(p[i], lower[i], upper[i]);
  ceres::Problem problem;
  ceres::LossFunction* loss = nullptr;
  if (options.robust_loss == RobustLoss::kHuber) loss = new ceres::HuberLoss(options.robust_scale);
  if (options.robust_loss == RobustLoss::kCauchy)
    loss = new ceres::CauchyLoss(options.robust_scale);
  for (const auto& pt : points) problem.AddResidualBlock(model.cost(pt), loss, p.data());
  // The penalty blocks are not part of the data: χ², dof and the covariance use a second
  // problem without them (below).
  const auto wp = WellPosedPoints(options);
  const bool penalised = !wp.empty() && model.well_posed_penalty;
  if (penalised) {
    for (double i : wp) {
      for (double th : model.penalty_thetas) {
        problem.AddResidualBlock(model.well_posed_penalty(i, th), nullptr, p.data());
      }
    }
  }
  for (int i = 0; i < n; ++i) {
    if (std::isfinite(lower[i])) problem.SetParameterLowerBound(p.data(), i, lower[i]);
    if (std::isfinite(upper[i])) problem.SetParameterUpperBound(p.data(), i, upper[i]);
  }
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::DENSE_QR;
  so.function_tolerance = options.function_tolerance;
  so.gradient_tolerance = options.gradient_tolerance;
  so.parameter_tolerance = options.parameter_tolerance;
  so.max_num_iterations = options.max_iterations;
  so.logging_type = ceres::SILENT;
  so.minimizer_progress_to_stdout = false;
  so.num_threads = 1;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);

  ParameterEstimate est;
  est.converged = summary.termination_type == ceres::CONVERGENCE;
  est.iterations = static_cast<int>(summary.iterations.size());
  est.solver_log = CeresLine(summary);
  est.lower = lower;
  est.upper = upper;
  for (int i = 0; i < n; ++i) est.parameters.push_back({names[i], p[i], kNotAvailable});
  est.chi2 = Chi2(model, p, points);
  est.dof = static_cast<int>(points.size()) - n;
  ceres::Problem data_only;
  if (penalised) {
    for (const auto& pt : points) data_only.AddResidualBlock(model.cost(pt), nullptr, p.data());
  }
  ceres::Problem& cov_problem = penalised ? data_only : problem;
  if (options.compute_covariance && est.dof > 0 && JacobianWellConditioned(&cov_problem)) {
    ceres::Covariance::Options co;
    co.algorithm_type = ceres::DENSE_SVD;
    co.num_threads = 1;
    ceres::Covariance cov(co);
    std::vector<std::pair<const double*, const double*>> blocks{{p.data(), p.data()}};
    if (cov.Compute(blocks, &cov_problem)) {
      std::vector<double> c(static_cast<size_t>(n * n));
      cov.GetCovarianceBlock(p.data(), p.data(), c.data());
      est.covariance.assign(n, std::vector<double>(n));
      est.correlation.assign(n, std::vector<double>(n));
      for (int i = 0; i < n; ++i) {
        for (int j = 0; j < n; ++j) est.covariance[i][j] = c[i * n + j];
      }
      for (int i = 0; i < n; ++i) {
        est.parameters[i].standard_error = std::sqrt(std::max(0.0, c[i * n + i]));
        for (int j = 0; j < n; ++j) {
          const double d = std::sqrt(c[i * n + i] * c[j * n + j]);
          est.correlation[i][j] = d > 0 ? c[i * n + j] / d : (i == j ? 1.0 : 0.0);
        }
      }
    }
  }
  Diagnose(&est, options);
  return est;
}

Misfit MisfitOf(const std::vector<double>& model_mu, const std::vector<Point>& points,
                double mu_txc_ref) {
  Misfit m;
  m.rows = static_cast<int>(points.size());
  if (points.empty()) return m;
  double ss = 0;
  for (size_t i = 0; i < points.size(); ++i) {
    const double e = model_mu[i] - points[i].mu;
    ss += e * e;
    m.max_error = std::max(m.max_error, std::fabs(e));
    if (points[i].mu > 0) {
      m.max_relative_error_pct =
          std::max(m.max_relative_error_pct, 100.0 * std::fabs(e) / points[i].mu);
    }
  }
  m.rms_error = std::sqrt(ss / static_cast<double>(points.size()));
  if (mu_txc_ref > 0) {
    m.rms_error_pct_txc = 100.0 * m.rms_error / mu_txc_ref;
    m.max_error_pct_txc = 100.0 * m.max_error / mu_txc_ref;
  }
  return m;
}

Misfit MisfitOf(const std::vector<double>& model_mu, const std::vector<Point>& points,
                const std::vector<double>& mu_txc_ref) {
  Misfit m = MisfitOf(model_mu, points, 0.0);
  if (points.empty() || mu_txc_ref.size() != points.size()) return m;
  double ss = 0, mx = 0;
  for (size_t i = 0; i < points.size(); ++i) {
    const double e = std::fabs(model_mu[i] - points[i].mu) / mu_txc_ref[i];
    ss += e * e;
    mx = std::max(mx, e);
  }
  m.rms_error_pct_txc = 100.0 * std::sqrt(ss / static_cast<double>(points.size()));
  m.max_error_pct_txc = 100.0 * mx;
  return m;
}

WeightedMean MeanOf(const std::vector<Point>& points) {
  WeightedMean w;
  double sw = 0, swx = 0;
  for (const auto& p : points) {
    const double wt = 1.0 / (p.se * p.se);
    sw += wt;
    swx += wt * p.mu;
  }
  w.n = static_cast<int>(points.size());
  if (sw > 0) {
    w.value = swx / sw;
    w.se = 1.0 / std::sqrt(sw);
  }
  return w;
}

std::string Fmt(double v, int significant) {
  if (std::isnan(v)) return "-";
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.*g", significant, v);
  return buf;
}

std::string FmtFixed(double v, int decimals) {
  if (std::isnan(v)) return "-";
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.*f", decimals, v);
  return buf;
}

}  // namespace lode::calibration::internal
