#include "lode/dem/contact.hpp"

#include <cmath>

namespace lode::dem {

bool ContactParameters::IsValid(std::string* error) const {
  auto fail = [&](const char* msg) {
    if (error) *error = msg;
    return false;
  };
  if (!(kn > 0.0) || !std::isfinite(kn)) return fail("contact.kn must be positive and finite");
  if (!(kt >= 0.0) || !std::isfinite(kt)) return fail("contact.kt must be >= 0 and finite");
  if (!(gamma_n >= 0.0) || !std::isfinite(gamma_n)) return fail("contact.gamma_n must be >= 0");
  if (!(gamma_t >= 0.0) || !std::isfinite(gamma_t)) return fail("contact.gamma_t must be >= 0");
  if (!(mu_s >= 0.0) || !std::isfinite(mu_s)) return fail("contact.mu_s must be >= 0 and finite");
  if (mu_s > 0.0 && !(kt > 0.0)) return fail("contact.kt must be > 0 when mu_s > 0");
  return true;
}

}  // namespace lode::dem
