// Joint μ(I, θ) surfaces: the envelope's parameters as power laws of I (RheologyModel
// separable form, docs/reference/envelopes.md §6a/b), by the paper protocol (power laws through the
// TXC and TXE flow types, envelopes.md §8 step 3) or by least squares over every row.
#include <ceres/jet.h>

#include <chrono>
#include <map>

#include "fit_internal.hpp"
#include "lode/calibration/diagnostics.hpp"
#include "lode/calibration/inertial_bins.hpp"

namespace lode::calibration {

using internal::Point;
namespace k = constitutive::kernels;

namespace internal {

EnvelopeFitAtI FitEnvelopeAtI(EnvelopeKind kind, FitProtocol protocol,
                              const std::vector<DatasetRow>& rows, double i_target,
                              const FitOptions& o);

constitutive::RheologyModel SurfaceModelOf(const SurfaceFit& s);

}  // namespace internal

namespace {

constexpr double kMinPositive = 1e-12;
constexpr double kInf = std::numeric_limits<double>::infinity();

std::vector<std::string> SurfaceNames(EnvelopeKind kind, RateLawKind law) {
  auto n = internal::RateLawNames(law);
  if (kind == EnvelopeKind::kWw) {
    const auto e = internal::RateLawNames(law, "_txe");
    n.insert(n.end(), e.begin(), e.end());
  }
  return n;
}

template <int N>
Prediction PredictN(EnvelopeKind kind, RateLawKind law, const ParameterEstimate& e,
                    double inertial_number, double theta) {
  using J = ceres::Jet<double, N>;
  J p[N];
  for (int i = 0; i < N; ++i) p[i] = J(e.parameters[i].value, i);
  const double x = std::clamp(std::sin(3.0 * theta), -1.0, 1.0);
  const J mu = internal::SurfaceMu(kind, law, p, inertial_number, theta, x);
  Prediction out;
  out.mu = mu.a;
  if (e.covariance.size() != static_cast<size_t>(N)) {
    out.standard_error = kNotAvailable;
    return out;
  }
  double var = 0;
  for (int i = 0; i < N; ++i) {
    for (int j = 0; j < N; ++j) var += mu.v[i] * e.covariance[i][j] * mu.v[j];
  }
  out.standard_error = std::sqrt(std::max(0.0, var));
  return out;
}

double TimeModel(const constitutive::RheologyModel& m, const std::vector<Point>& pts, int n) {
  if (n <= 0 || pts.empty()) return kNotAvailable;
  // Best of 3 blocks: the machine may be shared, the minimum is the least disturbed estimate.
  const int block = std::max(1, n / 3);
  double best = kInf;
  volatile double sink = 0;
  for (int rep = 0; rep < 3; ++rep) {
    const auto t0 = std::chrono::steady_clock::now();
    for (int i = 0; i < block; ++i) {
      const auto& p = pts[static_cast<size_t>(i) % pts.size()];
      sink = sink + m.Mu(p.inertial_number, p.theta);
    }
    const auto t1 = std::chrono::steady_clock::now();
    best = std::min(best, std::chrono::duration<double, std::nano>(t1 - t0).count() / block);
  }
  (void)sink;
  return best;
}

// Block-diagonal combination of two 3-parameter estimates (independent TXC and TXE fits).
ParameterEstimate Combine(const ParameterEstimate& a, const ParameterEstimate& b,
                          const std::vector<std::string>& names) {
  ParameterEstimate e;
  for (size_t i = 0; i < 3; ++i)
    e.parameters.push_back({names[i], a.parameters[i].value, a.parameters[i].standard_error});
  for (size_t i = 0; i < 3; ++i)
    e.parameters.push_back({names[i + 3], b.parameters[i].value, b.parameters[i].standard_error});
  if (a.covariance.size() == 3 && b.covariance.size() == 3) {
    e.covariance.assign(6, std::vector<double>(6, 0.0));
    e.correlation.assign(6, std::vector<double>(6, 0.0));
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) {
        e.covariance[i][j] = a.covariance[i][j];
        e.covariance[i + 3][j + 3] = b.covariance[i][j];
        e.correlation[i][j] = a.correlation[i][j];
        e.correlation[i + 3][j + 3] = b.correlation[i][j];
      }
    }
  }
  e.converged = a.converged && b.converged;
  e.iterations = a.iterations + b.iterations;
  e.lower = a.lower;
  e.lower.insert(e.lower.end(), b.lower.begin(), b.lower.end());
  e.upper = a.upper;
  e.upper.insert(e.upper.end(), b.upper.begin(), b.upper.end());
  e.solver_log = "TXC law:\n" + a.solver_log + "TXE law:\n" + b.solver_log;
  return e;
}

// The law's {c, a, s} fitted to (I, μ, se), as a starting point.
std::vector<double> LawStart(RateLawKind law, const std::vector<double>& inertial_numbers,
                             const std::vector<double>& m, const std::vector<double>& se,
                             const FitOptions& o) {
  if (law == RateLawKind::kJop) {
    const auto f = FitJopLaw(inertial_numbers, m, se, o);
    return {f.law.mu_1, f.law.mu_2 - f.law.mu_1, f.law.i_0};
  }
  const auto f = FitPowerLaw(inertial_numbers, m, se, o);
  return {f.law.mu_c, f.law.a, f.law.alpha};
}

}  // namespace

SurfaceFit FitSurface(EnvelopeKind kind, const std::vector<DatasetRow>& rows, const FitOptions& o) {
  if (!o.surface_law_by_criterion) return FitSurface(kind, o.surface_rate_law, rows, o);
  SurfaceFit p = FitSurface(kind, RateLawKind::kPower, rows, o);
  SurfaceFit j = FitSurface(kind, RateLawKind::kJop, rows, o);
  if (!p.ok || !j.ok) {
    SurfaceFit& r = p.ok ? p : j;
    r.law_choice = std::string(ToString(r.law)) +
                   " (the other law could not be fitted: " + (p.ok ? j.error : p.error) + ")";
    return r;
  }
  const bool bic = o.criterion == InformationCriterion::kBic;
  const double vp = bic ? p.bic : p.aic, vj = bic ? j.bic : j.aic;
  const bool wp = p.estimate.BlockingWarnings() == 0, wj = j.estimate.BlockingWarnings() == 0;
  bool jop;
  std::string note;
  if (o.allow_warnings || wp == wj) {
    jop = vj < vp;
    if (!o.allow_warnings && !wp) note = "; both have fit warnings";
  } else {
    jop = wj;
    note = std::string("; ") + (jop ? "power" : "jop") + " has fit warnings";
  }
  SurfaceFit& r = jop ? j : p;
  r.law_choice = std::string(jop ? "jop" : "power") + ": " + std::string(ToString(o.criterion)) +
                 " " + internal::Fmt(jop ? vj : vp, 5) + " vs " + internal::Fmt(jop ? vp : vj, 5) +
                 " (" + (jop ? "power" : "jop") + ")" + note;
  return r;
}

SurfaceFit FitSurface(EnvelopeKind kind, RateLawKind law, const std::vector<DatasetRow>& rows,
                      const FitOptions& o) {
  SurfaceFit s;
  s.kind = kind;
  s.protocol = o.protocol;
  s.law = law;
  const auto pts = internal::PointsOf(rows, o);
  const auto names = SurfaceNames(kind, law);
  const auto model = internal::SurfaceModelFunction(kind, law);
  const auto bins = BinByInertialNumber(rows, o.inertial_bin_tolerance);
  if (bins.size() < 3) {
    s.error = "needs runs at >= 3 distinct inertial numbers (power law mu_c + A I^alpha), got " +
              std::to_string(bins.size());
    return s;
  }
  try {
    if (o.protocol == FitProtocol::kPaper) {
      auto law_of = [&](double theta_d, const char* name) {
        std::vector<double> inertial_numbers, mu, se;
        for (const auto& p : pts) {
          const auto& r = rows[p.row];
          if (r.Flow().IsIrrotationalAt(theta_d)) {
            inertial_numbers.push_back(p.inertial_number);
            mu.push_back(p.mu);
            se.push_back(p.se);
          }
        }
        if (inertial_numbers.empty())
          throw FitError(std::string("no ") + name + " runs for the paper protocol");
        if (law == RateLawKind::kJop) return FitJopLaw(inertial_numbers, mu, se, o).estimate;
        return FitPowerLaw(inertial_numbers, mu, se, o).estimate;
      };
      const ParameterEstimate txc = law_of(-30.0, "TXC (theta_D = -30 deg)");
      if (kind == EnvelopeKind::kWw) {
        const ParameterEstimate txe = law_of(30.0, "TXE (theta_D = +30 deg)");
        s.estimate = Combine(txc, txe, names);
      } else {
        s.estimate = txc;
      }
      s.estimate.chi2 = internal::Chi2(
          model,
          [&] {
            std::vector<double> v;
            for (const auto& p : s.estimate.parameters) v.push_back(p.value);
            return v;
          }(),
          pts);
      s.estimate.dof = static_cast<int>(pts.size()) - model.parameters;
      Diagnose(&s.estimate, o);
    } else {
      // Starting points: (a) per-I least-squares envelopes chained through a power law,
      // (b) one power law through every row. Ceres from each; the lower χ² wins.
      std::vector<std::vector<double>> starts;
      {
        std::vector<double> inertial_numbers, m, se, e, se_e;
        for (const auto& [target, idx] : bins) {
          std::vector<DatasetRow> bin_rows;
          for (int i : idx) bin_rows.push_back(rows[i]);
          const auto f =
              internal::FitEnvelopeAtI(kind, FitProtocol::kLeastSquares, bin_rows, target, o);
          if (!f.ok) continue;
          inertial_numbers.push_back(f.inertial_number);
          m.push_back(f.mu_txc);
          double se_m = 0.01 * f.mu_txc;
          const double se0 = f.estimate.parameters[0].standard_error;
          if (kind == EnvelopeKind::kDp || kind == EnvelopeKind::kWw) {
            if (se0 > 0) se_m = se0;
          } else if (se0 > 0) {
            se_m = se0 * 6.0 * k::kSqrt3 / std::pow(3.0 - f.sin_phi, 2);
          }
          se.push_back(se_m);
          e.push_back(f.mu_txc * f.psi);
          se_e.push_back(se_m);
        }
        try {
          if (inertial_numbers.size() >= 3) {
            std::vector<double> st = LawStart(law, inertial_numbers, m, se, o);
            if (kind == EnvelopeKind::kWw) {
              const auto le = LawStart(law, inertial_numbers, e, se_e, o);
              st.insert(st.end(), le.begin(), le.end());
            }
            starts.push_back(st);
          }
        } catch (const FitError&) {
          // fall through to start (b)
        }
      }
      {
        std::vector<double> inertial_numbers, m, se;
        for (const auto& p : pts) {
          inertial_numbers.push_back(p.inertial_number);
          m.push_back(p.mu);
          se.push_back(p.se);
        }
        const auto l = LawStart(law, inertial_numbers, m, se, o);
        std::vector<double> st{l[0] * 1.1, l[1] * 1.1, l[2]};
        if (kind == EnvelopeKind::kWw) st.insert(st.end(), {l[0] * 0.9, l[1] * 0.9, l[2]});
        starts.push_back(st);
      }
      std::vector<double> lo, hi;
      const bool jop = law == RateLawKind::kJop;
      for (int j = 0; j < model.parameters; j += 3) {
        lo.insert(lo.end(), {kMinPositive, 0.0, jop ? o.i0_min : o.alpha_min});
        hi.insert(hi.end(), {kInf, kInf, jop ? o.i0_max : o.alpha_max});
      }
      bool have = false;
      for (const auto& st : starts) {
        auto est = internal::CeresFit(model, pts, st, lo, hi, names, o);
        if (!have || est.chi2 < s.estimate.chi2) {
          s.estimate = est;
          have = true;
        }
      }
    }
    // WW: Ψ(0) = μ_TXE(0)/μ_TXC(0) must lie in [½, 1]; an unconstrained fit outside is
    // refitted with Ψ(0) at the bound it crossed (docs/calibration.md).
    if (kind == EnvelopeKind::kWw) {
      const double psi0 = internal::WwPsiAtZero(s.estimate);
      if (psi0 > internal::kWwPsiMax || psi0 < internal::kWwPsiMin) {
        const double bound = psi0 > internal::kWwPsiMax ? internal::kWwPsiMax : internal::kWwPsiMin;
        std::vector<Point> fit_pts;
        std::vector<int> sections;
        for (const auto& pt : pts) {
          int section = 0;
          if (o.protocol == FitProtocol::kPaper) {
            const auto flow = rows[pt.row].Flow();
            if (!flow.IsIrrotationalAt(-30.0) && !flow.IsIrrotationalAt(30.0)) continue;
            section = flow.IsIrrotationalAt(-30.0) ? -1 : 1;
          }
          fit_pts.push_back(pt);
          sections.push_back(section);
        }
        std::vector<double> start;
        for (const auto& q : s.estimate.parameters) start.push_back(q.value);
        s.estimate =
            internal::FitWwAtPsiBound(law, bound, psi0, fit_pts, sections, pts, start, names, o);
      }
    }
  } catch (const FitError& e) {
    s.error = e.what();
    return s;
  }
  std::vector<double> p;
  for (const auto& q : s.estimate.parameters) p.push_back(q.value);
  s.model_mu.clear();
  std::vector<double> refs;
  for (const auto& pt : pts) {
    s.model_mu.push_back(model.value(p.data(), pt));
    refs.push_back(internal::RateLawMu(law, p[0], p[1], p[2], pt.inertial_number));
  }
  s.misfit = internal::MisfitOf(s.model_mu, pts, refs);
  const int np = static_cast<int>(pts.size());
  // Free parameters: the model's, less one where Ψ(0) is held at its bound.
  const int free = np - s.estimate.dof;
  s.aic = InformationCriterionValue(InformationCriterion::kAic, s.estimate.chi2, free, np);
  s.bic = InformationCriterionValue(InformationCriterion::kBic, s.estimate.chi2, free, np);
  try {
    const auto m = internal::SurfaceModelOf(s);
    s.ok = true;
    s.cost_ns_per_evaluation = TimeModel(m, pts, o.cost_evaluations);
  } catch (const std::exception& e) {
    s.ok = false;
    s.error = std::string("fitted parameters rejected by the rate law: ") + e.what();
  }
  return s;
}

namespace internal {
constitutive::RheologyModel SurfaceModelOf(const SurfaceFit& s) {
  const auto& e = s.estimate.parameters;
  const EnvelopeKind kind = s.kind;
  if (s.law == RateLawKind::kJop) {
    auto jop = [&](size_t i) {
      return constitutive::JopLaw{e.at(i).value, e.at(i).value + e.at(i + 1).value,
                                  e.at(i + 2).value};
    };
    if (kind == EnvelopeKind::kWw) {
      return constitutive::RheologyModel::SeparableWillamWarnkeJop(jop(0), jop(3));
    }
    return constitutive::RheologyModel::SeparableJop(kind, jop(0));
  }
  const constitutive::PowerLaw txc{e.at(0).value, e.at(1).value, e.at(2).value};
  if (kind == EnvelopeKind::kWw) {
    const constitutive::PowerLaw txe{e.at(3).value, e.at(4).value, e.at(5).value};
    return constitutive::RheologyModel::SeparableWillamWarnke(txc, txe);
  }
  return constitutive::RheologyModel::Separable(kind, txc);
}
}  // namespace internal

constitutive::RheologyModel SurfaceFit::Model() const {
  if (!ok) throw std::logic_error("SurfaceFit::Model: fit failed: " + error);
  return internal::SurfaceModelOf(*this);
}

Prediction SurfaceFit::Predict(double inertial_number, double lode_angle) const {
  if (!ok) throw std::logic_error("SurfaceFit::Predict: fit failed: " + error);
  if (kind == EnvelopeKind::kWw) {
    return PredictN<6>(kind, law, estimate, inertial_number, lode_angle);
  }
  return PredictN<3>(kind, law, estimate, inertial_number, lode_angle);
}

}  // namespace lode::calibration
