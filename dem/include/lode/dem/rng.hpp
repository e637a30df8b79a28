#pragma once
// Counter-based random numbers keyed by (seed, purpose, id, counter), as in HOOMD-blue's
// RandomNumbers: a value depends only on its key, never on thread count or call order.

#include <cstdint>

namespace lode::dem {

enum class RngPurpose : std::uint64_t {
  kDiameter = 1,
  kPosition = 2,
  kVelocity = 3,
  kUser = 100,  // first value free for other modules (flows, sweeps)
};

class CounterRng {
 public:
  // 64 random bits for key (seed, purpose, id, counter); a strong integer hash (two rounds of a
  // 64-bit finaliser over the mixed key), enough for initial conditions.
  static std::uint64_t Bits(std::uint64_t seed, RngPurpose purpose, std::uint64_t id,
                            std::uint64_t counter = 0);
  // Uniform in [0, 1) with 53 random bits.
  static double Uniform(std::uint64_t seed, RngPurpose purpose, std::uint64_t id,
                        std::uint64_t counter = 0);
};

}  // namespace lode::dem
