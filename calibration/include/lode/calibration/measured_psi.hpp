#pragma once
// The measured strengths of the axisymmetric flows at one I and their ratio
// Ψ = μ_TXE / μ_TXC (docs/conventions.md §2). One rule, shared by the fits (the paper protocol
// fits DP, MC, MN and LD through μ_TXC and WW through μ_TXC and Ψ; EnvelopeFitAtI's
// mu_txc_measured, mu_txe_measured, psi_measured) and by `lode report` / `lode plot` (the Ψ(I)
// table and figure), so that the Ψ a report prints is the Ψ its fit used
// (docs/calibration.md, "Measured μ_TXC, μ_TXE and Ψ"):
//
//   - TXC rows are the rows whose flow is FlowType::IsTxc (irrotational, θ_D = −30°), TXE rows
//     those with FlowType::IsTxe (θ_D = +30°). Simple shear and other θ_D never count, whatever
//     their measured θ_σ.
//   - The rows of one I bin (BinByInertialNumber, FitOptions::inertial_bin_tolerance) are
//     combined by the inverse-variance weighted mean, weights 1/se² with se = MuStandardError
//     (the weight of every residual of the fits); the mean's standard error is 1/√Σ(1/se²).
//   - Ψ = μ_TXE / μ_TXC; its standard error by first-order propagation of the two means'.

#include <limits>
#include <vector>

#include "lode/calibration/dataset.hpp"
#include "lode/calibration/fit.hpp"

namespace lode::calibration {

// The standard error that weighs a row in every fit and measured mean:
// se = max(mu_stderr, min_relative_stderr · |μ|), so a zero error cannot give an infinite
// weight; min_relative_stderr itself when that is not > 0 (μ = 0 with zero error, or a row
// built in memory with a NaN error).
double MuStandardError(const DatasetRow& row, const FitOptions& options);

// Inverse-variance weighted mean of μ over rows (the rule above).
struct WeightedMu {
  double mean = std::numeric_limits<double>::quiet_NaN();
  double standard_error = std::numeric_limits<double>::quiet_NaN();   // 1/√Σw
  double inertial_number = std::numeric_limits<double>::quiet_NaN();  // plain mean measured I
  int rows = 0;
};
WeightedMu WeightedMeanMu(const std::vector<const DatasetRow*>& rows, const FitOptions& options);

// μ_TXC, μ_TXE and Ψ measured in one I bin. A flow without rows leaves its fields NaN (and Ψ).
struct MeasuredPsi {
  static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  double inertial_number_target = kNaN;
  double inertial_number = kNaN;  // mean of the TXC and TXE rows' mean measured I
  double mu_txc = kNaN, mu_txc_stderr = kNaN;
  double mu_txe = kNaN, mu_txe_stderr = kNaN;
  double psi = kNaN, psi_stderr = kNaN;
  int txc_rows = 0, txe_rows = 0;
  bool HasTxc() const { return txc_rows > 0; }
  bool HasTxe() const { return txe_rows > 0; }
  bool HasPsi() const { return HasTxc() && HasTxe(); }
};

// The rows of one I bin (any flows; only the TXC and TXE rows count).
MeasuredPsi MeasurePsiAtI(const std::vector<DatasetRow>& bin_rows, double inertial_number_target,
                          const FitOptions& options);

// Ψ(I) of one material (rows of one μ_s): MeasurePsiAtI on every I bin that holds both a TXC
// and a TXE row, ascending I.
std::vector<MeasuredPsi> MeasurePsiOfI(const std::vector<DatasetRow>& rows,
                                       const FitOptions& options);

}  // namespace lode::calibration
