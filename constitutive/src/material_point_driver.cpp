// Material-point driver with mixed rate/stress control (material_point_driver.hpp).
#include "lode/constitutive/material_point_driver.hpp"

#include <nlohmann/json.hpp>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "linking_kernel.hpp"
#include "lode/constitutive/file_io.hpp"
#include "lode/constitutive/version.hpp"

namespace lode::constitutive {
namespace {

using linking::Mat6;
using linking::Vec6;

// (row, column) of component k = 0..5 (11, 22, 33, 12, 13, 23), the Mandel order.
constexpr int kI[kDriveComponents] = {0, 1, 2, 0, 0, 1};
constexpr int kJ[kDriveComponents] = {0, 1, 2, 1, 2, 2};
const char* const kStressColumn[kDriveComponents] = {"T11", "T22", "T33", "T12", "T13", "T23"};
const char* const kStrainColumn[kDriveComponents] = {"de11", "de22", "de33",
                                                     "de12", "de13", "de23"};
const char* const kL[9] = {"L11", "L12", "L13", "L21", "L22", "L23", "L31", "L32", "L33"};

std::string Trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \t\r");
  return s.substr(b, e - b + 1);
}

std::vector<std::string> SplitCsv(const std::string& line) {
  return io::SplitList(line);
}

double ParseNumber(const std::string& text, const std::string& where) {
  double v = 0.0;
  std::string why;
  if (!io::ParseNumber(text, &v, &why))
    throw std::runtime_error(where + ": '" + io::Excerpt(text) + "' " + why);
  if (!std::isfinite(v)) throw std::runtime_error(where + ": value must be finite");
  return v;
}

// Rate columns that carry component k (L_ij and L_ji, or de_ij).
std::vector<std::string> RateColumnsOf(int k) {
  const int i = kI[k], j = kJ[k];
  std::vector<std::string> c = {kL[3 * i + j], kStrainColumn[k]};
  if (i != j) c.emplace_back(kL[3 * j + i]);
  return c;
}

// Condition number of the tangent restricted to deviatoric rates and stresses (the
// volumetric direction is governed by K, or absent when P is held, and would make the 6x6
// matrix singular by construction). For mu(I) it is about mu / (I dmu/dI): it grows without
// bound as I -> 0, the rate-independent (ill-posed) limit of docs/reference/envelopes.md §7.2.
double DeviatoricCondition(const Mat6& c) {
  Eigen::Matrix<double, 6, 5> q;
  const double a = 1.0 / std::sqrt(2.0), b = 1.0 / std::sqrt(6.0);
  q.setZero();
  q(0, 0) = a;
  q(1, 0) = -a;
  q(0, 1) = b;
  q(1, 1) = b;
  q(2, 1) = -2.0 * b;
  q(3, 2) = 1.0;
  q(4, 3) = 1.0;
  q(5, 4) = 1.0;
  const Eigen::Matrix<double, 5, 5> cd = q.transpose() * c * q;
  const Eigen::JacobiSVD<Eigen::Matrix<double, 5, 5>> svd(cd);
  const auto& s = svd.singularValues();
  if (!(s(0) > 0.0)) return std::numeric_limits<double>::quiet_NaN();
  if (!(s(4) > 0.0)) return std::numeric_limits<double>::infinity();
  return s(0) / s(4);
}

std::string Num(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

struct StepSolution {
  linking::PointUpdate update;
  Mat3 rate = Mat3::Zero();  // sym D used
  int iterations = 0;
  std::string error;  // mixed-control failure ("" if none)
};

// One step: a plain update, or Newton on the stress-controlled components.
StepSolution SolveStep(const linking::LinkedModel& model, const DriveSegment& seg, double p,
                       double bulk, const Mat3& previous_rate, const DriveOptions& o) {
  StepSolution s;
  Mat3 d = 0.5 * (seg.rate + seg.rate.transpose());
  std::vector<int> free;
  for (int k = 0; k < kDriveComponents; ++k) {
    if (!seg.stress_controlled[k]) continue;
    free.push_back(k);
    d(kI[k], kJ[k]) = d(kJ[k], kI[k]) = previous_rate(kI[k], kJ[k]);
  }
  s.update = model.Update(d, seg.dt, bulk, p, true);
  s.rate = d;
  if (free.empty()) return s;
  const int m = static_cast<int>(free.size());
  const Vec6 target = linking::ToMandel(seg.stress);
  double scale = p;
  for (int k : free) scale = std::max(scale, std::abs(seg.stress(kI[k], kJ[k])));
  auto residual = [&](const linking::PointUpdate& u) {
    const Vec6 t = linking::ToMandel(u.stress);
    Eigen::VectorXd r(m);
    for (int a = 0; a < m; ++a) r(a) = t(free[a]) - target(free[a]);
    return r;
  };
  auto with = [&](Mat3 base, const Eigen::VectorXd& x) {
    for (int a = 0; a < m; ++a) {
      const int k = free[a];
      const double v = kI[k] == kJ[k] ? x(a) : x(a) / linking::kSqrt2;  // Mandel -> tensor
      base(kI[k], kJ[k]) = base(kJ[k], kI[k]) = v;
    }
    return base;
  };
  auto unknowns = [&](const Mat3& dd) {
    const Vec6 v = linking::ToMandel(dd);
    Eigen::VectorXd x(m);
    for (int a = 0; a < m; ++a) x(a) = v(free[a]);
    return x;
  };
  for (;;) {
    if (s.update.status == linking::PointStatus::kFailed) {
      s.error = "mixed control: the law failed at a trial rate (" + s.update.error + ")";
      return s;
    }
    const Eigen::VectorXd r = residual(s.update);
    const double norm = r.cwiseAbs().maxCoeff();
    if (norm <= o.stress_tolerance * scale) return s;
    if (s.iterations >= o.max_iterations) {
      s.error = "mixed control: no convergence in " + std::to_string(o.max_iterations) +
                " Newton iterations (residual " + Num(norm / scale) + " of the stress scale)";
      return s;
    }
    Eigen::MatrixXd jac(m, m);
    for (int a = 0; a < m; ++a)
      for (int b = 0; b < m; ++b) jac(a, b) = s.update.tangent(free[a], free[b]);
    const Eigen::FullPivLU<Eigen::MatrixXd> lu(jac);
    if (!lu.isInvertible()) {
      s.error = "mixed control: the tangent restricted to the imposed stresses is singular (" +
                std::string(linking::ToString(s.update.status)) + ")";
      return s;
    }
    const Eigen::VectorXd dx = lu.solve(r);
    const Eigen::VectorXd x = unknowns(s.rate);
    double step = 1.0;
    bool accepted = false;
    for (int halvings = 0; halvings < 40; ++halvings, step *= 0.5) {
      const Mat3 trial = with(s.rate, x - step * dx);
      linking::PointUpdate u = model.Update(trial, seg.dt, bulk, p, true);
      if (u.status != linking::PointStatus::kFailed && residual(u).cwiseAbs().maxCoeff() < norm) {
        s.update = std::move(u);
        s.rate = trial;
        accepted = true;
        break;
      }
    }
    ++s.iterations;
    if (!accepted) {
      s.error = "mixed control: no Newton step reduces the residual (" + Num(norm / scale) +
                " of the stress scale)";
      return s;
    }
  }
}

}  // namespace

bool DriveSegment::Mixed() const {
  return std::any_of(stress_controlled.begin(), stress_controlled.end(), [](bool b) { return b; });
}

bool DriveOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& e) {
    if (error) *error = e;
    return false;
  };
  if (!(pressure > 0.0) || !std::isfinite(pressure)) return fail("pressure must be > 0");
  if (!(bulk_modulus >= 0.0) || !std::isfinite(bulk_modulus)) {
    return fail("bulk modulus must be >= 0");
  }
  if (!(stress_tolerance > 0.0)) return fail("stress tolerance must be > 0");
  if (max_iterations < 1) return fail("max iterations must be >= 1");
  return true;
}

// PATH.csv: '#' comment lines, a header, then rows. Columns: dt (required); the velocity
// gradient L11 ... L33 or the tensor strain increment de11 ... de23 (absent or empty: 0);
// imposed stresses T11 T22 T33 T12 T13 T23 (empty: that component's rate is imposed);
// optional steps (repeat count) and P (prescribed pressure).
std::vector<DriveSegment> ReadDrivePath(const std::string& path) {
  std::istringstream in(io::ReadFile(path, io::kMaxConfigBytes, "path file"));
  std::vector<std::string> header;
  std::map<std::string, int> column;
  std::vector<DriveSegment> rows;
  std::string line;
  int line_no = 0;
  bool strain_form = false;
  while (std::getline(in, line)) {
    ++line_no;
    const std::string t = Trim(line);
    if (t.empty() || t[0] == '#') continue;
    const std::vector<std::string> f = SplitCsv(t);
    const std::string where_line = path + ":" + std::to_string(line_no);
    if (header.empty()) {
      header = f;
      bool any_l = false, any_e = false, any_t = false;
      for (std::size_t c = 0; c < f.size(); ++c) {
        const std::string& name = f[c];
        const bool is_e = std::find(std::begin(kStrainColumn), std::end(kStrainColumn), name) !=
                          std::end(kStrainColumn);
        const bool is_l = std::find(std::begin(kL), std::end(kL), name) != std::end(kL);
        const bool is_t = std::find(std::begin(kStressColumn), std::end(kStressColumn), name) !=
                          std::end(kStressColumn);
        if (!(name == "dt" || name == "steps" || name == "P" || is_e || is_l || is_t)) {
          throw std::runtime_error(where_line + ": unknown column '" + io::Excerpt(name) +
                                   "' (see docs/linking.md, PATH.csv format)");
        }
        if (column.count(name))
          throw std::runtime_error(where_line + ": duplicate column '" + io::Excerpt(name) + "'");
        column[name] = static_cast<int>(c);
        any_e = any_e || is_e;
        any_l = any_l || is_l;
        any_t = any_t || is_t;
      }
      if (!column.count("dt")) throw std::runtime_error(where_line + ": a 'dt' column is required");
      if (any_l && any_e) {
        throw std::runtime_error(where_line +
                                 ": use either velocity-gradient (L..) or strain-increment (de..) "
                                 "columns, not both");
      }
      if (!any_l && !any_e && !any_t) {
        throw std::runtime_error(where_line + ": no L11..L33, de11..de23 or T11..T23 column");
      }
      strain_form = any_e;
      continue;
    }
    if (f.size() != header.size()) {
      throw std::runtime_error(where_line + ": " + std::to_string(f.size()) +
                               " fields, header has " + std::to_string(header.size()));
    }
    DriveSegment row;
    row.line = line_no;
    auto given = [&](const std::string& name) {
      return column.count(name) > 0 && !f[column.at(name)].empty();
    };
    auto value = [&](const std::string& name) {
      const int c = column.at(name);
      return ParseNumber(f[c],
                         where_line + ", column " + std::to_string(c + 1) + " (" + name + ")");
    };
    if (!given("dt")) throw std::runtime_error(where_line + ": dt is empty");
    row.dt = value("dt");
    if (!(row.dt > 0.0)) throw std::runtime_error(where_line + ": dt must be > 0");
    if (given("steps")) {
      const double s = value("steps");
      if (s < 1.0 || s != std::floor(s) || s > 1e9) {
        throw std::runtime_error(where_line + ": steps must be an integer >= 1");
      }
      row.steps = static_cast<long>(s);
    }
    if (given("P")) {
      row.has_pressure = true;
      row.pressure = value("P");
    }
    for (int k = 0; k < kDriveComponents; ++k) {
      if (!given(kStressColumn[k])) continue;
      for (const std::string& rc : RateColumnsOf(k)) {
        if (given(rc)) {
          throw std::runtime_error(where_line + ": both " + rc + " and " + kStressColumn[k] +
                                   " are given; impose either the rate or the stress of a "
                                   "component (leave the other empty)");
        }
      }
      row.stress_controlled[k] = true;
      row.stress(kI[k], kJ[k]) = row.stress(kJ[k], kI[k]) = value(kStressColumn[k]);
    }
    if (strain_form) {
      Mat3 de = Mat3::Zero();
      for (int k = 0; k < kDriveComponents; ++k) {
        if (given(kStrainColumn[k])) de(kI[k], kJ[k]) = de(kJ[k], kI[k]) = value(kStrainColumn[k]);
      }
      row.rate = de / row.dt;
    } else {
      for (int k = 0; k < 9; ++k) {
        if (given(kL[k])) row.rate(k / 3, k % 3) = value(kL[k]);
      }
    }
    rows.push_back(row);
  }
  if (header.empty()) throw std::runtime_error(path + ": no header line");
  if (rows.empty()) throw std::runtime_error(path + ": no steps");
  return rows;
}

DriveSummary DriveMaterialPoint(const DriveOptions& o) {
  std::string invalid;
  if (!o.IsValid(&invalid)) throw std::invalid_argument(invalid);
  // Outputs probed before any work; both are written atomically at the end (file_io.hpp).
  io::ProbeOutput(o.out_csv);
  io::ProbeOutput(o.out_csv + ".json");
  const auto model = linking::LinkedModel::FromFile(o.model_path);
  const std::vector<DriveSegment> rows = ReadDrivePath(o.path_csv);

  std::ostringstream out;
  out << "step,row,t,dt,P,T11,T22,T33,T12,T13,T23,eps_S,theta_D_rad,I,mu,theta_sigma_rad,"
         "tangent_cond,status,flags,D11,D22,D33,D12,D13,D23,newton_iterations\n";

  DriveSummary sum;
  sum.model_description = model->Description();
  double t = 0.0, p = o.pressure;
  Mat3 previous_rate = Mat3::Zero();
  for (const DriveSegment& row : rows) {
    if (row.has_pressure) p = row.pressure;
    for (long k = 0; k < row.steps; ++k) {
      ++sum.steps;
      t += row.dt;
      const StepSolution s = SolveStep(*model, row, p, o.bulk_modulus, previous_rate, o);
      const linking::PointUpdate& u = s.update;
      if (row.Mixed()) {
        ++sum.mixed_steps;
        sum.max_newton_iterations = std::max(sum.max_newton_iterations, s.iterations);
      }
      std::string flags;
      auto flag = [&](const char* f) {
        if (!flags.empty()) flags += ';';
        flags += f;
      };
      double cond = std::numeric_limits<double>::quiet_NaN();
      const bool failed = u.status == linking::PointStatus::kFailed || !s.error.empty();
      if (failed) {
        ++sum.failed;
        flag("failed");
        const std::string why = s.error.empty() ? u.error : s.error;
        if (sum.first_error.empty()) {
          sum.first_error = "step " + std::to_string(sum.steps) + " (line " +
                            std::to_string(row.line) + "): " + why;
        }
        std::fprintf(stderr, "lode drive: step %ld (%s line %d): %s\n", sum.steps,
                     o.path_csv.c_str(), row.line, why.c_str());
      } else {
        p = u.pressure;
        previous_rate = s.rate;
        if (u.status == linking::PointStatus::kSeparated) {
          ++sum.separated;
          flag("separated");
        } else {
          cond = DeviatoricCondition(u.tangent);
          if (u.diagnostics.at_rest) {
            ++sum.rest;
            flag("rest");
          }
          if (u.diagnostics.at_corner) {
            ++sum.corner;
            flag("corner");
          }
          if (!(cond < o.ill_conditioned)) {
            ++sum.ill_conditioned;
            flag("ill_conditioned");
          }
        }
      }
      const auto& g = u.diagnostics;
      const Mat3& sigma = u.stress;
      const double values[] = {sigma(0, 0),       sigma(1, 1),    sigma(2, 2),  sigma(0, 1),
                               sigma(0, 2),       sigma(1, 2),    g.shear_rate, g.theta_d,
                               g.inertial_number, g.mu_delivered, g.theta_sigma};
      for (double v : values) sum.non_finite_values += std::isfinite(v) ? 0 : 1;
      out << sum.steps << ',' << row.line << ',' << Num(t) << ',' << Num(row.dt) << ',' << Num(p);
      for (double v : values) out << ',' << Num(v);
      const char* status = failed ? "failed" : linking::ToString(u.status);
      out << ',' << Num(cond) << ',' << status << ',' << flags;
      for (int c = 0; c < kDriveComponents; ++c) out << ',' << Num(s.rate(kI[c], kJ[c]));
      out << ',' << s.iterations << '\n';
    }
  }
  io::WriteFileAtomic(o.out_csv, out.str());

  nlohmann::json meta;
  meta["schema"] = "lode.drive";
  meta["schema_version"] = 1;
  meta["command"] = o.command;
  meta["code_version"] = std::string(lode::Version());
  meta["conventions"] = std::string(lode::Conventions());
  meta["model_file"] = o.model_path;
  meta["model"] = model->Description();
  meta["path_file"] = o.path_csv;
  meta["initial_pressure"] = o.pressure;
  meta["bulk_modulus"] = o.bulk_modulus;
  meta["ill_conditioned_threshold"] = o.ill_conditioned;
  meta["stress_tolerance"] = o.stress_tolerance;
  meta["columns"] = {
      {"T11..T23", "Cauchy stress at the end of the step, tension positive"},
      {"P", "pressure at the end of the step, -tr(T)/3 (<= 0: separated)"},
      {"eps_S", "sqrt(J2(dev D))"},
      {"theta_D_rad", "Lode angle of D, radians (0 when eps_S = 0)"},
      {"I", "inertial number eps_S d sqrt(rho/P)"},
      {"mu", "sqrt(J2(sigma))/P delivered (regularisation included)"},
      {"theta_sigma_rad", "Lode angle of the stress, radians"},
      {"tangent_cond", "condition number of dT/dD restricted to deviatoric tensors"},
      {"flags",
       "rest: eps_S < 10 eps_r; corner: Mohr-Coulomb corner; separated: P <= 0; "
       "ill_conditioned: tangent_cond above the threshold; failed"},
      {"D11..D23", "symmetric rate D of the step (solved for the stress-controlled components)"},
      {"newton_iterations", "Newton iterations of the mixed-control solve (0: rates imposed)"}};
  meta["summary"] = {{"steps", sum.steps},
                     {"rest", sum.rest},
                     {"corner", sum.corner},
                     {"separated", sum.separated},
                     {"ill_conditioned", sum.ill_conditioned},
                     {"failed", sum.failed},
                     {"non_finite_values", sum.non_finite_values},
                     {"mixed_steps", sum.mixed_steps},
                     {"max_newton_iterations", sum.max_newton_iterations}};
  io::WriteFileAtomic(o.out_csv + ".json", meta.dump(2) + '\n');
  return sum;
}

}  // namespace lode::constitutive
