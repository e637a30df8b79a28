#pragma once
// Shared helpers for the constitutive tests (random rotations, tensors built from Lode angles).
#include <Eigen/Geometry>
#include <cmath>
#include <random>
#include <vector>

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

// n states (I, x) for the rate laws: I = 0 at every 7th, else log-spread over [1e-6, 3]; x over
// [-1, 1] with x[1] = -1 (TXC) and x[2] = +1 (TXE). n >= 3.
inline void rate_law_states(std::size_t n, std::vector<double>* I, std::vector<double>* x) {
  I->resize(n);
  x->resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    (*I)[i] = i % 7 == 0 ? 0.0 : std::pow(10.0, -6.0 + 6.5 * std::fmod(0.618034 * i, 1.0));
    (*x)[i] = std::sin(0.37 * i * i);
  }
  (*x)[1] = -1.0;
  (*x)[2] = 1.0;
}

inline double rel_err(double a, double b) {
  return std::abs(a - b) / std::max(std::abs(b), 1e-300);
}

}  // namespace lode::constitutive::testing
