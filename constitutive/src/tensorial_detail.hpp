#pragma once
// Internal to lode::constitutive: the per-point helpers shared by the scalar path
// (tensorial.cpp) and the blocked kernels (block_kernels.cpp), and the blocked kernels'
// interface. Everything here is inline or declared; nothing is exported.
//
// Blocked kernels (one call per block of up to kBlock points, dispatched on KernelIsa):
//   block_invariants  rate and pressure -> BlockState (unit deviator n, eps_S, x, J3(n), I,
//                     generic flag; the scalar prepare_point's arithmetic for generic points)
//   separable_envelope  mu, I dmu/dI, dmu/dx (and dmu/dM) of the separable DP/MN/LD/WW rate
//                     laws at (I, x) (RheologyModel::evaluate_n uses it too)
//   block_finish      stress, dT/dP and tangent of the generic points whose result is finite
//                     (the scalar finish_point's arithmetic); sets BlockState::done.
// A point with done == 0 is left to the scalar path (evaluate_core), which handles every
// non-generic case (bad input, isotropic rate, mapped Lode angle, overflow).

#include <cmath>
#include <cstddef>
#include <cstdint>

#include "lode/constitutive/kernel_isa.hpp"
#include "lode/constitutive/rate_law.hpp"
#include "lode/constitutive/tensorial.hpp"

namespace lode::constitutive::detail {

// s (6 components xx yy zz xy xz yz) <- dev(s); returns J2 = s:s/2 of the deviator.
inline double DeviatorAndJ2(double s[6]) {
  const double t3 = (s[0] + s[1] + s[2]) / 3.0;
  s[0] -= t3;
  s[1] -= t3;
  s[2] -= t3;
  return 0.5 * (s[0] * s[0] + s[1] * s[1] + s[2] * s[2]) + s[3] * s[3] + s[4] * s[4] + s[5] * s[5];
}

// The vector g of the tangent C = P f [ n (x) g + mu I_dev ] (n: unit deviatoric direction of D,
// 6 components xx yy zz xy xz yz):
//   g = (nu/2 + mu e f'/(2 f)) n + (3 sqrt3/2) mu_x q,  q = dev(n^2) - (3/2) det(n) n
// (e dx/dD, note §4 with J2(n) = 1). A non-finite dmu/dx (MC corner, WW Psi = 1/2 at TXC) is a
// subgradient: the Lode term is dropped.
inline void TangentDirection(const double n[6], double nu, double mu, double eff, double dmu_dx,
                             double j3n, double g[6]) {
  const double cn = 0.5 * nu + 0.5 * mu * eff;
  for (int k = 0; k < 6; ++k) g[k] = cn * n[k];
  if (!(std::isfinite(dmu_dx) && dmu_dx != 0.0)) return;
  double n2[6];  // n^2 (symmetric), then its deviator
  n2[0] = n[0] * n[0] + n[3] * n[3] + n[4] * n[4];
  n2[1] = n[3] * n[3] + n[1] * n[1] + n[5] * n[5];
  n2[2] = n[4] * n[4] + n[5] * n[5] + n[2] * n[2];
  n2[3] = n[0] * n[3] + n[3] * n[1] + n[4] * n[5];
  n2[4] = n[0] * n[4] + n[3] * n[5] + n[4] * n[2];
  n2[5] = n[3] * n[4] + n[1] * n[5] + n[5] * n[2];
  const double t3 = (n2[0] + n2[1] + n2[2]) / 3.0;
  const double cq = 1.5 * kSqrt3 * dmu_dx;
  for (int k = 0; k < 6; ++k) {
    const double q = (k < 3 ? n2[k] - t3 : n2[k]) - 1.5 * j3n * n[k];
    g[k] += cq * q;
  }
}

// Regularisation factor f(e) (sigma = mu P f(e) d) and e f'(e)/f(e).
inline void regularisation_factor(const TensorialOptions& o, double e, double* f,
                                  double* ef_over_f) {
  const double er = o.reference_rate;
  switch (o.regularisation) {
    case Regularisation::none:
      *f = 1.0 / e;
      *ef_over_f = -1.0;
      return;
    case Regularisation::sqrt_sum: {
      // sqrt(e^2 + er^2) without overflow for huge rates (hypot is slow)
      const double h = (e < 1e150 && er < 1e150) ? std::sqrt(e * e + er * er) : std::hypot(e, er);
      *f = 1.0 / h;
      *ef_over_f = -(e / h) * (e / h);
      return;
    }
    case Regularisation::papanastasiou: {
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


// Symmetric tensors as 6 components (00, 11, 22, 01, 02, 12); kIdx maps (i, j) to them.
constexpr int kIdx[3][3] = {{0, 3, 4}, {3, 1, 5}, {4, 5, 2}};

inline void write_sym(const double* s6, double diag_shift, double scale, double* out9) {
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j)
      out9[3 * i + j] = scale * s6[kIdx[i][j]] + (i == j ? diag_shift : 0.0);
  }
}

// Pairs of doubles (GCC/Clang vector extension: one SSE2 register on x86-64, plain scalar
// code elsewhere); the 81 tangent entries are the bulk of the per-point stores. V2u is the
// same vector with 8-byte alignment and may_alias, for unaligned stores into the row-major
// double output (as GCC's own _mm_storeu_pd does).
using V2 = double __attribute__((vector_size(16)));
using V2u = double __attribute__((vector_size(16), aligned(8), may_alias));

// Entries 2Q, 2Q+1 of one row of C = a (x) b + c I_dev: a b_kl, then + h at kl = ij and at
// kl = ji, then - t at k = l when i = j (h = c/2, t = c/3), in this order (the order of the
// reference scalar loop, so the bits do not depend on the vectorisation).
template <int I, int J, int Q>
inline V2 tangent_pair(double a, V2 b, double h, double t) {
  constexpr int p1 = 3 * I + J, p2 = 3 * J + I;
  V2 r = a * b;
  if constexpr (p1 / 2 == Q) r += V2{p1 == 2 * Q ? h : 0.0, p1 == 2 * Q ? 0.0 : h};
  if constexpr (p2 / 2 == Q) r += V2{p2 == 2 * Q ? h : 0.0, p2 == 2 * Q ? 0.0 : h};
  if constexpr (I == J && (Q == 0 || Q == 2)) r -= V2{t, 0.0};  // entries 0 and 4 (k = l)
  return r;
}

// One row pair of C (rows 3i+j and 3j+i are equal by the minor symmetry, so each of the 6
// distinct rows is computed once and stored once or twice).
template <int I, int J>
inline void tangent_row(double a, const V2* b2, double b8, double h, double t, double* Cp) {
  const V2 r0 = tangent_pair<I, J, 0>(a, b2[0], h, t);
  const V2 r1 = tangent_pair<I, J, 1>(a, b2[1], h, t);
  const V2 r2 = tangent_pair<I, J, 2>(a, b2[2], h, t);
  const V2 r3 = tangent_pair<I, J, 3>(a, b2[3], h, t);
  double r8 = a * b8;
  if constexpr (I == 2 && J == 2) r8 += h;
  if constexpr (I == 2 && J == 2) r8 += h;
  if constexpr (I == J) r8 -= t;
  double* row = Cp + 9 * (3 * I + J);
  *reinterpret_cast<V2u*>(row) = r0;
  *reinterpret_cast<V2u*>(row + 2) = r1;
  *reinterpret_cast<V2u*>(row + 4) = r2;
  *reinterpret_cast<V2u*>(row + 6) = r3;
  row[8] = r8;
  if constexpr (I != J) {
    double* row2 = Cp + 9 * (3 * J + I);
    *reinterpret_cast<V2u*>(row2) = r0;
    *reinterpret_cast<V2u*>(row2 + 2) = r1;
    *reinterpret_cast<V2u*>(row2 + 4) = r2;
    *reinterpret_cast<V2u*>(row2 + 6) = r3;
    row2[8] = r8;
  }
}

// C = a (x) b + c I_dev for symmetric a, b given as 6 components (9x9 row-major, see header).
inline void write_tangent(const double* a6, const double* b6, double c, double* Cp) {
  const V2 b2[4] = {{b6[0], b6[3]}, {b6[4], b6[3]}, {b6[1], b6[5]}, {b6[4], b6[5]}};
  const double b8 = b6[2];
  const double h = 0.5 * c, t = c / 3.0;
  tangent_row<0, 0>(a6[0], b2, b8, h, t, Cp);
  tangent_row<1, 1>(a6[1], b2, b8, h, t, Cp);
  tangent_row<2, 2>(a6[2], b2, b8, h, t, Cp);
  tangent_row<0, 1>(a6[3], b2, b8, h, t, Cp);
  tangent_row<0, 2>(a6[4], b2, b8, h, t, Cp);
  tangent_row<1, 2>(a6[5], b2, b8, h, t, Cp);
}

// ---- blocked kernels -------------------------------------------------------------------

inline constexpr std::size_t kBlock = 32;

// Structure of arrays over one block (no initialisers: filled by block_invariants).
struct BlockState {
  double n[6][kBlock];  // unit-J2 deviator of sym(D), components xx yy zz xy xz yz
  double e[kBlock];     // eps_S = sqrt(J2(d))
  double x[kBlock];     // sin 3 theta_D (clamped)
  double j3n[kBlock];   // J3(n)
  double I[kBlock];     // inertial number (capped)
  double P[kBlock];
  double env_I[kBlock], env_x[kBlock];  // (I, x) for the rate law: (0, 0) if not generic
  double mu[kBlock], i_dmu_di[kBlock], dmu_dx[kBlock];  // filled by the rate law
  // Flags as doubles (1 or 0): one mask width with the arithmetic, so that the compiler
  // vectorises the loops that read and write them.
  double capped[kBlock];   // I was capped at max_inertial_number
  double generic[kBlock];  // finite, P > 0, scalable, anisotropic
  double done[kBlock];     // block_finish wrote the outputs of this point
};

// Needs m <= kBlock; no preconditions on the inputs (any bits).
void block_invariants(KernelIsa isa, const TensorialOptions& o, std::size_t m,
                      const double* rate, const double* pressure, BlockState* st);

// Separable rate laws of kind dp, mn, ld or ww (not mc) at I >= 0 and x in [-1, 1]. mu,
// i_dmu_di (I dmu/dI) and dmu_dx always; dmu_dm (dmu/dmu_TXC at fixed x, dp/mn/ld only) if
// non-null. Any n (looped in blocks of kBlock).
void separable_envelope(KernelIsa isa, const RheologyModel& rh, std::size_t n, const double* I,
                        const double* x, double* mu, double* i_dmu_di, double* dmu_dx,
                        double* dmu_dm);
// Whether separable_envelope handles this model.
inline bool has_separable_envelope(const RheologyModel& rh) {
  return rh.form() == RateLawForm::separable && rh.envelope_kind() != EnvelopeKind::mc;
}

// Identity Lode map only. C and dTdP may be null. Writes the outputs of points with
// generic != 0 whose result is finite and sets done; leaves the others untouched (done = 0).
void block_finish(KernelIsa isa, const TensorialOptions& o, std::size_t m, BlockState* st,
                  double* T, double* C, double* dTdP);

}  // namespace lode::constitutive::detail
