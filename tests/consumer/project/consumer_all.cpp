// Links lode::dem and lode::calibration from the installed package (their third-party
// dependencies come through the package config).
#include <lode/constitutive/version.hpp>

#include <cstdio>
#include <string>

int main() {
  std::printf("lode %s with dem and calibration\n", std::string(lode::version()).c_str());
  return 0;
}
