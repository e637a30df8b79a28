#include "number_list.hpp"

#include <cmath>

#include "command.hpp"
#include "lode/constitutive/file_io.hpp"

namespace lode::tools {

std::vector<double> ParseNumberList(
    const std::string& flag, const std::string& list, const std::string& hint, bool finite_only,
    const std::function<void(const std::string& item, double value)>& check) {
  std::vector<double> out;
  for (const std::string& item : io::SplitList(list)) {
    double v = 0.0;
    std::string why;
    if (!io::ParseNumber(item, &v, &why)) {
      throw UsageError(flag + ": '" + io::Excerpt(item) + "' " + why + hint);
    }
    if (finite_only && !std::isfinite(v)) {
      throw UsageError(flag + ": '" + io::Excerpt(item) + "' is not a finite number" + hint);
    }
    if (check) check(item, v);
    out.push_back(v);
  }
  if (out.empty()) throw UsageError(flag + ": '' is empty, not a number" + hint);
  return out;
}

}  // namespace lode::tools
