// The force pass of the DEM engine: the pair loop over the near list (the contact law itself
// is contact_law.hpp), per-thread buffers with their fixed-order reduction, fused with the
// second half kick and the affine remap. docs/dem_engine.md.
#include "lode/dem/system.hpp"

#include "contact_batch.hpp"
#include "system_impl.hpp"

#include <omp.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

namespace lode::dem {
namespace {

using detail::KernelArgs;

// Running sums of one force pass over a chunk: the particle whose pairs are being accumulated
// (the first particle of the last accumulated contact) with its force and torque so far, added
// to f[i], t[i] once its last contact is in, as a loop over its pairs would; the tallies.
struct ChunkSums {
  int cur = 0;
  double fxi = 0, fyi = 0, fzi = 0, txi = 0, tyi = 0, tzi = 0;
  double vir[9] = {0, 0, 0, 0, 0, 0, 0, 0, 0};
  std::int64_t contacts = 0;
  double maxov = 0.0;

  template <bool Friction>
  void FinishParticle(double* __restrict f, double* __restrict t) {
    f[3 * cur] += fxi;
    f[3 * cur + 1] += fyi;
    f[3 * cur + 2] += fzi;
    if constexpr (Friction) {
      t[3 * cur] += txi;
      t[3 * cur + 1] += tyi;
      t[3 * cur + 2] += tzi;
    }
    fxi = fyi = fzi = txi = tyi = tzi = 0.0;
  }
};

// The touching pairs found so far (b.pair, b.first, b.second, b.dx..b.rsq, b.radi, b.radj):
// gathers the rest of their inputs, evaluates the law on all of them (eval) and accumulates
// forces, torques, histories and the virial in pair order. Kept out of line so that the
// distance-test loop of PairRange keeps its registers.
template <bool Friction, bool Sample>
[[gnu::noinline]] void ProcessBatch(const KernelArgs& a, const detail::ContactCoefficients& law,
                                    const double (*hn)[3], detail::ContactBatchFn eval,
                                    detail::ContactBatch& b, int jlimit, double* __restrict f,
                                    double* __restrict t, ChunkSums& acc) {
  const double* __restrict xr = a.xr;
  const int* __restrict owner = a.owner;
  const int* __restrict partner = a.partner;
  const unsigned char* __restrict shift = a.shift;
  const double* __restrict c = a.c;
  const double* __restrict w = a.w;
  const double* __restrict mass = a.mass;
  double* __restrict hist = a.hist;
  unsigned char* __restrict touch = a.touch;
  const int n = b.n;
  for (int e = 0; e < n; ++e) {
    // The geometry again, with the operations of the distance test (same bits).
    const int p = b.pair[e];
    const int i = owner[p], j = partner[p];
    const double* d = hn[shift[p]];
    const double* xi = xr + 4 * i;
    const double* xj = xr + 4 * j;
    const double dx = xi[0] - xj[0] - d[0];
    const double dy = xi[1] - xj[1] - d[1];
    const double dz = xi[2] - xj[2] - d[2];
    b.dx[e] = dx;
    b.dy[e] = dy;
    b.dz[e] = dz;
    b.rsq[e] = dx * dx + dy * dy + dz * dz;
    b.radi[e] = xi[3];
    b.radj[e] = xj[3];
    b.first[e] = i;
    b.second[e] = j;
    b.mi[e] = mass[i];
    b.mj[e] = mass[j];
    b.cx[e] = c[3 * i] - c[3 * j];
    b.cy[e] = c[3 * i + 1] - c[3 * j + 1];
    b.cz[e] = c[3 * i + 2] - c[3 * j + 2];
    if constexpr (Friction) {
      b.wix[e] = w[3 * i];
      b.wiy[e] = w[3 * i + 1];
      b.wiz[e] = w[3 * i + 2];
      b.wjx[e] = w[3 * j];
      b.wjy[e] = w[3 * j + 1];
      b.wjz[e] = w[3 * j + 2];
      b.s0[e] = hist[3 * p];
      b.s1[e] = hist[3 * p + 1];
      b.s2[e] = hist[3 * p + 2];
    }
  }
  eval(law, a.l, b);
  // The sums in locals: the store through touch (unsigned char) may alias anything, so
  // members of acc would be reloaded and stored on every contact.
  ChunkSums s = acc;
  s.contacts += n;
  for (int e = 0; e < n; ++e) {
    const int i = b.first[e], j = b.second[e];
    if (i != s.cur) {
      s.FinishParticle<Friction>(f, t);
      s.cur = i;
    }
    if (b.overlap[e] > s.maxov) s.maxov = b.overlap[e];
    const double fx = b.fx[e], fy = b.fy[e], fz = b.fz[e];
    if constexpr (Friction) {
      const double radi = b.radi[e], radj = b.radj[e];
      s.txi -= radi * b.tor1[e];
      s.tyi -= radi * b.tor2[e];
      s.tzi -= radi * b.tor3[e];
      if (j < jlimit) {
        t[3 * j] -= radj * b.tor1[e];
        t[3 * j + 1] -= radj * b.tor2[e];
        t[3 * j + 2] -= radj * b.tor3[e];
      }
    }
    s.fxi += fx;
    s.fyi += fy;
    s.fzi += fz;
    if (j < jlimit) {  // j is this chunk's (else its own chunk computes the pair again)
      f[3 * j] -= fx;
      f[3 * j + 1] -= fy;
      f[3 * j + 2] -= fz;
    }
    if constexpr (Sample) {
      const double dx = b.dx[e], dy = b.dy[e], dz = b.dz[e];
      s.vir[0] += dx * fx;
      s.vir[1] += dx * fy;
      s.vir[2] += dx * fz;
      s.vir[3] += dy * fx;
      s.vir[4] += dy * fy;
      s.vir[5] += dy * fz;
      s.vir[6] += dz * fx;
      s.vir[7] += dz * fy;
      s.vir[8] += dz * fz;
    }
  }
  acc = s;
  if constexpr (Friction) {
    for (int e = 0; e < n; ++e) {
      const int p = b.pair[e];
      hist[3 * p] = b.s0[e];
      hist[3 * p + 1] = b.s1[e];
      hist[3 * p + 2] = b.s2[e];
      touch[p] = 1;
    }
  }
  b.n = 0;
}

// Near pairs [pb, pe) of a CSR list whose first particles (a.owner) are in increasing order,
// starting at particle cur0 or later. Forces/torques go to f and t, to the second particle j
// only if j < jlimit (threads: j is in this chunk). This loop owns the list bookkeeping: the
// distance test, the history slots and their "touched" flags; the touching pairs are collected into
// a ContactBatch and handed to ProcessBatch kContactBatch at a time, which evaluates the law
// (`eval`, contact_batch.hpp) and accumulates in pair order: the sums are formed in exactly the
// order of a loop that evaluates each pair where it finds it.
template <bool Friction, bool Full, bool Sample, bool Update>
void PairRange(const KernelArgs& a, int pb, int pe, int cur0, int jlimit, double* __restrict f,
               double* __restrict t, KernelTally& tally, detail::ContactBatchFn eval) {
  const detail::ContactCoefficients law{a.kn, a.kt, a.gamma_n,       a.gamma_t,
                                        a.mu, a.dt, a.gamma_t / a.kt};
  // Local copies: stores through touch could otherwise alias the argument block.
  const double* __restrict xr = a.xr;
  const int* __restrict owner = a.owner;
  const int* __restrict partner = a.partner;
  const unsigned char* __restrict shift = a.shift;
  unsigned char* __restrict touch = a.touch;
  double* __restrict hist = a.hist;
  double hn[27][3];
  for (int s = 0; s < 27; ++s)
    for (int q = 0; q < 3; ++q) hn[s][q] = a.hn[s][q];
  ChunkSums acc;
  acc.cur = cur0;
  acc.maxov = tally.max_overlap;
  detail::ContactBatch b;
  // One flat loop over the chunk's pairs (the owner array gives the first particle), with the
  // touching ones appended without a branch: b.pair[n] = p is always written, n advances
  // only for a contact. About 1 pair in 10 touches, so a branch on it, and on the end of each
  // particle's short row, would mispredict often.
  int p = pb;
  while (p < pe) {
    int n = 0;
    for (; p < pe; ++p) {
      const int i = owner[p];
      const int j = partner[p];
      const double* d = hn[shift[p]];
      const double* xi = xr + 4 * i;
      const double* xj = xr + 4 * j;
      const double dx = xi[0] - xj[0] - d[0];
      const double dy = xi[1] - xj[1] - d[1];
      const double dz = xi[2] - xj[2] - d[2];
      const double rsq = dx * dx + dy * dy + dz * dz;
      const double radsum = xi[3] + xj[3];
      const int in = !(rsq >= radsum * radsum);
      if constexpr (Friction) {
        // Separated (in = 0) after touching: zero the history; only pairs that touched can
        // hold one, so the common case writes nothing. One compare, rarely true.
        if (static_cast<int>(touch[p]) > in) {
          touch[p] = 0;
          hist[3 * p] = 0.0;
          hist[3 * p + 1] = 0.0;
          hist[3 * p + 2] = 0.0;
        }
      }
      b.pair[n] = p;
      n += in;
      if (n == detail::kContactBatch) {
        ++p;
        break;
      }
    }
    if (n == 0) break;
    b.n = n;
    ProcessBatch<Friction, Sample>(a, law, hn, eval, b, jlimit, f, t, acc);
  }
  acc.FinishParticle<Friction>(f, t);
  for (int k = 0; k < 9; ++k) tally.vir[k] += acc.vir[k];
  tally.contacts += acc.contacts;
  tally.max_overlap = acc.maxov;
}

using PairFn = void (*)(const KernelArgs&, int, int, int, int, double*, double*, KernelTally&,
                        detail::ContactBatchFn);

template <bool F, bool V>
PairFn SelectSampled(bool sample, bool update) {
  if (sample) return update ? &PairRange<F, V, true, true> : &PairRange<F, V, true, false>;
  return update ? &PairRange<F, V, false, true> : &PairRange<F, V, false, false>;
}

PairFn SelectKernel(bool friction, bool full, bool sample, bool update) {
  if (friction) {
    return full ? SelectSampled<true, true>(sample, update)
                : SelectSampled<true, false>(sample, update);
  }
  return full ? SelectSampled<false, true>(sample, update)
              : SelectSampled<false, false>(sample, update);
}

// What the second half kick and the affine remap read and write.
struct FinishArgs {
  const double* f;
  const double* t;
  double* x;
  double* c;
  double* w;
  const double* dtfm;
  const double* dtir;
  double em[9];  // exp(L dt), row-major
};

// Second half kick (velocity Verlet) and, in the peculiar mode, the affine remap
// x <- exp(L dt) x of fix deform remap x, for particles [ib, ie) whose forces are final.
template <bool Friction, bool Kick, bool Remap>
void FinishRange(const FinishArgs& a, int ib, int ie) {
  const double* __restrict f = a.f;
  const double* __restrict t = a.t;
  double* __restrict x = a.x;
  double* __restrict c = a.c;
  double* __restrict w = a.w;
  const double* __restrict dtfm = a.dtfm;
  const double* __restrict dtir = a.dtir;
  double em[9];
  for (int q = 0; q < 9; ++q) em[q] = a.em[q];
  for (int i = ib; i < ie; ++i) {
    if constexpr (Kick) {
      const double k = dtfm[i];
      c[3 * i] += k * f[3 * i];
      c[3 * i + 1] += k * f[3 * i + 1];
      c[3 * i + 2] += k * f[3 * i + 2];
      if constexpr (Friction) {
        const double kr = dtir[i];
        w[3 * i] += kr * t[3 * i];
        w[3 * i + 1] += kr * t[3 * i + 1];
        w[3 * i + 2] += kr * t[3 * i + 2];
      }
    }
    if constexpr (Remap) {
      const double px = x[3 * i], py = x[3 * i + 1], pz = x[3 * i + 2];
      x[3 * i] = em[0] * px + em[1] * py + em[2] * pz;
      x[3 * i + 1] = em[3] * px + em[4] * py + em[5] * pz;
      x[3 * i + 2] = em[6] * px + em[7] * py + em[8] * pz;
    }
  }
}

using FinishFn = void (*)(const FinishArgs&, int, int);

template <bool F>
FinishFn SelectFinishFor(bool kick, bool remap) {
  if (kick) return remap ? &FinishRange<F, true, true> : &FinishRange<F, true, false>;
  return remap ? &FinishRange<F, false, true> : nullptr;
}

// nullptr when there is nothing to do (the set-up pass).
FinishFn SelectFinish(bool friction, bool kick, bool remap) {
  return friction ? SelectFinishFor<true>(kick, remap) : SelectFinishFor<false>(kick, remap);
}

}  // namespace

using detail::Raw;
using detail::ShiftVector;

// The pair kernel's arguments for the current state (each thread makes its own copy).
detail::KernelArgs System::MakeKernelArgs() {
  Impl& m = *impl_;
  KernelArgs a;
  a.xr = m.xr.data()->v;
  a.c = Raw(particles_.velocity);
  a.w = Raw(particles_.spin);
  a.mass = particles_.mass.data();
  a.first = m.nfirst.data();
  a.owner = m.nowner.data();
  a.partner = m.npartner.data();
  a.shift = m.nshift.data();
  a.touch = m.ntouch.data();
  a.hist = m.nhist.data();
  for (int s = 0; s < 27; ++s) {
    const Eigen::Vector3d hn = h_ * ShiftVector(s).cast<double>();
    for (int k = 0; k < 3; ++k) a.hn[s][k] = hn[k];
  }
  for (int r = 0; r < 3; ++r)
    for (int q = 0; q < 3; ++q) a.l[3 * r + q] = l_(r, q);
  const ContactParameters& cp = options_.contact;
  a.kn = cp.kn;
  a.kt = cp.kt;
  a.gamma_n = cp.gamma_n;
  a.gamma_t = cp.gamma_t;
  a.mu = cp.mu_s;
  a.dt = options_.dt;
  return a;
}

// Pair kernel and the second half kick / affine remap. Called by every thread of the team
// (or serially with threads = 1); the worksharing directives bind to the caller's region.
void System::ForcePass(bool sample, bool update, bool kick, bool remap) {
  Impl& m = *impl_;
  const int n = Size();
  const KernelArgs a = MakeKernelArgs();
  const bool friction = options_.contact.Frictional();
  const PairFn kernel =
      SelectKernel(friction, options_.contact_velocity == ContactVelocity::kFull, sample, update);
  const detail::ContactBatchFn eval =
      detail::SelectContactBatch(friction, options_.contact_velocity == ContactVelocity::kFull,
                                 update, constitutive::GetKernelIsa());
  double* f = Raw(particles_.force);
  double* t = Raw(particles_.torque);
  FinishArgs fa{f,
                t,
                Raw(particles_.position),
                Raw(particles_.velocity),
                Raw(particles_.spin),
                m.dtfm.data(),
                m.dtir.data(),
                {}};
  for (int r = 0; r < 3; ++r)
    for (int q = 0; q < 3; ++q) fa.em[3 * r + q] = m.exp_ldt(r, q);
  const FinishFn finish = SelectFinish(friction, kick, remap);
  const int nt = options_.threads;
  // f and t are zero on entry (zeroed by the caller).
  if (nt == 1) {
    kernel(a, 0, m.nfirst[n], 0, n, f, t, m.tallies[0], eval);
    if (finish != nullptr) finish(fa, 0, n);
    return;
  }
  // Threads: chunk k owns particles [tbegin[k], tbegin[k+1]) and writes nothing else. Its near
  // pairs are computed with both particles updated when j is in the chunk too, with only i
  // updated otherwise; its mirror pairs (the pairs of earlier chunks that reach into it, see
  // System::Impl) then update its own particles. No buffers and no reduction, and the result
  // depends only on options_.threads (the partition), not on the team size.
  KernelArgs mirror = a;
  mirror.owner = m.mowner.data();
  mirror.partner = m.mpartner.data();
  mirror.shift = m.mshift.data();
  mirror.touch = m.mtouch.data();
  mirror.hist = m.mhist.data();
  const PairFn mirror_kernel =
      SelectKernel(friction, options_.contact_velocity == ContactVelocity::kFull, false, update);
  const int tid = omp_get_thread_num();
  const int nth = omp_get_num_threads();
  for (int k = tid; k < nt; k += nth) {
    const int ib = m.tbegin[k], ie = m.tbegin[k + 1];
    kernel(a, m.nfirst[ib], m.nfirst[ie], ib, ie, f, t, m.tallies[k], eval);
    // Counted once, by the chunk of i: the mirrors' contacts and virial are not tallied.
    KernelTally again;
    mirror_kernel(mirror, m.mfirst[k], m.mfirst[k + 1], ib, std::numeric_limits<int>::min(), f, t,
                  again, eval);
  }
  if (finish == nullptr) return;
    // The kick reads nothing of other chunks, but their kernels read this chunk's velocities.
#pragma omp barrier
  for (int k = tid; k < nt; k += nth) finish(fa, m.tbegin[k], m.tbegin[k + 1]);
}

}  // namespace lode::dem
