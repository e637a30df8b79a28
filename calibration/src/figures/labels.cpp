#include "lode/calibration/figures/labels.hpp"

#include <charconv>

namespace lode::calibration::figures {

std::string ShortNumber(double v) {
  char buf[64];
  const auto res = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, res.ptr);
}

std::string MuSTag(double mu_s) {
  return "mus" + ShortNumber(mu_s);
}

std::string FlowLabel(const DatasetRow& row) {
  const FlowType flow = row.Flow();
  if (flow.IsSimpleShear()) return "simple shear";
  if (flow.IsTxc()) return "TXC";
  if (flow.IsTxe()) return "TXE";
  if (flow.IsPureShear()) return "pure shear";
  return "";
}

}  // namespace lode::calibration::figures
