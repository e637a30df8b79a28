#pragma once
// What the sweep (or rank 0 of an MPI sweep) knows about its dataset: the rows so far, the
// sidecar, and how a finished point changes them. Private to the sweep library.

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "lode/calibration/dataset.hpp"
#include "lode/sweep/config.hpp"
#include "lode/sweep/point_runner.hpp"

namespace lode::sweep {

class SweepState {
 public:
  SweepState(std::string out, std::string command, const SweepConfig& config,
             const std::vector<SweepPoint>& points);

  const std::string& Label() const { return label_; }
  const dem::Fidelity& GetFidelity() const { return config_.resolved_fidelity; }

  // Loads the dataset at `out` if it exists (resume); refuses one of another fidelity.
  void LoadExisting();
  bool IsDone(const SweepPoint& p) const;
  // particle_steps_per_second of the ok rows so far.
  std::vector<double> MeasuredRates() const;
  // Writes the sidecar and the dataset (sorted), atomically.
  void WriteSidecarAndDataset();
  // Adds the result of a point to the dataset (rewritten). Returns a one-line report; *ok says
  // whether the point gave an ok row.
  std::string Accept(const PointResult& f, bool* ok);

 private:
  std::string out_;
  std::string command_;
  const SweepConfig& config_;
  std::map<std::size_t, SweepPoint> by_index_;
  std::string label_;
  std::vector<calibration::DatasetRow> rows_;
  std::optional<calibration::DatasetSidecar> sidecar_;
};

}  // namespace lode::sweep
