// Stress sampling of the DEM engine: the force-pass tallies (virial, contacts, largest
// overlap) gathered over the thread chunks, and the stress sample (kinetic + virial parts,
// docs/conventions.md §2-3).
#include "lode/dem/system.hpp"

#include "system_impl.hpp"

#include <algorithm>

namespace lode::dem {

void System::CollectTallies(bool sample) {
  Impl& m = *impl_;
  m.contacts = 0;
  m.max_overlap = 0.0;
  m.vir.setZero();
  for (const KernelTally& tl : m.tallies) {
    m.contacts += tl.contacts;
    m.max_overlap = std::max(m.max_overlap, tl.max_overlap);
    if (sample)
      for (int r = 0; r < 3; ++r)
        for (int q = 0; q < 3; ++q) m.vir(r, q) += tl.vir[3 * r + q];
  }
}
void System::FillStress() {
  const int n = Size();
  const double v = Volume();
  Eigen::Matrix3d kin = Eigen::Matrix3d::Zero();
  double ke = 0.0;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d& c = particles_.velocity[i];
    const double mi = particles_.mass[i];
    kin += mi * c * c.transpose();
    const double ri = particles_.radius[i];
    ke += 0.5 * mi * c.squaredNorm() + 0.5 * 0.4 * mi * ri * ri * particles_.spin[i].squaredNorm();
  }
  stress_.step = step_;
  stress_.volume = v;
  stress_.kinetic = kin / v;
  stress_.virial = impl_->vir / v;
  stress_.total = stress_.kinetic + stress_.virial;
  stress_.contacts = impl_->contacts;
  stress_.coordination = 2.0 * static_cast<double>(impl_->contacts) / n;
  stress_.max_overlap = impl_->max_overlap;
  stress_.kinetic_energy = ke;
  ++counters_.stress_samples;
}

}  // namespace lode::dem
