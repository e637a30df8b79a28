// Time series of a run: rows of binned stress samples, checkpoint state and CSV text
// (see time_series.hpp).
#include "lode/dem/time_series.hpp"

#include "lode/constitutive/invariants.hpp"
#include "lode/constitutive/version.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <numbers>
#include <sstream>
#include <stdexcept>

namespace lode::dem {
namespace {

namespace lc = lode::constitutive;
constexpr int kRowDoubles = 15;  // step, strain, time, T (9), p_kin, Z, φ

Eigen::Matrix3d Sym(const Eigen::Matrix3d& t) {
  return 0.5 * (t + t.transpose());
}

void Append(std::vector<double>& out, const SeriesRow& r) {
  out.push_back(static_cast<double>(r.step));
  out.push_back(r.strain);
  out.push_back(r.time);
  for (int k = 0; k < 9; ++k) out.push_back(r.stress.data()[k]);
  out.push_back(r.kinetic_pressure);
  out.push_back(r.coordination);
  out.push_back(r.volume_fraction);
}

SeriesRow Read(const double* v) {
  SeriesRow r;
  r.step = static_cast<std::int64_t>(v[0]);
  r.strain = v[1];
  r.time = v[2];
  for (int k = 0; k < 9; ++k) r.stress.data()[k] = v[3 + k];
  r.kinetic_pressure = v[12];
  r.coordination = v[13];
  r.volume_fraction = v[14];
  return r;
}

}  // namespace

int SeriesStride(double samples_per_strain) {
  if (!(samples_per_strain > kSeriesRowsPerStrain)) return 1;
  const double s = std::floor(samples_per_strain / kSeriesRowsPerStrain);
  return s > 1e9 ? 1000000000 : static_cast<int>(s);
}

double SeriesRow::Pressure() const {
  return lc::Pressure(Sym(stress));
}
double SeriesRow::Mu() const {
  const Eigen::Matrix3d s = Sym(stress);
  const double p = lc::Pressure(s);
  return p != 0.0 ? lc::ShearMagnitude(s) / p : 0.0;
}
double SeriesRow::LodeAngle() const {
  return lc::LodeAngleEigen(Sym(stress));
}

TimeSeries::TimeSeries(int stride) : stride_(stride) {
  if (stride < 1) throw std::invalid_argument("TimeSeries: stride must be >= 1");
}

void TimeSeries::Add(std::int64_t step, double strain, double time, const Eigen::Matrix3d& stress,
                     double kinetic_pressure, double coordination, double volume_fraction) {
  open_.step = step;
  open_.strain += strain;
  open_.time += time;
  open_.stress += stress;
  open_.kinetic_pressure += kinetic_pressure;
  open_.coordination += coordination;
  open_.volume_fraction += volume_fraction;
  if (++open_count_ < stride_) return;
  SeriesRow r = open_;
  if (stride_ > 1) {
    const double n = static_cast<double>(stride_);
    r.strain /= n;
    r.time /= n;
    r.stress /= n;
    r.kinetic_pressure /= n;
    r.coordination /= n;
    r.volume_fraction /= n;
  }
  rows_.push_back(r);
  open_ = SeriesRow{};
  open_count_ = 0;
}

std::size_t TimeSeries::FirstRowAtOrAfter(double strain) const {
  const auto it = std::lower_bound(rows_.begin(), rows_.end(), strain,
                                   [](const SeriesRow& r, double s) { return r.strain < s; });
  return static_cast<std::size_t>(it - rows_.begin());
}

std::vector<double> TimeSeries::Mu() const {
  std::vector<double> v;
  v.reserve(rows_.size());
  for (const auto& r : rows_) v.push_back(r.Mu());
  return v;
}

std::vector<double> TimeSeries::LodeAngle() const {
  std::vector<double> v;
  v.reserve(rows_.size());
  for (const auto& r : rows_) v.push_back(r.LodeAngle());
  return v;
}

std::vector<double> TimeSeries::GetState() const {
  std::vector<double> s;
  s.reserve(3 + kRowDoubles * (rows_.size() + 1));
  s.push_back(static_cast<double>(stride_));
  s.push_back(static_cast<double>(open_count_));
  s.push_back(static_cast<double>(rows_.size()));
  for (const auto& r : rows_) Append(s, r);
  Append(s, open_);
  return s;
}

void TimeSeries::SetState(const std::vector<double>& s) {
  if (s.size() < 3) throw std::runtime_error("time series state is truncated");
  const auto rows = static_cast<std::size_t>(s[2]);
  if (s.size() != 3 + kRowDoubles * (rows + 1) || !(s[0] >= 1.0)) {
    throw std::runtime_error("time series state is inconsistent");
  }
  stride_ = static_cast<int>(s[0]);
  open_count_ = static_cast<int>(s[1]);
  rows_.clear();
  for (std::size_t k = 0; k < rows; ++k) rows_.push_back(Read(&s[3 + kRowDoubles * k]));
  open_ = Read(&s[3 + kRowDoubles * rows]);
}

std::string TimeSeriesCsv(const TimeSeries& series, const std::string& command) {
  std::ostringstream os;
  os << "# lode dem run time series, format 1; version " << lode::Version()
     << "; command: " << command << "; conventions: " << lode::Conventions() << ". One row per "
     << series.Stride()
     << " stress sample(s) (their mean); strain eps_S, time in tau, theta_sigma in degrees, "
        "mu = sqrt(J2(dev sigma))/P of the row's mean stress; s_ij = symmetric part of the "
        "mean Cauchy stress, tension positive, flow frame; units k = m = a = 1\n";
  os << "step,strain,time,mu,pressure,theta_sigma_deg,volume_fraction,coordination,"
        "kinetic_pressure,s_xx,s_yy,s_zz,s_xy,s_xz,s_yz\n";
  os << std::setprecision(10);
  for (const auto& r : series.Rows()) {
    const Eigen::Matrix3d s = Sym(r.stress);
    os << r.step << ',' << r.strain << ',' << r.time << ',' << r.Mu() << ',' << r.Pressure() << ','
       << r.LodeAngle() * 180.0 / std::numbers::pi << ',' << r.volume_fraction << ','
       << r.coordination << ',' << r.kinetic_pressure << ',' << s(0, 0) << ',' << s(1, 1) << ','
       << s(2, 2) << ',' << s(0, 1) << ',' << s(0, 2) << ',' << s(1, 2) << '\n';
  }
  return os.str();
}

}  // namespace lode::dem
