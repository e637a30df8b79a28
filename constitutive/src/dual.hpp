#pragma once
// Minimal forward-mode dual number (one derivative direction), internal to the library. Used
// to push dI (or I d/dI) through the templated envelope kernels of envelope_kernels.hpp when
// the envelope parameters depend on I (rate_law.cpp). Cheaper than a general autodiff type
// and keeps lode::constitutive Eigen-only.

#include <cmath>

namespace lode::constitutive::detail {

struct Dual {
  double v = 0.0;  // value
  double d = 0.0;  // derivative

  Dual() = default;
  // Implicit from double so that the kernels' T(constant) casts work.
  Dual(double value) : v(value) {}  // NOLINT(google-explicit-constructor)
  Dual(double value, double deriv) : v(value), d(deriv) {}
};

inline Dual operator+(const Dual& a, const Dual& b) {
  return {a.v + b.v, a.d + b.d};
}
inline Dual operator-(const Dual& a, const Dual& b) {
  return {a.v - b.v, a.d - b.d};
}
inline Dual operator-(const Dual& a) {
  return {-a.v, -a.d};
}
inline Dual operator*(const Dual& a, const Dual& b) {
  return {a.v * b.v, a.d * b.v + a.v * b.d};
}
inline Dual operator/(const Dual& a, const Dual& b) {
  const double q = a.v / b.v;
  return {q, (a.d - q * b.d) / b.v};
}
inline bool operator<(const Dual& a, const Dual& b) {
  return a.v < b.v;
}
inline bool operator>(const Dual& a, const Dual& b) {
  return a.v > b.v;
}
inline bool operator<=(const Dual& a, const Dual& b) {
  return a.v <= b.v;
}
inline bool operator>=(const Dual& a, const Dual& b) {
  return a.v >= b.v;
}

// The <cmath> functions for Dual keep <cmath>'s names (exempt from the naming rule): the
// templated kernels call them unqualified after `using std::sqrt; ...`, so that one spelling
// serves double and Dual.
inline Dual sqrt(const Dual& a) {  // NOLINT(readability-identifier-naming)
  const double s = std::sqrt(a.v);
  return {s, a.d == 0.0 ? 0.0 : a.d / (2.0 * s)};
}
inline Dual cos(const Dual& a) {  // NOLINT(readability-identifier-naming)
  return {std::cos(a.v), -std::sin(a.v) * a.d};
}
inline Dual sin(const Dual& a) {  // NOLINT(readability-identifier-naming)
  return {std::sin(a.v), std::cos(a.v) * a.d};
}
inline Dual exp(const Dual& a) {  // NOLINT(readability-identifier-naming)
  const double e = std::exp(a.v);
  return {e, e * a.d};
}
inline Dual log(const Dual& a) {  // NOLINT(readability-identifier-naming)
  return {std::log(a.v), a.d / a.v};
}
// The kernels clamp the argument to [-1, 1]; a derivative is only propagated strictly inside.
inline Dual acos(const Dual& a) {  // NOLINT(readability-identifier-naming)
  return {std::acos(a.v), a.d == 0.0 ? 0.0 : -a.d / std::sqrt(1.0 - a.v * a.v)};
}

}  // namespace lode::constitutive::detail
