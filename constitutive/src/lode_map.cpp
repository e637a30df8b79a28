// The Lode map theta_sigma = g(theta_D; I) (lode_map.hpp) and its partials for the tensorial
// law (lode_map_detail.hpp).
#include "lode/constitutive/lode_map.hpp"

#include <cmath>
#include <sstream>

#include "dual.hpp"
#include "lode_map_detail.hpp"

namespace lode::constitutive {

bool LodeAngleMap::IsIdentity() const {
  for (int k = 0; k < std::min(terms, kMaxLodeMapTerms); ++k) {
    if (c[k] != 0.0 || c_log_i[k] != 0.0) return false;
  }
  return true;
}

bool LodeAngleMap::DependsOnInertialNumber() const {
  for (int k = 0; k < std::min(terms, kMaxLodeMapTerms); ++k) {
    if (c_log_i[k] != 0.0) return true;
  }
  return false;
}

double LodeAngleMap::Ell(double inertial_number) const {
  if (!DependsOnInertialNumber()) return 0.0;
  return std::log(std::clamp(inertial_number, inertial_number_min, inertial_number_max) /
                  reference_inertial_number);
}

bool LodeAngleMap::EllVaries(double inertial_number) const {
  return DependsOnInertialNumber() && inertial_number > inertial_number_min &&
         inertial_number < inertial_number_max;
}

double LodeAngleMap::XStress(double x, double inertial_number) const {
  const double xs = LodeMapXStress(x, c.data(), c_log_i.data(), terms, Ell(inertial_number));
  return std::clamp(xs, -1.0, 1.0);
}

double LodeAngleMap::ThetaStress(double theta, double inertial_number) const {
  return std::asin(XStress(std::clamp(std::sin(3.0 * theta), -1.0, 1.0), inertial_number)) / 3.0;
}

double LodeAngleMap::Slope(double x, double inertial_number) const {
  const double l = Ell(inertial_number);
  double h = 0.0, hx = 0.0;
  for (int k = terms - 1; k >= 0; --k) {
    const double ck = c[k] + c_log_i[k] * l;
    hx = hx * x + h;
    h = h * x + ck;
  }
  return 1.0 - 2.0 * x * h + (1.0 - x) * (1.0 + x) * hx;
}

bool LodeAngleMap::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error) *error = m;
    return false;
  };
  if (terms < 0 || terms > kMaxLodeMapTerms) {
    return fail("lode_map_coefficients: at most " + std::to_string(kMaxLodeMapTerms) + " terms");
  }
  for (int k = 0; k < terms; ++k) {
    if (!std::isfinite(c[k])) return fail("lode_map_coefficients: must be finite");
    if (!std::isfinite(c_log_i[k])) return fail("lode_map_log_i_coefficients: must be finite");
  }
  const bool dep = DependsOnInertialNumber();
  if (dep) {
    if (!(std::isfinite(reference_inertial_number) && reference_inertial_number > 0.0)) {
      return fail("lode_map_reference_inertial_number: must be finite and > 0");
    }
    if (!(inertial_number_min > 0.0 && std::isfinite(inertial_number_max) &&
          inertial_number_max >= inertial_number_min)) {
      return fail(
          "lode_map_inertial_number_range: needs 0 < min <= max < inf with I-dependent "
          "coefficients");
    }
  } else if (!(inertial_number_min >= 0.0 && inertial_number_max >= inertial_number_min)) {
    return fail("lode_map_inertial_number_range: needs 0 <= min <= max");
  }
  // Monotone at both ends of the range (hence everywhere, see the header).
  for (double inertial : {inertial_number_min, inertial_number_max}) {
    for (int i = 0; i <= 2000; ++i) {
      const double x = std::clamp(-1.0 + 1e-3 * i, -1.0, 1.0);
      const double s = Slope(x, inertial);
      if (!(s >= -1e-12)) {
        std::ostringstream m;
        m << "lode_map_coefficients: the map is not monotone (dx_sigma/dx_D = " << s
          << " at x_D = " << x << (dep ? ", I = " + std::to_string(inertial) : std::string())
          << ")";
        return fail(m.str());
      }
    }
    if (!dep) break;
  }
  return true;
}

LodeAngleMap QuadraticLodeMap(double kappa) {
  LodeAngleMap m;
  m.terms = 1;
  m.c[0] = kappa;
  return m;
}

namespace detail {

namespace {

// Functions of z = t^2 that are smooth in z, with their z-derivatives; series near 0.
struct ValueSlope {
  double v, d;
};
ValueSlope AtanOverRoot(double z) {  // atan(t)/t
  if (z < 1e-3) {
    return {1 - z * (1.0 / 3 - z * (1.0 / 5 - z * (1.0 / 7 - z * (1.0 / 9 - z / 11)))),
            -1.0 / 3 + z * (2.0 / 5 - z * (3.0 / 7 - z * (4.0 / 9 - z * 5.0 / 11)))};
  }
  const double t = std::sqrt(z), f = std::atan(t) / t;
  return {f, (1.0 / (1.0 + z) - f) / (2.0 * z)};
}
ValueSlope SinOverRoot(double z) {  // sin(t)/t
  if (z < 1e-3) {
    return {1 - z * (1.0 / 6 - z * (1.0 / 120 - z * (1.0 / 5040 - z / 362880))),
            -1.0 / 6 + z * (1.0 / 60 - z * (1.0 / 1680 - z / 90720))};
  }
  const double t = std::sqrt(z), g = std::sin(t) / t;
  return {g, (std::cos(t) - g) / (2.0 * z)};
}
ValueSlope CosRoot(double z) {  // cos(t)
  if (z < 1e-3) {
    return {1 - z * (0.5 - z * (1.0 / 24 - z * (1.0 / 720 - z / 40320))),
            -0.5 + z * (1.0 / 12 - z * (1.0 / 240 - z / 10080))};
  }
  const double t = std::sqrt(z);
  return {std::cos(t), -std::sin(t) / (2.0 * t)};
}
Dual Apply(ValueSlope (*f)(double), const Dual& z) {
  const ValueSlope r = f(z.v);
  return {r.v, r.d * z.d};
}
Dual Atan2(const Dual& y, const Dual& x) {
  const double r2 = x.v * x.v + y.v * y.v;
  return {std::atan2(y.v, x.v), (x.v * y.d - y.v * x.d) / r2};
}
Dual ClampValue(const Dual& a, double lo, double hi) {
  if (a.v < lo) return Dual(lo);
  if (a.v > hi) return Dual(hi);
  return a;
}

constexpr double kSqrt3Local = 1.7320508075688772935;

// x_sigma, cos(Delta) and beta (lode_map_detail.hpp) at (x, ell), carrying one derivative.
void MapEval(const LodeAngleMap& m, const Dual& x, const Dual& ell, Dual* xs, Dual* cd,
             Dual* beta) {
  Dual h(0.0);
  for (int k = m.terms - 1; k >= 0; --k) h = h * x + (Dual(m.c[k]) + Dual(m.c_log_i[k]) * ell);
  const Dual one(1.0);
  const Dual c2 = (one - x) * (one + x);  // cos^2(3 theta_D)
  *xs = ClampValue(x + c2 * h, -1.0, 1.0);
  // cos(3 theta_sigma)/cos(3 theta_D) = sqrt((1 + (1 - x) h)(1 - (1 + x) h)), both factors
  // >= 0 for a monotone map (x_sigma in [-1, 1]).
  const Dual a = ClampValue(one + (one - x) * h, 0.0, 1e300);
  const Dual b = ClampValue(one - (one + x) * h, 0.0, 1e300);
  const Dual ab = a * b;
  const Dual r = ab.v > 0.0 ? sqrt(ab) : Dual(0.0);
  const Dual s3 = *xs - r * x;         // sin(3 Delta) / cos(3 theta_D)
  const Dual c3 = c2 * r + x * (*xs);  // cos(3 Delta)
  Dual sin_over_c;                     // sin(Delta) / cos(3 theta_D)
  if (c3.v > 0.5) {                    // |3 Delta| < 60 deg: smooth in x through c2 only
    const Dual t = s3 / c3;
    const Dual delta_over_c = (s3 / (Dual(3.0) * c3)) * Apply(AtanOverRoot, c2 * t * t);
    const Dual d2 = c2 * delta_over_c * delta_over_c;  // Delta^2
    sin_over_c = delta_over_c * Apply(SinOverRoot, d2);
    *cd = Apply(CosRoot, d2);
  } else {  // far from the meridians (there Delta -> 0 and c3 -> 1): cos(3 theta_D) > 0
    const Dual c = sqrt(c2);
    const Dual delta = Atan2(c * s3, c3) / Dual(3.0);
    sin_over_c = sin(delta) / c;
    *cd = cos(delta);
  }
  *beta = Dual(kSqrt3Local) * sin_over_c;
}

}  // namespace

LodeMapPartials ComputeLodeMapPartials(const LodeAngleMap& map, double x, double inertial_number) {
  const double xc = std::clamp(x, -1.0, 1.0);
  const double l = map.Ell(inertial_number);
  LodeMapPartials p;
  Dual xs, cd, beta;
  MapEval(map, Dual(xc, 1.0), Dual(l, 0.0), &xs, &cd, &beta);
  p.xs = xs.v;
  p.dxs_dx = xs.d;
  p.cd = cd.v;
  p.dcd_dx = cd.d;
  p.beta = beta.v;
  p.dbeta_dx = beta.d;
  if (map.DependsOnInertialNumber()) {
    MapEval(map, Dual(xc, 0.0), Dual(l, 1.0), &xs, &cd, &beta);
    p.dxs_dl = xs.d;
    p.dcd_dl = cd.d;
    p.dbeta_dl = beta.d;
  }
  return p;
}

}  // namespace detail

}  // namespace lode::constitutive
