// Blocked, vectorised kernels of the tensorial law and the separable rate laws (interface and
// contract: tensorial_detail.hpp; instruction sets: kernel_isa.hpp).
//
// Each kernel is one always-inline body written as loops over the points of a block whose
// iterations are independent and branch-free (selects instead of branches), so that the
// compiler vectorises them across points. The body is compiled into one function per
// instruction set (the build's default target, and on x86-64 with GCC/Clang also AVX2 and
// AVX-512 through the target attribute) and the caller picks one at run time. Helpers that
// the compiler does not inline are called as ordinary default-target code, so no wider
// instruction can leak into code that runs on an older CPU.
//
// This file is compiled with -ffp-contract=off (no FMA contraction: the same bits on every
// instruction set and as the scalar code), -fno-math-errno (sqrt becomes one instruction) and
// -fno-trapping-math (lets the compiler if-convert); see constitutive/CMakeLists.txt.
#include <algorithm>
#include <cmath>
#include <limits>

#include "lode/constitutive/envelope_kernels.hpp"
#include "tensorial_detail.hpp"

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define LODE_X86_KERNELS 1
#define LODE_TARGET_AVX2 __attribute__((target("avx2")))
#define LODE_TARGET_AVX512 __attribute__((target("avx512f,avx512vl,avx512dq,prefer-vector-width=512")))
#endif
#if defined(__GNUC__) || defined(__clang__)
#define LODE_ALWAYS_INLINE inline __attribute__((always_inline))
#define LODE_RESTRICT __restrict__
#else
#define LODE_ALWAYS_INLINE inline
#define LODE_RESTRICT
#endif

namespace lode::constitutive::detail {

namespace {

namespace k = kernels;
constexpr double kMaxFinite = std::numeric_limits<double>::max();

// Conditions as 1.0/0.0, combined by multiplication: the vectoriser then keeps every mask at
// the width of a double (GCC 12 does not vectorise loops that materialise a bool).
LODE_ALWAYS_INLINE double flag(bool c) {
  return c ? 1.0 : 0.0;
}

// ---- invariants and I (the scalar prepare_point's arithmetic, as in evaluate_block) -----

LODE_ALWAYS_INLINE void invariants_body(const TensorialOptions& o, std::size_t m,
                                        const double* LODE_RESTRICT rate,
                                        const double* LODE_RESTRICT pres,
                                        BlockState* LODE_RESTRICT st) {
  const double dg = o.grain_diameter, rho = o.grain_density, imax = o.max_inertial_number;
  // sym(D) as 6 components per point, transposed to one array per component (the compiler
  // does not vectorise stride-9 loads).
  double sd[6][kBlock];
  for (std::size_t j = 0; j < m; ++j) {
    const double* D = rate + 9 * j;
    sd[0][j] = D[0];
    sd[1][j] = D[4];
    sd[2][j] = D[8];
    sd[3][j] = 0.5 * (D[1] + D[3]);
    sd[4][j] = 0.5 * (D[2] + D[6]);
    sd[5][j] = 0.5 * (D[5] + D[7]);
  }
  for (std::size_t j = 0; j < m; ++j) {
    const double pj = pres[j];
    // No separate finiteness test of D: an Inf or NaN entry makes j2n NaN (Inf * 1/Inf or
    // NaN in some s[k]; every entry of D reaches one), so the point fails `anisotropic`.
    double s[6] = {sd[0][j], sd[1][j], sd[2][j], sd[3][j], sd[4][j], sd[5][j]};
    double mx = 0.0;
    for (int q = 0; q < 6; ++q) mx = std::max(mx, std::abs(s[q]));
    const double im = 1.0 / (mx > 1e-290 ? mx : 1.0);
    for (int q = 0; q < 6; ++q) s[q] *= im;
    const double j2n = DeviatorAndJ2(s);
    const double rn = std::sqrt(j2n);
    const double rr = rn > kIsotropicTolerance ? rn : 1.0;
    const double jj = rn > kIsotropicTolerance ? j2n : 1.0;
    const double det = s[0] * (s[1] * s[2] - s[5] * s[5]) - s[3] * (s[3] * s[2] - s[5] * s[4]) +
                       s[4] * (s[3] * s[5] - s[1] * s[4]);
    const double gen =
        flag(pj > 0.0) * flag(pj <= kMaxFinite) * flag(mx > 1e-290) * flag(rn > kIsotropicTolerance);
    const double e = mx * rn;
    const double j3n = det / (jj * rr);
    const double x = std::clamp(1.5 * kSqrt3 * j3n, -1.0, 1.0);
    const double irn = 1.0 / rr;
    for (int q = 0; q < 6; ++q) st->n[q][j] = s[q] * irn;
    const double Iraw = e * dg * std::sqrt(rho / (gen != 0.0 ? pj : 1.0));
    const double Ij = Iraw <= imax ? Iraw : imax;  // documented cut-off (P -> 0); NaN too
    st->e[j] = e;
    st->x[j] = x;
    st->j3n[j] = j3n;
    st->I[j] = Ij;
    st->P[j] = pj;
    st->env_I[j] = gen != 0.0 ? Ij : 0.0;
    st->env_x[j] = gen != 0.0 ? x : 0.0;
    st->capped[j] = Iraw <= imax ? 0.0 : 1.0;
    st->generic[j] = gen;
  }
}

// ---- separable rate laws ---------------------------------------------------------------

// M = mu_c + A I^alpha and nu = I dM/dI = alpha A I^alpha at I >= 0.
LODE_ALWAYS_INLINE void power_body(const PowerLaw& l, std::size_t m,
                                   const double* LODE_RESTRICT I, double* LODE_RESTRICT M,
                                   double* LODE_RESTRICT nu) {
  const double mc = l.mu_c, A = l.A, alpha = l.alpha;
  if (A == 0.0) {
    for (std::size_t i = 0; i < m; ++i) {
      M[i] = mc;
      nu[i] = 0.0;
    }
  } else if (alpha == 0.5) {  // I^(1/2) exactly (correctly rounded) and 5x cheaper than pow
    for (std::size_t i = 0; i < m; ++i) {
      const double t = A * std::sqrt(I[i]);  // I = 0 gives t = 0: M = mu_c, nu = 0
      M[i] = mc + t;
      nu[i] = 0.5 * t;
    }
  } else if (alpha == 1.0) {
    for (std::size_t i = 0; i < m; ++i) {
      const double t = A * I[i];
      M[i] = mc + t;
      nu[i] = t;
    }
  } else {
    for (std::size_t i = 0; i < m; ++i) {  // libm pow: scalar
      if (I[i] > 0.0) {
        const double t = A * std::pow(I[i], alpha);
        M[i] = mc + t;
        nu[i] = alpha * t;
      } else {
        M[i] = mc;
        nu[i] = 0.0;
      }
    }
  }
}

// DP, MN, LD: mu = envelope(s(M), x), with s = 3 M / (2 sqrt3 + M) capped at kMaxSinPhi.
// MN/LD: mu = K(s)/c, c = cos(acos(beta(s) x)/3) (closed-form partials, checked against FD in
// the tests):
//   dmu/ds = K'/c - K beta' x / (3 c^2 (4c^2 - 1)),  dmu/dx = -(beta mu/3) / (c (4c^2 - 1)).
template <EnvelopeKind Kind>
LODE_ALWAYS_INLINE void phi_envelope_body(std::size_t m, const double* LODE_RESTRICT x,
                                          const double* LODE_RESTRICT M,
                                          const double* LODE_RESTRICT nuM,
                                          double* LODE_RESTRICT mu,
                                          double* LODE_RESTRICT i_dmu_di,
                                          double* LODE_RESTRICT dmu_dx,
                                          double* LODE_RESTRICT dmu_dm) {
  for (std::size_t i = 0; i < m; ++i) {
    const double Mi = M[i];
    const double s_raw = k::sin_phi_from_mu_txc(Mi);
    const double ds_raw = 6.0 * kSqrt3 / ((2.0 * kSqrt3 + Mi) * (2.0 * kSqrt3 + Mi));
    const bool cap = s_raw > kMaxSinPhi;
    const double si = cap ? kMaxSinPhi : s_raw;
    const double ds_dM = cap ? 0.0 : ds_raw;
    double K, dK, beta, dbeta;
    if constexpr (Kind == EnvelopeKind::mn) {
      const double q = 3.0 + si * si;
      const double rq = std::sqrt(q);
      const double q15 = q * rq;
      K = kSqrt3 * si / rq;
      dK = 3.0 * kSqrt3 / q15;
      beta = si * (9.0 - si * si) / q15;
      dbeta = 27.0 * (1.0 - si * si) / (q15 * q);
    } else {  // ld
      const double r = std::sqrt(9.0 - 7.0 * si);
      const double q = 3.0 - si;
      const double q15 = q * std::sqrt(q);
      beta = 2.0 * si * r / q15;
      dbeta = 2.0 * r / q15 + 2.0 * si * (-3.5 / (r * q15) + 1.5 * r / (q15 * q));
      K = 0.5 * kSqrt3 * beta;
      dK = 0.5 * kSqrt3 * dbeta;
    }
    const double xi = x[i];
    const double c = k::cos_third_acos(beta * xi);
    const double w = c * (4.0 * c * c - 1.0);
    const double ev_mu = K / c;
    const double ev_dx = -(beta * ev_mu / 3.0) / w;
    const double ev_ds = dK / c - K * dbeta * xi / (3.0 * c * w);
    const double dM = ev_ds * ds_dM;
    mu[i] = ev_mu;
    i_dmu_di[i] = dM * nuM[i];
    dmu_dx[i] = ev_dx;
    dmu_dm[i] = dM;
  }
}

// WW (Fossum-Brannon ratio form, note §3.6): Psi(I) = mu_TXE/mu_TXC clamped to [1/2, 1], so
// only the ratio form of Gamma is needed; Gamma carries its I derivative (I dGamma/dI) along.
// dmu/dx: closed-form limits within kWwEndBand of the meridians (-infinity at TXC for
// Psi = 1/2: a subgradient for the tangent).
LODE_ALWAYS_INLINE void ww_envelope_body(std::size_t m, const double* LODE_RESTRICT x,
                                         const double* LODE_RESTRICT Mc,
                                         const double* LODE_RESTRICT nc,
                                         const double* LODE_RESTRICT Me,
                                         const double* LODE_RESTRICT ne,
                                         double* LODE_RESTRICT mu,
                                         double* LODE_RESTRICT i_dmu_di,
                                         double* LODE_RESTRICT dmu_dx) {
  for (std::size_t i = 0; i < m; ++i) {
    const double mc = Mc[i], xi = x[i];
    const double c = k::ww_c_from_x(xi);
    const double psi_raw = Me[i] / mc;
    const double npsi_raw = (ne[i] * mc - Me[i] * nc[i]) / (mc * mc);
    const bool clamped = psi_raw <= 0.5 || psi_raw >= 1.0;
    const double p = clamped ? std::clamp(psi_raw, 0.5, 1.0) : psi_raw;
    const double pd = clamped ? 0.0 : npsi_raw;
    // Gamma = (4c^2 A1 + A2^2) / (2c A1 + A2 sqrt(R)), R = 4c^2 A1 + A3 (value, derivative).
    const double a1 = 1.0 - p * p, a1d = -(pd * p + p * pd);
    const double a2 = 2.0 * p - 1.0, a2d = 2.0 * pd;
    const double a3 = 5.0 * p * p - 4.0 * p, a3d = 5.0 * pd * p + 5.0 * p * pd - 4.0 * pd;
    const double c4 = 4.0 * c * c, c2 = 2.0 * c;
    const double r = c4 * a1 + a3, rd = c4 * a1d + a3d;
    const bool rpos = r > 0.0;
    const double sr = rpos ? std::sqrt(rpos ? r : 1.0) : 0.0;
    const double srd = (rpos && rd != 0.0) ? rd / (2.0 * (rpos ? sr : 1.0)) : 0.0;
    const double num = c4 * a1 + a2 * a2, numd = c4 * a1d + (a2d * a2 + a2 * a2d);
    const double den = c2 * a1 + a2 * sr, dend = c2 * a1d + (a2d * sr + a2 * srd);
    const double g = num / den, gd = (numd - g * dend) / den;
    const double mv = mc / g;
    mu[i] = mv;
    i_dmu_di[i] = (nc[i] - mv * gd) / g;
    // dGamma/dc (kernels::ww_dgamma_dc, same expressions).
    const double a2_dsr = sr > 0.0 ? 4.0 * c * a1 * a2 / (sr > 0.0 ? sr : 1.0) : 0.0;
    const double dgdc = ((8.0 * c) * a1 * den - num * (2.0 * a1 + a2_dsr)) / (den * den);
    const double inner = -(mc / (g * g)) * dgdc / (3.0 * (4.0 * c * c - 1.0));
    const double txe = k::ww_dmu_dx_txe(mc, p);
    const double txc = k::ww_dmu_dx_txc(mc, p);
    dmu_dx[i] = 1.0 - xi < k::kWwEndBand ? txe : (1.0 + xi < k::kWwEndBand ? txc : inner);
  }
}

LODE_ALWAYS_INLINE void separable_body(const RheologyModel& rh, std::size_t n,
                                       const double* LODE_RESTRICT I_all,
                                       const double* LODE_RESTRICT x_all,
                                       double* LODE_RESTRICT mu_all,
                                       double* LODE_RESTRICT nu_all,
                                       double* LODE_RESTRICT dx_all,
                                       double* LODE_RESTRICT dm_all) {
  const EnvelopeKind kind = rh.envelope_kind();
  for (std::size_t b = 0; b < n; b += kBlock) {
    const std::size_t m = std::min(kBlock, n - b);
    const double* I = I_all + b;
    const double* x = x_all + b;
    double M[kBlock], nuM[kBlock], dm_local[kBlock];
    double* dm = dm_all ? dm_all + b : dm_local;
    power_body(rh.txc_law(), m, I, M, nuM);
    switch (kind) {
      case EnvelopeKind::dp:
        for (std::size_t i = 0; i < m; ++i) {
          mu_all[b + i] = M[i];
          nu_all[b + i] = nuM[i];
          dx_all[b + i] = 0.0;
          dm[i] = 1.0;
        }
        break;
      case EnvelopeKind::mn:
        phi_envelope_body<EnvelopeKind::mn>(m, x, M, nuM, mu_all + b, nu_all + b, dx_all + b, dm);
        break;
      case EnvelopeKind::ld:
        phi_envelope_body<EnvelopeKind::ld>(m, x, M, nuM, mu_all + b, nu_all + b, dx_all + b, dm);
        break;
      case EnvelopeKind::ww: {
        double Me[kBlock], ne[kBlock];
        power_body(rh.txe_law(), m, I, Me, ne);
        ww_envelope_body(m, x, M, nuM, Me, ne, mu_all + b, nu_all + b, dx_all + b);
        break;
      }
      case EnvelopeKind::mc:
        break;  // not handled here (has_separable_envelope)
    }
  }
}

// ---- stress and tangent (the scalar finish_point's arithmetic) --------------------------

// Reg: 0 none, 1 sqrt_sum (vectorised; e >= 1e150 is left to the scalar path), 2 any, through
// regularisation_factor (scalar: papanastasiou needs expm1/exp).
template <int Reg>
LODE_ALWAYS_INLINE void finish_body(const TensorialOptions& o, std::size_t m,
                                    BlockState* LODE_RESTRICT st, double* LODE_RESTRICT T,
                                    double* LODE_RESTRICT C, double* LODE_RESTRICT dTdP) {
  const double er = o.reference_rate;
  const bool want_c = C != nullptr;
  double fr[kBlock], effr[kBlock];
  if constexpr (Reg == 2) {
    for (std::size_t j = 0; j < m; ++j) {
      if (st->generic[j] != 0.0) {
        regularisation_factor(o, st->e[j], &fr[j], &effr[j]);
      } else {
        fr[j] = effr[j] = 0.0;
      }
    }
  }
  double sm[kBlock], dtc[kBlock], pmu[kBlock], pn[6][kBlock], g[6][kBlock];
  for (std::size_t j = 0; j < m; ++j) {
    const double e = st->e[j], P = st->P[j], mu = st->mu[j];
    double f, eff;
    double fast = 1.0;
    if constexpr (Reg == 0) {
      f = 1.0 / e;
      eff = -1.0;
    } else if constexpr (Reg == 1) {
      fast = flag(e < 1e150);  // sqrt(e^2 + er^2) would overflow: hypot in the scalar path
      const double h = std::sqrt(e * e + er * er);
      f = 1.0 / h;
      eff = -(e / h) * (e / h);
    } else {
      f = fr[j];
      eff = effr[j];
    }
    const double nu = st->capped[j] != 0.0 ? 0.0 : st->i_dmu_di[j];
    const double s_mag = mu * P * (f * e);  // sqrt(J2(sigma)); f e <= 1
    double ok = st->generic[j] * fast * flag(std::isfinite(2.0 * (P + s_mag)));
    sm[j] = s_mag;
    dtc[j] = e * f * (mu - 0.5 * nu);
    // Tangent C = P f [ n (x) g + mu I_dev ] (TangentDirection, with a select for its
    // subgradient case).
    double n[6];
    for (int q = 0; q < 6; ++q) n[q] = st->n[q][j];
    const double cn = 0.5 * nu + 0.5 * mu * eff;
    const double dmx = st->dmu_dx[j];
    const double lode_term = flag(std::isfinite(dmx)) * flag(dmx != 0.0);
    double n2[6];
    n2[0] = n[0] * n[0] + n[3] * n[3] + n[4] * n[4];
    n2[1] = n[3] * n[3] + n[1] * n[1] + n[5] * n[5];
    n2[2] = n[4] * n[4] + n[5] * n[5] + n[2] * n[2];
    n2[3] = n[0] * n[3] + n[3] * n[1] + n[4] * n[5];
    n2[4] = n[0] * n[4] + n[3] * n[5] + n[4] * n[2];
    n2[5] = n[3] * n[4] + n[1] * n[5] + n[5] * n[2];
    const double t3 = (n2[0] + n2[1] + n2[2]) / 3.0;
    const double cq = 1.5 * kSqrt3 * dmx;
    const double j3n = st->j3n[j];
    const double pf = P * f;
    double gmax = 0.0;
    for (int q = 0; q < 6; ++q) {
      const double qq = (q < 3 ? n2[q] - t3 : n2[q]) - 1.5 * j3n * n[q];
      const double gq = lode_term != 0.0 ? cn * n[q] + cq * qq : cn * n[q];
      g[q][j] = gq;
      pn[q][j] = pf * n[q];
      gmax = std::max(gmax, std::abs(gq));
    }
    if (want_c) ok *= flag(std::isfinite(4.0 * pf * (gmax + mu)));
    pmu[j] = pf * mu;
    st->done[j] = ok;
  }
  for (std::size_t j = 0; j < m; ++j) {
    if (st->done[j] == 0.0) continue;
    double n[6];
    for (int q = 0; q < 6; ++q) n[q] = st->n[q][j];
    write_sym(n, -st->P[j], sm[j], T + 9 * j);
    if (dTdP) write_sym(n, -1.0, dtc[j], dTdP + 9 * j);
    if (want_c) {
      double a6[6], b6[6];
      for (int q = 0; q < 6; ++q) {
        a6[q] = pn[q][j];
        b6[q] = g[q][j];
      }
      write_tangent(a6, b6, pmu[j], C + 81 * j);
    }
  }
}

LODE_ALWAYS_INLINE void finish_dispatch_body(const TensorialOptions& o, std::size_t m,
                                             BlockState* st, double* T, double* C,
                                             double* dTdP) {
  switch (o.regularisation) {
    case Regularisation::none:
      finish_body<0>(o, m, st, T, C, dTdP);
      return;
    case Regularisation::sqrt_sum:
      if (o.reference_rate < 1e150) {
        finish_body<1>(o, m, st, T, C, dTdP);
      } else {
        finish_body<2>(o, m, st, T, C, dTdP);
      }
      return;
    case Regularisation::papanastasiou:
      finish_body<2>(o, m, st, T, C, dTdP);
      return;
  }
}

// ---- one function per instruction set ---------------------------------------------------

#define LODE_INVARIANTS_ARGS                                                               \
  (const TensorialOptions& o, std::size_t m, const double* rate, const double* pressure, \
   BlockState* st)
#define LODE_SEPARABLE_ARGS                                                                 \
  (const RheologyModel& rh, std::size_t n, const double* I, const double* x, double* mu, \
   double* nu, double* dx, double* dm)
#define LODE_FINISH_ARGS \
  (const TensorialOptions& o, std::size_t m, BlockState* st, double* T, double* C, double* dTdP)

#define LODE_DEFINE_KERNELS(suffix, attr)                                   \
  attr void invariants_##suffix LODE_INVARIANTS_ARGS {                      \
    invariants_body(o, m, rate, pressure, st);                              \
  }                                                                         \
  attr void separable_##suffix LODE_SEPARABLE_ARGS {                        \
    separable_body(rh, n, I, x, mu, nu, dx, dm);                            \
  }                                                                         \
  attr void finish_##suffix LODE_FINISH_ARGS {                              \
    finish_dispatch_body(o, m, st, T, C, dTdP);                             \
  }

LODE_DEFINE_KERNELS(baseline, )
#ifdef LODE_X86_KERNELS
LODE_DEFINE_KERNELS(avx2, LODE_TARGET_AVX2)
LODE_DEFINE_KERNELS(avx512, LODE_TARGET_AVX512)
#endif

}  // namespace

void block_invariants(KernelIsa isa, const TensorialOptions& o, std::size_t m,
                      const double* rate, const double* pressure, BlockState* st) {
#ifdef LODE_X86_KERNELS
  if (isa == KernelIsa::avx512) return invariants_avx512(o, m, rate, pressure, st);
  if (isa == KernelIsa::avx2) return invariants_avx2(o, m, rate, pressure, st);
#endif
  (void)isa;
  invariants_baseline(o, m, rate, pressure, st);
}

void separable_envelope(KernelIsa isa, const RheologyModel& rh, std::size_t n, const double* I,
                        const double* x, double* mu, double* i_dmu_di, double* dmu_dx,
                        double* dmu_dm) {
#ifdef LODE_X86_KERNELS
  if (isa == KernelIsa::avx512) return separable_avx512(rh, n, I, x, mu, i_dmu_di, dmu_dx, dmu_dm);
  if (isa == KernelIsa::avx2) return separable_avx2(rh, n, I, x, mu, i_dmu_di, dmu_dx, dmu_dm);
#endif
  (void)isa;
  separable_baseline(rh, n, I, x, mu, i_dmu_di, dmu_dx, dmu_dm);
}

void block_finish(KernelIsa isa, const TensorialOptions& o, std::size_t m, BlockState* st,
                  double* T, double* C, double* dTdP) {
#ifdef LODE_X86_KERNELS
  if (isa == KernelIsa::avx512) return finish_avx512(o, m, st, T, C, dTdP);
  if (isa == KernelIsa::avx2) return finish_avx2(o, m, st, T, C, dTdP);
#endif
  (void)isa;
  finish_baseline(o, m, st, T, C, dTdP);
}

}  // namespace lode::constitutive::detail
