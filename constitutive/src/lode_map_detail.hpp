#pragma once
// Internal to lode::constitutive: the Lode map's values and partial derivatives as the
// tensorial law needs them (lode_map.cpp; the law in tensorial.cpp).
//
// With n the unit-J2 deviator of the rate, q = dev(n^2) - (x/sqrt3) n (orthogonal to n,
// J2(q) = cos^2(3 theta_D)/3) and Delta = theta_sigma - theta_D, the unit-J2 stress direction
// coaxial with n at Lode angle theta_sigma is
//   n_sigma = cos(Delta) n + beta q,   beta = sqrt3 sin(Delta) / cos(3 theta_D).
// cos(Delta) and beta are smooth functions of x = sin 3 theta_D (even in the distance to a
// meridian); they are computed from cos^2(3 theta_D) = 1 - x^2 only, so their x-derivatives are
// finite and accurate at and near TXC and TXE.
#include "lode/constitutive/lode_map.hpp"

namespace lode::constitutive::detail {

struct LodeMapPartials {
  double xs = 0.0, dxs_dx = 1.0, dxs_dl = 0.0;  // x_sigma and its partials (x, ell)
  double cd = 1.0, dcd_dx = 0.0, dcd_dl = 0.0;  // cos(Delta)
  double beta = 0.0, dbeta_dx = 0.0, dbeta_dl = 0.0;
};

// At x (clamped to [-1, 1]) and inertial number I (ell = map.ell(I)).
LodeMapPartials ComputeLodeMapPartials(const LodeAngleMap& map, double x, double inertial_number);

}  // namespace lode::constitutive::detail
