#pragma once
// The five figures of the source study as FigureSpec (drawn by tools/plot.py, plotter.hpp) from
// a dataset split by μ_s (mu_s_groups.hpp). Conventions (docs/conventions.md §2): −30° TXC,
// +30° TXE; I = ε̇_S⟨d⟩√(ρ/P) for every flow (simple shear: half of I_γ); angles in degrees here.

#include <string>
#include <vector>

#include "lode/calibration/figures/figure_spec.hpp"
#include "lode/calibration/figures/mu_s_groups.hpp"
#include "lode/calibration/fit.hpp"
#include "lode/constitutive/model_file.hpp"

namespace lode::calibration::figures {

// A model file to overlay (lode plot --model), and the μ_s it was fitted to.
struct ModelOverlay {
  constitutive::MaterialModel model;
  std::string label;  // legend entry, e.g. "model file (ww)"
  double mu_s = 0.0;
};

struct FigureOptions {
  // Protocol of the per-I envelope fits drawn in mu_of_theta (envelope_polar always draws the
  // MC and DP envelopes fitted at TXC, the source's protocol).
  FitProtocol protocol = FitProtocol::kPaper;
  bool IsValid(std::string* error) const;
};

// The figure files: per μ_s envelope_polar_<tag>, mu_of_I_<tag>, mu_of_theta_<tag>; over all
// μ_s psi_of_I and codirectionality. overlay may be null.
std::vector<FigureSpec> BuildFigures(const std::vector<MuSGroup>& groups,
                                     const ModelOverlay* overlay, const FigureOptions& options,
                                     const std::string& provenance_note);

}  // namespace lode::calibration::figures
