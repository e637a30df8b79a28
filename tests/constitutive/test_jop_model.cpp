// Separable μ(I, θ) models with the Jop, Forterre & Pouliquen (2006) rate law: every envelope,
// the batched kernels bit for bit against the single-point path on every instruction set, the
// fixed-I envelope, derivatives against finite differences, I = 0 and I >> I_0.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "lode/constitutive/kernel_isa.hpp"
#include "lode/constitutive/rate_law.hpp"

namespace cst = lode::constitutive;
using cst::EnvelopeKind;

namespace {

constexpr double kPi = 3.14159265358979323846;

std::vector<cst::RheologyModel> JopModels() {
  const cst::JopLaw txc{0.38, 0.65, 0.279};
  std::vector<cst::RheologyModel> v;
  for (auto k : {EnvelopeKind::kDp, EnvelopeKind::kMc, EnvelopeKind::kMn, EnvelopeKind::kLd}) {
    v.push_back(cst::RheologyModel::SeparableJop(k, txc));
  }
  v.push_back(cst::RheologyModel::SeparableWillamWarnkeJop(txc, cst::JopLaw{0.3, 0.5, 0.35}));
  return v;
}

}  // namespace

TEST(JopModel, MuIsTheEnvelopeOfTheLaw) {
  const cst::JopLaw txc{0.38, 0.65, 0.279};
  for (const auto& m : JopModels()) {
    EXPECT_EQ(m.GetRateLawKind(), cst::RateLawKind::kJop);
    for (double inertial : {0.0, 1e-4, 0.01, 0.279, 2.0, 1e3}) {
      const auto env = m.EnvelopeAt(inertial);
      EXPECT_NEAR(env.MuTxc(), txc.Mu(inertial), 1e-12);
      for (double th : {-kPi / 6, -0.2, 0.0, 0.3, kPi / 6}) {
        EXPECT_NEAR(m.Mu(inertial, th), env.Mu(th), 1e-12) << inertial << " " << th;
      }
    }
    // I >> I_0: the plateau mu_2 at TXC.
    EXPECT_NEAR(m.Mu(1e9, -kPi / 6), 0.65, 1e-9);
    EXPECT_NEAR(m.Mu(0.0, -kPi / 6), 0.38, 1e-12);
  }
}

TEST(JopModel, BatchedBitForBitOnEveryIsa) {
  std::vector<double> inertial_numbers, x;
  for (int i = 0; i < 37; ++i) {
    inertial_numbers.push_back(i == 0 ? 0.0 : 1e-5 * std::pow(10.0, 0.17 * i));
    x.push_back(-1.0 + 2.0 * ((i * 7) % 37) / 36.0);
  }
  for (const auto& m : JopModels()) {
    for (auto isa : {cst::KernelIsa::kBaseline, cst::KernelIsa::kAvx2, cst::KernelIsa::kAvx512}) {
      if (!cst::KernelIsaSupported(isa)) continue;
      std::vector<cst::RheologyPoint> out(inertial_numbers.size());
      m.EvaluateN(inertial_numbers.size(), inertial_numbers.data(), x.data(), out.data(), isa);
      for (size_t i = 0; i < inertial_numbers.size(); ++i) {
        const auto r = m.Evaluate(inertial_numbers[i], x[i]);
        EXPECT_EQ(out[i].mu, r.mu);
        EXPECT_EQ(out[i].i_dmu_di, r.i_dmu_di);
        EXPECT_EQ(out[i].dmu_dx, r.dmu_dx);
        if (std::isfinite(r.dmu_di)) {
          EXPECT_EQ(out[i].dmu_di, r.dmu_di);
        }
      }
    }
  }
}

TEST(JopModel, DerivativesMatchFiniteDifferences) {
  for (const auto& m : JopModels()) {
    for (double inertial : {1e-4, 0.01, 0.279, 3.0}) {
      for (double x : {-0.9, 0.0, 0.7}) {
        const auto r = m.Evaluate(inertial, x);
        const double h = 1e-6 * inertial;
        const double fd = (m.MuX(inertial + h, x) - m.MuX(inertial - h, x)) / (2 * h);
        EXPECT_NEAR(r.dmu_di, fd, 1e-6 * std::max(1.0, std::fabs(fd))) << inertial << " " << x;
        EXPECT_NEAR(r.i_dmu_di, inertial * r.dmu_di, 1e-14);
      }
    }
    // At I = 0 the slope is finite: (mu_2 - mu_1)/I_0 through the envelope.
    const auto r0 = m.Evaluate(0.0, 0.0);
    EXPECT_TRUE(std::isfinite(r0.dmu_di));
    EXPECT_GT(r0.dmu_di, 0.0);
  }
}

TEST(JopModel, FactoriesValidate) {
  EXPECT_THROW(cst::RheologyModel::SeparableJop(EnvelopeKind::kDp, cst::JopLaw{0.0, 0.5, 0.1}),
               std::invalid_argument);
  EXPECT_THROW(cst::RheologyModel::SeparableJop(EnvelopeKind::kMn, cst::JopLaw{0.5, 0.4, 0.1}),
               std::invalid_argument);
  EXPECT_THROW(cst::RheologyModel::SeparableJop(EnvelopeKind::kWw, cst::JopLaw{0.3, 0.4, 0.1}),
               std::invalid_argument);
  EXPECT_EQ(cst::RateLawKindFromString("jop"), cst::RateLawKind::kJop);
  EXPECT_THROW(cst::RateLawKindFromString("bingham"), std::invalid_argument);
}
