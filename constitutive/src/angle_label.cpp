// Angles in human-readable output (angle_label.hpp).
#include "lode/constitutive/angle_label.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace lode {

namespace {
constexpr std::string_view kMinus = "\u2212";
constexpr std::string_view kDegree = "\u00b0";
}  // namespace

std::string DegreesText(double degrees, int decimals) {
  if (std::isnan(degrees)) return "nan";
  if (std::isinf(degrees)) return degrees > 0 ? "inf" : std::string(kMinus) + "inf";
  decimals = std::clamp(decimals, 0, 6);
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, std::fabs(degrees));
  std::string text = buf;
  if (text.find('.') != std::string::npos) {
    while (text.back() == '0') text.pop_back();
    if (text.back() == '.') text.pop_back();
  }
  // The sign of the rounded value: -0.001 at 2 decimals is "0", not "−0".
  const bool negative = degrees < 0 && text.find_first_not_of("0.") != std::string::npos;
  return negative ? std::string(kMinus) + text : text;
}

std::string AngleLabel(std::string_view symbol, double degrees, int decimals) {
  return std::string(symbol) + " = " + DegreesText(degrees, decimals) + std::string(kDegree);
}

std::string AngleLabel(std::string_view symbol, double degrees, double stderr_degrees,
                       int decimals) {
  return std::string(symbol) + " = " + DegreesText(degrees, decimals) + " ± " +
         DegreesText(stderr_degrees, decimals) + std::string(kDegree);
}

std::size_t DisplayWidth(std::string_view text) {
  return static_cast<std::size_t>(std::count_if(text.begin(), text.end(), [](char c) {
    return (static_cast<unsigned char>(c) & 0xC0) != 0x80;
  }));
}

}  // namespace lode
