// Time to calibrate: all five models (rate laws, per-I envelopes by both protocols, joint
// surfaces) on a 200-row dataset, on one core (issue 6 target: < 0.1 s). The dataset is
// synthetic (calibration/synthetic.hpp) with noise at its stated 0.5 % error level, from a
// material that none of the models matches exactly, so the solvers do real iterations.
// Results: docs/calibration.md.
#include <benchmark/benchmark.h>

#include <cmath>

#include "lode/calibration/fit.hpp"
#include "lode/calibration/synthetic.hpp"

namespace lc = lode::calibration;
using lode::constitutive::EnvelopeKind;

namespace {

// 5 I × (7 Lode angles + simple shear) × 5 seeds = 200 rows.
lc::Dataset Dataset200() {
  lc::SyntheticDatasetOptions o;
  o.inertial_numbers = {0.001, 0.003, 0.01, 0.03, 0.1};
  o.lode_angles_deg = {-30, -20, -10, 0, 10, 20, 30};
  o.noise = true;
  o.replicas = 5;
  o.seed = 7;
  lc::Dataset d;
  d.path = "synthetic-200";
  d.rows = lc::MakeSyntheticDataset(o, [](double i, double theta, bool) {
    const double mu_txc = 0.32 + 0.65 * std::pow(i, 0.55);
    const double psi = 0.86 - 0.5 * std::pow(i, 0.7);
    const double c = (1 + std::sin(3 * theta)) / 2;
    return mu_txc * (1 - (1 - psi) * c);
  });
  return d;
}

void BM_FitAllModels(benchmark::State& state) {
  const auto d = Dataset200();
  lc::FitOptions o;
  o.cost_evaluations = static_cast<int>(state.range(0));  // 0: fit only; 20000: + cost timing
  for (auto _ : state) {
    auto rep = lc::Fit(d, o);
    benchmark::DoNotOptimize(rep.ranking);
  }
  state.counters["rows"] = static_cast<double>(d.rows.size());
}
BENCHMARK(BM_FitAllModels)->Arg(0)->Arg(20000)->Unit(benchmark::kMillisecond);

void BM_FitSurface(benchmark::State& state) {
  const auto d = Dataset200();
  lc::FitOptions o;
  o.cost_evaluations = 0;
  const auto kind = static_cast<EnvelopeKind>(state.range(0));
  for (auto _ : state) {
    auto s = lc::FitSurface(kind, d.rows, o);
    benchmark::DoNotOptimize(s.misfit);
  }
  state.SetLabel(std::string(lode::constitutive::ToString(kind)));
}
BENCHMARK(BM_FitSurface)->DenseRange(0, 4)->Unit(benchmark::kMillisecond);

void BM_FitPowerLaw(benchmark::State& state) {
  const std::vector<double> inertial_numbers{0.001, 0.003, 0.01, 0.03, 0.1, 0.3};
  std::vector<double> mu, se;
  for (double i : inertial_numbers) {
    mu.push_back(0.35 + 0.7 * std::pow(i, 0.6));
    se.push_back(0.005 * mu.back());
  }
  for (auto _ : state) {
    auto f = lc::FitPowerLaw(inertial_numbers, mu, se, {});
    benchmark::DoNotOptimize(f.law);
  }
}
BENCHMARK(BM_FitPowerLaw)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
