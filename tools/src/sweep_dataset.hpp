#pragma once
// Between a `lode dem run` record (JSON) and a dataset row (calibration/dataset.hpp): the
// sweep turns each finished point into a row, each failed point into a status=failed row,
// and keeps the rows of a dataset in the canonical grid order, so that a serial, an MPI and a
// merged sharded sweep of one config write the same file.

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

#include "lode/calibration/dataset.hpp"
#include "sweep_config.hpp"

namespace lode::tools::sweep {

// "quick", or "quick+particles=500+timestep=0.01" with the config's overrides.
std::string fidelity_label(const SweepConfig& config);

// The row of a finished run. Every top-level scalar of the record that is not a dataset column
// (and scalars of nested objects, as parent_child) becomes an extra column; `command` is left
// out because it holds machine-specific paths. Throws std::runtime_error if a required key is
// missing or the row fails the dataset's validation.
calibration::DatasetRow row_from_record(const nlohmann::json& record, const SweepPoint& point,
                                        const std::string& fidelity);

// The row of a point that failed: inputs and the error only.
calibration::DatasetRow failed_row(const SweepPoint& point, const std::string& fidelity,
                                   double target_pressure, const std::string& error);

PointKey key_of(const calibration::DatasetRow& row);

// Canonical order (PointKey order; ok rows before a failed row of the same key).
void sort_rows(std::vector<calibration::DatasetRow>& rows);

// Every row (ok and failed) of a dataset.
std::vector<calibration::DatasetRow> all_rows(const calibration::Dataset& dataset);

// Writes the sidecar, then the CSV (both atomically), rows sorted.
void write_dataset(const std::string& csv_path, std::vector<calibration::DatasetRow> rows,
                   const calibration::DatasetSidecar& sidecar);

// Merges datasets into `out_path`: rows of equal key are one point (an ok row beats a failed
// one; two ok rows of one key are an error unless identical in the physics columns). The
// sidecars must agree in schema and fidelity. Returns the number of rows written.
std::size_t merge_datasets(const std::vector<std::string>& inputs, const std::string& out_path,
                           const std::string& command);

}  // namespace lode::tools::sweep
