// LAMMPS bridge, import: the log of an exported deck as a dataset row (lammps.hpp).
#include <Eigen/Dense>
#include "lode/sweep/lammps.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>

#include "lode/constitutive/file_io.hpp"
#include "lode/constitutive/version.hpp"
#include "lode/sweep/cost.hpp"

namespace lode::sweep {

namespace {

constexpr double kPi = 3.14159265358979323846;

std::map<std::string, std::string> ParseKeyValues(const std::string& line) {
  std::map<std::string, std::string> kv;
  std::istringstream in(line);
  std::string tok;
  in >> tok;  // the tag
  while (in >> tok) {
    const auto eq = tok.find('=');
    if (eq != std::string::npos) kv[tok.substr(0, eq)] = tok.substr(eq + 1);
  }
  return kv;
}

// docs/conventions.md §2 principal deviatoric rates (x, y, z) of a flow of type theta and magnitude
// eps_S.
std::array<double, 3> PrincipalRates(double theta_deg, double eps) {
  const double t = theta_deg * kPi / 180.0;
  const double c = 2.0 / std::sqrt(3.0) * eps;
  return {c * std::cos(t - kPi / 6), -c * std::sin(t), -c * std::cos(t + kPi / 6)};
}

}  // namespace

calibration::DatasetRow ImportLammpsLog(const std::string& log_path) {
  std::istringstream in(lode::io::ReadFile(log_path, lode::io::kMaxLammpsBytes, "LAMMPS log"));
  std::map<std::string, std::string> input;
  int input_line = 0;
  struct Block {
    std::map<std::string, double> v;
    int line = 0;
  };
  std::vector<Block> blocks;
  double wall = 0.0;
  bool ended = false;
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    // LAMMPS echoes each print command before running it; only lines starting with the tag
    // are output.
    if (line.rfind("LODE_INPUT ", 0) == 0) {
      if (input_line > 0) {
        throw std::runtime_error(log_path + ":" + std::to_string(line_no) +
                                 ": a second LODE_INPUT line (the first is on line " +
                                 std::to_string(input_line) +
                                 "): one log must hold one run of one exported deck");
      }
      input = ParseKeyValues(line);
      input_line = line_no;
    } else if (line.rfind("LODE_BLOCK ", 0) == 0) {
      Block b;
      b.line = line_no;
      for (const auto& [k, v] : ParseKeyValues(line)) {
        std::string why;
        if (!lode::io::ParseNumber(v, &b.v[k], &why)) {
          throw std::runtime_error(log_path + ":" + std::to_string(line_no) + ": '" +
                                   lode::io::Excerpt(k + "=" + v) + "' " + why);
        }
      }
      blocks.push_back(b);
    } else if (line.rfind("LODE_END", 0) == 0) {
      ended = true;
    } else if (line.rfind("Total wall time:", 0) == 0) {
      int h = 0, m = 0, s = 0;
      if (std::sscanf(line.c_str(), "Total wall time: %d:%d:%d", &h, &m, &s) == 3) {
        wall = 3600.0 * h + 60.0 * m + s;
      }
    }
  }
  if (input.empty()) {
    throw std::runtime_error(log_path +
                             ": no LODE_INPUT line (not a log of a `lode lammps export` deck)");
  }
  if (blocks.size() < 2) {
    throw std::runtime_error(log_path + ": " + std::to_string(blocks.size()) +
                             " LODE_BLOCK lines; need at least 2 (did the run finish?)");
  }
  if (!ended) throw std::runtime_error(log_path + ": no LODE_END line: the run did not finish");
  auto in_num = [&](const char* key) {
    auto it = input.find(key);
    if (it == input.end()) throw std::runtime_error(log_path + ": LODE_INPUT lacks " + key);
    double v = 0.0;
    std::string why;
    if (!lode::io::ParseNumber(it->second, &v, &why) || !std::isfinite(v)) {
      throw std::runtime_error(log_path + ":" + std::to_string(input_line) + ": LODE_INPUT " + key +
                               " = '" + lode::io::Excerpt(it->second) + "' " +
                               (why.empty() ? "is not finite" : why));
    }
    return v;
  };
  const std::array<const char*, 6> names = {"pxx", "pyy", "pzz", "pyz", "pxz", "pxy"};  // Voigt
  for (const auto& b : blocks) {
    for (const char* n : names) {
      if (!b.v.count(n) || !std::isfinite(b.v.at(n))) {
        throw std::runtime_error(log_path + ":" + std::to_string(b.line) +
                                 ": block lacks a finite " + n);
      }
    }
  }
  const double nb = static_cast<double>(blocks.size());
  auto mean_stderr = [&](auto value_of) {
    double m = 0.0;
    for (const auto& b : blocks) m += value_of(b);
    m /= nb;
    double var = 0.0;
    for (const auto& b : blocks) var += (value_of(b) - m) * (value_of(b) - m);
    return std::pair<double, double>{m, std::sqrt(var / (nb - 1.0) / nb)};
  };
  calibration::DatasetRow row;
  const bool ss = input["flow"] == "simple-shear";
  row.flow = input["flow"];
  row.mu_s = in_num("mu_s");
  row.inertial_number_target = in_num("inertial_number_target");
  row.strain_rate = in_num("strain_rate");
  row.target_pressure = in_num("target_pressure");
  row.lode_angle_rate_deg = in_num("theta_deg");
  const double seed = in_num("seed");
  if (!(seed >= 0.0 && seed <= 9.0e15 && seed == std::floor(seed))) {
    throw std::runtime_error(log_path + ":" + std::to_string(input_line) +
                             ": LODE_INPUT seed must be a non-negative integer");
  }
  row.seed = static_cast<std::int64_t>(seed);
  row.fidelity = "lammps:" + input["fidelity"];
  row.point_id = input["point_id"];
  // T = -p (LAMMPS pressure tensor is compression positive).
  for (int k = 0; k < 6; ++k) {
    const auto [m, e] = mean_stderr([&](const Block& b) { return -b.v.at(names[k]); });
    row.stress[k] = m;
    row.stress_stderr[k] = e;
  }
  const auto inv = calibration::InvariantsOfStress(row.stress);
  row.pressure = inv.pressure;
  row.mu = inv.mu;
  row.lode_angle_stress_deg = inv.lode_angle * 180.0 / kPi;
  auto block_stress = [&](const Block& b) {
    std::array<double, 6> s{};
    for (int k = 0; k < 6; ++k) s[k] = -b.v.at(names[k]);
    return s;
  };
  row.pressure_stderr = mean_stderr([&](const Block& b) {
                          return calibration::InvariantsOfStress(block_stress(b)).pressure;
                        }).second;
  row.mu_stderr = mean_stderr([&](const Block& b) {
                    return calibration::InvariantsOfStress(block_stress(b)).mu;
                  }).second;
  row.lode_angle_stress_stderr_deg =
      mean_stderr([&](const Block& b) {
        return calibration::InvariantsOfStress(block_stress(b)).lode_angle * 180.0 / kPi;
      }).second;
  // docs/conventions.md §2: I = eps_S <d> sqrt(rho/P), rho = <d> = 1; simple shear also
  // gamma_dot-based.
  row.inertial_number = row.strain_rate / std::sqrt(row.pressure);
  if (ss) row.inertial_number_gamma = 2.0 * row.inertial_number;

  // Misalignment: the largest angle between corresponding principal axes (sorted by
  // eigenvalue) of the stress and of D, over the axes where D's eigenvalue is not degenerate.
  Eigen::Matrix3d t;
  t << row.stress[0], row.stress[5], row.stress[4], row.stress[5], row.stress[1], row.stress[3],
      row.stress[4], row.stress[3], row.stress[2];
  Eigen::Matrix3d dmat = Eigen::Matrix3d::Zero();
  if (ss) {
    dmat(0, 1) = dmat(1, 0) = row.strain_rate;  // v_x = gamma_dot y: D_xy = gamma_dot/2 = eps_S
  } else {
    const auto r = PrincipalRates(row.lode_angle_rate_deg, row.strain_rate);
    dmat.diagonal() << r[0], r[1], r[2];
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(t), ed(dmat);
  double mis = 0.0;
  const double scale = ed.eigenvalues().cwiseAbs().maxCoeff();
  for (int i = 0; i < 3; ++i) {
    bool degenerate = false;
    for (int j = 0; j < 3; ++j) {
      if (j != i && std::fabs(ed.eigenvalues()[i] - ed.eigenvalues()[j]) < 1e-6 * scale)
        degenerate = true;
    }
    if (degenerate) continue;
    const double c =
        std::min(1.0, std::fabs(es.eigenvectors().col(i).dot(ed.eigenvectors().col(i))));
    mis = std::max(mis, std::acos(c) * 180.0 / kPi);
  }
  row.misalignment_deg = mis;
  row.volume_fraction =
      mean_stderr([](const Block& b) { return b.v.count("phi") ? b.v.at("phi") : 0.0; }).first;
  row.coordination = mean_stderr([](const Block& b) {
                       return b.v.count("coordination") ? b.v.at("coordination") : 0.0;
                     }).first;
  // Counts of the last block: a non-negative whole number that fits an int64 (a missing
  // natoms is 0; a missing step is refused).
  auto last_count = [&](const char* key, bool required) -> std::int64_t {
    const Block& b = blocks.back();
    const auto it = b.v.find(key);
    if (it == b.v.end()) {
      if (!required) return 0;
      throw std::runtime_error(log_path + ":" + std::to_string(b.line) + ": block lacks " + key);
    }
    const double v = it->second;
    if (!(v >= 0.0 && v <= 9.0e15 && v == std::floor(v))) {
      throw std::runtime_error(log_path + ":" + std::to_string(b.line) + ": block " + key +
                               " must be a non-negative whole number");
    }
    return static_cast<std::int64_t>(v);
  };
  row.particles = last_count("natoms", false);
  row.steps = last_count("step", true);
  const double block_steps = in_num("block_steps");
  row.strain_window = row.strain_rate * in_num("dt") * block_steps * nb;
  row.wall_seconds = wall;
  row.particle_steps_per_second =
      wall > 0 ? static_cast<double>(row.particles) * static_cast<double>(row.steps) / wall : 0.0;
  row.extra["lammps_pressure_control"] = input["pressure_control"];
  row.extra["lammps_log"] = log_path;
  std::string column, error;
  if (!calibration::ValidateDatasetRow(row, {}, &column, &error)) {
    throw std::runtime_error(log_path + ": imported row is invalid: " + column + ": " + error);
  }
  return row;
}

}  // namespace lode::sweep
