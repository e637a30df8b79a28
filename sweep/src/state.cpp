// The sweep's dataset state (state.hpp).
#include "state.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <map>
#include <stdexcept>

#include "lode/constitutive/angle_label.hpp"
#include "lode/sweep/cost.hpp"
#include "lode/sweep/dataset.hpp"

namespace lode::sweep {

using calibration::DatasetRow;

SweepState::SweepState(std::string out, std::string command, const SweepConfig& config,
                       const std::vector<SweepPoint>& points)
    : out_(std::move(out)),
      command_(std::move(command)),
      config_(config),
      label_(config.FidelityLabel()) {
  for (const auto& p : points) by_index_[p.index] = p;
}

void SweepState::LoadExisting() {
  if (!std::filesystem::exists(out_)) return;
  const calibration::Dataset ds = calibration::LoadDataset(out_);
  const auto& sc = *ds.sidecar;
  const std::string knobs = FidelityKnobsJson(GetFidelity());
  // Compared as JSON values: the sidecar writer may reorder the keys.
  const auto same_knobs = [&] {
    try {
      return nlohmann::json::parse(sc.fidelity_knobs_json) == nlohmann::json::parse(knobs);
    } catch (const nlohmann::json::exception&) {
      return false;
    }
  };
  if (sc.fidelity != label_ || !same_knobs()) {
    throw std::invalid_argument(out_ + " was made at fidelity '" + sc.fidelity + "' " +
                                sc.fidelity_knobs_json + ", the config asks for '" + label_ + "' " +
                                knobs + ": use another --out");
  }
  sidecar_ = sc;
  rows_ = AllRows(ds);
  for (auto& r : rows_) r.source_line = 0;
}

bool SweepState::IsDone(const SweepPoint& p) const {
  return std::any_of(rows_.begin(), rows_.end(),
                     [&](const DatasetRow& r) { return !r.IsFailed() && KeyOf(r) == p.Key(); });
}

std::vector<double> SweepState::MeasuredRates() const {
  std::vector<double> v;
  for (const auto& r : rows_) {
    if (!r.IsFailed() && r.particle_steps_per_second > 0) v.push_back(r.particle_steps_per_second);
  }
  return v;
}

void SweepState::WriteSidecarAndDataset() {
  if (!sidecar_) {
    calibration::DatasetSidecar sc;
    sc.fidelity = label_;
    sc.fidelity_knobs_json = FidelityKnobsJson(GetFidelity());
    sc.config_json = config_.source_json;
    sc.command = command_;
    sc.FillMachineInfo();
    sidecar_ = sc;
  }
  // How far the grid has got, so that a committed, unfinished dataset says so itself.
  std::map<PointKey, bool> row_failed;  // one row per key (Accept replaces a point's row)
  for (const auto& r : rows_) row_failed[KeyOf(r)] = r.IsFailed();
  std::size_t ok = 0, failed = 0;
  for (const auto& [index, point] : by_index_) {
    const auto it = row_failed.find(point.Key());
    if (it == row_failed.end()) continue;
    ++(it->second ? failed : ok);
  }
  nlohmann::ordered_json progress;
  progress["points"] = by_index_.size();
  progress["rows_ok"] = ok;
  progress["rows_failed"] = failed;
  progress["points_to_run"] = by_index_.size() - ok;
  progress["complete"] = ok == by_index_.size();
  sidecar_->progress_json = progress.dump();
  WriteSweepDataset(out_, rows_, *sidecar_);
}

std::string SweepState::Accept(const PointResult& f, bool* ok) {
  const SweepPoint& p = by_index_.at(f.index);
  DatasetRow row;
  *ok = false;
  if (f.ok) {
    try {
      row = RowOfRecord(f.record_text, p, label_);
      *ok = true;
    } catch (const std::exception& e) {
      row = FailedRow(p, label_, GetFidelity().target_pressure,
                      std::string("unusable run record: ") + e.what());
    }
  } else {
    row = FailedRow(p, label_, GetFidelity().target_pressure, f.error);
  }
  rows_.erase(std::remove_if(rows_.begin(), rows_.end(),
                             [&](const DatasetRow& r) { return KeyOf(r) == p.Key(); }),
              rows_.end());
  rows_.push_back(row);
  WriteSidecarAndDataset();
  char buf[256];
  if (*ok) {
    std::snprintf(buf, sizeof buf, "done   %-40s mu = %.4f ± %.4f, %s  (%s)", p.Describe().c_str(),
                  row.mu, row.mu_stderr, AngleLabel("θ_σ", row.lode_angle_stress_deg).c_str(),
                  FormatDuration(f.wall_seconds).c_str());
    return buf;
  }
  return "FAILED " + p.Describe() + ": " + row.error;
}

}  // namespace lode::sweep
