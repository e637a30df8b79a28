#pragma once
// Stress sampling (docs/reference/dem_methods.md §4; docs/conventions.md §2 sign conventions).
//
// SIGN: the DEM measures the COMPRESSION-POSITIVE pressure tensor
//   Pi_ab = (1/V) [ sum_i m_i c_ia c_ib + sum_{contacts} r_ij,a F_ij,b ]
// (c = peculiar velocity, r_ij = x_i - x_j - H n_ij, F_ij = total contact force on i).
// The Cauchy stress (tension positive) is T = -Pi; pressure P = tr(Pi)/3 = -tr(T)/3.
// All 9 components are kept: Pi(a, b) = sum r_a F_b / V, i.e. Pi(0,1) is LAMMPS's "pxy" slot.

#include <Eigen/Core>

#include <cstdint>

namespace lode::dem {

struct StressSample {
  std::int64_t step = -1;  // step count at which the sample was taken (-1: none yet)
  double volume = 0.0;     // cell volume used for the normalisation
  Eigen::Matrix3d kinetic = Eigen::Matrix3d::Zero();  // Pi_kin  (compression positive)
  Eigen::Matrix3d virial = Eigen::Matrix3d::Zero();   // Pi_vir  (compression positive)
  Eigen::Matrix3d total = Eigen::Matrix3d::Zero();    // Pi = Pi_kin + Pi_vir

  // Diagnostics gathered in the same pass (sampling steps only).
  std::int64_t contacts = 0;    // pairs with overlap > 0
  double coordination = 0.0;    // 2 contacts / N
  double max_overlap = 0.0;     // max_ij delta_ij (in units of a)
  double kinetic_energy = 0.0;  // translational (peculiar) + rotational

  double Pressure() const { return total.trace() / 3.0; }  // P > 0 in compression
  Eigen::Matrix3d Cauchy() const { return -total; }        // T, tension positive
  Eigen::Matrix3d Symmetric() const { return 0.5 * (total + total.transpose()); }
  Eigen::Matrix3d Antisymmetric() const { return 0.5 * (total - total.transpose()); }
};

}  // namespace lode::dem
