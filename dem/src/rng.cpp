#include "lode/dem/rng.hpp"

namespace lode::dem {
namespace {

// 64-bit finaliser (SplitMix64 / Stafford variant 13): a bijection with full avalanche.
std::uint64_t Mix(std::uint64_t z) {
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

}  // namespace

std::uint64_t CounterRng::Bits(std::uint64_t seed, RngPurpose purpose, std::uint64_t id,
                               std::uint64_t counter) {
  // Chain the key words through the finaliser so that every word affects every output bit.
  std::uint64_t h = Mix(seed + 0x9e3779b97f4a7c15ULL);
  h = Mix(h ^ (static_cast<std::uint64_t>(purpose) * 0xd1b54a32d192ed03ULL));
  h = Mix(h ^ (id + 0x8cb92ba72f3d8dd7ULL));
  h = Mix(h ^ (counter * 0xaef17502108ef2d9ULL + 0x632be59bd9b4e019ULL));
  return h;
}

double CounterRng::Uniform(std::uint64_t seed, RngPurpose purpose, std::uint64_t id,
                           std::uint64_t counter) {
  return static_cast<double>(Bits(seed, purpose, id, counter) >> 11) * 0x1.0p-53;
}

}  // namespace lode::dem
