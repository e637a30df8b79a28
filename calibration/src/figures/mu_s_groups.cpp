#include "lode/calibration/figures/mu_s_groups.hpp"

#include <map>
#include <utility>

namespace lode::calibration::figures {

std::vector<MuSGroup> AnalyseDataset(const Dataset& dataset, const FitOptions& fit_options,
                                     bool fit) {
  std::map<double, MuSGroup> by_mu_s;
  for (const auto& r : dataset.rows) by_mu_s[r.mu_s].data.rows.push_back(r);
  for (const auto& r : dataset.failed) by_mu_s[r.mu_s].data.failed.push_back(r);
  std::vector<MuSGroup> groups;
  for (auto& [mu_s, g] : by_mu_s) {
    if (g.data.rows.empty()) continue;  // only failed runs: nothing to draw
    g.mu_s = mu_s;
    g.data.path = dataset.path;
    g.data.sidecar = dataset.sidecar;
    g.data.header = dataset.header;
    g.bins = BinByInertialNumber(g.data.rows, fit_options.inertial_bin_tolerance);
    for (const auto& bin : g.bins) g.inertial_bins.push_back(bin.inertial_number_target);
    g.psi = MeasurePsiOfI(g.data.rows, fit_options);
    if (fit) {
      try {
        g.fit = Fit(g.data, fit_options);
      } catch (const FitError& e) {
        g.fit_error = e.what();
      }
    }
    groups.push_back(std::move(g));
  }
  return groups;
}

}  // namespace lode::calibration::figures
