// Rate laws per flow type and jointly with one shared parameter (docs/reference/envelopes.md §6):
// μ = μ_c + A I^α (the source study's) and μ = μ_1 + (μ_2 − μ_1)/(1 + I_0/I) (Jop, Forterre &
// Pouliquen 2006), chosen between by an information criterion.
//
// Both are μ = c + a g(I; s) with g = I^α or I/(I + I_0): for a fixed s the model is linear in
// (c, a), so the cost profiled over s is a 1-D function that NLopt searches globally
// (DIRECT-L in log s, then a derivative-free local polish); Ceres then refines all parameters
// together and gives their covariance. (α is hard to fit, the source says so: the cost is flat
// and often multi-modal along α.)
#include <nlopt.h>

#include <map>
#include <set>

#include "fit_internal.hpp"
#include "lode/calibration/diagnostics.hpp"

namespace lode::calibration {

using internal::Point;
using internal::RateLawShape;

namespace {

// μ_c > 0 strictly (RheologyModel factories reject 0 for WW).
constexpr double kMinPositive = 1e-12;
constexpr double kInfinity = std::numeric_limits<double>::infinity();

const char* SharedName(RateLawKind law) {
  return law == RateLawKind::kJop ? "I_0" : "alpha";
}
double SharedMin(RateLawKind law, const FitOptions& o) {
  return law == RateLawKind::kJop ? o.i0_min : o.alpha_min;
}
double SharedMax(RateLawKind law, const FitOptions& o) {
  return law == RateLawKind::kJop ? o.i0_max : o.alpha_max;
}

// Weighted linear least squares for (c, a) at fixed s with c ≥ 0, a ≥ 0. Returns the cost.
double ProfileLinear(RateLawKind law, const std::vector<Point>& pts, double shape, double* c_out,
                     double* a_out) {
  double sw = 0, sx = 0, sxx = 0, sy = 0, sxy = 0;
  for (const auto& p : pts) {
    const double w = 1.0 / (p.se * p.se);
    const double x = RateLawShape(law, shape, p.inertial_number);
    sw += w;
    sx += w * x;
    sxx += w * x * x;
    sy += w * p.mu;
    sxy += w * x * p.mu;
  }
  auto cost = [&](double c, double aa) {
    double s = 0;
    for (const auto& p : pts) {
      const double r = (c + aa * RateLawShape(law, shape, p.inertial_number) - p.mu) / p.se;
      s += r * r;
    }
    return s;
  };
  const double det = sw * sxx - sx * sx;
  if (det > 1e-300 * sw * sxx) {
    const double c = (sxx * sy - sx * sxy) / det;
    const double aa = (sw * sxy - sx * sy) / det;
    if (c >= 0 && aa >= 0) {
      *c_out = c;
      *a_out = aa;
      return cost(c, aa);
    }
  }
  // Constrained candidates on the boundary of the feasible quadrant.
  const double c_only = std::max(0.0, sy / sw);
  const double a_only = sxx > 0 ? std::max(0.0, sxy / sxx) : 0.0;
  const double cost_c = cost(c_only, 0.0);
  const double cost_a = cost(0.0, a_only);
  if (cost_c <= cost_a) {
    *c_out = c_only;
    *a_out = 0.0;
    return cost_c;
  }
  *c_out = 0.0;
  *a_out = a_only;
  return cost_a;
}

struct ProfileData {
  RateLawKind law;
  const std::vector<std::vector<Point>>* groups;
};

// Residual of the shared-parameter fit: blocks {s} and {c, a} of the point's flow type.
struct JointResidual {
  RateLawKind law;
  Point pt;
  template <typename T>
  bool operator()(const T* sh, const T* c, T* r) const {
    r[0] = (internal::RateLawMu(law, c[0], c[1], sh[0], pt.inertial_number) - T(pt.mu)) / T(pt.se);
    return true;
  }
};

double ProfileObjective(unsigned n, const double* u, double* grad, void* data) {
  (void)n;
  (void)grad;  // derivative-free algorithms only
  const auto* d = static_cast<const ProfileData*>(data);
  const double shape = std::exp(u[0]);
  double total = 0;
  for (const auto& g : *d->groups) {
    double c = 0, a = 0;
    total += ProfileLinear(d->law, g, shape, &c, &a);
  }
  return total;
}

// Global search over log s of the profiled cost summed over groups (shared s). Appends
// NLopt's results to *log.
double GlobalShape(RateLawKind law, const std::vector<std::vector<Point>>& groups,
                   const FitOptions& o, std::string* log) {
  ProfileData data{law, &groups};
  double lb = std::log(SharedMin(law, o)), ub = std::log(SharedMax(law, o));
  double u = 0.5 * (lb + ub);
  double f = 0;
  nlopt_opt g = nlopt_create(NLOPT_GN_DIRECT_L, 1);
  nlopt_set_lower_bounds(g, &lb);
  nlopt_set_upper_bounds(g, &ub);
  nlopt_set_min_objective(g, ProfileObjective, &data);
  nlopt_set_maxeval(g, std::max(10, o.alpha_global_evaluations));
  const nlopt_result rg = nlopt_optimize(g, &u, &f);
  const int ng = nlopt_get_numevals(g);
  nlopt_destroy(g);
  // Local derivative-free polish (the profile is smooth but has no cheap gradient).
  nlopt_opt l = nlopt_create(NLOPT_LN_BOBYQA, 1);
  nlopt_set_lower_bounds(l, &lb);
  nlopt_set_upper_bounds(l, &ub);
  nlopt_set_min_objective(l, ProfileObjective, &data);
  nlopt_set_xtol_abs1(l, 1e-12);
  nlopt_set_maxeval(l, 200);
  double u2 = u, f2 = f;
  const nlopt_result rl = nlopt_optimize(l, &u2, &f2);
  const int nl = nlopt_get_numevals(l);
  if (rl > 0 && f2 <= f) u = u2;
  nlopt_destroy(l);
  if (log) {
    const std::string name = SharedName(law);
    *log += "nlopt: DIRECT-L over log " + name + " in [" + internal::Fmt(SharedMin(law, o), 4) +
            ", " + internal::Fmt(SharedMax(law, o), 4) + "]: " + nlopt_result_to_string(rg) +
            " after " + std::to_string(ng) + " evaluations, profiled cost " + internal::Fmt(f, 6) +
            "; BOBYQA polish: " + nlopt_result_to_string(rl) + " after " + std::to_string(nl) +
            " evaluations, cost " + internal::Fmt(f2, 6) + " at " + name + " = " +
            internal::Fmt(std::exp(u), 6) + "\n";
  }
  return std::exp(u);
}

int DistinctI(const std::vector<Point>& pts) {
  std::vector<double> v;
  for (const auto& p : pts) v.push_back(p.inertial_number);
  std::sort(v.begin(), v.end());
  int n = 0;
  for (size_t i = 0; i < v.size(); ++i) {
    if (i == 0 || v[i] > v[i - 1] * (1 + 1e-9)) ++n;
  }
  return n;
}

struct LawFit {
  ParameterEstimate estimate;
  double c = 0, a = 0, s = 0;
  std::vector<double> model_mu;
  Misfit misfit;
  int distinct = 0;
};

LawFit FitLawPoints(RateLawKind law, const std::vector<Point>& pts, const FitOptions& o) {
  LawFit fit;
  fit.distinct = DistinctI(pts);
  if (fit.distinct < 3) {
    throw FitError(
        std::string("the rate law ") +
        (law == RateLawKind::kJop ? "mu_1 + (mu_2 - mu_1)/(1 + I_0/I)" : "mu = mu_c + A I^alpha") +
        " has 3 parameters and needs runs at >= 3 distinct inertial numbers; got " +
        std::to_string(fit.distinct));
  }
  std::string nlopt_log;
  const double s0 = GlobalShape(law, {pts}, o, &nlopt_log);
  double c0 = 0, a0 = 0;
  ProfileLinear(law, pts, s0, &c0, &a0);
  const auto model = internal::RateLawModelFunction(law);
  fit.estimate =
      internal::CeresFit(model, pts, {std::max(c0, kMinPositive), std::max(a0, 1e-12), s0},
                         {kMinPositive, 0.0, SharedMin(law, o)},
                         {kInfinity, kInfinity, SharedMax(law, o)}, internal::RateLawNames(law), o);
  fit.estimate.solver_log = nlopt_log + fit.estimate.solver_log;
  fit.c = fit.estimate.parameters[0].value;
  fit.a = fit.estimate.parameters[1].value;
  fit.s = fit.estimate.parameters[2].value;
  const double par[3] = {fit.c, fit.a, fit.s};
  for (const auto& p : pts) fit.model_mu.push_back(model.value(par, p));
  fit.misfit = internal::MisfitOf(fit.model_mu, pts, 0.0);
  return fit;
}

RateLawFit FitPowerLawPoints(const std::vector<Point>& pts, const FitOptions& o) {
  const LawFit f = FitLawPoints(RateLawKind::kPower, pts, o);
  RateLawFit fit;
  fit.distinct_inertial_numbers = f.distinct;
  fit.estimate = f.estimate;
  fit.law = {f.c, f.a, f.s};
  fit.misfit = f.misfit;
  const int n = static_cast<int>(pts.size());
  fit.aic = InformationCriterionValue(InformationCriterion::kAic, fit.estimate.chi2, 3, n);
  fit.bic = InformationCriterionValue(InformationCriterion::kBic, fit.estimate.chi2, 3, n);
  return fit;
}

JopFit FitJopPoints(const std::vector<Point>& pts, const FitOptions& o) {
  const LawFit f = FitLawPoints(RateLawKind::kJop, pts, o);
  JopFit fit;
  fit.ok = true;
  fit.estimate = f.estimate;
  fit.law = {f.c, f.c + f.a, f.s};
  fit.misfit = f.misfit;
  const int n = static_cast<int>(pts.size());
  fit.aic = InformationCriterionValue(InformationCriterion::kAic, fit.estimate.chi2, 3, n);
  fit.bic = InformationCriterionValue(InformationCriterion::kBic, fit.estimate.chi2, 3, n);
  return fit;
}

std::vector<Point> PointsFrom(const std::vector<double>& inertial_numbers,
                              const std::vector<double>& mu, const std::vector<double>& se,
                              const char* who) {
  if (inertial_numbers.size() != mu.size() || inertial_numbers.size() != se.size()) {
    throw std::invalid_argument(std::string(who) +
                                ": inertial_numbers, mu and stderrs differ in size");
  }
  std::vector<Point> pts;
  for (size_t i = 0; i < inertial_numbers.size(); ++i) {
    if (!(inertial_numbers[i] > 0) || !std::isfinite(mu[i]) || !(se[i] > 0)) {
      throw FitError(std::string(who) + ": point " + std::to_string(i) +
                     " needs I > 0, finite mu and stderr > 0");
    }
    Point p;
    p.inertial_number = inertial_numbers[i];
    p.mu = mu[i];
    p.se = se[i];
    p.row = static_cast<int>(i);
    pts.push_back(p);
  }
  return pts;
}

// The shared-parameter fit over the groups (flow types): s shared, (c, a) per group.
JointRateLawFit FitJoint(RateLawKind law, const std::vector<std::vector<Point>>& groups,
                         const std::vector<RateLawFit>& meta, const FitOptions& o) {
  std::string nlopt_log;
  const double s0 = GlobalShape(law, groups, o, &nlopt_log);
  const size_t num_groups = groups.size();
  double shared = s0;
  std::vector<std::array<double, 2>> ca(num_groups);
  for (size_t g = 0; g < num_groups; ++g) {
    ProfileLinear(law, groups[g], s0, &ca[g][0], &ca[g][1]);
    ca[g][0] = std::max(ca[g][0], kMinPositive);
    ca[g][1] = std::max(ca[g][1], 1e-12);
  }
  ceres::Problem problem;
  ceres::LossFunction* loss = nullptr;
  if (o.robust_loss == RobustLoss::kHuber) loss = new ceres::HuberLoss(o.robust_scale);
  if (o.robust_loss == RobustLoss::kCauchy) loss = new ceres::CauchyLoss(o.robust_scale);
  int npts = 0;
  for (size_t g = 0; g < num_groups; ++g) {
    for (const auto& p : groups[g]) {
      problem.AddResidualBlock(
          new ceres::AutoDiffCostFunction<JointResidual, 1, 1, 2>(new JointResidual{law, p}), loss,
          &shared, ca[g].data());
      ++npts;
    }
    problem.SetParameterLowerBound(ca[g].data(), 0, kMinPositive);
    problem.SetParameterLowerBound(ca[g].data(), 1, 0.0);
  }
  problem.SetParameterLowerBound(&shared, 0, SharedMin(law, o));
  problem.SetParameterUpperBound(&shared, 0, SharedMax(law, o));
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::DENSE_QR;
  so.function_tolerance = o.function_tolerance;
  so.gradient_tolerance = o.gradient_tolerance;
  so.parameter_tolerance = o.parameter_tolerance;
  so.max_num_iterations = o.max_iterations;
  so.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);

  JointRateLawFit joint;
  joint.kind = law;
  joint.alpha = shared;
  joint.estimate.converged = summary.termination_type == ceres::CONVERGENCE;
  joint.estimate.iterations = static_cast<int>(summary.iterations.size());
  joint.estimate.solver_log = nlopt_log + internal::CeresLine(summary);
  const int n = static_cast<int>(1 + 2 * num_groups);
  std::vector<double*> blocks{&shared};
  std::vector<int> sizes{1};
  for (size_t g = 0; g < num_groups; ++g) {
    blocks.push_back(ca[g].data());
    sizes.push_back(2);
  }
  std::vector<double> full_cov;
  if (o.compute_covariance && npts > n && internal::JacobianWellConditioned(&problem)) {
    ceres::Covariance::Options co;
    co.algorithm_type = ceres::DENSE_SVD;
    ceres::Covariance cov(co);
    std::vector<std::pair<const double*, const double*>> pairs;
    for (size_t a = 0; a < blocks.size(); ++a) {
      for (size_t b = a; b < blocks.size(); ++b) pairs.push_back({blocks[a], blocks[b]});
    }
    if (cov.Compute(pairs, &problem)) {
      full_cov.assign(static_cast<size_t>(n * n), 0.0);
      std::vector<int> offset{0};
      for (size_t a = 0; a + 1 < sizes.size(); ++a) offset.push_back(offset.back() + sizes[a]);
      for (size_t a = 0; a < blocks.size(); ++a) {
        for (size_t b = 0; b < blocks.size(); ++b) {
          std::vector<double> c(static_cast<size_t>(sizes[a] * sizes[b]));
          cov.GetCovarianceBlock(blocks[a], blocks[b], c.data());
          for (int i = 0; i < sizes[a]; ++i) {
            for (int j = 0; j < sizes[b]; ++j) {
              full_cov[(offset[a] + i) * n + offset[b] + j] = c[i * sizes[b] + j];
            }
          }
        }
      }
    }
  }
  auto se_of = [&](int i) {
    return full_cov.empty() ? kNotAvailable : std::sqrt(std::max(0.0, full_cov[i * n + i]));
  };
  const auto names = internal::RateLawNames(law);
  joint.alpha_stderr = se_of(0);
  joint.estimate.parameters.push_back({names[2], shared, se_of(0)});
  std::vector<double> mm;
  std::vector<Point> flat;
  for (size_t g = 0; g < num_groups; ++g) {
    RateLawFit f = meta[g];
    const int gi = static_cast<int>(g);
    ParameterEstimate e;
    e.parameters = {{names[0], ca[g][0], se_of(1 + 2 * gi)},
                    {names[1], ca[g][1], se_of(2 + 2 * gi)},
                    {names[2], shared, se_of(0)}};
    if (law == RateLawKind::kJop) {
      f.jop = JopFit{};
      f.jop.ok = true;
      f.jop.law = {ca[g][0], ca[g][0] + ca[g][1], shared};
      f.jop.estimate = e;
    } else {
      f.law = {ca[g][0], ca[g][1], shared};
      f.estimate = e;
    }
    const std::string t = f.flow_type;
    joint.estimate.parameters.push_back({names[0] + "[" + t + "]", ca[g][0], se_of(1 + 2 * gi)});
    joint.estimate.parameters.push_back({names[1] + "[" + t + "]", ca[g][1], se_of(2 + 2 * gi)});
    std::vector<double> gm;
    for (const auto& p : groups[g]) {
      gm.push_back(internal::RateLawMu(law, ca[g][0], ca[g][1], shared, p.inertial_number));
      mm.push_back(gm.back());
      flat.push_back(p);
    }
    if (law == RateLawKind::kJop) {
      f.jop.misfit = internal::MisfitOf(gm, groups[g], 0.0);
    } else {
      f.misfit = internal::MisfitOf(gm, groups[g], 0.0);
    }
    joint.flow_types.push_back(f);
  }
  if (!full_cov.empty()) {
    joint.estimate.covariance.assign(n, std::vector<double>(n));
    joint.estimate.correlation.assign(n, std::vector<double>(n));
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j < n; ++j) {
        joint.estimate.covariance[i][j] = full_cov[i * n + j];
        const double d = std::sqrt(full_cov[i * n + i] * full_cov[j * n + j]);
        joint.estimate.correlation[i][j] = d > 0 ? full_cov[i * n + j] / d : (i == j ? 1.0 : 0.0);
      }
    }
  }
  joint.estimate.dof = npts - n;
  double chi2 = 0;
  for (size_t i = 0; i < flat.size(); ++i) {
    const double r = (mm[i] - flat[i].mu) / flat[i].se;
    chi2 += r * r;
  }
  joint.estimate.chi2 = chi2;
  joint.estimate.lower.push_back(SharedMin(law, o));
  joint.estimate.upper.push_back(SharedMax(law, o));
  for (size_t g = 0; g < num_groups; ++g) {
    joint.estimate.lower.insert(joint.estimate.lower.end(), {kMinPositive, 0.0});
    joint.estimate.upper.insert(joint.estimate.upper.end(), {kInfinity, kInfinity});
  }
  Diagnose(&joint.estimate, o);
  joint.misfit = internal::MisfitOf(mm, flat, 0.0);
  joint.aic = InformationCriterionValue(InformationCriterion::kAic, chi2, n, npts);
  joint.bic = InformationCriterionValue(InformationCriterion::kBic, chi2, n, npts);
  return joint;
}

}  // namespace

std::string_view ToString(InformationCriterion c) {
  return c == InformationCriterion::kBic ? "BIC" : "AIC";
}

InformationCriterion InformationCriterionFromString(std::string_view name) {
  if (name == "aic" || name == "AIC") return InformationCriterion::kAic;
  if (name == "bic" || name == "BIC") return InformationCriterion::kBic;
  throw std::invalid_argument("unknown information criterion '" + std::string(name) +
                              "' (expected aic or bic)");
}

double InformationCriterionValue(InformationCriterion c, double chi2, int parameters, int points) {
  if (c == InformationCriterion::kBic) {
    return chi2 + parameters * std::log(static_cast<double>(std::max(1, points)));
  }
  return chi2 + 2.0 * parameters;
}

void ChooseRateLaw(RateLawFit* f, const FitOptions& o) {
  const bool bic = o.criterion == InformationCriterion::kBic;
  const double vp = bic ? f->bic : f->aic;
  const std::string name(ToString(o.criterion));
  if (std::find(o.rate_laws.begin(), o.rate_laws.end(), RateLawKind::kPower) == o.rate_laws.end() &&
      f->jop.ok) {
    f->chosen = RateLawKind::kJop;
    f->choice = "jop (the only law asked for)";
    return;
  }
  if (!f->jop.ok || !std::isfinite(f->jop.aic)) {
    f->chosen = RateLawKind::kPower;
    f->choice = "power (the only law fitted)";
    return;
  }
  const double vj = bic ? f->jop.bic : f->jop.aic;
  const bool wp = f->estimate.BlockingWarnings() == 0, wj = f->jop.estimate.BlockingWarnings() == 0;
  std::string note;
  bool jop;
  if (o.allow_warnings || wp == wj) {
    jop = vj < vp;
    if (!o.allow_warnings && !wp) note = "; both have fit warnings";
  } else {
    jop = wj;  // the one without a warning
    note = std::string("; ") + (jop ? "power" : "jop") + " has fit warnings";
  }
  f->chosen = jop ? RateLawKind::kJop : RateLawKind::kPower;
  f->choice = std::string(jop ? "jop" : "power") + ": " + name + " " +
              internal::Fmt(jop ? vj : vp, 5) + " vs " + internal::Fmt(jop ? vp : vj, 5) + " (" +
              (jop ? "power" : "jop") + ")" + note;
}

RateLawFit FitPowerLaw(const std::vector<double>& inertial_numbers, const std::vector<double>& mu,
                       const std::vector<double>& se, const FitOptions& o) {
  return FitPowerLawPoints(PointsFrom(inertial_numbers, mu, se, "FitPowerLaw"), o);
}

JopFit FitJopLaw(const std::vector<double>& inertial_numbers, const std::vector<double>& mu,
                 const std::vector<double>& se, const FitOptions& o) {
  return FitJopPoints(PointsFrom(inertial_numbers, mu, se, "FitJopLaw"), o);
}

namespace internal {

// Per flow type fits and the shared-parameter joint fits over the irrotational flow types.
void FitRateLaws(const std::vector<DatasetRow>& rows, const FitOptions& o,
                 std::vector<RateLawFit>* per_type, JointRateLawFit* joint, bool* joint_ok,
                 JointRateLawFit* joint_jop, bool* joint_jop_ok,
                 std::vector<std::string>* warnings) {
  const bool want_power =
      std::find(o.rate_laws.begin(), o.rate_laws.end(), RateLawKind::kPower) != o.rate_laws.end();
  const bool want_jop =
      std::find(o.rate_laws.begin(), o.rate_laws.end(), RateLawKind::kJop) != o.rate_laws.end();
  std::map<std::string, std::vector<int>> groups;
  for (size_t i = 0; i < rows.size(); ++i)
    groups[rows[i].Flow().DatasetKey()].push_back(static_cast<int>(i));
  const auto all = PointsOf(rows, o);
  std::vector<std::vector<Point>> joint_groups;
  std::vector<RateLawFit> joint_meta;
  for (const auto& [key, idx] : groups) {
    std::vector<Point> pts;
    double theta_sum = 0;
    for (int i : idx) {
      pts.push_back(all[i]);
      theta_sum += rows[i].lode_angle_stress_deg;
    }
    RateLawFit meta;
    meta.flow_type = key;
    meta.simple_shear = rows[idx[0]].IsSimpleShear();
    meta.lode_angle_rate_deg = rows[idx[0]].lode_angle_rate_deg;
    meta.lode_angle_stress_deg_mean = theta_sum / static_cast<double>(idx.size());
    try {
      // The power law is always fitted (the reports and the per-flow-type model use it).
      RateLawFit f = FitPowerLawPoints(pts, o);
      f.flow_type = meta.flow_type;
      f.simple_shear = meta.simple_shear;
      f.lode_angle_rate_deg = meta.lode_angle_rate_deg;
      f.lode_angle_stress_deg_mean = meta.lode_angle_stress_deg_mean;
      if (want_jop) {
        try {
          f.jop = FitJopPoints(pts, o);
        } catch (const FitError& e) {
          f.jop.error = e.what();
        }
      }
      if (!want_power && f.jop.ok) {
        f.chosen = RateLawKind::kJop;
        f.choice = "jop (the only law asked for)";
      } else {
        ChooseRateLaw(&f, o);
      }
      per_type->push_back(f);
      if (!meta.simple_shear) {
        meta.distinct_inertial_numbers = f.distinct_inertial_numbers;
        joint_groups.push_back(pts);
        joint_meta.push_back(meta);
      }
    } catch (const FitError& e) {
      warnings->push_back("rate law for flow type " + key + " (rows from line " +
                          std::to_string(rows[idx[0]].source_line) + "): " + e.what());
    }
  }
  *joint_ok = false;
  *joint_jop_ok = false;
  if (joint_groups.size() < 2) {
    warnings->push_back(
        "joint rate law (shared parameter) needs >= 2 irrotational flow types with "
        ">= 3 inertial numbers each; skipped");
    return;
  }
  *joint = FitJoint(RateLawKind::kPower, joint_groups, joint_meta, o);
  *joint_ok = true;
  if (want_jop) {
    *joint_jop = FitJoint(RateLawKind::kJop, joint_groups, joint_meta, o);
    *joint_jop_ok = true;
  }
}

}  // namespace internal

constitutive::RheologyModel JointRateLawFit::Model() const {
  if (kind != RateLawKind::kPower) {
    throw std::logic_error("JointRateLawFit::Model: the per-flow-type form has power laws only");
  }
  std::vector<constitutive::FlowTypeLaw> laws;
  for (const auto& f : flow_types) {
    laws.push_back({f.lode_angle_stress_deg_mean * internal::kDeg, f.law});
  }
  return constitutive::RheologyModel::PerFlowType(laws);
}

}  // namespace lode::calibration
