// ns per point of each stage of the blocked constitutive kernels (tensorial_detail.hpp, an
// internal header: this benchmark looks inside the library), 4096 cached states in blocks of
// 32, one model (MN or WW, the separable rate laws of bench_constitutive):
//   invariants: D, P -> unit deviator, eps_S, x, I;  rate_law: mu(I, x) and its partials;
//   stress: T (and the tangent direction when asked);  stress_tangent: T and the 9x9 tangent
//   into a reused 1024-point buffer (as bench_constitutive's batched rows);  store_floor: a
//   memcpy of 81 (Mandel: 36) doubles per point into that buffer (what storing the tangent
//   costs at best).
//   stress_tangent_mandel: the same with the 6x6 Mandel tangent;  tangent_write_floor: the
//   9x9 tangents of 10^6 points kept, cached or streaming stores.
// Run: taskset -c 1 build/<dir>/bench/bench_kernel_stages (LODE_KERNEL_ISA chooses the set;
// LODE_BENCH_FTZ=1 sets the flush-to-zero and denormals-are-zero bits first: a stage that is
// faster then computes subnormals, each a floating-point assist, see docs/constitutive.md).
#include <benchmark/benchmark.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "tensorial_detail.hpp"

#if defined(__x86_64__)
#include <xmmintrin.h>
#endif

namespace lc = lode::constitutive;
namespace ld = lode::constitutive::detail;

namespace {

constexpr std::size_t kPoints = 4096, kBlocks = kPoints / ld::kBlock, kTangentPoints = 1024;

struct Fixture {
  std::vector<double> rate, pressure, stress, tangent;
  std::vector<ld::BlockState> st;
  lc::RheologyModel mn = lc::RheologyModel::Separable(lc::EnvelopeKind::kMn, {0.3, 0.6, 0.5});
  lc::RheologyModel ww =
      lc::RheologyModel::SeparableWillamWarnke({0.3, 0.6, 0.5}, {0.25, 0.4, 0.55});
  lc::TensorialOptions options;
  Fixture()
      : rate(9 * kPoints),
        pressure(kPoints),
        stress(9 * kPoints),
        tangent(81 * kTangentPoints),
        st(kBlocks) {
    std::mt19937_64 rng(42);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    std::normal_distribution<double> g(0.0, 1.0);
    for (std::size_t p = 0; p < kPoints; ++p) {
      Eigen::Quaterniond q(g(rng), g(rng), g(rng), g(rng));
      q.normalize();
      const lc::Mat3 rotation = q.toRotationMatrix();
      const double e = std::pow(10.0, -4.0 + 3.0 * u(rng));
      const lc::Mat3 d = rotation * lc::DeviatorFromLode(e, (2.0 * u(rng) - 1.0) * lc::kPiOver6) *
                         rotation.transpose();
      for (int i = 0; i < 9; ++i) rate[9 * p + i] = d.data()[i];
      pressure[p] = 0.5 + 1.5 * u(rng);
    }
    for (std::size_t b = 0; b < kBlocks; ++b) Prepare(b, mn);
  }
  void Prepare(std::size_t b, const lc::RheologyModel& rh) {
    const lc::KernelIsa isa = lc::GetKernelIsa();
    ld::BlockInvariants(isa, options, ld::kBlock, &rate[9 * ld::kBlock * b],
                        &pressure[ld::kBlock * b], &st[b]);
    ld::SeparableEnvelope(isa, rh, ld::kBlock, st[b].env_i, st[b].env_x, st[b].mu, st[b].i_dmu_di,
                          st[b].dmu_dx, nullptr);
  }
};

Fixture& GetFixture() {
  static Fixture f;
  return f;
}

void PerPoint(benchmark::State& state) {
  state.SetLabel(std::string(lc::ToString(lc::GetKernelIsa())));
  state.counters["ns_per_point"] = benchmark::Counter(
      static_cast<double>(kPoints),
      benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

void BM_Invariants(benchmark::State& state) {
  Fixture& f = GetFixture();
  for (auto _ : state) {
    for (std::size_t b = 0; b < kBlocks; ++b) {
      ld::BlockInvariants(lc::GetKernelIsa(), f.options, ld::kBlock, &f.rate[9 * ld::kBlock * b],
                          &f.pressure[ld::kBlock * b], &f.st[b]);
    }
    benchmark::ClobberMemory();
  }
  PerPoint(state);
}

void BM_RateLaw(benchmark::State& state) {
  Fixture& f = GetFixture();
  const lc::RheologyModel& rh = state.range(0) == 0 ? f.mn : f.ww;
  for (auto _ : state) {
    for (std::size_t b = 0; b < kBlocks; ++b) {
      ld::BlockState& s = f.st[b];
      ld::SeparableEnvelope(lc::GetKernelIsa(), rh, ld::kBlock, s.env_i, s.env_x, s.mu, s.i_dmu_di,
                            s.dmu_dx, nullptr);
    }
    benchmark::ClobberMemory();
  }
  PerPoint(state);
  state.SetLabel(std::string(state.range(0) == 0 ? "mn " : "ww ") +
                 std::string(lc::ToString(lc::GetKernelIsa())));
}

// Tangent: 0 none, 1 the 9x9 (81 per point), 2 the Mandel 6x6 (36 per point).
template <int Tangent>
void BM_Finish(benchmark::State& state) {
  Fixture& f = GetFixture();
  for (auto _ : state) {
    for (std::size_t b = 0; b < kBlocks; ++b) {
      const std::size_t slot = b % (kTangentPoints / ld::kBlock);
      double* tangent = Tangent == 1 ? &f.tangent[81 * ld::kBlock * slot] : nullptr;
      double* tangent_mandel = Tangent == 2 ? &f.tangent[36 * ld::kBlock * slot] : nullptr;
      ld::BlockFinish(lc::GetKernelIsa(), f.options, ld::kBlock, &f.st[b],
                      &f.stress[9 * ld::kBlock * b], tangent, tangent_mandel, nullptr);
    }
    benchmark::ClobberMemory();
  }
  PerPoint(state);
}

// Entries 81 (9x9) or 36 (Mandel) doubles per point.
template <int Entries>
void BM_TangentStoreFloor(benchmark::State& state) {
  Fixture& f = GetFixture();
  double src[Entries];
  for (int k = 0; k < Entries; ++k) src[k] = 1.0 + k;
  for (auto _ : state) {
    for (std::size_t p = 0; p < kPoints; ++p) {
      src[0] = f.pressure[p];  // (a dependency on the point, so that the copies stay)
      std::memcpy(&f.tangent[Entries * (p % kTangentPoints)], src, sizeof(src));  // libc: widest
    }
    benchmark::ClobberMemory();
  }
  PerPoint(state);
}

// The memory floor of keeping every 9x9 tangent of 10^6 points: a staged block of 32 points
// (81 doubles each, 20.7 KB) copied into one 648 MB array per pass, with memcpy (cached
// stores: each line is read for ownership first) or with the kernels' non-temporal copy
// (OutputStores::streaming's).
template <bool Streaming>
void BM_TangentWriteFloor(benchmark::State& state) {
  constexpr std::size_t kN = 1000000;
  static std::vector<double> big(81 * kN, 0.0);  // (touched: no page faults in the loop)
  std::vector<double> block(81 * ld::kBlock, 1.0);
  for (auto _ : state) {
    for (std::size_t b = 0; b < kN; b += ld::kBlock) {
      const std::size_t m = std::min(ld::kBlock, kN - b);
      block[0] = static_cast<double>(b);
      if (Streaming) {
        ld::StreamCopy(lc::GetKernelIsa(), &big[81 * b], block.data(), 81 * m);
      } else {
        std::memcpy(&big[81 * b], block.data(), 81 * m * sizeof(double));
      }
    }
    if (Streaming) ld::StreamFence();
    benchmark::ClobberMemory();
  }
  state.SetLabel(std::string(lc::ToString(lc::GetKernelIsa())));
  state.counters["ns_per_point"] =
      benchmark::Counter(static_cast<double>(kN), benchmark::Counter::kIsIterationInvariantRate |
                                                      benchmark::Counter::kInvert);
}

}  // namespace

BENCHMARK(BM_Invariants);
BENCHMARK(BM_RateLaw)->Arg(0)->Arg(1);
BENCHMARK_TEMPLATE(BM_Finish, 0)->Name("BM_Stress");
BENCHMARK_TEMPLATE(BM_Finish, 1)->Name("BM_StressTangent");
BENCHMARK_TEMPLATE(BM_Finish, 2)->Name("BM_StressTangentMandel");
BENCHMARK_TEMPLATE(BM_TangentStoreFloor, 81)->Name("BM_TangentStoreFloor");
BENCHMARK_TEMPLATE(BM_TangentStoreFloor, 36)->Name("BM_TangentStoreFloorMandel");
BENCHMARK_TEMPLATE(BM_TangentWriteFloor, false)->Name("BM_TangentWriteFloor_cached");
BENCHMARK_TEMPLATE(BM_TangentWriteFloor, true)->Name("BM_TangentWriteFloor_streaming");

int main(int argc, char** argv) {
#if defined(__x86_64__)
  const char* ftz = std::getenv("LODE_BENCH_FTZ");
  if (ftz != nullptr && std::string(ftz) == "1") _mm_setcsr(_mm_getcsr() | 0x8040);  // FTZ, DAZ
#endif
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
