// The time step of the DEM engine (velocity Verlet of LAMMPS `fix nve/sphere` with the
// deforming cell of `fix deform`; order in lode/dem/system.hpp), Run(), and the set-up force
// pass. docs/conventions.md §3, docs/dem_engine.md.
#include "lode/dem/system.hpp"

#include "lode/dem/cell.hpp"
#include "system_impl.hpp"

#include <omp.h>
#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <exception>
#include <limits>
#include <sstream>
#include <vector>

namespace lode::dem {

using detail::FillPacked;
using detail::Raw;

namespace {

// What the drift reads and writes (step 1-2 of System::step).
struct DriftArgs {
  double* x;
  double* c;
  double* w;
  double* f;
  double* tq;
  double* xr;
  const double* dtfm;
  const double* dtir;
  const double* xs;
  double fs[9];  // F of the near-list trigger (current H times the reference's inverse)
  double lm[9];  // velocity gradient, row-major
  double dt;
};

// Half kick with the old forces, drift, zeroed forces and torques, packed positions, and the
// largest squared displacement from the affine map of the near-list reference (NaN -> inf) of
// particles [ib, ie). Specialised like the pair kernel, with unaliased pointers.
template <bool Friction, bool Full>
double DriftRange(const DriftArgs& a, int ib, int ie) {
  double* __restrict x = a.x;
  double* __restrict c = a.c;
  double* __restrict w = a.w;
  double* __restrict f = a.f;
  double* __restrict tq = a.tq;
  double* __restrict xr = a.xr;
  const double* __restrict dtfm = a.dtfm;
  const double* __restrict dtir = a.dtir;
  const double* __restrict xs = a.xs;
  const double dt = a.dt;
  double fs[9], lm[9];
  for (int q = 0; q < 9; ++q) {
    fs[q] = a.fs[q];
    lm[q] = a.lm[q];
  }
  double un = 0.0;
  for (int i = ib; i < ie; ++i) {
    const double k = dtfm[i];
    double cx = c[3 * i] + k * f[3 * i];
    double cy = c[3 * i + 1] + k * f[3 * i + 1];
    double cz = c[3 * i + 2] + k * f[3 * i + 2];
    // The force pass accumulates the new forces in place: zero them here, where they are in
    // cache anyway.
    f[3 * i] = f[3 * i + 1] = f[3 * i + 2] = 0.0;
    if constexpr (Friction) {
      const double kr = dtir[i];
      w[3 * i] += kr * tq[3 * i];
      w[3 * i + 1] += kr * tq[3 * i + 1];
      w[3 * i + 2] += kr * tq[3 * i + 2];
      tq[3 * i] = tq[3 * i + 1] = tq[3 * i + 2] = 0.0;
    }
    double px = x[3 * i], py = x[3 * i + 1], pz = x[3 * i + 2];
    if constexpr (Full) {
      // Lab velocity c + L x is what moves the particle (LAMMPS remap v integrates it); the
      // peculiar velocity then loses L c dt (exact for simple shear, where L^2 = 0).
      const double vx = cx + (lm[0] * px + lm[1] * py + lm[2] * pz);
      const double vy = cy + (lm[3] * px + lm[4] * py + lm[5] * pz);
      const double vz = cz + (lm[6] * px + lm[7] * py + lm[8] * pz);
      px += dt * vx;
      py += dt * vy;
      pz += dt * vz;
      const double dcx = lm[0] * cx + lm[1] * cy + lm[2] * cz;
      const double dcy = lm[3] * cx + lm[4] * cy + lm[5] * cz;
      const double dcz = lm[6] * cx + lm[7] * cy + lm[8] * cz;
      cx -= dt * dcx;
      cy -= dt * dcy;
      cz -= dt * dcz;
    } else {
      px += dt * cx;
      py += dt * cy;
      pz += dt * cz;
    }
    c[3 * i] = cx;
    c[3 * i + 1] = cy;
    c[3 * i + 2] = cz;
    x[3 * i] = px;
    x[3 * i + 1] = py;
    x[3 * i + 2] = pz;
    xr[4 * i] = px;
    xr[4 * i + 1] = py;
    xr[4 * i + 2] = pz;
    const double bx = xs[3 * i], by = xs[3 * i + 1], bz = xs[3 * i + 2];
    const double ux = px - (fs[0] * bx + fs[1] * by + fs[2] * bz);
    const double uy = py - (fs[3] * bx + fs[4] * by + fs[5] * bz);
    const double uz = pz - (fs[6] * bx + fs[7] * by + fs[8] * bz);
    double u2 = ux * ux + uy * uy + uz * uz;
    if (!(u2 < 1e300)) u2 = std::numeric_limits<double>::infinity();  // NaN -> inf
    un = std::max(un, u2);
  }
  return un;
}

using DriftFn = double (*)(const DriftArgs&, int, int);

DriftFn SelectDrift(bool friction, bool full) {
  if (friction) return full ? &DriftRange<true, true> : &DriftRange<true, false>;
  return full ? &DriftRange<false, true> : &DriftRange<false, false>;
}

}  // namespace

// One step (order in the header comment). With threads > 1 the whole step is ONE parallel
// region: drift, the (rare, serial) list builds, the pair kernel into per-thread buffers, and
// the fixed-order buffer reduction fused with the second kick. At these sizes a step takes
// 0.05-0.5 ms, so forking the team once per step instead of once per loop matters.
void System::Step(bool sample_stress) {
  Impl& m = *impl_;
  const int n = Size();
  const double dt = options_.dt;
  const bool full = options_.contact_velocity == ContactVelocity::kFull;
  const bool friction = options_.contact.Frictional();

  // 1-2: half kick with the old forces, drift, displacements relative to the affine map of
  // the near-list build reference (docs/reference/dem_methods.md §5.3; the Verlet list itself only
  // has to be valid when the near list is built from it, so it is checked then).
  const Eigen::Matrix3d fnear = h_ * m.hs_inv;
  DriftArgs drift_args{Raw(particles_.position),
                       Raw(particles_.velocity),
                       Raw(particles_.spin),
                       Raw(particles_.force),
                       Raw(particles_.torque),
                       m.xr.data()->v,
                       m.dtfm.data(),
                       m.dtir.data(),
                       m.xs.data(),
                       {},
                       {},
                       dt};
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) {
      drift_args.fs[3 * a + b] = fnear(a, b);
      drift_args.lm[3 * a + b] = l_(a, b);
    }
  const DriftFn drift = SelectDrift(friction, full);
  const int nt = options_.threads;
  const bool remap = !full && !l_.isZero(0.0);
  m.tallies.assign(static_cast<std::size_t>(nt), KernelTally{});
  std::vector<double>& unear = m.unear;
  std::fill(unear.begin(), unear.end(), 0.0);
  std::exception_ptr error;
  bool failed = false;
#pragma omp parallel num_threads(nt) if (nt > 1)
  {
    const int tid = omp_get_thread_num();
    const int nth = omp_get_num_threads();
    double un = 0.0;
    // Each thread drifts the particles of its chunks of the force pass (tbegin), so that a
    // particle's data stays in the cache of the core that writes it; an equal split before the
    // first list build.
    const bool chunked = m.tbegin.size() == static_cast<std::size_t>(nt) + 1 && m.tbegin[nt] == n;
    for (int ck = tid; ck < nt; ck += nth) {
      const int ib = chunked ? m.tbegin[ck] : static_cast<int>(std::int64_t{n} * ck / nt);
      const int ie = chunked ? m.tbegin[ck + 1] : static_cast<int>(std::int64_t{n} * (ck + 1) / nt);
      un = std::max(un, drift(drift_args, ib, ie));
    }
    unear[static_cast<std::size_t>(tid)] = un;
#pragma omp barrier
#pragma omp single
    {
      try {
        const double unear2 = *std::max_element(unear.begin(), unear.end());
        if (!(unear2 < 1e300))
          throw BlowUpError(step_ + 1, "non-finite particle position or velocity");
        // 3: list trigger 2 max|u| + ||F - I||_F reach > skin: a pair can have closed its gap
        // by at most 2 max|u| (non-affine) plus ||F - I|| |r| (affine). For the Verlet list
        // |r| <= r_list; a pair left out of the near list had |r| >= R_i + R_j + near_skin at
        // its build, and the largest such |r| that can reach contact within near_skin is
        // bounded by 2 R_max + near_skin. With the near list off, the reference is the Verlet
        // list's own (watch_skin = skin).
        const double affine = (fnear - Eigen::Matrix3d::Identity()).norm() * m.watch_reach;
        if (2.0 * std::sqrt(unear2) + affine > m.watch_skin) {
          if (options_.near_skin > 0.0) {
            m.need_near = true;
            if (!VerletListValid()) m.need_rebuild = true;
          } else {
            m.need_rebuild = true;
          }
        }
        if (m.need_rebuild) RebuildList();  // serial and rare; here to save a barrier
      } catch (...) {
        error = std::current_exception();
        failed = true;
      }
    }
    // Every thread reads the shared flag after the barrier of the single above, and it only
    // changes inside build_near_list after all threads have entered it.
    if (!failed && m.need_near) BuildNearList();
    // 4-6: forces, second half kick and the affine position remap, fused.
    if (!failed) ForcePass(sample_stress, true, true, remap);
  }
  if (failed) std::rethrow_exception(error);
  CollectTallies(sample_stress);

  // 6: cell update (fix deform end_of_step): H <- exp(L dt) H (positions were remapped in the
  // fused pass in the peculiar mode, LAMMPS remap x).
  if (!l_.isZero(0.0)) {
    h_ = m.exp_ldt * h_;
    if (options_.cell_policy == CellPolicy::kLeesEdwards) {
      const Eigen::Matrix3i flip = LeesEdwardsFlip(h_);
      if (flip != Eigen::Matrix3i::Identity()) ChangeBasis(flip);
    }
  }
  ++step_;
  ++counters_.steps;
  counters_.particle_steps += n;
  if (m.check_overlap && m.max_overlap > m.overlap_bound) {
    std::ostringstream os;
    os << "overlap " << m.max_overlap << " exceeds the bound " << m.overlap_bound
       << " (max_overlap " << options_.max_overlap << " of the smallest diameter)";
    throw BlowUpError(step_, os.str());
  }
  // 7: stress sample.
  if (sample_stress) FillStress();
}

void System::Run(std::int64_t n, std::int64_t sample_every, bool sample_last) {
  for (std::int64_t k = 0; k < n; ++k) {
    const std::int64_t next = step_ + 1;
    const bool sample =
        (sample_every > 0 && next % sample_every == 0) || (sample_last && k == n - 1);
    Step(sample);
  }
}

void System::SetupForces(bool sample_stress) {
  Impl& m = *impl_;
  // Callers may have moved particles by hand: positions are re-read and the near list rebuilt.
  m.need_near = true;
  FillPacked(particles_, m.xr);
  m.tallies.assign(static_cast<std::size_t>(options_.threads), KernelTally{});
  if (m.need_rebuild) RebuildList();
  // The force pass accumulates in place (Step() zeroes them during the drift).
  std::fill(particles_.force.begin(), particles_.force.end(), Eigen::Vector3d::Zero());
  std::fill(particles_.torque.begin(), particles_.torque.end(), Eigen::Vector3d::Zero());
#pragma omp parallel num_threads(options_.threads) if (options_.threads > 1)
  {
    BuildNearList();  // need_near was set above
    ForcePass(sample_stress, false, false, false);
  }
  CollectTallies(sample_stress);
  if (sample_stress) FillStress();
}

}  // namespace lode::dem
