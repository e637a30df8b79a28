#include "lode/calibration/measured_psi.hpp"

#include <algorithm>
#include <cmath>

#include "lode/calibration/inertial_bins.hpp"

namespace lode::calibration {

double MuStandardError(const DatasetRow& row, const FitOptions& options) {
  const double se = std::max(row.mu_stderr, options.min_relative_stderr * std::fabs(row.mu));
  return se > 0 ? se : options.min_relative_stderr;
}

WeightedMu WeightedMeanMu(const std::vector<const DatasetRow*>& rows, const FitOptions& options) {
  WeightedMu w;
  w.rows = static_cast<int>(rows.size());
  if (rows.empty()) return w;
  double sum_w = 0, sum_wmu = 0, sum_i = 0;
  for (const DatasetRow* r : rows) {
    const double se = MuStandardError(*r, options);
    const double wt = 1.0 / (se * se);
    sum_w += wt;
    sum_wmu += wt * r->mu;
    sum_i += r->inertial_number;
  }
  w.mean = sum_wmu / sum_w;
  w.standard_error = 1.0 / std::sqrt(sum_w);
  w.inertial_number = sum_i / static_cast<double>(rows.size());
  return w;
}

MeasuredPsi MeasurePsiAtI(const std::vector<DatasetRow>& bin_rows, double inertial_number_target,
                          const FitOptions& options) {
  std::vector<const DatasetRow*> txc, txe;
  for (const DatasetRow& r : bin_rows) {
    const FlowType flow = r.Flow();
    if (flow.IsTxc()) txc.push_back(&r);
    if (flow.IsTxe()) txe.push_back(&r);
  }
  MeasuredPsi p;
  p.inertial_number_target = inertial_number_target;
  const WeightedMu c = WeightedMeanMu(txc, options);
  const WeightedMu e = WeightedMeanMu(txe, options);
  p.txc_rows = c.rows;
  p.txe_rows = e.rows;
  p.mu_txc = c.mean;
  p.mu_txc_stderr = c.standard_error;
  p.mu_txe = e.mean;
  p.mu_txe_stderr = e.standard_error;
  if (p.HasPsi()) {
    p.inertial_number = 0.5 * (c.inertial_number + e.inertial_number);
    p.psi = e.mean / c.mean;
    p.psi_stderr =
        std::hypot(e.standard_error / c.mean, e.mean * c.standard_error / (c.mean * c.mean));
  } else if (p.HasTxc()) {
    p.inertial_number = c.inertial_number;
  } else if (p.HasTxe()) {
    p.inertial_number = e.inertial_number;
  }
  return p;
}

std::vector<MeasuredPsi> MeasurePsiOfI(const std::vector<DatasetRow>& rows,
                                       const FitOptions& options) {
  std::vector<MeasuredPsi> out;
  for (const InertialBin& bin : BinByInertialNumber(rows, options.inertial_bin_tolerance)) {
    std::vector<DatasetRow> bin_rows;
    bin_rows.reserve(bin.rows.size());
    for (int i : bin.rows) bin_rows.push_back(rows[static_cast<std::size_t>(i)]);
    MeasuredPsi p = MeasurePsiAtI(bin_rows, bin.inertial_number_target, options);
    if (p.HasPsi()) out.push_back(p);
  }
  return out;
}

}  // namespace lode::calibration
