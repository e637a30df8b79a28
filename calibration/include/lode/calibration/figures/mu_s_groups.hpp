#pragma once
// A dataset split by interparticle friction μ_s, each part with its I bins, its measured Ψ(I)
// and its fit: what `lode plot` and `lode report` draw and tabulate (study_figures.hpp,
// report_markdown.hpp).

#include <optional>
#include <string>
#include <vector>

#include "lode/calibration/dataset.hpp"
#include "lode/calibration/fit.hpp"
#include "lode/calibration/inertial_bins.hpp"
#include "lode/calibration/measured_psi.hpp"

namespace lode::calibration::figures {

// One μ_s of the dataset.
struct MuSGroup {
  double mu_s = 0.0;
  Dataset data;  // only this μ_s's rows (sidecar and path of the whole dataset)
  // I bins of data.rows (BinByInertialNumber with the fit options' inertial_bin_tolerance).
  std::vector<InertialBin> bins;
  std::vector<double> inertial_bins;  // the bins' inertial_number_target, ascending
  // Measured Ψ(I) (MeasurePsiOfI, the fit's rule): bins holding both a TXC and a TXE run.
  std::vector<MeasuredPsi> psi;
  std::optional<FitReport> fit;  // empty if fitting failed (fit_error says why)
  std::string fit_error;
};

// Splits the dataset by μ_s (exact value, ascending) and, when fit is true, fits each group with
// fit_options. A fit that throws FitError leaves the group with data only and fit_error set.
// μ_s values with failed runs only are left out.
std::vector<MuSGroup> AnalyseDataset(const Dataset& dataset, const FitOptions& fit_options,
                                     bool fit);

}  // namespace lode::calibration::figures
