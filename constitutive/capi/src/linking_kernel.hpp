#pragma once
// Internal, header-only (not installed): the one material-point update behind the C ABI
// (lode/lode.h), the UMAT adapter (constitutive/umat) and `lode drive`. Each of them only
// converts layouts and reports; the pressure treatment and the tension cut-off live here once
// (docs/reference/fem_interfaces.md §1.8). Header-only: `lode` uses it without linking the
// shared ABI libraries.
//
// Update over a step dt with strain rate D, bulk modulus K >= 0 and start pressure P_n:
//   P_{n+1} = P_n - K tr(D) dt                 (K = 0: P_{n+1} = P_n, the host owns P)
//   T_{n+1} = T(D, P_{n+1})                    (TensorialLaw, docs/reference/envelopes.md §7)
//   dT/dD   = dT/dD|_P - K dt (dT/dP) (x) 1    (total derivative, Mandel 6x6)
// P_{n+1} <= 0 is a tension cut-off: T = 0, tangent 0, status `separated` (a granular medium
// carries no tension; Dunatunga & Kamrin's MPM too, docs/reference/fem_interfaces.md §1.7). The
// unclamped P_{n+1} is returned, so with K > 0 a separated point must be re-compressed by
// -P/K of volumetric strain before it carries stress again.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

#include "lode/constitutive/invariants.hpp"
#include "lode/constitutive/model_file.hpp"
#include "lode/constitutive/tensorial.hpp"
#include "lode/constitutive/version.hpp"

namespace lode::linking {

using Mat3 = constitutive::Mat3;
using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat6 = Eigen::Matrix<double, 6, 6>;

inline constexpr double kSqrt2 = 1.41421356237309504880;
// 1 - |sin 3 theta| below this counts as sitting on a Mohr-Coulomb corner (TXC/TXE meridian).
inline constexpr double kCornerBand = 1e-6;
// eps_S below this multiple of the regularisation rate counts as "at rest": the regularised
// stress is then visibly below the rate law's (sqrt_sum: 0.5 % at 10 eps_r).
inline constexpr double kRestRateFactor = 10.0;

// Mandel 6-vector of a symmetric tensor: xx, yy, zz, sqrt2 xy, sqrt2 xz, sqrt2 yz.
inline Vec6 ToMandel(const Mat3& a) {
  Vec6 v;
  v << a(0, 0), a(1, 1), a(2, 2), kSqrt2 * 0.5 * (a(0, 1) + a(1, 0)),
      kSqrt2 * 0.5 * (a(0, 2) + a(2, 0)), kSqrt2 * 0.5 * (a(1, 2) + a(2, 1));
  return v;
}

inline Mat3 FromMandel(const Vec6& v) {
  Mat3 a;
  const double s = 1.0 / kSqrt2;
  a << v(0), s * v(3), s * v(4), s * v(3), v(1), s * v(5), s * v(4), s * v(5), v(2);
  return a;
}

// Same values as lode_point_status in lode/lode.h.
enum class PointStatus : int { kOk = 0, kAtRest = 1, kSeparated = 2, kFailed = -1 };

inline const char* ToString(PointStatus s) {
  switch (s) {
    case PointStatus::kOk:
      return "ok";
    case PointStatus::kAtRest:
      return "at_rest";
    case PointStatus::kSeparated:
      return "separated";
    case PointStatus::kFailed:
      return "failed";
  }
  return "failed";
}

// What the law reports at one point, beside the stress.
struct LawDiagnostics {
  double shear_rate = 0.0;       // eps_S = sqrt(J2(d))
  double theta_d = 0.0;          // Lode angle of D (rad); 0 when undefined
  double theta_sigma = 0.0;      // Lode angle the law gives the stress (rad)
  double inertial_number = 0.0;  // I = eps_S d sqrt(rho/P)
  double mu = 0.0;               // mu(I, theta_sigma) of the rate law and envelope
  double mu_delivered = 0.0;     // sqrt(J2(sigma))/P actually returned (regularisation included)
  bool at_rest = false;          // eps_S below kRestRateFactor * regularisation rate
  bool at_corner = false;        // Mohr-Coulomb envelope on a corner (theta_sigma = +-pi/6)
};

struct PointUpdate {
  Mat3 stress = Mat3::Zero();   // T_{n+1}, tension positive
  Mat6 tangent = Mat6::Zero();  // dT/dD total (Mandel), when asked for
  double pressure = 0.0;        // P_{n+1} (unclamped; <= 0 means separated)
  PointStatus status = PointStatus::kFailed;
  double dt_factor = 0.5;
  LawDiagnostics diagnostics;
  std::string error;  // set when status == failed
};

// The model a host links: the tensorial law built from a model JSON file. Immutable after
// construction, so const methods are safe from many threads at once.
class LinkedModel {
 public:
  explicit LinkedModel(constitutive::MaterialModel model)
      : model_(std::move(model)), law_(constitutive::MakeTensorialLaw(model_)) {
    std::ostringstream d;
    const auto& r = law_.Rheology();
    const auto& o = law_.Options();
    d << "lode model '" << (model_.name.empty() ? std::string("unnamed") : model_.name)
      << "': rate law " << constitutive::ToString(r.Form());
    if (r.Form() != constitutive::RateLawForm::kPerFlowType) {
      d << ", envelope " << constitutive::ToString(r.GetEnvelopeKind());
    }
    d << ", regularisation " << constitutive::ToString(o.regularisation)
      << " (eps_r = " << o.reference_rate << "), grain diameter " << o.grain_diameter
      << ", grain density " << o.grain_density << "; lode " << lode::Version();
    description_ = d.str();
  }

  // Throws std::runtime_error starting with "cannot read" for an unreadable file, and
  // constitutive::ModelFileError (naming the field) for bad content.
  static std::unique_ptr<LinkedModel> FromFile(const std::string& path) {
    return std::make_unique<LinkedModel>(LoadMaterialModel(path));
  }
  static std::unique_ptr<LinkedModel> FromJson(const std::string& json) {
    return std::make_unique<LinkedModel>(constitutive::ParseModelJson(json));
  }
  static constitutive::MaterialModel LoadMaterialModel(const std::string& path) {
    std::ifstream probe(path);
    if (!probe) throw std::runtime_error("cannot read model file '" + path + "'");
    return constitutive::LoadModelFile(path);
  }

  const std::string& Description() const { return description_; }
  const constitutive::MaterialModel& Material() const { return model_; }
  const constitutive::TensorialLaw& Law() const { return law_; }

  // Never throws (allocation of the error text aside): failures come back as
  // status == failed with `error` set and dt_factor 0.5.
  PointUpdate Update(const Mat3& d, double dt, double bulk_modulus, double pressure_start,
                     bool want_tangent) const noexcept {
    PointUpdate u;
    Guarded(&u, [&] {
      Update(d, dt, bulk_modulus, pressure_start, want_tangent, &u);
      return true;
    });
    return u;
  }

  // n independent points in the C ABI's layouts, the law evaluated in blocks (3-4x cheaper per
  // point than one at a time) and no PointUpdate objects (no diagnostics):
  //   rate       in      9n, D row-major (its symmetric part is used)
  //   pressure   in/out  n, P_n in; P_{n+1} out, except at failed points
  //   stress     out     6n, Mandel (xx yy zz sqrt2 xy sqrt2 xz sqrt2 yz); failed points untouched
  //   tangent    out     36n or null: Update's tangent times tangent_scale, row-major
  //   status     out     n or null: PointStatus values
  // Per point the values are Update(D, dt, K, P_n, tangent != null)'s, bit for bit (the same
  // helpers below; TensorialLaw::EvaluateBatch and Evaluate agree bit for bit). Returns the
  // number of failed points; for the first one, *first_failed and *first_error (Update's text).
  std::size_t UpdateArrays(std::size_t n, const double* rate, double dt, double bulk_modulus,
                           double* pressure, double* stress, double* tangent, double tangent_scale,
                           int* status, std::size_t* first_failed, std::string* first_error) const {
    constexpr std::size_t kChunk = 64;
    std::size_t index[kChunk];  // point of each law evaluation
    // (uninitialised scratch on the stack, 33 KB: no allocation, so a one-point call pays
    // little)
    double p[kChunk], d[9 * kChunk], sigma[9 * kChunk], dtdp[9 * kChunk], e[kChunk],
        cm[36 * kChunk];
    constitutive::PointStatus st[kChunk];
    const bool want_dp = tangent != nullptr && bulk_modulus > 0.0;
    std::size_t failed = 0;
    auto fail = [&](std::size_t i, std::string why) {
      if (status) status[i] = static_cast<int>(PointStatus::kFailed);
      if (failed++ == 0) {
        *first_failed = i;
        *first_error = std::move(why);
      }
    };
    for (std::size_t b = 0; b < n; b += kChunk) {
      const std::size_t m = std::min(kChunk, n - b);
      // direct: every point of the chunk goes to the law, in order, with |D_ii| <= DBL_MAX/2
      // (then sym(D) computed by the law equals sym(sym(D)), bit for bit): the law reads the
      // caller's rates (and, with K = 0, pressures) and writes the caller's tangent itself,
      // leaving failed points untouched (BatchOutput::zero_at_errors).
      bool direct = true;
      std::size_t k = 0;
      for (std::size_t i = b; i < b + m; ++i) {
        const double* di = rate + 9 * i;
        double pk = 0.0;
        if (const char* why = StepPressure(di, dt, bulk_modulus, pressure[i], &pk)) {
          fail(i, why);
          direct = false;
          continue;
        }
        if (pk <= 0.0) {  // tension cut-off (the header comment)
          pressure[i] = pk;
          std::fill(stress + 6 * i, stress + 6 * i + 6, 0.0);
          if (tangent) std::fill(tangent + 36 * i, tangent + 36 * i + 36, 0.0);
          if (status) status[i] = static_cast<int>(PointStatus::kSeparated);
          direct = false;
          continue;
        }
        constexpr double kHalfMax = 0.5 * std::numeric_limits<double>::max();
        direct = direct && std::abs(di[0]) <= kHalfMax && std::abs(di[4]) <= kHalfMax &&
                 std::abs(di[8]) <= kHalfMax;
        index[k] = i;
        p[k] = pk;
        ++k;
      }
      if (k == 0) continue;
      if (!direct) {  // the law's points, packed
        for (std::size_t j = 0; j < k; ++j) {
          const Mat3 din =
              Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(rate + 9 * index[j]);
          const Mat3 dsym = 0.5 * (din + din.transpose());
          std::copy(dsym.data(), dsym.data() + 9, d + 9 * j);  // symmetric: either layout
        }
      }
      constitutive::BatchOutput o;
      o.stress = sigma;
      // the Mandel tangent is written by the kernel directly (36 stores a point, not 81)
      o.tangent_mandel = tangent ? (direct ? tangent + 36 * b : cm) : nullptr;
      o.dstress_dpressure = want_dp ? dtdp : nullptr;
      o.shear_rate = e;
      o.status = st;
      o.stores = constitutive::OutputStores::kCached;
      o.zero_at_errors = false;
      law_.EvaluateBatch(k, direct ? rate + 9 * b : d,
                         direct && bulk_modulus == 0.0 ? pressure + b : p, o);
      for (std::size_t j = 0; j < k; ++j) {
        const std::size_t i = index[j];
        if (constitutive::IsError(st[j])) {
          fail(i, LawFailure(st[j], p[j]));
          continue;
        }
        pressure[i] = p[j];
        const Mat3 sigma_j = Eigen::Map<const Mat3>(sigma + 9 * j);  // symmetric: either layout
        Eigen::Map<Vec6>(stress + 6 * i) = ToMandel(sigma_j);
        if (tangent) {
          const Mat3 dt_dp = want_dp ? Mat3(Eigen::Map<const Mat3>(dtdp + 9 * j)) : Mat3::Zero();
          // straight into the caller's row-major array (the same values as Update's Mat6:
          // each entry is computed alike whatever the storage order, and x 1 is exact)
          Eigen::Map<constitutive::Mandel6> t(tangent + 36 * i);
          if (!direct) t = Eigen::Map<const constitutive::Mandel6>(cm + 36 * j);
          BulkTerm(dt_dp, bulk_modulus, dt, &t);
          if (tangent_scale != 1.0) t *= tangent_scale;
        }
        if (status) status[i] = static_cast<int>(StatusOf(st[j], e[j]));
      }
    }
    return failed;
  }

  // Effective viscosity eta = sqrt(J2(sigma)) / (2 eps_S), so dev(T) = 2 eta d for the
  // codirectional law. At eps_S = 0 the regularised limit mu(0, 0) P / (2 eps_r); without
  // regularisation +infinity (rigid at rest). Throws std::invalid_argument on bad input.
  double EffectiveViscosity(const Mat3& d, double pressure) const {
    if (!d.allFinite()) throw std::invalid_argument("strain rate has NaN or Inf entries");
    if (!std::isfinite(pressure) || pressure <= 0.0) {
      throw std::invalid_argument("pressure must be finite and > 0, got " +
                                  std::to_string(pressure));
    }
    const constitutive::PointResult r = law_.Evaluate(0.5 * (d + d.transpose()), pressure);
    if (constitutive::IsError(r.status)) {
      throw std::invalid_argument(std::string("law failed: ") +
                                  std::string(constitutive::ToString(r.status)));
    }
    const double sigma_s = constitutive::ShearMagnitude(r.stress);
    if (r.shear_rate > 0.0 && sigma_s > 0.0) return sigma_s / (2.0 * r.shear_rate);
    const auto& o = law_.Options();
    if (o.regularisation == constitutive::Regularisation::kNone) {
      return std::numeric_limits<double>::infinity();
    }
    return law_.Rheology().Mu(0.0, 0.0) * pressure / (2.0 * o.reference_rate);
  }

 private:
  // Runs f; an exception becomes status failed with its text (dt_factor 0.5). Returns f's
  // result, false after an exception.
  template <typename F>
  static bool Guarded(PointUpdate* u, F&& f) noexcept {
    try {
      return f();
    } catch (const std::exception& e) {
      *u = PointUpdate{};
      u->error = e.what();
    } catch (...) {
      *u = PointUpdate{};
      u->error = "unknown exception";
    }
    return false;
  }

  void Update(const Mat3& d_in, double dt, double k, double p_start, bool want_tangent,
              PointUpdate* u) const {
    Mat3 d;
    double p = 0.0;
    if (!Prepare(d_in, dt, k, p_start, u, &d, &p)) return;
    constitutive::Tangent9 c9;
    Mat3 dt_dp = Mat3::Zero();
    const bool want_dp = want_tangent && k > 0.0;
    const constitutive::PointResult r =
        law_.Evaluate(d, p, want_tangent ? &c9 : nullptr, want_dp ? &dt_dp : nullptr);
    if (want_tangent) {
      const constitutive::Mandel6 cm = constitutive::TangentToMandel(c9);
      Complete(p, r, &cm, dt_dp, k, dt, u);
    } else {
      Complete(p, r, nullptr, dt_dp, k, dt, u);
    }
  }

  // Checks and P_{n+1} (d9: D, 9 entries, either layout): nullptr, or why the input is
  // refused. tr(sym D) is the diagonal's sum, in Eigen's order.
  static const char* StepPressure(const double* d9, double dt, double k, double p_start,
                                  double* p_out) {
    bool finite = true;
    for (int q = 0; q < 9; ++q) finite = finite && std::isfinite(d9[q]);
    if (!finite) return "strain rate has NaN or Inf entries";
    if (!std::isfinite(p_start)) return "pressure is NaN or Inf";
    if (!(dt > 0.0) || !std::isfinite(dt)) return "dt must be > 0";
    if (!(k >= 0.0) || !std::isfinite(k)) return "bulk modulus must be >= 0";
    // sym(D)_ii = 0.5 (D_ii + D_ii): D_ii, or +-inf when |D_ii| > DBL_MAX/2
    auto sym_diag = [&](int q) { return 0.5 * (d9[q] + d9[q]); };
    const double p =
        k > 0.0 ? p_start - k * ((sym_diag(0) + sym_diag(4)) + sym_diag(8)) * dt : p_start;
    *p_out = p;
    if (!std::isfinite(p)) return "pressure update overflowed";
    return nullptr;
  }

  // StepPressure and sym(D) for Update: returns true when the law is to be evaluated at
  // (*D, *p); otherwise *u is final (separated). Throws std::invalid_argument on bad input.
  static bool Prepare(const Mat3& d_in, double dt, double k, double p_start, PointUpdate* u,
                      Mat3* d_out, double* p_out) {
    if (const char* why = StepPressure(d_in.data(), dt, k, p_start, p_out)) {
      throw std::invalid_argument(why);
    }
    *d_out = 0.5 * (d_in + d_in.transpose());
    const double p = *p_out;
    u->pressure = p;
    u->dt_factor = 1.0;
    u->error.clear();
    if (p <= 0.0) {
      // Tension cut-off (see the header comment): no stress, no stiffness.
      u->stress.setZero();
      u->tangent.setZero();
      u->status = PointStatus::kSeparated;
      u->diagnostics = LawDiagnostics{};
      return false;
    }
    return true;
  }

  // dT/dD total (Mandel) from the law's dT/dD|_P (Mandel), in place, and dT/dP (the header's
  // formula); *t: any 6x6 Eigen matrix or map.
  template <typename Out>
  static void BulkTerm(const Mat3& dt_dp, double k, double dt, Out* t) {
    if (k > 0.0) {
      Vec6 one;
      one << 1.0, 1.0, 1.0, 0.0, 0.0, 0.0;
      *t -= (k * dt) * ToMandel(dt_dp) * one.transpose();
    }
  }

  static std::string LawFailure(constitutive::PointStatus s, double p) {
    return std::string("tensorial law: ") + std::string(constitutive::ToString(s)) +
           " at P = " + std::to_string(p);
  }

  // eps_S below kRestRateFactor eps_r (or the law's own `rest`) counts as at rest.
  bool AtRest(constitutive::PointStatus s, double shear_rate) const {
    const auto& o = law_.Options();
    return s == constitutive::PointStatus::kRest ||
           (o.regularisation != constitutive::Regularisation::kNone &&
            shear_rate < kRestRateFactor * o.reference_rate);
  }

  // The point's status from the law's (not an error).
  PointStatus StatusOf(constitutive::PointStatus s, double shear_rate) const {
    if (s == constitutive::PointStatus::kTensionCutoff ||
        s == constitutive::PointStatus::kZeroPressure) {
      return PointStatus::kSeparated;
    }
    return AtRest(s, shear_rate) ? PointStatus::kAtRest : PointStatus::kOk;
  }

  // Stress, tangent, status and diagnostics from the law's result at pressure p (cm: the law's
  // tangent dT/dD|_P as a Mandel matrix, or null when the tangent is not wanted).
  void Complete(double p, const constitutive::PointResult& r, const constitutive::Mandel6* cm,
                const Mat3& dt_dp, double k, double dt, PointUpdate* u) const {
    if (constitutive::IsError(r.status)) {
      u->status = PointStatus::kFailed;
      u->dt_factor = 0.5;
      u->error = LawFailure(r.status, p);
      return;
    }
    u->stress = r.stress;
    if (cm) {
      u->tangent = *cm;
      BulkTerm(dt_dp, k, dt, &u->tangent);
    }
    LawDiagnostics& g = u->diagnostics;
    g.shear_rate = r.shear_rate;
    g.theta_d = r.lode_angle_rate;
    g.theta_sigma = r.lode_angle_stress;
    g.inertial_number = r.inertial_number;
    g.mu = r.mu;
    g.mu_delivered = constitutive::ShearMagnitude(r.stress) / p;
    g.at_rest = AtRest(r.status, r.shear_rate);
    const auto& rh = law_.Rheology();
    const bool mc = rh.Form() != constitutive::RateLawForm::kPerFlowType &&
                    rh.GetEnvelopeKind() == constitutive::EnvelopeKind::kMc;
    g.at_corner =
        mc && !g.at_rest && 1.0 - std::abs(std::sin(3.0 * r.lode_angle_stress)) < kCornerBand;
    u->status = StatusOf(r.status, r.shear_rate);
  }

  constitutive::MaterialModel model_;
  constitutive::TensorialLaw law_;
  std::string description_;
};

}  // namespace lode::linking
