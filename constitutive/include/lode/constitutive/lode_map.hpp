#pragma once
// The non-codirectional flow rule: the stress Lode angle as a function of the rate's,
// theta_sigma = g(theta_D; I) (docs/constitutive.md "Lode map", docs/conventions.md §4).
//
// Form (in x = sin 3 theta, which the envelopes use too):
//
//   x_sigma = x_D + (1 - x_D^2) h(x_D, I),   h = sum_{k < terms} c_k(I) x_D^k,
//   c_k(I) = c[k] + c_log_i[k] ell,  ell = ln(clamp(I, I_min, I_max) / I_ref).
//
// The factor (1 - x^2) makes TXC and TXE (x = -1, +1) fixed points for every coefficient:
// axisymmetric rates give axisymmetric stress. No symmetry about pure shear is assumed (the
// odd terms c_1 x, ... tilt the shift towards one end). terms = 1 with no I-dependence is the
// library's older `quadratic` map (c_0 = kappa). The coefficients are constant outside
// [I_min, I_max] (the calibrated range), so a map that is monotone at both ends of the range
// is monotone for every I (dx_sigma/dx_D is linear in the coefficients, which are linear in
// ell). Monotone: dx_sigma/dx_D >= 0 on [-1, 1], checked on a grid of 2001 points at
// Ell(I_min) and Ell(I_max) by IsValid. A monotone map keeps x_sigma in [-1, 1].
//
// API summary (namespace lode::constitutive):
//   kMaxLodeMapTerms = 3
//   template <T> T LodeMapXStress(x, const T* c, const T* c_log_i, terms, ell)
//     x_sigma for Jet-ready fits (calibration); c_log_i may be null (no I-dependence).
//   struct LodeAngleMap {terms, c, c_log_i, reference_inertial_number, inertial_number_min,
//     inertial_number_max}
//     bool IsValid(std::string* error) const   finite, ranges, monotone
//     bool IsIdentity() const                   terms == 0 or every coefficient 0
//     bool DependsOnInertialNumber() const
//     double Ell(double i) const               ln(clamp(I)/I_ref) (0 without I-dependence)
//     double XStress(double x, double i) const
//     double ThetaStress(double theta, double i) const   radians
//     double Slope(double x, double i) const   dx_sigma/dx_D
//   LodeAngleMap QuadraticLodeMap(double kappa)  the older map as this form

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string>

namespace lode::constitutive {

inline constexpr int kMaxLodeMapTerms = 3;

template <typename T>
T LodeMapXStress(double x, const T* c, const T* c_log_i, int terms, double ell) {
  T h = T(0.0);
  for (int k = terms - 1; k >= 0; --k) {
    T ck = c[k];
    if (c_log_i) ck = ck + c_log_i[k] * ell;
    h = h * x + ck;
  }
  return T(x) + T((1.0 - x) * (1.0 + x)) * h;
}

struct LodeAngleMap {
  int terms = 0;  // 0 (identity) .. kMaxLodeMapTerms
  std::array<double, kMaxLodeMapTerms> c{};
  std::array<double, kMaxLodeMapTerms> c_log_i{};
  double reference_inertial_number = 1.0;  // I_ref > 0
  double inertial_number_min = 0.0;        // the coefficients are constant below ...
  double inertial_number_max = std::numeric_limits<double>::infinity();  // ... and above

  bool IsIdentity() const;
  bool DependsOnInertialNumber() const;
  bool IsValid(std::string* error) const;
  double Ell(double inertial_number) const;
  // Whether ell varies with I at this I (I-dependent and strictly inside the range).
  bool EllVaries(double inertial_number) const;
  double XStress(double x, double inertial_number) const;
  double ThetaStress(double theta, double inertial_number) const;
  double Slope(double x, double inertial_number) const;
};

LodeAngleMap QuadraticLodeMap(double kappa);

}  // namespace lode::constitutive
