#pragma once
// Private to the DEM engine's sources: the state the engine's parts share (System::Impl: the
// neighbour and near lists with their histories, thread partition and buffers, integrator
// factors, last force-pass tallies) and the pair kernel's argument block. The parts:
//   system.cpp          options, construction, cell and flow setters, diagnostics, state I/O
//   integrator.cpp      the step (velocity Verlet + deforming cell), run, set-up pass
//   neighbor_list.cpp   Verlet list (bins, spatial sort, history remap) and near list
//   force_pass.cpp      the pair loop over the near list, thread buffers and reduction
//   contact_law.hpp     the contact law evaluated per touching pair (inline)
//   stress_sampling.cpp force-pass tallies and the stress sample
#include "lode/dem/system.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <vector>

namespace lode::dem {

// Everything the pair kernel reads, as raw pointers (no virtual calls, no allocation per pair).
namespace detail {
struct KernelArgs {
  const double* xr;  // x, y, z, R per particle (one 32-byte load per neighbour)
  const double* c;
  const double* w;
  const double* mass;
  const int* first;  // near list, CSR by first particle
  const int* owner;  // first particle of each near pair (the CSR row, for flat loops)
  const int* partner;
  const unsigned char* shift;
  unsigned char* touch;  // per near pair: 1 if its history may be non-zero
  double* hist;          // per near pair (near-list order)
  double hn[27][3];      // H n for the 27 image shifts, current cell
  double l[9];           // velocity gradient, row-major (full contact-velocity mode)
  double kn, kt, gamma_n, gamma_t, mu, dt;
};

// Per-chunk results of one force pass.
struct KernelTally {
  double vir[9] = {0, 0, 0, 0, 0, 0, 0, 0, 0};
  std::int64_t contacts = 0;
  double max_overlap = 0.0;
};

// Integer image shift n in {-1,0,1}^3 <-> index 0..26.
inline int ShiftIndex(int nx, int ny, int nz) {
  return (nx + 1) + 3 * (ny + 1) + 9 * (nz + 1);
}
inline Eigen::Vector3i ShiftVector(int s) {
  return {s % 3 - 1, (s / 3) % 3 - 1, s / 9 - 1};
}

inline double* Raw(Vec3Array& v) {
  return v.empty() ? nullptr : v.data()->data();
}

// Positions and radii packed per particle for the pair kernel's neighbour loads.
struct alignas(32) PackedParticle {
  double v[4];
  Eigen::Vector3d Position() const { return {v[0], v[1], v[2]}; }
};
// Copies the near-list histories back to their Verlet-list slots.
inline void ScatterNearHistory(const std::vector<int>& nslot, const std::vector<double>& nhist,
                               std::vector<double>& hist) {
  for (std::size_t k = 0; k < nslot.size(); ++k)
    for (int q = 0; q < 3; ++q) hist[3 * static_cast<std::size_t>(nslot[k]) + q] = nhist[3 * k + q];
}

// The first particle of each pair of a CSR list (owner[k] = i for first[i] <= k < first[i+1]).
inline void FillOwners(const std::vector<int>& first, std::vector<int>& owner) {
  owner.resize(first.empty() ? 0 : static_cast<std::size_t>(first.back()));
  for (std::size_t i = 0; i + 1 < first.size(); ++i)
    for (int k = first[i]; k < first[i + 1]; ++k)
      owner[static_cast<std::size_t>(k)] = static_cast<int>(i);
}

inline void FillPacked(const Particles& p, std::vector<PackedParticle>& xr) {
  for (std::size_t i = 0; i < p.Size(); ++i)
    xr[i] = {{p.position[i][0], p.position[i][1], p.position[i][2], p.radius[i]}};
}

}  // namespace detail

using detail::KernelTally;
using detail::PackedParticle;

// ------------------------------------------------------------------------------------------
struct System::Impl {
  // Half neighbour list (CSR by first particle), pair image shifts and contact histories in
  // list order (docs/dem_engine.md).
  std::vector<int> first;
  std::vector<int> partner;
  std::vector<unsigned char> shift;
  std::vector<double> hist;  // 3 per pair
  // Near list (SystemOptions::near_skin): the subset of the Verlet list the force pass visits,
  // in Verlet-list order (so force sums are in the same order as without it), and its build
  // reference.
  std::vector<int> nfirst, npartner, nslot;
  std::vector<int> nowner;  // first particle of each near pair (from nfirst)
  std::vector<unsigned char> nshift, ntouch, nkeep;
  std::vector<double> xs;
  // Histories of the near pairs, in near-list order (contiguous for the force pass). While the
  // near list is valid (near_valid) these are the current values; `hist` holds the rest.
  std::vector<double> nhist;
  bool near_valid = false;
  Eigen::Matrix3d hs_inv = Eigen::Matrix3d::Identity();
  bool need_near = true;
  // Per-step list trigger: reference xs / hs_inv, skin and reach of the near list, or of the
  // Verlet list when the near list is off.
  double watch_reach = 0.0, watch_skin = 0.0;
  std::vector<KernelTally> tallies;  // per thread chunk, last force pass
  std::vector<PackedParticle> xr;    // positions at the force pass and radii
  std::vector<double> unear;         // per-thread displacement maxima of the drift
  // Build reference.
  std::vector<double> x0;
  Eigen::Matrix3d h0 = Eigen::Matrix3d::Identity();
  Eigen::Matrix3d h0inv = Eigen::Matrix3d::Identity();
  bool need_rebuild = true;
  // Per-thread partition of the first particle index: chunk k owns particles
  // [tbegin[k], tbegin[k+1]) and is the only one to write their forces, torques, velocities and
  // positions (docs/dem_engine.md "Threads").
  std::vector<int> tbegin;
  // Threads > 1: the near pairs (i, j) whose j lies in a later chunk, mirrored into j's chunk as
  // (j, i) with the opposite shift and the opposite history, CSR by chunk (mfirst) and ordered by
  // owner. Each is computed on both sides, and each side writes only its own particle. The law
  // is exactly antisymmetric (r_ji = -r_ij, v_ji = -v_ij in every operation), so the mirror
  // history stays the exact negative of the primary one; the primary is the one saved.
  std::vector<int> mfirst, mowner, mpartner;
  std::vector<unsigned char> mshift, mtouch;
  std::vector<double> mhist;
  // Rebuilds the mirror pairs from the near list and tbegin (neighbor_list.cpp); empty with
  // one chunk.
  void BuildMirrorList(int threads);
  // Integrator factors (LAMMPS nve/sphere: dtf/m and dtf/(0.4 R^2 m)).
  std::vector<double> dtfm, dtir;
  Eigen::Matrix3d exp_ldt = Eigen::Matrix3d::Identity();
  double rlist = 0.0, rmin = 0.0, overlap_bound = 0.0;
  bool check_overlap = true;
  // Last force pass.
  std::int64_t contacts = 0;
  double max_overlap = 0.0;
  Eigen::Matrix3d vir = Eigen::Matrix3d::Zero();
};

}  // namespace lode::dem
