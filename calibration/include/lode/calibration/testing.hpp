#pragma once
// GoogleTest helpers for users who validate a calibrated model in their own test suites: does a
// model file reproduce a dataset within a tolerance, at every (I, Lode angle) point?
//
//   #include <lode/calibration/testing.hpp>
//   TEST(MyMaterial, ModelMatchesDem) {
//     EXPECT_MODEL_REPRODUCES_DATASET("model.json", "dem.csv", 2.0);   // 2 % per point
//   }
//
// Each ok dataset row is one point: the model's μ(I, θ) at the row's measured inertial number
// and measured stress Lode angle θ_σ (what `lode fit` fits; set use_rate_lode_angle to evaluate
// at θ_D instead, as a codirectional FEM law would) is compared with the row's μ. A point
// passes if |μ_model − μ| ≤ tolerance_pct/100 · μ, or (if stderr_multiple > 0) if it is within
// stderr_multiple standard errors. The failure message lists every failing point grouped by
// I bin and flow type, with file:line of the row. Header-only; needs lode::calibration and GTest.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <sstream>
#include <string>

#include "lode/calibration/dataset.hpp"
#include "lode/constitutive/model_file.hpp"

namespace lode::calibration::testing {

struct ReproductionOptions {
  double tolerance_pct = 1.0;
  double stderr_multiple = 0.0;  // > 0: also accept points within this many standard errors
  bool use_rate_lode_angle = false;
  double mu_s = std::numeric_limits<double>::quiet_NaN();  // only rows with this mu_s (NaN: all)
  DatasetLoadOptions load;
};

inline ::testing::AssertionResult ModelReproducesRows(const constitutive::MaterialModel& model,
                                                      const Dataset& data,
                                                      const ReproductionOptions& o) {
  constexpr double kDegToRad = 3.14159265358979323846 / 180.0;
  std::ostringstream fails;
  int checked = 0, failed = 0;
  double worst = 0.0;
  // (I target, flow type) -> failing lines, so the message reads per Lode angle and I.
  std::map<std::pair<double, std::string>, std::string> groups;
  for (const auto& r : data.rows) {
    if (!std::isnan(o.mu_s) && std::fabs(r.mu_s - o.mu_s) > 1e-9 * std::max(1.0, o.mu_s)) continue;
    const double theta =
        (o.use_rate_lode_angle ? r.lode_angle_rate_deg : r.lode_angle_stress_deg) * kDegToRad;
    const double mu_model = model.rheology.Mu(r.inertial_number, theta);
    const double err = std::fabs(mu_model - r.mu);
    const double rel = r.mu > 0 ? 100.0 * err / r.mu : (err > 0 ? INFINITY : 0.0);
    ++checked;
    worst = std::max(worst, rel);
    const bool ok =
        rel <= o.tolerance_pct || (o.stderr_multiple > 0 && err <= o.stderr_multiple * r.mu_stderr);
    if (ok) continue;
    ++failed;
    char buf[256];
    std::snprintf(buf, sizeof(buf),
                  "\n    %s:%d  I = %.4g, theta_sigma = %.3f deg: model %.6g vs data %.6g "
                  "(%.3g %%, %.2g stderr)",
                  data.path.c_str(), r.source_line, r.inertial_number, r.lode_angle_stress_deg,
                  mu_model, r.mu, rel, r.mu_stderr > 0 ? err / r.mu_stderr : INFINITY);
    groups[{r.inertial_number_target, r.Flow().DatasetKey()}] += buf;
  }
  if (checked == 0) {
    return ::testing::AssertionFailure() << "no dataset rows to check in " << data.path;
  }
  if (failed == 0) {
    return ::testing::AssertionSuccess()
           << checked << " points within " << o.tolerance_pct << " % (worst " << worst << " %)";
  }
  for (const auto& [key, text] : groups) {
    fails << "\n  I_target = " << key.first << ", flow " << key.second << ":" << text;
  }
  return ::testing::AssertionFailure()
         << failed << " of " << checked << " points off by more than " << o.tolerance_pct
         << " % (worst " << worst << " %):" << fails.str();
}

inline ::testing::AssertionResult ModelReproducesDataset(const std::string& model_path,
                                                         const std::string& dataset_path,
                                                         const ReproductionOptions& o) {
  try {
    const auto model = constitutive::LoadModelFile(model_path);
    const auto data = LoadDataset(dataset_path, o.load);
    return ModelReproducesRows(model, data, o);
  } catch (const std::exception& e) {
    return ::testing::AssertionFailure()
           << "cannot check " << model_path << " against " << dataset_path << ": " << e.what();
  }
}

inline ::testing::AssertionResult ModelReproducesDataset(const std::string& model_path,
                                                         const std::string& dataset_path,
                                                         double tolerance_pct) {
  ReproductionOptions o;
  o.tolerance_pct = tolerance_pct;
  return ModelReproducesDataset(model_path, dataset_path, o);
}

}  // namespace lode::calibration::testing

#define EXPECT_MODEL_REPRODUCES_DATASET(model_path, dataset_path, tolerance_pct)             \
  EXPECT_TRUE(::lode::calibration::testing::ModelReproducesDataset(model_path, dataset_path, \
                                                                   tolerance_pct))
#define ASSERT_MODEL_REPRODUCES_DATASET(model_path, dataset_path, tolerance_pct)             \
  ASSERT_TRUE(::lode::calibration::testing::ModelReproducesDataset(model_path, dataset_path, \
                                                                   tolerance_pct))
