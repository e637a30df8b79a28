// Fit driver, model selection, reports (brief table, full Markdown, JSON) and the model file.
#include <chrono>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "fit_internal.hpp"
#include "lode/calibration/diagnostics.hpp"
#include "lode/calibration/inertial_bins.hpp"
#include "lode/calibration/lode_map_fit.hpp"
#include "lode/constitutive/angle_label.hpp"
#include "lode/constitutive/model_file.hpp"
#include "lode/constitutive/version.hpp"

namespace lode::calibration {

namespace internal {
EnvelopeFitAtI FitEnvelopeAtI(EnvelopeKind kind, FitProtocol protocol,
                              const std::vector<DatasetRow>& rows, double i_target,
                              const FitOptions& o);
}  // namespace internal

using internal::Fmt;
using internal::FmtFixed;

namespace {

std::string KindName(EnvelopeKind k) {
  return std::string(constitutive::ToString(k));
}

std::string Pad(const std::string& s, size_t w) {
  const size_t width = DisplayWidth(s);
  return width >= w ? s + " " : s + std::string(w - width, ' ');
}

// A flow type as the reports print it: "simple shear" or "θ_D = −15°" (the JSON report and the
// parameter names keep the dataset key, e.g. "theta_D=-15.000000").
std::string FlowTypeLabel(const RateLawFit& r) {
  return r.simple_shear ? "simple shear" : AngleLabel("θ_D", r.lode_angle_rate_deg);
}

std::string PlusMinus(const FittedParameter& p, int sig = 5) {
  return Fmt(p.value, sig) + " ± " + Fmt(p.standard_error, 2);
}

std::string ParamList(const ParameterEstimate& e, int sig = 5) {
  std::string s;
  for (size_t i = 0; i < e.parameters.size(); ++i) {
    if (i) s += ", ";
    s += e.parameters[i].name + " = " + PlusMinus(e.parameters[i], sig);
  }
  return s;
}

std::string LineRange(const std::vector<DatasetRow>& rows, const std::vector<int>& idx) {
  int lo = 1 << 30, hi = 0;
  for (int i : idx) {
    lo = std::min(lo, rows[i].source_line);
    hi = std::max(hi, rows[i].source_line);
  }
  if (hi == 0) return "";
  return lo == hi ? "line " + std::to_string(lo)
                  : "lines " + std::to_string(lo) + "-" + std::to_string(hi);
}

nlohmann::json ToJ(const ParameterEstimate& e) {
  nlohmann::json j;
  j["parameters"] = nlohmann::json::array();
  auto num = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); };
  for (const auto& p : e.parameters) {
    j["parameters"].push_back(
        {{"name", p.name}, {"value", num(p.value)}, {"stderr", num(p.standard_error)}});
  }
  j["correlation"] = e.correlation;
  j["covariance"] = e.covariance;
  j["chi2"] = num(e.chi2);
  j["dof"] = e.dof;
  j["reduced_chi2"] = num(e.ReducedChi2());
  j["converged"] = e.converged;
  j["warnings"] = nlohmann::json::array();
  for (const auto& w : e.warnings) {
    j["warnings"].push_back({{"kind", std::string(ToString(w.kind))}, {"message", w.message}});
  }
  return j;
}

nlohmann::json RangesJ(const std::vector<constitutive::InertialRange>& r) {
  nlohmann::json j = nlohmann::json::array();
  for (const auto& x : r) j.push_back({x.min, x.max});
  return j;
}

// Names of the warnings ("-" when none), for table cells.
std::string WarningNames(const ParameterEstimate& e) {
  if (e.warnings.empty()) return "-";
  std::string s;
  for (const auto& w : e.warnings) s += (s.empty() ? "" : ", ") + std::string(ToString(w.kind));
  return s;
}

void IndentedWarnings(std::ostream& o, const ParameterEstimate& e, const std::string& indent) {
  for (const auto& line : WarningLines(e)) o << indent << "warning " << line << "\n";
}

// Measured I range of the rows of one flow type.
std::pair<double, double> IRangeOf(const std::vector<DatasetRow>& rows, const std::string& key) {
  double lo = std::numeric_limits<double>::infinity(), hi = 0;
  for (const auto& r : rows) {
    if (!key.empty() && r.Flow().DatasetKey() != key) continue;
    lo = std::min(lo, r.inertial_number);
    hi = std::max(hi, r.inertial_number);
  }
  return {lo, hi};
}

// Well-posed ranges of a rate law and the checks against the data and the constrained range.
void WellPosedChecks(RateLawFit* r, const std::vector<DatasetRow>& rows, const FitOptions& o) {
  const auto [lo, hi] = IRangeOf(rows, r->flow_type);
  r->inertial_number_min = lo;
  r->inertial_number_max = hi;
  if (r->law.mu_c > 0 || r->law.a > 0) {
    r->well_posed = WellPosedRangesOf(r->law);
    CheckWellPosed(&r->estimate, r->well_posed, lo, hi, "the data range");
    if (o.ConstrainWellPosed()) {
      CheckWellPosed(&r->estimate, r->well_posed, o.well_posed_min, o.well_posed_max,
                     "the constrained range");
    }
  }
  if (r->jop.ok) {
    r->jop.well_posed = WellPosedRangesOf(r->jop.law);
    CheckWellPosed(&r->jop.estimate, r->jop.well_posed, lo, hi, "the data range");
    if (o.ConstrainWellPosed()) {
      CheckWellPosed(&r->jop.estimate, r->jop.well_posed, o.well_posed_min, o.well_posed_max,
                     "the constrained range");
    }
  }
}

// Which joint law the criterion prefers.
std::string JointChoice(const FitReport& rep) {
  if (!rep.joint_rate_law_ok) return "";
  if (!rep.joint_jop_rate_law_ok) return "power (the only joint law fitted)";
  const bool bic = rep.options.criterion == InformationCriterion::kBic;
  const auto& p = rep.joint_rate_law;
  const auto& j = rep.joint_jop_rate_law;
  const double vp = bic ? p.bic : p.aic, vj = bic ? j.bic : j.aic;
  const bool wp = p.estimate.BlockingWarnings() == 0, wj = j.estimate.BlockingWarnings() == 0;
  bool jop;
  std::string note;
  if (rep.options.allow_warnings || wp == wj) {
    jop = vj < vp;
    if (!rep.options.allow_warnings && !wp) note = "; both have fit warnings";
  } else {
    jop = wj;
    note = std::string("; ") + (jop ? "power" : "jop") + " has fit warnings";
  }
  return std::string(jop ? "jop (shared I_0)" : "power (shared alpha)") + ": " +
         std::string(ToString(rep.options.criterion)) + " " + Fmt(jop ? vj : vp, 5) + " vs " +
         Fmt(jop ? vp : vj, 5) + note;
}

void WellPosedChecks(SurfaceFit* s, double lo, double hi, const FitOptions& o) {
  if (!s->ok) return;
  s->well_posed = WellPosedRangesOf(*s);
  CheckWellPosed(&s->estimate, s->well_posed, lo, hi, "the data range");
  if (o.ConstrainWellPosed()) {
    CheckWellPosed(&s->estimate, s->well_posed, o.well_posed_min, o.well_posed_max,
                   "the constrained range");
  }
}

nlohmann::json ToJ(const Misfit& m) {
  auto num = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); };
  return {{"rows", m.rows},
          {"rms_error", num(m.rms_error)},
          {"max_error", num(m.max_error)},
          {"rms_error_pct_txc", num(m.rms_error_pct_txc)},
          {"max_error_pct_txc", num(m.max_error_pct_txc)},
          {"max_relative_error_pct", num(m.max_relative_error_pct)}};
}

nlohmann::json JopJ(const JopFit& f) {
  auto num = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); };
  if (!f.ok) return {{"ok", false}, {"error", f.error}};
  return {{"ok", true},
          {"mu_1", f.law.mu_1},
          {"mu_2", f.law.mu_2},
          {"I_0", f.law.i_0},
          {"estimate", ToJ(f.estimate)},
          {"misfit", ToJ(f.misfit)},
          {"well_posed_inertial_ranges", RangesJ(f.well_posed)},
          {"aic", num(f.aic)},
          {"bic", num(f.bic)}};
}

std::vector<DatasetRow> RowsInRange(const std::vector<DatasetRow>& rows, const SceneRange& r) {
  std::vector<DatasetRow> out;
  for (const auto& row : rows) {
    if (row.inertial_number >= r.inertial_number_min * (1 - 1e-12) &&
        row.inertial_number <= r.inertial_number_max * (1 + 1e-12) &&
        row.lode_angle_stress_deg >= r.lode_angle_min_deg - 1e-9 &&
        row.lode_angle_stress_deg <= r.lode_angle_max_deg + 1e-9) {
      out.push_back(row);
    }
  }
  return out;
}

}  // namespace

bool SceneRange::IsValid(std::string* error) const {
  auto fail = [&](const char* m) {
    if (error) *error = m;
    return false;
  };
  if (!(inertial_number_min >= 0) || !(inertial_number_max >= inertial_number_min)) {
    return fail("need 0 <= inertial_number_min <= inertial_number_max");
  }
  if (!(lode_angle_min_deg >= -30.0 - 1e-9 && lode_angle_max_deg <= 30.0 + 1e-9 &&
        lode_angle_min_deg <= lode_angle_max_deg)) {
    return fail("need -30 <= lode_angle_min_deg <= lode_angle_max_deg <= 30");
  }
  return true;
}

const SurfaceFit* FitReport::Surface(EnvelopeKind kind) const {
  for (const auto& s : surfaces) {
    if (s.kind == kind) return &s;
  }
  return nullptr;
}

std::vector<double> DistinctMuS(const Dataset& dataset) {
  std::vector<double> v;
  for (const auto& r : dataset.rows) v.push_back(r.mu_s);
  std::sort(v.begin(), v.end());
  std::vector<double> out;
  for (double x : v) {
    if (out.empty() || std::fabs(x - out.back()) > 1e-9 * std::max(1.0, std::fabs(x)))
      out.push_back(x);
  }
  return out;
}

Dataset FilterByMuS(const Dataset& dataset, double mu_s) {
  Dataset d = dataset;
  auto keep = [&](const DatasetRow& r) {
    return std::fabs(r.mu_s - mu_s) <= 1e-9 * std::max(1.0, std::fabs(mu_s));
  };
  d.rows.clear();
  d.failed.clear();
  for (const auto& r : dataset.rows) {
    if (keep(r)) d.rows.push_back(r);
  }
  for (const auto& r : dataset.failed) {
    if (keep(r)) d.failed.push_back(r);
  }
  return d;
}

FitReport Fit(const Dataset& dataset, const FitOptions& o) {
  const auto t0 = std::chrono::steady_clock::now();
  std::string err;
  if (!o.IsValid(&err)) throw std::invalid_argument("FitOptions: " + err);
  FitReport rep;
  rep.dataset_path = dataset.path;
  if (dataset.sidecar) rep.dataset_command = dataset.sidecar->command;
  rep.options = o;
  const auto& rows = dataset.rows;
  rep.rows = static_cast<int>(rows.size());
  rep.failed_rows = static_cast<int>(dataset.failed.size());
  if (rows.empty()) {
    throw FitError(dataset.path + ": no usable rows (" + std::to_string(rep.failed_rows) +
                   " failed runs): nothing to fit");
  }
  const auto mus = DistinctMuS(dataset);
  if (mus.size() > 1) {
    std::string list;
    for (double m : mus) list += (list.empty() ? "" : ", ") + Fmt(m, 6);
    throw FitError(dataset.path + ": column 'mu_s': the dataset mixes " +
                   std::to_string(mus.size()) + " interparticle frictions (mu_s = " + list +
                   "); a fit is for one material: select one (lode fit --mu-s)");
  }
  rep.mu_s = mus.front();
  const auto bins = BinByInertialNumber(rows, o.inertial_bin_tolerance);
  if (bins.size() < 3) {
    std::string list;
    for (const auto& [t, idx] : bins) {
      list += (list.empty() ? "" : "; ") + std::string("I = ") + Fmt(t, 4) + " at " +
              LineRange(rows, idx);
    }
    throw FitError(dataset.path + ": column 'inertial_number_target': the runs cover only " +
                   std::to_string(bins.size()) + " distinct inertial number(s) (" + list +
                   "); the rate law mu_c + A I^alpha needs >= 3");
  }
  {
    std::set<std::string> types;
    double tmin = 1e9, tmax = -1e9;
    for (const auto& r : rows) {
      types.insert(r.Flow().DatasetKey());
      tmin = std::min(tmin, r.lode_angle_stress_deg);
      tmax = std::max(tmax, r.lode_angle_stress_deg);
    }
    if (types.size() < 2 || tmax - tmin < 1.0) {
      std::vector<int> all(rows.size());
      for (size_t i = 0; i < rows.size(); ++i) all[i] = static_cast<int>(i);
      throw FitError(dataset.path + ": column 'lode_angle_stress_deg': all runs (" +
                     LineRange(rows, all) + ") are at a single Lode angle (theta_sigma in [" +
                     Fmt(tmin, 4) + ", " + Fmt(tmax, 4) + "] deg, " + std::to_string(types.size()) +
                     " flow type(s)); an envelope's shape needs >= 2 distinct Lode angles");
    }
  }
  for (const auto& b : bins) rep.inertial_bins.push_back(b.inertial_number_target);
  internal::FitRateLaws(rows, o, &rep.rate_laws, &rep.joint_rate_law, &rep.joint_rate_law_ok,
                        &rep.joint_jop_rate_law, &rep.joint_jop_rate_law_ok, &rep.warnings);
  for (const auto& [target, idx] : bins) {
    std::vector<DatasetRow> bin_rows;
    for (int i : idx) bin_rows.push_back(rows[i]);
    for (auto kind : o.models) {
      for (auto protocol : {FitProtocol::kPaper, FitProtocol::kLeastSquares}) {
        rep.envelopes.push_back(internal::FitEnvelopeAtI(kind, protocol, bin_rows, target, o));
        const auto& f = rep.envelopes.back();
        if (!f.ok) {
          rep.warnings.push_back(KindName(kind) + " " + std::string(ToString(protocol)) +
                                 " envelope (" + LineRange(rows, idx) + "): " + f.error);
        }
      }
    }
  }
  for (auto kind : o.models) {
    rep.surfaces.push_back(FitSurface(kind, rows, o));
    if (!rep.surfaces.back().ok) {
      rep.warnings.push_back(KindName(kind) + " surface: " + rep.surfaces.back().error);
    }
  }
  {
    const auto [lo, hi] = IRangeOf(rows, "");
    rep.inertial_number_min = lo;
    rep.inertial_number_max = hi;
    for (auto& r : rep.rate_laws) WellPosedChecks(&r, rows, o);
    if (rep.joint_rate_law_ok) {
      for (auto& r : rep.joint_rate_law.flow_types) WellPosedChecks(&r, rows, o);
    }
    if (rep.joint_jop_rate_law_ok) {
      for (auto& r : rep.joint_jop_rate_law.flow_types) WellPosedChecks(&r, rows, o);
    }
    for (auto& r : rep.rate_laws) ChooseRateLaw(&r, o);  // again: ill_posed may have been added
    rep.joint_choice = JointChoice(rep);
    for (auto& s : rep.surfaces) WellPosedChecks(&s, lo, hi, o);
  }
  for (const auto& s : rep.surfaces) {
    if (s.ok) rep.ranking.push_back(s.kind);
  }
  if (o.fit_lode_map) rep.lode_map = std::make_shared<LodeMapFit>(FitLodeMap(rows, o));
  std::stable_sort(rep.ranking.begin(), rep.ranking.end(), [&](EnvelopeKind a, EnvelopeKind b) {
    return rep.Surface(a)->misfit.rms_error < rep.Surface(b)->misfit.rms_error;
  });
  rep.fit_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return rep;
}

ModelSelection SelectModel(const Dataset& dataset, const FitOptions& options, double tolerance_pct,
                           const SceneRange& range) {
  std::string err;
  if (!range.IsValid(&err)) throw std::invalid_argument("SceneRange: " + err);
  if (!(tolerance_pct > 0)) throw std::invalid_argument("tolerance must be > 0 %");
  ModelSelection sel;
  sel.tolerance_pct = tolerance_pct;
  sel.range = range;
  const auto rows = RowsInRange(dataset.rows, range);
  sel.rows_in_range = static_cast<int>(rows.size());
  // The scene's fit is least squares over the rows it will see (the paper protocol needs TXC
  // and TXE runs, which a restricted range may not contain).
  FitOptions o = options;
  o.protocol = FitProtocol::kLeastSquares;
  if (rows.empty()) {
    sel.reason = "no dataset rows inside the scene's range";
    return sel;
  }
  std::vector<SurfaceFit> fits;
  const auto [data_lo, data_hi] = IRangeOf(rows, "");
  // The scene's I range where it is given, else the range of the rows in it.
  const double scene_lo = range.inertial_number_min > 0 ? range.inertial_number_min : data_lo;
  const double scene_hi =
      std::isfinite(range.inertial_number_max) && range.inertial_number_max < 1e300
          ? range.inertial_number_max
          : data_hi;
  for (auto kind : o.models) {
    fits.push_back(FitSurface(kind, rows, o));
    WellPosedChecks(&fits.back(), data_lo, data_hi, o);
    if (fits.back().ok && (scene_lo != data_lo || scene_hi != data_hi)) {
      CheckWellPosed(&fits.back().estimate, fits.back().well_posed, scene_lo, scene_hi,
                     "the scene range");
    }
    ModelSelection::Candidate c;
    c.kind = kind;
    c.fitted = fits.back().ok;
    if (c.fitted) {
      c.max_relative_error_pct = fits.back().misfit.max_relative_error_pct;
      c.rms_error_pct_txc = fits.back().misfit.rms_error_pct_txc;
      c.cost_ns_per_evaluation = fits.back().cost_ns_per_evaluation;
      c.meets_tolerance = c.max_relative_error_pct <= tolerance_pct;
      c.warnings = fits.back().estimate.BlockingWarnings();
      c.qualifies = c.meets_tolerance && (o.allow_warnings || c.warnings == 0);
    }
    sel.candidates.push_back(c);
  }
  // Cheapest qualifying model. Timings are noisy: costs within 15 % count as equal and the
  // fewer parameters, then the smaller error, wins.
  int best = -1;
  for (size_t i = 0; i < sel.candidates.size(); ++i) {
    const auto& c = sel.candidates[i];
    if (!c.qualifies) continue;
    if (best < 0) {
      best = static_cast<int>(i);
      continue;
    }
    const auto& b = sel.candidates[best];
    const double cb = std::isfinite(b.cost_ns_per_evaluation) ? b.cost_ns_per_evaluation : 0;
    const double cc = std::isfinite(c.cost_ns_per_evaluation) ? c.cost_ns_per_evaluation : 0;
    const int pb = internal::SurfaceParameterCount(b.kind);
    const int pc = internal::SurfaceParameterCount(c.kind);
    bool better;
    if (cc < 0.85 * cb) {
      better = true;
    } else if (cb < 0.85 * cc) {
      better = false;
    } else if (pc != pb) {
      better = pc < pb;
    } else {
      better = c.max_relative_error_pct < b.max_relative_error_pct;
    }
    if (better) best = static_cast<int>(i);
  }
  if (best >= 0) {
    sel.ok = true;
    sel.kind = sel.candidates[best].kind;
    sel.surface = fits[best];
    sel.reason = KindName(sel.kind) + " is the cheapest model (" +
                 Fmt(sel.candidates[best].cost_ns_per_evaluation, 3) +
                 " ns/evaluation) whose max error (relative to each run's own mu) over the " +
                 std::to_string(rows.size()) + " runs in range is within " + Fmt(tolerance_pct, 3) +
                 " % (" + Fmt(sel.candidates[best].max_relative_error_pct, 3) + " %)" +
                 (o.allow_warnings ? " (fits with warnings allowed)" : " and that has no warning");
  } else {
    int acc = -1;
    for (size_t i = 0; i < sel.candidates.size(); ++i) {
      if (!sel.candidates[i].fitted) continue;
      if (acc < 0 ||
          sel.candidates[i].max_relative_error_pct < sel.candidates[acc].max_relative_error_pct) {
        acc = static_cast<int>(i);
      }
    }
    if (acc >= 0) {
      sel.kind = sel.candidates[acc].kind;
      sel.surface = fits[acc];
      sel.reason = "no model meets " + Fmt(tolerance_pct, 3) + " % over the " +
                   std::to_string(rows.size()) + " runs in range" +
                   (o.allow_warnings ? "" : " without a fit warning") + "; the most accurate is " +
                   KindName(sel.kind) + " (max error " +
                   Fmt(sel.candidates[acc].max_relative_error_pct, 3) +
                   " % of the run's own mu; the surface table's % are of mu_TXC)";
    } else {
      sel.reason = "no model could be fitted to the runs in range";
    }
  }
  return sel;
}

std::string FitReport::BriefReport() const {
  std::ostringstream o;
  std::set<std::string> types;
  o << "lode fit: " << dataset_path << ", mu_s = " << Fmt(mu_s, 4) << " (" << rows << " runs, "
    << failed_rows << " failed, " << inertial_bins.size() << " inertial numbers); surfaces by "
    << ToString(options.protocol) << "\n";
  o << "mu(I, theta_sigma) surfaces, errors over all runs (mu units; % of the model's "
       "mu_TXC(I)):\n";
  o << "  rank model  RMS err    RMS %   max err    max %   red.chi2   ns/eval  parameters\n";
  int rank = 0;
  std::vector<const SurfaceFit*> order;
  for (auto k : ranking) order.push_back(Surface(k));
  for (const auto& s : surfaces) {
    if (!s.ok) order.push_back(&s);
  }
  for (const SurfaceFit* s : order) {
    if (s->ok) {
      o << "  " << Pad(std::to_string(++rank), 5) << Pad(KindName(s->kind), 7)
        << Pad(Fmt(s->misfit.rms_error, 3), 11) << Pad(FmtFixed(s->misfit.rms_error_pct_txc, 2), 8)
        << Pad(Fmt(s->misfit.max_error, 3), 11) << Pad(FmtFixed(s->misfit.max_error_pct_txc, 2), 8)
        << Pad(Fmt(s->estimate.ReducedChi2(), 3), 11)
        << Pad(FmtFixed(s->cost_ns_per_evaluation, 1), 10) << ParamList(s->estimate, 4) << "\n";
    } else {
      o << "  -    " << Pad(KindName(s->kind), 7) << "not fitted: " << s->error << "\n";
    }
  }
  o << "Diagnostics of the surfaces (well-posed I by Barker et al. 2015 at TXC, pure shear and "
       "TXE; data I in ["
    << Fmt(inertial_number_min, 3) << ", " << Fmt(inertial_number_max, 3) << "]):\n";
  for (const auto& s : surfaces) {
    if (!s.ok) continue;
    o << "  " << Pad(KindName(s.kind), 5)
      << Pad("(" + std::string(constitutive::ToString(s.law)) + ")", 8) << "well-posed I in "
      << constitutive::FormatRanges(s.well_posed) << "; "
      << (s.estimate.warnings.empty() ? "no warning"
                                      : std::to_string(s.estimate.warnings.size()) + " warning(s)")
      << (s.law_choice.empty() ? "" : "; law " + s.law_choice) << "\n";
    IndentedWarnings(o, s.estimate, "       ");
  }
  // TXE and Psi at each I from the least-squares envelopes.
  o << "Envelope at each I (least squares over theta): RMS % of mu_TXC | mu_TXE pred | Psi pred "
       "(measured in brackets)\n";
  o << "  I          ";
  for (auto k : options.models) o << Pad(KindName(k), 26);
  o << "\n";
  for (double t : inertial_bins) {
    o << "  " << Pad(Fmt(t, 4), 11);
    std::string meas;
    for (auto k : options.models) {
      const EnvelopeFitAtI* f = nullptr;
      for (const auto& e : envelopes) {
        if (e.kind == k && e.protocol == FitProtocol::kLeastSquares &&
            e.inertial_number_target == t)
          f = &e;
      }
      if (!f || !f->ok) {
        o << Pad("-", 26);
        continue;
      }
      meas = "[mu_TXE " + Fmt(f->mu_txe_measured, 4) + ", Psi " + Fmt(f->psi_measured, 4) + "]";
      o << Pad(FmtFixed(f->misfit.rms_error_pct_txc, 2) + " | " + Fmt(f->mu_txe_predicted, 4) +
                   " | " + Fmt(f->psi_predicted, 4),
               26);
    }
    o << meas << "\n";
  }
  o << "Rate law mu = mu_c + A I^alpha per flow type (theta_sigma = mean measured stress Lode "
       "angle, deg):\n";
  for (const auto& r : rate_laws) {
    o << "  " << Pad(FlowTypeLabel(r), 22) << "theta_sigma "
      << Pad(FmtFixed(r.lode_angle_stress_deg_mean, 2), 8) << ParamList(r.estimate, 4)
      << "; well-posed I in " << constitutive::FormatRanges(r.well_posed) << "\n";
    IndentedWarnings(o, r.estimate, "    ");
    if (r.jop.ok) {
      o << "  " << Pad("", 22) << "jop: mu_1 = " << PlusMinus(r.jop.estimate.parameters[0], 4)
        << ", mu_2 = " << Fmt(r.jop.law.mu_2, 4)
        << ", I_0 = " << PlusMinus(r.jop.estimate.parameters[2], 4) << "; well-posed I in "
        << constitutive::FormatRanges(r.jop.well_posed) << "\n";
      IndentedWarnings(o, r.jop.estimate, "    ");
    }
    o << "  " << Pad("", 22) << "chosen: " << r.choice << "\n";
  }
  if (joint_rate_law_ok) {
    o << "  joint (shared alpha over " << joint_rate_law.flow_types.size()
      << " irrotational flow types): alpha = " << Fmt(joint_rate_law.alpha, 5) << " ± "
      << Fmt(joint_rate_law.alpha_stderr, 2) << ", red.chi2 "
      << Fmt(joint_rate_law.estimate.ReducedChi2(), 3) << "\n";
    IndentedWarnings(o, joint_rate_law.estimate, "    ");
    for (const auto& f : joint_rate_law.flow_types) {
      o << "    " << Pad(FlowTypeLabel(f), 22) << "well-posed I in "
        << constitutive::FormatRanges(f.well_posed) << "\n";
      for (const auto& w : f.estimate.warnings) {
        if (w.kind == FitWarningKind::kIllPosed)
          o << "      warning ill_posed: " << w.message << "\n";
      }
    }
  }
  if (joint_jop_rate_law_ok) {
    const auto& joint = joint_jop_rate_law;
    o << "  joint jop (shared I_0 over " << joint.flow_types.size()
      << " irrotational flow types): I_0 = " << Fmt(joint.alpha, 5) << " ± "
      << Fmt(joint.alpha_stderr, 2) << ", red.chi2 " << Fmt(joint.estimate.ReducedChi2(), 3)
      << "\n";
    IndentedWarnings(o, joint.estimate, "    ");
    for (const auto& f : joint.flow_types) {
      o << "    " << Pad(FlowTypeLabel(f), 22) << "well-posed I in "
        << constitutive::FormatRanges(f.jop.well_posed) << "\n";
      for (const auto& w : f.jop.estimate.warnings) {
        if (w.kind == FitWarningKind::kIllPosed)
          o << "      warning ill_posed: " << w.message << "\n";
      }
    }
  }
  if (!joint_choice.empty()) o << "  joint law chosen: " << joint_choice << "\n";
  if (lode_map) o << LodeMapBriefReport(*lode_map);
  if (has_selection) o << "Model selection: " << selection.reason << "\n";
  if (!warnings.empty())
    o << warnings.size() << " other warning(s) (fits not made); see the full report\n";
  o << "fit time " << FmtFixed(fit_seconds * 1e3, 1) << " ms\n";
  return o.str();
}

std::string FitReport::FullReport() const {
  std::ostringstream o;
  o << "# lode fit report\n\n";
  o << "- dataset: `" << dataset_path << "` (" << rows << " runs used, " << failed_rows
    << " failed runs ignored), mu_s = " << Fmt(mu_s, 6) << "\n";
  if (!dataset_command.empty()) o << "- dataset command: `" << dataset_command << "`\n";
  o << "- surface protocol: " << ToString(options.protocol) << "; lode " << lode::Version() << "\n";
  o << "- conventions: " << lode::Conventions() << "\n";
  o << "- Lode angle used in every envelope/surface fit: the measured stress Lode angle "
       "theta_sigma "
       "(simple-shear runs enter by their theta_sigma; they are a separate flow type for the rate "
       "law).\n";
  o << "- errors: |mu_model - mu|; % values relative to mu_TXC (= relative to sigma_TXC at equal "
       "P); "
       "standard errors from the Ceres covariance, unscaled (reduced chi2 shows the misfit).\n";
  o << "- fit time: " << FmtFixed(fit_seconds * 1e3, 2) << " ms\n\n";

  o << "## Ranking of the mu(I, theta) surfaces (by RMS error)\n\n";
  o << "| rank | model | RMS err | RMS % TXC | max err | max % TXC | max rel % | chi2/dof | "
       "ns/eval |\n";
  o << "|---|---|---|---|---|---|---|---|---|\n";
  int rank = 0;
  for (auto k : ranking) {
    const SurfaceFit* s = Surface(k);
    o << "| " << ++rank << " | " << KindName(k) << " | " << Fmt(s->misfit.rms_error, 4) << " | "
      << FmtFixed(s->misfit.rms_error_pct_txc, 3) << " | " << Fmt(s->misfit.max_error, 4) << " | "
      << FmtFixed(s->misfit.max_error_pct_txc, 3) << " | "
      << FmtFixed(s->misfit.max_relative_error_pct, 3) << " | " << Fmt(s->estimate.chi2, 4) << "/"
      << s->estimate.dof << " | " << FmtFixed(s->cost_ns_per_evaluation, 1) << " |\n";
  }
  o << "\n## Surfaces: parameters\n\n";
  for (const auto& s : surfaces) {
    o << "### " << KindName(s.kind) << "\n\n";
    if (!s.ok) {
      o << "Not fitted: " << s.error << "\n\n";
      continue;
    }
    for (const auto& p : s.estimate.parameters)
      o << "- " << p.name << " = " << PlusMinus(p, 8) << "\n";
    o << "- rate law of mu_TXC(I)" << (s.kind == EnvelopeKind::kWw ? " and mu_TXE(I)" : "") << ": "
      << constitutive::ToString(s.law) << (s.law_choice.empty() ? "" : " (" + s.law_choice + ")")
      << "; AIC " << Fmt(s.aic, 5) << ", BIC " << Fmt(s.bic, 5) << "\n";
    o << "- converged: " << (s.estimate.converged ? "yes" : "no") << ", iterations "
      << s.estimate.iterations << "\n";
    o << "- well-posed (Barker et al. 2015, at TXC, pure shear and TXE) for I in "
      << constitutive::FormatRanges(s.well_posed) << "\n";
    if (s.estimate.warnings.empty()) o << "- warnings: none\n";
    for (const auto& line : WarningLines(s.estimate)) o << "- warning " << line << "\n";
    if (!s.estimate.correlation.empty()) {
      o << "\nCorrelation matrix:\n\n|   |";
      for (const auto& p : s.estimate.parameters) o << " " << p.name << " |";
      o << "\n|---|";
      for (size_t i = 0; i < s.estimate.parameters.size(); ++i) o << "---|";
      o << "\n";
      for (size_t i = 0; i < s.estimate.parameters.size(); ++i) {
        o << "| " << s.estimate.parameters[i].name << " |";
        for (size_t j = 0; j < s.estimate.parameters.size(); ++j) {
          o << " " << FmtFixed(s.estimate.correlation[i][j], 3) << " |";
        }
        o << "\n";
      }
    }
    o << "\nPredicted mu with 1-sigma band (propagated covariance):\n\n| I | TXC | pure shear | "
         "TXE |\n|---|---|---|---|\n";
    for (double t : inertial_bins) {
      o << "| " << Fmt(t, 4) << " |";
      for (double th : {-internal::kPi / 6, 0.0, internal::kPi / 6}) {
        const auto p = s.Predict(t, th);
        o << " " << Fmt(p.mu, 5) << " ± " << Fmt(p.standard_error, 2) << " |";
      }
      o << "\n";
    }
    o << "\n";
  }
  o << "## Envelopes at each I\n\n";
  o << "| I | model | protocol | parameters | RMS err | RMS % TXC | max err | max % TXC | mu_TXE "
       "pred | mu_TXE meas | Psi pred | Psi meas |\n";
  o << "|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& e : envelopes) {
    o << "| " << Fmt(e.inertial_number_target, 4) << " | " << KindName(e.kind) << " | "
      << ToString(e.protocol) << " | ";
    if (!e.ok) {
      o << "not fitted: " << e.error << " | | | | | | | | |\n";
      continue;
    }
    o << ParamList(e.estimate, 6) << " | " << Fmt(e.misfit.rms_error, 4) << " | "
      << FmtFixed(e.misfit.rms_error_pct_txc, 3) << " | " << Fmt(e.misfit.max_error, 4) << " | "
      << FmtFixed(e.misfit.max_error_pct_txc, 3) << " | " << Fmt(e.mu_txe_predicted, 5) << " | "
      << Fmt(e.mu_txe_measured, 5) << " | " << Fmt(e.psi_predicted, 5) << " | "
      << Fmt(e.psi_measured, 5) << " |\n";
  }
  o << "\n## Rate law per flow type\n\n| flow type | mean theta_sigma [deg] | mu_c | A | alpha | "
       "chi2/dof | max rel err % | well-posed I | warnings "
       "|\n|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& r : rate_laws) {
    o << "| " << FlowTypeLabel(r) << " | " << FmtFixed(r.lode_angle_stress_deg_mean, 3) << " | "
      << PlusMinus(r.estimate["mu_c"], 6) << " | " << PlusMinus(r.estimate["A"], 6) << " | "
      << PlusMinus(r.estimate["alpha"], 6) << " | " << Fmt(r.estimate.chi2, 4) << "/"
      << r.estimate.dof << " | " << FmtFixed(r.misfit.max_relative_error_pct, 3) << " | "
      << constitutive::FormatRanges(r.well_posed) << " | " << WarningNames(r.estimate) << " |\n";
  }
  bool have_jop = false;
  for (const auto& r : rate_laws) have_jop = have_jop || r.jop.ok;
  if (have_jop) {
    o << "\nJop law mu = mu_1 + (mu_2 - mu_1)/(1 + I_0/I) per flow type, and the choice by "
      << ToString(options.criterion)
      << ":\n\n| flow type | mu_1 | mu_2 | I_0 | chi2/dof | well-posed I | warnings | AIC power | "
         "AIC jop | BIC power | BIC jop | chosen "
         "|\n|---|---|---|---|---|---|---|---|---|---|---|---|\n";
    for (const auto& r : rate_laws) {
      if (!r.jop.ok) continue;
      o << "| " << FlowTypeLabel(r) << " | " << PlusMinus(r.jop.estimate.parameters[0], 6) << " | "
        << Fmt(r.jop.law.mu_2, 6) << " | " << PlusMinus(r.jop.estimate.parameters[2], 6) << " | "
        << Fmt(r.jop.estimate.chi2, 4) << "/" << r.jop.estimate.dof << " | "
        << constitutive::FormatRanges(r.jop.well_posed) << " | " << WarningNames(r.jop.estimate)
        << " | " << Fmt(r.aic, 5) << " | " << Fmt(r.jop.aic, 5) << " | " << Fmt(r.bic, 5) << " | "
        << Fmt(r.jop.bic, 5) << " | " << r.choice << " |\n";
    }
  }
  o << "\nWarnings of the rate laws:\n\n";
  bool any = false;
  for (const auto& r : rate_laws) {
    for (const auto& line : WarningLines(r.estimate)) {
      o << "- " << FlowTypeLabel(r) << " (power): " << line << "\n";
      any = true;
    }
    for (const auto& line : WarningLines(r.jop.estimate)) {
      o << "- " << FlowTypeLabel(r) << " (jop): " << line << "\n";
      any = true;
    }
  }
  if (!any) o << "- none\n";
  if (joint_rate_law_ok) {
    const auto& joint = joint_rate_law;
    o << "\nJoint fit with a theta-dependent mu_c, A and one shared alpha = " << Fmt(joint.alpha, 6)
      << " ± " << Fmt(joint.alpha_stderr, 2) << " (chi2/dof " << Fmt(joint.estimate.chi2, 4) << "/"
      << joint.estimate.dof
      << "):\n\n| flow type | theta_sigma [deg] | mu_c | A | well-posed I "
         "|\n|---|---|---|---|---|\n";
    for (const auto& f : joint.flow_types) {
      o << "| " << FlowTypeLabel(f) << " | " << FmtFixed(f.lode_angle_stress_deg_mean, 3) << " | "
        << PlusMinus(f.estimate["mu_c"], 6) << " | " << PlusMinus(f.estimate["A"], 6) << " | "
        << constitutive::FormatRanges(f.well_posed) << " |\n";
    }
    o << "\nWarnings of the joint fit:\n\n";
    if (joint.estimate.warnings.empty()) o << "- none\n";
    for (const auto& line : WarningLines(joint.estimate)) o << "- " << line << "\n";
    for (const auto& f : joint.flow_types) {
      for (const auto& line : WarningLines(f.estimate))
        o << "- " << FlowTypeLabel(f) << ": " << line << "\n";
    }
  }
  if (joint_jop_rate_law_ok) {
    const auto& joint = joint_jop_rate_law;
    o << "\nJoint Jop fit with a theta-dependent mu_1, mu_2 and one shared I_0 = "
      << Fmt(joint.alpha, 6) << " ± " << Fmt(joint.alpha_stderr, 2) << " (chi2/dof "
      << Fmt(joint.estimate.chi2, 4) << "/" << joint.estimate.dof << ", AIC " << Fmt(joint.aic, 5)
      << ", BIC " << Fmt(joint.bic, 5)
      << "):\n\n| flow type | theta_sigma [deg] | mu_1 | mu_2 | well-posed I "
         "|\n|---|---|---|---|---|\n";
    for (const auto& f : joint.flow_types) {
      o << "| " << FlowTypeLabel(f) << " | " << FmtFixed(f.lode_angle_stress_deg_mean, 3) << " | "
        << PlusMinus(f.jop.estimate.parameters[0], 6) << " | " << Fmt(f.jop.law.mu_2, 6) << " | "
        << constitutive::FormatRanges(f.jop.well_posed) << " |\n";
    }
    o << "\nWarnings of the joint Jop fit:\n\n";
    if (joint.estimate.warnings.empty()) o << "- none\n";
    for (const auto& line : WarningLines(joint.estimate)) o << "- " << line << "\n";
    for (const auto& f : joint.flow_types) {
      for (const auto& line : WarningLines(f.jop.estimate))
        o << "- " << FlowTypeLabel(f) << ": " << line << "\n";
    }
  }
  if (!joint_choice.empty()) {
    o << "\nJoint law chosen by " << ToString(options.criterion) << ": " << joint_choice << "\n";
  }
  if (lode_map) o << "\n" << LodeMapMarkdown(*lode_map);
  if (has_selection) {
    o << "\n## Model selection\n\n"
      << selection.reason << "\n\nScene range: I in ["
      << Fmt(selection.range.inertial_number_min, 4) << ", "
      << Fmt(selection.range.inertial_number_max, 4) << "], theta_sigma in ["
      << Fmt(selection.range.lode_angle_min_deg, 4) << ", "
      << Fmt(selection.range.lode_angle_max_deg, 4) << "] deg, " << selection.rows_in_range
      << " runs; tolerance " << Fmt(selection.tolerance_pct, 3)
      << " % (max relative error of mu).\n\n| model | max rel err % | RMS % TXC | ns/eval | meets "
         "| warnings | qualifies |\n|---|---|---|---|---|---|---|\n";
    for (const auto& c : selection.candidates) {
      o << "| " << KindName(c.kind) << " | "
        << (c.fitted ? FmtFixed(c.max_relative_error_pct, 3) : std::string("not fitted")) << " | "
        << FmtFixed(c.rms_error_pct_txc, 3) << " | " << FmtFixed(c.cost_ns_per_evaluation, 1)
        << " | " << (c.meets_tolerance ? "yes" : "no") << " | " << c.warnings << " | "
        << (c.qualifies ? "yes" : "no") << " |\n";
    }
    if (selection.surface.ok && !selection.surface.estimate.warnings.empty()) {
      o << "\nWarnings of the selected fit:\n\n";
      for (const auto& line : WarningLines(selection.surface.estimate)) o << "- " << line << "\n";
    }
  }
  if (!warnings.empty()) {
    o << "\n## Warnings\n\n";
    for (const auto& w : warnings) o << "- " << w << "\n";
  }
  return o.str();
}

std::string FitReport::ToJson() const {
  auto num = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); };
  nlohmann::json j;
  j["schema"] = "lode.fit_report";
  j["schema_version"] = 1;
  j["lode_version"] = std::string(lode::Version());
  j["conventions"] = std::string(lode::Conventions());
  j["dataset"] = dataset_path;
  j["dataset_command"] = dataset_command;
  j["protocol"] = std::string(ToString(options.protocol));
  j["mu_s"] = mu_s;
  j["rows"] = rows;
  j["failed_rows"] = failed_rows;
  j["inertial_bins"] = inertial_bins;
  j["fit_seconds"] = fit_seconds;
  j["lode_angle_used"] = "lode_angle_stress (measured theta_sigma)";
  j["surfaces"] = nlohmann::json::array();
  for (const auto& s : surfaces) {
    nlohmann::json x{{"model", KindName(s.kind)}, {"ok", s.ok}, {"error", s.error}};
    if (s.ok) {
      x["estimate"] = ToJ(s.estimate);
      x["misfit"] = ToJ(s.misfit);
      x["cost_ns_per_evaluation"] = s.cost_ns_per_evaluation;
      x["well_posed_inertial_ranges"] = RangesJ(s.well_posed);
      x["rate_law"] = std::string(constitutive::ToString(s.law));
      x["law_choice"] = s.law_choice;
      x["aic"] = num(s.aic);
      x["bic"] = num(s.bic);
    }
    j["surfaces"].push_back(x);
  }
  j["ranking"] = nlohmann::json::array();
  for (auto k : ranking) j["ranking"].push_back(KindName(k));
  j["envelopes"] = nlohmann::json::array();
  for (const auto& e : envelopes) {
    nlohmann::json x{{"model", KindName(e.kind)},
                     {"protocol", std::string(ToString(e.protocol))},
                     {"inertial_number_target", e.inertial_number_target},
                     {"inertial_number", e.inertial_number},
                     {"rows", e.rows},
                     {"ok", e.ok},
                     {"error", e.error}};
    if (e.ok) {
      x["estimate"] = ToJ(e.estimate);
      x["misfit"] = ToJ(e.misfit);
      x["mu_txc"] = e.mu_txc;
      x["psi"] = e.psi;
      x["mu_txc_measured"] = num(e.mu_txc_measured);
      x["mu_txe_measured"] = num(e.mu_txe_measured);
      x["mu_txe_predicted"] = num(e.mu_txe_predicted);
      x["psi_measured"] = num(e.psi_measured);
      x["psi_predicted"] = num(e.psi_predicted);
    }
    j["envelopes"].push_back(x);
  }
  j["rate_laws"] = nlohmann::json::array();
  for (const auto& r : rate_laws) {
    j["rate_laws"].push_back({{"flow_type", r.flow_type},
                              {"simple_shear", r.simple_shear},
                              {"lode_angle_rate_deg", r.lode_angle_rate_deg},
                              {"lode_angle_stress_deg_mean", r.lode_angle_stress_deg_mean},
                              {"estimate", ToJ(r.estimate)},
                              {"misfit", ToJ(r.misfit)},
                              {"inertial_number_min", r.inertial_number_min},
                              {"inertial_number_max", r.inertial_number_max},
                              {"well_posed_inertial_ranges", RangesJ(r.well_posed)},
                              {"aic", num(r.aic)},
                              {"bic", num(r.bic)},
                              {"jop", JopJ(r.jop)},
                              {"chosen", std::string(constitutive::ToString(r.chosen))},
                              {"choice", r.choice}});
  }
  if (joint_rate_law_ok) {
    nlohmann::json ft = nlohmann::json::array();
    for (const auto& f : joint_rate_law.flow_types) {
      ft.push_back({{"flow_type", f.flow_type},
                    {"lode_angle_stress_deg_mean", f.lode_angle_stress_deg_mean},
                    {"mu_c", f.law.mu_c},
                    {"A", f.law.a},
                    {"alpha", f.law.alpha},
                    {"well_posed_inertial_ranges", RangesJ(f.well_posed)},
                    {"warnings", ToJ(f.estimate)["warnings"]}});
    }
    j["joint_rate_law"] = {{"alpha", joint_rate_law.alpha},
                           {"alpha_stderr", num(joint_rate_law.alpha_stderr)},
                           {"estimate", ToJ(joint_rate_law.estimate)},
                           {"misfit", ToJ(joint_rate_law.misfit)},
                           {"flow_types", ft}};
  }
  if (joint_jop_rate_law_ok) {
    nlohmann::json ft = nlohmann::json::array();
    for (const auto& f : joint_jop_rate_law.flow_types) {
      ft.push_back({{"flow_type", f.flow_type},
                    {"lode_angle_stress_deg_mean", f.lode_angle_stress_deg_mean},
                    {"jop", JopJ(f.jop)}});
    }
    j["joint_jop_rate_law"] = {{"I_0", joint_jop_rate_law.alpha},
                               {"I_0_stderr", num(joint_jop_rate_law.alpha_stderr)},
                               {"estimate", ToJ(joint_jop_rate_law.estimate)},
                               {"misfit", ToJ(joint_jop_rate_law.misfit)},
                               {"aic", num(joint_jop_rate_law.aic)},
                               {"bic", num(joint_jop_rate_law.bic)},
                               {"flow_types", ft}};
  }
  if (!joint_choice.empty()) j["joint_choice"] = joint_choice;
  j["information_criterion"] = std::string(ToString(options.criterion));
  if (has_selection) {
    nlohmann::json c = nlohmann::json::array();
    for (const auto& x : selection.candidates) {
      c.push_back({{"model", KindName(x.kind)},
                   {"fitted", x.fitted},
                   {"max_relative_error_pct", num(x.max_relative_error_pct)},
                   {"rms_error_pct_txc", num(x.rms_error_pct_txc)},
                   {"cost_ns_per_evaluation", num(x.cost_ns_per_evaluation)},
                   {"meets_tolerance", x.meets_tolerance},
                   {"warnings", x.warnings},
                   {"qualifies", x.qualifies}});
    }
    j["selection"] = {{"ok", selection.ok},
                      {"model", KindName(selection.kind)},
                      {"reason", selection.reason},
                      {"tolerance_pct", selection.tolerance_pct},
                      {"rows_in_range", selection.rows_in_range},
                      {"inertial_number_min", selection.range.inertial_number_min},
                      {"inertial_number_max", num(selection.range.inertial_number_max)},
                      {"lode_angle_min_deg", selection.range.lode_angle_min_deg},
                      {"lode_angle_max_deg", selection.range.lode_angle_max_deg},
                      {"candidates", c}};
  }
  if (lode_map) j["lode_map"] = nlohmann::json::parse(LodeMapJsonText(*lode_map));
  j["warnings"] = warnings;
  j["allow_warnings"] = options.allow_warnings;
  j["chi2_quantile"] = options.chi2_quantile;
  j["correlation_limit"] = options.correlation_limit;
  j["relative_stderr_limit"] = options.relative_stderr_limit;
  if (options.ConstrainWellPosed()) {
    j["well_posed_constraint"] = {options.well_posed_min, options.well_posed_max};
  }
  return j.dump(2) + "\n";
}

std::string FitReport::SolverLog() const {
  std::ostringstream o;
  auto block = [&](const std::string& what, const ParameterEstimate& e) {
    if (e.solver_log.empty()) return;
    o << what << ":\n";
    std::istringstream in(e.solver_log);
    for (std::string line; std::getline(in, line);) o << "  " << line << "\n";
  };
  for (const auto& r : rate_laws) block("rate law " + FlowTypeLabel(r), r.estimate);
  if (joint_rate_law_ok) block("joint rate law (shared alpha)", joint_rate_law.estimate);
  for (const auto& s : surfaces) {
    if (s.ok)
      block(KindName(s.kind) + " surface (" + std::string(ToString(s.protocol)) + ")", s.estimate);
  }
  for (const auto& e : envelopes) {
    if (e.ok) {
      block(KindName(e.kind) + " envelope at I = " + Fmt(e.inertial_number_target, 4) + " (" +
                std::string(ToString(e.protocol)) + ")",
            e.estimate);
    }
  }
  if (has_selection && selection.surface.ok) {
    block("selected " + KindName(selection.kind) + " surface (scene range)",
          selection.surface.estimate);
  }
  return o.str();
}

std::string ModelFileJson(const SurfaceFit& surface, const FitReport& report,
                          const std::string& fit_command) {
  constitutive::MaterialModel m(surface.Model());
  // The parameter covariance in the model file's parameters: the fit's (c, a, s) per law are
  // (mu_c, A, alpha) for power and (mu_1, delta_mu, I_0) for jop, where the file has
  // mu_2 = mu_1 + delta_mu: C' = J C Jᵀ with J the identity plus J[mu_2][mu_1] = 1.
  const auto& cov = surface.estimate.covariance;
  const size_t n = surface.estimate.parameters.size();
  if (cov.size() == n && n > 0) {
    std::vector<std::vector<double>> jacobian(n, std::vector<double>(n, 0.0));
    for (size_t i = 0; i < n; ++i) jacobian[i][i] = 1.0;
    if (surface.law == RateLawKind::kJop) {
      for (size_t b = 0; b + 2 < n; b += 3) jacobian[b + 1][b] = 1.0;
    }
    m.covariance.parameters = constitutive::SeparableParameterNames(m.rheology);
    m.covariance.matrix.assign(n * n, 0.0);
    for (size_t i = 0; i < n; ++i) {
      for (size_t j = 0; j < n; ++j) {
        double v = 0;
        for (size_t a = 0; a < n; ++a) {
          for (size_t b = 0; b < n; ++b) v += jacobian[i][a] * cov[a][b] * jacobian[j][b];
        }
        m.covariance.matrix[i * n + j] = v;
      }
    }
    // Exact symmetry (the file reader checks it).
    for (size_t i = 0; i < n; ++i) {
      for (size_t j = 0; j < i; ++j) {
        const double v = 0.5 * (m.covariance.matrix[i * n + j] + m.covariance.matrix[j * n + i]);
        m.covariance.matrix[i * n + j] = m.covariance.matrix[j * n + i] = v;
      }
    }
  }
  m.name =
      "lode fit " + KindName(surface.kind) + " (" + std::string(ToString(surface.protocol)) + ")";
  nlohmann::json prov;
  prov["generator"] = "lode fit";
  prov["lode_version"] = std::string(lode::Version());
  prov["fit_command"] = fit_command;
  prov["fit_protocol"] = std::string(ToString(surface.protocol));
  prov["dataset"] = report.dataset_path;
  prov["dataset_command"] = report.dataset_command;
  prov["dataset_rows"] = report.rows;
  prov["mu_s"] = report.mu_s;
  prov["lode_angle_used"] = "measured stress Lode angle theta_sigma";
  prov["envelope"] = KindName(surface.kind);
  prov["estimate"] = ToJ(surface.estimate);
  prov["misfit"] = ToJ(surface.misfit);
  prov["well_posed_inertial_ranges"] = RangesJ(surface.well_posed);
  prov["well_posedness_criterion"] =
      "Barker, Schaeffer, Bohorquez & Gray, J. Fluid Mech. 779 (2015), at TXC, pure shear and TXE";
  if (report.lode_map && report.lode_map->ok) {  // the flow rule theta_sigma = g(theta_D; I)
    const LodeMapFit& g = *report.lode_map;
    if (!g.map.IsIdentity()) {
      m.tensorial.lode_map = constitutive::LodeMap::kPolynomial;
      m.tensorial.lode_map_polynomial = g.map;
    }
    nlohmann::json lm = nlohmann::json::parse(LodeMapJsonText(g));
    lm.erase("residuals");  // in the fit report
    prov["lode_map"] = lm;
  }
  return constitutive::ToJson(m, prov.dump());
}

}  // namespace lode::calibration
