#pragma once
// Shared helpers for the constitutive tests (random rotations, tensors built from Lode angles).
#include <Eigen/Geometry>
#include <cmath>
#include <random>
#include <vector>

#include "lode/constitutive/invariants.hpp"
#include "lode/constitutive/tensorial.hpp"

namespace lode::constitutive::testing {

// Uniformly distributed rotation (normalised Gaussian quaternion).
inline Mat3 RandomRotation(std::mt19937_64& rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  Eigen::Quaterniond q(g(rng), g(rng), g(rng), g(rng));
  q.normalize();
  return q.toRotationMatrix();
}

// R diag(v) R^T
inline Mat3 RotatedDiag(const Mat3& rotation, const Vec3& v) {
  return rotation * v.asDiagonal() * rotation.transpose();
}

// Stress with pressure p, shear magnitude sqrt(J2) = mu p and Lode angle theta, principal axes R.
inline Mat3 StressFrom(double p, double mu, double theta, const Mat3& rotation) {
  return -p * Mat3::Identity() + RotatedDiag(rotation, PrincipalDeviatoricRates(mu * p, theta));
}

// n states (I, x) for the rate laws: I = 0 at every 7th, else log-spread over [1e-6, 3]; x over
// [-1, 1] with x[1] = -1 (TXC) and x[2] = +1 (TXE). n >= 3.
inline void RateLawStates(std::size_t n, std::vector<double>* inertial_numbers,
                          std::vector<double>* x) {
  inertial_numbers->resize(n);
  x->resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    (*inertial_numbers)[i] =
        i % 7 == 0 ? 0.0 : std::pow(10.0, -6.0 + 6.5 * std::fmod(0.618034 * i, 1.0));
    (*x)[i] = std::sin(0.37 * i * i);
  }
  (*x)[1] = -1.0;
  (*x)[2] = 1.0;
}

inline double RelErr(double a, double b) {
  return std::abs(a - b) / std::max(std::abs(b), 1e-300);
}

// Random rate: Lode angle theta, magnitude e, random orientation and volumetric part.
inline Mat3 RandomRate(std::mt19937_64& rng, double e, double theta) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const Mat3 rotation = RandomRotation(rng);
  return RotatedDiag(rotation, PrincipalDeviatoricRates(e, theta)) +
         (0.3 * e * u(rng)) * Mat3::Identity();
}

// Central FD of the stress w.r.t. D_kl (T depends on sym D: perturb both D_kl and D_lk by h/2).
inline Tangent9 FdTangent(const TensorialLaw& law, const Mat3& rate, double pressure, double h) {
  Tangent9 c;
  for (int k = 0; k < 3; ++k) {
    for (int l = 0; l < 3; ++l) {
      Mat3 dp = rate, dm = rate;
      dp(k, l) += 0.5 * h;
      dp(l, k) += 0.5 * h;
      dm(k, l) -= 0.5 * h;
      dm(l, k) -= 0.5 * h;
      const Mat3 d =
          (law.Evaluate(dp, pressure).stress - law.Evaluate(dm, pressure).stress) / (2 * h);
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) c(3 * i + j, 3 * k + l) = d(i, j);
    }
  }
  return c;
}

}  // namespace lode::constitutive::testing
