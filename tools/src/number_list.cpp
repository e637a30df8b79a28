#include "number_list.hpp"

#include <cmath>
#include <exception>

#include "command.hpp"

namespace lode::tools {

std::vector<double> parse_number_list(
    const std::string& flag, const std::string& list, const std::string& hint, bool finite_only,
    const std::function<void(const std::string& item, double value)>& check) {
  std::vector<double> out;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = list.find(',', start);
    const std::string item =
        list.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    std::size_t used = 0;
    double v = 0.0;
    try {
      v = std::stod(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (item.empty() || used != item.size() || (finite_only && !std::isfinite(v))) {
      throw UsageError(flag + ": '" + item + "' is not a number" + hint);
    }
    if (check) check(item, v);
    out.push_back(v);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return out;
}

}  // namespace lode::tools
