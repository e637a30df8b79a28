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
// instruction set), -fno-math-errno (sqrt becomes one instruction), -fno-trapping-math (lets
// the compiler if-convert) and, with GCC, -fno-tree-loop-distribute-patterns (short copy and
// fill loops stay loops instead of memcpy/memset calls); see constitutive/CMakeLists.txt.
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>

#include "lode/constitutive/envelope_kernels.hpp"
#include "tensorial_detail.hpp"

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#include <immintrin.h>  // the streaming stores
#define LODE_X86_KERNELS 1
#define LODE_TARGET_AVX2 __attribute__((target("avx2")))
#if defined(__clang__)
#define LODE_TARGET_AVX512 __attribute__((target("avx512f,avx512vl,avx512dq")))
#else  // GCC: let the loops use 512-bit vectors
#define LODE_TARGET_AVX512 \
  __attribute__((target("avx512f,avx512vl,avx512dq,prefer-vector-width=512")))
#endif
#endif
// Scalar code where vectors lose: the baseline's stress-and-tangent stage (SSE2 has no blend,
// so each select costs three operations) and the single-point function (packing one point's
// operations into vectors lengthens its dependency chain).
#if defined(__GNUC__) && !defined(__clang__)
#define LODE_NO_VECTORIZE __attribute__((optimize("no-tree-vectorize")))
#else
#define LODE_NO_VECTORIZE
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
LODE_ALWAYS_INLINE double Flag(bool c) {
  return c ? 1.0 : 0.0;
}

// ---- invariants and I (prepare_point's formulas, tensorial.cpp) ------------------------

template <std::size_t N>
LODE_ALWAYS_INLINE void invariants_body(const TensorialOptions& o, std::size_t m,
                                        const double* LODE_RESTRICT rate,
                                        const double* LODE_RESTRICT pres,
                                        BlockStateN<N>* LODE_RESTRICT st) {
  const double dg = o.grain_diameter, rho = o.grain_density, imax = o.max_inertial_number;
  // sym(D) as 6 components per point, transposed to one array per component (the compiler
  // does not vectorise stride-9 loads).
  double sd[6][N];
  for (std::size_t j = 0; j < m; ++j) {
    const double* d = rate + 9 * j;
    sd[0][j] = d[0];
    sd[1][j] = d[4];
    sd[2][j] = d[8];
    sd[3][j] = 0.5 * (d[1] + d[3]);
    sd[4][j] = 0.5 * (d[2] + d[6]);
    sd[5][j] = 0.5 * (d[5] + d[7]);
  }
  for (std::size_t j = 0; j < m; ++j) {
    const double pj = pres[j];
    // No separate finiteness test of D: an Inf or NaN entry makes j2n NaN (Inf * 1/Inf or
    // NaN in some s[k]; every entry of D reaches one), so the point fails `anisotropic`.
    double s[6] = {sd[0][j], sd[1][j], sd[2][j], sd[3][j], sd[4][j], sd[5][j]};
    double mx = 0.0;
    for (int q = 0; q < 6; ++q) mx = std::max(mx, std::abs(s[q]));
    // Scaled by a power of two (power_of_two_scale: exact, no division) so that the largest
    // entry is in [1, 2); mx <= 1e-290 or not finite: not generic (scale 1). ms = the scaled
    // largest entry, for the isotropic criterion of invariants.hpp (sqrt(J2) <=
    // kIsotropicTolerance max|D_ij|).
    const bool scalable = mx > 1e-290 && mx <= kMaxFinite;
    double up_s, down_s;
    PowerOfTwoScale(mx, &up_s, &down_s);
    const double up = scalable ? up_s : 1.0, down = scalable ? down_s : 1.0;
    for (int q = 0; q < 6; ++q) s[q] *= down;
    const double ms = mx * down;
    const double j2n = DeviatorAndJ2(s);
    const double rn = std::sqrt(j2n);
    const bool aniso = rn > kIsotropicTolerance * ms;
    const double rr = aniso ? rn : 1.0;
    const double det = s[0] * (s[1] * s[2] - s[5] * s[5]) - s[3] * (s[3] * s[2] - s[5] * s[4]) +
                       s[4] * (s[3] * s[5] - s[1] * s[4]);
    const double gen = Flag(pj > 0.0) * Flag(pj <= kMaxFinite) * Flag(mx > 1e-290) * Flag(aniso);
    const double e = up * rn;
    const double irn = 1.0 / rr;
    const double j3n = det * (irn * irn * irn);  // det / J2^(3/2)
    const double x = std::clamp(1.5 * kSqrt3 * j3n, -1.0, 1.0);
    for (int q = 0; q < 6; ++q) st->n[q][j] = s[q] * irn;
    // sqrt(rho/P) from P alone (not from `gen`, which waits for sqrt(J2)): off the critical path
    const double inertial_raw = e * dg * std::sqrt(rho / (pj > 0.0 && pj <= kMaxFinite ? pj : 1.0));
    const double inertial_j =
        inertial_raw <= imax ? inertial_raw : imax;  // documented cut-off (P -> 0); NaN too
    st->e[j] = e;
    st->x[j] = x;
    st->j3n[j] = j3n;
    st->inertial[j] = inertial_j;
    st->p[j] = pj;
    st->env_i[j] = gen != 0.0 ? inertial_j : 0.0;
    st->env_x[j] = gen != 0.0 ? x : 0.0;
    st->capped[j] = inertial_raw <= imax ? 0.0 : 1.0;
    st->generic[j] = gen;
  }
}

// ---- separable rate laws ---------------------------------------------------------------

// x^a for x >= 0 and a > 0 as exp(a log x) (the form of kernels::PowerLawMu), in operations
// that vectorise: libm's pow is a scalar call of ~20 ns per point. log: x = 2^k m with m in
// [sqrt(1/2), sqrt2), log m = 2 atanh(s), s = (m - 1)/(m + 1), |s| <= 0.172, by its series to
// s^23; exp: y = n ln2 + r, |r| <= ln2/2 (Cody-Waite split of ln2), e^r by its Taylor series to
// r^13 (both series by Estrin's scheme), times 2^n built in the exponent bits. Relative error
// about 3 ulp of log x, i.e. ~a |log x| 1e-16 in x^a (the same as exp(a * std::log(x)) in
// double). Results below 2^-1021 are flushed to 0 (an inertial-number term of 1e-307 is
// nothing); x = +inf or a result above DBL_MAX give +inf.
LODE_ALWAYS_INLINE double LogPositive(double x) {  // x > 0, finite
  constexpr double kSqrt2 = 1.4142135623730951;
  const bool tiny = x < 0x1p-1022;  // subnormal: scale into the normal range first
  const double xs = tiny ? x * 0x1p64 : x;
  const std::uint64_t b = std::bit_cast<std::uint64_t>(xs);
  // exponent field as a double, exactly: 2^52 + e has e in its low mantissa bits
  const double e = std::bit_cast<double>((b >> 52) | 0x4330000000000000ull) - 0x1p52;
  double m = std::bit_cast<double>((b & 0x000FFFFFFFFFFFFFull) | 0x3FF0000000000000ull);
  const bool big = m > kSqrt2;
  m = big ? 0.5 * m : m;
  const double k = e - (tiny ? 1087.0 : 1023.0) + (big ? 1.0 : 0.0);
  const double f = m - 1.0;  // exact (Sterbenz)
  const double s = f / (2.0 + f);
  const double z = s * s;
  // 2 atanh(s) / (2 s) - 1 = z sum_{j=1..11} z^(j-1) / (2j + 1), the sum by Estrin's scheme
  // (pairs, then pairs of pairs: a dependency chain of depth ~6 instead of Horner's 11, for the
  // single-point API, which is latency-bound)
  const double z2 = z * z, z4 = z2 * z2, z8 = z4 * z4;
  const double e0 = 1.0 / 3.0 + (1.0 / 5.0) * z, e1 = 1.0 / 7.0 + (1.0 / 9.0) * z;
  const double e2 = 1.0 / 11.0 + (1.0 / 13.0) * z, e3 = 1.0 / 15.0 + (1.0 / 17.0) * z;
  const double e4 = 1.0 / 19.0 + (1.0 / 21.0) * z, e5 = 1.0 / 23.0;
  const double f0 = e0 + e1 * z2, f1 = e2 + e3 * z2, f2 = e4 + e5 * z2;
  const double p = (f0 + f1 * z4) + f2 * z8;
  const double log_m = 2.0 * s + 2.0 * s * (z * p);
  const double ln2_hi = 0x1.62e42fee00000p-1, ln2_lo = 0x1.a39ef35793c76p-33;
  return k * ln2_hi + (k * ln2_lo + log_m);
}

LODE_ALWAYS_INLINE double ExpBounded(double y) {  // e^y; 0 below 2^-1021, +inf above DBL_MAX
  const double yc = y < -708.0 ? -708.0 : (y > 709.0 ? 709.0 : y);
  const double shifter = 0x1.8p52;  // adding it rounds to an integer in the low bits
  const double t = yc * 1.4426950408889634 + shifter;
  const double n = t - shifter;
  const double ln2_hi = 0x1.62e42fee00000p-1, ln2_lo = 0x1.a39ef35793c76p-33;
  const double r = (yc - n * ln2_hi) - n * ln2_lo;  // n ln2_hi exact: ln2_hi has 32 bits
  // sum_{k=0..13} r^k / k! by Estrin's scheme (see log_positive)
  const double r2 = r * r, r4 = r2 * r2, r8 = r4 * r4;
  const double c0 = 1.0 + r, c1 = 0.5 + (1.0 / 6.0) * r;
  const double c2 = 1.0 / 24.0 + (1.0 / 120.0) * r, c3 = 1.0 / 720.0 + (1.0 / 5040.0) * r;
  const double c4 = 1.0 / 40320.0 + (1.0 / 362880.0) * r;
  const double c5 = 1.0 / 3628800.0 + (1.0 / 39916800.0) * r;
  const double c6 = 1.0 / 479001600.0 + (1.0 / 6227020800.0) * r;
  const double d0 = c0 + c1 * r2, d1 = c2 + c3 * r2, d2 = c4 + c5 * r2, d3 = c6;
  const double p = (d0 + d1 * r4) + (d2 + d3 * r4) * r8;
  // 2^n: (n + 1023) << 52, with n read off the low bits of t (n in [-1022, 1023])
  const std::uint64_t tb = std::bit_cast<std::uint64_t>(t);
  const double scale = std::bit_cast<double>((tb - 0x4338000000000000ull + 1023ull) << 52);
  const double v = p * scale;
  return y < -708.0 ? 0.0 : (y > 709.0 ? std::numeric_limits<double>::infinity() : v);
}

LODE_ALWAYS_INLINE double PowPositive(double x, double a) {  // x >= 0, a > 0
  const double inf = std::numeric_limits<double>::infinity();
  const double v = ExpBounded(a * LogPositive(x > 0.0 && x < inf ? x : 1.0));
  return x > 0.0 ? (x < inf ? v : inf) : 0.0;
}

// M = mu_c + A I^alpha and nu = I dM/dI = alpha A I^alpha at I >= 0.
LODE_ALWAYS_INLINE void PowerBody(const PowerLaw& l, std::size_t m,
                                  const double* LODE_RESTRICT inertial, double* LODE_RESTRICT m_law,
                                  double* LODE_RESTRICT nu) {
  const double mc = l.mu_c, a = l.a, alpha = l.alpha;
  if (a == 0.0) {
    for (std::size_t i = 0; i < m; ++i) {
      m_law[i] = mc;
      nu[i] = 0.0;
    }
  } else if (alpha == 0.5) {  // I^(1/2) exactly (correctly rounded) and 5x cheaper than pow
    for (std::size_t i = 0; i < m; ++i) {
      const double t = a * std::sqrt(inertial[i]);  // I = 0 gives t = 0: M = mu_c, nu = 0
      m_law[i] = mc + t;
      nu[i] = 0.5 * t;
    }
  } else if (alpha == 1.0) {
    for (std::size_t i = 0; i < m; ++i) {
      const double t = a * inertial[i];
      m_law[i] = mc + t;
      nu[i] = t;
    }
  } else {
    for (std::size_t i = 0; i < m; ++i) {
      const double t = a * PowPositive(inertial[i], alpha);  // I = 0 gives t = 0
      m_law[i] = mc + t;
      nu[i] = alpha * t;
    }
  }
}

// The bounded law of Jop et al. (2006): M = mu_1 + (mu_2 - mu_1) t, t = I / (I + I_0), and
// nu = I dM/dI = (mu_2 - mu_1) t I_0 / (I + I_0), one division per point (branch-free, the
// operations of JopLaw::mu / I_dmu_dI in the same order, so the same bits).
LODE_ALWAYS_INLINE void JopBody(const JopLaw& l, std::size_t m,
                                const double* LODE_RESTRICT inertial, double* LODE_RESTRICT m_law,
                                double* LODE_RESTRICT nu) {
  const double m1 = l.mu_1, dm = l.mu_2 - l.mu_1, i0 = l.i_0;
  for (std::size_t i = 0; i < m; ++i) {
    const double s = inertial[i] + i0;
    const double t = inertial[i] / s;  // I = 0: t = 0, M = mu_1, nu = 0
    m_law[i] = m1 + dm * t;
    nu[i] = dm * t * (i0 / s);
  }
}

// WW's two laws with one exponent alpha (not 1/2 or 1, both A != 0): I^alpha is computed once
// for both, the same bits as two power_body calls and one pow_positive less per point. Blocks
// only: in the single-point function the extra path made WW's stress with two exponents 11 %
// slower (measured), and one point's two powers overlap anyway.
inline bool SharedPower(const PowerLaw& lc, const PowerLaw& le) {
  return le.alpha == lc.alpha && lc.a != 0.0 && le.a != 0.0 && lc.alpha != 0.5 && lc.alpha != 1.0;
}
LODE_ALWAYS_INLINE void SharedPowerBody(const PowerLaw& lc, const PowerLaw& le, std::size_t m,
                                        const double* LODE_RESTRICT inertial,
                                        double* LODE_RESTRICT m_txc, double* LODE_RESTRICT nc,
                                        double* LODE_RESTRICT m_txe, double* LODE_RESTRICT ne) {
  const double alpha = lc.alpha, mcc = lc.mu_c, ac = lc.a, mce = le.mu_c, ae = le.a;
  for (std::size_t i = 0; i < m; ++i) {
    const double u = PowPositive(inertial[i], alpha);
    const double tc = ac * u, te = ae * u;
    m_txc[i] = mcc + tc;
    nc[i] = alpha * tc;
    m_txe[i] = mce + te;
    ne[i] = alpha * te;
  }
}

// DP, MN, LD: mu = envelope(s(M), x), with s = 3 M / (2 sqrt3 + M) capped at kMaxSinPhi.
// MN/LD: mu = K(s)/c, c = cos(acos(beta(s) x)/3) (closed-form partials, checked against FD in
// the tests):
//   dmu/ds = K'/c - K beta' x / (3 c^2 (4c^2 - 1)),  dmu/dx = -(beta mu/3) / (c (4c^2 - 1)).
// Partials false: mu only (the same bits), zeros for the partials (a stress-only call).
template <EnvelopeKind Kind, bool Partials>
LODE_ALWAYS_INLINE void PhiEnvelopeBody(std::size_t m, const double* LODE_RESTRICT x,
                                        const double* LODE_RESTRICT m_law,
                                        const double* LODE_RESTRICT nu_m, double* LODE_RESTRICT mu,
                                        double* LODE_RESTRICT i_dmu_di,
                                        double* LODE_RESTRICT dmu_dx,
                                        double* LODE_RESTRICT dmu_dm) {
  for (std::size_t i = 0; i < m; ++i) {
    const double m_i = m_law[i];
    const double id = 1.0 / (2.0 * kSqrt3 + m_i);
    const double s_raw = 3.0 * m_i * id;  // sin phi = 3 M / (2 sqrt3 + M)
    const double ds_raw = 6.0 * kSqrt3 * (id * id);
    const bool cap = s_raw > kMaxSinPhi;
    const double si = cap ? kMaxSinPhi : s_raw;
    const double ds_dm = cap ? 0.0 : ds_raw;
    double k_s, dk_s, beta, dbeta;
    if constexpr (Kind == EnvelopeKind::kMn) {
      const double q = 3.0 + si * si;
      const double rq = std::sqrt(q);
      const double iq = 1.0 / q;
      const double iq15 = rq * (iq * iq);  // q^(-3/2)
      k_s = kSqrt3 * si * (rq * iq);
      dk_s = 3.0 * kSqrt3 * iq15;
      beta = si * (9.0 - si * si) * iq15;
      dbeta = 27.0 * (1.0 - si * si) * (iq15 * iq);
    } else {  // ld
      const double r = std::sqrt(9.0 - 7.0 * si);
      const double q = 3.0 - si;
      const double rq = std::sqrt(q);
      const double ir = 1.0 / (r * q);  // one division for 1/r and 1/q
      const double iq = r * ir, irr = q * ir;
      const double iq15 = rq * (iq * iq);  // q^(-3/2)
      beta = 2.0 * si * r * iq15;
      dbeta = 2.0 * r * iq15 + 2.0 * si * (-3.5 * irr * iq15 + 1.5 * r * (iq15 * iq));
      k_s = 0.5 * kSqrt3 * beta;
      dk_s = 0.5 * kSqrt3 * dbeta;
    }
    const double xi = x[i];
    const double c = k::CosThirdAcos(beta * xi);
    const double w = c * (4.0 * c * c - 1.0);
    // Two divisions, not one for 1/(c w): mu then waits for c only (the single-point API is
    // latency-bound).
    const double ic = 1.0 / c, iw = 1.0 / w;
    const double ev_mu = k_s * ic;
    const double ev_dx = -(beta * ev_mu * kOneThird) * iw;
    const double ev_ds = dk_s * ic - k_s * dbeta * xi * kOneThird * (ic * iw);
    const double d_m = ev_ds * ds_dm;
    mu[i] = ev_mu;
    i_dmu_di[i] = Partials ? d_m * nu_m[i] : 0.0;
    dmu_dx[i] = Partials ? ev_dx : 0.0;
    dmu_dm[i] = Partials ? d_m : 0.0;
  }
}

// WW (Fossum-Brannon ratio form, envelopes.md §3.6): Psi(I) = mu_TXE/mu_TXC clamped to [1/2, 1], so
// only the ratio form of Gamma is needed; Gamma carries its I derivative (I dGamma/dI) along.
// dmu/dx: closed-form limits within kWwEndBand of the meridians (-infinity at TXC for
// Psi = 1/2: a subgradient for the tangent). Partials false: mu only, as above.
template <bool Partials>
LODE_ALWAYS_INLINE void WwEnvelopeBody(std::size_t m, const double* LODE_RESTRICT x,
                                       const double* LODE_RESTRICT m_txc,
                                       const double* LODE_RESTRICT nc,
                                       const double* LODE_RESTRICT m_txe,
                                       const double* LODE_RESTRICT ne, double* LODE_RESTRICT mu,
                                       double* LODE_RESTRICT i_dmu_di,
                                       double* LODE_RESTRICT dmu_dx) {
  for (std::size_t i = 0; i < m; ++i) {
    const double mc = m_txc[i], xi = x[i];
    const double c = k::WwCFromX(xi);
    const double imc = 1.0 / mc;
    const double psi_raw = m_txe[i] * imc;
    const double npsi_raw = (ne[i] * mc - m_txe[i] * nc[i]) * (imc * imc);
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
    const double sr1 = rpos ? sr : 1.0;
    const double num = c4 * a1 + a2 * a2, numd = c4 * a1d + (a2d * a2 + a2 * a2d);
    // den needs sqrt(R) only, so one division gives 1/sqrt(R), 1/den and 1/Gamma = den/num:
    // inv = 1/(num den sr1) (num, den and sr1 are positive and O(1) for Psi in [1/2, 1]).
    const double srd_num = (rpos && rd != 0.0) ? 0.5 * rd : 0.0;  // srd = srd_num / sr1
    const double den = c2 * a1 + a2 * sr;
    const double inv = 1.0 / (num * den * sr1);
    const double isr = (num * den) * inv;
    const double srd = srd_num * isr;
    const double dend = c2 * a1d + (a2d * sr + a2 * srd);
    const double iden = (num * sr1) * inv;
    const double g = num * iden, gd = (numd - g * dend) * iden;
    const double ig = den * ((den * sr1) * inv);  // den / num
    const double mv = mc * ig;
    mu[i] = mv;
    if constexpr (!Partials) {
      i_dmu_di[i] = 0.0;
      dmu_dx[i] = 0.0;
      continue;
    }
    i_dmu_di[i] = (nc[i] - mv * gd) * ig;
    // dmu/dx = -(mu_TXC / Gamma^2) dGamma/dc / (3 (4c^2 - 1)) (kernels::WwDgammaDc); its
    // limits at the meridians are set below.
    const double a2_dsr = sr > 0.0 ? 4.0 * c * a1 * a2 * isr : 0.0;
    const double dgdc = ((8.0 * c) * a1 * den - num * (2.0 * a1 + a2_dsr)) * (iden * iden);
    dmu_dx[i] = -(mv * ig) * dgdc / (3.0 * (c4 - 1.0));
  }
  // Within kWwEndBand of TXE/TXC the closed-form limits (envelopes.md §3.6): rare, not vectorised.
  if constexpr (!Partials) return;
  for (std::size_t i = 0; i < m; ++i) {
    const double xi = x[i];
    if (1.0 - xi < k::kWwEndBand || 1.0 + xi < k::kWwEndBand) {
      const double mc = m_txc[i];
      const double p = std::clamp(m_txe[i] * (1.0 / mc), 0.5, 1.0);  // as in the loop above
      dmu_dx[i] = 1.0 - xi < k::kWwEndBand ? k::WwDmuDxTxe(mc, p) : k::WwDmuDxTxc(mc, p);
    }
  }
}

template <std::size_t N, bool Partials>
LODE_ALWAYS_INLINE void separable_body(const RheologyModel& rh, std::size_t n,
                                       const double* LODE_RESTRICT inertial_all,
                                       const double* LODE_RESTRICT x_all,
                                       double* LODE_RESTRICT mu_all, double* LODE_RESTRICT nu_all,
                                       double* LODE_RESTRICT dx_all, double* LODE_RESTRICT dm_all) {
  const EnvelopeKind kind = rh.GetEnvelopeKind();
  for (std::size_t b = 0; b < n; b += N) {
    const std::size_t m = std::min(N, n - b);
    const double* inertial = inertial_all + b;
    const double* x = x_all + b;
    double m_law[N], nu_m[N], dm_local[N];
    double* dm = dm_all ? dm_all + b : dm_local;
    const bool jop = rh.GetRateLawKind() == RateLawKind::kJop;
    const bool shared =
        N > 1 && !jop && kind == EnvelopeKind::kWw && SharedPower(rh.TxcLaw(), rh.TxeLaw());
    if (jop) {
      JopBody(rh.TxcJop(), m, inertial, m_law, nu_m);
    } else if (!shared) {
      PowerBody(rh.TxcLaw(), m, inertial, m_law, nu_m);
    }
    switch (kind) {
      case EnvelopeKind::kDp:
        for (std::size_t i = 0; i < m; ++i) {
          mu_all[b + i] = m_law[i];
          nu_all[b + i] = Partials ? nu_m[i] : 0.0;
          dx_all[b + i] = 0.0;
          dm[i] = Partials ? 1.0 : 0.0;
        }
        break;
      case EnvelopeKind::kMn:
        PhiEnvelopeBody<EnvelopeKind::kMn, Partials>(m, x, m_law, nu_m, mu_all + b, nu_all + b,
                                                     dx_all + b, dm);
        break;
      case EnvelopeKind::kLd:
        PhiEnvelopeBody<EnvelopeKind::kLd, Partials>(m, x, m_law, nu_m, mu_all + b, nu_all + b,
                                                     dx_all + b, dm);
        break;
      case EnvelopeKind::kWw: {
        double m_txe[N], ne[N];
        if constexpr (N > 1) {
          if (shared)
            SharedPowerBody(rh.TxcLaw(), rh.TxeLaw(), m, inertial, m_law, nu_m, m_txe, ne);
        }
        if (jop) {
          JopBody(rh.TxeJop(), m, inertial, m_txe, ne);
        } else if (!shared) {
          PowerBody(rh.TxeLaw(), m, inertial, m_txe, ne);
        }
        WwEnvelopeBody<Partials>(m, x, m_law, nu_m, m_txe, ne, mu_all + b, nu_all + b, dx_all + b);
        break;
      }
      case EnvelopeKind::kMc:
        break;  // not handled here (has_separable_envelope)
    }
  }
}

// ---- stress and tangent (the scalar finish_point's arithmetic) --------------------------

// Reg: 0 none, 1 sqrt_sum (vectorised; e >= 1e150 is left to the scalar path), 2 any, through
// regularisation_factor (scalar: papanastasiou needs expm1/exp). Tan: which tangents are
// written, kTan9 (81 per point, C) and/or kTanMandel (36, CM).
constexpr int kTan9 = 1, kTanMandel = 2;
template <int W, int Reg, int Tan, std::size_t N>
LODE_ALWAYS_INLINE void FinishBody(const TensorialOptions& o, std::size_t m,
                                   BlockStateN<N>* LODE_RESTRICT st, double* LODE_RESTRICT t,
                                   double* LODE_RESTRICT c, double* LODE_RESTRICT cm,
                                   double* LODE_RESTRICT dt_dp) {
  constexpr bool kWantC = Tan != 0;
  const double er = o.reference_rate;
  double fr[N], effr[N];
  if constexpr (Reg == 2) {
    for (std::size_t j = 0; j < m; ++j) {
      if (st->generic[j] != 0.0) {
        RegularisationFactor(o, st->e[j], &fr[j], &effr[j]);
      } else {
        fr[j] = effr[j] = 0.0;
      }
    }
  }
  double sm[N], dtc[N], pmu[N], pn[6][N], g[6][N];
  for (std::size_t j = 0; j < m; ++j) {
    const double e = st->e[j], p = st->p[j], mu = st->mu[j];
    double f, eff;
    double fast = 1.0;
    if constexpr (Reg == 0) {
      f = 1.0 / e;
      eff = -1.0;
    } else if constexpr (Reg == 1) {
      fast = Flag(e < 1e150);  // sqrt(e^2 + er^2) would overflow: hypot in the scalar path
      const double h = std::sqrt(e * e + er * er);
      f = 1.0 / h;
      eff = -(e * f) * (e * f);
    } else {
      f = fr[j];
      eff = effr[j];
    }
    const double nu = st->capped[j] != 0.0 ? 0.0 : st->i_dmu_di[j];
    const double s_mag = mu * p * (f * e);  // sqrt(J2(sigma)); f e <= 1
    double ok = st->generic[j] * fast * Flag(std::isfinite(2.0 * (p + s_mag)));
    sm[j] = s_mag;
    dtc[j] = e * f * (mu - 0.5 * nu);
    if constexpr (kWantC) {
      // Tangent C = P f [ n (x) g + mu I_dev ].
      double n[6], gq[6];
      for (int q = 0; q < 6; ++q) n[q] = st->n[q][j];
      const double gmax = TangentDirection(n, nu, mu, eff, st->dmu_dx[j], st->j3n[j], gq);
      const double pf = p * f;
      for (int q = 0; q < 6; ++q) {
        g[q][j] = gq[q];
        pn[q][j] = pf * n[q];
      }
      ok *= Flag(std::isfinite(4.0 * pf * (gmax + mu)));
      pmu[j] = pf * mu;
    }
    st->done[j] = ok;
  }
  for (std::size_t j = 0; j < m; ++j) {
    if (st->done[j] == 0.0) continue;
    double n[6];
    for (int q = 0; q < 6; ++q) n[q] = st->n[q][j];
    WriteSym(n, -st->p[j], sm[j], t + 9 * j);
    if (dt_dp) WriteSym(n, -1.0, dtc[j], dt_dp + 9 * j);
    if constexpr (kWantC) {
      double a6[6], b6[6];
      for (int q = 0; q < 6; ++q) {
        a6[q] = pn[q][j];
        b6[q] = g[q][j];
      }
      if constexpr ((Tan & kTan9) != 0) WriteTangent<W>(a6, b6, pmu[j], c + 81 * j);
      if constexpr ((Tan & kTanMandel) != 0) WriteTangentMandel<W>(a6, b6, pmu[j], cm + 36 * j);
    }
  }
}

template <int W, int Reg, std::size_t N>
LODE_ALWAYS_INLINE void FinishTangentsBody(const TensorialOptions& o, std::size_t m,
                                           BlockStateN<N>* st, double* t, double* c, double* cm,
                                           double* dt_dp) {
  if (c && cm) return FinishBody<W, Reg, kTan9 | kTanMandel, N>(o, m, st, t, c, cm, dt_dp);
  if (c) return FinishBody<W, Reg, kTan9, N>(o, m, st, t, c, cm, dt_dp);
  if (cm) return FinishBody<W, Reg, kTanMandel, N>(o, m, st, t, c, cm, dt_dp);
  FinishBody<W, Reg, 0, N>(o, m, st, t, c, cm, dt_dp);
}

template <int W, std::size_t N>
LODE_ALWAYS_INLINE void finish_dispatch_body(const TensorialOptions& o, std::size_t m,
                                             BlockStateN<N>* st, double* t, double* c, double* cm,
                                             double* dt_dp) {
  switch (o.regularisation) {
    case Regularisation::kNone:
      return FinishTangentsBody<W, 0, N>(o, m, st, t, c, cm, dt_dp);
    case Regularisation::kSqrtSum:
      if (o.reference_rate < 1e150) return FinishTangentsBody<W, 1, N>(o, m, st, t, c, cm, dt_dp);
      return FinishTangentsBody<W, 2, N>(o, m, st, t, c, cm, dt_dp);
    case Regularisation::kPapanastasiou:
      return FinishTangentsBody<W, 2, N>(o, m, st, t, c, cm, dt_dp);
  }
}

// ---- non-temporal copies ----------------------------------------------------------------

// dst[0, n) = src[0, n): stream(d, s) copies W doubles from s to d (d aligned to W doubles)
// with a non-temporal store, which does not read the destination line first; ordinary stores
// before the first aligned d and after the last whole vector.
template <int W, typename Stream>
LODE_ALWAYS_INLINE void StreamBody(double* LODE_RESTRICT dst, const double* LODE_RESTRICT src,
                                   std::size_t n, Stream stream) {
  std::size_t i = 0;
  while (i < n && reinterpret_cast<std::uintptr_t>(dst + i) % (8 * W) != 0) {
    dst[i] = src[i];
    ++i;
  }
  for (; i + W <= n; i += W) stream(dst + i, src + i);
  for (; i < n; ++i) dst[i] = src[i];
}

// ---- one function per instruction set ---------------------------------------------------

#define LODE_INVARIANTS_ARGS                                                             \
  (const TensorialOptions& o, std::size_t m, const double* rate, const double* pressure, \
   BlockState* st)
#define LODE_SEPARABLE_ARGS                                                              \
  (const RheologyModel& rh, std::size_t n, const double* I, const double* x, double* mu, \
   double* nu, double* dx, double* dm, bool partials)
#define LODE_FINISH_ARGS                                                                       \
  (const TensorialOptions& o, std::size_t m, BlockState* st, double* T, double* C, double* CM, \
   double* dTdP)

#define LODE_DEFINE_KERNELS(suffix, attr, finish_attr, W)                  \
  attr void invariants_##suffix LODE_INVARIANTS_ARGS {                     \
    invariants_body<kBlock>(o, m, rate, pressure, st);                     \
  }                                                                        \
  attr void separable_##suffix LODE_SEPARABLE_ARGS {                       \
    partials ? separable_body<kBlock, true>(rh, n, I, x, mu, nu, dx, dm)   \
             : separable_body<kBlock, false>(rh, n, I, x, mu, nu, dx, dm); \
  }                                                                        \
  attr finish_attr void finish_##suffix LODE_FINISH_ARGS {                 \
    finish_dispatch_body<W, kBlock>(o, m, st, T, C, CM, dTdP);             \
  }

LODE_DEFINE_KERNELS(baseline, , LODE_NO_VECTORIZE, 2)
#ifdef LODE_X86_KERNELS
LODE_DEFINE_KERNELS(avx2, LODE_TARGET_AVX2, , 4)
LODE_DEFINE_KERNELS(avx512, LODE_TARGET_AVX512, , 4)  // 4-wide tangent rows: see write_tangent
#endif

#ifdef LODE_X86_KERNELS
// (SSE2 is part of x86-64: the baseline has 16-byte streaming stores.)
void StreamBaseline(double* dst, const double* src, std::size_t n) {
  StreamBody<2>(dst, src, n, [](double* d, const double* s) { _mm_stream_pd(d, _mm_loadu_pd(s)); });
}
LODE_TARGET_AVX2 void StreamAvx2(double* dst, const double* src, std::size_t n) {
  StreamBody<4>(dst, src, n, [](double* d, const double* s) LODE_TARGET_AVX2 {
    _mm256_stream_pd(d, _mm256_loadu_pd(s));
  });
}
LODE_TARGET_AVX512 void StreamAvx512(double* dst, const double* src, std::size_t n) {
  StreamBody<8>(dst, src, n, [](double* d, const double* s) LODE_TARGET_AVX512 {
    _mm512_stream_pd(d, _mm512_loadu_pd(s));
  });
}
#endif

}  // namespace

void BlockInvariants(KernelIsa isa, const TensorialOptions& o, std::size_t m, const double* rate,
                     const double* pressure, BlockState* st) {
#ifdef LODE_X86_KERNELS
  if (isa == KernelIsa::kAvx512) return invariants_avx512(o, m, rate, pressure, st);
  if (isa == KernelIsa::kAvx2) return invariants_avx2(o, m, rate, pressure, st);
#endif
  (void)isa;
  invariants_baseline(o, m, rate, pressure, st);
}

void SeparableEnvelope(KernelIsa isa, const RheologyModel& rh, std::size_t n,
                       const double* inertial, const double* x, double* mu, double* i_dmu_di,
                       double* dmu_dx, double* dmu_dm, bool partials) {
#ifdef LODE_X86_KERNELS
  if (isa == KernelIsa::kAvx512) {
    return separable_avx512(rh, n, inertial, x, mu, i_dmu_di, dmu_dx, dmu_dm, partials);
  }
  if (isa == KernelIsa::kAvx2) {
    return separable_avx2(rh, n, inertial, x, mu, i_dmu_di, dmu_dx, dmu_dm, partials);
  }
#endif
  (void)isa;
  separable_baseline(rh, n, inertial, x, mu, i_dmu_di, dmu_dx, dmu_dm, partials);
}

void BlockFinish(KernelIsa isa, const TensorialOptions& o, std::size_t m, BlockState* st, double* t,
                 double* c, double* cm, double* dt_dp) {
#ifdef LODE_X86_KERNELS
  if (isa == KernelIsa::kAvx512) return finish_avx512(o, m, st, t, c, cm, dt_dp);
  if (isa == KernelIsa::kAvx2) return finish_avx2(o, m, st, t, c, cm, dt_dp);
#endif
  (void)isa;
  finish_baseline(o, m, st, t, c, cm, dt_dp);
}

void StreamCopy(KernelIsa isa, double* dst, const double* src, std::size_t n) {
#ifdef LODE_X86_KERNELS
  if (isa == KernelIsa::kAvx512) return StreamAvx512(dst, src, n);
  if (isa == KernelIsa::kAvx2) return StreamAvx2(dst, src, n);
  (void)isa;
  StreamBaseline(dst, src, n);
#else
  (void)isa;
  std::copy(src, src + n, dst);
#endif
}

void StreamFence() {
#ifdef LODE_X86_KERNELS
  _mm_sfence();
#endif
}

// Scalar code: packing one point's operations into vectors (SLP) lengthens its dependency chain.
LODE_NO_VECTORIZE void EvaluatePoint(const RheologyModel& rh, const TensorialOptions& o,
                                     const double* rate, double pressure, double* t, double* c,
                                     double* cm, double* dt_dp, PointSummary* out) {
  BlockStateN<1> st{};  // (zeroed: a few stores, and no maybe-uninitialized paths for the compiler)
  invariants_body<1>(o, 1, rate, &pressure, &st);
  if (HasSeparableEnvelope(rh)) {
    double dm;
    if (c || cm || dt_dp) {
      separable_body<1, true>(rh, 1, st.env_i, st.env_x, st.mu, st.i_dmu_di, st.dmu_dx, &dm);
    } else {
      separable_body<1, false>(rh, 1, st.env_i, st.env_x, st.mu, st.i_dmu_di, st.dmu_dx, &dm);
    }
  } else {
    const RheologyPoint rp = rh.Evaluate(st.env_i[0], st.env_x[0]);
    st.mu[0] = rp.mu;
    st.i_dmu_di[0] = rp.i_dmu_di;
    st.dmu_dx[0] = rp.dmu_dx;
  }
  finish_dispatch_body<2, 1>(o, 1, &st, t, c, cm, dt_dp);
  *out = PointSummary{st.e[0], st.inertial[0], st.x[0], st.mu[0], st.done[0] != 0.0};
}

}  // namespace lode::constitutive::detail
