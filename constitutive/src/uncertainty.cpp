// Delta-method uncertainty of μ(I, θ) (uncertainty.hpp).
#include "lode/constitutive/uncertainty.hpp"

#include <algorithm>
#include <cmath>
#include <optional>
#include <stdexcept>

namespace lode::constitutive {

bool ParameterCovariance::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error) *error = m;
    return false;
  };
  const std::size_t n = parameters.size();
  if (matrix.size() != n * n) return fail("matrix: needs n x n entries for n parameters");
  for (double v : matrix) {
    if (!std::isfinite(v)) return fail("matrix: entries must be finite");
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (matrix[i * n + i] < 0.0) return fail("matrix: negative variance");
    for (std::size_t j = 0; j < i; ++j) {
      const double a = matrix[i * n + j], b = matrix[j * n + i];
      if (std::fabs(a - b) > 1e-12 * std::max({std::fabs(a), std::fabs(b), 1e-300})) {
        return fail("matrix: not symmetric");
      }
    }
  }
  return true;
}

namespace {

void RequireSeparable(const RheologyModel& m) {
  if (m.Form() != RateLawForm::kSeparable) {
    throw std::logic_error("parameter covariance: only the separable form has parameters");
  }
}

}  // namespace

std::vector<std::string> SeparableParameterNames(const RheologyModel& m) {
  RequireSeparable(m);
  const bool jop = m.GetRateLawKind() == RateLawKind::kJop;
  std::vector<std::string> laws{"mu_txc"};
  if (m.GetEnvelopeKind() == EnvelopeKind::kWw) laws.push_back("mu_txe");
  std::vector<std::string> out;
  for (const auto& l : laws) {
    if (jop) {
      out.insert(out.end(), {l + ".mu_1", l + ".mu_2", l + ".I_0"});
    } else {
      out.insert(out.end(), {l + ".mu_c", l + ".A", l + ".alpha"});
    }
  }
  return out;
}

std::vector<double> SeparableParameters(const RheologyModel& m) {
  RequireSeparable(m);
  std::vector<double> p;
  const bool ww = m.GetEnvelopeKind() == EnvelopeKind::kWw;
  if (m.GetRateLawKind() == RateLawKind::kJop) {
    p = {m.TxcJop().mu_1, m.TxcJop().mu_2, m.TxcJop().i_0};
    if (ww) p.insert(p.end(), {m.TxeJop().mu_1, m.TxeJop().mu_2, m.TxeJop().i_0});
  } else {
    p = {m.TxcLaw().mu_c, m.TxcLaw().a, m.TxcLaw().alpha};
    if (ww) p.insert(p.end(), {m.TxeLaw().mu_c, m.TxeLaw().a, m.TxeLaw().alpha});
  }
  return p;
}

RheologyModel WithSeparableParameters(const RheologyModel& m, const std::vector<double>& p) {
  RequireSeparable(m);
  const bool ww = m.GetEnvelopeKind() == EnvelopeKind::kWw;
  if (p.size() != (ww ? 6u : 3u)) throw std::invalid_argument("parameters: wrong count");
  if (m.GetRateLawKind() == RateLawKind::kJop) {
    const JopLaw c{p[0], p[1], p[2]};
    if (ww) return RheologyModel::SeparableWillamWarnkeJop(c, JopLaw{p[3], p[4], p[5]});
    return RheologyModel::SeparableJop(m.GetEnvelopeKind(), c);
  }
  const PowerLaw c{p[0], p[1], p[2]};
  if (ww) return RheologyModel::SeparableWillamWarnke(c, PowerLaw{p[3], p[4], p[5]});
  return RheologyModel::Separable(m.GetEnvelopeKind(), c);
}

double DeltaMethodStddev(const std::function<double(const std::vector<double>&)>& f,
                         const std::vector<double>& p0, const std::vector<double>& cov) {
  const std::size_t n = p0.size();
  if (cov.size() != n * n) {
    throw std::invalid_argument("delta method: the covariance needs n x n entries for n = " +
                                std::to_string(n) + " parameters");
  }
  std::vector<double> g(n, 0.0);
  std::optional<double> f0;
  for (std::size_t i = 0; i < n; ++i) {
    const double h = 1e-6 * std::max(std::fabs(p0[i]), 1e-3);
    auto at = [&](double d) -> std::optional<double> {
      std::vector<double> p = p0;
      p[i] += d;
      try {
        return f(p);
      } catch (const std::invalid_argument&) {
        return std::nullopt;
      }
    };
    // One-sided where stepping would leave the valid domain (a parameter at 0, or the Jop
    // law's mu_2 = mu_1).
    std::optional<double> lo = at(-h), hi = at(h);
    double dlo = -h, dhi = h;
    if (!lo || !hi) {
      if (!f0) f0 = f(p0);
      if (!lo) lo = f0, dlo = 0.0;
      if (!hi) hi = f0, dhi = 0.0;
    }
    if (dhi == dlo) continue;
    g[i] = (*hi - *lo) / (dhi - dlo);
  }
  double var = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = 0; j < n; ++j) var += g[i] * cov[i * n + j] * g[j];
  }
  return std::sqrt(std::max(0.0, var));
}

MuWithUncertainty MuUncertainty(const RheologyModel& m, const ParameterCovariance& cov,
                                double inertial, double theta) {
  const auto names = SeparableParameterNames(m);
  if (cov.parameters != names) {
    throw std::invalid_argument("parameter covariance: its parameters do not match the model's (" +
                                std::to_string(cov.parameters.size()) + " given, " +
                                std::to_string(names.size()) + " expected)");
  }
  std::string err;
  if (!cov.IsValid(&err)) throw std::invalid_argument("parameter covariance: " + err);
  MuWithUncertainty out;
  out.mu = m.Mu(inertial, theta);
  out.stddev = DeltaMethodStddev(
      [&](const std::vector<double>& p) {
        return WithSeparableParameters(m, p).Mu(inertial, theta);
      },
      SeparableParameters(m), cov.matrix);
  return out;
}

}  // namespace lode::constitutive
