#pragma once
// Rows at the same inertial number: the I bins of every per-I quantity of the calibration (the
// envelope fits at each I, the measured Ψ(I), the tables and figures of `lode report` and
// `lode plot`). Rows are binned by their `inertial_number_target` (the I the run was set up
// for), never by their measured I, so that every flow of one sweep point lands in one bin.

#include <vector>

#include "lode/calibration/dataset.hpp"

namespace lode::calibration {

struct InertialBin {
  double inertial_number_target = 0.0;  // the smallest target of the bin
  std::vector<int> rows;                // indices into the row list, ascending target
};

// Rows grouped by inertial_number_target, ascending: after sorting by target (stable, so equal
// targets keep their row order) a row joins the last bin when its target is within
// relative_tolerance · |first target of the bin|, else it opens a new bin.
std::vector<InertialBin> BinByInertialNumber(const std::vector<DatasetRow>& rows,
                                             double relative_tolerance);

}  // namespace lode::calibration
