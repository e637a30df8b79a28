#include "lode/calibration/figures/report_markdown.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "lode/calibration/diagnostics.hpp"
#include "lode/calibration/figures/labels.hpp"
#include "lode/constitutive/version.hpp"

namespace lode::calibration::figures {
namespace {

using constitutive::EnvelopeKind;

std::string G(double v, int significant = 6) {
  if (!std::isfinite(v)) return "–";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", significant, v);
  return buf;
}

std::string Pm(double v, double e) {
  if (!std::isfinite(e)) return G(v);
  return G(v) + " ± " + G(e, 2);
}

std::string Params(const ParameterEstimate& est) {
  std::string s;
  for (const auto& p : est.parameters) {
    if (!s.empty()) s += "; ";
    s += p.name + " = " + Pm(p.value, p.standard_error);
  }
  return s;
}

std::string Upper(std::string_view s) {
  std::string u(s);
  for (auto& c : u) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return u;
}

std::string Escape(std::string s) {  // a pipe would end a table cell
  std::string out;
  for (char c : s) {
    if (c == '|')
      out += "\\|";
    else if (c == '\n')
      out += ' ';
    else
      out += c;
  }
  return out;
}

void RateLawTable(std::ostringstream& md, const MuSGroup& g) {
  md << "#### Rate law μ = μ_c + A I^α per flow type\n\n"
        "Weighted by the dataset's standard errors; errors are 1-σ from the unscaled covariance. "
        "RMS and max error in μ units.\n\n"
        "| flow | θ_D (deg) | mean θ_σ (deg) | distinct I | μ_c | A | α | χ²/dof | RMS | max |\n"
        "|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& r : g.fit->rate_laws) {
    std::string flow = r.simple_shear ? "simple shear" : "irrotational";
    md << "| " << flow << " | " << G(r.lode_angle_rate_deg, 4) << " | "
       << G(r.lode_angle_stress_deg_mean, 4) << " | " << r.distinct_inertial_numbers;
    for (const char* name : {"mu_c", "A", "alpha"}) {
      std::string cell = "–";
      for (const auto& p : r.estimate.parameters)
        if (p.name == name) cell = Pm(p.value, p.standard_error);
      md << " | " << cell;
    }
    md << " | " << G(r.estimate.ReducedChi2(), 4) << " | " << G(r.misfit.rms_error, 4) << " | "
       << G(r.misfit.max_error, 4) << " |\n";
  }
  if (g.fit->joint_rate_law_ok) {
    const auto& j = g.fit->joint_rate_law;
    md << "\nJoint fit over the irrotational flows with one α: α = " << Pm(j.alpha, j.alpha_stderr)
       << ", RMS " << G(j.misfit.rms_error, 4) << ", χ²/dof " << G(j.estimate.ReducedChi2(), 4)
       << ".\n";
  }
  md << '\n';
}

const EnvelopeFitAtI* Find(const MuSGroup& g, EnvelopeKind kind, FitProtocol protocol,
                           double target) {
  for (const auto& e : g.fit->envelopes)
    if (e.kind == kind && e.protocol == protocol &&
        std::abs(e.inertial_number_target - target) <= 1e-6 * std::abs(target))
      return &e;
  return nullptr;
}

void PsiTable(std::ostringstream& md, const MuSGroup& g) {
  md << "#### Strength ratio Ψ(I) = μ_TXE / μ_TXC\n\n"
        "Measured: weighted means of the θ_D = −30° (TXC) and +30° (TXE) runs of each I, error by "
        "propagation. Predicted: the WW envelope fitted by least squares over all θ at that I, and "
        "MC through μ_TXC (Ψ_MC = (3 − sin φ)/(3 + sin φ)).\n\n"
        "| I target | I measured | μ_TXC | μ_TXE | Ψ measured | Ψ WW (least squares) | Ψ MC "
        "(paper) |\n"
        "|---|---|---|---|---|---|---|\n";
  for (const auto& p : g.psi) {
    double ww = NAN, mc = NAN;
    if (g.fit) {
      if (const auto* e =
              Find(g, EnvelopeKind::kWw, FitProtocol::kLeastSquares, p.inertial_number_target);
          e && e->ok)
        ww = e->psi;
      if (const auto* e = Find(g, EnvelopeKind::kMc, FitProtocol::kPaper, p.inertial_number_target);
          e && e->ok)
        mc = e->psi_predicted;
    }
    md << "| " << G(p.inertial_number_target, 4) << " | " << G(p.inertial_number, 4) << " | "
       << Pm(p.mu_txc, p.mu_txc_stderr) << " | " << Pm(p.mu_txe, p.mu_txe_stderr) << " | "
       << Pm(p.psi, p.psi_stderr) << " | " << G(ww) << " | " << G(mc) << " |\n";
  }
  md << '\n';
}

void EnvelopeTable(std::ostringstream& md, const MuSGroup& g, FitProtocol protocol) {
  md << "#### Envelope models at each I — protocol " << ToString(protocol) << "\n\n"
     << (protocol == FitProtocol::kPaper
             ? "The source's protocol: DP = μ_TXC; MC, MN, LD through sin φ from μ_TXC; WW from "
               "μ_TXC and Ψ.\n\n"
             : "Least squares over all stress Lode angles of the I bin.\n\n")
     << "| I target | model | parameters | RMS | RMS (% of μ_TXC) | max error | max (% of μ_TXC) | "
        "μ_TXE predicted | μ_TXE measured |\n"
        "|---|---|---|---|---|---|---|---|---|\n";
  for (double b : g.inertial_bins) {
    for (EnvelopeKind kind : g.fit->options.models) {
      const auto* e = Find(g, kind, protocol, b);
      if (e == nullptr) continue;
      md << "| " << G(b, 4) << " | " << Upper(constitutive::ToString(kind)) << " | ";
      if (!e->ok) {
        md << "not fitted: " << Escape(e->error) << " | | | | | | |\n";
        continue;
      }
      md << Params(e->estimate) << " | " << G(e->misfit.rms_error, 4) << " | "
         << G(e->misfit.rms_error_pct_txc, 3) << " | " << G(e->misfit.max_error, 4) << " | "
         << G(e->misfit.max_error_pct_txc, 3) << " | " << G(e->mu_txe_predicted) << " | "
         << G(e->mu_txe_measured) << " |\n";
    }
  }
  md << '\n';
}

void SurfaceTable(std::ostringstream& md, const MuSGroup& g) {
  md << "#### Joint surfaces μ(I, θ) — protocol " << ToString(g.fit->options.protocol)
     << "\n\nEnvelope parameters as power laws of I (WW: μ_TXC(I) and μ_TXE(I)), fitted to every "
        "run of this μ_s.\n\n"
        "| model | parameters | RMS | RMS (% of μ_TXC) | max error | max relative (%) | χ²/dof | "
        "well-posed I (Barker et al. 2015) | fit warnings |\n"
        "|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& s : g.fit->surfaces) {
    md << "| " << Upper(constitutive::ToString(s.kind)) << " | ";
    if (!s.ok) {
      md << "not fitted: " << Escape(s.error) << " | | | | | | | |\n";
      continue;
    }
    md << Params(s.estimate) << " | " << G(s.misfit.rms_error, 4) << " | "
       << G(s.misfit.rms_error_pct_txc, 3) << " | " << G(s.misfit.max_error, 4) << " | "
       << G(s.misfit.max_relative_error_pct, 3) << " | " << G(s.estimate.ReducedChi2(), 4) << " | "
       << constitutive::FormatRanges(s.well_posed) << " | ";
    if (s.estimate.warnings.empty()) md << "none";
    for (size_t i = 0; i < s.estimate.warnings.size(); ++i) {
      md << (i ? "; " : "") << ToString(s.estimate.warnings[i].kind) << ": "
         << Escape(s.estimate.warnings[i].message);
    }
    md << " |\n";
  }
  if (!g.fit->ranking.empty()) {
    md << "\nRanking by RMS error (best first):";
    for (auto k : g.fit->ranking) md << ' ' << Upper(constitutive::ToString(k));
    md << ".\n";
  }
  md << '\n';
}

std::string ModelSection(const constitutive::MaterialModel& m, const std::string& path) {
  using constitutive::RateLawForm;
  std::ostringstream md;
  const auto& r = m.rheology;
  auto law = [](const constitutive::PowerLaw& p) {
    return "μ_c = " + G(p.mu_c) + ", A = " + G(p.a) + ", α = " + G(p.alpha);
  };
  md << "## Model file\n\n| | |\n|---|---|\n| file | `" << path << "` |\n";
  if (!m.name.empty()) md << "| name | " << Escape(m.name) << " |\n";
  md << "| rate-law form | " << constitutive::ToString(r.Form()) << " |\n";
  switch (r.Form()) {
    case RateLawForm::kSeparable: {
      auto jop = [](const constitutive::JopLaw& p) {
        return "Jop law: μ_1 = " + G(p.mu_1) + ", μ_2 = " + G(p.mu_2) + ", I_0 = " + G(p.i_0);
      };
      const bool j = r.GetRateLawKind() == constitutive::RateLawKind::kJop;
      md << "| envelope | " << Upper(constitutive::ToString(r.GetEnvelopeKind())) << " |\n"
         << "| μ_TXC(I) | " << (j ? jop(r.TxcJop()) : law(r.TxcLaw())) << " |\n";
      if (r.GetEnvelopeKind() == EnvelopeKind::kWw)
        md << "| μ_TXE(I) | " << (j ? jop(r.TxeJop()) : law(r.TxeLaw())) << " |\n";
      break;
    }
    case RateLawForm::kPerFlowType:
      for (const auto& n : r.FlowTypeLaws())
        md << "| θ = " << G(n.theta * 180.0 / M_PI, 4) << "° | " << law(n.law) << " |\n";
      break;
    case RateLawForm::kLodeDependentA:
      md << "| μ_c(θ) | " << Upper(constitutive::ToString(r.MuCEnvelope().Kind()))
         << ", μ_TXC = " << G(r.MuCEnvelope().MuTxc()) << ", Ψ = " << G(r.MuCEnvelope().Psi())
         << " |\n| A(θ) | A_TXC = " << G(r.ATxc()) << ", shape "
         << Upper(constitutive::ToString(r.AShape().Kind())) << " |\n| α | " << G(r.Alpha())
         << " |\n";
      break;
  }
  if (!m.provenance_json.empty())
    md << "\nProvenance recorded in the model file:\n\n```json\n" << m.provenance_json << "\n```\n";
  md << '\n';
  return md.str();
}

}  // namespace

std::string ReportTables(const std::vector<MuSGroup>& groups) {
  std::ostringstream md;
  md << kTablesBegin << "\n\n";
  for (const auto& g : groups) {
    md << "### Fit tables, μ_s = " << ShortNumber(g.mu_s) << "\n\n";
    if (!g.fit) {
      md << "No fit: " << Escape(g.fit_error) << "\n\n";
      if (!g.psi.empty()) PsiTable(md, g);
      continue;
    }
    RateLawTable(md, g);
    PsiTable(md, g);
    EnvelopeTable(md, g, FitProtocol::kPaper);
    EnvelopeTable(md, g, FitProtocol::kLeastSquares);
    SurfaceTable(md, g);
    for (const auto& w : g.fit->warnings) md << "- warning: " << Escape(w) << '\n';
    if (!g.fit->warnings.empty()) md << '\n';
  }
  md << kTablesEnd << '\n';
  return md.str();
}

std::string ReportMarkdown(const ReportInputs& in) {
  const Dataset& ds = *in.dataset;
  const std::vector<MuSGroup>& groups = *in.groups;
  std::ostringstream md;
  md << "# lode reproduction report\n\n"
     << "Generated by `" << in.command << "` with lode " << lode::Version()
     << ". Regenerate with the same command (see docs/figures.md).\n\n";

  md << "## Dataset and provenance\n\n| | |\n|---|---|\n"
     << "| file | `" << in.data_path << "` |\n"
     << "| runs | " << ds.rows.size() << " ok, " << ds.failed.size() << " failed |\n";
  md << "| μ_s | ";
  for (std::size_t i = 0; i < groups.size(); ++i)
    md << (i ? ", " : "") << ShortNumber(groups[i].mu_s);
  md << " |\n";
  for (const auto& g : groups) {
    md << "| I targets (μ_s = " << ShortNumber(g.mu_s) << ") | ";
    for (std::size_t i = 0; i < g.inertial_bins.size(); ++i)
      md << (i ? ", " : "") << G(g.inertial_bins[i], 4);
    md << " |\n";
  }
  if (ds.sidecar) {
    const auto& s = *ds.sidecar;
    md << "| fidelity | " << Escape(s.fidelity) << " |\n"
       << "| fidelity knobs | `" << Escape(s.fidelity_knobs_json) << "` |\n"
       << "| produced by | `" << Escape(s.command) << "` |\n"
       << "| code version (data) | " << Escape(s.code_version) << " |\n"
       << "| machine | " << Escape(s.machine_hostname) << ", " << Escape(s.machine_cpu) << ", "
       << s.machine_cores << " cores, " << Escape(s.machine_os) << " |\n"
       << "| created | " << Escape(s.created_utc) << " |\n";
  } else {
    md << "| sidecar | none (provenance unknown) |\n";
  }
  bool synthetic = ds.sidecar && ds.sidecar->fidelity == "synthetic";
  for (const auto& r : ds.rows) synthetic = synthetic || r.fidelity == "synthetic";
  if (synthetic)
    md << "\n**This dataset is synthetic** (made by `lode synthetic-dataset` or the calibration "
          "library's generator from a prescribed μ(I, θ)); it is not DEM data.\n";
  md << '\n';

  md << "## Conventions\n\n"
     << lode::Conventions() << "\n\n"
     << "In this report angles are in degrees (files store radians in models, degrees in datasets, "
        "as their column names say). θ = −30° is TXC (axisymmetric compression), 0 pure shear, "
        "+30° TXE. I = ε̇_S⟨d⟩√(ρ/P) for every flow; in simple shear ε̇_S = γ̇/2, so I is half of "
        "I_γ = γ̇⟨d⟩√(ρ/P). μ = √J2(σ)/P. Errors are 1-σ standard errors.\n\n";

  if (in.overlay != nullptr) md << ModelSection(in.overlay->model, in.model_path);

  md << "## Figures\n\n";
  if (in.figure_files.empty()) {
    md << "Not drawn: " << in.figures_missing_reason << "\n\n";
  } else {
    const std::string bands =
        " Shaded: the 1σ band of each fitted curve (delta method from the fit's parameter "
        "covariance, docs/figures.md); a curve whose fit has no covariance has none, and the "
        "legend names it.";
    std::string overlay_text;
    if (in.overlay != nullptr) {
      overlay_text = in.overlay->model.covariance.Empty()
                         ? " Dotted: the model file; it has no parameter_covariance, so it is "
                           "drawn without band."
                         : " Dotted: the model file, with the 1σ band of its "
                           "parameter_covariance (as `lode eval --uncertainty`).";
    }
    const std::string captions[][2] = {
        {"envelope_polar",
         "Stress envelope μ(θ_σ) in the deviatoric plane at the lowest and highest I "
         "(filled: measured sector; open: its images by the three-fold symmetry), "
         "with the five envelope models fitted at TXC (paper protocol)." +
             bands},
        {"mu_of_I",
         "μ(I) for TXE, pure shear, simple shear and TXC with the power laws fitted per flow type "
         "(solid) and the shared-α fit over the irrotational flow types (dashed)." +
             bands},
        {"mu_of_theta",
         "μ vs θ_σ at the lowest and highest I with the five envelope models fitted at "
         "each I." +
             bands},
        {"psi_of_I", "Strength ratio Ψ = μ_TXE/μ_TXC against I for each μ_s."},
        {"codirectionality",
         "θ_D − θ_σ against θ_D, one series per (μ_s, I): zero means the "
         "stress deviator is codirectional with the strain rate."}};
    for (const auto& f : in.figure_files) {
      const std::string stem = std::filesystem::path(f).stem().string();
      std::string caption;
      for (const auto& c : captions)
        if (stem.rfind(c[0], 0) == 0) caption = c[1];
      // The model file is drawn on mu_of_I and mu_of_theta of its own μ_s only.
      if (in.overlay != nullptr && (stem == "mu_of_I_" + MuSTag(in.overlay->mu_s) ||
                                    stem == "mu_of_theta_" + MuSTag(in.overlay->mu_s)))
        caption += overlay_text;
      md << "![" << stem << "](" << f << ")\n\n*" << stem << "* — " << caption << "\n\n";
    }
  }

  md << "## Fit tables\n\n";
  md << ReportTables(groups) << '\n';

  for (const auto& g : groups) {
    if (!g.fit) continue;
    md << "## Appendix: calibrator's full report, μ_s = " << ShortNumber(g.mu_s) << "\n\n"
       << g.fit->FullReport() << "\n\n";
  }
  return md.str();
}

}  // namespace lode::calibration::figures
