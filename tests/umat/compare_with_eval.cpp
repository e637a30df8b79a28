// Compares the stresses the gfortran UMAT driver wrote (umat_driver.f90, one CSV row per
// increment: D row-major, P, Abaqus-order stress) with `lode eval` at the same D and P.
// Usage: lode_umat_vs_eval INCREMENTS.csv LODE_EXECUTABLE MODEL.json
// Exit 0 when every row agrees to a relative 1e-9 of the row's largest stress component.
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "run_command.hpp"

namespace {

std::vector<std::string> Split(const std::string& line, char sep) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  std::string item;
  while (std::getline(ss, item, sep)) {
    // gfortran's list of es24.16 fields carries leading blanks.
    const auto b = item.find_first_not_of(' ');
    out.push_back(b == std::string::npos ? std::string() : item.substr(b));
  }
  return out;
}

std::string Quote(const std::string& s) {
  return "'" + s + "'";
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: %s INCREMENTS.csv LODE_EXECUTABLE MODEL.json\n", argv[0]);
    return 2;
  }
  std::ifstream in(argv[1]);
  if (!in) {
    std::fprintf(stderr, "cannot read %s\n", argv[1]);
    return 1;
  }
  std::string line;
  std::getline(in, line);  // header
  const std::vector<std::string> header = Split(line, ',');
  if (header.size() != 20 || header[4] != "D11" || header[13] != "P" || header[14] != "S11") {
    std::fprintf(stderr, "unexpected header: %s\n", line.c_str());
    return 1;
  }
  // Abaqus order 11, 22, 33, 12, 13, 23 -> row-major index.
  constexpr int kRowMajor[6][2] = {{0, 0}, {1, 1}, {2, 2}, {0, 1}, {0, 2}, {1, 2}};
  int rows = 0, failures = 0;
  double worst = 0.0;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    const std::vector<std::string> f = Split(line, ',');
    if (f.size() != 20) {
      std::fprintf(stderr, "bad row: %s\n", line.c_str());
      return 1;
    }
    std::string rate;
    for (int k = 0; k < 9; ++k) rate += (k ? "," : "") + f[4 + k];
    const std::string cmd = std::string("'") + argv[2] + "' eval --model-file " + Quote(argv[3]) +
                            " --velocity-gradient " + Quote(rate) + " --pressure " + f[13];
    const lode::testing::CommandResult r = lode::testing::RunCommand(cmd);
    if (r.exit_code != 0) {
      std::fprintf(stderr, "FAIL `%s` exited %d: %s\n", cmd.c_str(), r.exit_code, r.err.c_str());
      ++failures;
      continue;
    }
    nlohmann::json j;
    try {
      j = nlohmann::json::parse(r.out);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "FAIL `%s` printed no JSON (%s): %s\n", cmd.c_str(), e.what(),
                   r.out.c_str());
      ++failures;
      continue;
    }
    if (!j.contains("stress") || !j["stress"].is_array() || j["stress"].size() != 9) {
      std::fprintf(stderr, "FAIL `%s`: no 9-component \"stress\" in %s\n", cmd.c_str(),
                   r.out.c_str());
      ++failures;
      continue;
    }
    const int ntens = std::stoi(f[2]);
    double scale = 0.0, err = 0.0;
    for (int a = 0; a < 6; ++a) {
      const double umat = std::stod(f[14 + a]);
      const double eval = j["stress"][3 * kRowMajor[a][0] + kRowMajor[a][1]].get<double>();
      scale = std::max(scale, std::abs(eval));
      // NTENS = 4 returns no 13, 23 shear; lode eval's must be zero there for a plane path.
      err = std::max(err, std::abs((a < ntens ? umat : 0.0) - eval));
    }
    worst = std::max(worst, err / scale);
    if (!(err <= 1e-9 * scale)) {
      std::fprintf(stderr, "FAIL %s increment %s: umat vs lode eval differ by %.3e of %.3e\n",
                   f[0].c_str(), f[1].c_str(), err, scale);
      ++failures;
    }
    ++rows;
  }
  if (rows == 0) {
    std::fprintf(stderr, "FAIL no increments in %s\n", argv[1]);
    return 1;
  }
  std::printf("%d increments compared with lode eval, worst relative difference %.2e\n", rows,
              worst);
  return failures == 0 ? 0 : 1;
}
