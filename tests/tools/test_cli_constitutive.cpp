// `lode envelope` and `lode eval` end to end: outputs agree with the library, bad arguments
// give exit code 2 and one line.
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "lode/constitutive/envelope.hpp"
#include "lode/constitutive/model_file.hpp"
#include "run_command.hpp"

namespace lc = lode::constitutive;
using lode::testing::LodeCommand;
using lode::testing::RunCommand;

namespace {

int CountLines(const std::string& s) {
  int n = 0;
  for (char c : s) n += (c == '\n');
  return n;
}

const std::string kExample = std::string(LODE_SOURCE_DIR) + "/docs/examples/model_mn.json";

}  // namespace

TEST(CliEnvelope, PrintsCsvMatchingTheLibrary) {
  for (const char* model : {"dp", "mc", "ww", "mn", "ld"}) {
    const auto r = RunCommand(LodeCommand() + " envelope --envelope " + model +
                              " --mu-txc 0.6 --psi 0.75 --theta-deg=-30,-12.5,0,30");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    std::istringstream in(r.out);
    std::string line;
    std::getline(in, line);
    EXPECT_EQ(line, "theta_deg,mu");
    const lc::Envelope e = lc::Envelope::FromMuTxc(lc::EnvelopeKindFromString(model), 0.6, 0.75);
    int rows = 0;
    while (std::getline(in, line)) {
      const auto comma = line.find(',');
      const double t = std::stod(line.substr(0, comma));
      const double mu = std::stod(line.substr(comma + 1));
      EXPECT_NEAR(mu, e.Mu(t * lc::kPi / 180.0), 1e-11) << model << " " << t;
      ++rows;
    }
    EXPECT_EQ(rows, 4);
  }
}

TEST(CliEnvelope, BadArgumentsExitTwoWithOneLine) {
  for (const std::string args :
       {"--envelope vm --mu-txc 0.5 --theta-deg=0", "--envelope ww --mu-txc 0.5 --theta-deg=0",
        "--envelope ww --mu-txc 0.5 --psi 0.3 --theta-deg=0",
        "--envelope mn --mu-txc 1.8 --theta-deg=0", "--envelope mn --mu-txc 0.5 --theta-deg=0,x",
        "--envelope mn --mu-txc 0.5 --theta-deg=31", "--envelope mn --theta-deg=0"}) {
    const auto r = RunCommand(LodeCommand() + " envelope " + args);
    EXPECT_EQ(r.exit_code, 2) << args;
    EXPECT_EQ(CountLines(r.err), 1) << args << ": " << r.err;
    EXPECT_TRUE(r.out.empty()) << args;
  }
}

TEST(CliEval, JsonMatchesTheLibrary) {
  const auto r =
      RunCommand(LodeCommand() + " eval --model-file " + kExample +
                 " --strain-rate 0.002,-0.001,-0.001,0.0005,0,0 --pressure 0.5 --tangent");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  const lc::MaterialModel m = lc::LoadModelFile(kExample);
  lc::Mat3 rate;
  rate << 0.002, 0.0005, 0, 0.0005, -0.001, 0, 0, 0, -0.001;
  lc::Tangent9 tangent;
  const lc::PointResult p = lc::MakeTensorialLaw(m).Evaluate(rate, 0.5, &tangent);
  ASSERT_EQ(j["stress"].size(), 9u);
  for (int i = 0; i < 9; ++i)
    EXPECT_DOUBLE_EQ(j["stress"][i].get<double>(), p.stress(i / 3, i % 3));
  ASSERT_EQ(j["tangent"].size(), 81u);
  for (int i = 0; i < 81; ++i) EXPECT_DOUBLE_EQ(j["tangent"][i].get<double>(), tangent.data()[i]);
  const lc::Mandel6 mandel = lc::TangentToMandel(tangent);
  ASSERT_EQ(j["tangent_mandel"].size(), 36u);
  for (int i = 0; i < 36; ++i)
    EXPECT_DOUBLE_EQ(j["tangent_mandel"][i].get<double>(), mandel.data()[i]);
  EXPECT_DOUBLE_EQ(j["inertial_number"].get<double>(), p.inertial_number);
  EXPECT_DOUBLE_EQ(j["mu"].get<double>(), p.mu);
  EXPECT_NEAR(j["lode_angle_rate_deg"].get<double>(), p.lode_angle_rate * 180 / lc::kPi, 1e-12);
  EXPECT_EQ(j["status"], "ok");
  EXPECT_TRUE(j.contains("version"));
  EXPECT_TRUE(j.contains("conventions"));
  // the 9-component form gives the same stress; no tangent unless asked
  const auto r9 =
      RunCommand(LodeCommand() + " eval --model-file " + kExample +
                 " --velocity-gradient 0.002,0.001,0,0,-0.001,0,0,0,-0.001 --pressure 0.5");
  ASSERT_EQ(r9.exit_code, 0) << r9.err;
  const auto j9 = nlohmann::json::parse(r9.out);
  for (int i = 0; i < 9; ++i)
    EXPECT_DOUBLE_EQ(j9["stress"][i].get<double>(), p.stress(i / 3, i % 3));
  EXPECT_FALSE(j9.contains("tangent"));
}

TEST(CliEval, ModelWithALodeMapGivesTheMappedStressLodeAngle) {
  // tests/capi/model_ww_mapped.json: x_sigma = x_D + (1 - x_D^2)((-0.55 - 0.034 ln(I/0.0173))
  // - 0.28 x_D); at pure shear (x_D = 0) theta_sigma = asin(-0.55 - 0.034 ln(I/0.0173))/3.
  const std::string model = std::string(LODE_SOURCE_DIR) + "/tests/capi/model_ww_mapped.json";
  const auto r = RunCommand(LodeCommand() + " eval --model-file " + model +
                            " --strain-rate 0.01,0,-0.01,0,0,0 --pressure 1 --tangent");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  const double inertial = j["inertial_number"].get<double>();
  EXPECT_NEAR(inertial, 0.01, 1e-15);
  EXPECT_NEAR(j["lode_angle_stress"].get<double>(),
              std::asin(-0.55 - 0.034 * std::log(inertial / 0.0173)) / 3, 1e-12);
  EXPECT_NEAR(j["lode_angle_rate"].get<double>(), 0.0, 1e-15);
  // stress and tangent are the library's (which has its own finite-difference tests)
  lc::Mat3 rate;
  rate << 0.01, 0, 0, 0, 0, 0, 0, 0, -0.01;
  lc::Tangent9 tangent;
  const lc::PointResult p =
      lc::MakeTensorialLaw(lc::LoadModelFile(model)).Evaluate(rate, 1.0, &tangent);
  for (int i = 0; i < 9; ++i)
    EXPECT_DOUBLE_EQ(j["stress"][i].get<double>(), p.stress(i / 3, i % 3));
  for (int i = 0; i < 81; ++i) EXPECT_DOUBLE_EQ(j["tangent"][i].get<double>(), tangent.data()[i]);
}

TEST(CliEval, BadArgumentsExitTwoWithOneLine) {
  for (const std::string args :
       {"--strain-rate 1,2,3 --pressure 1", "--strain-rate 1,2,3,0,0,0 --pressure -1",
        "--strain-rate 1,2,3,0,0,a --pressure 1", "--pressure 1",
        "--strain-rate 1,2,3,0,0,0 --velocity-gradient 1,0,0,0,1,0,0,0,1 --pressure 1",
        "--strain-rate 1,2,3,0,0,0 --pressure nan"}) {
    const auto r = RunCommand(LodeCommand() + " eval --model-file " + kExample + " " + args);
    EXPECT_EQ(r.exit_code, 2) << args;
    EXPECT_EQ(CountLines(r.err), 1) << args << ": " << r.err;
  }
  const auto missing = RunCommand(
      LodeCommand() + " eval --model-file /no/such.json --strain-rate 1,2,3,0,0,0 --pressure 1");
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_EQ(CountLines(missing.err), 1) << missing.err;
}
