// Google Benchmark kernels of the DEM engine: one step of sheared dense packings, frictional
// vs frictionless, with and without stress sampling, 1 and 2 threads. Particle-steps/s is
// reported as items/s. The LAMMPS side-by-side numbers come from bench/lammps_compare.sh.
#include "lode/dem/system.hpp"

#include <benchmark/benchmark.h>

namespace {

lode::dem::System MakeSheared(int n, double mu, int threads) {
  lode::dem::SystemOptions opt;
  opt.particles = n;
  opt.seed = 5;
  opt.volume_fraction = 0.52;
  opt.contact.mu_s = mu;
  opt.threads = threads;
  lode::dem::System sys(opt);
  Eigen::Matrix3d l = Eigen::Matrix3d::Zero();
  l(0, 1) = 3e-4;
  sys.SetVelocityGradient(l);
  sys.Run(200);
  return sys;
}

void BM_Step(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const double mu = state.range(1) ? 0.1 : 0.0;
  const int threads = static_cast<int>(state.range(2));
  const bool sample = state.range(3) != 0;
  lode::dem::System sys = MakeSheared(n, mu, threads);
  for (auto _ : state) sys.Step(sample);
  state.SetItemsProcessed(state.iterations() * n);
  state.counters["pairs_per_particle"] = static_cast<double>(sys.Counters().listed_pairs) / n;
}

BENCHMARK(BM_Step)
    ->ArgNames({"N", "friction", "threads", "sample"})
    ->Args({1000, 1, 1, 0})
    ->Args({1000, 0, 1, 0})
    ->Args({1000, 1, 1, 1})
    ->Args({4096, 1, 1, 0})
    ->Args({4096, 1, 2, 0})
    ->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
