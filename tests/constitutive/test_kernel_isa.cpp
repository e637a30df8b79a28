// The blocked kernels give the same bits on every instruction set this machine supports
// (kernel_isa.hpp): every output of the batched tensorial law and of RheologyModel::EvaluateN,
// compared byte for byte with the baseline build's, over random states and the extremes.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "helpers.hpp"
#include "lode/constitutive/kernel_isa.hpp"
#include "lode/constitutive/tensorial.hpp"

namespace lc = lode::constitutive;
using lc::Envelope;
using lc::EnvelopeKind;
using lc::KernelIsa;
using lc::Mat3;
using lc::PowerLaw;
using lc::RheologyModel;

namespace {

const KernelIsa kAll[] = {KernelIsa::kBaseline, KernelIsa::kAvx2, KernelIsa::kAvx512};

std::vector<RheologyModel> Models() {
  const PowerLaw c{0.3, 0.6, 0.5};
  return {
      RheologyModel::Separable(EnvelopeKind::kDp, c),
      RheologyModel::Separable(EnvelopeKind::kMc, c),
      RheologyModel::Separable(EnvelopeKind::kMn, c),
      RheologyModel::Separable(EnvelopeKind::kLd, c),
      RheologyModel::Separable(EnvelopeKind::kLd, {0.3, 0.6, 1.0}),   // alpha = 1
      RheologyModel::Separable(EnvelopeKind::kMn, {0.3, 0.6, 0.37}),  // pow
      RheologyModel::Separable(EnvelopeKind::kMn, {1.6, 0.6, 0.5}),   // s capped
      RheologyModel::SeparableWillamWarnke(c, {0.25, 0.4, 0.55}),
      RheologyModel::SeparableWillamWarnke(c, {0.15, 0.3, 0.5}),  // Psi clamped at 1/2
      RheologyModel::SeparableWillamWarnke({0.3, 0.6, 0.8}, {0.24, 0.35, 0.8}),  // one alpha
      RheologyModel::PerFlowType(
          {{-lc::kPiOver6, c}, {0.0, {0.28, 0.5, 0.5}}, {lc::kPiOver6, {0.24, 0.4, 0.5}}}),
      RheologyModel::LodeDependentA(Envelope::MatsuokaNakai(0.3), 0.6, Envelope::LadeDuncan(0.4),
                                    0.5),
  };
}

// n states: random rates over eight decades and every Lode angle, with the extremes mixed in.
void MakeInputs(std::size_t n, std::vector<double>* rates, std::vector<double>* pressures) {
  std::mt19937_64 rng(2026);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  rates->assign(9 * n, 0.0);
  pressures->assign(n, 1.0);
  for (std::size_t p = 0; p < n; ++p) {
    const double th = (2.0 * u(rng) - 1.0) * lc::kPiOver6;
    const double e = std::pow(10.0, -10.0 + 10.0 * u(rng));
    const Mat3 rotation = lc::testing::RandomRotation(rng);
    const Mat3 d = rotation * lc::DeviatorFromLode(e, th) * rotation.transpose() +
                   (0.2 * e * (u(rng) - 0.5)) * Mat3::Identity();
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) (*rates)[9 * p + 3 * i + j] = d(i, j) + (i < j ? 0.1 * e : 0.0);
    (*pressures)[p] = std::pow(10.0, -3.0 + 5.0 * u(rng));
  }
  auto set_diag = [&](std::size_t p, double a, double b, double c) {
    for (int k = 0; k < 9; ++k) (*rates)[9 * p + k] = 0.0;
    (*rates)[9 * p] = a;
    (*rates)[9 * p + 4] = b;
    (*rates)[9 * p + 8] = c;
  };
  set_diag(1, 1.0, 1.0, -2.0);   // TXC exactly
  set_diag(2, -1.0, -1.0, 2.0);  // TXE exactly
  set_diag(3, 1.0, -1.0, 0.0);   // pure shear
  set_diag(4, 1.0, 1.0, 1.0);    // isotropic
  set_diag(5, 0.0, 0.0, 0.0);    // at rest
  (*pressures)[6] = 0.0;
  (*pressures)[7] = -1.0;
  (*pressures)[8] = std::numeric_limits<double>::quiet_NaN();
  (*pressures)[9] = std::numeric_limits<double>::infinity();
  (*rates)[9 * 10 + 5] = std::numeric_limits<double>::quiet_NaN();
  (*rates)[9 * 11 + 1] = -std::numeric_limits<double>::infinity();
  for (int k = 0; k < 9; ++k) (*rates)[9 * 12 + k] *= 1e300;   // huge rate
  for (int k = 0; k < 9; ++k) (*rates)[9 * 13 + k] *= 1e-300;  // tiny rate
  (*pressures)[14] = 1e-300;                                   // I capped
  (*pressures)[15] = 1e300;                                    // overflow
}

struct Outputs {
  std::vector<double> stresses, tangents, dstress_dpressure, inertial_numbers, mu, th;
  std::vector<lc::PointStatus> st;
  std::size_t errors = 0;
};

Outputs RunKernel(const lc::TensorialLaw& law, const std::vector<double>& rates,
                  const std::vector<double>& pressures, KernelIsa isa) {
  const std::size_t n = pressures.size();
  Outputs o;
  o.stresses.assign(9 * n, -7.0);
  o.tangents.assign(81 * n, -7.0);
  o.dstress_dpressure.assign(9 * n, -7.0);
  o.inertial_numbers.assign(n, -7.0);
  o.mu.assign(n, -7.0);
  o.th.assign(n, -7.0);
  o.st.assign(n, lc::PointStatus::kOk);
  lc::BatchOutput out;
  out.stress = o.stresses.data();
  out.tangent = o.tangents.data();
  out.dstress_dpressure = o.dstress_dpressure.data();
  out.inertial_number = o.inertial_numbers.data();
  out.mu = o.mu.data();
  out.lode_angle_rate = o.th.data();
  out.status = o.st.data();
  o.errors = law.EvaluateBatch(n, rates.data(), pressures.data(), out, isa);
  return o;
}

template <typename T>
bool SameBytes(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0;
}

}  // namespace

TEST(KernelIsa, Names) {
  for (KernelIsa isa : kAll) EXPECT_EQ(lc::KernelIsaFromString(lc::ToString(isa)), isa);
  EXPECT_THROW(lc::KernelIsaFromString("sse9"), std::invalid_argument);
  EXPECT_TRUE(lc::KernelIsaSupported(KernelIsa::kBaseline));
  EXPECT_TRUE(lc::KernelIsaSupported(lc::BestKernelIsa()));
  EXPECT_TRUE(lc::KernelIsaSupported(lc::GetKernelIsa()));
}

TEST(KernelIsa, UnsupportedIsRefused) {
  const lc::TensorialLaw law(Models()[2]);
  double rate[9] = {1, 0, 0, 0, -1, 0, 0, 0, 0}, pressure = 1.0, stress[9];
  lc::BatchOutput out;
  out.stress = stress;
  for (KernelIsa isa : kAll) {
    if (lc::KernelIsaSupported(isa)) {
      EXPECT_EQ(law.EvaluateBatch(1, rate, &pressure, out, isa), 0u);
    } else {
      EXPECT_THROW(law.EvaluateBatch(1, rate, &pressure, out, isa), std::invalid_argument);
    }
  }
}

// The tensorial law: stress, tangent, dT/dP, I, mu, theta and status, for every model and
// every regularisation, 77 points (not a multiple of any vector width or of the block size).
TEST(KernelIsa, TensorialLawSameBitsOnEveryIsa) {
  std::vector<double> rates, pressures;
  MakeInputs(77, &rates, &pressures);
  int compared = 0;
  const std::vector<RheologyModel> all = Models();
  for (std::size_t mi = 0; mi < all.size(); ++mi) {
    const RheologyModel& m = all[mi];
    for (lc::Regularisation reg : {lc::Regularisation::kSqrtSum, lc::Regularisation::kNone,
                                   lc::Regularisation::kPapanastasiou}) {
      lc::TensorialOptions opt;
      opt.regularisation = reg;
      opt.reference_rate = reg == lc::Regularisation::kNone ? 0.0 : 1e-6;
      opt.max_inertial_number = 10.0;
      const lc::TensorialLaw law(m, opt);
      const Outputs ref = RunKernel(law, rates, pressures, KernelIsa::kBaseline);
      for (KernelIsa isa : kAll) {
        if (isa == KernelIsa::kBaseline || !lc::KernelIsaSupported(isa)) continue;
        const Outputs o = RunKernel(law, rates, pressures, isa);
        const std::string where = std::string(lc::ToString(isa)) + " " +
                                  std::string(lc::ToString(reg)) + " model " + std::to_string(mi);
        EXPECT_TRUE(SameBytes(o.stresses, ref.stresses)) << where;
        EXPECT_TRUE(SameBytes(o.tangents, ref.tangents)) << where;
        EXPECT_TRUE(SameBytes(o.dstress_dpressure, ref.dstress_dpressure)) << where;
        EXPECT_TRUE(SameBytes(o.inertial_numbers, ref.inertial_numbers)) << where;
        EXPECT_TRUE(SameBytes(o.mu, ref.mu)) << where;
        EXPECT_TRUE(SameBytes(o.th, ref.th)) << where;
        EXPECT_TRUE(SameBytes(o.st, ref.st)) << where;
        EXPECT_EQ(o.errors, ref.errors) << where;
        ++compared;
      }
    }
  }
  if (compared == 0) GTEST_SKIP() << "only the baseline instruction set is supported here";
}

TEST(KernelIsa, RateLawSameBitsOnEveryIsa) {
  const std::size_t n = 77;
  std::vector<double> inertial_numbers, x;
  lc::testing::RateLawStates(n, &inertial_numbers, &x);
  x[3] = std::nextafter(-1.0, 0.0);
  x[4] = std::nextafter(1.0, 0.0);
  int compared = 0;
  for (const RheologyModel& m : Models()) {
    std::vector<lc::RheologyPoint> ref(n), out(n);
    m.EvaluateN(n, inertial_numbers.data(), x.data(), ref.data(), KernelIsa::kBaseline);
    for (KernelIsa isa : kAll) {
      if (isa == KernelIsa::kBaseline || !lc::KernelIsaSupported(isa)) continue;
      m.EvaluateN(n, inertial_numbers.data(), x.data(), out.data(), isa);
      for (std::size_t i = 0; i < n; ++i) {
        EXPECT_EQ(std::memcmp(&out[i], &ref[i], sizeof(lc::RheologyPoint)), 0)
            << lc::ToString(isa) << " point " << i;
      }
      ++compared;
    }
  }
  if (compared == 0) GTEST_SKIP() << "only the baseline instruction set is supported here";
}

// The kernels evaluate I^alpha as exp(alpha log I) in vector operations (no libm call): within
// a few ulp of libm's pow times max(1, alpha |log I|) (the error of any exp(alpha log I) in
// double), from I = 1e-300 to 1e6, and exact at I = 0. A broken series or exponent
// reconstruction is off by orders of magnitude more.
TEST(KernelIsa, PowerLawMatchesLibm) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (double alpha : {0.003, 0.37, 0.55, 1.7, 2.0, 12.0}) {
    const double mu_c = 0.3, amp = 0.6;
    const RheologyModel m = RheologyModel::Separable(EnvelopeKind::kDp, {mu_c, amp, alpha});
    const std::size_t n = 4096;
    std::vector<double> inertial_numbers(n), x(n, 0.0);
    for (std::size_t i = 0; i < n; ++i)
      inertial_numbers[i] = std::pow(10.0, -300.0 + 306.0 * u(rng));
    inertial_numbers[0] = 0.0;
    inertial_numbers[1] = 1.0;
    inertial_numbers[2] = 1e6;
    inertial_numbers[3] = 4e-320;  // subnormal
    for (KernelIsa isa : kAll) {
      if (!lc::KernelIsaSupported(isa)) continue;
      std::vector<lc::RheologyPoint> out(n);
      m.EvaluateN(n, inertial_numbers.data(), x.data(), out.data(), isa);
      EXPECT_EQ(out[0].mu, mu_c);
      EXPECT_EQ(out[1].mu, mu_c + amp);
      double worst = 0.0;
      for (std::size_t i = 1; i < n; ++i) {
        const double ref = amp * std::pow(inertial_numbers[i], alpha);
        if (!(ref > 1e-290 && ref < 1e290)) continue;
        // A I^alpha itself, without the cancellation of mu - mu_c: I dmu/dI = alpha A I^alpha
        const double got = out[i].i_dmu_di / alpha;
        const double tol = 8e-16 * std::max(1.0, alpha * std::abs(std::log(inertial_numbers[i])));
        worst = std::max(worst, std::abs(got - ref) / ref / tol);
        EXPECT_NEAR(out[i].mu, mu_c + ref, 4.5e-16 * (mu_c + ref) + tol * ref)
            << inertial_numbers[i];
      }
      EXPECT_LT(worst, 1.0) << "alpha " << alpha << " " << lc::ToString(isa);
    }
  }
}

// A stress-only call gives the stress of a call with tangents, bit for bit (batch and single
// point). The Mandel tangent (BatchOutput::tangent_mandel) is tangent_to_mandel of the 9x9 tangent,
// bit for bit, whether it is asked for alone or beside the 9x9 one; and streaming stores write
// the same bits as cached ones, into destinations at every alignment (the staging copy's
// unaligned ends), leaving the entries outside [0, n) untouched. Every model, every
// regularisation, every supported instruction set, the extremes included.
TEST(KernelIsa, MandelTangentAndStreamingStores) {
  const std::size_t n = 77;
  std::vector<double> rates, pressures;
  MakeInputs(n, &rates, &pressures);
  int compared = 0;
  const std::vector<RheologyModel> all = Models();
  for (std::size_t mi = 0; mi < all.size(); ++mi) {
    for (lc::Regularisation reg : {lc::Regularisation::kSqrtSum, lc::Regularisation::kNone,
                                   lc::Regularisation::kPapanastasiou}) {
      lc::TensorialOptions opt;
      opt.regularisation = reg;
      opt.reference_rate = reg == lc::Regularisation::kNone ? 0.0 : 1e-6;
      const lc::TensorialLaw law(all[mi], opt);
      for (KernelIsa isa : kAll) {
        if (!lc::KernelIsaSupported(isa)) continue;
        const Outputs ref = RunKernel(law, rates, pressures, isa);
        std::vector<double> mandel_ref(36 * n);
        for (std::size_t p = 0; p < n; ++p) {
          const lc::Mandel6 cm =
              lc::TangentToMandel(Eigen::Map<const lc::Tangent9>(ref.tangents.data() + 81 * p));
          std::copy(cm.data(), cm.data() + 36, mandel_ref.begin() + 36 * p);
        }
        const std::string where = std::string(lc::ToString(isa)) + " " +
                                  std::string(lc::ToString(reg)) + " model " + std::to_string(mi);
        {  // stress only (the rate law skips its partials): the same stress and mu
          std::vector<double> stresses(9 * n), mu(n);
          std::vector<lc::PointStatus> st(n);
          lc::BatchOutput out;
          out.stress = stresses.data();
          out.mu = mu.data();
          out.status = st.data();
          law.EvaluateBatch(n, rates.data(), pressures.data(), out, isa);
          for (std::size_t p = 0; p < n; ++p) {
            // (a point whose tangent overflows fails with the tangent and not without it)
            if (ref.st[p] == lc::PointStatus::kOverflow) continue;
            EXPECT_EQ(st[p], ref.st[p]) << where << " stress only, point " << p;
            EXPECT_EQ(std::memcmp(&stresses[9 * p], &ref.stresses[9 * p], 9 * sizeof(double)), 0)
                << where << " stress only, point " << p;
            EXPECT_EQ(std::memcmp(&mu[p], &ref.mu[p], sizeof(double)), 0)
                << where << " stress only, point " << p;
            const lc::PointResult r = law.Evaluate(  // and the single-point API
                Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(rates.data() +
                                                                               9 * p),
                pressures[p]);
            EXPECT_EQ(std::memcmp(r.stress.data(), &ref.stresses[9 * p], 9 * sizeof(double)), 0)
                << where << " single point " << p;
          }
        }
        for (std::size_t p = 0; p < n; ++p) {  // one point per call: the single-point kernel
          for (bool with9 : {false, true}) {   // writes the Mandel tangent itself
            double t1[9], c1[81], cm1[36];
            lc::BatchOutput out;
            out.stress = t1;
            out.tangent = with9 ? c1 : nullptr;
            out.tangent_mandel = cm1;
            law.EvaluateBatch(1, rates.data() + 9 * p, pressures.data() + p, out, isa);
            const std::string w =
                where + " one point " + std::to_string(p) + (with9 ? " +9x9" : "");
            EXPECT_EQ(std::memcmp(cm1, &mandel_ref[36 * p], sizeof cm1), 0) << w;
            EXPECT_EQ(std::memcmp(t1, &ref.stresses[9 * p], sizeof t1), 0) << w;
            if (with9) {
              EXPECT_EQ(std::memcmp(c1, &ref.tangents[81 * p], sizeof c1), 0) << w;
            }
          }
        }
        for (lc::OutputStores stores : {lc::OutputStores::kCached, lc::OutputStores::kStreaming}) {
          for (bool with9 : {false, true}) {
            for (std::size_t shift = 0; shift < 8; ++shift) {  // destination offset, doubles
              const double pad = -7.0;
              std::vector<double> stresses(9 * n + 16, pad), tangents(81 * n + 16, pad),
                  mandel_tangents(36 * n + 16, pad), dstress_dpressure(9 * n + 16, pad);
              lc::BatchOutput out;
              out.stress = stresses.data() + shift;
              out.tangent = with9 ? tangents.data() + shift : nullptr;
              out.tangent_mandel = mandel_tangents.data() + shift;
              out.dstress_dpressure = dstress_dpressure.data() + shift;
              out.stores = stores;
              EXPECT_EQ(law.EvaluateBatch(n, rates.data(), pressures.data(), out, isa), ref.errors)
                  << where;
              const auto same = [&](const std::vector<double>& got, const std::vector<double>& want,
                                    std::size_t per) {
                return std::memcmp(got.data() + shift, want.data(), per * n * sizeof(double)) ==
                           0 &&
                       std::all_of(got.begin(), got.begin() + shift,
                                   [&](double v) { return v == pad; }) &&
                       std::all_of(got.begin() + shift + per * n, got.end(),
                                   [&](double v) { return v == pad; });
              };
              const std::string w = where + " " + std::string(lc::ToString(stores)) +
                                    (with9 ? " with 9x9" : "") + " shift " + std::to_string(shift);
              EXPECT_TRUE(same(mandel_tangents, mandel_ref, 36)) << w;
              EXPECT_TRUE(same(stresses, ref.stresses, 9)) << w;
              EXPECT_TRUE(same(dstress_dpressure, ref.dstress_dpressure, 9)) << w;
              if (with9) {
                EXPECT_TRUE(same(tangents, ref.tangents, 81)) << w;
              }
              ++compared;
            }
          }
        }
      }
    }
  }
  EXPECT_GT(compared, 0);
}

TEST(KernelIsa, OutputStoresNamesAndMandelWeights) {
  for (lc::OutputStores s :
       {lc::OutputStores::kAutomatic, lc::OutputStores::kCached, lc::OutputStores::kStreaming}) {
    EXPECT_EQ(lc::OutputStoresFromString(lc::ToString(s)), s);
  }
  EXPECT_THROW(lc::OutputStoresFromString("nontemporal"), std::invalid_argument);
  // w_ab = 1, sqrt2, 2 exactly: every entry of a tangent of ones maps to its weight.
  const lc::Mandel6 w = lc::TangentToMandel(lc::Tangent9::Ones());
  for (int a = 0; a < 6; ++a) {
    for (int b = 0; b < 6; ++b) {
      const double want = a < 3 ? (b < 3 ? 1.0 : std::sqrt(2.0)) : (b < 3 ? std::sqrt(2.0) : 2.0);
      EXPECT_EQ(w(a, b), want) << a << " " << b;
    }
  }
}

// The kernels scale sym(D) by a power of two before the invariants, which is exact: eps_S of
// 2^j D is 2^j eps_S(D) and its Lode angle is the same, bit for bit, from 2^-960 to 2^1023
// (there the largest entry reaches 2^1023 and the scale is capped at 2^-1022). A reciprocal
// 1/max|D_ij| instead rounds, and fails this.
TEST(KernelIsa, InvariantsScaleExactlyByPowersOfTwo) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const std::size_t n = 40;
  std::vector<double> rates(9 * n), pressures(n, 1.0);
  for (std::size_t p = 0; p < n; ++p) {
    for (int k = 0; k < 9; ++k) rates[9 * p + k] = u(rng);
    rates[9 * p + (p % 3) * 4] = 1.0 + 0.9 * (0.5 + 0.5 * u(rng));  // largest entry in [1, 1.9]
  }
  lc::TensorialOptions opt;  // (sqrt_sum leaves eps_S >= 1e150 to the scalar path)
  opt.regularisation = lc::Regularisation::kNone;
  opt.reference_rate = 0.0;
  const lc::TensorialLaw law(RheologyModel::Separable(EnvelopeKind::kMn, {0.3, 0.6, 0.5}), opt);
  for (KernelIsa isa : kAll) {
    if (!lc::KernelIsaSupported(isa)) continue;
    auto run_scaled = [&](int j, std::vector<double>* e, std::vector<double>* th) {
      std::vector<double> d_j(rates), stresses(9 * n);
      for (double& v : d_j) v = std::ldexp(v, j);
      e->assign(n, 0.0);
      th->assign(n, 0.0);
      lc::BatchOutput out;
      out.stress = stresses.data();
      out.shear_rate = e->data();
      out.lode_angle_rate = th->data();
      law.EvaluateBatch(n, d_j.data(), pressures.data(), out, isa);
    };
    std::vector<double> e0, th0;
    run_scaled(0, &e0, &th0);
    for (int j : {-960, -300, -1, 1, 7, 600, 1022, 1023}) {
      std::vector<double> e, th;
      run_scaled(j, &e, &th);
      for (std::size_t p = 0; p < n; ++p) {
        EXPECT_EQ(e[p], std::ldexp(e0[p], j)) << lc::ToString(isa) << " j " << j << " p " << p;
        EXPECT_EQ(th[p], th0[p]) << lc::ToString(isa) << " j " << j << " p " << p;
      }
    }
  }
}

// BatchOutput::zero_at_errors: true (the default) sets an error point's stress, tangents and
// dT/dP to 0; false leaves them as they were, with cached and with streaming stores, and
// changes nothing at the other points (the same bits). The inputs have error points of every
// kind (NaN/Inf rate and pressure, P < 0, overflow), also in blocks of one.
TEST(KernelIsa, ErrorPointsZeroedOrLeftUntouched) {
  const std::size_t n = 77;
  std::vector<double> rates, pressures;
  MakeInputs(n, &rates, &pressures);
  const std::vector<RheologyModel> all = Models();
  int errors_seen = 0;
  for (std::size_t mi = 0; mi < all.size(); ++mi) {
    const lc::TensorialLaw law(all[mi]);
    for (KernelIsa isa : kAll) {
      if (!lc::KernelIsaSupported(isa)) continue;
      for (lc::OutputStores stores : {lc::OutputStores::kCached, lc::OutputStores::kStreaming}) {
        for (std::size_t count : {n, std::size_t{1}}) {  // a batch, and one point at a time
          const double pad = -7.0;
          std::vector<double> stresses[2], tangents[2], mandel_tangents[2], dstress_dpressure[2];
          std::vector<lc::PointStatus> st(n);
          for (int keep = 0; keep < 2; ++keep) {
            stresses[keep].assign(9 * n, pad);
            tangents[keep].assign(81 * n, pad);
            mandel_tangents[keep].assign(36 * n, pad);
            dstress_dpressure[keep].assign(9 * n, pad);
            for (std::size_t b = 0; b < n; b += count) {
              lc::BatchOutput out;
              out.stress = stresses[keep].data() + 9 * b;
              out.tangent = tangents[keep].data() + 81 * b;
              out.tangent_mandel = mandel_tangents[keep].data() + 36 * b;
              out.dstress_dpressure = dstress_dpressure[keep].data() + 9 * b;
              out.status = st.data() + b;
              out.stores = stores;
              out.zero_at_errors = keep == 0;
              law.EvaluateBatch(count, rates.data() + 9 * b, pressures.data() + b, out, isa);
            }
          }
          const std::string where = std::string(lc::ToString(isa)) + " " +
                                    std::string(lc::ToString(stores)) + " model " +
                                    std::to_string(mi) + " count " + std::to_string(count);
          auto all_equal = [](const std::vector<double>& v, std::size_t at, std::size_t len,
                              double x) {
            return std::all_of(v.begin() + at, v.begin() + at + len,
                               [&](double y) { return std::memcmp(&y, &x, sizeof y) == 0; });
          };
          for (std::size_t p = 0; p < n; ++p) {
            if (lc::IsError(st[p])) {
              ++errors_seen;
              for (int keep = 0; keep < 2; ++keep) {
                const double want = keep == 0 ? 0.0 : pad;
                EXPECT_TRUE(all_equal(stresses[keep], 9 * p, 9, want)) << where << " point " << p;
                EXPECT_TRUE(all_equal(tangents[keep], 81 * p, 81, want)) << where << " point " << p;
                EXPECT_TRUE(all_equal(mandel_tangents[keep], 36 * p, 36, want))
                    << where << " point " << p;
                EXPECT_TRUE(all_equal(dstress_dpressure[keep], 9 * p, 9, want))
                    << where << " point " << p;
              }
              continue;
            }
            EXPECT_EQ(std::memcmp(&stresses[0][9 * p], &stresses[1][9 * p], 9 * sizeof(double)), 0)
                << where;
            EXPECT_EQ(std::memcmp(&tangents[0][81 * p], &tangents[1][81 * p], 81 * sizeof(double)),
                      0)
                << where;
            EXPECT_EQ(std::memcmp(&mandel_tangents[0][36 * p], &mandel_tangents[1][36 * p],
                                  36 * sizeof(double)),
                      0)
                << where;
            EXPECT_EQ(std::memcmp(&dstress_dpressure[0][9 * p], &dstress_dpressure[1][9 * p],
                                  9 * sizeof(double)),
                      0)
                << where;
          }
        }
      }
    }
  }
  EXPECT_GT(errors_seen, 0);
}
