// Tensorial mu(I, theta) law and consistent tangent (reference note yield_models.md §7, §4).
#include "lode/constitutive/tensorial.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace lode::constitutive {

std::string_view to_string(Regularisation r) {
  switch (r) {
    case Regularisation::none:
      return "none";
    case Regularisation::sqrt_sum:
      return "sqrt_sum";
    case Regularisation::papanastasiou:
      return "papanastasiou";
  }
  return "?";
}

Regularisation regularisation_from_string(std::string_view name) {
  for (Regularisation r :
       {Regularisation::none, Regularisation::sqrt_sum, Regularisation::papanastasiou}) {
    if (name == to_string(r)) return r;
  }
  throw std::invalid_argument("unknown regularisation '" + std::string(name) +
                              "' (expected none, sqrt_sum or papanastasiou)");
}

std::string_view to_string(LodeMap m) {
  switch (m) {
    case LodeMap::identity:
      return "identity";
    case LodeMap::quadratic:
      return "quadratic";
  }
  return "?";
}

LodeMap lode_map_from_string(std::string_view name) {
  if (name == "identity") return LodeMap::identity;
  if (name == "quadratic") return LodeMap::quadratic;
  throw std::invalid_argument("unknown lode_map '" + std::string(name) +
                              "' (expected identity or quadratic)");
}

std::string_view to_string(PointStatus s) {
  switch (s) {
    case PointStatus::ok:
      return "ok";
    case PointStatus::rest:
      return "rest";
    case PointStatus::tension_cutoff:
      return "tension_cutoff";
    case PointStatus::zero_pressure:
      return "zero_pressure";
    case PointStatus::negative_pressure:
      return "negative_pressure";
    case PointStatus::nonfinite_pressure:
      return "nonfinite_pressure";
    case PointStatus::nonfinite_rate:
      return "nonfinite_rate";
  }
  return "?";
}

bool TensorialOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error) *error = m;
    return false;
  };
  if (!(std::isfinite(grain_diameter) && grain_diameter > 0.0)) {
    return fail("grain_diameter: must be finite and > 0");
  }
  if (!(std::isfinite(grain_density) && grain_density > 0.0)) {
    return fail("grain_density: must be finite and > 0");
  }
  if (!std::isfinite(reference_rate) || reference_rate < 0.0 ||
      (regularisation != Regularisation::none && !(reference_rate > 0.0))) {
    return fail("reference_rate: must be finite and > 0 (>= 0 with regularisation none)");
  }
  if (!(std::isfinite(lode_map_kappa) && std::abs(lode_map_kappa) <= 0.5)) {
    return fail("lode_map_kappa: must be in [-0.5, 0.5]");
  }
  if (!(max_inertial_number > 0.0)) return fail("max_inertial_number: must be > 0");
  return true;
}

TensorialLaw::TensorialLaw(RheologyModel rheology, TensorialOptions options)
    : rheology_(std::move(rheology)), options_(options) {
  std::string err;
  if (!options_.IsValid(&err)) throw std::invalid_argument("TensorialOptions." + err);
}

namespace {

struct Extra {
  double inertial_number = 0.0;
  double x_rate = 0.0;
  double x_stress = 0.0;
  double mu = 0.0;
  double shear_rate = 0.0;
};

// Regularisation factor f(e) (sigma = mu P f(e) d) and e f'(e)/f(e).
void regularisation_factor(const TensorialOptions& o, double e, double* f, double* ef_over_f) {
  const double er = o.reference_rate;
  switch (o.regularisation) {
    case Regularisation::none:
      *f = 1.0 / e;
      *ef_over_f = -1.0;
      return;
    case Regularisation::sqrt_sum: {
      const double h = std::hypot(e, er);  // no overflow for huge rates
      *f = 1.0 / h;
      *ef_over_f = -(e / h) * (e / h);
      return;
    }
    case Regularisation::papanastasiou: {
      const double u = e / er;
      if (u < 1e-4) {  // series: avoids 0/0 at e -> 0
        *f = (1.0 - u / 2.0 + u * u / 6.0) / er;
        *ef_over_f = (-u / 2.0 + u * u / 3.0) / (1.0 - u / 2.0 + u * u / 6.0);
        return;
      }
      const double g = -std::expm1(-u);  // 1 - exp(-u)
      *f = g / e;
      // e f'/f = u exp(-u)/g - 1
      *ef_over_f = u * std::exp(-u) / g - 1.0;
      return;
    }
  }
}

// Unit-J2 deviator coaxial with n (unit J2, Lode x) whose Lode sine is xs (quadratic map).
Mat3 mapped_direction(const Mat3& n, double x, double xs) {
  if (1.0 - std::abs(x) < 1e-12) return n;  // the map fixes the meridians
  const double td = lode_angle_from_x(x);
  const double ts = lode_angle_from_x(xs);
  const double c3 = std::cos(3.0 * td);
  const double a = std::cos(2.0 * td + ts) / c3;
  const double b = std::sin(ts - td) / c3;
  // sqrt3 dev(n^2) is the unit-J2 deviator at angle pi/2 - 2 theta_D in the deviatoric plane.
  const Mat3 t = a * n + (b * kSqrt3) * deviator(n * n);
  const double r = std::sqrt(0.5 * t.cwiseProduct(t).sum());
  return t / r;
}

inline void write_zero(double* p, int n) {
  for (int i = 0; i < n; ++i) p[i] = 0.0;
}

void fd_tangent(const RheologyModel& rh, const TensorialOptions& o, const double* Dp, double P,
                double* Cp);

// The law at one point. D: 9 row-major. Outputs (T: 9, C: 81 or null, dTdP: 9 or null).
PointStatus evaluate_unchecked(const RheologyModel& rh, const TensorialOptions& o, const double* Dp,
                               double P, double* Tp, double* Cp, double* dTdPp, Extra* ex) {
  *ex = Extra{};
  using Map3 = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>;
  using MapOut3 = Eigen::Map<Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>;
  bool finite = true;
  for (int i = 0; i < 9; ++i) finite = finite && std::isfinite(Dp[i]);
  auto fail = [&](PointStatus s) {
    write_zero(Tp, 9);
    if (Cp) write_zero(Cp, 81);
    if (dTdPp) write_zero(dTdPp, 9);
    return s;
  };
  if (!finite) return fail(PointStatus::nonfinite_rate);
  if (!std::isfinite(P)) return fail(PointStatus::nonfinite_pressure);
  if (P < 0.0) {
    return fail(o.tension_cutoff ? PointStatus::tension_cutoff : PointStatus::negative_pressure);
  }
  if (P == 0.0) return fail(PointStatus::zero_pressure);  // stress-free granular state

  const Mat3 D = Map3(Dp);
  const Mat3 sym = 0.5 * (D + D.transpose());
  const LodeInvariants inv = lode_invariants(sym);
  const double e = inv.magnitude;
  ex->shear_rate = e;
  double I = e * o.grain_diameter * std::sqrt(o.grain_density / P);
  const bool capped = !(I <= o.max_inertial_number);
  if (capped) I = o.max_inertial_number;  // documented cut-off (P -> 0)
  ex->inertial_number = I;

  MapOut3 T(Tp);
  const Mat3 dev = deviator(sym);
  PointStatus status = PointStatus::ok;

  if (inv.isotropic) {
    // d counts as zero: theta := 0; the stress direction is undefined, the regularised
    // stress is (almost) zero.
    status = PointStatus::rest;
    const RheologyPoint rp = rh.evaluate(I, 0.0);
    ex->x_rate = ex->x_stress = 0.0;
    ex->mu = rp.mu;
    double f = 0.0, eff = 0.0;
    if (o.regularisation != Regularisation::none) regularisation_factor(o, e, &f, &eff);
    T = -P * Mat3::Identity() + (rp.mu * P) * (f * dev);
    if (Cp) {
      write_zero(Cp, 81);
      const double g = P * f * rp.mu;
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j)
          for (int k = 0; k < 3; ++k)
            for (int l = 0; l < 3; ++l) {
              Cp[(3 * i + j) * 9 + 3 * k + l] =
                  g *
                  (0.5 * ((i == k) * (j == l) + (i == l) * (j == k)) - (i == j) * (k == l) / 3.0);
            }
    }
    if (dTdPp) {
      MapOut3 dTdP(dTdPp);
      dTdP = -Mat3::Identity() + (f * rp.mu) * dev;
    }
    return status;
  }

  const Mat3 n = dev / e;  // unit-J2 deviator of the rate
  const double x = inv.x;
  const bool mapped = o.lode_map == LodeMap::quadratic && o.lode_map_kappa != 0.0;
  const double xs = mapped ? std::clamp(x + o.lode_map_kappa * (1.0 - x * x), -1.0, 1.0) : x;
  ex->x_rate = x;
  ex->x_stress = xs;
  const RheologyPoint rp = rh.evaluate(I, xs);
  ex->mu = rp.mu;
  double f = 0.0, eff = 0.0;
  regularisation_factor(o, e, &f, &eff);
  if (e <= o.reference_rate) status = PointStatus::rest;  // regularised regime
  const double nu = capped ? 0.0 : rp.I_dmu_dI;
  const double s_mag = rp.mu * P * (f * e);  // sqrt(J2(sigma)); f e <= 1
  const Mat3 dir = mapped ? mapped_direction(n, x, xs) : n;
  T = -P * Mat3::Identity() + s_mag * dir;

  if (dTdPp) {
    MapOut3 dTdP(dTdPp);
    dTdP = -Mat3::Identity() + (e * f * (rp.mu - 0.5 * nu)) * dir;
  }
  if (!Cp) return status;
  if (mapped) {  // documented: FD tangent for the quadratic Lode map
    fd_tangent(rh, o, Dp, P, Cp);
    return status;
  }

  // C = P f [ n (x) (nu/2 n + (3 sqrt3/2) mu_x q) + mu (e f'/(2 f)) n (x) n + mu I_dev ],
  // q = dev(n^2) - (3/2) det(n) n  (e dx/dD, note §4 with J2(n) = 1).
  Mat3 g = (0.5 * nu + 0.5 * rp.mu * eff) * n;
  if (std::isfinite(rp.dmu_dx) && rp.dmu_dx != 0.0) {
    const Mat3 q = deviator(n * n) - (1.5 * n.determinant()) * n;
    g += (1.5 * kSqrt3 * rp.dmu_dx) * q;
  }  // non-finite dmu/dx (MC corner, WW Psi = 1/2 at TXC): subgradient, Lode term dropped
  const double pf = P * f;
  const double pfm = pf * rp.mu;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      const double nij = pf * n(i, j);
      double* row = Cp + (3 * i + j) * 9;
      for (int k = 0; k < 3; ++k) {
        for (int l = 0; l < 3; ++l) row[3 * k + l] = nij * g(k, l);
      }
      // mu I_dev: 1/2 (d_ik d_jl + d_il d_jk) - 1/3 d_ij d_kl
      row[3 * i + j] += 0.5 * pfm;
      row[3 * j + i] += 0.5 * pfm;
      if (i == j) {
        row[0] -= pfm / 3.0;
        row[4] -= pfm / 3.0;
        row[8] -= pfm / 3.0;
      }
    }
  }
  return status;
}

// evaluate_unchecked + overflow guard: finite inputs whose result is not representable (e.g.
// P = 1e300 with a regularised viscosity P/eps_r) give PointStatus::overflow, never inf/NaN.
PointStatus evaluate_core(const RheologyModel& rh, const TensorialOptions& o, const double* Dp,
                          double P, double* Tp, double* Cp, double* dTdPp, Extra* ex) {
  const PointStatus s = evaluate_unchecked(rh, o, Dp, P, Tp, Cp, dTdPp, ex);
  if (is_error(s)) return s;
  double sum = ex->mu + ex->inertial_number;
  for (int i = 0; i < 9; ++i) sum += Tp[i];
  if (Cp) {
    for (int i = 0; i < 81; ++i) sum += Cp[i];
  }
  if (dTdPp) {
    for (int i = 0; i < 9; ++i) sum += dTdPp[i];
  }
  if (std::isfinite(sum)) return s;
  write_zero(Tp, 9);
  if (Cp) write_zero(Cp, 81);
  if (dTdPp) write_zero(dTdPp, 9);
  return PointStatus::overflow;
}

// Central-difference tangent over the six symmetric directions (quadratic Lode map).
void fd_tangent(const RheologyModel& rh, const TensorialOptions& o, const double* Dp, double P,
                double* Cp) {
  double scale = 0.0;
  for (int i = 0; i < 9; ++i) scale = std::max(scale, std::abs(Dp[i]));
  const double h = 1e-6 * std::max(scale, o.reference_rate > 0.0 ? o.reference_rate : 1e-300);
  double Dq[9], Tplus[9], Tminus[9];
  Extra ex;
  for (int k = 0; k < 3; ++k) {
    for (int l = k; l < 3; ++l) {
      for (int sgn = 0; sgn < 2; ++sgn) {
        std::copy(Dp, Dp + 9, Dq);
        const double step = sgn == 0 ? h : -h;
        if (k == l) {
          Dq[3 * k + l] += step;
        } else {
          Dq[3 * k + l] += 0.5 * step;
          Dq[3 * l + k] += 0.5 * step;
        }
        evaluate_core(rh, o, Dq, P, sgn == 0 ? Tplus : Tminus, nullptr, nullptr, &ex);
      }
      for (int a = 0; a < 9; ++a) {
        const double v = (Tplus[a] - Tminus[a]) / (2.0 * h);
        Cp[a * 9 + 3 * k + l] = v;
        Cp[a * 9 + 3 * l + k] = v;
      }
    }
  }
}

}  // namespace

PointResult TensorialLaw::evaluate(const Mat3& rate, double pressure_value, Tangent9* tangent,
                                   Mat3* dstress_dpressure) const {
  using RowMat3 = Eigen::Matrix<double, 3, 3, Eigen::RowMajor>;
  PointResult r;
  const RowMat3 d_rm = rate;
  RowMat3 t_rm, dtdp_rm;
  Extra ex;
  r.status = evaluate_core(rheology_, options_, d_rm.data(), pressure_value, t_rm.data(),
                           tangent ? tangent->data() : nullptr,
                           dstress_dpressure ? dtdp_rm.data() : nullptr, &ex);
  r.stress = t_rm;
  if (dstress_dpressure) *dstress_dpressure = dtdp_rm;
  r.inertial_number = ex.inertial_number;
  r.lode_angle_rate = lode_angle_from_x(ex.x_rate);
  r.lode_angle_stress = lode_angle_from_x(ex.x_stress);
  r.mu = ex.mu;
  r.shear_rate = ex.shear_rate;
  return r;
}

std::size_t TensorialLaw::evaluate_batch(std::size_t n, const double* rate, const double* p,
                                         const BatchOutput& out) const {
  if (n > 0 && (!rate || !p || !out.stress)) {
    throw std::invalid_argument("evaluate_batch: rate, pressure and stress must be non-null");
  }
  std::size_t errors = 0;
  Extra ex;
  for (std::size_t i = 0; i < n; ++i) {
    const PointStatus s =
        evaluate_core(rheology_, options_, rate + 9 * i, p[i], out.stress + 9 * i,
                      out.tangent ? out.tangent + 81 * i : nullptr,
                      out.dstress_dpressure ? out.dstress_dpressure + 9 * i : nullptr, &ex);
    if (is_error(s)) ++errors;
    if (out.status) out.status[i] = s;
    if (out.inertial_number) out.inertial_number[i] = ex.inertial_number;
    if (out.mu) out.mu[i] = ex.mu;
    if (out.lode_angle_rate) out.lode_angle_rate[i] = lode_angle_from_x(ex.x_rate);
  }
  return errors;
}

Mandel6 tangent_to_mandel(const Tangent9& c) {
  static constexpr int ii[6] = {0, 1, 2, 0, 0, 1};
  static constexpr int jj[6] = {0, 1, 2, 1, 2, 2};
  Mandel6 m;
  for (int a = 0; a < 6; ++a) {
    const double wa = a < 3 ? 1.0 : 1.4142135623730951;
    for (int b = 0; b < 6; ++b) {
      const double wb = b < 3 ? 1.0 : 1.4142135623730951;
      m(a, b) = wa * wb * c(3 * ii[a] + jj[a], 3 * ii[b] + jj[b]);
    }
  }
  return m;
}

}  // namespace lode::constitutive
