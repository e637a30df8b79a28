// Links lode::dem, lode::calibration and lode::sweep from the installed package (their
// third-party dependencies come through the package config).
#include <lode/constitutive/version.hpp>
#include <lode/sweep/run.hpp>

#include <cstdio>
#include <stdexcept>
#include <string>

int main() {
  // A sweep without a config is refused before anything runs; calling it links the library.
  try {
    lode::sweep::RunSweep(lode::sweep::SweepOptions{});
    return 1;
  } catch (const std::invalid_argument&) {
  }
  std::printf("lode %s with dem, calibration and sweep\n", std::string(lode::Version()).c_str());
  return 0;
}
