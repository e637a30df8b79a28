#pragma once
// Internal to lode::constitutive: the per-point helpers shared by the scalar path
// (tensorial.cpp) and the blocked kernels (block_kernels.cpp), and the blocked kernels'
// interface. Everything here is inline or declared; nothing is exported.
//
// Blocked kernels (one call per block of up to kBlock points, dispatched on KernelIsa):
//   block_invariants  rate and pressure -> BlockState (unit deviator n, eps_S, x, J3(n), I,
//                     generic flag)
//   separable_envelope  mu, I dmu/dI, dmu/dx (and dmu/dM) of the separable DP/MN/LD/WW rate
//                     laws at (I, x) (RheologyModel::EvaluateN uses it too)
//   block_finish      stress, dT/dP and tangent of the generic points whose result is finite;
//                     sets BlockState::done.
// The formulas are those of the scalar prepare_point/finish_point (tensorial.cpp), arranged for
// vectors (reciprocals instead of repeated divisions), so the two paths agree to rounding.
// A point with done == 0 is left to the scalar path (evaluate_core), which handles every
// non-generic case (bad input, isotropic rate, mapped Lode angle, overflow).

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "lode/constitutive/kernel_isa.hpp"
#include "lode/constitutive/rate_law.hpp"
#include "lode/constitutive/tensorial.hpp"

namespace lode::constitutive::detail {

// Divisions cost 10-20x a multiplication and do not pipeline: the kernels multiply by
// reciprocals wherever a quotient is reused, and by this constant instead of dividing by 3.
inline constexpr double kOneThird = 1.0 / 3.0;

// s (6 components xx yy zz xy xz yz) <- dev(s); returns J2 = s:s/2 of the deviator.
inline double DeviatorAndJ2(double s[6]) {
  const double t3 = (s[0] + s[1] + s[2]) * kOneThird;
  s[0] -= t3;
  s[1] -= t3;
  s[2] -= t3;
  return 0.5 * (s[0] * s[0] + s[1] * s[1] + s[2] * s[2]) + s[3] * s[3] + s[4] * s[4] + s[5] * s[5];
}

// The vector g of the tangent C = P f [ n (x) g + mu I_dev ] (n: unit deviatoric direction of D,
// 6 components xx yy zz xy xz yz):
//   g = (nu/2 + mu e f'/(2 f)) n + (3 sqrt3/2) mu_x q,  q = dev(n^2) - (3/2) det(n) n
// (e dx/dD, envelopes.md §4 with J2(n) = 1). A non-finite dmu/dx (MC corner, WW Psi = 1/2 at TXC)
// is subgradient: the Lode term is dropped. Branch-free (a select), so that the blocked kernels
// vectorise it; returns max |g_k|.
inline __attribute__((always_inline)) double TangentDirection(const double n[6], double nu,
                                                              double mu, double eff, double dmu_dx,
                                                              double j3n, double g[6]) {
  const double cn = 0.5 * nu + 0.5 * mu * eff;
  const double lode_term = (std::isfinite(dmu_dx) ? 1.0 : 0.0) * (dmu_dx != 0.0 ? 1.0 : 0.0);
  double n2[6];  // n^2 (symmetric), then its deviator
  n2[0] = n[0] * n[0] + n[3] * n[3] + n[4] * n[4];
  n2[1] = n[3] * n[3] + n[1] * n[1] + n[5] * n[5];
  n2[2] = n[4] * n[4] + n[5] * n[5] + n[2] * n[2];
  n2[3] = n[0] * n[3] + n[3] * n[1] + n[4] * n[5];
  n2[4] = n[0] * n[4] + n[3] * n[5] + n[4] * n[2];
  n2[5] = n[3] * n[4] + n[1] * n[5] + n[5] * n[2];
  const double t3 = (n2[0] + n2[1] + n2[2]) * kOneThird;
  const double cq = 1.5 * kSqrt3 * dmu_dx;
  double gmax = 0.0;
  for (int k = 0; k < 6; ++k) {
    const double q = (k < 3 ? n2[k] - t3 : n2[k]) - 1.5 * j3n * n[k];
    g[k] = lode_term != 0.0 ? cn * n[k] + cq * q : cn * n[k];
    gmax = std::max(gmax, std::abs(g[k]));
  }
  return gmax;
}

// Regularisation factor f(e) (sigma = mu P f(e) d) and e f'(e)/f(e).
inline void RegularisationFactor(const TensorialOptions& o, double e, double* f,
                                 double* ef_over_f) {
  const double er = o.reference_rate;
  switch (o.regularisation) {
    case Regularisation::kNone:
      *f = 1.0 / e;
      *ef_over_f = -1.0;
      return;
    case Regularisation::kSqrtSum: {
      // sqrt(e^2 + er^2) without overflow for huge rates (hypot is slow)
      const double h = (e < 1e150 && er < 1e150) ? std::sqrt(e * e + er * er) : std::hypot(e, er);
      *f = 1.0 / h;
      *ef_over_f = -(e * *f) * (e * *f);
      return;
    }
    case Regularisation::kPapanastasiou: {
      const double u = e / er;
      if (u < 1e-4) {  // series: avoids 0/0 at e -> 0
        *f = (1.0 - u / 2.0 + u * u / 6.0) / er;
        *ef_over_f = (-u / 2.0 + u * u / 3.0) / (1.0 - u / 2.0 + u * u / 6.0);
        return;
      }
      const double g = -std::expm1(-u);  // 1 - exp(-u)
      *f = g / e;
      // e f'/f = u exp(-u)/g - 1
      *ef_over_f = u * std::exp(-u) / g - 1.0;
      return;
    }
  }
}

// The power of two that scales a rate tensor whose largest |entry| is m (normal, finite) into
// [1, 2): *up = 2^k and *down = 2^-k with 2^k <= m < 2^(k+1), k capped at 1022 (m >= 2^1023:
// the largest entry lands in [2, 4)). Scaling by it is exact, so eps_S(2^j D) = 2^j eps_S(D)
// bit for bit. A min, an AND and a subtraction on the bits: no division, and no branch whose
// other side the vectoriser computes too (a select between m and 2^1022 made GCC scale every
// point by 2^-1022 as well, a subnormal result: with AVX2 and SSE2, which have no masked
// operations, each point then paid floating-point assists, 3x slower).
inline __attribute__((always_inline)) void PowerOfTwoScale(double m, double* up, double* down) {
  const double mc = std::min(m, 0x1.fffffffffffffp1022);  // k <= 1022
  const std::uint64_t xe = std::bit_cast<std::uint64_t>(mc) & 0x7FF0000000000000ull;
  *up = std::bit_cast<double>(xe);
  *down = std::bit_cast<double>(0x7FE0000000000000ull - xe);
}

// Symmetric tensors as 6 components (00, 11, 22, 01, 02, 12); kIdx maps (i, j) to them.
constexpr int kIdx[3][3] = {{0, 3, 4}, {3, 1, 5}, {4, 5, 2}};

inline void WriteSym(const double* s6, double diag_shift, double scale, double* out9) {
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j)
      out9[3 * i + j] = scale * s6[kIdx[i][j]] + (i == j ? diag_shift : 0.0);
  }
}

// Vectors of W doubles (GCC/Clang vector extension; W = 2 is one SSE2 register on x86-64,
// W = 4 one AVX register, plain scalar code where the target has none). The 81 tangent
// entries are the bulk of the per-point stores.
template <int W>
struct DoubleVec;
template <>
struct DoubleVec<2> {
  using Type = double __attribute__((vector_size(16)));
};
template <>
struct DoubleVec<4> {
  using Type = double __attribute__((vector_size(32)));
};

// Minus I_dev of the tangent, flattened like C: N[9 (3i+j) + 3k+l] = d_ij d_kl/3 -
// (d_ik d_jl + d_il d_jk)/2, and +0 (not -0) where I_dev is zero.
struct IdevTable {
  double k[84];  // 81 entries, then zero padding (whole vectors of 4)
};
constexpr IdevTable MakeNegIdevTable() {
  IdevTable t{};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k)
        for (int l = 0; l < 3; ++l) {
          const double v = (i == j && k == l ? 1.0 / 3.0 : 0.0) -
                           0.5 * ((i == k && j == l ? 1.0 : 0.0) + (i == l && j == k ? 1.0 : 0.0));
          t.k[9 * (3 * i + j) + 3 * k + l] = v == 0.0 ? 0.0 : v;
        }
  return t;
}
inline constexpr IdevTable kNegIdev = MakeNegIdevTable();

// Whether entries [9 r + W q, 9 r + W q + W) of kNegIdev hold a nonzero.
constexpr bool IdevChunkNonzero(int r, int q, int w) {
  for (int l = 0; l < w; ++l)
    if (kNegIdev.k[9 * r + w * q + l] != 0.0) return true;
  return false;
}

// C = a (x) b + c I_dev for symmetric a, b given as 6 components (9x9 row-major, see
// tensorial.hpp) and c >= 0, with vectors of W doubles. Every entry is a_ij b_kl - c N_ijkl
// (N = -I_dev, kNegIdev). Where N is +0 the subtraction leaves a b unchanged bit for bit
// (c >= 0: c N = +0, and x - (+0) = x for every x), so it is skipped wherever a whole vector
// of N is zero: the bits do not depend on W.
// Row by row: rows 3i+j and 3j+i are equal, so 6 distinct rows are computed and stored 9
// times. (Measured on a Xeon with AVX-512: 4-wide rows beat 8-wide vectors over the
// flattened 81 entries, whose stores nearly all straddle cache lines.)
template <int W, int R1, int R2, int Q>
inline __attribute__((always_inline)) void TangentChunk(double a,
                                                        const typename DoubleVec<W>::Type& b,
                                                        double c, double* cp) {
  using V = typename DoubleVec<W>::Type;
  V r = a * b;
  if constexpr (IdevChunkNonzero(R1, Q, W)) {
    V kv;
    __builtin_memcpy(&kv, kNegIdev.k + 9 * R1 + W * Q, sizeof(V));
    r = r - c * kv;
  }
  __builtin_memcpy(cp + 9 * R1 + W * Q, &r, sizeof(V));
  if constexpr (R2 != R1) __builtin_memcpy(cp + 9 * R2 + W * Q, &r, sizeof(V));
}

template <int W, int I, int J>
inline __attribute__((always_inline)) void TangentRow(double a,
                                                      const typename DoubleVec<W>::Type* bq,
                                                      double b2, double c, double* cp) {
  constexpr int kR1 = 3 * I + J, kR2 = 3 * J + I;
  TangentChunk<W, kR1, kR2, 0>(a, bq[0], c, cp);
  if constexpr (W == 2) {
    TangentChunk<W, kR1, kR2, 1>(a, bq[1], c, cp);
    TangentChunk<W, kR1, kR2, 2>(a, bq[2], c, cp);
    TangentChunk<W, kR1, kR2, 3>(a, bq[3], c, cp);
  } else {
    TangentChunk<W, kR1, kR2, 1>(a, bq[1], c, cp);
  }
  double r8 = a * b2;
  if constexpr (kNegIdev.k[9 * kR1 + 8] != 0.0) r8 = r8 - c * kNegIdev.k[9 * kR1 + 8];
  cp[9 * kR1 + 8] = r8;
  if constexpr (kR2 != kR1) cp[9 * kR2 + 8] = r8;
}

#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
// GCC 12 reports the vector literals below as maybe uninitialised (a false positive).
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
template <int W = 2>
inline __attribute__((always_inline)) void WriteTangent(const double* a6, const double* b6,
                                                        double c, double* cp) {
  using V = typename DoubleVec<W>::Type;
  static_assert(W == 2 || W == 4, "rows are 2 or 4 vectors of W doubles plus one scalar");
  // The 8 first entries of a row of b (3k+l), built in registers (a round trip through memory
  // would stall on store forwarding).
  const double b0 = b6[0], b1 = b6[1], b2 = b6[2], b3 = b6[3], b4 = b6[4], b5 = b6[5];
  V bq[8 / W] = {};
  if constexpr (W == 4) {
    bq[0] = V{b0, b3, b4, b3};
    bq[1] = V{b1, b5, b4, b5};
  } else {
    bq[0] = V{b0, b3};
    bq[1] = V{b4, b3};
    bq[2] = V{b1, b5};
    bq[3] = V{b4, b5};
  }
  TangentRow<W, 0, 0>(a6[0], bq, b2, c, cp);
  TangentRow<W, 1, 1>(a6[1], bq, b2, c, cp);
  TangentRow<W, 2, 2>(a6[2], bq, b2, c, cp);
  TangentRow<W, 0, 1>(a6[3], bq, b2, c, cp);
  TangentRow<W, 0, 2>(a6[4], bq, b2, c, cp);
  TangentRow<W, 1, 2>(a6[5], bq, b2, c, cp);
}
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif

// ---- the tangent as a 6x6 Mandel matrix ----------------------------------------------

// Mandel index a (xx yy zz xy xz yz) -> row 3i+j of the 9x9 tangent.
inline constexpr int kMandelRow[6] = {0, 4, 8, 1, 2, 5};
inline constexpr double kSqrt2 = 1.41421356237309504880;
// Weight of entry (a, b): 1 (normal-normal), sqrt2 (normal-shear) and exactly 2 (shear-shear).
constexpr double MandelWeight(int a, int b) {
  return a < 3 ? (b < 3 ? 1.0 : kSqrt2) : (b < 3 ? kSqrt2 : 2.0);
}
struct MandelTables {
  double neg_idev[36];  // kNegIdev at (kMandelRow[a], kMandelRow[b])
  double weight[36];
};
constexpr MandelTables MakeMandelTables() {
  MandelTables t{};
  for (int a = 0; a < 6; ++a)
    for (int b = 0; b < 6; ++b) {
      t.neg_idev[6 * a + b] = kNegIdev.k[9 * kMandelRow[a] + kMandelRow[b]];
      t.weight[6 * a + b] = MandelWeight(a, b);
    }
  return t;
}
inline constexpr MandelTables kMandel = MakeMandelTables();

// 81 -> 36 entries: M(a, b) = w_ab C(kMandelRow[a], kMandelRow[b]) (tangent_to_mandel).
inline void MandelFromTangent9(const double* c81, double* m36) {
  for (int a = 0; a < 6; ++a)
    for (int b = 0; b < 6; ++b)
      m36[6 * a + b] = kMandel.weight[6 * a + b] * c81[9 * kMandelRow[a] + kMandelRow[b]];
}

// Entries [6 r + c0, 6 r + c0 + w) of the Mandel tangent: w_ab (a_r b_c - c N_rc), the bits of
// write_tangent's entry times w_ab (w = 1 and the skipped c N = +0 are exact, as above).
template <int W, int R, int C0>
inline __attribute__((always_inline)) void MandelChunk(double a,
                                                       const typename DoubleVec<W>::Type& b,
                                                       double c, double* m_law) {
  using V = typename DoubleVec<W>::Type;
  const auto any_of = [](const double* t, double skip) {
    for (int l = 0; l < W; ++l)
      if (t[l] != skip) return true;
    return false;
  };
  V r = a * b;
  if constexpr (any_of(kMandel.neg_idev + 6 * R + C0, 0.0)) {
    V kv;
    __builtin_memcpy(&kv, kMandel.neg_idev + 6 * R + C0, sizeof(V));
    r = r - c * kv;
  }
  if constexpr (any_of(kMandel.weight + 6 * R + C0, 1.0)) {
    V wv;
    __builtin_memcpy(&wv, kMandel.weight + 6 * R + C0, sizeof(V));
    r = r * wv;
  }
  __builtin_memcpy(m_law + 6 * R + C0, &r, sizeof(V));
}

template <int W, int R>
inline __attribute__((always_inline)) void MandelRow(double a, const double* b6, double c,
                                                     double* m_law) {
  using V2 = typename DoubleVec<2>::Type;
  if constexpr (W == 4) {  // columns 0-3 in one vector of 4, 4-5 in one of 2
    using V4 = typename DoubleVec<4>::Type;
    MandelChunk<4, R, 0>(a, V4{b6[0], b6[1], b6[2], b6[3]}, c, m_law);
  } else {
    MandelChunk<2, R, 0>(a, V2{b6[0], b6[1]}, c, m_law);
    MandelChunk<2, R, 2>(a, V2{b6[2], b6[3]}, c, m_law);
  }
  MandelChunk<2, R, 4>(a, V2{b6[4], b6[5]}, c, m_law);
}

#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"  // as for write_tangent
#endif
// C = a (x) b + c I_dev (see write_tangent) as a 6x6 Mandel matrix: 36 stores instead of 81.
template <int W = 2>
inline __attribute__((always_inline)) void WriteTangentMandel(const double* a6, const double* b6,
                                                              double c, double* m_law) {
  static_assert(W == 2 || W == 4, "rows are vectors of 4 + 2 or 2 + 2 + 2 doubles");
  MandelRow<W, 0>(a6[0], b6, c, m_law);
  MandelRow<W, 1>(a6[1], b6, c, m_law);
  MandelRow<W, 2>(a6[2], b6, c, m_law);
  MandelRow<W, 3>(a6[3], b6, c, m_law);
  MandelRow<W, 4>(a6[4], b6, c, m_law);
  MandelRow<W, 5>(a6[5], b6, c, m_law);
}
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif

// ---- blocked kernels -------------------------------------------------------------------

inline constexpr std::size_t kBlock = 32;

// Structure of arrays over one block of up to N points (no initialisers: filled by
// block_invariants). N = 1 is the single-point path (evaluate_point).
template <std::size_t N>
struct BlockStateN {
  double n[6][N];      // unit-J2 deviator of sym(D), components xx yy zz xy xz yz
  double e[N];         // eps_S = sqrt(J2(d))
  double x[N];         // sin 3 theta_D (clamped)
  double j3n[N];       // J3(n)
  double inertial[N];  // inertial number (capped)
  double p[N];
  double env_i[N], env_x[N];             // (I, x) for the rate law: (0, 0) if not generic
  double mu[N], i_dmu_di[N], dmu_dx[N];  // filled by the rate law
  // Flags as doubles (1 or 0): one mask width with the arithmetic, so that the compiler
  // vectorises the loops that read and write them.
  double capped[N];   // I was capped at max_inertial_number
  double generic[N];  // finite, P > 0, scalable, anisotropic
  double done[N];     // block_finish wrote the outputs of this point
};
using BlockState = BlockStateN<kBlock>;

// One point through the same arithmetic as the blocked kernels (the same bits), as one
// straight-line function: what TensorialLaw::Evaluate() runs (a block of one pays for the
// stage-to-stage round trips through memory and for the vector loops' set-up).
// The state is a local of the function (so that the compiler keeps it in registers); what
// the caller needs of it comes back in *out.
struct PointSummary {
  double e, inertial, x, mu;
  bool done;
};
// C (81), CM (36, Mandel) and dTdP may be null.
void EvaluatePoint(const RheologyModel& rh, const TensorialOptions& o, const double* rate,
                   double pressure, double* t, double* c, double* cm, double* dt_dp,
                   PointSummary* out);

// Needs m <= kBlock; no preconditions on the inputs (any bits).
void BlockInvariants(KernelIsa isa, const TensorialOptions& o, std::size_t m, const double* rate,
                     const double* pressure, BlockState* st);

// Separable rate laws of kind dp, mn, ld or ww (not mc) at I >= 0 and x in [-1, 1]. mu,
// i_dmu_di (I dmu/dI) and dmu_dx always; dmu_dm (dmu/dmu_TXC at fixed x, dp/mn/ld only) if
// non-null. partials false: mu only (the same bits), the partials written as 0 (the work for
// them skipped: a stress-only call). Any n (looped in blocks of kBlock).
void SeparableEnvelope(KernelIsa isa, const RheologyModel& rh, std::size_t n,
                       const double* inertial, const double* x, double* mu, double* i_dmu_di,
                       double* dmu_dx, double* dmu_dm, bool partials = true);
// Whether separable_envelope handles this model.
inline bool HasSeparableEnvelope(const RheologyModel& rh) {
  return rh.Form() == RateLawForm::kSeparable && rh.GetEnvelopeKind() != EnvelopeKind::kMc;
}

// Identity Lode map only. C (81 per point), CM (36, Mandel) and dTdP may be null. Writes the
// outputs of points with generic != 0 whose result is finite and sets done; leaves the others
// untouched (done = 0).
void BlockFinish(KernelIsa isa, const TensorialOptions& o, std::size_t m, BlockState* st, double* t,
                 double* c, double* cm, double* dt_dp);

// dst[0, n) = src[0, n) with non-temporal stores where dst is aligned to the vector width
// (ordinary stores at the unaligned ends). The caller issues StreamFence() before the data
// is handed over.
void StreamCopy(KernelIsa isa, double* dst, const double* src, std::size_t n);
void StreamFence();

}  // namespace lode::constitutive::detail
