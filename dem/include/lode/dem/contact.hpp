#pragma once
// Contact law of LAMMPS `pair_style gran/hooke/history kn kt gamma_n gamma_t mu_s 1`
// (docs/reference/dem_methods.md §1, docs/conventions.md §3). Kernel in dem/src/ (templated on
// friction / contact-velocity mode / stress sampling); this header holds its coefficients.
//
// Per contact (r = x_i - x_j - H n_ij, n = r/|r|, delta = R_i + R_j - |r|, m_eff = m_i
// m_j/(m_i+m_j)):
//   normal     c = kn delta - m_eff gamma_n v_n                (no clipping: LAMMPS default)
//   sliding    w = v_t - (R_i w_i + R_j w_j) x n
//   history    s += w dt (real steps only); s0 = |s|; s -= (s.n) n (projection, no rescale)
//   trial      F_t = -kt s - m_eff gamma_t w
//   Coulomb    if |F_t| > mu_s |c|: s0 != 0 -> scale F_t to mu_s|c| and reset s so that spring +
//              dashpot give the capped force; s0 == 0 -> F_t = 0 (LAMMPS quirk, §1.3 step 5)
//   force on i c n + F_t, on j the opposite; torque on i and j both -R n x F_t.
//   Separated pairs (|r| >= R_i + R_j) have their history zeroed.

#include <string>

namespace lode::dem {

struct ContactParameters {
  double kn = 1.0;        // normal spring (force/length)
  double kt = 1.0;        // tangential spring: kt = kn (docs/conventions.md §3)
  double gamma_n = 0.5;   // normal damping rate (1/time); force = m_eff gamma_n v_n
  double gamma_t = 0.25;  // tangential damping rate (1/time); force = m_eff gamma_t w
  double mu_s = 0.0;      // sliding friction coefficient; 0 selects the frictionless kernel

  // Frictionless scenes skip history, torques and rotations (docs/conventions.md §3, "model only
  // what a scene requires"). LAMMPS gives exactly zero tangential force for mu_s = 0 too.
  bool Frictional() const { return mu_s > 0.0; }
  bool IsValid(std::string* error) const;
};

}  // namespace lode::dem
