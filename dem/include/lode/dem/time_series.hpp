#pragma once
// The time series of a steady-state run (docs/conventions.md §3, §6): one row per `stride`
// consecutive stress samples (the mean of their values), over the whole run, equilibration
// included. The stride is chosen from the start so that a strain unit holds at most
// kSeriesRowsPerStrain rows (stride 1, every sample, when the samples are sparser). The
// rows feed steady-state detection (equilibration.hpp) and are written beside the run
// record as CSV (TimeSeriesCsv) for checks and plots after the run.

#include <Eigen/Core>

#include <cstdint>
#include <string>
#include <vector>

namespace lode::dem {

inline constexpr double kSeriesRowsPerStrain = 1000.0;

// Samples per row for `samples_per_strain` stress samples per unit strain ε_S.
int SeriesStride(double samples_per_strain);

struct SeriesRow {
  std::int64_t step = 0;                             // step of the last sample in the row
  double strain = 0.0;                               // mean ε_S of the samples
  double time = 0.0;                                 // mean t (τ)
  Eigen::Matrix3d stress = Eigen::Matrix3d::Zero();  // mean Cauchy T (tension positive), full
  double kinetic_pressure = 0.0;
  double coordination = 0.0;
  double volume_fraction = 0.0;

  // Derived from the row's mean stress (symmetric part): P, μ = |dev σ| / P (as in the run
  // summary), Lode angle θ_σ (radians).
  double Pressure() const;
  double Mu() const;
  double LodeAngle() const;
};

class TimeSeries {
 public:
  TimeSeries() = default;
  explicit TimeSeries(int stride);

  int Stride() const { return stride_; }
  // One stress sample; a row is completed every `stride` samples.
  void Add(std::int64_t step, double strain, double time, const Eigen::Matrix3d& stress,
           double kinetic_pressure, double coordination, double volume_fraction);
  const std::vector<SeriesRow>& Rows() const { return rows_; }
  // Index of the first row whose strain is ≥ `strain` (Rows().size() if none).
  std::size_t FirstRowAtOrAfter(double strain) const;
  // μ and θ_σ (radians) of every row.
  std::vector<double> Mu() const;
  std::vector<double> LodeAngle() const;

  // Exact state for checkpoints: the completed rows and the partial sums of the open one,
  // as a flat list of doubles (steps stored exactly as doubles below 2^53).
  std::vector<double> GetState() const;
  void SetState(const std::vector<double>& state);

 private:
  int stride_ = 1;
  std::vector<SeriesRow> rows_;
  SeriesRow open_;  // sums
  int open_count_ = 0;
};

// CSV text: a '#' comment line with the conventions, code version and command, then a header
// line and one line per row: step, strain, time, mu, pressure, theta_sigma_deg,
// volume_fraction, coordination, kinetic_pressure, s_xx, s_yy, s_zz, s_xy, s_xz, s_yz
// (symmetric part of the row's mean stress, tension positive, flow frame).
std::string TimeSeriesCsv(const TimeSeries& series, const std::string& command);

}  // namespace lode::dem
