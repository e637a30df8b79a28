// Dataset CSV + sidecar I/O and validation (format described in dataset.hpp).
#include "lode/calibration/dataset.hpp"
#include "lode/calibration/run_record_row.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <sys/utsname.h>
#include <unistd.h>

#include <Eigen/Dense>
#include <algorithm>
#include <atomic>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <sstream>
#include <thread>

#include "lode/constitutive/file_io.hpp"
#include "lode/constitutive/version.hpp"

namespace lode::calibration {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr const char* kStressSuffix[6] = {"xx", "yy", "zz", "yz", "xz", "xy"};

// ---------------------------------------------------------------------------------------------
// Column table: one entry per scalar column, with accessors into DatasetRow.
enum class Kind { kString, kReal, kInteger };
enum class Need { kRequired, kOptional };

struct Column {
  std::string name;
  Kind kind;
  Need need;
  bool input;  // must hold a value in failed rows too
  std::function<std::string*(DatasetRow&)> str;
  std::function<double*(DatasetRow&)> real;
  std::function<std::int64_t*(DatasetRow&)> integer;
};

const std::vector<Column>& Columns() {
  static const std::vector<Column> kColumns = [] {
    std::vector<Column> c;
    auto s = [&](const char* name, Need need, bool input, std::string DatasetRow::*m) {
      c.push_back({name, Kind::kString, need, input, [m](DatasetRow& r) { return &(r.*m); },
                   nullptr, nullptr});
    };
    auto d = [&](const char* name, Need need, bool input, double DatasetRow::*m) {
      c.push_back({name, Kind::kReal, need, input, nullptr, [m](DatasetRow& r) { return &(r.*m); },
                   nullptr});
    };
    auto n = [&](const char* name, Need need, bool input, std::int64_t DatasetRow::*m) {
      c.push_back({name, Kind::kInteger, need, input, nullptr, nullptr,
                   [m](DatasetRow& r) { return &(r.*m); }});
    };
    const Need req = Need::kRequired;
    const Need opt = Need::kOptional;
    s("flow", req, true, &DatasetRow::flow);
    d("mu_s", req, true, &DatasetRow::mu_s);
    d("inertial_number_target", req, true, &DatasetRow::inertial_number_target);
    d("strain_rate", req, true, &DatasetRow::strain_rate);
    d("target_pressure", req, true, &DatasetRow::target_pressure);
    d("lode_angle_rate_deg", req, true, &DatasetRow::lode_angle_rate_deg);
    d("mu", req, false, &DatasetRow::mu);
    d("mu_stderr", req, false, &DatasetRow::mu_stderr);
    d("pressure", req, false, &DatasetRow::pressure);
    d("pressure_stderr", req, false, &DatasetRow::pressure_stderr);
    d("inertial_number", req, false, &DatasetRow::inertial_number);
    d("inertial_number_gamma", opt, false, &DatasetRow::inertial_number_gamma);
    d("lode_angle_stress_deg", req, false, &DatasetRow::lode_angle_stress_deg);
    d("lode_angle_stress_stderr_deg", req, false, &DatasetRow::lode_angle_stress_stderr_deg);
    d("misalignment_deg", req, false, &DatasetRow::misalignment_deg);
    d("volume_fraction", req, false, &DatasetRow::volume_fraction);
    d("coordination", req, false, &DatasetRow::coordination);
    for (int k = 0; k < 6; ++k) {
      c.push_back({std::string("stress_") + kStressSuffix[k], Kind::kReal, req, false, nullptr,
                   [k](DatasetRow& r) { return &r.stress[k]; }, nullptr});
    }
    for (int k = 0; k < 6; ++k) {
      c.push_back({std::string("stress_") + kStressSuffix[k] + "_stderr", Kind::kReal, req, false,
                   nullptr, [k](DatasetRow& r) { return &r.stress_stderr[k]; }, nullptr});
    }
    n("particles", req, false, &DatasetRow::particles);
    n("steps", req, false, &DatasetRow::steps);
    d("strain_window", req, false, &DatasetRow::strain_window);
    d("wall_seconds", req, false, &DatasetRow::wall_seconds);
    d("particle_steps_per_second", req, false, &DatasetRow::particle_steps_per_second);
    n("seed", req, true, &DatasetRow::seed);
    s("fidelity", req, true, &DatasetRow::fidelity);
    s("status", opt, true, &DatasetRow::status);
    s("error", opt, false, &DatasetRow::error);
    s("point_id", opt, false, &DatasetRow::point_id);
    return c;
  }();
  return kColumns;
}

// Shortest "%.*g" text (6 to 17 digits) that reads back as the same double.
std::string ShortestRoundTrip(double value) {
  char buf[64];
  for (int precision = 6; precision <= 17; ++precision) {
    std::snprintf(buf, sizeof buf, "%.*g", precision, value);
    if (std::strtod(buf, nullptr) == value) break;
  }
  return buf;
}

const Column* FindColumn(std::string_view name) {
  for (const auto& c : Columns()) {
    if (c.name == name) return &c;
  }
  return nullptr;
}

std::string FormatDouble(double v) {
  if (std::isnan(v)) return "";
  char buf[64];
  auto res = std::to_chars(buf, buf + sizeof(buf), v);
  return std::string(buf, res.ptr);
}

std::string QuoteCsv(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string out = "\"";
  for (char ch : s) {
    if (ch == '"') out += '"';
    out += ch;
  }
  return out + "\"";
}

std::string Trim(std::string_view v) {
  size_t b = 0, e = v.size();
  while (b < e && (v[b] == ' ' || v[b] == '\t')) ++b;
  while (e > b && (v[e - 1] == ' ' || v[e - 1] == '\t')) --e;
  return std::string(v.substr(b, e - b));
}

// One CSV field with the position where it starts (for messages).
struct Field {
  std::string text;
  int line = 0;
  int column = 0;
};
struct Record {
  std::vector<Field> fields;
  int line = 0;
};

// RFC 4180 reader: quoted fields may hold commas, "" and line breaks. '\r' before '\n' dropped.
std::vector<Record> SplitCsv(std::string_view text, const std::string& file) {
  std::vector<Record> records;
  size_t i = 0;
  int line = 1;
  size_t line_start = 0;
  while (i < text.size()) {
    Record rec;
    rec.line = line;
    // Skip completely blank lines.
    if (text[i] == '\n' || (text[i] == '\r' && i + 1 < text.size() && text[i + 1] == '\n')) {
      i += text[i] == '\r' ? 2 : 1;
      ++line;
      line_start = i;
      continue;
    }
    bool end_of_record = false;
    while (!end_of_record) {
      Field f;
      f.line = line;
      f.column = static_cast<int>(i - line_start) + 1;
      if (i < text.size() && text[i] == '"') {
        ++i;
        bool closed = false;
        while (i < text.size()) {
          char ch = text[i];
          if (ch == '"') {
            if (i + 1 < text.size() && text[i + 1] == '"') {
              f.text += '"';
              i += 2;
              continue;
            }
            ++i;
            closed = true;
            break;
          }
          if (ch == '\n') {
            ++line;
            line_start = i + 1;
          }
          f.text += ch;
          ++i;
        }
        if (!closed) {
          throw DatasetError(file, f.line, f.column, "", "unterminated quoted field");
        }
        if (i < text.size() && text[i] != ',' && text[i] != '\n' && text[i] != '\r') {
          throw DatasetError(file, line, static_cast<int>(i - line_start) + 1, "",
                             "unexpected character after closing quote");
        }
      } else {
        while (i < text.size() && text[i] != ',' && text[i] != '\n' && text[i] != '\r') {
          f.text += text[i];
          ++i;
        }
      }
      rec.fields.push_back(std::move(f));
      if (i >= text.size()) {
        end_of_record = true;
      } else if (text[i] == ',') {
        ++i;
      } else {
        if (text[i] == '\r') ++i;
        if (i < text.size() && text[i] == '\n') ++i;
        ++line;
        line_start = i;
        end_of_record = true;
      }
    }
    records.push_back(std::move(rec));
  }
  return records;
}

bool ParseReal(const std::string& raw, double* out) {
  std::string t = Trim(raw);
  if (t.empty()) return false;
  const char* b = t.data();
  const char* e = t.data() + t.size();
  if (*b == '+') ++b;
  auto res = std::from_chars(b, e, *out);
  return res.ec == std::errc() && res.ptr == e;
}

bool ParseInteger(const std::string& raw, std::int64_t* out) {
  std::string t = Trim(raw);
  if (t.empty()) return false;
  const char* b = t.data();
  const char* e = t.data() + t.size();
  auto res = std::from_chars(b, e, *out);
  if (res.ec == std::errc() && res.ptr == e) return true;
  // Accept integral values written in floating form (e.g. 1e6), exactly representable.
  double v = 0;
  if (!ParseReal(t, &v) || !std::isfinite(v) || v != std::floor(v) || std::fabs(v) > 9.0e15) {
    return false;
  }
  *out = static_cast<std::int64_t>(v);
  return true;
}

// Flow names of dataset rows: the kinds "simple-shear" and "lode" (run records) and the labels
// of failed rows ("txc", "pure-shear", "txe", "lode(-15)").
bool IsFlowName(const std::string& flow) {
  if (flow == kSimpleShearFlow || flow == "lode" || flow == "txc" || flow == "pure-shear" ||
      flow == "txe") {
    return true;
  }
  if (flow.size() > 6 && flow.compare(0, 5, "lode(") == 0 && flow.back() == ')') {
    double theta = 0.0;
    return io::ParseNumber(std::string_view(flow).substr(5, flow.size() - 6), &theta) &&
           std::fabs(theta) <= 30.0;
  }
  return false;
}

std::string Shorten(const std::string& s) {
  return s.size() > 40 ? s.substr(0, 37) + "..." : s;
}

int LineColumnOfOffset(std::string_view text, size_t offset, int* column) {
  int line = 1;
  size_t line_start = 0;
  for (size_t i = 0; i < offset && i < text.size(); ++i) {
    if (text[i] == '\n') {
      ++line;
      line_start = i + 1;
    }
  }
  *column = static_cast<int>(offset - line_start) + 1;
  return line;
}

// The whole file (bounded, regular files only: lode::io::ReadFile); *exists = false when it is
// missing. Any other problem is a DatasetError naming the file.
std::string ReadWholeFile(const std::string& path, bool* exists, std::string_view what) {
  std::string text;
  try {
    const bool found = io::ReadFileIfExists(path, io::kMaxDatasetBytes, &text, what);
    if (exists) *exists = found;
  } catch (const io::FileError& e) {
    throw DatasetError(path, 0, 0, "", e.Message());
  }
  return text;
}

// Writes `content` to `path` atomically (lode::io::WriteFileAtomic); failures are DatasetErrors.
void AtomicWrite(const std::string& path, const std::string& content) {
  try {
    io::WriteFileAtomic(path, content);
  } catch (const io::FileError& e) {
    throw DatasetError(path, 0, 0, "", e.Message());
  }
}

// Exclusive advisory lock on "<path>.lock" for the lifetime of the object.
class FileLock {
 public:
  explicit FileLock(const std::string& path) : lock_(Open(path)) {}

 private:
  static io::FileLock Open(const std::string& path) {
    try {
      return io::FileLock(path + ".lock");
    } catch (const io::FileError& e) {
      throw DatasetError(path, 0, 0, "", e.what());
    }
  }
  io::FileLock lock_;
};

std::string ColumnValueText(const Column& c, DatasetRow& row) {
  switch (c.kind) {
    case Kind::kString:
      return QuoteCsv(*c.str(row));
    case Kind::kReal:
      return FormatDouble(*c.real(row));
    case Kind::kInteger:
      return std::to_string(*c.integer(row));
  }
  return {};
}

std::string FormatRowInOrder(const DatasetRow& input, const std::vector<std::string>& header) {
  DatasetRow row = input;
  std::string out;
  for (size_t k = 0; k < header.size(); ++k) {
    if (k) out += ',';
    if (const Column* c = FindColumn(header[k])) {
      out += ColumnValueText(*c, row);
    } else {
      auto it = row.extra.find(header[k]);
      if (it != row.extra.end()) out += QuoteCsv(it->second);
    }
  }
  out += '\n';
  return out;
}

std::vector<std::string> DefaultHeader(const std::vector<std::string>& extra_columns) {
  std::vector<std::string> h;
  for (const auto& c : Columns()) h.push_back(c.name);
  for (const auto& e : extra_columns) h.push_back(e);
  return h;
}

std::string JoinHeader(const std::vector<std::string>& h) {
  std::string out;
  for (size_t k = 0; k < h.size(); ++k) {
    if (k) out += ',';
    out += QuoteCsv(h[k]);
  }
  return out + "\n";
}

bool Fail(std::string* column_name, std::string* error, const std::string& col,
          const std::string& message) {
  if (column_name) *column_name = col;
  if (error) *error = message;
  return false;
}

std::string Num(double v) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.9g", v);
  return buf;
}

}  // namespace

// ---------------------------------------------------------------------------------------------

const std::vector<std::string>& DatasetRequiredColumns() {
  static const std::vector<std::string> kNames = [] {
    std::vector<std::string> v;
    for (const auto& c : Columns()) {
      if (c.need == Need::kRequired) v.push_back(c.name);
    }
    return v;
  }();
  return kNames;
}

const std::vector<std::string>& DatasetOptionalColumns() {
  static const std::vector<std::string> kNames = [] {
    std::vector<std::string> v;
    for (const auto& c : Columns()) {
      if (c.need == Need::kOptional) v.push_back(c.name);
    }
    return v;
  }();
  return kNames;
}

DatasetError::DatasetError(std::string file, int line, int column, std::string column_name,
                           const std::string& message)
    : std::runtime_error([&] {
        std::string w = file;
        if (line > 0) {
          w += ":" + std::to_string(line);
          if (column > 0) w += ":" + std::to_string(column);
        }
        w += ": ";
        if (!column_name.empty()) w += "column '" + column_name + "': ";
        return w + message;
      }()),
      file_(std::move(file)),
      line_(line),
      column_(column),
      column_name_(std::move(column_name)),
      message_(message) {}

bool DatasetLoadOptions::IsValid(std::string* error) const {
  if (std::isnan(stress_relative_tolerance) || std::isnan(lode_angle_tolerance_deg)) {
    if (error) *error = "tolerances must not be NaN";
    return false;
  }
  return true;
}

std::string SidecarPath(const std::string& csv_path) {
  // DATA.csv -> DATA.json (the dataset's stem); a name without ".csv" gets ".json" appended.
  const std::string ext = ".csv";
  if (csv_path.size() > ext.size() &&
      csv_path.compare(csv_path.size() - ext.size(), ext.size(), ext) == 0) {
    return csv_path.substr(0, csv_path.size() - ext.size()) + ".json";
  }
  return csv_path + ".json";
}

StressInvariants InvariantsOfStress(const std::array<double, 6>& t) {
  StressInvariants out;
  Eigen::Matrix3d stress;
  stress << t[kXX], t[kXY], t[kXZ], t[kXY], t[kYY], t[kYZ], t[kXZ], t[kYZ], t[kZZ];
  out.pressure = -stress.trace() / 3.0;
  Eigen::Matrix3d s = stress + out.pressure * Eigen::Matrix3d::Identity();
  const double j2 = 0.5 * (s.array() * s.array()).sum();
  out.mu = std::sqrt(j2) / out.pressure;
  // Eigenvalue route (docs/reference/envelopes.md §2.1): θ = atan2(−√3 s2, s1 − s3), clamped.
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(s, Eigen::EigenvaluesOnly);
  const Eigen::Vector3d ev = es.eigenvalues();  // ascending
  const double s1 = ev(2), s2 = ev(1), s3 = ev(0);
  if (j2 <= 1e-30 * out.pressure * out.pressure) {
    out.lode_angle = 0.0;
  } else {
    out.lode_angle = std::clamp(std::atan2(-std::sqrt(3.0) * s2, s1 - s3), -kPi / 6, kPi / 6);
  }
  return out;
}

bool ValidateDatasetRow(const DatasetRow& row, const DatasetLoadOptions& options,
                        std::string* column_name, std::string* error) {
  auto finite = [&](const char* col, double v) {
    if (std::isnan(v)) return Fail(column_name, error, col, "value is NaN or missing");
    if (!std::isfinite(v)) return Fail(column_name, error, col, "value is infinite");
    return true;
  };
  auto positive = [&](const char* col, double v, const char* what) {
    if (!finite(col, v)) return false;
    if (!(v > 0))
      return Fail(column_name, error, col, std::string(what) + " must be > 0, got " + Num(v));
    return true;
  };
  auto nonneg = [&](const char* col, double v, const char* what) {
    if (!finite(col, v)) return false;
    if (v < 0)
      return Fail(column_name, error, col, std::string(what) + " must be >= 0, got " + Num(v));
    return true;
  };
  auto angle = [&](const char* col, double v) {
    if (!finite(col, v)) return false;
    if (std::fabs(v) > 30.0 + 1e-6) {
      return Fail(column_name, error, col,
                  "Lode angle must lie in [-30, 30] deg (docs/conventions.md §2), got " + Num(v));
    }
    return true;
  };

  if (row.status != "ok" && row.status != "failed") {
    return Fail(column_name, error, "status",
                "must be 'ok' or 'failed', got '" + io::Excerpt(row.status) + "'");
  }
  if (row.flow.empty()) return Fail(column_name, error, "flow", "flow name is empty");
  if (!IsFlowName(row.flow)) {
    return Fail(column_name, error, "flow",
                "unknown flow '" + io::Excerpt(row.flow) +
                    "' (simple-shear, lode, txc, pure-shear, txe or lode(THETA_D))");
  }
  if (!nonneg("mu_s", row.mu_s, "interparticle friction mu_s")) return false;
  if (!positive("inertial_number_target", row.inertial_number_target, "target inertial number"))
    return false;
  if (!positive("strain_rate", row.strain_rate, "strain rate")) return false;
  if (!positive("target_pressure", row.target_pressure, "target pressure")) return false;
  if (!angle("lode_angle_rate_deg", row.lode_angle_rate_deg)) return false;
  if (row.IsSimpleShear() && std::fabs(row.lode_angle_rate_deg) > 1e-9) {
    return Fail(column_name, error, "lode_angle_rate_deg",
                "simple shear has theta_D = 0 by definition, got " + Num(row.lode_angle_rate_deg));
  }
  if (row.IsFailed()) return true;

  if (!nonneg("mu", row.mu, "stress ratio mu")) return false;
  if (!nonneg("mu_stderr", row.mu_stderr, "standard error")) return false;
  if (!positive("pressure", row.pressure, "pressure")) return false;
  if (!nonneg("pressure_stderr", row.pressure_stderr, "standard error")) return false;
  if (!positive("inertial_number", row.inertial_number, "inertial number")) return false;
  if (row.IsSimpleShear() || !std::isnan(row.inertial_number_gamma)) {
    if (!positive("inertial_number_gamma", row.inertial_number_gamma, "inertial number I_gamma"))
      return false;
  }
  if (!angle("lode_angle_stress_deg", row.lode_angle_stress_deg)) return false;
  if (!nonneg("lode_angle_stress_stderr_deg", row.lode_angle_stress_stderr_deg, "standard error"))
    return false;
  if (!finite("misalignment_deg", row.misalignment_deg)) return false;
  if (!finite("volume_fraction", row.volume_fraction)) return false;
  if (!(row.volume_fraction > 0 && row.volume_fraction < 1)) {
    return Fail(column_name, error, "volume_fraction",
                "volume fraction must lie in (0, 1), got " + Num(row.volume_fraction));
  }
  if (!nonneg("coordination", row.coordination, "coordination number")) return false;
  for (int k = 0; k < 6; ++k) {
    const std::string c = std::string("stress_") + kStressSuffix[k];
    if (!finite(c.c_str(), row.stress[k])) return false;
    if (!nonneg((c + "_stderr").c_str(), row.stress_stderr[k], "standard error")) return false;
  }
  if (row.particles <= 0) {
    return Fail(column_name, error, "particles",
                "particle count must be > 0, got " + std::to_string(row.particles));
  }
  if (row.steps < 0) {
    return Fail(column_name, error, "steps",
                "step count must be >= 0, got " + std::to_string(row.steps));
  }
  if (!positive("strain_window", row.strain_window, "strain window")) return false;
  if (!nonneg("wall_seconds", row.wall_seconds, "wall time")) return false;
  if (!nonneg("particle_steps_per_second", row.particle_steps_per_second, "throughput"))
    return false;

  // Consistency of the tensor with the scalars: catches compression-positive or mirrored
  // tensors (docs/conventions.md §2: "getting this sign wrong mirrors every Lode angle").
  const StressInvariants inv = InvariantsOfStress(row.stress);
  const double rtol = options.stress_relative_tolerance;
  if (rtol >= 0) {
    if (!(std::fabs(inv.pressure - row.pressure) <= rtol * std::fabs(row.pressure))) {
      return Fail(column_name, error, "stress_xx",
                  "-tr(stress)/3 = " + Num(inv.pressure) +
                      " disagrees with pressure = " + Num(row.pressure) +
                      " (Cauchy stress, tension positive, docs/conventions.md §2)");
    }
    if (!(std::fabs(inv.mu - row.mu) <= rtol * std::max(std::fabs(row.mu), 1e-12) + 1e-12)) {
      return Fail(column_name, error, "mu",
                  "mu = " + Num(row.mu) + " disagrees with sqrt(J2)/P = " + Num(inv.mu) +
                      " of the stress columns");
    }
  }
  const double atol = options.lode_angle_tolerance_deg;
  // θ_σ is meaningless for an isotropic stress; skip the check when μ is tiny.
  if (atol >= 0 && inv.mu > 1e-6) {
    const double theta_deg = inv.lode_angle * 180.0 / kPi;
    if (!(std::fabs(theta_deg - row.lode_angle_stress_deg) <= atol)) {
      return Fail(column_name, error, "lode_angle_stress_deg",
                  "lode_angle_stress_deg = " + Num(row.lode_angle_stress_deg) +
                      " disagrees with the Lode angle of the stress columns, " + Num(theta_deg) +
                      " deg (tension-positive stress, TXC = -30 deg, docs/conventions.md §2)");
    }
  }
  return true;
}

Dataset ParseDatasetCsv(std::string_view text, const std::string& file,
                        const DatasetLoadOptions& options) {
  std::string opt_error;
  if (!options.IsValid(&opt_error)) throw DatasetError(file, 0, 0, "", opt_error);
  Dataset ds;
  ds.path = file;
  auto records = SplitCsv(text, file);
  if (records.empty()) throw DatasetError(file, 1, 0, "", "empty file: no header row");
  const Record& head = records.front();
  std::set<std::string> seen;
  for (const auto& f : head.fields) {
    std::string name = Trim(f.text);
    if (name.empty()) throw DatasetError(file, f.line, f.column, "", "empty column name in header");
    for (char ch : name) {
      if (static_cast<unsigned char>(ch) < 0x20 || ch == 0x7f) {
        throw DatasetError(
            file, f.line, f.column, "",
            "column name '" + io::Excerpt(name) + "' contains a control character (" +
                (ch == '\0' ? std::string("NUL") : "code " + std::to_string(ch)) + ")");
      }
    }
    if (!seen.insert(name).second) {
      throw DatasetError(file, f.line, f.column, name, "duplicate column in header");
    }
    ds.header.push_back(name);
  }
  for (const auto& req : DatasetRequiredColumns()) {
    if (!seen.count(req)) {
      throw DatasetError(file, head.line, 0, req,
                         "required column missing from the header (schema version " +
                             std::to_string(kDatasetSchemaVersion) + ")");
    }
  }
  std::vector<const Column*> cols;
  int status_index = -1;
  for (size_t k = 0; k < ds.header.size(); ++k) {
    cols.push_back(FindColumn(ds.header[k]));
    if (ds.header[k] == "status") status_index = static_cast<int>(k);
  }

  for (size_t r = 1; r < records.size(); ++r) {
    const Record& rec = records[r];
    if (rec.fields.size() != ds.header.size()) {
      const Field& last = rec.fields.back();
      throw DatasetError(file, rec.line, last.column, "",
                         "row has " + std::to_string(rec.fields.size()) + " fields, header has " +
                             std::to_string(ds.header.size()));
    }
    DatasetRow row;
    row.source_line = rec.line;
    if (status_index >= 0) {
      std::string st = Trim(rec.fields[status_index].text);
      row.status = st.empty() ? "ok" : st;
    }
    const bool failed = row.IsFailed();
    for (size_t k = 0; k < ds.header.size(); ++k) {
      const Field& f = rec.fields[k];
      const Column* c = cols[k];
      auto err = [&](const std::string& msg) {
        return DatasetError(file, f.line, f.column, ds.header[k],
                            "(field " + std::to_string(k + 1) + ") " + msg);
      };
      if (!c) {
        // Datasets written before the sidecar carried the conventions had them in a column:
        // dropped here (they are the sidecar's), so a rewrite leaves it out.
        if (ds.header[k] != "conventions") row.extra[ds.header[k]] = f.text;
        continue;
      }
      const std::string t = Trim(f.text);
      const bool may_be_empty = c->need == Need::kOptional || (failed && !c->input);
      if (c->kind == Kind::kString) {
        *c->str(row) = c->name == "status" ? row.status : (c->name == "error" ? f.text : t);
        continue;
      }
      if (t.empty()) {
        if (may_be_empty) continue;  // stays NaN / 0
        throw err("missing value");
      }
      if (c->kind == Kind::kReal) {
        double v = 0;
        std::string why;
        if (!io::ParseNumber(t, &v, &why)) throw err("'" + Shorten(t) + "' " + why);
        if (std::isnan(v)) throw err("NaN is not allowed");
        if (!std::isfinite(v)) throw err("infinite value is not allowed");
        *c->real(row) = v;
      } else {
        std::int64_t v = 0;
        if (!ParseInteger(t, &v)) throw err("'" + Shorten(t) + "' is not an integer");
        *c->integer(row) = v;
      }
    }
    std::string bad_column, message;
    if (!ValidateDatasetRow(row, options, &bad_column, &message)) {
      int column = 0;
      for (size_t k = 0; k < ds.header.size(); ++k) {
        if (ds.header[k] == bad_column) column = rec.fields[k].column;
      }
      throw DatasetError(file, rec.line, column, bad_column, message);
    }
    (failed ? ds.failed : ds.rows).push_back(std::move(row));
  }
  return ds;
}

Dataset LoadDataset(const std::string& csv_path, const DatasetLoadOptions& options) {
  bool exists = false;
  std::string text = ReadWholeFile(csv_path, &exists, "dataset file");
  if (!exists) throw DatasetError(csv_path, 0, 0, "", "cannot open dataset file");
  std::optional<DatasetSidecar> sidecar;
  const std::string sc = SidecarPath(csv_path);
  const std::string legacy = csv_path + ".json";  // DATA.csv.json, written before 2026-12-16
  struct stat st {};
  if (::stat(sc.c_str(), &st) == 0) {
    sidecar = ReadDatasetSidecar(sc);
  } else if (legacy != sc && ::stat(legacy.c_str(), &st) == 0) {
    sidecar = ReadDatasetSidecar(legacy);
  } else if (options.require_sidecar) {
    throw DatasetError(sc, 0, 0, "",
                       "metadata sidecar missing (a dataset needs one, docs/conventions.md §6)");
  }
  Dataset ds = ParseDatasetCsv(text, csv_path, options);
  ds.sidecar = std::move(sidecar);
  return ds;
}

DatasetSidecar ReadDatasetSidecar(const std::string& path) {
  bool exists = false;
  const std::string text = ReadWholeFile(path, &exists, "sidecar file");
  if (!exists) throw DatasetError(path, 0, 0, "", "cannot open sidecar file");
  return ParseDatasetSidecar(text, path);
}

DatasetSidecar ParseDatasetSidecar(std::string_view text, const std::string& path) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    int col = 0;
    const int line = LineColumnOfOffset(text, e.byte > 0 ? e.byte - 1 : 0, &col);
    throw DatasetError(path, line, col, "", "invalid JSON: " + io::WithoutLibraryTag(e.what()));
  } catch (const nlohmann::json::exception& e) {  // e.g. a number too large for a double
    throw DatasetError(path, 0, 0, "", "invalid JSON: " + io::WithoutLibraryTag(e.what()));
  }
  // Position of a key in the text, for messages about its value.
  auto where = [&](const std::string& key, int* col) {
    size_t off = text.find("\"" + key + "\"");
    if (off == std::string::npos) {
      *col = 0;
      return 0;
    }
    return LineColumnOfOffset(text, off, col);
  };
  auto fail = [&](const std::string& key, const std::string& msg) {
    int col = 0;
    int line = where(key, &col);
    return DatasetError(path, line, col, key, msg);
  };
  if (!j.is_object()) throw DatasetError(path, 1, 1, "", "sidecar must be a JSON object");
  DatasetSidecar s;
  auto get_string = [&](const char* key, bool required, std::string* out) {
    if (!j.contains(key)) {
      if (required) throw DatasetError(path, 0, 0, key, "required key missing from sidecar");
      return;
    }
    if (!j[key].is_string()) throw fail(key, "must be a string");
    *out = j[key].get<std::string>();
  };
  get_string("schema", true, &s.schema);
  if (s.schema != kDatasetSchemaName) {
    throw fail("schema", "expected \"" + std::string(kDatasetSchemaName) + "\", got \"" +
                             io::Excerpt(s.schema) + "\"");
  }
  if (!j.contains("schema_version")) {
    throw DatasetError(path, 0, 0, "schema_version", "required key missing from sidecar");
  }
  if (!j["schema_version"].is_number_integer()) throw fail("schema_version", "must be an integer");
  s.schema_version = j["schema_version"].get<int>();
  if (s.schema_version != kDatasetSchemaVersion) {
    throw fail("schema_version", "unsupported dataset schema version " +
                                     std::to_string(s.schema_version) + " (this lode reads " +
                                     std::to_string(kDatasetSchemaVersion) + ")");
  }
  get_string("conventions", true, &s.conventions);
  get_string("angle_unit", false, &s.angle_unit);
  if (s.angle_unit != "deg") throw fail("angle_unit", "dataset angles must be in degrees");
  get_string("code_version", true, &s.code_version);
  get_string("command", true, &s.command);
  get_string("fidelity", false, &s.fidelity);
  get_string("created_utc", false, &s.created_utc);
  get_string("dataset", false, &s.dataset_file);
  if (j.contains("machine")) {
    const auto& m = j["machine"];
    if (!m.is_object()) throw fail("machine", "must be an object");
    if (m.contains("hostname") && m["hostname"].is_string()) s.machine_hostname = m["hostname"];
    if (m.contains("cpu") && m["cpu"].is_string()) s.machine_cpu = m["cpu"];
    if (m.contains("cores") && m["cores"].is_number_integer()) s.machine_cores = m["cores"];
    if (m.contains("os") && m["os"].is_string()) s.machine_os = m["os"];
  }
  s.fidelity_knobs_json = j.contains("fidelity_knobs") ? j["fidelity_knobs"].dump() : "{}";
  s.config_json = j.contains("config") && !j["config"].is_null() ? j["config"].dump() : "";
  if (j.contains("columns")) {
    if (!j["columns"].is_array()) throw fail("columns", "must be an array of strings");
    for (const auto& c : j["columns"]) {
      if (!c.is_string()) throw fail("columns", "must be an array of strings");
      s.columns.push_back(c.get<std::string>());
    }
  }
  return s;
}

void WriteDatasetSidecar(const std::string& path, const DatasetSidecar& s) {
  auto parse_obj = [&](const std::string& txt, const char* key) {
    if (txt.empty()) return nlohmann::ordered_json();
    try {
      return nlohmann::ordered_json::parse(txt);
    } catch (const std::exception& e) {
      throw DatasetError(path, 0, 0, key, std::string("not valid JSON text: ") + e.what());
    }
  };
  // Provenance first (what the file is, the command that made it, by which code, when, at
  // which fidelity), then the details; the long column list last.
  nlohmann::ordered_json j;
  j["schema"] = s.schema;
  j["schema_version"] = s.schema_version;
  if (!s.dataset_file.empty()) j["dataset"] = s.dataset_file;
  j["command"] = s.command;
  j["code_version"] = s.code_version.empty() ? std::string(lode::Version()) : s.code_version;
  j["created_utc"] = s.created_utc;
  j["fidelity"] = s.fidelity;
  j["conventions"] = s.conventions.empty() ? std::string(lode::Conventions()) : s.conventions;
  j["angle_unit"] = s.angle_unit;
  j["machine"] = {{"hostname", s.machine_hostname},
                  {"cpu", s.machine_cpu},
                  {"cores", s.machine_cores},
                  {"os", s.machine_os}};
  j["fidelity_knobs"] = s.fidelity_knobs_json.empty()
                            ? nlohmann::ordered_json::object()
                            : parse_obj(s.fidelity_knobs_json, "fidelity_knobs");
  j["config"] = parse_obj(s.config_json, "config");
  const std::vector<std::string> columns = s.columns.empty() ? DefaultHeader({}) : s.columns;
  j["columns"] = columns;
  // Every column with its unit (angles: degrees in *_deg columns, radians otherwise).
  nlohmann::ordered_json units = nlohmann::ordered_json::object();
  for (const auto& c : columns) units[c] = DatasetColumnUnit(c);
  j["column_units"] = units;
  AtomicWrite(path, j.dump(2) + "\n");
}

void DatasetSidecar::FillMachineInfo() {
  struct utsname u {};
  if (::uname(&u) == 0) {
    machine_hostname = u.nodename;
    machine_os = std::string(u.sysname) + " " + u.release + " " + u.machine;
  }
  std::ifstream cpu("/proc/cpuinfo");
  std::string line;
  while (std::getline(cpu, line)) {
    if (line.rfind("model name", 0) == 0) {
      auto colon = line.find(':');
      if (colon != std::string::npos) machine_cpu = Trim(line.substr(colon + 1));
      break;
    }
  }
  machine_cores = static_cast<int>(std::thread::hardware_concurrency());
  if (conventions.empty()) conventions = std::string(lode::Conventions());
  if (code_version.empty()) code_version = std::string(lode::Version());
  if (created_utc.empty()) {
    std::time_t now = std::time(nullptr);
    std::tm tm{};
    gmtime_r(&now, &tm);
    char buf[32];
    std::strftime(buf, sizeof(buf), "%Y-%m-%dT%H:%M:%SZ", &tm);
    created_utc = buf;
  }
}

std::string FormatDatasetHeader(const std::vector<std::string>& extra_columns) {
  return JoinHeader(DefaultHeader(extra_columns));
}

std::string FormatDatasetRow(const DatasetRow& row, const std::vector<std::string>& extra_columns) {
  return FormatRowInOrder(row, DefaultHeader(extra_columns));
}

void AppendDatasetRow(const std::string& csv_path, const DatasetRow& row) {
  std::string column, message;
  if (!ValidateDatasetRow(row, DatasetLoadOptions{}, &column, &message)) {
    throw DatasetError(csv_path, 0, 0, column, "refusing to append an invalid row: " + message);
  }
  FileLock lock(csv_path);
  bool exists = false;
  std::string content = ReadWholeFile(csv_path, &exists, "dataset file");
  std::vector<std::string> header;
  if (exists && !content.empty()) {
    // Keep the file's own header (column order, extras).
    const size_t nl = content.find('\n');
    auto records = SplitCsv(
        std::string_view(content).substr(0, nl == std::string::npos ? content.size() : nl + 1),
        csv_path);
    if (records.empty()) throw DatasetError(csv_path, 1, 0, "", "existing dataset has no header");
    for (const auto& f : records.front().fields) header.push_back(Trim(f.text));
    for (const auto& req : DatasetRequiredColumns()) {
      if (std::find(header.begin(), header.end(), req) == header.end()) {
        throw DatasetError(csv_path, 1, 0, req, "existing dataset header lacks a required column");
      }
    }
    for (const auto& e : row.extra) {
      if (std::find(header.begin(), header.end(), e.first) == header.end()) {
        throw DatasetError(csv_path, 1, 0, e.first,
                           "row has an extra column the existing header does not have");
      }
    }
    if (content.back() != '\n') content += '\n';
  } else {
    std::vector<std::string> extras;
    for (const auto& e : row.extra) extras.push_back(e.first);
    header = DefaultHeader(extras);
    content = JoinHeader(header);
  }
  content += FormatRowInOrder(row, header);
  AtomicWrite(csv_path, content);
}

std::vector<std::string> DatasetColumns(const std::vector<DatasetRow>& rows) {
  std::set<std::string> extras_set;
  for (const auto& r : rows) {
    for (const auto& e : r.extra) extras_set.insert(e.first);
  }
  return DefaultHeader(std::vector<std::string>(extras_set.begin(), extras_set.end()));
}

void WriteDatasetCsv(const std::string& csv_path, const std::vector<DatasetRow>& rows) {
  const auto header = DatasetColumns(rows);
  std::string content = JoinHeader(header);
  for (const auto& r : rows) {
    std::string column, message;
    if (!ValidateDatasetRow(r, DatasetLoadOptions{}, &column, &message)) {
      throw DatasetError(csv_path, 0, 0, column, "refusing to write an invalid row: " + message);
    }
    content += FormatRowInOrder(r, header);
  }
  AtomicWrite(csv_path, content);
}

}  // namespace lode::calibration

namespace lode::calibration {

DatasetRow DatasetRowFromRunRecord(std::string_view record_json, const std::string& source) {
  return DatasetRowFromRunRecord(record_json, source, RunRecordRowOptions{});
}

DatasetRow DatasetRowFromRunRecord(std::string_view record_json, const std::string& source,
                                   const RunRecordRowOptions& options) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(record_json);
  } catch (const nlohmann::json::parse_error& e) {
    int col = 0;
    const int line = LineColumnOfOffset(record_json, e.byte > 0 ? e.byte - 1 : 0, &col);
    throw DatasetError(source, line, col, "", "invalid JSON: " + io::WithoutLibraryTag(e.what()));
  }
  if (!j.is_object()) throw DatasetError(source, 0, 0, "", "run record must be a JSON object");
  DatasetRow row;
  auto tensor = [&](const char* key, std::array<double, 6>* out, bool errors) {
    if (!j.contains(key)) throw DatasetError(source, 0, 0, key, "required key missing");
    const auto& v = j[key];
    std::vector<double> flat;
    try {
      if (v.is_array() && v.size() == 3 && v[0].is_array()) {
        for (const auto& r : v) {
          for (const auto& x : r) flat.push_back(x.is_null() ? kNotAvailable : x.get<double>());
        }
      } else if (v.is_array()) {
        for (const auto& x : v) flat.push_back(x.is_null() ? kNotAvailable : x.get<double>());
      }
    } catch (const std::exception&) {
      throw DatasetError(source, 0, 0, key, "must hold numbers");
    }
    if (flat.size() == 9) {
      auto a = [&](int r, int c) { return flat[3 * r + c]; };
      auto pair = [&](int r, int c) {
        return errors ? std::max(a(r, c), a(c, r)) : 0.5 * (a(r, c) + a(c, r));
      };
      *out = {a(0, 0), a(1, 1), a(2, 2), pair(1, 2), pair(0, 2), pair(0, 1)};
    } else if (flat.size() == 6) {
      std::copy(flat.begin(), flat.end(), out->begin());
    } else {
      throw DatasetError(source, 0, 0, key, "must be 9 numbers, a 3x3 array or 6 numbers");
    }
  };
  for (const auto& c : Columns()) {
    if (c.name.rfind("stress_", 0) == 0) continue;
    if (!j.contains(c.name)) {
      if (c.need == Need::kRequired) {
        throw DatasetError(source, 0, 0, c.name, "required key missing from run record");
      }
      continue;
    }
    const auto& v = j[c.name];
    if (c.name == "strain_window" && v.is_array()) {
      if (v.size() != 2 || !v[0].is_number() || !v[1].is_number()) {
        throw DatasetError(source, 0, 0, c.name, "must be a number or [start, end]");
      }
      row.strain_window = v[1].get<double>() - v[0].get<double>();
      continue;
    }
    try {
      switch (c.kind) {
        case Kind::kString:
          *c.str(row) = v.is_string() ? v.get<std::string>() : v.dump();
          break;
        case Kind::kReal:
          *c.real(row) = v.is_null() ? kNotAvailable : v.get<double>();
          break;
        case Kind::kInteger:
          *c.integer(row) = v.get<std::int64_t>();
          break;
      }
    } catch (const std::exception&) {
      throw DatasetError(source, 0, 0, c.name, "has the wrong type: " + Shorten(v.dump()));
    }
  }
  tensor("stress", &row.stress, false);
  tensor("stress_stderr", &row.stress_stderr, true);
  if (options.keep_other_keys) {
    auto skipped = [&](const std::string& key) {
      return key == "stress" || key == "stress_stderr" || FindColumn(key) != nullptr ||
             std::find(options.skip_keys.begin(), options.skip_keys.end(), key) !=
                 options.skip_keys.end();
    };
    auto text = [](const nlohmann::json& v) -> std::optional<std::string> {
      if (v.is_string()) return v.get<std::string>();
      if (v.is_boolean()) return std::string(v.get<bool>() ? "true" : "false");
      if (v.is_number_float()) return ShortestRoundTrip(v.get<double>());
      if (v.is_number()) return v.dump();
      return std::nullopt;
    };
    for (const auto& [k, v] : j.items()) {
      if (skipped(k)) continue;
      if (auto t = text(v)) {
        row.extra[k] = *t;
      } else if (v.is_object()) {
        for (const auto& [k2, v2] : v.items()) {
          if (auto t2 = text(v2)) row.extra[k + "_" + k2] = *t2;
        }
      }
    }
  }
  return row;
}

}  // namespace lode::calibration
