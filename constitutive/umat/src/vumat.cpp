// Abaqus/Explicit-style VUMAT entry point for lode's tensorial mu(I, theta) law: a block of
// nblock points per call, run through the C ABI's array update (LinkedModel::UpdateArrays, the
// vectorised kernels); docs/reference/fem_interfaces.md §1.2, docs/linking.md "Explicit FEM".
//
// Conventions at this boundary (Abaqus/Explicit):
//   * arrays are (nblock, ncomp), column-major: component c of point k is a[k + nblock c];
//   * symmetric components 11, 22, 33, 12, 23, 31 (NDIR = 3, NSHR = 3) or 11, 22, 33, 12
//     (NDIR = 3, NSHR = 1: plane strain, axisymmetric); strain-increment shears are TENSOR
//     components (not engineering, unlike the UMAT); stress and strain in the corotational
//     basis, which an isotropic law needs nothing for;
//   * no tangent and no PNEWDT: a failed point keeps its old stress (and is reported once on
//     stderr); the internal and inelastic energies per unit mass are advanced.
//
// PROPS: layout 1 as in the UMAT (abaqus_common.hpp), plus
//   PROPS(6) optional shear modulus G >= 0 for the elastic response of Abaqus's data-check
//            call (0 or absent: G = 0.6 K, Poisson's ratio 1/4).
// The data check (stepTime = totalTime = 0, fictitious strains to estimate the wave speed)
// and a zero time increment get that elastic response, sigma_new = sigma_old + K tr(de) 1 +
// 2 G dev(de): the law has no elastic stiffness of its own, and D = de/dt is undefined at
// dt = 0. lanneal = 1 (annealing) returns the old stress.
//
// Each step: D = strainInc/dt, P_n = -tr(stressOld)/3, P_{n+1} = P_n - K tr(D) dt, stressNew =
// T(D, P_{n+1}) (LinkedModel's update: the same bits as the UMAT's and the C ABI's).
// Energies by the midpoint rule: enerInternNew = enerInternOld + (sigma_old + sigma_new)/2 :
// de / density; enerInelasNew the same with the deviators (the law's deviatoric work is all
// dissipated; the difference is the volumetric, elastic part).
// STATEV (optional; the first min(NSTATEV, 2) are written): point status (0 ok, 1 at rest,
// 2 separated, -1 failed) and P_{n+1} (P_n at a failed point). The UMAT's diagnostics (I, mu,
// theta_D, eps_S) are not written: they would cost a second evaluation per point.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <string>

#include "abaqus_common.hpp"
#include "linking_kernel.hpp"

namespace {

using lode::abaqus::ReportOnce;

constexpr double kInvSqrt2 = 0.70710678118654752440;
// VUMAT component c -> (i, j) of the symmetric tensor (11, 22, 33, 12, 23, 31).
constexpr int kI[6] = {0, 1, 2, 0, 1, 2};
constexpr int kJ[6] = {0, 1, 2, 1, 2, 0};
// and -> the Mandel index of the law's stress (xx, yy, zz, xy, xz, yz)
constexpr int kMandel[6] = {0, 1, 2, 3, 5, 4};

struct Block {
  int nblock, ncomp, nstatev;
  const double* density;
  const double* strain_inc;
  const double* stress_old;
  const double* ener_intern_old;
  const double* ener_inelas_old;
  double* stress_new;
  double* state_new;
  double* ener_intern_new;
  double* ener_inelas_new;

  double OldS(int k, int c) const { return stress_old[k + nblock * c]; }
  double De(int k, int c) const { return strain_inc[k + nblock * c]; }
  double& NewS(int k, int c) const { return stress_new[k + nblock * c]; }

  // Point k keeps its old stress and energies; state (status, P) when asked for.
  void Keep(int k, int status, double pressure) const {
    for (int c = 0; c < ncomp; ++c) NewS(k, c) = OldS(k, c);
    ener_intern_new[k] = ener_intern_old[k];
    ener_inelas_new[k] = ener_inelas_old[k];
    State(k, status, pressure);
  }
  void State(int k, int status, double pressure) const {
    if (nstatev >= 1) state_new[k] = status;
    if (nstatev >= 2) state_new[k + nblock] = pressure;
  }
  double PressureOld(int k) const { return -(OldS(k, 0) + OldS(k, 1) + OldS(k, 2)) / 3.0; }

  // The energies of point k from its old and new stress (midpoint rule, per unit mass).
  void Energies(int k) const {
    double w = 0.0;
    for (int c = 0; c < ncomp; ++c) {
      w += (c < 3 ? 0.5 : 1.0) * (OldS(k, c) + NewS(k, c)) * De(k, c);  // shears count twice
    }
    const double tr_de = De(k, 0) + De(k, 1) + De(k, 2);
    const double p_mid = 0.5 * (PressureOld(k) - (NewS(k, 0) + NewS(k, 1) + NewS(k, 2)) / 3.0);
    const double w_dev = w + p_mid * tr_de;  // dev(sigma):de = sigma:de + P tr(de)
    const double rho = density[k];
    const bool ok = rho > 0.0 && std::isfinite(rho);
    ener_intern_new[k] = ener_intern_old[k] + (ok ? w / rho : 0.0);
    ener_inelas_new[k] = ener_inelas_old[k] + (ok ? w_dev / rho : 0.0);
  }
};

void KeepAll(const Block& b, int status) {
  for (int k = 0; k < b.nblock; ++k) b.Keep(k, status, b.PressureOld(k));
}

// sigma_new = sigma_old + K tr(de) 1 + 2 G dev(de) (tensor shears: 2 G de_ij).
void Elastic(const Block& b, double bulk, double shear) {
  for (int k = 0; k < b.nblock; ++k) {
    const double tr = b.De(k, 0) + b.De(k, 1) + b.De(k, 2);
    for (int c = 0; c < b.ncomp; ++c) {
      const double dev = c < 3 ? b.De(k, c) - tr / 3.0 : b.De(k, c);
      b.NewS(k, c) = b.OldS(k, c) + (c < 3 ? bulk * tr : 0.0) + 2.0 * shear * dev;
    }
    b.Energies(k);
    b.State(k, 0, -(b.NewS(k, 0) + b.NewS(k, 1) + b.NewS(k, 2)) / 3.0);
  }
}

void VumatImpl(const Block& b, int ndir, int nshr, int nprops, int lanneal, double step_time,
               double total_time, double dt, const double* props) {
  using lode::linking::PointStatus;
  const int failed = static_cast<int>(PointStatus::kFailed);
  if (b.nblock <= 0) return;
  if (ndir != 3 || (nshr != 3 && nshr != 1)) {
    ReportOnce("NDIR = " + std::to_string(ndir) + ", NSHR = " + std::to_string(nshr) +
                   ": only NDIR = 3 with NSHR = 3 (3D) or 1 (plane strain, axisymmetric) is "
                   "supported",
               "vumat");
    KeepAll(b, failed);
    return;
  }
  if (const std::string why = lode::abaqus::CheckProps(props, nprops); !why.empty()) {
    ReportOnce(why, "vumat");
    KeepAll(b, failed);
    return;
  }
  const double bulk = props[2];
  const double g_in = nprops >= 6 ? props[5] : 0.0;
  if (!(g_in >= 0.0) || !std::isfinite(g_in)) {
    ReportOnce("PROPS(6) (data-check shear modulus) must be finite and >= 0", "vumat");
    KeepAll(b, failed);
    return;
  }
  if (lanneal == 1) {
    KeepAll(b, 0);
    return;
  }
  if ((step_time == 0.0 && total_time == 0.0) || !(dt > 0.0)) {
    Elastic(b, bulk, g_in > 0.0 ? g_in : 0.6 * bulk);
    return;
  }
  const lode::abaqus::CachedModel cached = lode::abaqus::FindModel(props, nprops);
  if (!cached.model) {
    ReportOnce(cached.error, "vumat");
    KeepAll(b, failed);
    return;
  }
  // Blocks of kChunk points through the array update (scratch on the stack, 19 KB).
  constexpr int kChunk = 128;
  double rates[9 * kChunk], pressures[kChunk], stresses[6 * kChunk];
  int status[kChunk];
  for (int k0 = 0; k0 < b.nblock; k0 += kChunk) {
    const int m = std::min(kChunk, b.nblock - k0);
    for (int j = 0; j < m; ++j) {
      const int k = k0 + j;
      double* d = rates + 9 * j;
      std::fill(d, d + 9, 0.0);
      for (int c = 0; c < b.ncomp; ++c) {
        const double v = b.De(k, c) / dt;  // (as the UMAT: D = DSTRAN / DTIME)
        d[3 * kI[c] + kJ[c]] = v;
        d[3 * kJ[c] + kI[c]] = v;
      }
      pressures[j] = b.PressureOld(k);
    }
    std::size_t first = 0;
    std::string why;
    const std::size_t n_failed =
        cached.model->UpdateArrays(static_cast<std::size_t>(m), rates, dt, bulk, pressures,
                                   stresses, nullptr, 1.0, status, &first, &why);
    if (n_failed > 0) {
      ReportOnce(why +
                     " (the point keeps its old stress; further failures of this kind are "
                     "not reported)",
                 "vumat");
    }
    for (int j = 0; j < m; ++j) {
      const int k = k0 + j;
      if (status[j] == failed) {
        b.Keep(k, failed, b.PressureOld(k));
        continue;
      }
      for (int c = 0; c < b.ncomp; ++c) {
        const double s = stresses[6 * j + kMandel[c]];
        b.NewS(k, c) = c < 3 ? s : kInvSqrt2 * s;
      }
      b.Energies(k);
      b.State(k, status[j], pressures[j]);
    }
  }
}

}  // namespace

// Abaqus/Explicit VUMAT argument list (double precision); gfortran passes CMNAME's length as a
// trailing size_t. Arguments the law does not need are unnamed.
extern "C" __attribute__((visibility("default"))) void vumat_(
    const int* nblock, const int* ndir, const int* nshr, const int* nstatev, const int* /*nfieldv*/,
    const int* nprops, const int* lanneal, const double* step_time, const double* total_time,
    const double* dt, const char* /*cmname*/, const double* /*coord_mp*/,
    const double* /*char_length*/, const double* props, const double* density,
    const double* strain_inc, const double* /*rel_spin_inc*/, const double* /*temp_old*/,
    const double* /*stretch_old*/, const double* /*defgrad_old*/, const double* /*field_old*/,
    const double* stress_old, const double* /*state_old*/, const double* ener_intern_old,
    const double* ener_inelas_old, const double* /*temp_new*/, const double* /*stretch_new*/,
    const double* /*defgrad_new*/, const double* /*field_new*/, double* stress_new,
    double* state_new, double* ener_intern_new, double* ener_inelas_new,
    std::size_t /*cmname_len*/) noexcept {
  const Block b{*nblock,    *ndir + *nshr, *nstatev,        density,
                strain_inc, stress_old,    ener_intern_old, ener_inelas_old,
                stress_new, state_new,     ener_intern_new, ener_inelas_new};
  try {
    VumatImpl(b, *ndir, *nshr, *nprops, *lanneal, *step_time, *total_time, *dt, props);
  } catch (const std::exception& e) {
    ReportOnce(std::string("internal error: ") + e.what(), "vumat");
    if (*ndir + *nshr <= 6) KeepAll(b, static_cast<int>(lode::linking::PointStatus::kFailed));
  } catch (...) {
    ReportOnce("internal error: unknown exception", "vumat");
    if (*ndir + *nshr <= 6) KeepAll(b, static_cast<int>(lode::linking::PointStatus::kFailed));
  }
}
