#pragma once
// The lode dataset format (docs/conventions.md §6): one CSV row per steady-state DEM run plus a
// JSON metadata sidecar. Written by `lode sweep` (one row appended atomically per finished run),
// read and validated by the calibrator (`lode fit`).
//
// CSV
//   * UTF-8, RFC 4180: comma separated, '\n' line ends, one header row naming the columns.
//     Fields holding a comma, a double quote or a line break are double-quoted ("" escapes ").
//     Column order is free; the reader finds columns by name. Unknown columns are kept verbatim
//     (DatasetRow::extra) and written back, so newer writers stay readable.
//   * Numbers are written in the shortest form that round-trips a double (std::to_chars).
//     An empty field means "not available" and is allowed only in optional columns.
//   * Every required scalar of the DEM run record (issue 3 item 7) is a column of the same name,
//     plus the 6 independent components of the mean Cauchy stress (tension positive,
//     docs/conventions.md §2) and their block-averaged standard errors: stress_xx, stress_yy,
//     stress_zz, stress_yz, stress_xz, stress_xy and stress_xx_stderr, ... (Voigt order).
//   * Angles in this format are in degrees; the column names say so (`_deg`), as in the run
//     record. The sidecar records this next to the docs/conventions.md §2 conventions.
//   * A row whose `status` is "failed" records a run that did not finish: only the input columns
//     (flow, mu_s, inertial_number_target, strain_rate, target_pressure, lode_angle_rate_deg,
//     seed, fidelity) must hold values, `error` says why, measurement columns may be empty.
//     Failed rows are returned separately (Dataset::failed) and never used in a fit.
//
// Sidecar (`SidecarPath(csv)`: the dataset's stem plus ".json", e.g. data/envelope.json beside
// data/envelope.csv; LoadDataset also reads the older name data/envelope.csv.json)
//   { "schema": "lode-dataset", "schema_version": 1, "conventions": "...", "angle_unit": "deg",
//     "code_version": "...", "machine": {...}, "fidelity": "quick", "fidelity_knobs": {...},
//     "config": {...}, "command": "lode sweep ...", "created_utc": "...", "columns": [...] }
//
// Validation (LoadDataset): every problem is a DatasetError naming file, line and column, e.g.
//   data/envelope.csv:14:37: column 'pressure' (field 9): pressure must be > 0, got -0.001
// Checks: header present, no duplicate or missing required column, field count per row, every
// number parses completely and is finite (no NaN/Inf), physical ranges (pressure, target
// pressure, strain rate and inertial number > 0; mu, standard errors, mu_s, coordination >= 0;
// Lode angles within [-30, 30] deg; 0 < volume fraction < 1; counts non-negative integers), and
// consistency of the stress tensor with the scalar columns: P = -tr(T)/3 must equal `pressure`,
// sqrt(J2)/P must equal `mu` and the stress Lode angle must equal `lode_angle_stress_deg` (this
// catches compression-positive or mirrored tensors, docs/conventions.md §2). The sidecar must
// exist (unless LoadOptions::require_sidecar is false), parse, and carry schema "lode-dataset" with
// schema_version == kDatasetSchemaVersion.
//
// Concurrency and crash safety (AppendDatasetRow): the new file content is written to a temporary
// file in the same folder, fsync'ed and renamed over the dataset while an exclusive flock() on
// "<csv>.lock" is held, so any number of processes on one machine (threads of one sweep, MPI ranks)
// can append to one dataset and a SIGKILL at any moment leaves either the old or the new complete
// file. (flock is not reliable on some network file systems: shard there, then merge.)

#include <array>
#include <cstdint>
#include <limits>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "lode/constitutive/flow_type.hpp"

namespace lode::calibration {

// Bump when a column changes meaning or a required column is added; the reader rejects others.
inline constexpr int kDatasetSchemaVersion = 1;
inline constexpr std::string_view kDatasetSchemaName = "lode-dataset";

// The value of `flow` for Lees–Edwards simple shear. Any other value is an irrotational
// (generalized Kraynik–Reinelt) flow whose type is lode_angle_rate_deg (θ_D):
// DatasetRow::Flow() (lode::FlowType::FromDatasetColumns).
inline constexpr std::string_view kSimpleShearFlow = "simple-shear";

inline constexpr double kNotAvailable = std::numeric_limits<double>::quiet_NaN();

// Index order of DatasetRow::stress and ::stress_stderr (Voigt order, tensor components, not
// engineering shear).
enum StressComponent : int { kXX = 0, kYY = 1, kZZ = 2, kYZ = 3, kXZ = 4, kXY = 5 };

// One steady-state run. Field names are the column names.
struct DatasetRow {
  // --- inputs -------------------------------------------------------------------------------
  std::string flow;                               // "simple-shear" or the irrotational flow's name
  double mu_s = kNotAvailable;                    // interparticle sliding friction, >= 0
  double inertial_number_target = kNotAvailable;  // > 0
  double strain_rate = kNotAvailable;             // imposed ε̇_S = sqrt(J2(d)), > 0
  double target_pressure = kNotAvailable;         // barostat target P_T, > 0
  double lode_angle_rate_deg = kNotAvailable;     // θ_D in degrees; 0 for simple shear
  std::int64_t seed = 0;
  std::string fidelity;  // preset name ("smoke", "quick", ...), with overrides if any

  // --- measurements (steady state, block-averaged) ------------------------------------------
  double mu = kNotAvailable;         // sqrt(J2(σ))/P of the mean stress, >= 0
  double mu_stderr = kNotAvailable;  // >= 0
  double pressure = kNotAvailable;   // -tr(T)/3, > 0
  double pressure_stderr = kNotAvailable;
  double inertial_number = kNotAvailable;        // measured, ε̇_S <d> sqrt(ρ/P), > 0
  double inertial_number_gamma = kNotAvailable;  // simple shear only: γ̇ <d> sqrt(ρ/P) = 2 I;
                                                 // optional (empty) for other flows
  double lode_angle_stress_deg = kNotAvailable;  // θ_σ in degrees, measured from the mean stress
  double lode_angle_stress_stderr_deg = kNotAvailable;
  double misalignment_deg = kNotAvailable;  // as the run record defines it (finite; any sign)
  double volume_fraction = kNotAvailable;   // (0, 1)
  double coordination = kNotAvailable;      // >= 0
  std::array<double, 6> stress{kNotAvailable, kNotAvailable, kNotAvailable,
                               kNotAvailable, kNotAvailable, kNotAvailable};  // T, tension +
  std::array<double, 6> stress_stderr{kNotAvailable, kNotAvailable, kNotAvailable,
                                      kNotAvailable, kNotAvailable, kNotAvailable};

  // --- cost ----------------------------------------------------------------------------------
  std::int64_t particles = 0;
  std::int64_t steps = 0;
  double strain_window = kNotAvailable;              // ε_S span averaged over, > 0
  double wall_seconds = kNotAvailable;               // >= 0
  double particle_steps_per_second = kNotAvailable;  // >= 0

  // --- bookkeeping (optional columns) ---------------------------------------------------------
  std::string status = "ok";  // "ok" or "failed"
  std::string error;          // why a failed run failed (empty when ok)
  std::string point_id;       // the sweep's key of this grid point (resume uses it)

  // Columns this version does not know, by name, verbatim (written back by the writer).
  std::map<std::string, std::string> extra;

  // Filled by the reader: 1-based line of this row in its file (0 if not read from a file).
  int source_line = 0;

  // The flow type of the row (flow_type.hpp): simple shear, or irrotational at
  // lode_angle_rate_deg. Rows are grouped by Flow().DatasetKey(), e.g. "theta_D=-30.000000".
  FlowType Flow() const { return FlowType::FromDatasetColumns(flow, lode_angle_rate_deg); }
  bool IsSimpleShear() const { return Flow().IsSimpleShear(); }
  bool IsFailed() const { return status == "failed"; }
};

// Column names in the order the writer uses. Required columns must be present in the header
// (stress components as stress_xx ... and stress_xx_stderr ...); optional ones may be absent.
const std::vector<std::string>& DatasetRequiredColumns();
const std::vector<std::string>& DatasetOptionalColumns();  // inertial_number_gamma, status, ...

// Metadata sidecar.
struct DatasetSidecar {
  std::string schema = std::string(kDatasetSchemaName);
  int schema_version = kDatasetSchemaVersion;
  std::string conventions;  // lode::conventions() of the writer (docs/conventions.md §2)
  std::string angle_unit = "deg";
  std::string code_version;  // lode::version() of the writer
  // Machine that produced the data: hostname, cpu model, logical cores, os. FillMachineInfo()
  // fills these from the running host.
  std::string machine_hostname;
  std::string machine_cpu;
  int machine_cores = 0;
  std::string machine_os;
  std::string fidelity;             // preset name
  std::string fidelity_knobs_json;  // JSON object text with every knob's value ("{}" if none)
  std::string config_json;          // JSON text of the producing config (e.g. SWEEP.json), or ""
  // How far the producing sweep has got, as a JSON object text ("" = not recorded): `points`
  // (of its grid), `rows_ok`, `rows_failed`, `points_to_run` and `complete`.
  std::string progress_json;
  std::string command;               // exact command line that produced the dataset
  std::string created_utc;           // ISO 8601, e.g. 2026-12-14T02:30:00Z
  std::vector<std::string> columns;  // header of the CSV (informational; the CSV header rules)
  std::string dataset_file;          // file name of the CSV it describes ("" = not recorded)

  // Fills machine_* from the running host (uname, /proc/cpuinfo, hardware_concurrency) and,
  // if empty, conventions, code_version and created_utc.
  void FillMachineInfo();
};

// Every validation or I/O problem. what() is "file:line:column: message" (line/column omitted
// when 0). column is the 1-based character column in the line; field is the 1-based CSV field.
class DatasetError : public std::runtime_error {
 public:
  DatasetError(std::string file, int line, int column, std::string column_name,
               const std::string& message);
  const std::string& File() const { return file_; }
  int Line() const { return line_; }
  int Column() const { return column_; }
  const std::string& ColumnName() const { return column_name_; }
  const std::string& Message() const { return message_; }

 private:
  std::string file_;
  int line_ = 0;
  int column_ = 0;
  std::string column_name_;
  std::string message_;
};

struct DatasetLoadOptions {
  bool require_sidecar = true;  // false: sidecar optional (Dataset::sidecar is then empty)
  // Consistency of the stress tensor with pressure/mu (relative) and θ_σ (absolute, degrees).
  // Loose enough for values printed with ~7 significant digits; tight enough to catch sign and
  // mirror errors (docs/conventions.md §2). A negative value disables that check.
  double stress_relative_tolerance = 1e-4;
  double lode_angle_tolerance_deg = 0.05;
  bool IsValid(std::string* error) const;
};

struct Dataset {
  std::string path;  // the CSV file
  std::optional<DatasetSidecar> sidecar;
  std::vector<std::string> header;  // columns as in the file
  std::vector<DatasetRow> rows;     // status "ok", validated
  std::vector<DatasetRow> failed;   // status "failed" (inputs validated only)
};

// The unit of a dataset column ("1", "k/a", "deg", "rad", "eps_S", "count", "text ..."), from
// docs/conventions.md §1; every sidecar lists it for each of its columns ("column_units").
std::string DatasetColumnUnit(std::string_view name);

// Sidecar path for a dataset: DATA.csv -> DATA.json (other names: name + ".json").
std::string SidecarPath(const std::string& csv_path);

// Builds a row from the JSON text of a `lode dem run` record: as DatasetRowFromRunRecord of
// run_record_row.hpp with its default options (keys without a column are ignored), which says
// how `strain_window`, `stress` and `stress_stderr` are read. Every scalar key named like a
// column is copied; a missing required key, or a value of the wrong type, throws DatasetError
// naming `source_name` and the key. The row is not validated here (AppendDatasetRow does that).
// Numbers in the record may be JSON null for "not available".
DatasetRow DatasetRowFromRunRecord(std::string_view record_json, const std::string& source_name);

// Reads and validates the CSV and its sidecar. Throws DatasetError on the first problem.
Dataset LoadDataset(const std::string& csv_path, const DatasetLoadOptions& options = {});

// Parses CSV text (file_name is used only in messages). Validates like LoadDataset, no sidecar.
Dataset ParseDatasetCsv(std::string_view text, const std::string& file_name,
                        const DatasetLoadOptions& options = {});

DatasetSidecar ReadDatasetSidecar(const std::string& sidecar_path);
// The same for a sidecar's text; `path` names it in errors.
DatasetSidecar ParseDatasetSidecar(std::string_view text, const std::string& path);
// Atomic (temporary file + rename). Throws DatasetError on I/O failure.
void WriteDatasetSidecar(const std::string& sidecar_path, const DatasetSidecar& sidecar);

// Physical and completeness checks of one row, as the reader applies them (without line info).
// On failure returns false and sets *column_name and *error (either may be null).
bool ValidateDatasetRow(const DatasetRow& row, const DatasetLoadOptions& options,
                        std::string* column_name, std::string* error);

// CSV text of the header line / one row (with trailing '\n'), columns: required, then optional,
// then extras in the given order (extra_columns; missing extras are written empty).
std::string FormatDatasetHeader(const std::vector<std::string>& extra_columns = {});
std::string FormatDatasetRow(const DatasetRow& row,
                             const std::vector<std::string>& extra_columns = {});

// Appends one row atomically (see top of file). Creates the file with its header if absent.
// The row is validated first (ValidateDatasetRow; failed rows: inputs only) and a DatasetError is
// thrown instead of writing a bad row. If the file exists, its header is kept: the row is written
// in the file's column order (columns the row lacks are left empty, extras not in the header are
// an error). Thread- and process-safe on one machine.
void AppendDatasetRow(const std::string& csv_path, const DatasetRow& row);

// Writes a whole dataset atomically (temporary file + rename), e.g. after a merge of shards.
// Its header is DatasetColumns(rows).
void WriteDatasetCsv(const std::string& csv_path, const std::vector<DatasetRow>& rows);
// The columns WriteDatasetCsv writes for `rows`: required, optional, then every extra column of
// any row in name order. What a sidecar's `columns` (and `column_units`) should list.
std::vector<std::string> DatasetColumns(const std::vector<DatasetRow>& rows);

// P, mu and θ_σ (radians) of a tension-positive stress given by its 6 components (Voigt order),
// θ_σ by the eigenvalue route (docs/reference/envelopes.md §2.1), clamped to [-π/6, π/6].
struct StressInvariants {
  double pressure = kNotAvailable;
  double mu = kNotAvailable;
  double lode_angle = kNotAvailable;  // radians, θ_σ
};
StressInvariants InvariantsOfStress(const std::array<double, 6>& stress);

}  // namespace lode::calibration
