// Neighbour lists of the DEM engine: the Verlet half list (wrap into the cell, bins in
// fractional coordinates, spatial sort by bin, integer image shifts, history remap), its
// validity test, the near list the force pass visits, and the history look-up by ids.
// docs/dem_engine.md.
#include "lode/dem/system.hpp"

#include "lode/dem/cell.hpp"
#include "system_impl.hpp"

#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace lode::dem {

using detail::FillPacked;
using detail::ScatterNearHistory;
using detail::ShiftIndex;
using detail::ShiftVector;

// Neighbour list build (docs/reference/dem_methods.md §5): wrap into the cell, optional spatial
// sort by bin, fractional-coordinate bins, half list with integer image shifts, history remap.
void System::RebuildList() {
  Impl& m = *impl_;
  const int n = Size();
  const Eigen::Vector3d widths = CellWidths(h_);
  if (widths.minCoeff() < 2.0 * m.rlist) {
    std::ostringstream os;
    os << "DEM cell too thin at step " << step_ << ": min width " << widths.minCoeff()
       << " < 2 r_list = " << 2.0 * m.rlist << " (change the basis or use more particles)";
    throw std::runtime_error(os.str());
  }
  const Eigen::Matrix3d hinv = h_.inverse();
  if (m.near_valid) ScatterNearHistory(m.nslot, m.nhist, m.hist);
  m.near_valid = false;
  // Old contacts with a non-zero history, as (old i, old j, s).
  struct OldContact {
    int i, j;
    double s[3];
  };
  std::vector<OldContact> old;
  if (options_.contact.Frictional() && !m.partner.empty()) {
    for (int i = 0; i + 1 < static_cast<int>(m.first.size()); ++i)
      for (int p = m.first[i]; p < m.first[i + 1]; ++p) {
        const double* s = &m.hist[3 * p];
        if (s[0] != 0.0 || s[1] != 0.0 || s[2] != 0.0)
          old.push_back({i, m.partner[p], {s[0], s[1], s[2]}});
      }
  }
  // Wrap into the cell: x -= H floor(s), image += floor(s).
  std::vector<double> frac(3 * static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    Eigen::Vector3d s = hinv * particles_.position[i];
    const Eigen::Vector3d fl = s.array().floor();
    if (!fl.isZero(0.0)) {
      particles_.position[i] -= h_ * fl;
      particles_.image[i] += fl.cast<int>();
      s = hinv * particles_.position[i];
    }
    for (int k = 0; k < 3; ++k) {
      double v = s[k];
      if (v < 0.0) v = 0.0;
      if (v >= 1.0) v = std::nextafter(1.0, 0.0);
      frac[3 * i + k] = v;
    }
  }
  int nb[3];
  bool use_bins = true;
  for (int k = 0; k < 3; ++k) {
    nb[k] = static_cast<int>(std::floor(widths[k] / m.rlist));
    if (nb[k] < 3) use_bins = false;
    nb[k] = std::min(nb[k], 1024);
  }
  std::vector<int> bin_of;
  std::vector<int> perm(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) perm[i] = i;
  std::vector<int> bin_start;
  if (use_bins) {
    const int nbins = nb[0] * nb[1] * nb[2];
    bin_of.resize(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) {
      const int bx = std::min(nb[0] - 1, static_cast<int>(frac[3 * i] * nb[0]));
      const int by = std::min(nb[1] - 1, static_cast<int>(frac[3 * i + 1] * nb[1]));
      const int bz = std::min(nb[2] - 1, static_cast<int>(frac[3 * i + 2] * nb[2]));
      bin_of[i] = bx + nb[0] * (by + nb[1] * bz);
    }
    // Counting sort by bin (stable).
    bin_start.assign(static_cast<std::size_t>(nbins) + 1, 0);
    for (int i = 0; i < n; ++i) ++bin_start[bin_of[i] + 1];
    for (int b = 0; b < nbins; ++b) bin_start[b + 1] += bin_start[b];
    std::vector<int> order(static_cast<std::size_t>(n));
    {
      std::vector<int> cursor(bin_start.begin(), bin_start.end() - 1);
      for (int i = 0; i < n; ++i) order[cursor[bin_of[i]]++] = i;
    }
    if (options_.spatial_sort) {
      perm = order;  // new index k holds old particle perm[k]
    }
  }
  const bool sorted = use_bins && options_.spatial_sort;
  std::vector<int> inv(static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k) inv[perm[k]] = k;
  if (sorted) {
    auto permute = [&](auto& arr) {
      auto tmp = arr;
      for (int k = 0; k < n; ++k) arr[k] = tmp[perm[k]];
    };
    permute(particles_.id);
    permute(particles_.radius);
    permute(particles_.mass);
    permute(particles_.position);
    permute(particles_.velocity);
    permute(particles_.spin);
    permute(particles_.force);
    permute(particles_.torque);
    permute(particles_.image);
    std::vector<double> tmp = frac;
    std::vector<int> tb = bin_of;
    for (int k = 0; k < n; ++k) {
      for (int q = 0; q < 3; ++q) frac[3 * k + q] = tmp[3 * perm[k] + q];
      bin_of[k] = tb[perm[k]];
    }
  }
  // Members of each bin in the (new) index order.
  std::vector<int> members;
  if (use_bins) {
    members.resize(static_cast<std::size_t>(n));
    std::vector<int> cursor(bin_start.begin(), bin_start.end() - 1);
    for (int k = 0; k < n; ++k) members[cursor[bin_of[k]]++] = k;
  }
  const double rl2 = m.rlist * m.rlist;
  m.first.assign(static_cast<std::size_t>(n) + 1, 0);
  m.partner.clear();
  m.shift.clear();
  auto consider = [&](int i, int j) {
    double ds[3];
    int sh[3];
    for (int q = 0; q < 3; ++q) {
      const double d = frac[3 * i + q] - frac[3 * j + q];
      sh[q] = static_cast<int>(std::lround(d));
      ds[q] = d - sh[q];
    }
    const Eigen::Vector3d r = h_ * Eigen::Vector3d(ds[0], ds[1], ds[2]);
    if (r.squaredNorm() < rl2) {
      // Stored shift n with r_ij = x_i - x_j - H n (positions are wrapped, x = H s).
      m.partner.push_back(j);
      m.shift.push_back(static_cast<unsigned char>(ShiftIndex(sh[0], sh[1], sh[2])));
    }
  };
  for (int i = 0; i < n; ++i) {
    m.first[i] = static_cast<int>(m.partner.size());
    if (use_bins) {
      const int b = bin_of[i];
      const int bx = b % nb[0], by = (b / nb[0]) % nb[1], bz = b / (nb[0] * nb[1]);
      for (int dz = -1; dz <= 1; ++dz)
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx) {
            const int cx = (bx + dx + nb[0]) % nb[0];
            const int cy = (by + dy + nb[1]) % nb[1];
            const int cz = (bz + dz + nb[2]) % nb[2];
            const int nbin = cx + nb[0] * (cy + nb[1] * cz);
            for (int q = bin_start[nbin]; q < bin_start[nbin + 1]; ++q) {
              const int j = members[q];
              if (j > i) consider(i, j);
            }
          }
    } else {
      for (int j = i + 1; j < n; ++j) consider(i, j);
    }
  }
  m.first[n] = static_cast<int>(m.partner.size());
  const std::size_t npairs = m.partner.size();
  m.hist.assign(3 * npairs, 0.0);
  // History remap (docs/reference/dem_methods.md §5.4): the same physical pair keeps its history
  // whatever its slot, orientation or image shift; s_ji = -s_ij.
  if (!old.empty()) {
    std::vector<int> bstart(static_cast<std::size_t>(n) + 1, 0);
    for (const auto& o : old) {
      ++bstart[inv[o.i] + 1];
      ++bstart[inv[o.j] + 1];
    }
    for (int k = 0; k < n; ++k) bstart[k + 1] += bstart[k];
    struct Entry {
      int partner;
      double s[3];
    };
    std::vector<Entry> entries(static_cast<std::size_t>(bstart[n]));
    std::vector<int> cursor(bstart.begin(), bstart.end() - 1);
    for (const auto& o : old) {
      const int a = inv[o.i], b = inv[o.j];
      entries[cursor[a]++] = {b, {o.s[0], o.s[1], o.s[2]}};
      entries[cursor[b]++] = {a, {-o.s[0], -o.s[1], -o.s[2]}};
    }
    for (int i = 0; i < n; ++i) {
      if (bstart[i] == bstart[i + 1]) continue;
      for (int p = m.first[i]; p < m.first[i + 1]; ++p)
        for (int e = bstart[i]; e < bstart[i + 1]; ++e)
          if (entries[e].partner == m.partner[p]) {
            for (int q = 0; q < 3; ++q) m.hist[3 * p + q] = entries[e].s[q];
            break;
          }
    }
  }
  // Build reference.
  for (int i = 0; i < n; ++i)
    for (int q = 0; q < 3; ++q) m.x0[3 * i + q] = particles_.position[i][q];
  m.h0 = h_;
  m.h0inv = hinv;
  m.need_rebuild = false;
  m.need_near = true;
  if (!(options_.near_skin > 0.0)) {
    m.xs = m.x0;
    m.hs_inv = hinv;
  }
  FillPacked(particles_, m.xr);  // wrapped and possibly re-sorted
  // Thread partition: balance listed pairs + particles.
  const int nt = options_.threads;
  m.tbegin.assign(static_cast<std::size_t>(nt) + 1, n);
  m.tbegin[0] = 0;
  {
    const double total = static_cast<double>(npairs + static_cast<std::size_t>(n));
    int k = 1;
    for (int i = 0; i < n && k < nt; ++i) {
      const double done = static_cast<double>(m.first[i + 1] + i + 1);
      while (k < nt && done >= total * k / nt) m.tbegin[k++] = i + 1;
    }
  }
  // Integrator factors follow the particle order.
  const double dtf = 0.5 * options_.dt;
  const double dtfrotate = dtf / 0.4;
  m.dtfm.resize(static_cast<std::size_t>(n));
  m.dtir.resize(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    m.dtfm[i] = dtf / particles_.mass[i];
    m.dtir[i] = dtfrotate / (particles_.radius[i] * particles_.radius[i] * particles_.mass[i]);
  }
  ++counters_.list_builds;
  counters_.listed_pairs = static_cast<std::int64_t>(npairs);
  rebuilt_ = true;
}

// The Verlet-list trigger (2 max|u| + ||F_rel - I||_F r_list > skin, u relative to the affine
// map of the build reference), evaluated when the near list is about to be rebuilt from it.
bool System::VerletListValid() const {
  const Impl& m = *impl_;
  const Eigen::Matrix3d frel = h_ * m.h0inv;
  double umax2 = 0.0;
  for (int i = 0; i < Size(); ++i) {
    const Eigen::Vector3d u =
        m.xr[i].Position() - frel * Eigen::Map<const Eigen::Vector3d>(&m.x0[3 * i]);
    umax2 = std::max(umax2, u.squaredNorm());
  }
  const double affine = (frel - Eigen::Matrix3d::Identity()).norm() * m.rlist;
  return 2.0 * std::sqrt(umax2) + affine <= options_.skin;
}

// Near list: the Verlet pairs within R_i + R_j + near_skin of each other now (all of them if
// near_skin <= 0). Left-out pairs are separated, so their history is zeroed here, as the force
// pass would have done (the invariant: a pair outside the near list has a zero history).
// Called by every thread of the team: a counting pass and a filling pass over the particles,
// shared between the threads, with the prefix sum in between.
void System::BuildNearList() {
  Impl& m = *impl_;
  const int n = Size();
  const double* xr = m.xr.data()->v;
  double hn[27][3];
  for (int s = 0; s < 27; ++s) {
    const Eigen::Vector3d v = h_ * ShiftVector(s).cast<double>();
    for (int k = 0; k < 3; ++k) hn[s][k] = v[k];
  }
  const double skin = options_.near_skin;
  const bool all = !(skin > 0.0);
  const bool friction = options_.contact.Frictional();
#pragma omp single
  {
    if (m.near_valid) ScatterNearHistory(m.nslot, m.nhist, m.hist);
    m.near_valid = false;
    m.nkeep.resize(m.partner.size());
    m.nfirst.assign(static_cast<std::size_t>(n) + 1, 0);
  }
  int* nfirst = m.nfirst.data();
  unsigned char* keep = m.nkeep.data();
#pragma omp for schedule(static)
  for (int i = 0; i < n; ++i) {
    const double xi = xr[4 * i], yi = xr[4 * i + 1], zi = xr[4 * i + 2], ri = xr[4 * i + 3];
    int count = 0;
    for (int p = m.first[i]; p < m.first[i + 1]; ++p) {
      const int j = m.partner[p];
      const double* d = hn[m.shift[p]];
      const double dx = xi - xr[4 * j] - d[0];
      const double dy = yi - xr[4 * j + 1] - d[1];
      const double dz = zi - xr[4 * j + 2] - d[2];
      const double reach = ri + xr[4 * j + 3] + skin;
      const bool in = all || dx * dx + dy * dy + dz * dz < reach * reach;
      keep[p] = in ? 1 : 0;
      count += in ? 1 : 0;
      if (!in && friction) m.hist[3 * p] = m.hist[3 * p + 1] = m.hist[3 * p + 2] = 0.0;
    }
    nfirst[i + 1] = count;
  }
#pragma omp single
  {
    for (int i = 0; i < n; ++i) nfirst[i + 1] += nfirst[i];
    const auto k = static_cast<std::size_t>(nfirst[n]);
    m.npartner.resize(k);
    m.nowner.resize(k);
    m.nslot.resize(k);
    m.nshift.resize(k);
    m.ntouch.resize(k);
    m.nhist.resize(3 * k);
  }
#pragma omp for schedule(static)
  for (int i = 0; i < n; ++i) {
    int k = nfirst[i];
    for (int p = m.first[i]; p < m.first[i + 1]; ++p) {
      if (!keep[p]) continue;
      const double* h = &m.hist[3 * p];
      m.npartner[k] = m.partner[p];
      m.nowner[k] = i;
      m.nslot[k] = p;
      m.nshift[k] = m.shift[p];
      m.ntouch[k] = (h[0] != 0.0 || h[1] != 0.0 || h[2] != 0.0) ? 1 : 0;
      for (int q = 0; q < 3; ++q) m.nhist[3 * k + q] = h[q];
      ++k;
    }
    if (!all)
      for (int q = 0; q < 3; ++q) m.xs[3 * i + q] = xr[4 * i + q];
  }
#pragma omp single
  {
    if (!all) m.hs_inv = h_.inverse();
    m.BuildMirrorList(options_.threads);
    m.near_valid = true;
    m.need_near = false;
    ++counters_.near_builds;
    counters_.near_pairs = nfirst[n];
  }
}

void System::Impl::BuildMirrorList(int threads) {
  mfirst.assign(static_cast<std::size_t>(threads) + 1, 0);
  mowner.clear();
  mpartner.clear();
  mshift.clear();
  mtouch.clear();
  mhist.clear();
  const int n = static_cast<int>(nfirst.size()) - 1;
  if (threads == 1 || n <= 0 || tbegin.size() != static_cast<std::size_t>(threads) + 1) return;
  // Near pairs (i, j) with j beyond the end of i's chunk, counted per second particle j, then
  // placed in order of j and, for one j, of the primary pair (a stable counting sort).
  std::vector<int> count(static_cast<std::size_t>(n) + 1, 0);
  for (int c = 0; c < threads; ++c) {
    const int end = tbegin[c + 1];
    for (int k = nfirst[tbegin[c]]; k < nfirst[end]; ++k)
      if (npartner[k] >= end) ++count[npartner[k] + 1];
  }
  for (int j = 0; j < n; ++j) count[j + 1] += count[j];
  const auto total = static_cast<std::size_t>(count[n]);
  mowner.resize(total);
  mpartner.resize(total);
  mshift.resize(total);
  mtouch.resize(total);
  mhist.resize(3 * total);
  for (int c = 0; c < threads; ++c) {
    const int end = tbegin[c + 1];
    for (int i = tbegin[c]; i < end; ++i)
      for (int k = nfirst[i]; k < nfirst[i + 1]; ++k) {
        const int j = npartner[k];
        if (j < end) continue;
        const auto q = static_cast<std::size_t>(count[j]++);
        mowner[q] = j;
        mpartner[q] = i;
        mshift[q] = static_cast<unsigned char>(26 - nshift[k]);  // ShiftIndex(-n)
        mtouch[q] = ntouch[k];
        for (int r = 0; r < 3; ++r) mhist[3 * q + r] = -nhist[3 * static_cast<std::size_t>(k) + r];
      }
  }
  // Chunk c's mirrors: owners in [tbegin[c], tbegin[c+1]).
  std::size_t q = 0;
  for (int c = 0; c < threads; ++c) {
    mfirst[c] = static_cast<int>(q);
    while (q < total && mowner[q] < tbegin[c + 1]) ++q;
  }
  mfirst[threads] = static_cast<int>(total);
}

Eigen::Vector3d System::History(std::int64_t id_a, std::int64_t id_b) const {
  const Impl& m = *impl_;
  int ia = -1, ib = -1;
  for (int i = 0; i < Size(); ++i) {
    if (particles_.id[i] == id_a) ia = i;
    if (particles_.id[i] == id_b) ib = i;
  }
  if (ia < 0 || ib < 0 || m.first.empty()) return Eigen::Vector3d::Zero();
  // Value of Verlet slot p, from the near list if it holds the pair.
  auto value = [&](int i, int p) -> Eigen::Vector3d {
    if (m.near_valid)
      for (int k = m.nfirst[i]; k < m.nfirst[i + 1]; ++k)
        if (m.nslot[k] == p) return {m.nhist[3 * k], m.nhist[3 * k + 1], m.nhist[3 * k + 2]};
    return {m.hist[3 * p], m.hist[3 * p + 1], m.hist[3 * p + 2]};
  };
  for (int p = m.first[ia]; p < m.first[ia + 1]; ++p)
    if (m.partner[p] == ib) return value(ia, p);
  for (int p = m.first[ib]; p < m.first[ib + 1]; ++p)
    if (m.partner[p] == ia) return -value(ib, p);
  return Eigen::Vector3d::Zero();
}

}  // namespace lode::dem
