// Synthetic datasets with an exactly known μ(I, θ) (see synthetic.hpp).
#include "lode/calibration/synthetic.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

namespace lode::calibration {

namespace {

constexpr double kPi = 3.14159265358979323846;

// SplitMix64: counter-based, so row k's numbers do not depend on how many rows came before.
std::uint64_t Mix(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}
double Uniform(std::uint64_t key) {  // (0, 1)
  return (static_cast<double>(Mix(key) >> 11) + 0.5) * (1.0 / 9007199254740992.0);
}
double Gaussian(std::uint64_t key) {  // Box–Muller
  const double u1 = Uniform(key * 2 + 1), u2 = Uniform(key * 2 + 2);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2 * kPi * u2);
}

}  // namespace

bool SyntheticDatasetOptions::IsValid(std::string* error) const {
  auto fail = [&](const char* m) {
    if (error) *error = m;
    return false;
  };
  if (inertial_numbers.empty()) return fail("inertial_numbers is empty");
  for (double i : inertial_numbers) {
    if (!(i > 0) || !std::isfinite(i)) return fail("inertial numbers must be finite and > 0");
  }
  for (double t : lode_angles_deg) {
    if (!(std::fabs(t) <= 30)) return fail("Lode angles must lie in [-30, 30] deg");
  }
  if (lode_angles_deg.empty() && !simple_shear) return fail("no flow types");
  if (!(pressure > 0)) return fail("pressure must be > 0");
  if (!(relative_mu_stderr > 0)) return fail("relative_mu_stderr must be > 0");
  if (!(mu_s >= 0)) return fail("mu_s must be >= 0");
  if (replicas < 1) return fail("replicas must be >= 1");
  if (!(lode_angle_stress_stderr_deg > 0)) return fail("lode_angle_stress_stderr_deg must be > 0");
  return true;
}

DatasetRow MakeSyntheticRow(double mu, double mu_stderr, double lode_angle_stress_deg,
                            double pressure, double inertial_number, double theta_rate_deg,
                            bool simple_shear, double mu_s, std::uint64_t orientation_seed) {
  DatasetRow r;
  r.flow = simple_shear ? std::string(kSimpleShearFlow) : "lode";
  r.mu_s = mu_s;
  r.inertial_number_target = inertial_number;
  r.target_pressure = pressure;
  // docs/conventions.md §2: I = ε̇_S <d> sqrt(ρ/P) with <d> = ρ = 1.
  r.strain_rate = inertial_number * std::sqrt(pressure);
  r.lode_angle_rate_deg = simple_shear ? 0.0 : theta_rate_deg;
  r.seed = static_cast<std::int64_t>(orientation_seed % 1000000007ull);
  r.fidelity = "synthetic";
  r.mu = mu;
  r.mu_stderr = mu_stderr;
  r.pressure = pressure;
  r.pressure_stderr = 0.002 * pressure;
  r.inertial_number = inertial_number;
  if (simple_shear) r.inertial_number_gamma = 2 * inertial_number;
  r.lode_angle_stress_deg = lode_angle_stress_deg;
  r.lode_angle_stress_stderr_deg = 0.2;
  r.misalignment_deg = simple_shear ? 0.0 : lode_angle_stress_deg - theta_rate_deg;
  r.volume_fraction = 0.6 - 0.3 * inertial_number;
  r.coordination = 4.0;
  // Principal deviator from (J2, θ) (docs/reference/envelopes.md §1), T = -P·1 + σ, rotated.
  const double th = lode_angle_stress_deg * kPi / 180.0;
  const double rj2 = mu * pressure;
  const double k = 2.0 / std::sqrt(3.0) * rj2;
  Eigen::Vector3d s(k * std::cos(th - kPi / 6), -k * std::sin(th), -k * std::cos(th + kPi / 6));
  Eigen::Quaterniond q(Gaussian(orientation_seed * 4 + 0), Gaussian(orientation_seed * 4 + 1),
                       Gaussian(orientation_seed * 4 + 2), Gaussian(orientation_seed * 4 + 3));
  q.normalize();
  const Eigen::Matrix3d rotation = q.toRotationMatrix();
  const Eigen::Matrix3d t =
      rotation * s.asDiagonal() * rotation.transpose() - pressure * Eigen::Matrix3d::Identity();
  r.stress = {t(0, 0), t(1, 1), t(2, 2), t(1, 2), t(0, 2), t(0, 1)};
  for (auto& e : r.stress_stderr) e = mu_stderr * pressure;
  r.particles = 1000;
  r.steps = 100000;
  r.strain_window = 1.0;
  r.wall_seconds = 0.0;
  r.particle_steps_per_second = 0.0;
  return r;
}

std::vector<DatasetRow> MakeSyntheticDataset(const SyntheticDatasetOptions& o,
                                             const SyntheticMu& mu_of) {
  std::string err;
  if (!o.IsValid(&err)) throw std::invalid_argument("SyntheticDatasetOptions: " + err);
  std::vector<DatasetRow> rows;
  std::uint64_t counter = 0;
  auto add = [&](double i, double theta_rate_deg, double theta_stress_deg, bool ss) {
    for (int rep = 0; rep < o.replicas; ++rep) {
      const std::uint64_t key = Mix(o.seed * 1000003ull + counter++);
      double ts_deg = theta_stress_deg;
      if (!ss && o.lode_angle_stress) {
        ts_deg = o.lode_angle_stress(i, theta_rate_deg * kPi / 180.0) * 180.0 / kPi;
        if (o.noise && std::fabs(theta_rate_deg) < 30.0 - 1e-9) {
          ts_deg += o.lode_angle_stress_stderr_deg * Gaussian(key ^ 0x27d4eb2full);
        }
        ts_deg = std::clamp(ts_deg, -30.0, 30.0);
      }
      const double mu_true = mu_of(i, ts_deg * kPi / 180.0, ss);
      const double se = o.relative_mu_stderr * mu_true;
      const double mu = o.noise ? mu_true + se * Gaussian(key ^ 0x5bd1e995ull) : mu_true;
      DatasetRow r =
          MakeSyntheticRow(mu, se, ts_deg, o.pressure, i, theta_rate_deg, ss, o.mu_s, key);
      r.lode_angle_stress_stderr_deg = o.lode_angle_stress_stderr_deg;
      r.seed = static_cast<std::int64_t>(o.seed) + rep;
      rows.push_back(std::move(r));
    }
  };
  for (double i : o.inertial_numbers) {
    for (double t : o.lode_angles_deg) add(i, t, t, false);
    if (o.simple_shear) add(i, 0.0, o.simple_shear_lode_angle_stress_deg, true);
  }
  return rows;
}

}  // namespace lode::calibration
