// Fit of the Lode map theta_sigma = g(theta_D; I) (lode_map_fit.hpp): nested candidates by
// bounded Ceres fits, chosen by an information criterion, with residuals of every run.
#include "lode/calibration/lode_map_fit.hpp"

#include <nlohmann/json.hpp>
#include <sstream>

#include "fit_internal.hpp"
#include "lode/constitutive/angle_label.hpp"

namespace lode::calibration {

using internal::Fmt;
using internal::FmtFixed;
using internal::kDeg;
using internal::Point;

double LodeMapFit::ReducedChi2() const {
  return dof > 0 ? chi2 / dof : std::numeric_limits<double>::quiet_NaN();
}

namespace {

// The map's shape on a point (Point::x = sin 3 theta_D, Point::inertial_number = measured I,
// Point::mu = measured theta_sigma in radians, Point::se its standard error).
struct Shape {
  int terms = 0, log_terms = 0;
  double i_min = 0, i_max = 0, i_ref = 1;
  double Ell(double i) const {
    return log_terms > 0 ? std::log(std::clamp(i, i_min, i_max) / i_ref) : 0.0;
  }
};

template <typename T>
T ThetaStress(const Shape& s, const T* p, const Point& pt) {
  T c[constitutive::kMaxLodeMapTerms], d[constitutive::kMaxLodeMapTerms];
  for (int k = 0; k < s.terms; ++k) {
    c[k] = p[k];
    d[k] = k < s.log_terms ? p[s.terms + k] : T(0.0);
  }
  T xs = constitutive::LodeMapXStress(pt.x, c, d, s.terms, s.Ell(pt.inertial_number));
  // A trial beyond the meridians (a non-monotone map) is held just inside, where asin has a
  // finite slope (the clamped value carries no derivative).
  constexpr double kEdge = 1.0 - 1e-12;
  if (xs > T(kEdge)) xs = T(kEdge);
  if (xs < T(-kEdge)) xs = T(-kEdge);
  using std::asin;
  return asin(xs) / 3.0;
}

template <int N>
struct Residual {
  Shape s;
  Point pt;
  template <typename T>
  bool operator()(const T* p, T* r) const {
    T q[6];  // a fixed-size copy (ThetaStress indexes by the run-time shape)
    for (int i = 0; i < 6; ++i) q[i] = i < N ? p[i] : T(0.0);
    r[0] = (ThetaStress(s, q, pt) - T(pt.mu)) / T(pt.se);
    return true;
  }
};

template <int N>
ceres::CostFunction* MakeCost(const Shape& s, const Point& pt) {
  return new ceres::AutoDiffCostFunction<Residual<N>, 1, N>(new Residual<N>{s, pt});
}

internal::ModelFunction MapModel(const Shape& s) {
  internal::ModelFunction m;
  m.parameters = s.terms + s.log_terms;
  m.value = [s](const double* p, const Point& pt) { return ThetaStress(s, p, pt); };
  m.cost = [s](const Point& pt) -> ceres::CostFunction* {
    switch (s.terms + s.log_terms) {
      case 1:
        return MakeCost<1>(s, pt);
      case 2:
        return MakeCost<2>(s, pt);
      case 3:
        return MakeCost<3>(s, pt);
      case 4:
        return MakeCost<4>(s, pt);
      case 5:
        return MakeCost<5>(s, pt);
      default:
        return MakeCost<6>(s, pt);
    }
  };
  return m;
}

constitutive::LodeAngleMap MapOf(const Shape& s, const std::vector<double>& p) {
  constitutive::LodeAngleMap m;
  m.terms = s.terms;
  for (int k = 0; k < s.terms; ++k) {
    m.c[k] = p[k];
    if (k < s.log_terms) m.c_log_i[k] = p[s.terms + k];
  }
  if (s.log_terms > 0) {
    m.reference_inertial_number = s.i_ref;
    m.inertial_number_min = s.i_min;
    m.inertial_number_max = s.i_max;
  }
  return m;
}

bool IsAxisymmetric(const DatasetRow& r) {
  return r.Flow().IsAxisymmetric();
}

}  // namespace

LodeMapFit FitLodeMap(const std::vector<DatasetRow>& rows, const FitOptions& o) {
  LodeMapFit f;
  f.criterion = o.lode_map_criterion;
  std::vector<Point> pts;
  auto fitted = [&](const DatasetRow& r) {
    if (IsAxisymmetric(r)) return false;
    return !r.IsSimpleShear() || o.lode_map_include_simple_shear;
  };
  auto se_of = [](const DatasetRow& r) {
    return std::max(r.lode_angle_stress_stderr_deg * kDeg, 1e-6);
  };
  Shape range;
  range.i_min = std::numeric_limits<double>::infinity();
  range.i_max = 0.0;
  for (size_t i = 0; i < rows.size(); ++i) {
    const DatasetRow& r = rows[i];
    if (!fitted(r)) continue;
    Point p;
    p.inertial_number = r.inertial_number;
    p.theta = r.lode_angle_rate_deg * kDeg;
    p.x = std::clamp(std::sin(3.0 * p.theta), -1.0, 1.0);
    p.mu = r.lode_angle_stress_deg * kDeg;
    p.se = se_of(r);
    p.row = static_cast<int>(i);
    pts.push_back(p);
    range.i_min = std::min(range.i_min, p.inertial_number);
    range.i_max = std::max(range.i_max, p.inertial_number);
  }
  f.rows_fitted = static_cast<int>(pts.size());
  if (pts.empty()) {
    f.error = "no irrotational run with |theta_D| < 30 deg: theta_sigma = g(theta_D) is not fitted";
    return f;
  }
  range.i_ref = std::sqrt(range.i_min * range.i_max);
  const bool i_spread = range.i_max > range.i_min * (1 + 1e-6);
  const double n = static_cast<double>(pts.size());
  auto criterion = [&](const LodeMapCandidate& c) { return f.criterion == "aic" ? c.aic : c.bic; };

  {  // identity
    LodeMapCandidate id;
    id.name = "identity";
    id.ok = true;
    for (const auto& p : pts) id.estimate.chi2 += std::pow((p.theta - p.mu) / p.se, 2);
    id.estimate.dof = f.rows_fitted;
    id.estimate.converged = true;
    id.aic = id.bic = id.estimate.chi2;
    f.candidates.push_back(id);
  }
  for (int terms = 1; terms <= constitutive::kMaxLodeMapTerms; ++terms) {
    for (int log_terms : {0, 1, terms}) {
      bool seen = false;
      for (const auto& c : f.candidates)
        seen = seen || (c.terms == terms && c.log_terms == log_terms);
      if (seen) continue;
      LodeMapCandidate c;
      c.terms = terms;
      c.log_terms = log_terms;
      c.parameters = terms + log_terms;
      c.name = "terms " + std::to_string(terms) + ", log-I terms " + std::to_string(log_terms);
      if (log_terms > 0 && !i_spread) {
        c.note = "the fitted runs have a single inertial number";
        f.candidates.push_back(c);
        continue;
      }
      if (c.parameters >= f.rows_fitted) {
        c.note = "needs more than " + std::to_string(c.parameters) + " runs";
        f.candidates.push_back(c);
        continue;
      }
      Shape s = range;
      s.terms = terms;
      s.log_terms = log_terms;
      std::vector<std::string> names;
      std::vector<double> lo, hi;
      for (int k = 0; k < terms; ++k) {
        names.push_back("c" + std::to_string(k));
        lo.push_back(-3.0);
        hi.push_back(3.0);
      }
      for (int k = 0; k < log_terms; ++k) {
        names.push_back("d" + std::to_string(k));
        lo.push_back(-1.0);
        hi.push_back(1.0);
      }
      FitOptions fo = o;
      c.estimate = internal::CeresFit(MapModel(s), pts, std::vector<double>(c.parameters, 0.0), lo,
                                      hi, names, fo);
      std::vector<double> p;
      for (const auto& q : c.estimate.parameters) p.push_back(q.value);
      c.map = MapOf(s, p);
      c.aic = c.estimate.chi2 + 2.0 * c.parameters;
      c.bic = c.estimate.chi2 + c.parameters * std::log(n);
      std::string why;
      if (!c.map.IsValid(&why)) {
        c.note = "refused: " + why;
      } else if (!c.estimate.converged) {
        c.note = "refused: Ceres did not converge";
      } else {
        c.ok = true;
      }
      f.candidates.push_back(c);
    }
  }
  for (size_t i = 0; i < f.candidates.size(); ++i) {
    const auto& c = f.candidates[i];
    if (!c.ok) continue;
    if (f.chosen < 0 || criterion(c) < criterion(f.candidates[f.chosen]) - 1e-12) {
      f.chosen = static_cast<int>(i);
    }
  }
  const LodeMapCandidate& ch = f.candidates[f.chosen];
  f.ok = true;
  f.map = ch.map;
  f.chi2 = ch.estimate.chi2;
  f.dof = f.rows_fitted - ch.parameters;
  for (size_t i = 0; i < rows.size(); ++i) {
    const DatasetRow& r = rows[i];
    LodeMapResidual e;
    e.source_line = r.source_line;
    e.flow_type = r.Flow().DatasetKey();
    e.simple_shear = r.IsSimpleShear();
    e.axisymmetric = IsAxisymmetric(r);
    e.fitted = fitted(r);
    e.inertial_number = r.inertial_number;
    e.lode_angle_rate_deg = r.lode_angle_rate_deg;
    e.lode_angle_stress_deg = r.lode_angle_stress_deg;
    e.lode_angle_stress_stderr_deg = se_of(r) / kDeg;
    e.model_deg = f.map.ThetaStress(r.lode_angle_rate_deg * kDeg, r.inertial_number) / kDeg;
    e.z = (e.lode_angle_stress_deg - e.model_deg) / e.lode_angle_stress_stderr_deg;
    if (e.fitted) {
      f.max_abs_z = std::max(f.max_abs_z, std::fabs(e.z));
    } else if (e.axisymmetric) {
      f.chi2_axisymmetric += e.z * e.z;
      ++f.rows_axisymmetric;
    } else if (e.simple_shear) {
      f.chi2_simple_shear += e.z * e.z;
      ++f.rows_simple_shear;
    }
    f.residuals.push_back(e);
  }
  return f;
}

namespace {

std::string MapFormula(const constitutive::LodeAngleMap& m) {
  if (m.IsIdentity()) return "theta_sigma = theta_D (identity)";
  std::ostringstream s;
  s << "x_sigma = x_D + (1 - x_D^2) (";
  for (int k = 0; k < m.terms; ++k) {
    if (k) s << " + ";
    s << "(" << Fmt(m.c[k], 5);
    if (m.c_log_i[k] != 0.0)
      s << " + " << Fmt(m.c_log_i[k], 4) << " ln(I/" << Fmt(m.reference_inertial_number, 4) << ")";
    s << ")";
    if (k == 1) s << " x_D";
    if (k >= 2) s << " x_D^" << k;
  }
  s << ")";
  if (m.DependsOnInertialNumber()) {
    s << ", I clamped to [" << Fmt(m.inertial_number_min, 4) << ", "
      << Fmt(m.inertial_number_max, 4) << "]";
  }
  return s.str();
}

}  // namespace

std::string LodeMapBriefReport(const LodeMapFit& f) {
  std::ostringstream o;
  if (!f.ok) {
    o << "Lode map theta_sigma = g(theta_D; I): not fitted: " << f.error << "\n";
    return o.str();
  }
  const auto& c = f.candidates[f.chosen];
  o << "Lode map theta_sigma = g(theta_D; I), chosen by " << f.criterion << " among "
    << f.candidates.size() << " candidates (" << c.name << "): " << MapFormula(f.map) << "\n";
  o << "  chi2/dof = " << Fmt(f.chi2, 4) << "/" << f.dof << " = " << Fmt(f.ReducedChi2(), 3)
    << " over " << f.rows_fitted << " non-axisymmetric irrotational runs, max |residual| "
    << FmtFixed(f.max_abs_z, 2) << " sigma";
  if (!f.map.IsIdentity()) {
    const double i = f.map.DependsOnInertialNumber() ? f.map.reference_inertial_number : 0.01;
    o << "; g(0) = " << FmtFixed(f.map.ThetaStress(0.0, i) / kDeg, 2)
      << " deg at I = " << Fmt(i, 3);
  }
  o << "\n";
  if (f.rows_axisymmetric + f.rows_simple_shear > 0) {
    o << "  checks (not fitted): TXC/TXE chi2 " << Fmt(f.chi2_axisymmetric, 4) << " for "
      << f.rows_axisymmetric << " runs, simple shear chi2 " << Fmt(f.chi2_simple_shear, 4)
      << " for " << f.rows_simple_shear << " runs\n";
  }
  return o.str();
}

std::string LodeMapMarkdown(const LodeMapFit& f) {
  std::ostringstream o;
  o << "## Lode map theta_sigma = g(theta_D; I)\n\n";
  if (!f.ok) {
    o << "Not fitted: " << f.error << "\n\n";
    return o.str();
  }
  o << "Form x_sigma = x_D + (1 - x_D^2) sum_k (c_k + d_k ln(I/I_ref)) x_D^k (x = sin 3 theta; "
       "TXC and TXE fixed), fitted to the measured theta_sigma of the "
    << f.rows_fitted << " non-axisymmetric irrotational runs; chosen by " << f.criterion << ".\n\n";
  o << "| candidate | parameters | chi2 | dof | chi2/dof | AIC | BIC | status |\n"
       "|---|---|---|---|---|---|---|---|\n";
  for (size_t i = 0; i < f.candidates.size(); ++i) {
    const auto& c = f.candidates[i];
    o << "| " << c.name << " | ";
    for (size_t k = 0; k < c.estimate.parameters.size(); ++k) {
      const auto& p = c.estimate.parameters[k];
      o << (k ? ", " : "") << p.name << " = " << Fmt(p.value, 4) << " ± "
        << Fmt(p.standard_error, 2);
    }
    const bool fitted = c.ok || !c.estimate.parameters.empty() || c.terms == 0;
    o << " | " << (fitted ? Fmt(c.estimate.chi2, 4) : "-") << " | " << f.rows_fitted - c.parameters
      << " | "
      << (fitted ? Fmt(c.estimate.chi2 / std::max(1, f.rows_fitted - c.parameters), 3) : "-")
      << " | " << (fitted ? Fmt(c.aic, 4) : "-") << " | " << (fitted ? Fmt(c.bic, 4) : "-") << " | "
      << (static_cast<int>(i) == f.chosen ? "**chosen**" : (c.ok ? "" : c.note)) << " |\n";
  }
  o << "\nChosen: " << MapFormula(f.map) << "; chi2/dof = " << Fmt(f.chi2, 4) << "/" << f.dof
    << " = " << Fmt(f.ReducedChi2(), 3) << ".\n\n";
  o << "Residuals (z = (measured - model)/stderr; TXC/TXE and simple-shear runs are checks, not "
       "fitted):\n\n| line | flow type | I | theta_D | theta_sigma | stderr | model | z | fitted "
       "|\n|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& e : f.residuals) {
    // The flow type as the reports print it (docs/cli.md "Labels"); JSON keeps e.flow_type.
    const std::string flow =
        e.simple_shear ? std::string("simple shear") : AngleLabel("θ_D", e.lode_angle_rate_deg);
    o << "| " << e.source_line << " | " << flow << " | " << Fmt(e.inertial_number, 4) << " | "
      << FmtFixed(e.lode_angle_rate_deg, 1) << " | " << FmtFixed(e.lode_angle_stress_deg, 2)
      << " | " << FmtFixed(e.lode_angle_stress_stderr_deg, 2) << " | " << FmtFixed(e.model_deg, 2)
      << " | " << FmtFixed(e.z, 2) << " | " << (e.fitted ? "yes" : "no") << " |\n";
  }
  o << "\n";
  return o.str();
}

std::string LodeMapJsonText(const LodeMapFit& f) {
  using nlohmann::json;
  auto num = [](double v) { return std::isfinite(v) ? json(v) : json(); };
  json j;
  j["ok"] = f.ok;
  j["error"] = f.error;
  j["criterion"] = f.criterion;
  j["rows_fitted"] = f.rows_fitted;
  if (f.ok) {
    j["chosen"] = f.candidates[f.chosen].name;
    j["chi2"] = f.chi2;
    j["dof"] = f.dof;
    j["reduced_chi2"] = num(f.ReducedChi2());
    j["max_abs_residual_sigma"] = f.max_abs_z;
    j["chi2_axisymmetric"] = f.chi2_axisymmetric;
    j["rows_axisymmetric"] = f.rows_axisymmetric;
    j["chi2_simple_shear"] = f.chi2_simple_shear;
    j["rows_simple_shear"] = f.rows_simple_shear;
  }
  j["candidates"] = json::array();
  for (const auto& c : f.candidates) {
    json x{{"name", c.name},
           {"terms", c.terms},
           {"log_terms", c.log_terms},
           {"parameters", c.parameters},
           {"ok", c.ok},
           {"note", c.note},
           {"chi2", num(c.estimate.chi2)},
           {"aic", num(c.aic)},
           {"bic", num(c.bic)}};
    x["values"] = json::array();
    x["stderrs"] = json::array();
    for (const auto& p : c.estimate.parameters) {
      x["values"].push_back(p.value);
      x["stderrs"].push_back(num(p.standard_error));
    }
    x["covariance"] = c.estimate.covariance;
    j["candidates"].push_back(x);
  }
  j["residuals"] = json::array();
  for (const auto& e : f.residuals) {
    j["residuals"].push_back({{"line", e.source_line},
                              {"flow_type", e.flow_type},
                              {"fitted", e.fitted},
                              {"inertial_number", e.inertial_number},
                              {"lode_angle_rate_deg", e.lode_angle_rate_deg},
                              {"lode_angle_stress_deg", e.lode_angle_stress_deg},
                              {"lode_angle_stress_stderr_deg", e.lode_angle_stress_stderr_deg},
                              {"model_deg", e.model_deg},
                              {"z", e.z}});
  }
  return j.dump();
}

}  // namespace lode::calibration
