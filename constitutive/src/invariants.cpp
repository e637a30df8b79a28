// Invariants and Lode angle (docs/reference/envelopes.md §1-§2.1).
#include "lode/constitutive/invariants.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

namespace lode::constitutive {

namespace {

Mat3 SymmetricPart(const Mat3& a) {
  return 0.5 * (a + a.transpose());
}

double MaxAbs(const Mat3& a) {
  return a.cwiseAbs().maxCoeff();
}

}  // namespace

double Pressure(const Mat3& t) {
  return -t.trace() / 3.0;
}

Mat3 Deviator(const Mat3& a) {
  return a - (a.trace() / 3.0) * Mat3::Identity();
}

double J2(const Mat3& a) {
  const Mat3 s = Deviator(SymmetricPart(a));
  return 0.5 * s.cwiseProduct(s).sum();
}

double J3(const Mat3& a) {
  return Deviator(SymmetricPart(a)).determinant();
}

LodeInvariants ComputeLodeInvariants(const Mat3& a) {
  LodeInvariants out;
  const Mat3 sym = SymmetricPart(a);
  const double m = MaxAbs(sym);
  if (!(m > 0.0)) {  // zero tensor
    out.magnitude = 0.0;
    return out;
  }
  if (!std::isfinite(m)) {
    out.magnitude = m;  // NaN or inf: callers check finiteness of their inputs first
    return out;
  }
  // Normalise by the largest entry so J2^{3/2} neither underflows nor overflows.
  const Mat3 s = Deviator(sym / m);
  const double j2n = 0.5 * s.cwiseProduct(s).sum();
  const double rn = std::sqrt(j2n);
  out.magnitude = m * rn;
  if (!(rn > kIsotropicTolerance)) return out;  // isotropic up to round-off: theta := 0
  out.isotropic = false;
  const double x = (1.5 * kSqrt3) * s.determinant() / (j2n * rn);
  out.x = std::clamp(x, -1.0, 1.0);
  return out;
}

double ShearMagnitude(const Mat3& a) {
  return ComputeLodeInvariants(a).magnitude;
}

double Sin3theta(const Mat3& a) {
  return ComputeLodeInvariants(a).x;
}

double LodeAngleFromX(double x) {
  return std::asin(std::clamp(x, -1.0, 1.0)) / 3.0;
}

double LodeAngle(const Mat3& a) {
  return LodeAngleFromX(Sin3theta(a));
}

PrincipalDecomposition Principal(const Mat3& a) {
  Eigen::SelfAdjointEigenSolver<Mat3> solver(SymmetricPart(a));
  PrincipalDecomposition out;
  // Eigen sorts ascending; we want descending.
  for (int k = 0; k < 3; ++k) {
    out.values(k) = solver.eigenvalues()(2 - k);
    out.axes.col(k) = solver.eigenvectors().col(2 - k);
  }
  if (out.axes.determinant() < 0.0) out.axes.col(2) *= -1.0;
  return out;
}

double LodeAngleEigen(const Mat3& a) {
  const Mat3 sym = SymmetricPart(a);
  const double m = MaxAbs(sym);
  if (!(m > 0.0) || !std::isfinite(m)) return 0.0;
  const Mat3 s = Deviator(sym / m);
  if (!(std::sqrt(0.5 * s.cwiseProduct(s).sum()) > kIsotropicTolerance)) return 0.0;
  const Vec3 v = Principal(s).values;
  const double theta = std::atan2(-kSqrt3 * v(1), v(0) - v(2));
  return std::clamp(theta, -kPiOver6, kPiOver6);  // atan2 can overshoot by an ulp (§2.1)
}

Vec3 PrincipalDeviatoricRates(double magnitude, double theta) {
  const double f = 2.0 / kSqrt3 * magnitude;
  return Vec3(f * std::cos(theta - kPiOver6), -f * std::sin(theta),
              -f * std::cos(theta + kPiOver6));
}

Mat3 DeviatorFromLode(double magnitude, double theta) {
  return PrincipalDeviatoricRates(magnitude, theta).asDiagonal();
}

namespace {

// Which eigenvalue is unique in an axisymmetric tensor: -1 none (all distinct), 0 or 2, or
// 3 for an isotropic tensor.
int Degeneracy(const Vec3& v, double magnitude, double scale, double tolerance) {
  if (!(magnitude > kIsotropicTolerance * scale)) return 3;
  const bool d01 = (v(0) - v(1)) <= tolerance * magnitude;
  const bool d12 = (v(1) - v(2)) <= tolerance * magnitude;
  if (d01 && d12) return 3;
  if (d01) return 2;
  if (d12) return 0;
  return -1;
}

double AxisAngle(const Vec3& a, const Vec3& b) {
  return std::acos(std::clamp(std::abs(a.dot(b)), 0.0, 1.0));
}

}  // namespace

double PrincipalAxesAngle(const Mat3& a, const Mat3& b, double tolerance) {
  const PrincipalDecomposition pa = Principal(a);
  const PrincipalDecomposition pb = Principal(b);
  const int da = Degeneracy(pa.values, ShearMagnitude(a), MaxAbs(a), tolerance);
  const int db = Degeneracy(pb.values, ShearMagnitude(b), MaxAbs(b), tolerance);
  if (da == 3 || db == 3) return 0.0;
  if (da == -1 && db == -1) {
    const Mat3 r = pa.axes.transpose() * pb.axes;
    // Proper sign choices of B's axes: flip none or exactly two.
    const double traces[4] = {r(0, 0) + r(1, 1) + r(2, 2), r(0, 0) - r(1, 1) - r(2, 2),
                              -r(0, 0) + r(1, 1) - r(2, 2), -r(0, 0) - r(1, 1) + r(2, 2)};
    const double t = *std::max_element(traces, traces + 4);
    return std::acos(std::clamp(0.5 * (t - 1.0), -1.0, 1.0));
  }
  if (da >= 0 && db >= 0) return AxisAngle(pa.axes.col(da), pb.axes.col(db));
  const int k = da >= 0 ? da : db;
  return AxisAngle(pa.axes.col(k), pb.axes.col(k));
}

}  // namespace lode::constitutive
