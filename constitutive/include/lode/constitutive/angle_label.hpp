#pragma once
// Angles in human-readable output (docs/cli.md, "Labels"): "θ_D = −15°", "θ_σ = −19.78 ± 0.12°".
// Machine output (CSV, JSON, dataset keys) keeps plain numbers.

#include <string>
#include <string_view>

namespace lode {

// `degrees` rounded to `decimals` places (0 to 6), trailing zeros dropped, never "-0", the minus
// sign as U+2212: -15.0 -> "−15", -1e-12 -> "0", 27.365 -> "27.37" (decimals 2). Not finite:
// "nan", "inf", "−inf".
std::string DegreesText(double degrees, int decimals = 2);

// "SYMBOL = VALUE°", e.g. AngleLabel("θ_D", -15) == "θ_D = −15°".
std::string AngleLabel(std::string_view symbol, double degrees, int decimals = 2);

// "SYMBOL = VALUE ± ERROR°", e.g. "θ_σ = −19.78 ± 0.12°".
std::string AngleLabel(std::string_view symbol, double degrees, double stderr_degrees,
                       int decimals = 2);

// Display width of UTF-8 text in code points (for padding tables that hold θ, σ, −, °).
std::size_t DisplayWidth(std::string_view text);

}  // namespace lode
