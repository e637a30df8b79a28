#pragma once
// Shared helpers for the constitutive tests (random rotations, tensors built from Lode angles).
#include <Eigen/Geometry>
#include <cmath>
#include <random>

#include "lode/constitutive/invariants.hpp"

namespace lode::constitutive::testing {

// Uniformly distributed rotation (normalised Gaussian quaternion).
inline Mat3 random_rotation(std::mt19937_64& rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  Eigen::Quaterniond q(g(rng), g(rng), g(rng), g(rng));
  q.normalize();
  return q.toRotationMatrix();
}

// R diag(v) R^T
inline Mat3 rotated_diag(const Mat3& R, const Vec3& v) {
  return R * v.asDiagonal() * R.transpose();
}

// Stress with pressure p, shear magnitude sqrt(J2) = mu p and Lode angle theta, principal axes R.
inline Mat3 stress_from(double p, double mu, double theta, const Mat3& R) {
  return -p * Mat3::Identity() + rotated_diag(R, principal_deviatoric_rates(mu * p, theta));
}

inline double rel_err(double a, double b) {
  return std::abs(a - b) / std::max(std::abs(b), 1e-300);
}

}  // namespace lode::constitutive::testing
