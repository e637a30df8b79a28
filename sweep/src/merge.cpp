// Merging the datasets of sweep shards (merge.hpp).
#include "lode/sweep/merge.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <optional>
#include <stdexcept>

#include "lode/calibration/dataset.hpp"
#include "lode/sweep/dataset.hpp"

namespace lode::sweep {

using calibration::DatasetRow;

std::size_t MergeDatasets(const std::vector<std::string>& inputs, const std::string& out_path,
                          const std::string& command) {
  if (inputs.empty()) throw std::invalid_argument("nothing to merge");
  std::vector<DatasetRow> merged;
  std::optional<calibration::DatasetSidecar> first;
  nlohmann::json shards = nlohmann::json::array();
  for (const auto& in : inputs) {
    const calibration::Dataset ds = calibration::LoadDataset(in);
    const auto& sc = *ds.sidecar;
    if (!first) {
      first = sc;
    } else if (sc.fidelity != first->fidelity ||
               nlohmann::json::parse(sc.fidelity_knobs_json.empty() ? "{}"
                                                                    : sc.fidelity_knobs_json) !=
                   nlohmann::json::parse(
                       first->fidelity_knobs_json.empty() ? "{}" : first->fidelity_knobs_json)) {
      throw std::runtime_error(in + ": fidelity '" + sc.fidelity + "' differs from '" +
                               first->fidelity + "' of " + inputs.front());
    }
    shards.push_back({{"file", in}, {"command", sc.command}, {"machine", sc.machine_hostname}});
    for (auto& row : AllRows(ds)) {
      auto it = std::find_if(merged.begin(), merged.end(),
                             [&](const DatasetRow& m) { return KeyOf(m) == KeyOf(row); });
      if (it == merged.end()) {
        merged.push_back(row);
      } else if (it->IsFailed() && !row.IsFailed()) {
        *it = row;
      } else if (!it->IsFailed() && !row.IsFailed() &&
                 (it->mu != row.mu || it->pressure != row.pressure || it->stress != row.stress)) {
        throw std::runtime_error(in + ":" + std::to_string(row.source_line) + ": point " +
                                 row.point_id + " is in two inputs with different results");
      }
    }
  }
  calibration::DatasetSidecar sc = *first;
  sc.command = command;
  sc.created_utc.clear();
  sc.machine_hostname.clear();
  sc.FillMachineInfo();
  // Keep the shards' own commands: they are what produced the numbers.
  nlohmann::json config =
      sc.config_json.empty() ? nlohmann::json::object() : nlohmann::json::parse(sc.config_json);
  if (!config.is_object()) config = nlohmann::json{{"config", config}};
  config["merged_from"] = shards;
  sc.config_json = config.dump();
  sc.progress_json.clear();  // a shard's progress is not the merged dataset's
  for (auto& row : merged) row.source_line = 0;
  WriteSweepDataset(out_path, merged, sc);
  return merged.size();
}

}  // namespace lode::sweep
