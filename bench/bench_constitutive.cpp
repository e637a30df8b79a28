// ns per point of the constitutive library for each envelope model: mu(theta) only; stress;
// stress + consistent tangent (single-point API); and the batched API over 1e6 points.
// Run: taskset -c 1 build/<dir>/bench/bench_constitutive --benchmark_min_time=0.1
// (LODE_KERNEL_ISA=baseline|avx2|avx512 picks the kernels' instruction set; side by side:
// bench/constitutive_compare.sh). Results and machine caveats: docs/constitutive.md.
#include <benchmark/benchmark.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "lode/constitutive/batch_memory.hpp"
#include "lode/constitutive/envelope.hpp"
#include "lode/constitutive/kernel_isa.hpp"
#include "lode/constitutive/tensorial.hpp"

namespace lc = lode::constitutive;

namespace {

constexpr int kModels = 5;
const char* const kNames[kModels] = {"dp", "mc", "ww", "mn", "ld"};

lc::Envelope MakeEnvelope(int m) {
  switch (m) {
    case 0:
      return lc::Envelope::FromMuTxc(lc::EnvelopeKind::kDp, 0.5);
    case 1:
      return lc::Envelope::FromMuTxc(lc::EnvelopeKind::kMc, 0.5);
    case 2:
      return lc::Envelope::FromMuTxc(lc::EnvelopeKind::kWw, 0.5, 0.8);
    case 3:
      return lc::Envelope::FromMuTxc(lc::EnvelopeKind::kMn, 0.5);
    default:
      return lc::Envelope::FromMuTxc(lc::EnvelopeKind::kLd, 0.5);
  }
}

// Separable rate law with each envelope (illustrative parameters of envelopes.md §10 T3).
lc::TensorialLaw MakeLaw(int m) {
  const lc::PowerLaw c{0.3, 0.6, 0.5};
  switch (m) {
    case 0:
      return lc::TensorialLaw(lc::RheologyModel::Separable(lc::EnvelopeKind::kDp, c));
    case 1:
      return lc::TensorialLaw(lc::RheologyModel::Separable(lc::EnvelopeKind::kMc, c));
    case 2:
      return lc::TensorialLaw(lc::RheologyModel::SeparableWillamWarnke(c, {0.25, 0.4, 0.55}));
    case 3:
      return lc::TensorialLaw(lc::RheologyModel::Separable(lc::EnvelopeKind::kMn, c));
    default:
      return lc::TensorialLaw(lc::RheologyModel::Separable(lc::EnvelopeKind::kLd, c));
  }
}

// The same law with a polynomial Lode map of the size the DEM data show (the fit of
// docs/calibration.md, rounded): the scalar per-point path with the analytic tangent.
lc::TensorialLaw MakeMappedLaw(int m) {
  const lc::TensorialLaw base = MakeLaw(m);
  lc::TensorialOptions o = base.Options();
  o.lode_map = lc::LodeMap::kPolynomial;
  o.lode_map_polynomial.terms = 2;
  o.lode_map_polynomial.c = {-0.55, -0.28, 0.0};
  o.lode_map_polynomial.c_log_i = {-0.034, 0.0, 0.0};
  o.lode_map_polynomial.reference_inertial_number = 0.0173;
  o.lode_map_polynomial.inertial_number_min = 0.003;
  o.lode_map_polynomial.inertial_number_max = 0.1;
  return lc::TensorialLaw(base.Rheology(), o);
}

// Vec: std::vector (the caller's ordinary 4 KiB pages) or lc::BatchVector (huge pages where
// the kernel offers them: batch_memory.hpp).
template <typename Vec>
struct Inputs {
  Vec theta, rate, pressure;
};

// n random states: Lode angle uniform, eps_S log-uniform in [1e-4, 1e-1], P in [0.5, 2],
// random principal axes and a small volumetric part.
template <typename Vec = std::vector<double>>
const Inputs<Vec>& GetInputs(std::size_t n) {
  static std::vector<std::pair<std::size_t, Inputs<Vec>>> cache;
  for (const auto& c : cache)
    if (c.first == n) return c.second;
  Inputs<Vec> in;
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::normal_distribution<double> g(0.0, 1.0);
  in.theta.resize(n);
  in.rate.resize(9 * n);
  in.pressure.resize(n);
  for (std::size_t p = 0; p < n; ++p) {
    const double th = (2 * u(rng) - 1) * lc::kPiOver6;
    in.theta[p] = th;
    const double e = std::pow(10.0, -4.0 + 3.0 * u(rng));
    Eigen::Quaterniond q(g(rng), g(rng), g(rng), g(rng));
    q.normalize();
    const lc::Mat3 rotation = q.toRotationMatrix();
    const lc::Mat3 rate = rotation * lc::DeviatorFromLode(e, th) * rotation.transpose() +
                          (0.1 * e * (u(rng) - 0.5)) * lc::Mat3::Identity();
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) in.rate[9 * p + 3 * i + j] = rate(i, j);
    in.pressure[p] = 0.5 + 1.5 * u(rng);
  }
  cache.emplace_back(n, std::move(in));
  return cache.back().second;
}

constexpr std::size_t kSmall = 4096;  // fits in cache: per-point cost without memory traffic

// The model's name as the label, and the time per point as the counter "ns_per_point".
void LabelAndTimePerPoint(benchmark::State& state, std::size_t points) {
  state.SetLabel(kNames[state.range(0)]);
  state.counters["ns_per_point"] = benchmark::Counter(
      static_cast<double>(points),
      benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

void BM_MuTheta(benchmark::State& state) {
  const lc::Envelope e = MakeEnvelope(static_cast<int>(state.range(0)));
  const Inputs<std::vector<double>>& in = GetInputs(kSmall);
  for (auto _ : state) {
    double acc = 0.0;
    for (std::size_t p = 0; p < kSmall; ++p) acc += e.Mu(in.theta[p]);
    benchmark::DoNotOptimize(acc);
  }
  LabelAndTimePerPoint(state, kSmall);
}

template <bool Tangent, bool Mapped = false>
void BM_SinglePoint(benchmark::State& state) {
  const lc::TensorialLaw l = Mapped ? MakeMappedLaw(static_cast<int>(state.range(0)))
                                    : MakeLaw(static_cast<int>(state.range(0)));
  const Inputs<std::vector<double>>& in = GetInputs(kSmall);
  lc::Tangent9 tangent;
  for (auto _ : state) {
    double acc = 0.0;
    for (std::size_t p = 0; p < kSmall; ++p) {
      const lc::Mat3 rate =
          Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(&in.rate[9 * p]);
      const lc::PointResult r = l.Evaluate(rate, in.pressure[p], Tangent ? &tangent : nullptr);
      acc += r.stress(0, 0) + (Tangent ? tangent(0, 0) : 0.0);
    }
    benchmark::DoNotOptimize(acc);
  }
  LabelAndTimePerPoint(state, kSmall);
}

// Batched API. range(1) = number of points; the tangent (Tangent: 0 none, 9 the 9x9 with 81
// doubles per point, 6 the Mandel 6x6 with 36) is written in chunks of 1024 points into one
// reused buffer, as a caller that consumes each chunk (assembly) would: 1e6 points need
// 152 MB, not 800 MB. Cached stores (the outputs are read next). BM_BatchFull below writes the
// whole tangent instead. Vec holds the rates, pressures and stresses (the *_hugepages rows:
// lc::BatchVector).
template <int Tangent, typename Vec = std::vector<double>, bool Mapped = false>
void BM_Batch(benchmark::State& state) {
  const lc::TensorialLaw l = Mapped ? MakeMappedLaw(static_cast<int>(state.range(0)))
                                    : MakeLaw(static_cast<int>(state.range(0)));
  const std::size_t n = static_cast<std::size_t>(state.range(1));
  const Inputs<Vec>& in = GetInputs<Vec>(n);
  Vec stress(9 * n);
  constexpr std::size_t kChunk = 1024;
  std::vector<double> tangent(kChunk * (Tangent == 9 ? 81 : Tangent == 6 ? 36 : 0));
  for (auto _ : state) {
    for (std::size_t start = 0; start < n; start += kChunk) {
      const std::size_t m = std::min(kChunk, n - start);
      lc::BatchOutput out;
      out.stress = stress.data() + 9 * start;
      out.tangent = Tangent == 9 ? tangent.data() : nullptr;
      out.tangent_mandel = Tangent == 6 ? tangent.data() : nullptr;
      out.stores = lc::OutputStores::kCached;
      l.EvaluateBatch(m, in.rate.data() + 9 * start, in.pressure.data() + start, out);
    }
    benchmark::DoNotOptimize(stress.data());
    benchmark::DoNotOptimize(tangent.data());
    benchmark::ClobberMemory();
  }
  LabelAndTimePerPoint(state, n);
}

// One call over all n points writing every output, with cached or streaming
// (non-temporal) stores: 1e6 points write 648 MB of 9x9 tangent (Tangent 9) or 288 MB of
// Mandel tangent (6), so the stores' memory traffic is part of the cost.
template <int Tangent, lc::OutputStores Stores>
void BM_BatchFull(benchmark::State& state) {
  const lc::TensorialLaw l = MakeLaw(static_cast<int>(state.range(0)));
  const std::size_t n = static_cast<std::size_t>(state.range(1));
  const Inputs<std::vector<double>>& in = GetInputs(n);
  std::vector<double> stress(9 * n), tangent(n * (Tangent == 9 ? 81 : 36));  // (touched)
  for (auto _ : state) {
    lc::BatchOutput out;
    out.stress = stress.data();
    out.tangent = Tangent == 9 ? tangent.data() : nullptr;
    out.tangent_mandel = Tangent == 6 ? tangent.data() : nullptr;
    out.stores = Stores;
    l.EvaluateBatch(n, in.rate.data(), in.pressure.data(), out);
    benchmark::DoNotOptimize(stress.data());
    benchmark::DoNotOptimize(tangent.data());
    benchmark::ClobberMemory();
  }
  LabelAndTimePerPoint(state, n);
}

// WW and MN at kSmall points (the Lode-map rows).
void ModelsMapped(benchmark::internal::Benchmark* b) {
  for (int m = 2; m < 4; ++m) b->Args({m, static_cast<int64_t>(kSmall)});
}

void Models(benchmark::internal::Benchmark* b) {
  for (int m = 0; m < kModels; ++m) b->Arg(m);
}
// 10^6 points (the row: 152 MB of rate, pressure and stress per pass, so memory
// traffic is part of the cost) and kSmall points (everything in cache: the compute cost).
void ModelsBatch(benchmark::internal::Benchmark* b) {
  for (int m = 0; m < kModels; ++m) b->Args({m, 1000000});
  for (int m = 0; m < kModels; ++m) b->Args({m, static_cast<int64_t>(kSmall)});
}

// The three models (ww, mn, ld) at 1e6 points.
void ModelsMillion(benchmark::internal::Benchmark* b) {
  for (int m = 2; m < kModels; ++m) b->Args({m, 1000000});
}

// The three models (ww, mn, ld) at 1e6 points, every output kept; and MN at 1e4 and
// 1e5 points (6.5 and 65 MB of 9x9 tangent: where streaming starts to pay).
void ModelsFull(benchmark::internal::Benchmark* b) {
  for (int m = 2; m < kModels; ++m) b->Args({m, 1000000});
  b->Args({3, 10000});
  b->Args({3, 100000});
}

}  // namespace

BENCHMARK(BM_MuTheta)->Apply(Models);
BENCHMARK_TEMPLATE(BM_SinglePoint, false)->Name("BM_Stress")->Apply(Models);
BENCHMARK_TEMPLATE(BM_SinglePoint, true)->Name("BM_StressTangent")->Apply(Models);
BENCHMARK_TEMPLATE(BM_Batch, 0)
    ->Name("BM_BatchStress")
    ->Apply(ModelsBatch)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(BM_Batch, 9)
    ->Name("BM_BatchStressTangent")
    ->Apply(ModelsBatch)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(BM_Batch, 6)
    ->Name("BM_BatchStressTangentMandel")
    ->Apply(ModelsBatch)
    ->Unit(benchmark::kMillisecond);
// The same at 1e6 points with the rates, pressures and stresses in lc::BatchVector arrays
// (transparent huge pages where the kernel offers them: fewer TLB misses).
BENCHMARK_TEMPLATE(BM_Batch, 0, lc::BatchVector<double>)
    ->Name("BM_BatchStress_hugepages")
    ->Apply(ModelsMillion)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(BM_Batch, 9, lc::BatchVector<double>)
    ->Name("BM_BatchStressTangent_hugepages")
    ->Apply(ModelsMillion)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(BM_Batch, 6, lc::BatchVector<double>)
    ->Name("BM_BatchStressTangentMandel_hugepages")
    ->Apply(ModelsMillion)
    ->Unit(benchmark::kMillisecond);
// Models with a polynomial Lode map (scalar per-point path): single point with tangent, and
// batches of kSmall points with the Mandel tangent.
BENCHMARK_TEMPLATE(BM_SinglePoint, true, true)->Name("BM_StressTangent_lodemap")->Arg(2)->Arg(3);
BENCHMARK_TEMPLATE(BM_Batch, 6, std::vector<double>, true)
    ->Name("BM_BatchStressTangentMandel_lodemap")
    ->Apply(ModelsMapped)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(BM_BatchFull, 9, lc::OutputStores::kCached)
    ->Name("BM_BatchFullTangent_cached")
    ->Apply(ModelsFull)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(BM_BatchFull, 9, lc::OutputStores::kStreaming)
    ->Name("BM_BatchFullTangent_streaming")
    ->Apply(ModelsFull)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(BM_BatchFull, 6, lc::OutputStores::kCached)
    ->Name("BM_BatchFullMandel_cached")
    ->Apply(ModelsFull)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(BM_BatchFull, 6, lc::OutputStores::kStreaming)
    ->Name("BM_BatchFullMandel_streaming")
    ->Apply(ModelsFull)
    ->Unit(benchmark::kMillisecond);

// The kernels' instruction set (kernel_isa.hpp; LODE_KERNEL_ISA chooses) goes into the
// report's context.
int main(int argc, char** argv) {
  benchmark::AddCustomContext("lode_kernel_isa", std::string(lc::ToString(lc::GetKernelIsa())));
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
