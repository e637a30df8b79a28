#pragma once
// Comma-separated number lists given on the command line (`lode eval --strain-rate`,
// `lode envelope --theta-deg`).

#include <functional>
#include <string>
#include <vector>

namespace lode::tools {

// The numbers of `list` ("1,-2.5,3e-4") given to option `flag`. An item that is empty or not a
// whole number (or, with `finite_only`, is inf/nan) throws UsageError
// "<flag>: '<item>' is not a number<hint>". `check(item, value)`, when given, runs on each
// accepted item and may throw its own UsageError.
std::vector<double> ParseNumberList(
    const std::string& flag, const std::string& list, const std::string& hint = "",
    bool finite_only = false,
    const std::function<void(const std::string& item, double value)>& check = nullptr);

}  // namespace lode::tools
