#pragma once
// Text of the figures and the report: flow names, μ_s file tags and short numbers
// (docs/conventions.md §2).

#include <string>

#include "lode/calibration/dataset.hpp"

namespace lode::calibration::figures {

// Flow label of a row: "TXC", "TXE", "pure shear", "simple shear" or "" (other irrotational
// flow types, e.g. θ_D = ±15°). TXC and TXE are FlowType::IsTxc / IsTxe, as in the fits.
std::string FlowLabel(const DatasetRow& row);

// File-name tag of a μ_s, e.g. 0.3 -> "mus0.3" (shortest round-trip decimal).
std::string MuSTag(double mu_s);
// Shortest round-trip decimal of a double.
std::string ShortNumber(double v);

}  // namespace lode::calibration::figures
