#pragma once
// Stress-envelope models mu(theta) at fixed inertial number (docs/conventions.md §4,
// docs/reference/envelopes.md §0-§5): Drucker-Prager, Mohr-Coulomb, Willam-Warnke (Fossum-Brannon),
// Matsuoka-Nakai, Lade-Duncan.
//
// API summary (namespace lode::constitutive):
//   enum class EnvelopeKind {kDp, kMc, kWw, kMn, kLd}; ToString(kind) -> "dp" | "mc" | ...;
//   EnvelopeKindFromString("mn") (throws std::invalid_argument naming the valid values).
//   class Envelope: a small value type (kind + precomputed constants, switch on kind, no
//   virtual calls), immutable after construction and thread-safe.
//     Factories from natural parameters:  DruckerPrager(mu_txc), MohrCoulomb(sin_phi),
//       MatsuokaNakai(sin_phi), LadeDuncan(sin_phi), WillamWarnke(mu_txc, psi).
//     Factory from the source's fit protocol: FromMuTxc(kind, mu_txc, psi) — MC/MN/LD via
//       s = 3 mu_TXC/(2 sqrt3 + mu_TXC) (psi ignored), WW from (mu_TXC, psi), DP = mu_TXC.
//     All factories throw std::invalid_argument with a message naming the parameter and its
//     valid range: mu_txc > 0 (and < sqrt3 for MC/MN/LD), 0 <= sin_phi < 1,
//     1/2 <= psi < 2 for WW (the granular range is [1/2, 1]; 1 < psi < 2 uses the conjugate
//     form and stays convex, envelopes.md §3.6). s = 0 (phi = 0) is allowed and gives mu = 0.
//   Mu(theta), MuX(x = sin 3 theta), DmuDx(x), DmuDtheta(theta), MuTxc(), MuTxe(), Psi(),
//   PlaneStrainMu(), SinPhi() (NaN for DP and WW), YieldFunction(T), ComputeYieldGradient(T).
//
// Derivatives:
//   DmuDx: DP 0; MN, LD closed form (finite for s < 1); WW closed form with the end limits
//   of envelopes.md §3.6 where 1 - |x| < 1e-8 (-inf at Psi = 1/2 at TXC, the triangle's corner);
//   MC: dmu/dtheta / (3 cos 3 theta), which is +-infinite at the corners x = +-1 (returned as
//   such; use dmu_dtheta, which is finite and one-sided there).
//
// Yield function and gradient of F(T) = sigma_S - mu(theta) P (envelopes.md §4), T tension positive
// (MC takes theta from the eigenvalue route here, exact at its corners; the others use x):
//   dF/dT = sigma/(2 sigma_S) - P mu'(x) dx/dT + (mu/3) 1.
//   Subgradients (documented choices):
//     * apex (sigma_S counts as zero, see invariants.hpp): dF/dT = (mu(0)/3) 1 (the
//       deviatoric part of the subdifferential is a whole disc; we pick its centre);
//     * MC corners (1 - |x| < kCornerBand), WW with Psi = 1/2 at TXC, and any point where
//       mu'(x) is not finite: the Lode term is dropped, i.e. dF/dT = sigma/(2 sigma_S) +
//       (mu/3) 1. By the mirror symmetry of the section about each meridian this is the mean
//       of the two adjacent face normals, a valid subgradient of the convex envelope.

#include <limits>
#include <string_view>

#include "lode/constitutive/invariants.hpp"

namespace lode::constitutive {

enum class EnvelopeKind { kDp, kMc, kWw, kMn, kLd };

std::string_view ToString(EnvelopeKind kind);
// Accepts exactly "dp", "mc", "ww", "mn", "ld"; throws std::invalid_argument otherwise.
EnvelopeKind EnvelopeKindFromString(std::string_view name);

// 1 - |x| below this counts as a corner for the MC subgradient.
inline constexpr double kCornerBand = 1e-8;

struct YieldGradient {
  double value = 0.0;        // F(T) = sigma_S - mu(theta) P
  Mat3 gradient;             // dF/dT (symmetric)
  bool subgradient = false;  // true where a documented subgradient was returned
};

class Envelope {
 public:
  static Envelope DruckerPrager(double mu_txc);
  static Envelope MohrCoulomb(double sin_phi);
  static Envelope MatsuokaNakai(double sin_phi);
  static Envelope LadeDuncan(double sin_phi);
  static Envelope WillamWarnke(double mu_txc, double psi);
  // The source's fit protocol (envelopes.md §2.2); psi is read only for WW (required there).
  static Envelope FromMuTxc(EnvelopeKind kind, double mu_txc,
                            double psi = std::numeric_limits<double>::quiet_NaN());

  EnvelopeKind Kind() const { return kind_; }

  double Mu(double theta) const;  // theta in radians, clamped to [-pi/6, pi/6]
  double MuX(double x) const;     // x = sin 3 theta, clamped to [-1, 1]
  double DmuDx(double x) const;
  double DmuDtheta(double theta) const;

  double MuTxc() const { return mu_txc_; }
  double MuTxe() const { return mu_txe_; }
  // mu_TXE/mu_TXC (exactly the parameter for WW; 1 when mu_TXC = 0, i.e. phi = 0)
  double Psi() const;
  double PlaneStrainMu() const { return MuX(0.0); }
  double SinPhi() const { return s_; }  // NaN for DP and WW

  double YieldFunction(const Mat3& t) const;
  YieldGradient ComputeYieldGradient(const Mat3& t) const;

 private:
  Envelope() = default;
  void Finish();  // computes mu_txe_

  EnvelopeKind kind_ = EnvelopeKind::kDp;
  double mu_txc_ = 0.0;
  double mu_txe_ = 0.0;
  double s_ = std::numeric_limits<double>::quiet_NaN();
  double psi_ww_ = 1.0;  // WW parameter
  double beta_ = 0.0;    // MN / LD
  double k_ = 0.0;       // MN / LD prefactor: mu = k_ / cos(omega)
};

}  // namespace lode::constitutive
