#pragma once
// Material-point driver (`lode drive`, docs/linking.md "Material-point driver"): one point of
// the tensorial law driven through a prescribed history, with the very update behind the C
// ABI and the UMAT (P_{n+1} = P_n - K tr(D) dt, tension cut-off), the way FEM developers
// validate a UMAT before putting it in a mesh.
//
// Mixed control: per step and per symmetric component (11, 22, 33, 12, 13, 23) either the rate
// D_ij or the stress T_ij (tension positive, docs/conventions.md §2) is imposed; P itself may be
// imposed per row. The unknown rates of the stress-controlled components are found by Newton's
// method on T_k(D) - T*_k = 0 with the consistent tangent dT/dD (Mandel, the volumetric term
// -K dt dT/dP (x) 1 included), started from the previous step's rates, with step halving when
// the residual grows. Example: a drained triaxial test, axial rate imposed and lateral stress
// held (docs/examples/drive_drained_txc.csv).
//
// API summary (namespace lode::constitutive):
//   struct DriveSegment: one PATH.csv row (dt, steps, rates, stress targets, optional P).
//   std::vector<DriveSegment> ReadDrivePath(path): PATH.csv (format in docs/linking.md);
//     throws std::runtime_error naming file:line and the column.
//   struct DriveOptions {model_path, path_csv, out_csv, command, pressure, bulk_modulus,
//     ill_conditioned, stress_tolerance, max_iterations}; IsValid(&error).
//   DriveSummary DriveMaterialPoint(options): runs the path, writes OUT.csv (one row per step)
//     and OUT.csv.json (command, version, conventions, model, column meanings, summary).
//     Throws std::invalid_argument for invalid options, std::runtime_error for unreadable or
//     malformed files; a step that fails (the law, or Newton) is written with status failed
//     and counted, not thrown.

#include <array>
#include <string>
#include <vector>

#include "lode/constitutive/invariants.hpp"

namespace lode::constitutive {

// Component order of the control flags: 11, 22, 33, 12, 13, 23.
inline constexpr int kDriveComponents = 6;

struct DriveSegment {
  int line = 0;  // line of PATH.csv
  double dt = 0.0;
  long steps = 1;
  Mat3 rate = Mat3::Zero();  // D (or the velocity gradient L: only sym L is used)
  std::array<bool, kDriveComponents> stress_controlled{};  // T_ij imposed instead of D_ij
  Mat3 stress = Mat3::Zero();  // the imposed T_ij (symmetric; read where stress_controlled)
  bool has_pressure = false;
  double pressure = 0.0;
  bool Mixed() const;
};

std::vector<DriveSegment> ReadDrivePath(const std::string& path);

struct DriveOptions {
  std::string model_path;
  std::string path_csv;
  std::string out_csv;
  std::string command;           // recorded in the sidecar
  double pressure = 1.0;         // P at the start (a P column overrides it per row)
  double bulk_modulus = 0.0;     // K: P evolves as P - K tr(D) dt; 0 holds P
  double ill_conditioned = 1e8;  // deviatoric tangent condition number flagged above this
  // Mixed control: |T_k - T*_k| <= stress_tolerance * max(P, |T*|) for every imposed k.
  double stress_tolerance = 1e-12;
  int max_iterations = 50;

  bool IsValid(std::string* error) const;
};

struct DriveSummary {
  long steps = 0;
  long rest = 0;
  long corner = 0;
  long separated = 0;
  long ill_conditioned = 0;
  long failed = 0;
  long non_finite_values = 0;
  long mixed_steps = 0;           // steps with at least one imposed stress
  int max_newton_iterations = 0;  // over the mixed steps
  std::string model_description;
  std::string first_error;  // of the first failed step ("" if none)
};

DriveSummary DriveMaterialPoint(const DriveOptions& options);

}  // namespace lode::constitutive
