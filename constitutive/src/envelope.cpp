// Stress-envelope models (docs/reference/envelopes.md §3, §4).
#include "lode/constitutive/envelope.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

#include "lode/constitutive/envelope_kernels.hpp"
#include "lode/constitutive/file_io.hpp"

namespace lode::constitutive {

namespace k = kernels;

std::string_view ToString(EnvelopeKind kind) {
  switch (kind) {
    case EnvelopeKind::kDp:
      return "dp";
    case EnvelopeKind::kMc:
      return "mc";
    case EnvelopeKind::kWw:
      return "ww";
    case EnvelopeKind::kMn:
      return "mn";
    case EnvelopeKind::kLd:
      return "ld";
  }
  return "?";
}

EnvelopeKind EnvelopeKindFromString(std::string_view name) {
  for (EnvelopeKind kind : {EnvelopeKind::kDp, EnvelopeKind::kMc, EnvelopeKind::kWw,
                            EnvelopeKind::kMn, EnvelopeKind::kLd}) {
    if (name == ToString(kind)) return kind;
  }
  throw std::invalid_argument("unknown envelope model '" + io::Excerpt(name) +
                              "' (expected one of dp, mc, ww, mn, ld)");
}

namespace {

std::string Fmt(double v) {
  std::ostringstream os;
  os.precision(17);
  os << v;
  return os.str();
}

[[noreturn]] void Bad(const std::string& what, double got) {
  throw std::invalid_argument(what + " (got " + Fmt(got) + ")");
}

void CheckSinPhi(const char* model, double s) {
  if (!(std::isfinite(s) && s >= 0.0 && s < 1.0)) {
    Bad(std::string(model) + ": sin_phi must be in [0, 1)", s);
  }
}

}  // namespace

Envelope Envelope::DruckerPrager(double mu_txc) {
  if (!(std::isfinite(mu_txc) && mu_txc > 0.0)) Bad("DruckerPrager: mu_txc must be > 0", mu_txc);
  Envelope e;
  e.kind_ = EnvelopeKind::kDp;
  e.mu_txc_ = mu_txc;
  e.Finish();
  return e;
}

Envelope Envelope::MohrCoulomb(double sin_phi) {
  CheckSinPhi("MohrCoulomb", sin_phi);
  Envelope e;
  e.kind_ = EnvelopeKind::kMc;
  e.s_ = sin_phi;
  e.mu_txc_ = k::MuTxcFromSinPhi(sin_phi);
  e.Finish();
  return e;
}

Envelope Envelope::MatsuokaNakai(double sin_phi) {
  CheckSinPhi("MatsuokaNakai", sin_phi);
  Envelope e;
  e.kind_ = EnvelopeKind::kMn;
  e.s_ = sin_phi;
  e.beta_ = k::MnBeta(sin_phi);
  e.k_ = kSqrt3 * sin_phi / std::sqrt(3.0 + sin_phi * sin_phi);
  e.mu_txc_ = k::MuTxcFromSinPhi(sin_phi);
  e.Finish();
  return e;
}

Envelope Envelope::LadeDuncan(double sin_phi) {
  CheckSinPhi("LadeDuncan", sin_phi);
  Envelope e;
  e.kind_ = EnvelopeKind::kLd;
  e.s_ = sin_phi;
  e.beta_ = k::LdBeta(sin_phi);
  e.k_ = 0.5 * kSqrt3 * e.beta_;
  e.mu_txc_ = k::MuTxcFromSinPhi(sin_phi);
  e.Finish();
  return e;
}

Envelope Envelope::WillamWarnke(double mu_txc, double psi) {
  if (!(std::isfinite(mu_txc) && mu_txc > 0.0)) Bad("WillamWarnke: mu_txc must be > 0", mu_txc);
  if (!(std::isfinite(psi) && psi >= 0.5 && psi < 2.0)) {
    Bad("WillamWarnke: psi must be in [0.5, 2) (non-convex below 0.5; granular range [0.5, 1])",
        psi);
  }
  Envelope e;
  e.kind_ = EnvelopeKind::kWw;
  e.mu_txc_ = mu_txc;
  e.psi_ww_ = psi;
  e.Finish();
  return e;
}

Envelope Envelope::FromMuTxc(EnvelopeKind kind, double mu_txc, double psi) {
  if (kind == EnvelopeKind::kDp) return DruckerPrager(mu_txc);
  if (kind == EnvelopeKind::kWw) {
    if (std::isnan(psi)) throw std::invalid_argument("WillamWarnke: psi is required");
    return WillamWarnke(mu_txc, psi);
  }
  if (!(std::isfinite(mu_txc) && mu_txc >= 0.0 && mu_txc < kSqrt3)) {
    Bad(std::string(ToString(kind)) + ": mu_txc must be in [0, sqrt(3)) for the phi-based fit",
        mu_txc);
  }
  // s rounds to 1 for mu_TXC within an ulp or two of sqrt3: keep it strictly below 1.
  const double s = std::min(k::SinPhiFromMuTxc(mu_txc), std::nextafter(1.0, 0.0));
  switch (kind) {
    case EnvelopeKind::kMc:
      return MohrCoulomb(s);
    case EnvelopeKind::kMn:
      return MatsuokaNakai(s);
    default:
      return LadeDuncan(s);
  }
}

void Envelope::Finish() {
  mu_txe_ = MuX(1.0);
  if (kind_ == EnvelopeKind::kWw) mu_txe_ = psi_ww_ * mu_txc_;  // exact by construction
}

double Envelope::Psi() const {
  if (kind_ == EnvelopeKind::kWw) return psi_ww_;
  if (!(mu_txc_ > 0.0)) return 1.0;
  return mu_txe_ / mu_txc_;
}

double Envelope::MuX(double x) const {
  x = k::ClampUnitX(x);
  switch (kind_) {
    case EnvelopeKind::kDp:
      return mu_txc_;
    case EnvelopeKind::kMc:
      return k::McMu(s_, LodeAngleFromX(x));
    case EnvelopeKind::kMn:
    case EnvelopeKind::kLd:
      // cos(acos(beta x)/3) as in RheologyModel, so both give the same bits.
      return k_ / k::CosThirdAcos(beta_ * x);
    case EnvelopeKind::kWw:
      return k::WwMu(mu_txc_, psi_ww_, x);
  }
  return mu_txc_;
}

double Envelope::Mu(double theta) const {
  theta = std::clamp(theta, -kPiOver6, kPiOver6);
  if (kind_ == EnvelopeKind::kMc) return k::McMu(s_, theta);
  return MuX(std::sin(3.0 * theta));
}

double Envelope::DmuDx(double x) const {
  x = k::ClampUnitX(x);
  switch (kind_) {
    case EnvelopeKind::kDp:
      return 0.0;
    case EnvelopeKind::kMc: {
      if (s_ == 0.0) return 0.0;
      // dmu/dtheta / (3 cos 3theta): +-inf at the corners, where only dmu_dtheta is finite.
      return k::McDmuDtheta(s_, LodeAngleFromX(x)) / (3.0 * std::sqrt(1.0 - x * x));
    }
    case EnvelopeKind::kMn:
    case EnvelopeKind::kLd:
      return k::CosineFormDmuDx(beta_, MuX(x), x);
    case EnvelopeKind::kWw:
      return k::WwDmuDx(mu_txc_, psi_ww_, x);
  }
  return 0.0;
}

double Envelope::DmuDtheta(double theta) const {
  theta = std::clamp(theta, -kPiOver6, kPiOver6);
  switch (kind_) {
    case EnvelopeKind::kDp:
      return 0.0;
    case EnvelopeKind::kMc:
      return k::McDmuDtheta(s_, theta);
    case EnvelopeKind::kWw: {
      // dmu/dtheta = -(mu_TXC/Gamma^2) Gamma'(c) sin(alpha*), alpha* = pi/6 - theta: finite
      // everywhere (one-sided -sqrt3 mu_TXC at TXC for Psi = 1/2).
      const double alpha_star = kPiOver6 - theta;
      const double c = std::cos(alpha_star);
      const double g = k::WwGamma(c, psi_ww_);
      return -(mu_txc_ / (g * g)) * k::WwDgammaDc(c, psi_ww_) * std::sin(alpha_star);
    }
    case EnvelopeKind::kMn:
    case EnvelopeKind::kLd: {
      // 3 cos(3 theta) dmu/dx; dmu/dx is finite for s < 1, so the ends give exactly 0.
      return 3.0 * std::cos(3.0 * theta) * DmuDx(std::sin(3.0 * theta));
    }
  }
  return 0.0;
}

double Envelope::YieldFunction(const Mat3& t) const {
  const LodeInvariants inv = ComputeLodeInvariants(t);
  // MC needs theta itself: the eigenvalue route is exact at the corners (envelopes.md §5 item 3).
  const double mu = kind_ == EnvelopeKind::kMc ? this->Mu(LodeAngleEigen(t)) : MuX(inv.x);
  return inv.magnitude - mu * Pressure(t);
}

YieldGradient Envelope::ComputeYieldGradient(const Mat3& t) const {
  YieldGradient out;
  const double p = Pressure(t);
  const Mat3 sym = 0.5 * (t + t.transpose());
  const LodeInvariants inv = ComputeLodeInvariants(sym);
  const double mu = kind_ == EnvelopeKind::kMc ? this->Mu(LodeAngleEigen(sym)) : MuX(inv.x);
  out.value = inv.magnitude - mu * p;
  if (inv.isotropic) {
    // Apex: pick the centre of the deviatoric subdifferential.
    out.gradient = (MuX(0.0) / 3.0) * Mat3::Identity();
    out.subgradient = true;
    return out;
  }
  const Mat3 n = Deviator(sym) / inv.magnitude;  // unit-J2 deviator
  out.gradient = 0.5 * n + (mu / 3.0) * Mat3::Identity();
  double dmu = 0.0;
  const bool corner = (kind_ == EnvelopeKind::kMc && 1.0 - std::abs(inv.x) < kCornerBand);
  if (!corner) dmu = DmuDx(inv.x);
  if (corner || !std::isfinite(dmu)) {
    out.subgradient = true;
    return out;
  }
  // dx/dT = (3 sqrt3/2) J2^{-3/2} [dev(sigma^2) - (3 J3/(2 J2)) sigma], written with n.
  const Mat3 n2 = n * n;
  const Mat3 dx = (1.5 * kSqrt3 / inv.magnitude) * (Deviator(n2) - 1.5 * n.determinant() * n);
  out.gradient -= (p * dmu) * dx;
  return out;
}

}  // namespace lode::constitutive
