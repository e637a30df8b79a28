// Generalized Kraynik–Reinelt cell: lattice constants, greedy reduction, bookkeeping.
// Reference: docs/reference/dem_methods.md §2.3 (automorphisms), §2.4 (reduction), §5.1 (widths).
#include "lode/dem/gkr_cell.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <utility>

namespace lode::dem {

Eigen::Vector3d PrincipalRates(double strain_rate, double theta) {
  const double c = 2.0 / std::sqrt(3.0) * strain_rate;
  const double pi6 = std::numbers::pi / 6.0;
  return {c * std::cos(theta - pi6), -c * std::sin(theta), -c * std::cos(theta + pi6)};
}

// ---------------------------------------------------------------------------------------
// Lattice constants (§2.3). l0 is orthogonal; A_k = l0^T diag(exp w_k) l0 are integer.
Eigen::Matrix3d GkrLattice::UnitCell() {
  const double x = 0.327985277605681, y = 0.591009048506103, z = 0.736976229099578;
  Eigen::Matrix3d l0;
  l0 << z, y, x, -x, z, -y, -y, x, z;
  return l0;
}

Eigen::Vector3d GkrLattice::W1() {
  return {-1.177725211523360, -0.441448620566067, 1.619173832089425};
}

Eigen::Vector3d GkrLattice::W2() {
  const Eigen::Vector3d w1 = W1();
  return {w1[1], w1[2], w1[0]};
}

Eigen::Matrix3i GkrLattice::A1() {
  Eigen::Matrix3i a;
  a << 2, -1, -2, -1, 1, 1, -2, 1, 3;
  return a;
}

Eigen::Matrix3i GkrLattice::A2() {
  Eigen::Matrix3i a;
  a << 1, -1, 1, -1, 3, -2, 1, -2, 2;
  return a;
}

Eigen::Vector2d GkrLattice::StrainCoordinates(const Eigen::Vector3d& strain) {
  // w1, w2 span the traceless plane, so the first two components determine θ.
  const Eigen::Vector3d w1 = W1(), w2 = W2();
  Eigen::Matrix2d w;
  w << w1[0], w2[0], w1[1], w2[1];
  return w.inverse() * Eigen::Vector2d(strain[0], strain[1]);
}

Eigen::Matrix3d GkrLattice::DobsonBasis(const Eigen::Vector3d& strain) {
  Eigen::Vector2d t = StrainCoordinates(strain);
  t[0] -= std::round(t[0]);
  t[1] -= std::round(t[1]);
  const Eigen::Vector3d eps = t[0] * W1() + t[1] * W2();
  return eps.array().exp().matrix().asDiagonal() * UnitCell();
}

// ---------------------------------------------------------------------------------------
// Greedy reduction (§2.4 c), tracking the integer coefficients of every vector so that the
// change of basis is exact.
GkrLattice::Reduced GkrLattice::GreedyReduce(const Eigen::Matrix3d& basis) {
  std::array<Eigen::Vector3d, 3> b = {basis.col(0), basis.col(1), basis.col(2)};
  std::array<Eigen::Vector3i, 3> u = {Eigen::Vector3i::UnitX(), Eigen::Vector3i::UnitY(),
                                      Eigen::Vector3i::UnitZ()};
  int operations = 0;
  auto swap_vec = [&](int i, int j) {
    std::swap(b[i], b[j]);
    std::swap(u[i], u[j]);
  };
  for (int outer = 0; outer < 100; ++outer) {
    // Sort by length (stable three-element sort).
    if (b[1].squaredNorm() < b[0].squaredNorm()) swap_vec(0, 1);
    if (b[2].squaredNorm() < b[1].squaredNorm()) swap_vec(1, 2);
    if (b[1].squaredNorm() < b[0].squaredNorm()) swap_vec(0, 1);
    // Gauss (Lagrange) reduction of the two shortest.
    for (int inner = 0; inner < 100; ++inner) {
      const double m = std::round(b[0].dot(b[1]) / b[0].squaredNorm());
      if (m != 0.0) {
        b[1] -= m * b[0];
        u[1] -= static_cast<int>(m) * u[0];
        ++operations;
      }
      if (b[1].squaredNorm() < b[0].squaredNorm()) {
        swap_vec(0, 1);
      } else {
        break;
      }
    }
    // Reduce b2 by the best integer combination of b0, b1 near the real minimiser.
    const double g00 = b[0].squaredNorm(), g11 = b[1].squaredNorm(), g01 = b[0].dot(b[1]);
    const double g02 = b[0].dot(b[2]), g12 = b[1].dot(b[2]);
    const double dd = g00 * g11 - g01 * g01;
    const double y0 = (g02 * g11 - g12 * g01) / dd;
    const double y1 = (g12 * g00 - g02 * g01) / dd;
    double best = b[2].squaredNorm();
    int k0best = 0, k1best = 0;
    for (double k0 : {std::floor(y0), std::floor(y0) + 1.0}) {
      for (double k1 : {std::floor(y1), std::floor(y1) + 1.0}) {
        const double len2 = (b[2] - k0 * b[0] - k1 * b[1]).squaredNorm();
        if (len2 < best * (1.0 - 1e-12)) {
          best = len2;
          k0best = static_cast<int>(k0);
          k1best = static_cast<int>(k1);
        }
      }
    }
    if (k0best == 0 && k1best == 0) break;
    b[2] -= static_cast<double>(k0best) * b[0] + static_cast<double>(k1best) * b[1];
    u[2] -= k0best * u[0] + k1best * u[1];
    ++operations;
  }
  Reduced out;
  for (int k = 0; k < 3; ++k) {
    out.basis.col(k) = b[k];
    out.change.col(k) = u[k];
  }
  // Keep the orientation of the input (det M = +1).
  if (out.change.determinant() < 0) {
    out.basis.col(2) = -out.basis.col(2);
    out.change.col(2) = -out.change.col(2);
  }
  out.operations = operations;
  return out;
}

Eigen::Vector3d GkrLattice::Widths(const Eigen::Matrix3d& basis) {
  const Eigen::Matrix3d inv = basis.inverse();
  return {1.0 / inv.row(0).norm(), 1.0 / inv.row(1).norm(), 1.0 / inv.row(2).norm()};
}

double GkrLattice::Compactness(const Eigen::Matrix3d& basis) {
  return Widths(basis).minCoeff() / std::cbrt(std::abs(basis.determinant()));
}

// ---------------------------------------------------------------------------------------
bool GkrCell::Options::IsValid(std::string* error) const {
  if (!(hysteresis >= 0.0 && hysteresis < 0.5)) {
    if (error) *error = "GkrCell: hysteresis must lie in [0, 0.5)";
    return false;
  }
  return true;
}

GkrCell::GkrCell(const Eigen::Vector3d& rates, double volume, Options options)
    : options_(options), rates_(rates), initial_scale_(std::cbrt(volume)) {
  UpdateBasis();
}

namespace {
Eigen::Matrix3i IntegerInverse(const Eigen::Matrix3i& a) {
  // det = 1, so the inverse is the (integer) adjugate; rounding the double inverse is exact.
  return a.cast<double>().inverse().array().round().matrix().cast<int>();
}
}  // namespace

void GkrCell::UpdateBasis() {
  const Eigen::Vector2d f = theta_ - rounded_.cast<double>();
  const Eigen::Vector3d eps = f[0] * GkrLattice::W1() + f[1] * GkrLattice::W2();
  const Eigen::Matrix3d dobson = eps.array().exp().matrix().asDiagonal() * GkrLattice::UnitCell();
  basis_ = (initial_scale_ * std::exp(log_scale_)) * (dobson * integer_basis_.cast<double>());
}

void GkrCell::Advance(double dt, double linear_scale) {
  const Eigen::Vector3d de = rates_ * dt;
  strain_ += de;
  theta_ += GkrLattice::StrainCoordinates(de);
  log_scale_ += std::log(linear_scale);
  // Re-round θ: diag(exp(w_k)) l0 = l0 A_k, so moving one unit of θ_k from the stretch into
  // G (G <- A_k^{±1} G) leaves the basis itself unchanged.
  static const Eigen::Matrix3i kA[2] = {GkrLattice::A1(), GkrLattice::A2()};
  static const Eigen::Matrix3i kAInv[2] = {IntegerInverse(kA[0]), IntegerInverse(kA[1])};
  for (int k = 0; k < 2; ++k) {
    while (theta_[k] - rounded_[k] > 0.5) {
      ++rounded_[k];
      integer_basis_ = kA[k] * integer_basis_;
    }
    while (theta_[k] - rounded_[k] < -0.5) {
      --rounded_[k];
      integer_basis_ = kAInv[k] * integer_basis_;
    }
  }
  UpdateBasis();
}

std::optional<Eigen::Matrix3i> GkrCell::Reduce() {
  const GkrLattice::Reduced r = GkrLattice::GreedyReduce(basis_);
  if (r.operations == 0) return std::nullopt;
  const double q_old = GkrLattice::Compactness(basis_);
  const double q_new = GkrLattice::Compactness(r.basis);
  const double l_old = basis_.colwise().norm().maxCoeff();
  const double l_new = r.basis.colwise().norm().maxCoeff();
  const double h = options_.hysteresis;
  if (!(q_new > q_old * (1.0 + h) || l_old > l_new * (1.0 + h))) return std::nullopt;
  integer_basis_ = integer_basis_ * r.change;
  UpdateBasis();
  if (change_valid_) {
    change_total_ = change_total_ * r.change.cast<std::int64_t>();
    if (change_total_.cwiseAbs().maxCoeff() > (std::int64_t{1} << 52)) change_valid_ = false;
  }
  ++reductions_;
  return r.change;
}

Eigen::Matrix3d GkrCell::AffineBasis() const {
  const Eigen::Vector3d stretch = strain_.array().exp();
  return (initial_scale_ * std::exp(log_scale_)) * (stretch.asDiagonal() * GkrLattice::UnitCell());
}

GkrCell::State GkrCell::GetState() const {
  State s;
  s.rates = rates_;
  s.strain = strain_;
  s.theta = theta_;
  s.rounded = rounded_;
  s.integer_basis = integer_basis_;
  s.initial_scale = initial_scale_;
  s.log_scale = log_scale_;
  s.change_total = change_total_;
  s.change_valid = change_valid_;
  s.reductions = reductions_;
  return s;
}

void GkrCell::SetState(const State& s) {
  rates_ = s.rates;
  strain_ = s.strain;
  theta_ = s.theta;
  rounded_ = s.rounded;
  integer_basis_ = s.integer_basis;
  initial_scale_ = s.initial_scale;
  log_scale_ = s.log_scale;
  change_total_ = s.change_total;
  change_valid_ = s.change_valid;
  reductions_ = s.reductions;
  UpdateBasis();
}

}  // namespace lode::dem
