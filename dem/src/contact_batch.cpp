// Batched contact-law evaluators (contact_batch.hpp): the scalar one (EvaluateContact per
// entry) and, on x86-64 with GCC or Clang, an AVX2 one that evaluates 4 contacts per
// instruction with the same IEEE operations in the same order (compiled with
// -ffp-contract=off, see dem/CMakeLists.txt), the Coulomb cap as vector selects.
#include "contact_batch.hpp"

#include <cmath>

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#include <immintrin.h>
#define LODE_DEM_X86_KERNELS 1
#define LODE_TARGET_AVX2 __attribute__((target("avx2")))
#endif

namespace lode::dem::detail {
namespace {

template <bool Friction, bool Full, bool Update>
void BatchScalar(const ContactCoefficients& k, const double* l, ContactBatch& b) {
  for (int e = 0; e < b.n; ++e) {
    PairGeometry g;
    g.dx = b.dx[e];
    g.dy = b.dy[e];
    g.dz = b.dz[e];
    g.radi = b.radi[e];
    g.radj = b.radj[e];
    g.r = std::sqrt(b.rsq[e]);
    g.rinv = 1.0 / g.r;
    g.rsqinv = g.rinv * g.rinv;
    g.overlap = (g.radi + g.radj) - g.r;
    const double ci[3] = {b.cx[e], b.cy[e], b.cz[e]};
    const double zero[3] = {0.0, 0.0, 0.0};
    double vr[3];
    RelativeVelocity<Full>(ci, zero, l, g, vr);
    const double wi[3] = {b.wix[e], b.wiy[e], b.wiz[e]};
    const double wj[3] = {b.wjx[e], b.wjy[e], b.wjz[e]};
    double s[3] = {b.s0[e], b.s1[e], b.s2[e]};
    const PairForce pf = EvaluateContact<Friction, Update>(k, g, vr, b.mi[e], b.mj[e], wi, wj, s);
    b.fx[e] = pf.fx;
    b.fy[e] = pf.fy;
    b.fz[e] = pf.fz;
    b.tor1[e] = pf.tor1;
    b.tor2[e] = pf.tor2;
    b.tor3[e] = pf.tor3;
    b.overlap[e] = g.overlap;
    if constexpr (Friction) {
      b.s0[e] = s[0];
      b.s1[e] = s[1];
      b.s2[e] = s[2];
    }
  }
}

#if defined(LODE_DEM_X86_KERNELS)
// EvaluateContact, 4 entries per instruction; every line mirrors the scalar law's operation
// order (the parentheses spell out C++'s left-to-right evaluation).
template <bool Friction, bool Full, bool Update>
LODE_TARGET_AVX2 void BatchAvx2(const ContactCoefficients& k, const double* l, ContactBatch& b) {
  const __m256d one = _mm256_set1_pd(1.0);
  const __m256d sign = _mm256_set1_pd(-0.0);
  const __m256d kn = _mm256_set1_pd(k.kn), kt = _mm256_set1_pd(k.kt);
  const __m256d gn = _mm256_set1_pd(k.gamma_n), gt = _mm256_set1_pd(k.gamma_t);
  const __m256d mu = _mm256_set1_pd(k.mu), dt = _mm256_set1_pd(k.dt);
  const __m256d gt_over_kt = _mm256_set1_pd(k.gt_over_kt);
  __m256d lm[9];
  for (int q = 0; q < 9; ++q) lm[q] = _mm256_set1_pd(Full ? l[q] : 0.0);
  for (int e = 0; e < b.n; e += 4) {
    const __m256d dx = _mm256_load_pd(b.dx + e);
    const __m256d dy = _mm256_load_pd(b.dy + e);
    const __m256d dz = _mm256_load_pd(b.dz + e);
    const __m256d radi = _mm256_load_pd(b.radi + e);
    const __m256d radj = _mm256_load_pd(b.radj + e);
    const __m256d r = _mm256_sqrt_pd(_mm256_load_pd(b.rsq + e));
    const __m256d rinv = _mm256_div_pd(one, r);
    const __m256d rsqinv = _mm256_mul_pd(rinv, rinv);
    const __m256d overlap = _mm256_sub_pd(_mm256_add_pd(radi, radj), r);
    __m256d vr0 = _mm256_load_pd(b.cx + e);
    __m256d vr1 = _mm256_load_pd(b.cy + e);
    __m256d vr2 = _mm256_load_pd(b.cz + e);
    if constexpr (Full) {
      // ci - cj was formed in the pair loop, as RelativeVelocity does; then += L r.
#define LODE_DEM_LR(row)                                                                     \
  _mm256_add_pd(                                                                             \
      _mm256_add_pd(_mm256_mul_pd(lm[3 * (row)], dx), _mm256_mul_pd(lm[3 * (row) + 1], dy)), \
      _mm256_mul_pd(lm[3 * (row) + 2], dz))
      vr0 = _mm256_add_pd(vr0, LODE_DEM_LR(0));
      vr1 = _mm256_add_pd(vr1, LODE_DEM_LR(1));
      vr2 = _mm256_add_pd(vr2, LODE_DEM_LR(2));
#undef LODE_DEM_LR
    }
    const __m256d vnnr = _mm256_add_pd(
        _mm256_add_pd(_mm256_mul_pd(vr0, dx), _mm256_mul_pd(vr1, dy)), _mm256_mul_pd(vr2, dz));
    const __m256d mi = _mm256_load_pd(b.mi + e);
    const __m256d mj = _mm256_load_pd(b.mj + e);
    const __m256d meff = _mm256_div_pd(_mm256_mul_pd(mi, mj), _mm256_add_pd(mi, mj));
    const __m256d damp = _mm256_mul_pd(_mm256_mul_pd(_mm256_mul_pd(meff, gn), vnnr), rsqinv);
    const __m256d ccel = _mm256_sub_pd(_mm256_mul_pd(_mm256_mul_pd(kn, overlap), rinv), damp);
    __m256d fx = _mm256_mul_pd(dx, ccel);
    __m256d fy = _mm256_mul_pd(dy, ccel);
    __m256d fz = _mm256_mul_pd(dz, ccel);
    if constexpr (Friction) {
      const __m256d vt1 = _mm256_sub_pd(vr0, _mm256_mul_pd(_mm256_mul_pd(dx, vnnr), rsqinv));
      const __m256d vt2 = _mm256_sub_pd(vr1, _mm256_mul_pd(_mm256_mul_pd(dy, vnnr), rsqinv));
      const __m256d vt3 = _mm256_sub_pd(vr2, _mm256_mul_pd(_mm256_mul_pd(dz, vnnr), rsqinv));
      const __m256d wr1 =
          _mm256_mul_pd(_mm256_add_pd(_mm256_mul_pd(radi, _mm256_load_pd(b.wix + e)),
                                      _mm256_mul_pd(radj, _mm256_load_pd(b.wjx + e))),
                        rinv);
      const __m256d wr2 =
          _mm256_mul_pd(_mm256_add_pd(_mm256_mul_pd(radi, _mm256_load_pd(b.wiy + e)),
                                      _mm256_mul_pd(radj, _mm256_load_pd(b.wjy + e))),
                        rinv);
      const __m256d wr3 =
          _mm256_mul_pd(_mm256_add_pd(_mm256_mul_pd(radi, _mm256_load_pd(b.wiz + e)),
                                      _mm256_mul_pd(radj, _mm256_load_pd(b.wjz + e))),
                        rinv);
      const __m256d vtr1 =
          _mm256_sub_pd(vt1, _mm256_sub_pd(_mm256_mul_pd(dz, wr2), _mm256_mul_pd(dy, wr3)));
      const __m256d vtr2 =
          _mm256_sub_pd(vt2, _mm256_sub_pd(_mm256_mul_pd(dx, wr3), _mm256_mul_pd(dz, wr1)));
      const __m256d vtr3 =
          _mm256_sub_pd(vt3, _mm256_sub_pd(_mm256_mul_pd(dy, wr1), _mm256_mul_pd(dx, wr2)));
      __m256d s0 = _mm256_load_pd(b.s0 + e);
      __m256d s1 = _mm256_load_pd(b.s1 + e);
      __m256d s2 = _mm256_load_pd(b.s2 + e);
      if constexpr (Update) {
        s0 = _mm256_add_pd(s0, _mm256_mul_pd(vtr1, dt));
        s1 = _mm256_add_pd(s1, _mm256_mul_pd(vtr2, dt));
        s2 = _mm256_add_pd(s2, _mm256_mul_pd(vtr3, dt));
      }
      const __m256d shrmag2 = _mm256_add_pd(
          _mm256_add_pd(_mm256_mul_pd(s0, s0), _mm256_mul_pd(s1, s1)), _mm256_mul_pd(s2, s2));
      if constexpr (Update) {
        const __m256d rsht =
            _mm256_mul_pd(_mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(s0, dx), _mm256_mul_pd(s1, dy)),
                                        _mm256_mul_pd(s2, dz)),
                          rsqinv);
        s0 = _mm256_sub_pd(s0, _mm256_mul_pd(rsht, dx));
        s1 = _mm256_sub_pd(s1, _mm256_mul_pd(rsht, dy));
        s2 = _mm256_sub_pd(s2, _mm256_mul_pd(rsht, dz));
      }
      const __m256d mgt = _mm256_mul_pd(meff, gt);
      __m256d fs1 =
          _mm256_xor_pd(sign, _mm256_add_pd(_mm256_mul_pd(kt, s0), _mm256_mul_pd(mgt, vtr1)));
      __m256d fs2 =
          _mm256_xor_pd(sign, _mm256_add_pd(_mm256_mul_pd(kt, s1), _mm256_mul_pd(mgt, vtr2)));
      __m256d fs3 =
          _mm256_xor_pd(sign, _mm256_add_pd(_mm256_mul_pd(kt, s2), _mm256_mul_pd(mgt, vtr3)));
      const __m256d fs2sum = _mm256_add_pd(
          _mm256_add_pd(_mm256_mul_pd(fs1, fs1), _mm256_mul_pd(fs2, fs2)), _mm256_mul_pd(fs3, fs3));
      const __m256d fn = _mm256_mul_pd(mu, _mm256_andnot_pd(sign, _mm256_mul_pd(ccel, r)));
      const __m256d cap = _mm256_cmp_pd(fs2sum, _mm256_mul_pd(fn, fn), _CMP_GT_OQ);
      if (_mm256_movemask_pd(cap) != 0) {
        // Coulomb cap: spring reset where the spring is non-zero, no tangential force where
        // it is zero (EvaluateContact).
        const __m256d nonzero = _mm256_cmp_pd(shrmag2, _mm256_setzero_pd(), _CMP_NEQ_UQ);
        const __m256d reset = _mm256_and_pd(cap, nonzero);
        const __m256d drop = _mm256_andnot_pd(nonzero, cap);
        const __m256d ratio = _mm256_div_pd(fn, _mm256_sqrt_pd(fs2sum));
        const __m256d gk = _mm256_mul_pd(meff, gt_over_kt);
        const __m256d d1 = _mm256_mul_pd(gk, vtr1);
        const __m256d d2 = _mm256_mul_pd(gk, vtr2);
        const __m256d d3 = _mm256_mul_pd(gk, vtr3);
        s0 = _mm256_blendv_pd(s0, _mm256_sub_pd(_mm256_mul_pd(ratio, _mm256_add_pd(s0, d1)), d1),
                              reset);
        s1 = _mm256_blendv_pd(s1, _mm256_sub_pd(_mm256_mul_pd(ratio, _mm256_add_pd(s1, d2)), d2),
                              reset);
        s2 = _mm256_blendv_pd(s2, _mm256_sub_pd(_mm256_mul_pd(ratio, _mm256_add_pd(s2, d3)), d3),
                              reset);
        fs1 = _mm256_andnot_pd(drop, _mm256_blendv_pd(fs1, _mm256_mul_pd(fs1, ratio), reset));
        fs2 = _mm256_andnot_pd(drop, _mm256_blendv_pd(fs2, _mm256_mul_pd(fs2, ratio), reset));
        fs3 = _mm256_andnot_pd(drop, _mm256_blendv_pd(fs3, _mm256_mul_pd(fs3, ratio), reset));
      }
      fx = _mm256_add_pd(fx, fs1);
      fy = _mm256_add_pd(fy, fs2);
      fz = _mm256_add_pd(fz, fs3);
      _mm256_store_pd(b.tor1 + e, _mm256_mul_pd(rinv, _mm256_sub_pd(_mm256_mul_pd(dy, fs3),
                                                                    _mm256_mul_pd(dz, fs2))));
      _mm256_store_pd(b.tor2 + e, _mm256_mul_pd(rinv, _mm256_sub_pd(_mm256_mul_pd(dz, fs1),
                                                                    _mm256_mul_pd(dx, fs3))));
      _mm256_store_pd(b.tor3 + e, _mm256_mul_pd(rinv, _mm256_sub_pd(_mm256_mul_pd(dx, fs2),
                                                                    _mm256_mul_pd(dy, fs1))));
      _mm256_store_pd(b.s0 + e, s0);
      _mm256_store_pd(b.s1 + e, s1);
      _mm256_store_pd(b.s2 + e, s2);
    }
    _mm256_store_pd(b.fx + e, fx);
    _mm256_store_pd(b.fy + e, fy);
    _mm256_store_pd(b.fz + e, fz);
    _mm256_store_pd(b.overlap + e, overlap);
  }
}
#endif

template <bool Friction, bool Full>
ContactBatchFn Pick(bool update, bool vector) {
#if defined(LODE_DEM_X86_KERNELS)
  if (vector) {
    return update ? &BatchAvx2<Friction, Full, true> : &BatchAvx2<Friction, Full, false>;
  }
#else
  (void)vector;
#endif
  return update ? &BatchScalar<Friction, Full, true> : &BatchScalar<Friction, Full, false>;
}

}  // namespace

ContactBatchFn SelectContactBatch(bool friction, bool full, bool update,
                                  constitutive::KernelIsa isa) {
  const bool vector =
      isa != constitutive::KernelIsa::kBaseline && constitutive::KernelIsaSupported(isa);
  if (friction) return full ? Pick<true, true>(update, vector) : Pick<true, false>(update, vector);
  return full ? Pick<false, true>(update, vector) : Pick<false, false>(update, vector);
}

}  // namespace lode::dem::detail
