#pragma once
// Rate dependence mu - mu_c = A I^alpha and its combination with a Lode-angle envelope into
// mu(I, theta) (docs/conventions.md §4, docs/reference/envelopes.md §6).
//
// API summary (namespace lode::constitutive):
//   struct PowerLaw {mu_c, A, alpha}: Mu(I), DmuDi(I), IDmuDi(I), InertialNumber(mu).
//   struct JopLaw {mu_1, mu_2, I_0}: the same for mu_1 + (mu_2 - mu_1)/(1 + I_0/I).
//   enum class RateLawKind {kPower, kJop}: the I-law of a separable model.
//   enum class RateLawForm {kSeparable, kPerFlowType, kLodeDependentA}
//     strings "separable", "per_flow_type", "lode_dependent_A" (ToString / ...FromString).
//   class RheologyModel: value type, immutable, thread-safe; Evaluate(I, x) returns mu and its
//   partials. Three forms:
//   (a) separable: the envelope's parameters are functions of I.
//       DP/MC/MN/LD: mu_TXC(I) = power law (or Jop law), then s(I) = 3 mu_TXC/(2 sqrt3 + mu_TXC)
//       (DP: mu = mu_TXC(I)). For the phi-based models s is capped at kMaxSinPhi (documented
//       cut-off: mu_TXC(I) saturates at about 1.729 < sqrt3; beyond it dmu/dI = 0).
//       WW: mu_TXC(I) and mu_TXE(I) two power (or two Jop) laws, Psi(I) = mu_TXE/mu_TXC clamped to
//       [1/2, 1] (dPsi/dI = 0 where clamped).
//   (b) per_flow_type: power laws mu_k(I) at Lode angles theta_k (e.g. TXC, pure shear, TXE),
//       interpolated between the nodes by a monotone piecewise-cubic Hermite interpolant
//       (Fritsch-Carlson/PCHIP, shape preserving: no overshoot between nodes) in the variable
//       x = sin 3 theta, not theta: then mu(x) has finite dmu/dx everywhere, so dmu/dtheta = 0
//       at TXC/TXE (a smooth section at the meridians, like MN/LD) and no asin is needed.
//       Outside [x_first, x_last] the end value is held constant. Convexity of the section is
//       not guaranteed (it depends on the data).
//   (c) lode_dependent_a: mu = mu_c(theta) + A(theta) I^alpha with one alpha;
//       mu_c(theta) = mu_c_envelope.mu(theta) (an Envelope of any kind) and
//       A(theta) = a_txc * a_shape.mu(theta) / a_shape.mu_txc() (an envelope shape
//       normalised to 1 at TXC, so A(TXC) = a_txc).
//   Factories throw std::invalid_argument naming the bad parameter.
//
// x is sin 3 theta throughout (clamped to [-1, 1]); theta in radians.

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include "lode/constitutive/envelope.hpp"
#include "lode/constitutive/kernel_isa.hpp"

namespace lode::constitutive {

struct PowerLaw {
  double mu_c = 0.0;
  double a = 0.0;
  double alpha = 1.0;

  double Mu(double inertial_number) const;  // mu_c + A I^alpha; mu_c for I <= 0
  // +infinity at I = 0 when alpha < 1 (prefer I_dmu_dI in products with I).
  double DmuDi(double inertial_number) const;
  // I dmu/dI = alpha A I^alpha: finite, 0 at I = 0.
  double IDmuDi(double inertial_number) const;
  // Inverse for stress-controlled use: ((mu - mu_c)/A)^(1/alpha); 0 (no flow) for mu <= mu_c
  // or A == 0.
  double InertialNumber(double mu) const;
  // mu_c >= 0, A >= 0, alpha > 0, all finite.
  bool IsValid(std::string* error) const;
};

// The bounded rate law of Jop, Forterre & Pouliquen (Nature 441, 727, 2006):
//   mu = mu_1 + (mu_2 - mu_1) / (1 + I_0 / I) = mu_1 + (mu_2 - mu_1) I / (I + I_0),
// from mu_1 (I -> 0, the quasi-static friction) to mu_2 (I >> I_0), half-way at I = I_0.
// Computed in the form I / (I + I_0), which is finite for every I >= 0 and I_0 > 0.
struct JopLaw {
  double mu_1 = 0.0;
  double mu_2 = 0.0;
  double i_0 = 1.0;

  double Mu(double inertial_number) const;  // mu_1 for I <= 0
  // (mu_2 - mu_1) I_0 / (I + I_0)^2: finite everywhere, (mu_2 - mu_1)/I_0 at I = 0.
  double DmuDi(double inertial_number) const;
  // I dmu/dI = (mu_2 - mu_1) I I_0 / (I + I_0)^2: 0 at I = 0, -> (mu_2 - mu_1) I_0 / I for
  // I >> I_0.
  double IDmuDi(double inertial_number) const;
  // Inverse: I_0 (mu - mu_1)/(mu_2 - mu); 0 for mu <= mu_1, +infinity for mu >= mu_2.
  double InertialNumber(double mu) const;
  // mu_1 >= 0, mu_2 >= mu_1, I_0 > 0, all finite.
  bool IsValid(std::string* error) const;
};

// Which I-law a separable model uses for mu_TXC(I) (and mu_TXE(I) for WW).
enum class RateLawKind { kPower, kJop };
std::string_view ToString(RateLawKind kind);               // "power" | "jop"
RateLawKind RateLawKindFromString(std::string_view name);  // throws std::invalid_argument

enum class RateLawForm { kSeparable, kPerFlowType, kLodeDependentA };
std::string_view ToString(RateLawForm form);
RateLawForm RateLawFormFromString(std::string_view name);  // throws std::invalid_argument

// Cap on sin(phi) for the separable phi-based models (phi ~ 87.4 deg, mu_TXC ~ 1.7291).
inline constexpr double kMaxSinPhi = 0.999;

struct FlowTypeLaw {
  double theta = 0.0;  // Lode angle of the flow, radians in [-pi/6, pi/6]
  PowerLaw law;
};

// mu and its partial derivatives at (I, x).
struct RheologyPoint {
  double mu = 0.0;
  double dmu_di = 0.0;    // may be +inf at I = 0 (alpha < 1)
  double i_dmu_di = 0.0;  // I dmu/dI, always finite
  double dmu_dx = 0.0;    // partial at fixed I; +-inf only at MC corners / WW Psi = 1/2 at TXC
};

class RheologyModel {
 public:
  // (a) DP, MC, MN, LD with mu_TXC(I) (throws for kind == ww: use SeparableWillamWarnke).
  static RheologyModel Separable(EnvelopeKind kind, const PowerLaw& mu_txc);
  // (a) WW with mu_TXC(I), mu_TXE(I); mu_txc.mu_c must be > 0.
  static RheologyModel SeparableWillamWarnke(const PowerLaw& mu_txc, const PowerLaw& mu_txe);
  // (a) with the bounded law of Jop et al. (2006) for mu_TXC(I) [and mu_TXE(I)]; DP needs
  // mu_1 > 0, WW mu_txc.mu_1 > 0. The batched kernels run it at the speed of the power law.
  // (Named apart from the power-law factories so that brace initialisers stay unambiguous.)
  static RheologyModel SeparableJop(EnvelopeKind kind, const JopLaw& mu_txc);
  static RheologyModel SeparableWillamWarnkeJop(const JopLaw& mu_txc, const JopLaw& mu_txe);
  // (b) at least two laws with distinct theta in [-pi/6, pi/6] (sorted on construction).
  static RheologyModel PerFlowType(std::vector<FlowTypeLaw> laws);
  // (c) a_txc >= 0, alpha > 0.
  static RheologyModel LodeDependentA(const Envelope& mu_c, double a_txc, const Envelope& a_shape,
                                      double alpha);

  RateLawForm Form() const { return form_; }
  // separable: the envelope kind; lode_dependent_a: the kind of MuCEnvelope();
  // per_flow_type: not meaningful (returns dp).
  EnvelopeKind GetEnvelopeKind() const { return kind_; }

  // separable: the law of mu_TXC(I) (power for the other forms).
  RateLawKind GetRateLawKind() const { return law_kind_; }
  // Accessors for the parameters of each form (valid for the form that has them).
  const JopLaw& TxcJop() const { return txc_jop_; }  // separable, GetRateLawKind() == kJop
  const JopLaw& TxeJop() const { return txe_jop_; }  // separable WW, jop
  const PowerLaw& TxcLaw() const { return txc_; }    // separable, power
  const PowerLaw& TxeLaw() const { return txe_; }    // separable WW
  const std::vector<FlowTypeLaw>& FlowTypeLaws() const { return nodes_; }
  const Envelope& MuCEnvelope() const { return mu_c_env_; }  // lode_dependent_a
  const Envelope& AShape() const { return a_shape_; }        // lode_dependent_a
  double ATxc() const { return a_txc_; }                     // lode_dependent_a
  double Alpha() const { return txc_.alpha; }                // lode_dependent_a

  double Mu(double inertial_number, double theta) const;
  double MuX(double inertial_number, double x) const;
  RheologyPoint Evaluate(double inertial_number, double x) const;
  // Evaluate() at n points: out[i] = Evaluate(inertial_number[i], x[i]), bit for bit. The
  // separable forms run stage by stage over the points (faster per point than a loop of
  // Evaluate(): the batched tensorial API uses this).
  void EvaluateN(std::size_t n, const double* inertial_number, const double* x,
                 RheologyPoint* out) const;
  // The same on a chosen instruction set (kernel_isa.hpp; the same bits on every one).
  // Throws std::invalid_argument if !KernelIsaSupported(isa).
  void EvaluateN(std::size_t n, const double* inertial_number, const double* x, RheologyPoint* out,
                 KernelIsa isa) const;

  // separable only: the fixed-I envelope (throws std::logic_error for other forms).
  Envelope EnvelopeAt(double inertial_number) const;

  // Inverse for stress-controlled use: the I >= 0 with mu(I, x) = mu (0 if mu <= mu(0, x),
  // i.e. no flow). Safeguarded Newton/bisection in log I up to i_max; returns i_max if mu
  // is above mu(i_max, x).
  double InertialNumber(double mu, double x, double i_max = 1e6) const;

 private:
  RheologyModel() = default;
  void EvaluateSeparable(std::size_t n, const double* inertial_number, const double* x,
                         RheologyPoint* out, KernelIsa isa) const;

  // mu and I dmu/dI of the separable form's TXC (TXE) law, and dmu/dI at I = 0.
  void TxcEval(double inertial, double* mu, double* nu) const;
  double TxcMu(double inertial) const;
  double TxeMu(double inertial) const;
  double TxcDmuDi0() const;
  double TxeDmuDi0() const;
  double TxcMu0() const { return law_kind_ == RateLawKind::kJop ? txc_jop_.mu_1 : txc_.mu_c; }
  double TxeMu0() const { return law_kind_ == RateLawKind::kJop ? txe_jop_.mu_1 : txe_.mu_c; }
  bool TxcRateDependent() const {
    return law_kind_ == RateLawKind::kJop ? txc_jop_.mu_2 > txc_jop_.mu_1 : txc_.a > 0.0;
  }

  RateLawForm form_ = RateLawForm::kSeparable;
  RateLawKind law_kind_ = RateLawKind::kPower;
  EnvelopeKind kind_ = EnvelopeKind::kDp;
  JopLaw txc_jop_;
  JopLaw txe_jop_;
  PowerLaw txc_;
  PowerLaw txe_;
  std::vector<FlowTypeLaw> nodes_;
  std::vector<double> node_x_;  // sin 3 theta_k, ascending
  Envelope mu_c_env_ = Envelope::DruckerPrager(1.0);
  Envelope a_shape_ = Envelope::DruckerPrager(1.0);
  double a_txc_ = 0.0;
};

}  // namespace lode::constitutive
