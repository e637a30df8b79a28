// The sweep's dataset rows and their order (dataset.hpp).
#include "lode/sweep/dataset.hpp"

#include "lode/calibration/run_record_row.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <stdexcept>

namespace lode::sweep {

using calibration::DatasetRow;

DatasetRow RowOfRecord(const std::string& record_json, const SweepPoint& point,
                       const std::string& fidelity_label) {
  calibration::RunRecordRowOptions options;
  options.keep_other_keys = true;
  DatasetRow row;
  try {
    row = calibration::DatasetRowFromRunRecord(record_json, "run record", options);
  } catch (const calibration::DatasetError& e) {
    throw std::runtime_error(e.what());
  }
  if (point.flow.IsSimpleShear()) {
    row.flow = std::string(calibration::kSimpleShearFlow);
  } else if (row.flow == calibration::kSimpleShearFlow) {
    throw std::runtime_error("run record says simple-shear for an irrotational point");
  }
  // Inputs: the grid's values (the record repeats them; a mismatch means a stale record).
  if ((!std::isnan(row.mu_s) && std::fabs(row.mu_s - point.mu_s) > 1e-9 * (1 + point.mu_s)) ||
      (!std::isnan(row.inertial_number_target) &&
       std::fabs(row.inertial_number_target - point.inertial_number) >
           1e-9 * row.inertial_number_target)) {
    throw std::runtime_error("run record does not belong to this point (" + point.Describe() + ")");
  }
  row.mu_s = point.mu_s;
  row.inertial_number_target = point.inertial_number;
  row.seed = static_cast<std::int64_t>(point.seed);
  row.lode_angle_rate_deg = point.flow.ThetaDeg();
  row.fidelity = fidelity_label;
  row.point_id = point.id;
  std::string column, error;
  if (!calibration::ValidateDatasetRow(row, {}, &column, &error)) {
    throw std::runtime_error("run record of " + point.Describe() +
                             " gives an invalid row: " + column + ": " + error);
  }
  return row;
}

DatasetRow FailedRow(const SweepPoint& point, const std::string& fidelity_label,
                     double target_pressure, const std::string& error) {
  DatasetRow row;
  row.flow =
      point.flow.IsSimpleShear() ? std::string(calibration::kSimpleShearFlow) : point.flow.Label();
  row.mu_s = point.mu_s;
  row.inertial_number_target = point.inertial_number;
  // docs/conventions.md §3: eps_S = I sqrt(P_T / rho) / <d> with rho = <d> = 1.
  row.strain_rate = point.inertial_number * std::sqrt(target_pressure);
  row.target_pressure = target_pressure;
  row.lode_angle_rate_deg = point.flow.ThetaDeg();
  row.seed = static_cast<std::int64_t>(point.seed);
  row.fidelity = fidelity_label;
  row.status = "failed";
  row.error = error.empty() ? std::string("failed without a message") : error;
  row.point_id = point.id;
  return row;
}

PointKey KeyOf(const DatasetRow& row) {
  PointKey k;
  k.flow = row.Flow();
  k.inertial_number = row.inertial_number_target;
  k.mu_s = row.mu_s;
  k.seed = static_cast<std::uint64_t>(row.seed);
  return k;
}

void SortRows(std::vector<DatasetRow>& rows) {
  std::stable_sort(rows.begin(), rows.end(), [](const DatasetRow& a, const DatasetRow& b) {
    const PointKey ka = KeyOf(a), kb = KeyOf(b);
    if (ka < kb) return true;
    if (kb < ka) return false;
    return !a.IsFailed() && b.IsFailed();
  });
}

std::vector<DatasetRow> AllRows(const calibration::Dataset& dataset) {
  std::vector<DatasetRow> rows = dataset.rows;
  rows.insert(rows.end(), dataset.failed.begin(), dataset.failed.end());
  return rows;
}

void WriteSweepDataset(const std::string& csv_path, std::vector<DatasetRow> rows,
                       const calibration::DatasetSidecar& sidecar) {
  SortRows(rows);
  calibration::DatasetSidecar named = sidecar;
  named.dataset_file = std::filesystem::path(csv_path).filename().string();
  named.columns = calibration::DatasetColumns(rows);  // every column of the CSV, with its unit
  calibration::WriteDatasetSidecar(calibration::SidecarPath(csv_path), named);
  calibration::WriteDatasetCsv(csv_path, rows);
}

}  // namespace lode::sweep
