#pragma once
// A synthetic "DEM" for the scene tests: a SweepRunner that answers each point of a sweep
// config with a row of a known μ(I, θ) plus seeded Gaussian noise of the config's target error,
// and counts the points it ran. It adds only points missing from an existing dataset, as a
// resumed sweep does.

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <random>
#include <string>

#include "lode/calibration/dataset.hpp"
#include "lode/calibration/synthetic.hpp"
#include "lode/scene/calibrate.hpp"
#include "lode/sweep/config.hpp"

namespace lode::scene::testing {

// μ(I, θ_D in degrees, simple shear).
using KnownLaw = std::function<double(double inertial_number, double theta_deg, bool simple_shear)>;

inline void WriteSidecar(const std::string& csv, const std::string& config_path) {
  calibration::DatasetSidecar s;
  s.fidelity = "synthetic";
  s.fidelity_knobs_json = "{}";
  s.command = "synthetic DEM of the scene tests, config " + config_path;
  s.dataset_file = std::filesystem::path(csv).filename().string();
  s.FillMachineInfo();
  calibration::WriteDatasetSidecar(calibration::SidecarPath(csv), s);
}

struct SyntheticDem {
  KnownLaw law;
  int points_run = 0;
  int calls = 0;
  int fail_after_points = -1;  // >= 0: throw once this many points ran (an interrupted run)

  SweepRunner Runner() {
    return [this](const std::string& config_path, const std::string& csv, bool resume) {
      ++calls;
      const sweep::SweepConfig c = sweep::LoadSweepConfig(config_path);
      std::vector<calibration::DatasetRow> rows;
      if (resume && std::filesystem::exists(csv)) rows = calibration::LoadDataset(csv).rows;
      const double target = c.resolved_fidelity.target_error_mu;
      for (const auto& p : sweep::ExpandGrid(c)) {
        bool done = false;
        for (const auto& r : rows) done = done || r.point_id == p.id;
        if (done) continue;
        if (fail_after_points >= 0 && points_run >= fail_after_points) {
          calibration::WriteDatasetCsv(csv, rows);
          WriteSidecar(csv, config_path);
          throw std::runtime_error("synthetic DEM interrupted");
        }
        const bool ss = p.flow.IsSimpleShear();
        const double mu = law(p.inertial_number, p.flow.ThetaDeg(), ss);
        std::seed_seq seq(p.id.begin(), p.id.end());
        std::mt19937_64 rng(seq);
        std::normal_distribution<double> noise(0.0, target * mu);
        calibration::DatasetRow r = calibration::MakeSyntheticRow(
            mu + noise(rng), target * mu, ss ? 0.0 : p.flow.ThetaDeg(), 1e-4, p.inertial_number,
            p.flow.ThetaDeg(), ss, p.mu_s, 7);
        r.point_id = p.id;
        r.wall_seconds = 1.0;
        rows.push_back(r);
        ++points_run;
      }
      calibration::WriteDatasetCsv(csv, rows);
      WriteSidecar(csv, config_path);
    };
  }
};

}  // namespace lode::scene::testing
