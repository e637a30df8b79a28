#include "lode/calibration/inertial_bins.hpp"

#include <algorithm>
#include <cmath>

namespace lode::calibration {

std::vector<InertialBin> BinByInertialNumber(const std::vector<DatasetRow>& rows,
                                             double relative_tolerance) {
  std::vector<int> order(rows.size());
  for (std::size_t i = 0; i < rows.size(); ++i) order[i] = static_cast<int>(i);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    return rows[a].inertial_number_target < rows[b].inertial_number_target;
  });
  std::vector<InertialBin> bins;
  for (int i : order) {
    const double t = rows[i].inertial_number_target;
    if (bins.empty() || std::fabs(t - bins.back().inertial_number_target) >
                            relative_tolerance * std::fabs(bins.back().inertial_number_target)) {
      bins.push_back({t, {}});
    }
    bins.back().rows.push_back(i);
  }
  return bins;
}

}  // namespace lode::calibration
