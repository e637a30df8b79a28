// `lode dem bench --sample-every`: time averages of P, sigma_xy and mu with block standard errors
// (the long-run comparison with LAMMPS, bench/lammps_longrun.sh). A short run on the golden
// 512-sphere LAMMPS data file in both contact-velocity modes; the averages of the JSON are
// recomputed here from the --series file with the block method of block_average.hpp.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "run_command.hpp"

namespace fs = std::filesystem;

namespace {

using lode::testing::LodeCommand;
using lode::testing::ReadTextFile;
using lode::testing::RunCommand;

const std::string kData = std::string(LODE_TEST_DATA_DIR) + "/lammps_golden/conf512.data";

fs::path FreshDir(const std::string& name) {
  const fs::path d = fs::path(LODE_TEST_BINARY_DIR) / "dem_bench_tests" / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::string Bench(const std::string& args) {
  return LodeCommand() + " dem bench --lammps-data '" + kData + "' " + args;
}

// Rows of the series file: step, Pi total xx yy zz xy xz yz, Pi virial (same order).
std::vector<std::vector<double>> ReadSeries(const fs::path& path) {
  std::istringstream in(ReadTextFile(path));
  std::vector<std::vector<double>> rows;
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ls(line);
    std::vector<double> r;
    for (double v; ls >> v;) r.push_back(v);
    rows.push_back(r);
  }
  return rows;
}

struct Expected {
  double p = 0, p_se = 0, mu = 0, mu_se = 0;
  long samples = 0;
};

// Independent re-implementation of the block method over steps [begin, end).
Expected BlockAverage(const std::vector<std::vector<double>>& rows, int base, double begin,
                      double end, int blocks) {
  std::vector<std::vector<double>> sums(blocks, std::vector<double>(6, 0.0));
  std::vector<long> counts(blocks, 0);
  std::vector<double> total(6, 0.0);
  Expected e;
  for (const auto& r : rows) {
    if (r[0] < begin || r[0] >= end) continue;
    const int b = std::min(blocks - 1, static_cast<int>((r[0] - begin) / (end - begin) * blocks));
    ++counts[b];
    ++e.samples;
    for (int k = 0; k < 6; ++k) {
      sums[b][k] += r[base + k];
      total[k] += r[base + k];
    }
  }
  auto pressure = [](const std::vector<double>& m) { return (m[0] + m[1] + m[2]) / 3.0; };
  auto mu = [&](const std::vector<double>& m) { return -m[3] / pressure(m); };
  for (double& t : total) t /= static_cast<double>(e.samples);
  e.p = pressure(total);
  e.mu = mu(total);
  std::vector<double> ps, mus;
  for (int b = 0; b < blocks; ++b) {
    if (counts[b] == 0) continue;
    std::vector<double> m(6);
    for (int k = 0; k < 6; ++k) m[k] = sums[b][k] / static_cast<double>(counts[b]);
    ps.push_back(pressure(m));
    mus.push_back(mu(m));
  }
  auto se = [](const std::vector<double>& v) {
    double a = 0, s = 0;
    for (double x : v) a += x;
    a /= static_cast<double>(v.size());
    for (double x : v) s += (x - a) * (x - a);
    return std::sqrt(s / static_cast<double>(v.size() - 1) / static_cast<double>(v.size()));
  };
  e.p_se = se(ps);
  e.mu_se = se(mus);
  return e;
}

class DemBenchAverages : public ::testing::TestWithParam<std::string> {};

TEST_P(DemBenchAverages, SecondHalfMeansAndBlockErrorsMatchTheSampleSeries) {
  ASSERT_TRUE(fs::exists(kData)) << "missing " << kData;
  const fs::path dir = FreshDir(GetParam());
  const fs::path json = dir / "bench.json", series = dir / "series.txt";
  const auto r =
      RunCommand(Bench("--steps 400 --sample-every 10 --blocks 4 --contact-velocity " + GetParam() +
                       " --series '" + series.string() + "' --out '" + json.string() + "'"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(ReadTextFile(json));
  const auto& av = j.at("average");
  EXPECT_EQ(av.at("samples").get<long>(), 21);  // steps 200, 210, ..., 400
  EXPECT_EQ(av.at("filled_blocks").get<int>(), 4);
  EXPECT_EQ(av.at("step_window")[0].get<long>(), 200);
  const auto rows = ReadSeries(series);
  ASSERT_EQ(rows.size(), 40u);  // steps 10..400
  ASSERT_EQ(rows.front().size(), 13u);
  for (const auto& [part, base] : {std::pair{"total", 1}, std::pair{"virial", 7}}) {
    SCOPED_TRACE(part);
    const auto& a = av.at(part);
    const Expected e = BlockAverage(rows, base, 200.0, 405.0, 4);
    EXPECT_EQ(e.samples, 21);
    for (const char* key : {"pressure", "pressure_stderr", "mu", "mu_stderr", "shear_stress"})
      ASSERT_TRUE(std::isfinite(a.at(key).get<double>())) << key;
    EXPECT_GT(a.at("pressure").get<double>(), 0.0);
    EXPECT_GT(a.at("pressure_stderr").get<double>(), 0.0);
    EXPECT_GT(a.at("mu_stderr").get<double>(), 0.0);
    EXPECT_NEAR(a.at("pressure").get<double>(), e.p, 1e-12 * e.p);
    EXPECT_NEAR(a.at("pressure_stderr").get<double>(), e.p_se, 1e-9 * e.p_se);
    EXPECT_NEAR(a.at("mu").get<double>(), e.mu, 1e-10 * std::abs(e.mu));
    EXPECT_NEAR(a.at("mu_stderr").get<double>(), e.mu_se, 1e-9 * e.mu_se);
    // sigma_xy = -Pi_xy (tension-positive Cauchy stress; LAMMPS pxy = -sigma_xy).
    EXPECT_DOUBLE_EQ(a.at("shear_stress").get<double>(), -a.at("pressure_tensor")[1].get<double>());
  }
  // The kinetic part adds a positive trace: total P exceeds the virial-only P.
  EXPECT_GT(av.at("total").at("pressure").get<double>(),
            av.at("virial").at("pressure").get<double>());
}

INSTANTIATE_TEST_SUITE_P(ContactVelocity, DemBenchAverages, ::testing::Values("peculiar", "full"));

TEST(DemBench, AverageFromStrainSetsTheWindowStart) {
  ASSERT_TRUE(fs::exists(kData)) << "missing " << kData;
  // Strain per step 3e-4 * 0.02 = 6e-6: strain 0.0018 is step 300.
  const auto r = RunCommand(Bench("--steps 400 --sample-every 10 --average-from-strain 0.0018"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto av = nlohmann::json::parse(r.out).at("average");
  EXPECT_EQ(av.at("step_window")[0].get<long>(), 300);
  EXPECT_EQ(av.at("samples").get<long>(), 11);
  EXPECT_NEAR(av.at("strain_window")[1].get<double>(), 400 * 6e-6, 1e-15);
}

TEST(DemBench, NoAverageWithoutSampling) {
  ASSERT_TRUE(fs::exists(kData)) << "missing " << kData;
  const auto r = RunCommand(Bench("--steps 20"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_FALSE(nlohmann::json::parse(r.out).contains("average"));
}

TEST(DemBench, BadAveragingAndListOptionsAreUsageErrors) {
  ASSERT_TRUE(fs::exists(kData)) << "missing " << kData;
  for (const std::string args :
       {"--steps 20 --sample-every 5 --blocks 1", "--steps 20 --series /tmp/x.txt",
        "--steps 20 --sample-every 100", "--steps 20 --sample-every 5 --average-from-strain 1",
        "--steps 20 --sample-every 5 --shear-rate 0 "
        "--average-from-strain 0",
        "--steps 20 --near-skin -0.1", "--steps 20 --near-skin 0.5"}) {
    const auto r = RunCommand(Bench(args));
    EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.err;
  }
}

}  // namespace
