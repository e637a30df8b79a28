#include "lode/calibration/figures/study_figures.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "lode/calibration/figures/bands.hpp"
#include "lode/calibration/figures/labels.hpp"

// GCC 12 at -O3 reports -Wrestrict and -Wmaybe-uninitialized false positives inside inlined
// std::string assignments of the figure builders below (e.g. `series.color = "k"`); the code
// only assigns literals and concatenations to fresh std::string members.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wrestrict"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"

namespace lode::calibration::figures {
namespace {

using constitutive::EnvelopeKind;

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr double kBinRelTol = 1e-6;

bool SameBin(double a, double b) {
  return std::abs(a - b) <= kBinRelTol * std::max(std::abs(a), std::abs(b));
}

std::vector<double> LogGrid(double lo, double hi, int n) {
  std::vector<double> g(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i)
    g[static_cast<std::size_t>(i)] = lo * std::pow(hi / lo, double(i) / (n - 1));
  return g;
}

const EnvelopeFitAtI* FindEnvelope(const FitReport& fit, EnvelopeKind kind, FitProtocol protocol,
                                   double inertial_target) {
  for (const auto& e : fit.envelopes) {
    if (e.kind == kind && e.protocol == protocol && e.ok &&
        SameBin(e.inertial_number_target, inertial_target))
      return &e;
  }
  return nullptr;
}

const RateLawFit* FindRateLaw(const FitReport& fit, const std::string& flow_type_key) {
  for (const auto& r : fit.rate_laws)
    if (r.flow_type == flow_type_key) return &r;
  return nullptr;
}

// Rows of the I bin whose target is `target` (one of g.inertial_bins), in the bin's order.
std::vector<const DatasetRow*> RowsInBin(const MuSGroup& g, double target) {
  std::vector<const DatasetRow*> out;
  for (const auto& bin : g.bins) {
    if (bin.inertial_number_target != target) continue;
    for (int i : bin.rows) out.push_back(&g.data.rows[static_cast<std::size_t>(i)]);
  }
  return out;
}

// Polar angle (radians, measured from the TXC meridian; plot.py puts it at the top) of a stress
// Lode angle θ in [−30°, 30°] (φ = θ + 30°), and its images under the symmetry of an isotropic
// envelope in the deviatoric plane: mirror at each meridian, period 120°
// (docs/reference/envelopes.md §1).
std::vector<double> PolarImages(double theta_deg) {
  const double phi0 = std::clamp(theta_deg, -30.0, 30.0) + 30.0;
  std::vector<double> out;
  for (int k = 0; k < 3; ++k) {
    for (double phi : {120.0 * k + phi0, 120.0 * k - phi0}) {
      phi = std::fmod(phi + 360.0, 360.0);
      bool dup = false;
      for (double o : out)
        dup = dup || std::abs(o - phi * kDeg) < 1e-9 ||
              std::abs(std::abs(o - phi * kDeg) - 2 * std::numbers::pi) < 1e-9;
      if (!dup) out.push_back(phi * kDeg);
    }
  }
  return out;
}

// Stress Lode angle (degrees) seen at polar angle φ (degrees from TXC) by the symmetry above.
double LodeAngleAtPolar(double phi_deg) {
  double r = std::fmod(phi_deg, 120.0);
  if (r < 0) r += 120.0;
  if (r > 60.0) r = 120.0 - r;
  return r - 30.0;
}

std::string Fmt(double v, int significant = 3) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", significant, v);
  return buf;
}

// Matplotlib's colour cycle entry "C<k>" (built by append: GCC 12's -Wrestrict misfires on
// "C" + std::string&& at -O3).
std::string CycleColor(std::size_t k) {
  std::string c = "C";
  c.append(std::to_string(k));
  return c;
}

std::string ModelColor(EnvelopeKind k) {
  switch (k) {
    case EnvelopeKind::kDp:
      return "C0";
    case EnvelopeKind::kMc:
      return "C1";
    case EnvelopeKind::kWw:
      return "C2";
    case EnvelopeKind::kMn:
      return "C3";
    case EnvelopeKind::kLd:
      return "C4";
  }
  return "k";
}
std::string ModelLineStyle(EnvelopeKind k) {
  switch (k) {
    case EnvelopeKind::kDp:
      return ":";
    case EnvelopeKind::kMc:
      return "-";
    case EnvelopeKind::kWw:
      return "--";
    case EnvelopeKind::kMn:
      return "-.";
    case EnvelopeKind::kLd:
      return "-";
  }
  return "-";
}
std::string ModelName(EnvelopeKind k) {
  switch (k) {
    case EnvelopeKind::kDp:
      return "DP";
    case EnvelopeKind::kMc:
      return "MC";
    case EnvelopeKind::kWw:
      return "WW";
    case EnvelopeKind::kMn:
      return "MN";
    case EnvelopeKind::kLd:
      return "LD";
  }
  return "?";
}

// Ticks of a Lode-angle axis with the flow each end means (docs/conventions.md §2).
std::vector<std::pair<double, std::string>> LodeTicks() {
  return {{-30, "−30\nTXC"}, {-15, "−15"}, {0, "0\nshear"}, {15, "15"}, {30, "30\nTXE"}};
}

const std::string kThetaSigmaLabel = "stress Lode angle $\\theta_\\sigma$ (deg)";
const std::string kInertialLabel =
    "inertial number $I = \\dot\\varepsilon_S \\langle d\\rangle \\sqrt{\\rho/P}$";
const std::string kMuLabel = "stress ratio $\\mu = \\sqrt{J_2(\\sigma)}\\,/P$";
std::string MuS(double mu_s) {
  return "$\\mu_s$ = " + ShortNumber(mu_s);
}

// The two I bins drawn in envelope_polar and mu_of_theta: lowest and highest.
std::vector<double> EndBins(const MuSGroup& g) {
  if (g.inertial_bins.empty()) return {};
  if (g.inertial_bins.size() == 1) return {g.inertial_bins.front()};
  return {g.inertial_bins.front(), g.inertial_bins.back()};
}

double MeanMeasuredI(const std::vector<const DatasetRow*>& rows) {
  double s = 0;
  for (const auto* r : rows) s += r->inertial_number;
  return rows.empty() ? 0.0 : s / double(rows.size());
}

// Appends the 1σ band point of a curve (bands.hpp); a point without one leaves the whole curve
// without band (FinishBand).
void AddBandPoint(FigureSeries* line, const std::optional<constitutive::MuWithUncertainty>& u,
                  bool* has_band) {
  if (!u) {
    *has_band = false;
    return;
  }
  line->y_lo.push_back(u->mu - u->stddev);
  line->y_hi.push_back(u->mu + u->stddev);
}
// Keeps the band only when every point has one; otherwise records the curve's name in
// `without` (once) for the legend's "no band" entry.
void FinishBand(FigureSeries* line, bool has_band, const std::string& name,
                std::vector<std::string>* without) {
  if (has_band && line->y_lo.size() == line->x.size()) return;
  line->y_lo.clear();
  line->y_hi.clear();
  if (std::find(without->begin(), without->end(), name) == without->end()) without->push_back(name);
}

// Legend keys of the bands: what the shading is, and which curves have none (no covariance).
void AddBandKeys(FigureSpec* f, bool any_band, const std::vector<std::string>& without) {
  if (any_band) {
    FigureSeries key;
    key.style = "band";
    key.color = "0.5";
    key.label = "shaded: 1$\\sigma$ of the fit (delta method)";
    f->series.push_back(key);
  }
  if (!without.empty()) {
    FigureSeries key;
    key.style = "key";
    std::string names;
    for (const auto& n : without) names += (names.empty() ? "" : ", ") + n;
    key.label = "no band (no covariance): " + names;
    f->series.push_back(key);
  }
}

bool HasBand(const FigureSeries& s) {
  return !s.y_lo.empty();
}

FigureSpec EnvelopePolar(const MuSGroup& g, const std::string& note) {
  FigureSpec f;
  f.name = "envelope_polar_" + MuSTag(g.mu_s);
  f.kind = "polar";
  f.title = "Deviatoric-plane envelope, " + MuS(g.mu_s);
  f.ylabel = "radius " + kMuLabel.substr(kMuLabel.find('$'));
  f.legend = "below";
  f.legend_ncol = 2;
  f.note = note;
  double rmax = 0;
  bool any_band = false;
  std::vector<std::string> without_band;
  const std::vector<double> bins = EndBins(g);
  const char* markers[] = {"o", "s"};
  for (std::size_t b = 0; b < bins.size(); ++b) {
    const auto rows = RowsInBin(g, bins[b]);
    const std::string color = CycleColor(b == 0 ? 0 : 3);
    const std::string itag = "I = " + Fmt(MeanMeasuredI(rows), 2);
    FigureSeries measured, images;
    measured.label = itag + " data";
    measured.color = images.color = color;
    measured.marker = images.marker = markers[b % 2];
    images.open = true;
    for (const auto* r : rows) {
      const auto phis = PolarImages(r->lode_angle_stress_deg);
      rmax = std::max(rmax, r->mu);
      measured.x.push_back(phis.front());
      measured.y.push_back(r->mu);
      for (std::size_t k = 1; k < phis.size(); ++k) {
        images.x.push_back(phis[k]);
        images.y.push_back(r->mu);
      }
    }
    f.series.push_back(measured);
    f.series.push_back(images);
    if (!g.fit) continue;
    // All five envelopes (paper protocol), one line style per model, one colour per I bin.
    struct ModelLine {
      EnvelopeKind kind;
      const char* linestyle;
    };
    const ModelLine models[] = {{EnvelopeKind::kDp, "--"},
                                {EnvelopeKind::kMc, "-"},
                                {EnvelopeKind::kWw, "-."},
                                {EnvelopeKind::kMn, ":"},
                                {EnvelopeKind::kLd, "dashdotdot"}};
    for (const ModelLine& ml : models) {
      const EnvelopeKind kind = ml.kind;
      const auto* e = FindEnvelope(*g.fit, kind, FitProtocol::kPaper, bins[b]);
      if (e == nullptr) continue;
      const auto env = e->Envelope();
      FigureSeries line;
      line.style = "line";
      line.color = color;
      line.linestyle = ml.linestyle;
      line.linewidth = 0.9;
      line.label = ModelName(kind) + " at TXC, " + itag;
      bool has_band = true;
      for (int i = 0; i <= 720; ++i) {
        const double phi = 0.5 * i;
        const double theta = LodeAngleAtPolar(phi) * kDeg;
        line.x.push_back(phi * kDeg);
        line.y.push_back(env.Mu(theta));
        rmax = std::max(rmax, line.y.back());
        if (has_band) AddBandPoint(&line, EnvelopeBand(*e, theta), &has_band);
      }
      FinishBand(&line, has_band, ModelName(kind), &without_band);
      any_band = any_band || HasBand(line);
      f.series.push_back(line);
    }
  }
  AddBandKeys(&f, any_band, without_band);
  // The data and the curves set the radius; a wider band is clipped.
  f.ylim = std::make_pair(0.0, rmax > 0 ? 1.12 * rmax : 1.0);
  return f;
}

// Flow types drawn in mu_of_I, in legend order, with their style.
struct FlowStyle {
  const char* label;
  const char* color;
  const char* marker;
  bool open;
};
const FlowStyle kFlowStyles[] = {{"TXE", "C0", "v", false},
                                 {"pure shear", "C2", "s", false},
                                 {"simple shear", "C1", "D", true},
                                 {"TXC", "C3", "^", false}};

// Flow type k of the shared-α fit with this dataset key, or npos.
std::size_t JointIndex(const MuSGroup& g, const std::string& key) {
  if (!g.fit || !g.fit->joint_rate_law_ok) return std::string::npos;
  const auto& types = g.fit->joint_rate_law.flow_types;
  for (std::size_t k = 0; k < types.size(); ++k)
    if (types[k].flow_type == key) return k;
  return std::string::npos;
}

FigureSpec MuOfI(const MuSGroup& g, const ModelOverlay* overlay, const std::string& note) {
  FigureSpec f;
  f.name = "mu_of_I_" + MuSTag(g.mu_s);
  f.title = "Rate dependence per flow type, " + MuS(g.mu_s);
  f.xlabel = kInertialLabel;
  f.ylabel = kMuLabel;
  f.xscale = "log";
  f.note = note;
  f.legend = "below";
  f.legend_ncol = 2;
  double imin = INFINITY, imax = 0;
  for (const auto& r : g.data.rows) {
    imin = std::min(imin, r.inertial_number);
    imax = std::max(imax, r.inertial_number);
  }
  if (!(imax > 0)) return f;
  const auto grid = LogGrid(imin / 1.5, imax * 1.5, 80);
  // The data and the curves set the μ axis; a wider band is clipped.
  double lo = INFINITY, hi = -INFINITY;
  auto extend = [&](double v) {
    if (!std::isfinite(v)) return;
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  };
  bool any_band = false, any_joint = false;
  std::vector<std::string> without_band;
  for (const auto& style : kFlowStyles) {
    FigureSeries pts;
    pts.label = style.label;
    pts.color = style.color;
    pts.marker = style.marker;
    pts.open = style.open;
    std::string key;
    double theta_sum = 0;
    for (const auto& r : g.data.rows) {
      if (FlowLabel(r) != style.label) continue;
      pts.x.push_back(r.inertial_number);
      pts.y.push_back(r.mu);
      pts.yerr.push_back(r.mu_stderr);
      extend(r.mu - (std::isfinite(r.mu_stderr) ? r.mu_stderr : 0.0));
      extend(r.mu + (std::isfinite(r.mu_stderr) ? r.mu_stderr : 0.0));
      key = r.Flow().DatasetKey();
      theta_sum += r.lode_angle_stress_deg;
    }
    if (pts.x.empty()) continue;
    f.series.push_back(pts);
    // The power law fitted to this flow type, with its 1σ band.
    if (g.fit) {
      if (const auto* law = FindRateLaw(*g.fit, key)) {
        FigureSeries line;
        line.style = "line";
        line.color = style.color;
        line.linewidth = 0.9;
        const auto cov = RateLawCovariance(*law);
        bool has_band = true;
        for (double i : grid) {
          line.x.push_back(i);
          line.y.push_back(law->law.Mu(i));
          extend(line.y.back());
          if (has_band) AddBandPoint(&line, PowerLawBand(law->law, cov, i), &has_band);
        }
        FinishBand(&line, has_band, std::string(style.label) + " fit", &without_band);
        any_band = any_band || HasBand(line);
        f.series.push_back(line);
      }
    }
    // The shared-α fit over the irrotational flow types (not simple shear), with its band.
    if (const std::size_t k = JointIndex(g, key); k != std::string::npos) {
      const auto& joint = g.fit->joint_rate_law;
      const auto& law = joint.flow_types[k].law;
      FigureSeries line;
      line.style = "line";
      line.color = style.color;
      line.linestyle = "--";
      line.linewidth = 0.9;
      const auto cov = JointRateLawCovariance(joint, k);
      bool has_band = true;
      for (double i : grid) {
        line.x.push_back(i);
        line.y.push_back(law.Mu(i));
        extend(line.y.back());
        if (has_band) AddBandPoint(&line, PowerLawBand(law, cov, i), &has_band);
      }
      FinishBand(&line, has_band, std::string(style.label) + " shared-α fit", &without_band);
      any_band = any_band || HasBand(line);
      any_joint = true;
      f.series.push_back(line);
    }
    if (overlay != nullptr && overlay->mu_s == g.mu_s) {
      const double theta = theta_sum / double(pts.x.size()) * kDeg;
      FigureSeries line;
      line.style = "line";
      line.color = "0.2";
      line.linestyle = ":";
      line.linewidth = 0.8;
      if (std::string(style.label) == "TXC") line.label = overlay->label;
      bool has_band = true;
      for (double i : grid) {
        line.x.push_back(i);
        line.y.push_back(overlay->model.rheology.Mu(i, theta));
        extend(line.y.back());
        if (has_band) AddBandPoint(&line, ModelBand(overlay->model, i, theta), &has_band);
      }
      FinishBand(&line, has_band, "model file", &without_band);
      any_band = any_band || HasBand(line);
      f.series.push_back(line);
    }
  }
  // Legend entries that say what the lines and the shading are.
  if (g.fit) {
    FigureSeries key;
    key.style = "line";
    key.color = "0.5";
    key.linewidth = 0.9;
    key.label = "fit $\\mu_c + A I^\\alpha$ per flow type";
    f.series.push_back(key);
  }
  if (any_joint) {
    FigureSeries key;
    key.style = "line";
    key.color = "0.5";
    key.linestyle = "--";
    key.linewidth = 0.9;
    key.label = "shared-$\\alpha$ fit, $\\alpha$ = " + Fmt(g.fit->joint_rate_law.alpha);
    f.series.push_back(key);
  }
  AddBandKeys(&f, any_band, without_band);
  if (hi > lo) {
    const double pad = 0.06 * (hi - lo);
    f.ylim = std::make_pair(lo - pad, hi + pad);
  }
  return f;
}

FigureSpec PsiOfI(const std::vector<MuSGroup>& groups, const std::string& note) {
  FigureSpec f;
  f.name = "psi_of_I";
  f.title = "Strength ratio $\\Psi(I)$";
  f.xlabel = kInertialLabel;
  f.ylabel = "$\\Psi = \\mu_{TXE} / \\mu_{TXC}$";
  f.xscale = "log";
  f.note = note;
  f.hline = 1.0;
  const char* markers[] = {"o", "s", "^", "v", "D", "P", "X"};
  double lo = 1.0, hi = 0.5;
  for (std::size_t k = 0; k < groups.size(); ++k) {
    const auto& g = groups[k];
    if (g.psi.empty()) continue;
    const std::string color = CycleColor(k % 10);
    FigureSeries pts;
    pts.label = MuS(g.mu_s);
    pts.color = color;
    pts.marker = markers[k % 7];
    double imin = INFINITY, imax = 0;
    for (const auto& p : g.psi) {
      pts.x.push_back(p.inertial_number);
      pts.y.push_back(p.psi);
      pts.yerr.push_back(p.psi_stderr);
      lo = std::min(lo, p.psi - p.psi_stderr);
      hi = std::max(hi, p.psi + p.psi_stderr);
      imin = std::min(imin, p.inertial_number);
      imax = std::max(imax, p.inertial_number);
    }
    f.series.push_back(pts);
    // Ratio of the fitted TXE and TXC power laws.
    if (g.fit) {
      const RateLawFit *txc = nullptr, *txe = nullptr;
      for (const auto& r : g.fit->rate_laws) {
        const FlowType flow = r.simple_shear ? FlowType::SimpleShear()
                                             : FlowType::Irrotational(r.lode_angle_rate_deg);
        if (flow.IsTxc()) txc = &r;
        if (flow.IsTxe()) txe = &r;
      }
      if (txc != nullptr && txe != nullptr && imax > 0) {
        FigureSeries line;
        line.style = "line";
        line.color = color;
        line.linewidth = 0.9;
        for (double i : LogGrid(imin / 1.5, imax * 1.5, 60)) {
          line.x.push_back(i);
          line.y.push_back(txe->law.Mu(i) / txc->law.Mu(i));
          lo = std::min(lo, line.y.back());
          hi = std::max(hi, line.y.back());
        }
        f.series.push_back(line);
      }
    }
  }
  if (!f.series.empty()) {
    FigureSeries key;
    key.style = "line";
    key.color = "0.5";
    key.linewidth = 0.9;
    key.label = "ratio of fitted power laws";
    f.series.push_back(key);
  }
  const double pad = 0.08 * std::max(hi - lo, 0.05);
  f.ylim = std::make_pair(std::max(0.0, lo - pad), std::max(1.0, hi) + pad);
  return f;
}

FigureSpec Codirectionality(const std::vector<MuSGroup>& groups, const std::string& note) {
  FigureSpec f;
  f.name = "codirectionality";
  f.title = "Non-codirectionality of stress and strain rate";
  f.xlabel = "strain-rate Lode angle $\\theta_D$ (deg)";
  f.xticks = LodeTicks();
  f.legend = "below";
  f.ylabel = "$\\theta_D - \\theta_\\sigma$ (deg)";
  f.note = note + (note.empty() ? "" : "; ") + "irrotational flows only";
  f.hline = 0.0;
  f.xlim = std::make_pair(-33.0, 33.0);
  // Colour by I bin (union over μ_s), marker by μ_s.
  std::vector<double> all_bins;
  for (const auto& g : groups)
    for (double b : g.inertial_bins)
      if (std::none_of(all_bins.begin(), all_bins.end(), [&](double a) { return SameBin(a, b); }))
        all_bins.push_back(b);
  std::sort(all_bins.begin(), all_bins.end());
  const char* markers[] = {"o", "s", "^", "v", "D", "P", "X"};
  for (std::size_t k = 0; k < groups.size(); ++k) {
    const auto& g = groups[k];
    for (double b : g.inertial_bins) {
      std::vector<const DatasetRow*> rows;
      for (const auto* r : RowsInBin(g, b))
        if (!r->IsSimpleShear()) rows.push_back(r);
      if (rows.empty()) continue;
      std::sort(rows.begin(), rows.end(), [](const DatasetRow* a, const DatasetRow* c) {
        return a->lode_angle_rate_deg < c->lode_angle_rate_deg;
      });
      const auto idx = static_cast<std::size_t>(
          std::find_if(all_bins.begin(), all_bins.end(), [&](double a) { return SameBin(a, b); }) -
          all_bins.begin());
      FigureSeries s;
      s.label = (groups.size() > 1 ? MuS(g.mu_s) + ", " : std::string()) +
                "I = " + Fmt(MeanMeasuredI(rows), 2);
      s.color = CycleColor(idx % 10);
      s.marker = markers[k % 7];
      s.connect = true;
      for (const auto* r : rows) {
        s.x.push_back(r->lode_angle_rate_deg);
        s.y.push_back(r->lode_angle_rate_deg - r->lode_angle_stress_deg);
        s.yerr.push_back(r->lode_angle_stress_stderr_deg);
      }
      f.series.push_back(s);
    }
  }
  f.legend_ncol = f.series.size() > 4 ? 2 : 1;
  return f;
}

FigureSpec MuOfTheta(const MuSGroup& g, const ModelOverlay* overlay, const FigureOptions& options,
                     const std::string& note) {
  FigureSpec f;
  f.name = "mu_of_theta_" + MuSTag(g.mu_s);
  f.title = "Envelope models at fixed $I$ (" + std::string(ToString(options.protocol)) + " fit), " +
            MuS(g.mu_s);
  f.xlabel = kThetaSigmaLabel;
  f.ylabel = kMuLabel;
  f.note = note;
  f.xlim = std::make_pair(-32.0, 32.0);
  f.xticks = LodeTicks();
  f.legend = "below";
  f.legend_ncol = 3;
  bool any_band = false;
  std::vector<std::string> without_band;
  const std::vector<double> bins = EndBins(g);
  const char* markers[] = {"o", "s"};
  for (std::size_t b = 0; b < bins.size(); ++b) {
    const auto rows = RowsInBin(g, bins[b]);
    const double i_mean = MeanMeasuredI(rows);
    FigureSeries pts, ss;
    pts.label = "data, I = " + Fmt(i_mean, 2);
    pts.color = ss.color = "k";
    pts.marker = ss.marker = markers[b % 2];
    ss.open = true;
    ss.label = b == 0 ? "simple shear (open)" : "";
    for (const auto* r : rows) {
      auto& s = r->IsSimpleShear() ? ss : pts;
      s.x.push_back(r->lode_angle_stress_deg);
      s.y.push_back(r->mu);
      s.yerr.push_back(r->mu_stderr);
    }
    f.series.push_back(pts);
    if (!ss.x.empty()) f.series.push_back(ss);
    if (g.fit) {
      for (EnvelopeKind kind : g.fit->options.models) {
        const auto* e = FindEnvelope(*g.fit, kind, options.protocol, bins[b]);
        if (e == nullptr) continue;
        const auto env = e->Envelope();
        FigureSeries line;
        line.style = "line";
        line.color = ModelColor(kind);
        line.linestyle = ModelLineStyle(kind);
        line.linewidth = kind == EnvelopeKind::kLd ? 0.7 : 1.0;
        if (b == 0) line.label = ModelName(kind);
        bool has_band = true;
        for (int i = 0; i <= 120; ++i) {
          const double th = -30.0 + 0.5 * i;
          line.x.push_back(th);
          line.y.push_back(env.Mu(th * kDeg));
          if (has_band) AddBandPoint(&line, EnvelopeBand(*e, th * kDeg), &has_band);
        }
        FinishBand(&line, has_band, ModelName(kind), &without_band);
        any_band = any_band || HasBand(line);
        f.series.push_back(line);
      }
    }
    if (overlay != nullptr && overlay->mu_s == g.mu_s) {
      FigureSeries line;
      line.style = "line";
      line.color = "0.2";
      line.linestyle = ":";
      line.linewidth = 0.8;
      if (b == 0) line.label = overlay->label;
      bool has_band = true;
      for (int i = 0; i <= 120; ++i) {
        const double th = -30.0 + 0.5 * i;
        line.x.push_back(th);
        line.y.push_back(overlay->model.rheology.Mu(i_mean, th * kDeg));
        if (has_band) AddBandPoint(&line, ModelBand(overlay->model, i_mean, th * kDeg), &has_band);
      }
      FinishBand(&line, has_band, "model file", &without_band);
      any_band = any_band || HasBand(line);
      f.series.push_back(line);
    }
  }
  AddBandKeys(&f, any_band, without_band);
  return f;
}

}  // namespace

bool FigureOptions::IsValid(std::string* /*error*/) const {
  return true;
}

std::vector<FigureSpec> BuildFigures(const std::vector<MuSGroup>& groups,
                                     const ModelOverlay* overlay, const FigureOptions& options,
                                     const std::string& provenance_note) {
  std::vector<FigureSpec> figures;
  for (const auto& g : groups) {
    figures.push_back(EnvelopePolar(g, provenance_note));
    figures.push_back(MuOfI(g, overlay, provenance_note));
    figures.push_back(MuOfTheta(g, overlay, options, provenance_note));
  }
  figures.push_back(PsiOfI(groups, provenance_note));
  figures.push_back(Codirectionality(groups, provenance_note));
  return figures;
}

}  // namespace lode::calibration::figures

#pragma GCC diagnostic pop
