#pragma once
// Tensorial mu(I, theta) law and its consistent tangent (docs/conventions.md §4,
// docs/reference/envelopes.md §7):
//
//   d = dev(sym D), eps_S = sqrt(J2(d)), x_D = sin 3 theta_D of d, I = eps_S d_g sqrt(rho/P),
//   T = -P 1 + mu(I, theta_sigma) P n_sigma / f_reg(eps_S)
//
// with n_sigma = d for the identity Lode map (codirectional: theta_sigma = theta_D), see
// LodeMap for the other choice, and f_reg the regularisation below.
//
// API summary (namespace lode::constitutive):
//   enum class Regularisation {kNone, kSqrtSum, kPapanastasiou} ("none", "sqrt_sum",
//     "papanastasiou")
//     none          sigma = mu P d / eps_S; at eps_S = 0 (d counts as zero) the deviatoric
//                   stress is set to 0 and the status is `rest` (the true law is set-valued
//                   there: any stress inside the envelope); the tangent there is 0 + the
//                   pressure part.
//     sqrt_sum      (default) eps_S -> sqrt(eps_S^2 + eps_r^2) in the denominator: the stress
//                   fades smoothly below eps_r (creep instead of locking, envelopes.md §7.1, T4).
//     papanastasiou sigma = mu P d (1 - exp(-eps_S/eps_r)) / eps_S.
//     I always uses the true eps_S. With either smooth regulariser the law is continuous at
//     D = 0 and the status there is `rest` too (informational; stress and tangent are valid).
//   enum class LodeMap {kIdentity, kQuadratic, kPolynomial} ("identity", "quadratic",
//     "polynomial")
//     identity      theta_sigma = theta_D (codirectional).
//     quadratic     x_sigma = x_D + kappa (1 - x_D^2), |kappa| <= 1/2 (lode_map_kappa): the
//                   one-term, I-independent case of the polynomial map (older model files).
//     polynomial    x_sigma = x_D + (1 - x_D^2) sum_k c_k(I) x_D^k (lode_map_polynomial, a
//                   LodeAngleMap, lode_map.hpp): TXC and TXE fixed, monotone, no symmetry
//                   about pure shear, coefficients linear in ln I.
//     With a map, the deviatoric stress is the unit-J2 tensor coaxial with d whose Lode angle
//     is theta_sigma, n_sigma = cos(theta_sigma - theta_D) n + beta q (q = dev(n^2) -
//     (x_D/sqrt3) n, lode_map_detail.hpp), and the tangent is analytic: it carries
//     dx_sigma/dx_D, the x_D(D) chain and, for I-dependent maps, dx_sigma/d ln I. Mapped
//     models run the scalar path (EvaluateCore) in batches too.
//   struct TensorialOptions {grain_diameter = 1, grain_density = 1 (docs/conventions.md §2 units),
//     regularisation = sqrt_sum, reference_rate eps_r = 1e-9, lode_map = identity,
//     lode_map_kappa = 0, lode_map_polynomial = {} (identity), max_inertial_number = 1e6 (I is
//     capped there: documented cut-off
//     for P -> 0), tension_cutoff = false}; IsValid(&error).
//   enum class PointStatus: kOk = 0, kRest = 1, kTensionCutoff = 2, kZeroPressure = 3 (P == 0:
//     T = 0, a stress-free granular state), and errors (negative values):
//     kNegativePressure = -1 (P < 0 without tension_cutoff), kNonfinitePressure = -2,
//     kNonfiniteRate = -3, kOverflow = -4 (finite inputs whose stress or tangent would not be
//     representable, e.g. P = 1e300 with eps_S ~ eps_r). On an error status the stress and tangent
//     are set to 0 (never NaN); the status is the only signal, so callers must check it
//     (IsError(status)). tension_cutoff (P < 0 with the option on): T = 0 and tangent = 0.
//   class TensorialLaw(RheologyModel, TensorialOptions) (throws std::invalid_argument if the
//     options are invalid). Immutable, thread-safe:
//     PointResult Evaluate(D, P, Tangent9* tangent = nullptr, Mat3* dstress_dpressure = nullptr)
//     std::size_t EvaluateBatch(n, rate, pressure, BatchOutput [, KernelIsa]) -> number of
//     error points. EvaluateBatch runs blocks of 32 points through vectorised kernels
//     (kernel_isa.hpp); Evaluate() runs the same arithmetic for one point as scalar code, so
//     the two agree bit for bit; per point a batch costs 3-4x less (docs/constitutive.md).
//
// Tangent layout: Tangent9 is 9x9 row-major over index pairs, row 3*i + j for T_ij and column
// 3*k + l for D_kl: C(3i+j, 3k+l) = dT_ij/dD_kl of the map D -> T(sym D). Hence the tangent
// has minor symmetry C_ijkl = C_ijlk and contracting it with a symmetric increment dD gives
// dT. To convert to a 6x6 Mandel matrix (xx, yy, zz, sqrt2 xy, sqrt2 xz, sqrt2 yz) use
// TangentToMandel: C_M(a, b) = w_a w_b C(ij(a), kl(b)), w = 1 for normal, sqrt2 for shear
// (w_a w_b taken as exactly 2 for two shear indices); EvaluateBatch can write this form
// directly (BatchOutput::tangent_mandel).
// dstress_dpressure is dT/dP at fixed D (for solvers that treat P as an unknown).
//
// Batched input layout: point p uses rate[9p .. 9p+8] (row-major 3x3; only the symmetric part
// is used, so a velocity gradient L may be passed directly) and pressure[p]. Outputs are
// written for every requested (non-null) pointer: stress 9 per point (row-major), tangent 81
// per point (row-major as above), tangent_mandel 36 per point, the others 1 per point. No
// allocation per point (a streaming call allocates one staging buffer of 43 KB).

#include <Eigen/Core>
#include <cstddef>
#include <string>
#include <string_view>

#include "lode/constitutive/invariants.hpp"
#include "lode/constitutive/kernel_isa.hpp"
#include "lode/constitutive/lode_map.hpp"
#include "lode/constitutive/rate_law.hpp"

namespace lode::constitutive {

using Tangent9 = Eigen::Matrix<double, 9, 9, Eigen::RowMajor>;
using Mandel6 = Eigen::Matrix<double, 6, 6, Eigen::RowMajor>;

enum class Regularisation { kNone, kSqrtSum, kPapanastasiou };
std::string_view ToString(Regularisation r);
Regularisation RegularisationFromString(std::string_view name);  // throws std::invalid_argument

enum class LodeMap { kIdentity, kQuadratic, kPolynomial };
std::string_view ToString(LodeMap m);
LodeMap LodeMapFromString(std::string_view name);  // throws std::invalid_argument

struct TensorialOptions {
  double grain_diameter = 1.0;  // d_g (docs/conventions.md §1: mean diameter a = 1)
  double grain_density = 1.0;   // rho (docs/conventions.md §1 units)
  Regularisation regularisation = Regularisation::kSqrtSum;
  double reference_rate = 1e-9;  // eps_r (same time unit as D); > 0 unless regularisation none
  LodeMap lode_map = LodeMap::kIdentity;
  double lode_map_kappa = 0.0;       // quadratic map parameter, |kappa| <= 1/2
  LodeAngleMap lode_map_polynomial;  // used when lode_map == polynomial
  double max_inertial_number = 1e6;
  bool tension_cutoff = false;

  bool IsValid(std::string* error) const;
  // Whether theta_sigma differs from theta_D anywhere (a non-identity quadratic or polynomial
  // map), and the map as a LodeAngleMap (identity: terms = 0).
  bool HasLodeMap() const;
  LodeAngleMap EffectiveLodeMap() const;
};

enum class PointStatus : int {
  kOk = 0,
  kRest = 1,
  kTensionCutoff = 2,
  kZeroPressure = 3,
  kNegativePressure = -1,
  kNonfinitePressure = -2,
  kNonfiniteRate = -3,
  kOverflow = -4,  // finite inputs but the result is not representable (e.g. P ~ 1e300)
};
std::string_view ToString(PointStatus s);
inline bool IsError(PointStatus s) {
  return static_cast<int>(s) < 0;
}

struct PointResult {
  Mat3 stress = Mat3::Zero();      // Cauchy, tension positive
  double inertial_number = 0.0;    // I (capped at max_inertial_number)
  double lode_angle_rate = 0.0;    // theta_D, radians (0 when d counts as zero)
  double lode_angle_stress = 0.0;  // theta_sigma = g(theta_D), radians
  double mu = 0.0;                 // mu(I, theta_sigma)
  double shear_rate = 0.0;         // eps_S = sqrt(J2(d))
  PointStatus status = PointStatus::kOk;
};

// How evaluate_batch writes its per-point arrays (stress, tangent, tangent_mandel,
// dstress_dpressure; the scalar outputs are always cached stores):
//   cached     ordinary stores: the outputs are in cache afterwards, for a caller that reads
//              them next (e.g. assembling a block of elements).
//   streaming  non-temporal stores, through a per-block staging buffer: the destination is
//              not read before it is written (about half the memory traffic when the outputs
//              are far larger than the cache) and the outputs are not left in cache.
//   automatic  (default) streaming when one call writes more than kStreamingThresholdBytes of
//              those arrays, cached otherwise.
// The values written are the same bits either way.
enum class OutputStores { kAutomatic, kCached, kStreaming };
std::string_view ToString(OutputStores s);
OutputStores OutputStoresFromString(std::string_view name);  // throws std::invalid_argument
inline constexpr std::size_t kStreamingThresholdBytes = std::size_t{16} << 20;  // 16 MiB

struct BatchOutput {
  double* stress = nullptr;             // 9 n (required)
  double* tangent = nullptr;            // 81 n or null
  double* dstress_dpressure = nullptr;  // 9 n or null
  double* inertial_number = nullptr;    // n or null
  double* mu = nullptr;                 // n or null
  double* lode_angle_rate = nullptr;    // n or null
  PointStatus* status = nullptr;        // n or null
  // (added after status, so that positional initialisers written before them still compile)
  double* lode_angle_stress = nullptr;  // n or null (PointResult::lode_angle_stress)
  double* shear_rate = nullptr;         // n or null (PointResult::shear_rate)
  // The tangent as a 6x6 Mandel matrix, row-major, 36 per point: the same values as
  // tangent_to_mandel of the 9x9 tangent, bit for bit, at 36 stores instead of 81 (FEM codes
  // use this form). Either tangent, both or neither may be asked for.
  double* tangent_mandel = nullptr;  // 36 n or null
  OutputStores stores = OutputStores::kAutomatic;
  // At an error point (IsError(status)): true sets its stress, tangents and dT/dP to 0 (as
  // Evaluate() does); false leaves those entries of the arrays as they were, for callers whose
  // own contract is to leave failed points untouched (the C ABI). Scalar outputs are written
  // either way.
  bool zero_at_errors = true;
};

class TensorialLaw {
 public:
  TensorialLaw(RheologyModel rheology, TensorialOptions options = {});

  const RheologyModel& Rheology() const { return rheology_; }
  const TensorialOptions& Options() const { return options_; }

  PointResult Evaluate(const Mat3& rate, double pressure, Tangent9* tangent = nullptr,
                       Mat3* dstress_dpressure = nullptr) const;

  std::size_t EvaluateBatch(std::size_t n, const double* rate, const double* pressure,
                            const BatchOutput& out) const;
  // The same on a chosen instruction set (kernel_isa.hpp; the bits are the same on every
  // one). Throws std::invalid_argument if !KernelIsaSupported(isa).
  std::size_t EvaluateBatch(std::size_t n, const double* rate, const double* pressure,
                            const BatchOutput& out, KernelIsa isa) const;

 private:
  RheologyModel rheology_;
  TensorialOptions options_;
};

// 9x9 (minor-symmetric, as above) -> 6x6 Mandel: C_M(a, b) = w_ab C(ij(a), kl(b)) with
// w_ab = 1, sqrt2 or exactly 2 for normal-normal, normal-shear and shear-shear entries.
Mandel6 TangentToMandel(const Tangent9& c);

}  // namespace lode::constitutive
