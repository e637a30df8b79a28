// DEM engine: options, construction (random initial state), cell and flow setters,
// diagnostics and state I/O. The step, lists, force pass and stress sampling are in the files
// that system_impl.hpp lists.
// Reference: docs/dem_engine.md and docs/reference/dem_methods.md §1 (contact law), §1.7
// (integrator order), §2.6 and §3 (deforming cell, peculiar velocities), §4 (stress), §5
// (neighbour list), §8 (initial state).
#include "lode/dem/system.hpp"

#include "lode/constitutive/file_io.hpp"
#include "lode/dem/cell.hpp"
#include "lode/dem/rng.hpp"
#include "system_impl.hpp"

#include <omp.h>
#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <exception>
#include <fstream>
#include <istream>
#include <limits>
#include <ostream>
#include <sstream>
#include <utility>

namespace lode::dem {
namespace {

constexpr double kPi = 3.14159265358979323846;

std::string StepMessage(std::int64_t step, const std::string& what) {
  std::ostringstream os;
  os << "DEM blow-up at step " << step << ": " << what;
  return os.str();
}

// --- binary state I/O helpers ---
template <class T>
void Put(std::ostream& out, const T& v) {
  out.write(reinterpret_cast<const char*>(&v), sizeof(T));
}
template <class T>
void Get(std::istream& in, T& v) {
  in.read(reinterpret_cast<char*>(&v), sizeof(T));
  if (!in) throw std::runtime_error("DEM state: truncated input");
}
template <class T>
void PutVec(std::ostream& out, const std::vector<T>& v) {
  const std::uint64_t n = v.size();
  Put(out, n);
  if (n)
    out.write(reinterpret_cast<const char*>(v.data()), static_cast<std::streamsize>(n * sizeof(T)));
}
template <class T>
void GetVec(std::istream& in, std::vector<T>& v) {
  std::uint64_t n = 0;
  Get(in, n);
  if (n > (std::uint64_t{1} << 40)) throw std::runtime_error("DEM state: corrupt array size");
  v.resize(n);
  if (n) in.read(reinterpret_cast<char*>(v.data()), static_cast<std::streamsize>(n * sizeof(T)));
  if (!in) throw std::runtime_error("DEM state: truncated input");
}
constexpr char kMagic[8] = {'L', 'O', 'D', 'E', 'D', 'E', 'M', '1'};

}  // namespace

using detail::FillPacked;
using detail::ScatterNearHistory;

const char* ToString(ContactVelocity mode) {
  return mode == ContactVelocity::kFull ? "full" : "peculiar";
}

bool ParseContactVelocity(const std::string& text, ContactVelocity* mode) {
  if (text == "peculiar") {
    *mode = ContactVelocity::kPeculiar;
    return true;
  }
  if (text == "full") {
    *mode = ContactVelocity::kFull;
    return true;
  }
  return false;
}

BlowUpError::BlowUpError(std::int64_t step, const std::string& what)
    : std::runtime_error(StepMessage(step, what)), step_(step) {}

bool SystemOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& msg) {
    if (error) *error = msg;
    return false;
  };
  if (particles < 2) return fail("particles must be >= 2");
  if (!(volume_fraction > 0.0 && volume_fraction < 0.74))
    return fail("volume_fraction must be in (0, 0.74)");
  if (!(diameter_min > 0.0 && diameter_max >= diameter_min))
    return fail("diameters must satisfy 0 < diameter_min <= diameter_max");
  if (!(density > 0.0)) return fail("density must be positive");
  if (!(std::abs(cell_shape.determinant()) > 0.0)) return fail("cell_shape must be invertible");
  if (!(dt > 0.0) || !std::isfinite(dt)) return fail("dt must be positive");
  if (!(skin > 0.0)) return fail("skin must be positive");
  if (threads < 1) return fail("threads must be >= 1");
  if (!(max_overlap > 0.0)) return fail("max_overlap must be positive");
  if (!(relax_max_overlap > 0.0)) return fail("relax_max_overlap must be positive");
  std::string e;
  if (!contact.IsValid(&e)) return fail(e);
  return true;
}

System::~System() = default;
System::System(System&&) noexcept = default;
System& System::operator=(System&&) noexcept = default;

System::System(const SystemOptions& options) : options_(options), impl_(std::make_unique<Impl>()) {
  std::string err;
  if (!options_.IsValid(&err)) throw std::invalid_argument("SystemOptions: " + err);
  const int n = options_.particles;
  particles_.Resize(static_cast<std::size_t>(n));
  double vsum = 0.0;
  for (int i = 0; i < n; ++i) {
    const double u =
        CounterRng::Uniform(options_.seed, RngPurpose::kDiameter, static_cast<std::uint64_t>(i));
    const double d = options_.diameter_min + (options_.diameter_max - options_.diameter_min) * u;
    const double rr = 0.5 * d;
    particles_.id[i] = i;
    particles_.radius[i] = rr;
    particles_.mass[i] = 4.0 * kPi / 3.0 * rr * rr * rr * options_.density;
    vsum += kPi / 6.0 * d * d * d;
  }
  const double volume = vsum / options_.volume_fraction;
  const double shape_vol = std::abs(options_.cell_shape.determinant());
  h_ = options_.cell_shape * std::cbrt(volume / shape_vol);
  for (int i = 0; i < n; ++i) {
    Eigen::Vector3d s;
    for (int k = 0; k < 3; ++k)
      s[k] = CounterRng::Uniform(options_.seed, RngPurpose::kPosition,
                                 static_cast<std::uint64_t>(i), static_cast<std::uint64_t>(k));
    particles_.position[i] = h_ * s;
  }
  // The relaxation runs on one thread, so the initial state does not depend on `threads`.
  const int threads = options_.threads;
  options_.threads = 1;
  Initialize();
  // Relax the overlaps of the random placement (docs/reference/dem_methods.md §8): overdamped
  // frictionless descent x += alpha F/kn with a per-iteration displacement cap, until max overlap <
  // tol.
  impl_->check_overlap = false;
  const double alpha = 0.1 / options_.contact.kn;
  const double cap = 0.05;
  int it = 0;
  for (; it < options_.relax_max_iterations; ++it) {
    // Static cell: rebuild when a particle moved more than skin/2 since the last build.
    double umax2 = 0.0;
    for (int i = 0; i < n; ++i)
      umax2 = std::max(
          umax2, (particles_.position[i] - Eigen::Map<const Eigen::Vector3d>(&impl_->x0[3 * i]))
                     .squaredNorm());
    if (2.0 * std::sqrt(umax2) > options_.skin) impl_->need_rebuild = true;
    SetupForces(false);  // velocities are zero: pure Hookean repulsion
    if (impl_->max_overlap < options_.relax_max_overlap) break;
    for (int i = 0; i < n; ++i) {
      Eigen::Vector3d dx = alpha * particles_.force[i];
      const double norm = dx.norm();
      if (norm > cap) dx *= cap / norm;
      particles_.position[i] += dx;
    }
  }
  if (it >= options_.relax_max_iterations)
    throw std::runtime_error("DEM initial state: overlap relaxation did not converge");
  for (int i = 0; i < n; ++i) {
    particles_.velocity[i].setZero();
    particles_.spin[i].setZero();
  }
  options_.threads = threads;
  Initialize();
  std::fill(impl_->hist.begin(), impl_->hist.end(), 0.0);
  std::fill(impl_->nhist.begin(), impl_->nhist.end(), 0.0);
  impl_->check_overlap = true;
  impl_->need_rebuild = true;
  SetupForces(false);
}

System::System(const SystemOptions& options, Particles particles, const Eigen::Matrix3d& h)
    : options_(options), particles_(std::move(particles)), h_(h), impl_(std::make_unique<Impl>()) {
  std::string err;
  if (!options_.contact.IsValid(&err)) throw std::invalid_argument("SystemOptions: " + err);
  if (!(options_.dt > 0.0) || !(options_.skin > 0.0) || options_.threads < 1 ||
      !(options_.max_overlap > 0.0))
    throw std::invalid_argument("SystemOptions: dt, skin, max_overlap must be > 0, threads >= 1");
  if (particles_.Size() < 2) throw std::invalid_argument("System needs at least 2 particles");
  options_.particles = static_cast<int>(particles_.Size());
  Initialize();
  SetupForces(false);
}

void System::Initialize() {
  const std::size_t n = particles_.Size();
  double rmax = 0.0, rmin = std::numeric_limits<double>::max();
  for (std::size_t i = 0; i < n; ++i) {
    rmax = std::max(rmax, particles_.radius[i]);
    rmin = std::min(rmin, particles_.radius[i]);
    if (!(particles_.radius[i] > 0.0) || !(particles_.mass[i] > 0.0))
      throw std::invalid_argument("particles need positive radius and mass");
  }
  impl_->rlist = 2.0 * rmax + options_.skin;
  impl_->rmin = rmin;
  impl_->overlap_bound = options_.max_overlap * 2.0 * rmin;
  impl_->x0.assign(3 * n, 0.0);
  impl_->xs.assign(3 * n, 0.0);
  impl_->xr.assign(n, PackedParticle{});
  FillPacked(particles_, impl_->xr);
  impl_->unear.assign(static_cast<std::size_t>(options_.threads), 0.0);
  const bool near = options_.near_skin > 0.0;
  impl_->watch_reach = near ? 2.0 * rmax + options_.near_skin : impl_->rlist;
  impl_->watch_skin = near ? options_.near_skin : options_.skin;
  impl_->need_rebuild = true;
  impl_->need_near = true;
  impl_->exp_ldt = MatrixExponential(l_ * options_.dt);
}

double System::Volume() const {
  return std::abs(h_.determinant());
}

double System::VolumeFraction() const {
  double v = 0.0;
  for (double r : particles_.radius) v += 4.0 * kPi / 3.0 * r * r * r;
  return v / Volume();
}

double System::Cutoff() const {
  return impl_->rlist;
}

void System::SetCell(const Eigen::Matrix3d& h, bool remap_positions) {
  if (remap_positions) {
    const Eigen::Matrix3d f = h * h_.inverse();
    for (auto& x : particles_.position) x = f * x;
  }
  h_ = h;
  impl_->need_rebuild = true;
}

void System::SetVelocityGradient(const Eigen::Matrix3d& l) {
  l_ = l;
  impl_->exp_ldt = MatrixExponential(l_ * options_.dt);
}

void System::ScaleIsotropic(double s) {
  h_ *= s;
  for (auto& x : particles_.position) x *= s;
}

void System::ChangeBasis(const Eigen::Matrix3i& m) {
  if (!IsUnimodular(m)) throw std::invalid_argument("change_basis: M is not unimodular");
  if (m == Eigen::Matrix3i::Identity()) return;
  const Eigen::Matrix3d md = m.cast<double>();
  const Eigen::Matrix3d minv_d = md.inverse();
  Eigen::Matrix3i minv;
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) minv(a, b) = static_cast<int>(std::lround(minv_d(a, b)));
  h_ = h_ * md;
  // Unwrapped x + H_old n = x + H_new M^-1 n.
  for (auto& img : particles_.image) img = minv * img;
  impl_->need_rebuild = true;
  ++counters_.basis_changes;
}

// ------------------------------------------------------------------------------------------
double System::KineticEnergy() const {
  double ke = 0.0;
  for (int i = 0; i < Size(); ++i) {
    const double mi = particles_.mass[i], ri = particles_.radius[i];
    ke += 0.5 * mi * particles_.velocity[i].squaredNorm() +
          0.2 * mi * ri * ri * particles_.spin[i].squaredNorm();
  }
  return ke;
}

double System::MaxOverlap() const {
  return impl_->max_overlap;
}

double System::Coordination() const {
  return 2.0 * static_cast<double>(impl_->contacts) / std::max(1, Size());
}

Eigen::Vector3d System::TotalMomentum() const {
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  for (int i = 0; i < Size(); ++i) p += particles_.mass[i] * particles_.velocity[i];
  return p;
}

// ------------------------------------------------------------------------------------------
void System::SaveState(std::ostream& out) const {
  const Impl& m = *impl_;
  out.write(kMagic, sizeof(kMagic));
  const std::uint32_t version = 2;  // 2: near list (SystemOptions::near_skin)
  Put(out, version);
  const std::int32_t threads = options_.threads;
  Put(out, threads);
  Put(out, options_.dt);
  Put(out, options_.skin);
  Put(out, options_.contact);
  const std::int32_t mode = static_cast<std::int32_t>(options_.contact_velocity);
  Put(out, mode);
  Put(out, step_);
  Put(out, h_);
  Put(out, l_);
  Put(out, counters_);
  Put(out, stress_);
  PutVec(out, particles_.id);
  PutVec(out, particles_.radius);
  PutVec(out, particles_.mass);
  PutVec(out, particles_.position);
  PutVec(out, particles_.velocity);
  PutVec(out, particles_.spin);
  PutVec(out, particles_.force);
  PutVec(out, particles_.torque);
  PutVec(out, particles_.image);
  PutVec(out, m.first);
  PutVec(out, m.partner);
  PutVec(out, m.shift);
  if (m.near_valid) {
    std::vector<double> merged = m.hist;
    ScatterNearHistory(m.nslot, m.nhist, merged);
    PutVec(out, merged);
  } else {
    PutVec(out, m.hist);
  }
  PutVec(out, m.x0);
  Put(out, m.h0);
  Put(out, m.h0inv);
  const std::uint8_t pending = m.need_rebuild ? 1 : 0;
  Put(out, pending);
  PutVec(out, m.tbegin);
  // Near list and its reference: the list triggers of a resumed run must fire on the same
  // steps as in the uninterrupted one (a Verlet rebuild re-sorts the particles).
  PutVec(out, m.nfirst);
  PutVec(out, m.npartner);
  PutVec(out, m.nslot);
  PutVec(out, m.nshift);
  PutVec(out, m.ntouch);
  PutVec(out, m.xs);
  Put(out, m.hs_inv);
  const std::uint8_t near_pending = m.need_near ? 1 : 0;
  Put(out, near_pending);
  const std::uint8_t near_valid = m.near_valid ? 1 : 0;
  Put(out, near_valid);
  Put(out, m.contacts);
  Put(out, m.max_overlap);
  Put(out, m.vir);
  if (!out) throw std::runtime_error("DEM state: write failed");
}

void System::LoadState(std::istream& in) {
  Impl& m = *impl_;
  char magic[8];
  in.read(magic, sizeof(magic));
  if (!in || std::memcmp(magic, kMagic, sizeof(kMagic)) != 0)
    throw std::runtime_error("DEM state: not a lode DEM state file");
  std::uint32_t version = 0;
  Get(in, version);
  if (version != 2) throw std::runtime_error("DEM state: unsupported version");
  std::int32_t threads = 0, mode = 0;
  Get(in, threads);
  double dt = 0, skin = 0;
  Get(in, dt);
  Get(in, skin);
  ContactParameters cp;
  Get(in, cp);
  Get(in, mode);
  if (dt != options_.dt || skin != options_.skin || cp.mu_s != options_.contact.mu_s ||
      cp.kn != options_.contact.kn || mode != static_cast<std::int32_t>(options_.contact_velocity))
    throw std::runtime_error("DEM state: saved with different dt/skin/contact options");
  Get(in, step_);
  Get(in, h_);
  Get(in, l_);
  Get(in, counters_);
  Get(in, stress_);
  GetVec(in, particles_.id);
  GetVec(in, particles_.radius);
  GetVec(in, particles_.mass);
  GetVec(in, particles_.position);
  GetVec(in, particles_.velocity);
  GetVec(in, particles_.spin);
  GetVec(in, particles_.force);
  GetVec(in, particles_.torque);
  GetVec(in, particles_.image);
  options_.particles = static_cast<int>(particles_.Size());
  Initialize();  // sizes buffers, r_list, exp(L dt)
  GetVec(in, m.first);
  GetVec(in, m.partner);
  GetVec(in, m.shift);
  GetVec(in, m.hist);
  GetVec(in, m.x0);
  Get(in, m.h0);
  Get(in, m.h0inv);
  std::uint8_t pending = 0;
  Get(in, pending);
  std::vector<int> tbegin;
  GetVec(in, tbegin);
  GetVec(in, m.nfirst);
  GetVec(in, m.npartner);
  GetVec(in, m.nslot);
  GetVec(in, m.nshift);
  GetVec(in, m.ntouch);
  GetVec(in, m.xs);
  Get(in, m.hs_inv);
  std::uint8_t near_pending = 0, near_valid = 0;
  Get(in, near_pending);
  Get(in, near_valid);
  Get(in, m.contacts);
  Get(in, m.max_overlap);
  Get(in, m.vir);
  m.need_rebuild = pending != 0;
  m.need_near = near_pending != 0 || m.need_rebuild;
  const int n = Size();
  if (m.xs.size() != 3 * static_cast<std::size_t>(n) || m.ntouch.size() != m.npartner.size() ||
      m.nslot.size() != m.npartner.size() || m.nshift.size() != m.npartner.size())
    throw std::runtime_error("DEM state: corrupt near list");
  m.near_valid = near_valid != 0;
  detail::FillOwners(m.nfirst, m.nowner);
  m.nhist.assign(3 * m.nslot.size(), 0.0);
  for (std::size_t k = 0; k < m.nslot.size(); ++k) {
    if (m.nslot[k] < 0 || 3 * static_cast<std::size_t>(m.nslot[k]) >= m.hist.size())
      throw std::runtime_error("DEM state: corrupt near list");
    for (int q = 0; q < 3; ++q) m.nhist[3 * k + q] = m.hist[3 * m.nslot[k] + q];
  }
  if (threads == options_.threads && !m.need_rebuild) {
    m.tbegin = tbegin;
    m.BuildMirrorList(options_.threads);  // derived from the near list and the partition
  } else if (!m.need_rebuild) {
    m.need_rebuild = true;  // different thread count: fresh partition (not bit-identical)
  }
  const double dtf = 0.5 * options_.dt;
  m.dtfm.resize(static_cast<std::size_t>(n));
  m.dtir.resize(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    m.dtfm[i] = dtf / particles_.mass[i];
    m.dtir[i] = dtf / 0.4 / (particles_.radius[i] * particles_.radius[i] * particles_.mass[i]);
  }
}

void System::SaveState(const std::string& path) const {
  std::ostringstream out(std::ios::binary);
  SaveState(out);
  io::WriteFileAtomic(path, out.str());
}

void System::LoadState(const std::string& path) {
  std::istringstream in(io::ReadFile(path, io::kMaxCheckpointBytes, "DEM state file"),
                        std::ios::binary);
  LoadState(in);
}

}  // namespace lode::dem
