// Rate law mu = mu_c + A I^alpha and mu(I, theta) (docs/reference/envelopes.md §6).
#include "lode/constitutive/rate_law.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "dual.hpp"
#include "lode/constitutive/envelope_kernels.hpp"
#include "lode/constitutive/file_io.hpp"
#include "tensorial_detail.hpp"

namespace lode::constitutive {

namespace k = kernels;
using detail::Dual;

namespace {

constexpr std::size_t kMaxFlowTypeLaws = 32;

std::string Fmt(double v) {
  std::ostringstream os;
  os.precision(17);
  os << v;
  return os.str();
}

}  // namespace

// ---- PowerLaw -------------------------------------------------------------------------

double PowerLaw::Mu(double inertial_number) const {
  return k::PowerLawMu(mu_c, a, alpha, inertial_number);
}

double PowerLaw::DmuDi(double inertial_number) const {
  if (!(inertial_number > 0.0)) {
    if (a == 0.0 || alpha > 1.0) return 0.0;
    if (alpha == 1.0) return a;
    return std::numeric_limits<double>::infinity();
  }
  return alpha * a * std::pow(inertial_number, alpha - 1.0);
}

double PowerLaw::IDmuDi(double inertial_number) const {
  if (!(inertial_number > 0.0)) return 0.0;
  return alpha * a * std::pow(inertial_number, alpha);
}

double PowerLaw::InertialNumber(double mu_value) const {
  if (!(mu_value > mu_c) || !(a > 0.0)) return 0.0;
  return std::pow((mu_value - mu_c) / a, 1.0 / alpha);
}

bool PowerLaw::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error) *error = m;
    return false;
  };
  if (!(std::isfinite(mu_c) && mu_c >= 0.0)) return fail("mu_c: must be finite and >= 0");
  if (!(std::isfinite(a) && a >= 0.0)) return fail("A: must be finite and >= 0");
  if (!(std::isfinite(alpha) && alpha > 0.0)) return fail("alpha: must be finite and > 0");
  return true;
}

// ---- JopLaw ---------------------------------------------------------------------------

double JopLaw::Mu(double inertial_number) const {
  if (!(inertial_number > 0.0)) return mu_1;
  if (std::isinf(inertial_number)) return mu_2;
  return mu_1 + (mu_2 - mu_1) * (inertial_number / (inertial_number + i_0));
}

double JopLaw::DmuDi(double inertial_number) const {
  const double inertial = inertial_number > 0.0 ? inertial_number : 0.0;
  if (std::isinf(inertial)) return 0.0;
  const double s = inertial + i_0;
  return (mu_2 - mu_1) * i_0 / (s * s);
}

double JopLaw::IDmuDi(double inertial_number) const {
  if (!(inertial_number > 0.0) || std::isinf(inertial_number)) return 0.0;
  const double s = inertial_number + i_0;
  return (mu_2 - mu_1) * (inertial_number / s) * (i_0 / s);
}

double JopLaw::InertialNumber(double mu_value) const {
  if (!(mu_value > mu_1)) return 0.0;
  if (!(mu_value < mu_2)) return std::numeric_limits<double>::infinity();
  return i_0 * (mu_value - mu_1) / (mu_2 - mu_value);
}

bool JopLaw::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error) *error = m;
    return false;
  };
  if (!(std::isfinite(mu_1) && mu_1 >= 0.0)) return fail("mu_1: must be finite and >= 0");
  if (!(std::isfinite(mu_2) && mu_2 >= mu_1)) return fail("mu_2: must be finite and >= mu_1");
  if (!(std::isfinite(i_0) && i_0 > 0.0)) return fail("I_0: must be finite and > 0");
  return true;
}

std::string_view ToString(RateLawKind kind) {
  return kind == RateLawKind::kJop ? "jop" : "power";
}

RateLawKind RateLawKindFromString(std::string_view name) {
  if (name == "power") return RateLawKind::kPower;
  if (name == "jop") return RateLawKind::kJop;
  throw std::invalid_argument("unknown rate law '" + std::string(name) +
                              "' (expected power or jop)");
}

// ---- forms ----------------------------------------------------------------------------

std::string_view ToString(RateLawForm form) {
  switch (form) {
    case RateLawForm::kSeparable:
      return "separable";
    case RateLawForm::kPerFlowType:
      return "per_flow_type";
    case RateLawForm::kLodeDependentA:
      return "lode_dependent_A";
  }
  return "?";
}

RateLawForm RateLawFormFromString(std::string_view name) {
  for (RateLawForm f :
       {RateLawForm::kSeparable, RateLawForm::kPerFlowType, RateLawForm::kLodeDependentA}) {
    if (name == ToString(f)) return f;
  }
  throw std::invalid_argument("unknown rate-law form '" + io::Excerpt(name) +
                              "' (expected separable, per_flow_type or lode_dependent_A)");
}

namespace {

void CheckLaw(const char* where, const PowerLaw& law) {
  std::string err;
  if (!law.IsValid(&err)) throw std::invalid_argument(std::string(where) + "." + err);
}

void CheckLaw(const char* where, const JopLaw& law) {
  std::string err;
  if (!law.IsValid(&err)) throw std::invalid_argument(std::string(where) + "." + err);
}

// ---- monotone piecewise-cubic Hermite interpolation (Fritsch-Carlson / PCHIP) ----------
// Slopes: weighted harmonic mean of the adjacent secants inside (0 at a local extremum), the
// shape-preserving three-point formula at the ends. Templated so that node values may carry a
// derivative (Dual) with respect to I.

template <typename T>
T PchipInteriorSlope(double h0, double h1, const T& d0, const T& d1) {
  if (!(d0 * d1 > T(0.0))) return T(0.0);
  const double w1 = 2.0 * h1 + h0;
  const double w2 = h1 + 2.0 * h0;
  return T(w1 + w2) / (T(w1) / d0 + T(w2) / d1);
}

template <typename T>
T PchipEndSlope(double h0, double h1, const T& d0, const T& d1) {
  T m = (T(2.0 * h0 + h1) * d0 - T(h0) * d1) / T(h0 + h1);
  if (m * d0 <= T(0.0)) return T(0.0);
  if (d0 * d1 <= T(0.0) && ((m > T(0.0) ? m : -m) > T(3.0) * (d0 > T(0.0) ? d0 : -d0))) {
    return T(3.0) * d0;
  }
  return m;
}

// Slope at node i of n (x ascending).
template <typename T>
T PchipSlope(const double* x, const T* y, std::size_t n, std::size_t i) {
  if (n == 2) return (y[1] - y[0]) / T(x[1] - x[0]);
  auto secant = [&](std::size_t j) { return (y[j + 1] - y[j]) / T(x[j + 1] - x[j]); };
  if (i == 0) return PchipEndSlope(x[1] - x[0], x[2] - x[1], secant(0), secant(1));
  if (i == n - 1) {
    return PchipEndSlope(x[n - 1] - x[n - 2], x[n - 2] - x[n - 3], secant(n - 2), secant(n - 3));
  }
  return PchipInteriorSlope(x[i] - x[i - 1], x[i + 1] - x[i], secant(i - 1), secant(i));
}

template <typename T>
void PchipEval(const double* x, const T* y, std::size_t n, double xq, T* value, T* dvalue) {
  if (xq <= x[0]) {
    *value = y[0];
    *dvalue = T(0.0);
    return;
  }
  if (xq >= x[n - 1]) {
    *value = y[n - 1];
    *dvalue = T(0.0);
    return;
  }
  std::size_t i = 0;
  while (i + 2 < n && xq > x[i + 1]) ++i;
  const double h = x[i + 1] - x[i];
  const double t = (xq - x[i]) / h;
  const T m0 = PchipSlope(x, y, n, i);
  const T m1 = PchipSlope(x, y, n, i + 1);
  const double t2 = t * t, t3 = t2 * t;
  *value = T(2 * t3 - 3 * t2 + 1) * y[i] + T((t3 - 2 * t2 + t) * h) * m0 +
           T(-2 * t3 + 3 * t2) * y[i + 1] + T((t3 - t2) * h) * m1;
  *dvalue = (T(6 * t2 - 6 * t) * y[i] + T((3 * t2 - 4 * t + 1) * h) * m0 +
             T(-6 * t2 + 6 * t) * y[i + 1] + T((3 * t2 - 2 * t) * h) * m1) /
            T(h);
}

// ---- fast paths for the separable forms -----------------------------------------------

// mu and I dmu/dI of a power law, computing I^alpha once.
inline void PowerEval(const PowerLaw& l, double inertial, double* mu, double* nu) {
  if (inertial > 0.0 && l.a != 0.0) {
    // I^(1/2) and I^1 exactly (correctly rounded) and 5x cheaper than pow (alpha = 1/2 is
    // the common exponent, envelopes.md §6).
    const double ia = l.alpha == 0.5   ? std::sqrt(inertial)
                      : l.alpha == 1.0 ? inertial
                                       : std::pow(inertial, l.alpha);
    const double t = l.a * ia;
    *mu = l.mu_c + t;
    *nu = l.alpha * t;
  } else {
    *mu = l.mu_c;
    *nu = 0.0;
  }
}

}  // namespace

RheologyModel RheologyModel::Separable(EnvelopeKind kind, const PowerLaw& mu_txc) {
  if (kind == EnvelopeKind::kWw) {
    throw std::invalid_argument("Separable: ww needs two power laws (SeparableWillamWarnke)");
  }
  CheckLaw("mu_txc", mu_txc);
  if (kind == EnvelopeKind::kDp && !(mu_txc.mu_c > 0.0)) {
    throw std::invalid_argument("mu_txc.mu_c: must be > 0 for dp");
  }
  RheologyModel m;
  m.form_ = RateLawForm::kSeparable;
  m.kind_ = kind;
  m.txc_ = mu_txc;
  return m;
}

RheologyModel RheologyModel::SeparableWillamWarnke(const PowerLaw& mu_txc, const PowerLaw& mu_txe) {
  CheckLaw("mu_txc", mu_txc);
  CheckLaw("mu_txe", mu_txe);
  if (!(mu_txc.mu_c > 0.0)) throw std::invalid_argument("mu_txc.mu_c: must be > 0 for ww");
  RheologyModel m;
  m.form_ = RateLawForm::kSeparable;
  m.kind_ = EnvelopeKind::kWw;
  m.txc_ = mu_txc;
  m.txe_ = mu_txe;
  return m;
}

RheologyModel RheologyModel::SeparableJop(EnvelopeKind kind, const JopLaw& mu_txc) {
  if (kind == EnvelopeKind::kWw) {
    throw std::invalid_argument("SeparableJop: ww needs two laws (SeparableWillamWarnkeJop)");
  }
  CheckLaw("mu_txc", mu_txc);
  if (kind == EnvelopeKind::kDp && !(mu_txc.mu_1 > 0.0)) {
    throw std::invalid_argument("mu_txc.mu_1: must be > 0 for dp");
  }
  RheologyModel m;
  m.form_ = RateLawForm::kSeparable;
  m.law_kind_ = RateLawKind::kJop;
  m.kind_ = kind;
  m.txc_jop_ = mu_txc;
  return m;
}

RheologyModel RheologyModel::SeparableWillamWarnkeJop(const JopLaw& mu_txc, const JopLaw& mu_txe) {
  CheckLaw("mu_txc", mu_txc);
  CheckLaw("mu_txe", mu_txe);
  if (!(mu_txc.mu_1 > 0.0)) throw std::invalid_argument("mu_txc.mu_1: must be > 0 for ww");
  RheologyModel m;
  m.form_ = RateLawForm::kSeparable;
  m.law_kind_ = RateLawKind::kJop;
  m.kind_ = EnvelopeKind::kWw;
  m.txc_jop_ = mu_txc;
  m.txe_jop_ = mu_txe;
  return m;
}

void RheologyModel::TxcEval(double inertial, double* mu, double* nu) const {
  if (law_kind_ == RateLawKind::kJop) {
    *mu = txc_jop_.Mu(inertial);
    *nu = txc_jop_.IDmuDi(inertial);
    return;
  }
  PowerEval(txc_, inertial, mu, nu);
}
double RheologyModel::TxcMu(double inertial) const {
  return law_kind_ == RateLawKind::kJop ? txc_jop_.Mu(inertial) : txc_.Mu(inertial);
}
double RheologyModel::TxeMu(double inertial) const {
  return law_kind_ == RateLawKind::kJop ? txe_jop_.Mu(inertial) : txe_.Mu(inertial);
}
double RheologyModel::TxcDmuDi0() const {
  return law_kind_ == RateLawKind::kJop ? txc_jop_.DmuDi(0.0) : txc_.DmuDi(0.0);
}
double RheologyModel::TxeDmuDi0() const {
  return law_kind_ == RateLawKind::kJop ? txe_jop_.DmuDi(0.0) : txe_.DmuDi(0.0);
}

RheologyModel RheologyModel::PerFlowType(std::vector<FlowTypeLaw> laws) {
  if (laws.size() < 2 || laws.size() > kMaxFlowTypeLaws) {
    throw std::invalid_argument("laws: need between 2 and " + std::to_string(kMaxFlowTypeLaws) +
                                " flow types (got " + std::to_string(laws.size()) + ")");
  }
  for (std::size_t i = 0; i < laws.size(); ++i) {
    const std::string where = "laws[" + std::to_string(i) + "]";
    const double th = laws[i].theta;
    if (!(std::isfinite(th) && th >= -kPiOver6 - 1e-12 && th <= kPiOver6 + 1e-12)) {
      throw std::invalid_argument(where + ".theta: must be in [-pi/6, pi/6] (got " + Fmt(th) + ")");
    }
    laws[i].theta = std::clamp(th, -kPiOver6, kPiOver6);
    CheckLaw(where.c_str(), laws[i].law);
  }
  std::sort(laws.begin(), laws.end(),
            [](const FlowTypeLaw& a, const FlowTypeLaw& b) { return a.theta < b.theta; });
  RheologyModel m;
  m.form_ = RateLawForm::kPerFlowType;
  for (const auto& l : laws) m.node_x_.push_back(std::sin(3.0 * l.theta));
  for (std::size_t i = 1; i < laws.size(); ++i) {
    if (!(m.node_x_[i] > m.node_x_[i - 1])) {
      throw std::invalid_argument("laws: two flow types have the same theta (" +
                                  Fmt(laws[i].theta) + ")");
    }
  }
  m.nodes_ = std::move(laws);
  return m;
}

RheologyModel RheologyModel::LodeDependentA(const Envelope& mu_c, double a_txc,
                                            const Envelope& a_shape, double alpha) {
  if (!(std::isfinite(a_txc) && a_txc >= 0.0)) {
    throw std::invalid_argument("A.txc: must be finite and >= 0 (got " + Fmt(a_txc) + ")");
  }
  if (!(std::isfinite(alpha) && alpha > 0.0)) {
    throw std::invalid_argument("alpha: must be finite and > 0 (got " + Fmt(alpha) + ")");
  }
  if (!(a_shape.MuTxc() > 0.0)) {
    throw std::invalid_argument("A.shape: the shape envelope needs mu_txc > 0");
  }
  RheologyModel m;
  m.form_ = RateLawForm::kLodeDependentA;
  m.kind_ = mu_c.Kind();
  m.mu_c_env_ = mu_c;
  m.a_shape_ = a_shape;
  m.a_txc_ = a_txc;
  m.txc_ = PowerLaw{mu_c.MuTxc(), a_txc, alpha};
  return m;
}

RheologyPoint RheologyModel::Evaluate(double inertial_number, double x) const {
  if (form_ == RateLawForm::kSeparable) {
    RheologyPoint out;
    EvaluateSeparable(1, &inertial_number, &x, &out, GetKernelIsa());
    return out;
  }
  x = k::ClampUnitX(x);
  const double inertial = inertial_number > 0.0 ? inertial_number : 0.0;
  RheologyPoint out;
  auto finish_di = [&](double i_dmu, double dmu_at_zero) {
    out.i_dmu_di = i_dmu;
    out.dmu_di = inertial > 0.0 ? i_dmu / inertial : dmu_at_zero;
  };
  switch (form_) {
    case RateLawForm::kSeparable:
      break;  // handled above
    case RateLawForm::kPerFlowType: {
      const std::size_t n = nodes_.size();
      std::array<Dual, kMaxFlowTypeLaws> y;
      bool inf_at_zero = false;
      std::array<Dual, kMaxFlowTypeLaws> y0;
      for (std::size_t i = 0; i < n; ++i) {
        y[i] = Dual(nodes_[i].law.Mu(inertial), nodes_[i].law.IDmuDi(inertial));
        if (!(inertial > 0.0)) {
          const double d0 = nodes_[i].law.DmuDi(0.0);
          if (!std::isfinite(d0)) inf_at_zero = true;
          y0[i] = Dual(y[i].v, std::isfinite(d0) ? d0 : 0.0);
        }
      }
      Dual v, dv;
      PchipEval(node_x_.data(), y.data(), n, x, &v, &dv);
      out.mu = v.v;
      out.dmu_dx = dv.v;
      double at_zero = 0.0;
      if (!(inertial > 0.0)) {
        Dual v0, dv0;
        PchipEval(node_x_.data(), y0.data(), n, x, &v0, &dv0);
        at_zero = inf_at_zero ? std::numeric_limits<double>::infinity() : v0.d;
      }
      finish_di(v.d, at_zero);
      return out;
    }
    case RateLawForm::kLodeDependentA: {
      const double shape = a_shape_.MuX(x) / a_shape_.MuTxc();
      const double a = a_txc_ * shape;
      const double alpha = txc_.alpha;
      const double ia = inertial > 0.0 ? std::pow(inertial, alpha) : 0.0;
      out.mu = mu_c_env_.MuX(x) + a * ia;
      out.i_dmu_di = alpha * a * ia;
      if (inertial > 0.0) {
        out.dmu_di = alpha * a * std::pow(inertial, alpha - 1.0);
      } else {
        out.dmu_di = (a == 0.0 || alpha > 1.0) ? 0.0
                     : alpha == 1.0            ? a
                                               : std::numeric_limits<double>::infinity();
      }
      out.dmu_dx = mu_c_env_.DmuDx(x);
      if (ia > 0.0 && a_txc_ > 0.0) {
        out.dmu_dx += a_txc_ * ia * a_shape_.DmuDx(x) / a_shape_.MuTxc();
      }
      return out;
    }
  }
  return out;
}

void RheologyModel::EvaluateN(std::size_t n, const double* inertial_number, const double* x,
                              RheologyPoint* out) const {
  EvaluateN(n, inertial_number, x, out, GetKernelIsa());
}

void RheologyModel::EvaluateN(std::size_t n, const double* inertial_number, const double* x,
                              RheologyPoint* out, KernelIsa isa) const {
  if (!KernelIsaSupported(isa)) {
    throw std::invalid_argument("evaluate_n: kernel instruction set " + std::string(ToString(isa)) +
                                " is not supported here");
  }
  if (form_ == RateLawForm::kSeparable) {
    EvaluateSeparable(n, inertial_number, x, out, isa);
    return;
  }
  for (std::size_t i = 0; i < n; ++i) out[i] = Evaluate(inertial_number[i], x[i]);
}

// The separable forms over chunks of points. DP, MN, LD and WW run the vectorised kernel
// (block_kernels.cpp: stage by stage, branch-free, one lane per point); MC (which needs theta,
// through asin, cos and sin) runs stage by stage here. Either way the arithmetic per point
// does not depend on n or on the instruction set, so Evaluate() (n = 1) and EvaluateN()
// agree bit for bit.
void RheologyModel::EvaluateSeparable(std::size_t n, const double* inertial_number,
                                      const double* x_in, RheologyPoint* out, KernelIsa isa) const {
  constexpr std::size_t kChunk = detail::kBlock;
  const double inf = std::numeric_limits<double>::infinity();
  for (std::size_t b = 0; b < n; b += kChunk) {
    const std::size_t m = std::min(kChunk, n - b);
    RheologyPoint* o = out + b;
    double inertial[kChunk], x[kChunk];
    for (std::size_t i = 0; i < m; ++i) {
      x[i] = k::ClampUnitX(x_in[b + i]);
      inertial[i] = inertial_number[b + i] > 0.0 ? inertial_number[b + i] : 0.0;
    }
    if (kind_ != EnvelopeKind::kMc) {
      double mu[kChunk], inu[kChunk], dx[kChunk], dm[kChunk];
      detail::SeparableEnvelope(isa, *this, m, inertial, x, mu, inu, dx, dm);
      for (std::size_t i = 0; i < m; ++i) {
        RheologyPoint r;
        r.mu = mu[i];
        r.i_dmu_di = inu[i];
        r.dmu_dx = dx[i];
        if (inertial[i] > 0.0) {
          r.dmu_di = inu[i] / inertial[i];
        } else if (kind_ == EnvelopeKind::kWw) {
          // I = 0: both laws at mu_c; dmu/dI from the laws' slopes at 0 (infinite if alpha < 1).
          const double mc = TxcMu0(), me = TxeMu0();
          const double dc = TxcDmuDi0(), de = TxeDmuDi0();
          if (std::isfinite(dc) && std::isfinite(de)) {
            double psi = me / mc;
            double dpsi = (de * mc - me * dc) / (mc * mc);
            if (psi <= 0.5 || psi >= 1.0) {
              psi = std::clamp(psi, 0.5, 1.0);
              dpsi = 0.0;
            }
            r.dmu_di = k::WwMu(Dual(mc, dc), Dual(psi, dpsi), x[i]).d;
          } else {
            r.dmu_di = inf;
          }
        } else {  // dp, mn, ld: dmu/dI = dmu/dM dM/dI at 0
          const double d0 = TxcDmuDi0();
          r.dmu_di =
              std::isfinite(d0) ? dm[i] * d0 : (dm[i] != 0.0 && TxcRateDependent() ? inf : 0.0);
        }
        o[i] = r;
      }
      continue;
    }
    // MC through s(I) = 3 M / (2 sqrt3 + M), capped at kMaxSinPhi.
    double mu[kChunk], nu[kChunk];
    for (std::size_t i = 0; i < m; ++i) TxcEval(inertial[i], &mu[i], &nu[i]);
    double s[kChunk], ds_dm[kChunk];
    for (std::size_t i = 0; i < m; ++i) {
      const double m_law = mu[i];
      s[i] = k::SinPhiFromMuTxc(m_law);
      ds_dm[i] = 6.0 * kSqrt3 / ((2.0 * kSqrt3 + m_law) * (2.0 * kSqrt3 + m_law));
      if (s[i] > kMaxSinPhi) {
        s[i] = kMaxSinPhi;
        ds_dm[i] = 0.0;
      }
    }
    double ev_mu[kChunk], ev_ds[kChunk], ev_dx[kChunk], th[kChunk];
    for (std::size_t i = 0; i < m; ++i) th[i] = LodeAngleFromX(x[i]);
    for (std::size_t i = 0; i < m; ++i) {
      const double ct = std::cos(th[i]), st = std::sin(th[i]);
      const double si = s[i];
      const double den = ct + si * st / kSqrt3;
      ev_mu[i] = si / den;
      ev_ds[i] = ct / (den * den);
      ev_dx[i] = si == 0.0 ? 0.0
                           : (si * (st - si * ct / kSqrt3) / (den * den)) /
                                 (3.0 * std::sqrt(std::max(0.0, 1.0 - x[i] * x[i])));
    }
    for (std::size_t i = 0; i < m; ++i) {
      const Dual mu_d(ev_mu[i], ev_ds[i] * ds_dm[i] * nu[i]);
      RheologyPoint r;
      r.mu = mu_d.v;
      r.dmu_dx = ev_dx[i];
      r.i_dmu_di = mu_d.d;
      if (inertial[i] > 0.0) {
        r.dmu_di = mu_d.d / inertial[i];
      } else {
        const double d0 = TxcDmuDi0();
        r.dmu_di = std::isfinite(d0) ? ev_ds[i] * ds_dm[i] * d0
                                     : (ds_dm[i] > 0.0 && TxcRateDependent() ? inf : 0.0);
      }
      o[i] = r;
    }
  }
}

double RheologyModel::MuX(double inertial_number, double x) const {
  return Evaluate(inertial_number, x).mu;
}

double RheologyModel::Mu(double inertial_number, double theta) const {
  theta = std::clamp(theta, -kPiOver6, kPiOver6);
  if (form_ == RateLawForm::kSeparable && kind_ == EnvelopeKind::kMc) {
    // MC needs theta itself: avoid the asin round trip (envelopes.md §2.1).
    const double m_law = TxcMu(inertial_number);
    const double s = std::min(k::SinPhiFromMuTxc(m_law), kMaxSinPhi);
    return k::McMu(s, theta);
  }
  return MuX(inertial_number, std::sin(3.0 * theta));
}

Envelope RheologyModel::EnvelopeAt(double inertial_number) const {
  if (form_ != RateLawForm::kSeparable) {
    throw std::logic_error("envelope_at: only the separable form has a fixed-I envelope");
  }
  const double m_law = TxcMu(inertial_number);
  switch (kind_) {
    case EnvelopeKind::kDp:
      return Envelope::DruckerPrager(m_law);
    case EnvelopeKind::kWw: {
      const double psi = std::clamp(TxeMu(inertial_number) / m_law, 0.5, 1.0);
      return Envelope::WillamWarnke(m_law, psi);
    }
    default: {
      const double s = std::min(k::SinPhiFromMuTxc(m_law), kMaxSinPhi);
      if (kind_ == EnvelopeKind::kMc) return Envelope::MohrCoulomb(s);
      if (kind_ == EnvelopeKind::kMn) return Envelope::MatsuokaNakai(s);
      return Envelope::LadeDuncan(s);
    }
  }
}

double RheologyModel::InertialNumber(double mu_target, double x, double i_max) const {
  if (!(mu_target > MuX(0.0, x))) return 0.0;
  if (mu_target >= MuX(i_max, x)) return i_max;
  // Bisection in log I (mu is increasing in I for A >= 0 in every form except possibly
  // separable WW with crossing laws; then this returns one root).
  double lo = std::log(1e-300), hi = std::log(i_max);
  for (int it = 0; it < 200 && hi - lo > 1e-15 * std::max(1.0, std::abs(hi)); ++it) {
    const double mid = 0.5 * (lo + hi);
    if (MuX(std::exp(mid), x) < mu_target) {
      lo = mid;
    } else {
      hi = mid;
    }
  }
  return std::exp(0.5 * (lo + hi));
}

}  // namespace lode::constitutive
