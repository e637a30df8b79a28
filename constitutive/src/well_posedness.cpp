// Barker et al. (2015) well-posedness criterion of μ(I) (well_posedness.hpp).
#include "lode/constitutive/well_posedness.hpp"

#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

namespace lode::constitutive {

double BarkerDiscriminant(double mu, double i_dmu_di) {
  if (!(mu > 0.0)) return std::numeric_limits<double>::infinity();
  const double c = i_dmu_di / mu;
  const double h = 1.0 - 0.5 * c;
  return 4.0 * c * c - 4.0 * c + mu * mu * h * h;
}

bool IsWellPosed(double mu, double i_dmu_di) {
  return BarkerDiscriminant(mu, i_dmu_di) < 0.0;
}

bool BarkerSlopeWindow(double mu, double* c_minus, double* c_plus) {
  const double m2 = mu * mu;
  const double d = 1.0 - 0.5 * m2;
  if (!(d > 0.0)) return false;
  const double den = 8.0 + 0.5 * m2;
  const double r = 4.0 * std::sqrt(d);
  // c₋ by the product of the roots (μ² / (4 + μ²/4)) to avoid cancellation at small μ.
  *c_plus = (4.0 + m2 + r) / den;
  *c_minus = (m2 / (4.0 + 0.25 * m2)) / *c_plus;
  return true;
}

std::vector<InertialRange> WellPosedRanges(const MuOfI& law, double lo, double hi,
                                           int points_per_decade) {
  return WellPosedRanges(std::function<bool(double)>([&](double inertial) {
                           double m = 0.0, n = 0.0;
                           law(inertial, &m, &n);
                           return IsWellPosed(m, n);
                         }),
                         lo, hi, points_per_decade);
}

std::vector<InertialRange> WellPosedRanges(const std::function<bool(double)>& ok, double lo,
                                           double hi, int points_per_decade) {
  if (!(lo > 0.0 && hi > lo && std::isfinite(hi))) {
    throw std::invalid_argument("WellPosedRanges: need 0 < I_lo < I_hi (finite)");
  }
  if (points_per_decade < 2) throw std::invalid_argument("WellPosedRanges: points_per_decade >= 2");
  // Edge between a (state sa) and b (the other state) by bisection in log I.
  auto edge = [&](double a, double b, bool sa) {
    double la = std::log(a), lb = std::log(b);
    for (int it = 0; it < 200 && std::fabs(lb - la) > 1e-12; ++it) {
      const double mid = 0.5 * (la + lb);
      if (ok(std::exp(mid)) == sa) {
        la = mid;
      } else {
        lb = mid;
      }
    }
    return std::exp(0.5 * (la + lb));
  };
  const double decades = std::log10(hi / lo);
  const int n = std::max(2, static_cast<int>(std::ceil(decades * points_per_decade)) + 1);
  std::vector<InertialRange> out;
  double prev_i = lo;
  bool prev = ok(lo);
  double start = lo;
  for (int k = 1; k < n; ++k) {
    const double inertial =
        k == n - 1 ? hi : lo * std::pow(hi / lo, static_cast<double>(k) / (n - 1));
    const bool s = ok(inertial);
    if (s != prev) {
      const double e = edge(prev_i, inertial, prev);
      if (prev) {
        out.push_back({start, e});
      } else {
        start = e;
      }
    }
    prev = s;
    prev_i = inertial;
  }
  if (prev) out.push_back({start, hi});
  return out;
}

std::string FormatRanges(const std::vector<InertialRange>& ranges) {
  if (ranges.empty()) return "none";
  std::string s;
  char buf[96];
  for (const auto& r : ranges) {
    std::snprintf(buf, sizeof(buf), "[%.3g, %.3g]", r.min, r.max);
    if (!s.empty()) s += " U ";
    s += buf;
  }
  return s;
}

bool RangeCovers(const std::vector<InertialRange>& ranges, double lo, double hi) {
  for (const auto& r : ranges) {
    if (r.min <= lo && hi <= r.max) return true;
  }
  return false;
}

}  // namespace lode::constitutive
