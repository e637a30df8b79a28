#pragma once
// lode::dem::System — the DEM engine: polydisperse frictional spheres in a general periodic
// cell H that deforms with a streaming velocity gradient L (docs/conventions.md §3;
// docs/reference/dem_methods.md §1, §2.6, §3, §4, §5, §8).
//
// Step (LAMMPS `fix nve/sphere` + `fix deform` order, dem_methods.md §1.7):
//   1. half kick  c += F/m dt/2, omega += T/I dt/2            (old forces)
//   2. drift      peculiar mode: x += c dt
//                 full mode:     x += (c + L x) dt, then c -= L c dt   (lab velocity constant
//                                during the drift, as LAMMPS `remap v`; exact for simple shear)
//   3. neighbour-list check / rebuild (wraps particles, remaps histories, applies pending basis
//      changes)
//   4. forces and torques (history incremented), virial if this step samples stress
//   5. half kick with the new forces
//   6. cell update  H <- exp(L dt) H; peculiar mode also remaps positions x <- exp(L dt) x
//      (LAMMPS `remap x`); then the Lees-Edwards flip policy (if on) may change the basis.
//   7. stress sample (kinetic part from the final peculiar velocities) if requested.
//
// Velocities are stored as PECULIAR velocities c = v_lab - L x. Contact relative velocity:
//   ContactVelocity::kPeculiar  v_ij = c_i - c_j              (paper default, `remap x`)
//   ContactVelocity::kFull      v_ij = c_i - c_j + L r_ij      (`remap v`)
//
// Threads: OpenMP over `threads` threads; a half neighbour list with per-thread force/torque
// buffers reduced in a fixed order, so a run is bit-reproducible for a given seed and thread
// count (not across thread counts).

#include "lode/dem/contact.hpp"
#include "lode/dem/particles.hpp"
#include "lode/dem/stress.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <iosfwd>
#include <memory>
#include <stdexcept>
#include <string>

namespace lode::dem {

namespace detail {
struct KernelArgs;  // the pair kernel's arguments (system.cpp)
}  // namespace detail

enum class ContactVelocity { kPeculiar, kFull };
const char* ToString(ContactVelocity mode);
// Parses "peculiar" / "full"; returns false on anything else.
bool ParseContactVelocity(const std::string& text, ContactVelocity* mode);

// What the engine does about the cell shape at the end of each step.
enum class CellPolicy {
  kNone,         // nothing: the caller (e.g. GKR code) calls ChangeBasis() itself
  kLeesEdwards,  // flip tilts back into [-1/2, 1/2] (LeesEdwardsFlip, cell.hpp)
};

// Thrown when the state blows up (NaN/Inf, or an overlap beyond SystemOptions::max_overlap).
// what() names the step; Step() gives it too.
class BlowUpError : public std::runtime_error {
 public:
  BlowUpError(std::int64_t step, const std::string& what);
  std::int64_t Step() const { return step_; }

 private:
  std::int64_t step_;
};

struct SystemOptions {
  // --- random initial state (dem_methods.md §8), used by System(const SystemOptions&) ---
  int particles = 1000;
  std::uint64_t seed = 1;
  double volume_fraction = 0.52;
  double diameter_min = 0.9;
  double diameter_max = 1.1;
  double density = 1.0;  // material density rho (m/a^3): m = rho pi d^3 / 6
  // Shape of the initial cell (columns = lattice vectors); it is rescaled to the volume that
  // gives `volume_fraction`. Identity = cube. GKR runs pass the l0 rotated cube here.
  Eigen::Matrix3d cell_shape = Eigen::Matrix3d::Identity();
  // Overlaps of the random placement are relaxed (frictionless, overdamped) until the largest
  // overlap is below this (in units of a), then velocities, spins and histories are zero.
  double relax_max_overlap = 1e-3;
  int relax_max_iterations = 200000;

  // --- model and numerics ---
  ContactParameters contact;  // kn = kt = 1, gamma_n 0.5, gamma_t 0.25, mu_s 0
  ContactVelocity contact_velocity = ContactVelocity::kPeculiar;
  double dt = 0.02;
  double skin = 0.25;  // Verlet skin (a); list cutoff = 2 R_max + skin
  // Second-level ("near") list: the pairs of the Verlet list closer than R_i + R_j +
  // near_skin, rebuilt from the Verlet list whenever the displacements since its last build
  // could have closed near_skin (same affine-aware test as the Verlet list). The force pass
  // runs over the near list only, so a dense packing with few contacts does not pay for the
  // ~6 listed neighbours per particle every step. Pure performance device: the forces are
  // bit-identical with and without it (the skipped pairs contribute nothing). 0 disables it.
  double near_skin = 0.03;
  int threads = 1;
  CellPolicy cell_policy = CellPolicy::kLeesEdwards;
  // Blow-up bound: an overlap larger than this fraction of the smaller diameter of the pair
  // (checked on every step) stops the run with BlowUpError.
  double max_overlap = 0.25;
  // Re-sort particles spatially (by neighbour bin) at list rebuilds.
  bool spatial_sort = true;

  bool IsValid(std::string* error) const;
};

// Counters and timings (for particle-steps/s and cost reports).
struct EngineCounters {
  std::int64_t steps = 0;           // steps advanced since construction/load (== step count)
  std::int64_t particle_steps = 0;  // sum over steps of N
  std::int64_t list_builds = 0;
  std::int64_t basis_changes = 0;  // ChangeBasis() calls that were not the identity
  std::int64_t stress_samples = 0;
  std::int64_t listed_pairs = 0;  // pairs in the current half list
  std::int64_t near_builds = 0;   // near-list builds (SystemOptions::near_skin)
  std::int64_t near_pairs = 0;    // pairs in the current near list
};

class System {
 public:
  // Random initial state at options.volume_fraction, overlaps relaxed (dem_methods.md §8).
  explicit System(const SystemOptions& options);
  // Given particles (e.g. from a LAMMPS data file) in cell h. `particles.velocity` are
  // PECULIAR velocities; force/torque are recomputed (SetupForces()). Options' random-state
  // fields are ignored. Positions need not be wrapped.
  System(const SystemOptions& options, Particles particles, const Eigen::Matrix3d& h);
  ~System();
  System(System&&) noexcept;
  System& operator=(System&&) noexcept;
  System(const System&) = delete;
  System& operator=(const System&) = delete;

  const SystemOptions& Options() const { return options_; }
  int Size() const { return static_cast<int>(particles_.Size()); }
  // Read access to particle arrays (index order changes at spatial sorts; use `id`).
  const Particles& GetParticles() const { return particles_; }
  // Mutable access for set-up (e.g. giving spins); call SetupForces() after changing
  // positions. Do not resize.
  Particles& MutableParticles() { return particles_; }

  // --- cell and flow ---
  const Eigen::Matrix3d& Cell() const { return h_; }
  double Volume() const;
  double VolumeFraction() const;
  // Replace the cell. remap_positions: x <- H_new H_old^-1 x (affine); velocities, spins and
  // histories are unchanged. Forces a list rebuild (cell must keep w_min > 2 r_list).
  void SetCell(const Eigen::Matrix3d& h, bool remap_positions = true);
  const Eigen::Matrix3d& VelocityGradient() const { return l_; }
  void SetVelocityGradient(const Eigen::Matrix3d& l);
  // Barostat: H <- s H and x <- s x about the origin; peculiar velocities unchanged.
  void ScaleIsotropic(double s);
  // Same lattice, new basis: H <- H M (M integer unimodular). Image counters map to M^-1 n,
  // particles are re-wrapped and the list rebuilt before the next force evaluation; contact
  // histories are untouched (they are keyed by particle ids). Throws std::invalid_argument if
  // M is not unimodular.
  void ChangeBasis(const Eigen::Matrix3i& m);
  CellPolicy GetCellPolicy() const { return options_.cell_policy; }
  void SetCellPolicy(CellPolicy p) { options_.cell_policy = p; }

  // --- dynamics ---
  // Advance one step (order in the header comment). sample_stress: tally the virial in this
  // step's force pass and store a StressSample (LastStress()). Throws BlowUpError.
  void Step(bool sample_stress = false);
  // n steps; samples stress on every `sample_every`-th step (0: never) counted from the current
  // step count (StepCount() % sample_every == 0 after the step), and always on the last step
  // if sample_last.
  void Run(std::int64_t n, std::int64_t sample_every = 0, bool sample_last = true);
  // Recompute forces/torques at the current state WITHOUT advancing time or incrementing
  // histories (LAMMPS "setup" pass, shearupdate = 0; the Coulomb spring reset still applies).
  // Optionally samples stress. Called by the constructors.
  void SetupForces(bool sample_stress = false);

  std::int64_t StepCount() const { return step_; }
  double Time() const { return static_cast<double>(step_) * options_.dt; }
  const StressSample& LastStress() const { return stress_; }
  const EngineCounters& Counters() const { return counters_; }
  // True when step 3 of the last Step()/setup rebuilt the neighbour list.
  bool RebuiltLastStep() const { return rebuilt_; }
  // Cheap diagnostics computed on demand (O(N) or O(pairs); not in the hot loop).
  double KineticEnergy() const;           // translational (peculiar) + rotational
  double MaxOverlap() const;              // over current contacts (last force evaluation)
  double Coordination() const;            // 2 * contacts / N (last force evaluation)
  Eigen::Vector3d TotalMomentum() const;  // sum m c
  double Cutoff() const;                  // list cutoff r_list = 2 R_max + skin

  // --- state (checkpoints) ---
  // Full binary state: particles (incl. forces, images), cell, L, step, neighbour list and
  // histories, build reference. Loading into a System built with the same options and
  // thread count continues bit-identically. load_state replaces particles and cell.
  void SaveState(std::ostream& out) const;
  void LoadState(std::istream& in);
  void SaveState(const std::string& path) const;
  void LoadState(const std::string& path);

  // Contact history of the pair (id_a, id_b) in the current list (zero vector if the pair is
  // not listed or not touching); the sign is that of the pair as stored (s_ab = -s_ba).
  Eigen::Vector3d History(std::int64_t id_a, std::int64_t id_b) const;

 private:
  struct Impl;
  void Initialize();
  detail::KernelArgs MakeKernelArgs();
  void ForcePass(bool sample, bool update, bool kick, bool remap);
  void CollectTallies(bool sample);
  void RebuildList();
  void BuildNearList();
  bool VerletListValid() const;
  void FillStress();
  SystemOptions options_;
  Particles particles_;
  Eigen::Matrix3d h_ = Eigen::Matrix3d::Identity();
  Eigen::Matrix3d l_ = Eigen::Matrix3d::Zero();
  std::int64_t step_ = 0;
  StressSample stress_;
  EngineCounters counters_;
  bool rebuilt_ = false;
  std::unique_ptr<Impl> impl_;
};

}  // namespace lode::dem
