#pragma once
// Invariants, Lode angle, principal decomposition of symmetric 3x3 tensors (docs/conventions.md §2,
// docs/reference/envelopes.md §1-§2).
//
// API summary (namespace lode::constitutive):
//   Mat3, Vec3                      Eigen::Matrix3d / Eigen::Vector3d
//   Pressure(T)                     P = -tr(T)/3 (positive in compression for a stress)
//   Deviator(A)                     A - tr(A)/3 * 1
//   J2(A), J3(A)                    J2 = s:s/2, J3 = det s of s = dev(A) (scale-robust)
//   ShearMagnitude(A)               sqrt(J2(dev A)): sigma_S for a stress, eps_S for a rate
//   Sin3theta(A)                    (3 sqrt3/2) J3/J2^{3/2} clamped to [-1, 1]; 0 when J2 tiny
//   LodeAngle(A)                    invariant route: asin(Sin3theta)/3 in [-pi/6, pi/6]
//   LodeAngleEigen(A)               eigenvalue route: atan2(-sqrt3 s2, s1 - s3), clamped
//   Principal(A)                    eigenvalues sorted descending + matching unit axes
//   PrincipalDeviatoricRates(eS, theta)  (d1, d2, d3) of docs/conventions.md §2 (also the
//                                   deviatoric principal values of any tensor with sqrt(J2) = eS)
//   DeviatorFromLode(magnitude, theta)   diag(d1, d2, d3) as a Mat3
//   PrincipalAxesAngle(A, B)        misalignment angle of the principal frames, see below
//
// All functions accept any symmetric tensor (only the symmetric part is meaningful; the
// upper triangle is what the eigen solver reads). Degenerate (isotropic) deviators: a
// deviator is treated as zero when sqrt(J2) <= kIsotropicTolerance * max|A_ij| (so round-off
// on an isotropic tensor does not produce a random Lode angle, envelopes.md §2.1) or when
// J2 is exactly zero; the Lode angle is then reported as 0 (its value is irrelevant because
// it multiplies a zero deviator).

#include <Eigen/Core>

namespace lode::constitutive {

using Mat3 = Eigen::Matrix3d;
using Vec3 = Eigen::Vector3d;

inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double kPiOver6 = kPi / 6.0;
inline constexpr double kSqrt3 = 1.73205080756887729353;
// sqrt(J2(dev A)) below this fraction of max|A_ij| counts as an isotropic tensor.
inline constexpr double kIsotropicTolerance = 1e-13;

double Pressure(const Mat3& t);
Mat3 Deviator(const Mat3& a);
double J2(const Mat3& a);
double J3(const Mat3& a);
double ShearMagnitude(const Mat3& a);

// Lode invariants of dev(A) computed together (one pass, scale-normalised so that tensors
// with entries near 1e-200 or 1e+200 give the same x as at unit scale).
struct LodeInvariants {
  double magnitude = 0.0;  // sqrt(J2(dev A))
  double x = 0.0;          // sin 3 theta, clamped to [-1, 1]; 0 when isotropic
  bool isotropic = true;   // true when the deviator counts as zero (see the header note)
};
LodeInvariants ComputeLodeInvariants(const Mat3& a);

double Sin3theta(const Mat3& a);
double LodeAngle(const Mat3& a);       // invariant route (~1e-8 rad accurate at the ends)
double LodeAngleEigen(const Mat3& a);  // eigenvalue route (~1e-15 rad everywhere)
// theta = asin(x)/3 with x clamped first: never NaN for finite x.
double LodeAngleFromX(double x);

struct PrincipalDecomposition {
  Vec3 values;  // sorted descending: values(0) >= values(1) >= values(2)
  Mat3 axes;    // column k is the unit axis of values(k); a right-handed frame (det = +1)
};
PrincipalDecomposition Principal(const Mat3& a);

// Principal deviatoric values for Lode angle theta and magnitude sqrt(J2) = magnitude:
//   d1 = (2/sqrt3) m cos(theta - pi/6), d2 = -(2/sqrt3) m sin(theta), d3 = -(2/sqrt3) m cos(theta +
//   pi/6)
// For theta in [-pi/6, pi/6] they are sorted d1 >= d2 >= d3. theta = -pi/6 gives
// m (1, 1, -2)/sqrt3 (TXC: the third axis shortens fastest).
Vec3 PrincipalDeviatoricRates(double magnitude, double theta);
Mat3 DeviatorFromLode(double magnitude, double theta);

// Angle (radians) between the principal frames of two symmetric tensors,
// matching axes by sorted eigenvalue order. Degenerate eigenvalues (relative gap below
// `tolerance` of the tensor's deviatoric magnitude) are handled as follows:
//   * either tensor isotropic                 -> 0 (every frame is principal);
//   * both non-degenerate                     -> the rotation angle of the smallest proper
//                                                rotation taking the frame of A onto that of
//                                                B (minimum over the axis sign choices;
//                                                in [0, 2 pi/3]);
//   * one axisymmetric, the other not         -> the angle between the unique axis u of the
//                                                axisymmetric one (sorted index k) and the
//                                                other's axis with index k (in [0, pi/2]);
//   * both axisymmetric                       -> the angle between the two unique axes.
double PrincipalAxesAngle(const Mat3& a, const Mat3& b, double tolerance = 1e-9);

}  // namespace lode::constitutive
