// The batched contact law gives the same bits on every instruction set this machine supports
// (dem/src/contact_batch.hpp): every output of every specialisation (friction, contact-velocity
// mode, history update), compared byte for byte with the scalar law (EvaluateContact per
// entry), over random contacts that cover the Coulomb cap with and without a spring, sliding
// and sticking, and batches that are not a multiple of the vector width.
#include <gtest/gtest.h>

#include <cstring>
#include <random>

#include "../../dem/src/contact_batch.hpp"

namespace {

namespace d = lode::dem::detail;
using lode::constitutive::KernelIsa;

// n random touching pairs; a quarter with zero history (the s0 = 0 rule), the rest with
// springs from tiny to large (so that some pairs stick and some hit the cap).
void Fill(d::ContactBatch& b, int n, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0), pos(0.45, 0.55), m(0.3, 0.7);
  for (int e = 0; e < n; ++e) {
    b.radi[e] = pos(rng);
    b.radj[e] = pos(rng);
    double dx = u(rng), dy = u(rng), dz = u(rng);
    const double len = std::sqrt(dx * dx + dy * dy + dz * dz) + 1e-3;
    const double r = (b.radi[e] + b.radj[e]) * (1.0 - 0.02 * std::fabs(u(rng)));
    dx *= r / len;
    dy *= r / len;
    dz *= r / len;
    b.dx[e] = dx;
    b.dy[e] = dy;
    b.dz[e] = dz;
    b.rsq[e] = dx * dx + dy * dy + dz * dz;
    b.mi[e] = m(rng);
    b.mj[e] = m(rng);
    const double v = e % 3 == 0 ? 1e-6 : 1e-2;
    b.cx[e] = v * u(rng);
    b.cy[e] = v * u(rng);
    b.cz[e] = v * u(rng);
    b.wix[e] = v * u(rng);
    b.wiy[e] = v * u(rng);
    b.wiz[e] = v * u(rng);
    b.wjx[e] = v * u(rng);
    b.wjy[e] = v * u(rng);
    b.wjz[e] = v * u(rng);
    const double s = e % 4 == 0 ? 0.0 : (e % 4 == 1 ? 1e-7 : 1e-2);
    b.s0[e] = s * u(rng);
    b.s1[e] = s * u(rng);
    b.s2[e] = s * u(rng);
  }
  b.n = n;
}

bool SameBits(const double* a, const double* b, int n) {
  return std::memcmp(a, b, sizeof(double) * static_cast<std::size_t>(n)) == 0;
}

TEST(ContactBatch, EveryInstructionSetGivesTheScalarBits) {
  const d::ContactCoefficients law{1.0, 1.0, 0.5, 0.25, 0.1, 0.02, 0.25};
  const double l[9] = {0, 3e-4, 0, 0, 0, 0, 0, 0, 0};
  int compared = 0;
  for (const KernelIsa isa : {KernelIsa::kAvx2, KernelIsa::kAvx512}) {
    if (!lode::constitutive::KernelIsaSupported(isa)) continue;
    for (int mask = 0; mask < 8; ++mask) {
      const bool friction = mask & 1, full = mask & 2, update = mask & 4;
      std::mt19937_64 rng(17 + mask);
      for (const int n : {1, 3, 4, 31, d::kContactBatch}) {
        d::ContactBatch ref, vec;
        Fill(ref, n, rng);
        std::memcpy(static_cast<void*>(&vec), &ref, sizeof(ref));
        d::SelectContactBatch(friction, full, update, KernelIsa::kBaseline)(law, l, ref);
        d::SelectContactBatch(friction, full, update, isa)(law, l, vec);
        SCOPED_TRACE(testing::Message() << "friction " << friction << " full " << full << " update "
                                        << update << " n " << n);
        EXPECT_TRUE(SameBits(ref.fx, vec.fx, n));
        EXPECT_TRUE(SameBits(ref.fy, vec.fy, n));
        EXPECT_TRUE(SameBits(ref.fz, vec.fz, n));
        EXPECT_TRUE(SameBits(ref.overlap, vec.overlap, n));
        if (friction) {
          EXPECT_TRUE(SameBits(ref.tor1, vec.tor1, n));
          EXPECT_TRUE(SameBits(ref.tor2, vec.tor2, n));
          EXPECT_TRUE(SameBits(ref.tor3, vec.tor3, n));
          EXPECT_TRUE(SameBits(ref.s0, vec.s0, n));
          EXPECT_TRUE(SameBits(ref.s1, vec.s1, n));
          EXPECT_TRUE(SameBits(ref.s2, vec.s2, n));
        }
        ++compared;
      }
    }
  }
  if (compared == 0) GTEST_SKIP() << "no vector instruction set on this machine";
}

// The random contacts above do reach both sides of the Coulomb cap, with and without spring.
TEST(ContactBatch, TheRandomContactsCoverTheCap) {
  const d::ContactCoefficients law{1.0, 1.0, 0.5, 0.25, 0.1, 0.02, 0.25};
  const double l[9] = {0, 0, 0, 0, 0, 0, 0, 0, 0};
  std::mt19937_64 rng(5);
  d::ContactBatch b;
  Fill(b, d::kContactBatch, rng);
  d::ContactBatch before = b;
  d::SelectContactBatch(true, false, false, KernelIsa::kBaseline)(law, l, b);
  int capped_spring = 0, capped_zero = 0, stuck = 0;
  for (int e = 0; e < b.n; ++e) {
    const bool zero = before.s0[e] == 0.0 && before.s1[e] == 0.0 && before.s2[e] == 0.0;
    const bool reset = b.s0[e] != before.s0[e];  // no update: only the cap changes s
    const bool no_tangential = b.tor1[e] == 0.0 && b.tor2[e] == 0.0 && b.tor3[e] == 0.0;
    if (reset) ++capped_spring;
    if (zero && no_tangential) ++capped_zero;
    if (!zero && !reset) ++stuck;
  }
  EXPECT_GT(capped_spring, 0);
  EXPECT_GT(capped_zero, 0);
  EXPECT_GT(stuck, 0);
}

}  // namespace
