#pragma once
// The flow type of one steady-state point (docs/conventions.md §2, §3): simple shear
// (Lees–Edwards, u = γ̇ y x̂) or an irrotational flow whose rate of deformation has the Lode
// angle θ_D ∈ [−30°, 30°] (generalized Kraynik–Reinelt cell; −30° = triaxial compression TXC,
// 0° = pure shear, +30° = triaxial extension TXE). Every module names, parses and groups flows
// through this one type: the DEM's run options, the sweep's grid, the dataset's rows and the
// calibration's grouping by flow type.
//
// Spellings (unchanged file formats and command lines):
//   Parse / Label       "simple-shear", "txc", "pure-shear", "txe", "lode(-15)", or the
//                       kind "lode" with a separate Lode angle (`--flow lode --theta-deg -15`)
//   KindName            "simple-shear" | "lode" (run record "flow", checkpoint fingerprint)
//   DatasetKey          "simple-shear" | "theta_D=-30.000000" (θ_D rounded to 1e-6 degrees)
//   FromDatasetColumns  a dataset row: `flow` == "simple-shear", else irrotational at the
//                       row's `lode_angle_rate_deg` (the row's flow text may be any name)
// Angles in this type are degrees; two Lode angles within kFlowAngleToleranceDeg are the same
// named flow (IsTxc, IsTxe, IsPureShear, Label).

#include <optional>
#include <string>
#include <string_view>

namespace lode {

inline constexpr double kFlowAngleToleranceDeg = 1e-6;

class FlowType {
 public:
  enum class Kind { kSimpleShear, kIrrotational };

  // Simple shear (the default).
  FlowType() = default;
  static FlowType SimpleShear() { return FlowType(); }
  // An irrotational flow of Lode angle θ_D in degrees (not range-checked here: see IsValid).
  static FlowType Irrotational(double theta_deg) {
    return FlowType(Kind::kIrrotational, theta_deg);
  }
  static FlowType Txc() { return Irrotational(-30.0); }
  static FlowType PureShear() { return Irrotational(0.0); }
  static FlowType Txe() { return Irrotational(30.0); }

  // Parses a flow name. `theta_deg` is the separately given Lode angle (e.g. --theta-deg):
  // required with "lode", refused with "simple-shear", and must agree with a named irrotational
  // flow ("txc" = −30, "pure-shear" = 0, "txe" = +30) when given. "lode(T)" carries its angle.
  // The angle must lie in [−30, 30]. On failure returns nullopt and, if error is not null, says
  // why in one sentence.
  static std::optional<FlowType> Parse(std::string_view name,
                                       std::optional<double> theta_deg = std::nullopt,
                                       std::string* error = nullptr);
  // The flow of a dataset row (see top of file).
  static FlowType FromDatasetColumns(std::string_view flow, double lode_angle_rate_deg);

  Kind GetKind() const { return kind_; }
  bool IsSimpleShear() const { return kind_ == Kind::kSimpleShear; }
  bool IsIrrotational() const { return kind_ == Kind::kIrrotational; }
  // θ_D in degrees; 0 for simple shear (whose D has θ_D = 0 as well).
  double ThetaDeg() const { return theta_deg_; }

  bool IsTxc() const { return IsIrrotationalAt(-30.0); }
  bool IsTxe() const { return IsIrrotationalAt(30.0); }
  bool IsPureShear() const { return IsIrrotationalAt(0.0); }
  // TXC or TXE: an axisymmetric rate of deformation (two equal principal rates).
  bool IsAxisymmetric() const { return IsTxc() || IsTxe(); }
  // Irrotational with |θ_D − theta_deg| <= kFlowAngleToleranceDeg.
  bool IsIrrotationalAt(double theta_deg) const;

  // Irrotational flows need a finite θ_D in [−30, 30].
  bool IsValid(std::string* error = nullptr) const;

  // "simple-shear", "txc", "pure-shear", "txe" or "lode(T)" with T the shortest text that
  // round-trips θ_D (what the sweep prints and writes into failed rows).
  std::string Label() const;
  // "simple-shear" or "lode".
  std::string_view KindName() const;
  // Grouping key of the calibration (rate law per flow type, reports).
  std::string DatasetKey() const;

  friend bool operator==(const FlowType& a, const FlowType& b) {
    return a.kind_ == b.kind_ && a.theta_deg_ == b.theta_deg_;
  }

 private:
  FlowType(Kind kind, double theta_deg) : kind_(kind), theta_deg_(theta_deg) {}

  Kind kind_ = Kind::kSimpleShear;
  double theta_deg_ = 0.0;
};

}  // namespace lode
