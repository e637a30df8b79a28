// Abaqus/Standard-style UMAT entry point for lode's tensorial mu(I, theta) law
// (docs/reference/fem_interfaces.md §1.1, §1.8; full contract: docs/linking.md "Implicit FEM").
//
// Conventions at this boundary (Abaqus):
//   * components 11, 22, 33, 12, 13, 23 (NTENS = 6) or 11, 22, 33, 12 (NTENS = 4, plane strain
//     and axisymmetric); DSTRAN shears are engineering (gamma = 2 eps);
//   * DDSDDE(NTENS, NTENS) column-major, DDSDDE(i, j) = d STRESS(i) / d DSTRAN(j); it is not
//     symmetric in general (declare *USER MATERIAL, UNSYMM);
//   * failures are reported through PNEWDT (< 1: cut the increment), never by stopping.
//
// PROPS layout 1 (NPROPS >= 3):
//   PROPS(1) layout version, must be 1 (the model id/version slot)
//   PROPS(2) model slot k >= 0: the model JSON file is $LODE_UMAT_MODEL (k = 0) or
//            $LODE_UMAT_MODEL_<k> (k >= 1), loaded once per process and shared by all threads
//   PROPS(3) bulk modulus K >= 0 [stress]: P_{n+1} = P_n - K tr(DSTRAN), P_n = -tr(STRESS)/3
//   PROPS(4) optional grain diameter overriding the model file's (> 0; 0 = the file's)
//   PROPS(5) optional grain density overriding the model file's (> 0; 0 = the file's)
// STATEV (optional, the first min(NSTATV, 6) are written): I, mu = sqrt(J2(sigma))/P,
//   theta_D [rad], eps_S, point status (0 ok, 1 at rest, 2 separated), P.
//
// Why a bulk modulus: the law is T(D, P) with P given; an FEM code needs a volumetric
// response, or its tangent is singular. A linear K gives P from the volumetric strain and
// the volumetric row of DDSDDE (-K dT/dP (x) 1); the deviatoric part is (dT/dD)/DTIME with
// D = DSTRAN/DTIME. The deviatoric stress depends only on D and P, so no STATEV is needed.
#include <cstddef>
#include <string>

#include "abaqus_common.hpp"
#include "linking_kernel.hpp"

namespace {

using lode::abaqus::CachedModel;
using lode::abaqus::CheckProps;
using lode::abaqus::FindModel;
using lode::abaqus::ReportOnce;
using lode::linking::Mat3;
using lode::linking::Mat6;
using lode::linking::PointStatus;

// Volumetric-only stiffness K 1(x)1 on the direct block: what DDSDDE holds when the law gives
// none (failure, separation), so the host's Newton matrix stays regular.
void VolumetricDdsdde(double* ddsdde, int ntens, double bulk) {
  for (int j = 0; j < ntens; ++j) {
    for (int i = 0; i < ntens; ++i) ddsdde[i + ntens * j] = (i < 3 && j < 3) ? bulk : 0.0;
  }
}

void Fail(const std::string& message, double* pnewdt, double* ddsdde, int ntens, double bulk) {
  ReportOnce(message);
  if (ntens > 0 && ntens <= 6) VolumetricDdsdde(ddsdde, ntens, bulk);
  if (*pnewdt > 0.5) *pnewdt = 0.5;
}

void UmatImpl(double* stress, double* statev, double* ddsdde, double* sse, double* spd,
              const double* dstran, double dtime, int ndi, int nshr, int ntens, int nstatv,
              const double* props, int nprops, double* pnewdt) {
  if (ntens != 6 && ntens != 4) {
    Fail("NTENS = " + std::to_string(ntens) + " is not supported (6: 3D, 4: plane strain or " +
             "axisymmetric; plane stress needs NTENS = 3 and is not supported)",
         pnewdt, ddsdde, 0, 0.0);
    return;
  }
  const double bulk = nprops >= 3 ? props[2] : 0.0;
  if (ndi != 3 || nshr != ntens - 3) {
    Fail("NDI = " + std::to_string(ndi) + ", NSHR = " + std::to_string(nshr) +
             ": only NDI = 3 (3D, plane strain, axisymmetric) is supported",
         pnewdt, ddsdde, ntens, bulk);
    return;
  }
  if (const std::string why = CheckProps(props, nprops); !why.empty()) {
    Fail(why, pnewdt, ddsdde, ntens, 0.0);
    return;
  }
  const CachedModel cached = FindModel(props, nprops);
  if (!cached.model) {
    Fail(cached.error, pnewdt, ddsdde, ntens, bulk);
    return;
  }
  if (!(dtime > 0.0)) {
    // Zero time increment (e.g. an initial equilibrium call): D is undefined, so the stress
    // is returned unchanged with the volumetric stiffness only.
    VolumetricDdsdde(ddsdde, ntens, bulk);
    return;
  }

  // Strain increment, tensor form (engineering shears halved).
  Mat3 deps = Mat3::Zero();
  deps(0, 0) = dstran[0];
  deps(1, 1) = dstran[1];
  deps(2, 2) = dstran[2];
  deps(0, 1) = deps(1, 0) = 0.5 * dstran[3];
  if (ntens == 6) {
    deps(0, 2) = deps(2, 0) = 0.5 * dstran[4];
    deps(1, 2) = deps(2, 1) = 0.5 * dstran[5];
  }
  const double p_start = -(stress[0] + stress[1] + stress[2]) / 3.0;
  const lode::linking::PointUpdate u =
      cached.model->Update(deps / dtime, dtime, bulk, p_start, true);
  if (u.status == PointStatus::kFailed) {
    Fail(u.error, pnewdt, ddsdde, ntens, bulk);
    return;
  }

  // Abaqus index -> (i, j) of the tensor; identical order for the Mandel index.
  static constexpr int kI[6] = {0, 1, 2, 0, 0, 1};
  static constexpr int kJ[6] = {0, 1, 2, 1, 2, 2};
  const Mat3& t = u.stress;
  // Deviatoric dissipation of the step (everything deviatoric is viscous) and the stored
  // volumetric energy; both per unit volume.
  const Mat3 sigma = lode::constitutive::Deviator(t);
  *spd += (sigma.array() * deps.array()).sum();
  *sse = bulk > 0.0 && u.pressure > 0.0 ? u.pressure * u.pressure / (2.0 * bulk) : 0.0;
  for (int a = 0; a < ntens; ++a) stress[a] = t(kI[a], kJ[a]);

  if (u.status == PointStatus::kSeparated) {
    VolumetricDdsdde(ddsdde, ntens, bulk);
  } else {
    // Mandel dT/dD -> engineering dSTRESS/dDSTRAN: a shear stress row carries 1/sqrt2 (Mandel
    // stores sqrt2 sigma_12), a shear strain column 1/sqrt2 (Mandel sqrt2 eps_12 = gamma/sqrt2);
    // 1/DTIME from D = DSTRAN/DTIME.
    const Mat6& c = u.tangent;
    for (int b = 0; b < ntens; ++b) {
      const double wb = b < 3 ? 1.0 : 1.0 / lode::linking::kSqrt2;
      for (int a = 0; a < ntens; ++a) {
        const double wa = a < 3 ? 1.0 : 1.0 / lode::linking::kSqrt2;
        ddsdde[a + ntens * b] = c(a, b) * wa * wb / dtime;
      }
    }
  }

  const double diagnostics[6] = {u.diagnostics.inertial_number,
                                 u.diagnostics.mu_delivered,
                                 u.diagnostics.theta_d,
                                 u.diagnostics.shear_rate,
                                 static_cast<double>(static_cast<int>(u.status)),
                                 u.pressure};
  for (int k = 0; k < nstatv && k < 6; ++k) statev[k] = diagnostics[k];
}

}  // namespace

// Abaqus/Standard UMAT argument list; gfortran passes CMNAME's length as a trailing size_t.
extern "C" __attribute__((visibility("default"))) void umat_(
    double* stress, double* statev, double* ddsdde, double* sse, double* spd, double* /*scd*/,
    double* /*rpl*/, double* /*ddsddt*/, double* /*drplde*/, double* /*drpldt*/,
    const double* /*stran*/, const double* dstran, const double* /*time*/, const double* dtime,
    const double* /*temp*/, const double* /*dtemp*/, const double* /*predef*/,
    const double* /*dpred*/, const char* /*cmname*/, const int* ndi, const int* nshr,
    const int* ntens, const int* nstatv, const double* props, const int* nprops,
    const double* /*coords*/, const double* /*drot*/, double* pnewdt, const double* /*celent*/,
    const double* /*dfgrd0*/, const double* /*dfgrd1*/, const int* /*noel*/, const int* /*npt*/,
    const int* /*layer*/, const int* /*kspt*/, const int* /*jstep*/, const int* /*kinc*/,
    std::size_t /*cmname_len*/) noexcept {
  try {
    UmatImpl(stress, statev, ddsdde, sse, spd, dstran, *dtime, *ndi, *nshr, *ntens, *nstatv, props,
             *nprops, pnewdt);
  } catch (const std::exception& e) {
    ReportOnce(std::string("internal error: ") + e.what());
    if (*pnewdt > 0.5) *pnewdt = 0.5;
  } catch (...) {
    ReportOnce("internal error: unknown exception");
    if (*pnewdt > 0.5) *pnewdt = 0.5;
  }
}
