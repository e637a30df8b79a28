// The C ABI's array update (LinkedModel::UpdateArrays, behind lode_update_rate and
// lode_update_increment) against the single-point update behind the UMAT and `lode drive`
// (LinkedModel::Update): the same stress, tangent, pressure and status bits for every point,
// and the same failure text, over random states with the extremes mixed in, with and without
// a bulk modulus and a tangent.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "../../constitutive/capi/src/linking_kernel.hpp"

namespace {

namespace lk = lode::linking;

TEST(LinkingKernel, ArraysEqualSinglePointUpdates) {
  const std::size_t n = 150;  // more than two internal chunks, not a multiple of the block
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<double> vel_grads(9 * n), p0(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double scale = std::pow(10.0, -8.0 + 8.0 * (0.5 + 0.5 * u(rng)));
    for (int k = 0; k < 9; ++k) vel_grads[9 * i + k] = scale * u(rng);
    p0[i] = std::pow(10.0, 2.0 * u(rng));
  }
  const double nan = std::numeric_limits<double>::quiet_NaN();
  vel_grads[9 * 3 + 1] = nan;  // failed: bad rate
  p0[4] = nan;                 // failed: bad pressure
  p0[5] = -1.0;                // separated (K = 0) or re-compressed
  p0[6] = 0.0;
  for (int k = 0; k < 9; ++k) vel_grads[9 * 7 + k] = 0.0;  // at rest
  for (int k = 0; k < 9; ++k)
    vel_grads[9 * 8 + k] = k % 4 == 0 ? -3.3e297 : 0.0;  // isotropic, huge
  p0[8] = 1e300;  // at rest: the tangent overflows (P f ~ P / eps_r); with K the pressure moves
  for (int k = 0; k < 9; ++k) vel_grads[9 * 9 + k] = (k % 4 == 0) ? -1e-3 : 0.0;  // compaction
  // In chunks whose other points are all ordinary (UpdateArrays' direct path): a rate entry
  // above DBL_MAX/2 on the diagonal (sym(D) overflows: failed), and point 8's law failure.
  vel_grads[9 * 100] = 1.5e308;
  for (int k = 0; k < 9; ++k) vel_grads[9 * 130 + k] = vel_grads[9 * 8 + k];
  p0[130] = p0[8];
  for (const char* env : {"ww", "mc"}) {  // the C ABI test's models
    const auto model = lk::LinkedModel::FromFile(std::string(LODE_SOURCE_DIR) +
                                                 "/tests/capi/model_" + env + ".json");
    for (double bulk : {0.0, 50.0}) {
      for (bool want_tangent : {true, false}) {
        const double dt = 0.01, tscale = 0.5;
        std::vector<double> p(p0), stress(6 * n, -7.0), tangent(36 * n, -7.0);
        std::vector<int> status(n, -9);
        std::size_t first = 0;
        std::string why;
        const std::size_t failed = model->UpdateArrays(
            n, vel_grads.data(), dt, bulk, p.data(), stress.data(),
            want_tangent ? tangent.data() : nullptr, tscale, status.data(), &first, &why);
        std::size_t failed_single = 0;
        std::string why_single;
        for (std::size_t i = 0; i < n; ++i) {
          const lk::Mat3 rate =
              Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(&vel_grads[9 * i]);
          const lk::PointUpdate r = model->Update(rate, dt, bulk, p0[i], want_tangent);
          const std::string where = std::string(env) + " K " + std::to_string(bulk) + " point " +
                                    std::to_string(i) + (want_tangent ? " tangent" : "");
          ASSERT_EQ(status[i], static_cast<int>(r.status)) << where;
          if (r.status == lk::PointStatus::kFailed) {  // outputs untouched
            if (failed_single++ == 0) why_single = r.error;
            EXPECT_EQ(std::memcmp(&p[i], &p0[i], sizeof(double)), 0) << where;
            for (int q = 0; q < 6; ++q) EXPECT_EQ(stress[6 * i + q], -7.0) << where;
            for (int q = 0; q < 36; ++q) EXPECT_EQ(tangent[36 * i + q], -7.0) << where;
            continue;
          }
          EXPECT_EQ(std::memcmp(&p[i], &r.pressure, sizeof(double)), 0) << where;
          const lk::Vec6 s = lk::ToMandel(r.stress);
          EXPECT_EQ(std::memcmp(&stress[6 * i], s.data(), 6 * sizeof(double)), 0) << where;
          if (want_tangent) {
            const Eigen::Matrix<double, 6, 6, Eigen::RowMajor> t = r.tangent * tscale;
            EXPECT_EQ(std::memcmp(&tangent[36 * i], t.data(), 36 * sizeof(double)), 0) << where;
          }
        }
        EXPECT_EQ(failed, failed_single);
        EXPECT_GE(failed, 2u);  // the NaN rate and the NaN pressure at least
        EXPECT_EQ(status[100], static_cast<int>(lk::PointStatus::kFailed));
        if (want_tangent) {  // and a failure inside the law (whose P_{n+1} differs when K > 0)
          EXPECT_EQ(status[8], static_cast<int>(lk::PointStatus::kFailed));
          EXPECT_EQ(status[130], static_cast<int>(lk::PointStatus::kFailed));
        }
        EXPECT_EQ(first, 3u);
        EXPECT_EQ(why, why_single);
      }
    }
  }
}

}  // namespace
