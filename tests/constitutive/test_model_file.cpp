// Model file: round trip of every rate-law form and field-naming validation errors.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>
#include <string>

#include "lode/constitutive/model_file.hpp"
#include "lode/constitutive/version.hpp"

namespace lc = lode::constitutive;
using lc::Envelope;
using lc::EnvelopeKind;
using lc::kPiOver6;
using lc::MaterialModel;
using lc::ModelFileError;
using lc::RheologyModel;

namespace {

constexpr const char* kSeparableMn = R"({
  "schema": "lode.model", "schema_version": 1,
  "conventions": "see lode --help",
  "name": "glass beads, mu_s = 0.5",
  "units": {"length": "mean grain diameter", "stress": "k/a"},
  "envelope": "mn",
  "rate_law": {"form": "separable", "mu_txc": {"mu_c": 0.3, "A": 0.6, "alpha": 0.5}},
  "tensorial": {"grain_diameter": 1.0, "grain_density": 1.0, "regularisation": "sqrt_sum",
                "reference_rate": 1e-9},
  "provenance": {"dataset": "data/x.csv", "fit": {"rms": 0.01}}
})";

// Replace the first occurrence of `from` in `text` by `to` (test fixture mutation).
std::string Edit(std::string text, const std::string& from, const std::string& to) {
  const auto pos = text.find(from);
  EXPECT_NE(pos, std::string::npos) << from;
  return text.replace(pos, from.size(), to);
}

// Parse and return the error's field path ("" if no error).
std::string ErrorField(const std::string& text, std::string* what = nullptr) {
  try {
    lc::ParseModelJson(text);
  } catch (const ModelFileError& e) {
    if (what) *what = e.what();
    return e.Field();
  }
  return "<no error>";
}

void ExpectSameLaw(const RheologyModel& a, const RheologyModel& b) {
  for (double inertial : {0.0, 1e-4, 0.01, 0.3}) {
    for (double th = -kPiOver6; th <= kPiOver6 + 1e-12; th += kPiOver6 / 5) {
      EXPECT_DOUBLE_EQ(a.Mu(inertial, th), b.Mu(inertial, th)) << inertial << " " << th;
    }
  }
}

}  // namespace

TEST(ModelFile, ParseSeparable) {
  const MaterialModel m = lc::ParseModelJson(kSeparableMn);
  EXPECT_EQ(m.name, "glass beads, mu_s = 0.5");
  EXPECT_EQ(m.rheology.Form(), lc::RateLawForm::kSeparable);
  EXPECT_EQ(m.rheology.GetEnvelopeKind(), EnvelopeKind::kMn);
  EXPECT_DOUBLE_EQ(m.rheology.TxcLaw().alpha, 0.5);
  EXPECT_EQ(m.tensorial.regularisation, lc::Regularisation::kSqrtSum);
  ASSERT_EQ(m.units.size(), 2u);
  EXPECT_EQ(m.units[0].first, "length");
  EXPECT_NE(m.provenance_json.find("\"rms\""), std::string::npos);
  EXPECT_NEAR(m.rheology.Mu(0.01, -kPiOver6), 0.36, 1e-15);
}

TEST(ModelFile, RoundTripEveryForm) {
  std::vector<MaterialModel> models;
  models.emplace_back(RheologyModel::Separable(EnvelopeKind::kLd, {0.3, 0.6, 0.5}));
  models.emplace_back(RheologyModel::Separable(EnvelopeKind::kDp, {0.31, 0.5, 0.7}));
  models.emplace_back(RheologyModel::Separable(EnvelopeKind::kMc, {0.3, 0.6, 0.5}));
  models.emplace_back(RheologyModel::SeparableWillamWarnke({0.3, 0.6, 0.5}, {0.25, 0.4, 0.55}));
  models.emplace_back(RheologyModel::PerFlowType(
      {{-kPiOver6, {0.3, 0.6, 0.5}}, {0.1, {0.27, 0.5, 0.5}}, {kPiOver6, {0.22, 0.3, 0.6}}}));
  models.emplace_back(RheologyModel::LodeDependentA(Envelope::FromMuTxc(EnvelopeKind::kMn, 0.3),
                                                    0.6, Envelope::WillamWarnke(1.0, 0.7), 0.5));
  models.emplace_back(RheologyModel::LodeDependentA(
      Envelope::WillamWarnke(0.3, 0.8), 0.6, Envelope::FromMuTxc(EnvelopeKind::kLd, 0.4), 0.5));
  models.back().tensorial.regularisation = lc::Regularisation::kPapanastasiou;
  models.back().tensorial.reference_rate = 1e-6;
  models.back().tensorial.lode_map = lc::LodeMap::kQuadratic;
  models.back().tensorial.lode_map_kappa = -0.2;
  models.back().tensorial.grain_diameter = 2e-3;
  models.back().tensorial.grain_density = 2500;
  models.back().tensorial.tension_cutoff = true;
  models.back().name = "all options";
  models.emplace_back(RheologyModel::Separable(EnvelopeKind::kMn, {0.3, 0.6, 0.5}));
  {
    lc::LodeAngleMap g;  // the polynomial Lode map (schema version 2)
    g.terms = 2;
    g.c = {-0.53, -0.3, 0.0};
    g.c_log_i = {-0.034, 0.0, 0.0};
    g.reference_inertial_number = 0.017;
    g.inertial_number_min = 0.003;
    g.inertial_number_max = 0.1;
    models.back().tensorial.lode_map = lc::LodeMap::kPolynomial;
    models.back().tensorial.lode_map_polynomial = g;
  }
  for (const MaterialModel& m : models) {
    const std::string text = lc::ToJson(m, R"({"made_by": "test"})");
    const MaterialModel back = lc::ParseModelJson(text);
    EXPECT_EQ(back.rheology.Form(), m.rheology.Form());
    ExpectSameLaw(back.rheology, m.rheology);
    EXPECT_EQ(back.tensorial.regularisation, m.tensorial.regularisation);
    EXPECT_EQ(back.tensorial.reference_rate, m.tensorial.reference_rate);
    EXPECT_EQ(back.tensorial.lode_map, m.tensorial.lode_map);
    EXPECT_EQ(back.tensorial.lode_map_kappa, m.tensorial.lode_map_kappa);
    const lc::LodeAngleMap &gb = back.tensorial.lode_map_polynomial,
                           &gm = m.tensorial.lode_map_polynomial;
    EXPECT_EQ(gb.terms, gm.terms);
    EXPECT_EQ(gb.c, gm.c);
    EXPECT_EQ(gb.c_log_i, gm.c_log_i);
    EXPECT_EQ(gb.reference_inertial_number, gm.reference_inertial_number);
    EXPECT_EQ(gb.inertial_number_min, gm.inertial_number_min);
    EXPECT_EQ(gb.inertial_number_max, gm.inertial_number_max);
    EXPECT_EQ(back.tensorial.grain_diameter, m.tensorial.grain_diameter);
    EXPECT_EQ(back.tensorial.grain_density, m.tensorial.grain_density);
    EXPECT_EQ(back.tensorial.tension_cutoff, m.tensorial.tension_cutoff);
    EXPECT_EQ(back.name, m.name);
    EXPECT_EQ(back.units, m.units);
    EXPECT_EQ(back.provenance_json, R"({"made_by":"test"})");
    // idempotent: writing the loaded model again gives the same text
    EXPECT_EQ(lc::ToJson(back), text);
    EXPECT_NE(text.find(std::string(lode::Conventions())), std::string::npos);
  }
}

TEST(ModelFile, LoadFromFileAndExample) {
  const std::string path = std::string(LODE_TEST_BINARY_DIR) + "/model_file_test.json";
  {
    std::ofstream out(path);
    out << kSeparableMn;
  }
  EXPECT_EQ(lc::LoadModelFile(path).rheology.GetEnvelopeKind(), EnvelopeKind::kMn);
  try {
    lc::LoadModelFile(path + ".missing");
    FAIL();
  } catch (const ModelFileError& e) {
    EXPECT_NE(std::string(e.what()).find("cannot open"), std::string::npos);
  }
  // the documented examples load
  for (const char* ex : {"model_mn.json", "model_ww.json", "model_per_flow_type.json",
                         "model_lode_dependent_A.json"}) {
    const std::string p = std::string(LODE_SOURCE_DIR) + "/docs/examples/" + ex;
    EXPECT_NO_THROW(lc::LoadModelFile(p)) << p;
  }
}

TEST(ModelFile, ErrorsNameTheField) {
  const std::string ok = kSeparableMn;
  EXPECT_EQ(ErrorField(ok), "<no error>");
  std::string what;
  EXPECT_EQ(ErrorField(Edit(ok, "\"alpha\": 0.5", "\"alpha\": -0.5"), &what),
            "rate_law.mu_txc.alpha");
  EXPECT_EQ(what, "rate_law.mu_txc.alpha: must be > 0");
  EXPECT_EQ(ErrorField(Edit(ok, "\"alpha\": 0.5", "\"alpha\": \"x\"")), "rate_law.mu_txc.alpha");
  EXPECT_EQ(ErrorField(Edit(ok, "\"mu_c\": 0.3,", "")), "rate_law.mu_txc.mu_c");
  EXPECT_EQ(ErrorField(Edit(ok, "\"A\": 0.6", "\"A\": -1")), "rate_law.mu_txc.A");
  EXPECT_EQ(ErrorField(Edit(ok, "\"mu_c\": 0.3", "\"mu_k\": 0.3")), "rate_law.mu_txc.mu_k");
  EXPECT_EQ(ErrorField(Edit(ok, "\"envelope\": \"mn\"", "\"envelope\": \"mohr\"")), "envelope");
  EXPECT_EQ(ErrorField(Edit(ok, "\"envelope\": \"mn\",", "")), "envelope");
  EXPECT_EQ(ErrorField(Edit(ok, "\"envelope\": \"mn\"", "\"envelope\": \"ww\"")),
            "rate_law.mu_txe");
  EXPECT_EQ(ErrorField(Edit(ok, "\"lode.model\"", "\"lode.dataset\"")), "schema");
  EXPECT_EQ(ErrorField(Edit(ok, "\"schema_version\": 1", "\"schema_version\": 4")),
            "schema_version");
  EXPECT_EQ(ErrorField(Edit(ok, "\"schema_version\": 1", "\"schema_version\": 0")),
            "schema_version");
  EXPECT_EQ(ErrorField(Edit(ok, "\"schema_version\": 1", "\"schema_version\": 1.5")),
            "schema_version");
  EXPECT_EQ(ErrorField(Edit(ok, "\"conventions\": \"see lode --help\",", "")), "conventions");
  EXPECT_EQ(ErrorField(Edit(ok, "\"separable\"", "\"separate\"")), "rate_law.form");
  EXPECT_EQ(ErrorField(Edit(ok, "\"sqrt_sum\"", "\"sqrtsum\"")), "tensorial.regularisation");
  EXPECT_EQ(ErrorField(Edit(ok, "\"reference_rate\": 1e-9", "\"reference_rate\": -1")),
            "tensorial.reference_rate");
  EXPECT_EQ(ErrorField(Edit(ok, "\"grain_diameter\": 1.0", "\"grain_diameter\": 0")),
            "tensorial.grain_diameter");
  EXPECT_EQ(ErrorField(Edit(ok, "\"grain_diameter\"", "\"grain_size\"")), "tensorial.grain_size");
  EXPECT_EQ(ErrorField(Edit(ok, "\"length\": \"mean grain diameter\"", "\"length\": 1")),
            "units.length");
  EXPECT_EQ(
      ErrorField(Edit(ok, "\"provenance\": {\"dataset\": \"data/x.csv\", \"fit\": {\"rms\": 0.01}}",
                      "\"provenance\": [1]")),
      "provenance");
  EXPECT_EQ(ErrorField(Edit(ok, "\"name\"", "\"nmae\"")), "nmae");
  // the polynomial Lode map: coefficients need lode_map polynomial; a non-monotone map is
  // refused naming the coefficients; an older file with the quadratic map still reads
  const std::string quad =
      Edit(ok, "\"tensorial\": {",
           "\"tensorial\": {\"lode_map\": \"quadratic\", \"lode_map_kappa\": -0.3, ");
  EXPECT_EQ(ErrorField(quad), "<no error>");
  EXPECT_EQ(lc::ParseModelJson(quad).tensorial.lode_map, lc::LodeMap::kQuadratic);
  // (schema version 2 introduced the polynomial map)
  const std::string poly = Edit(
      Edit(ok, "\"schema_version\": 1", "\"schema_version\": 2"), "\"tensorial\": {",
      "\"tensorial\": {\"lode_map\": \"polynomial\", \"lode_map_coefficients\": [-0.5, -0.3], ");
  EXPECT_EQ(ErrorField(poly), "<no error>");
  EXPECT_EQ(lc::ParseModelJson(poly).tensorial.lode_map_polynomial.terms, 2);
  EXPECT_EQ(ErrorField(Edit(poly, "[-0.5, -0.3]", "[-1.2, 0.3]")),
            "tensorial.lode_map_coefficients");
  EXPECT_EQ(ErrorField(Edit(poly, "[-0.5, -0.3]", "[-0.1, 0, 0, 0]")),
            "tensorial.lode_map_coefficients");
  EXPECT_EQ(ErrorField(Edit(poly, "\"polynomial\"", "\"identity\"")), "tensorial.lode_map");
  EXPECT_EQ(ErrorField(Edit(poly, "\"lode_map_coefficients\"", "\"lode_map_log_i_coefficients\"")),
            "tensorial.lode_map_coefficients");
  // JSON syntax errors: whole-file error with the byte offset
  EXPECT_EQ(ErrorField(Edit(ok, "\"units\":", "\"units\"")), "");
  EXPECT_EQ(ErrorField("[1, 2]"), "");
  // per-flow-type laws name the element
  const std::string pft = R"({"schema": "lode.model", "schema_version": 1, "conventions": "c",
    "units": {}, "rate_law": {"form": "per_flow_type", "laws": [
      {"theta": -0.5235987755982988, "mu_c": 0.3, "A": 0.6, "alpha": 0.5},
      {"theta": 0.9, "mu_c": 0.3, "A": 0.6, "alpha": 0.5}]}})";
  EXPECT_EQ(ErrorField(pft), "rate_law.laws[1].theta");
  EXPECT_EQ(ErrorField(Edit(pft, "\"alpha\": 0.5}", "\"alpha\": 0}")), "rate_law.laws[0].alpha");
  EXPECT_EQ(ErrorField(Edit(pft, "{\"schema\"", "{\"envelope\": \"mn\", \"schema\"")), "envelope");
  // lode-dependent A: nested envelope specs
  const std::string lda = R"({"schema": "lode.model", "schema_version": 1, "conventions": "c",
    "units": {}, "rate_law": {"form": "lode_dependent_A", "alpha": 0.5,
      "mu_c": {"kind": "ww", "mu_txc": 0.3, "psi": 0.8},
      "A": {"txc": 0.6, "shape": {"kind": "mn", "mu_txc": 0.5}}}})";
  EXPECT_EQ(ErrorField(lda), "<no error>");
  EXPECT_EQ(ErrorField(Edit(lda, "\"psi\": 0.8", "\"psi\": 0.3")), "rate_law.mu_c.psi");
  EXPECT_EQ(ErrorField(Edit(lda, "\"mu_txc\": 0.5", "\"mu_txc\": 1.8")), "rate_law.A.shape.mu_txc");
  EXPECT_EQ(ErrorField(Edit(lda, "\"txc\": 0.6", "\"txc\": -0.6")), "rate_law.A.txc");
  EXPECT_EQ(ErrorField(Edit(lda, "\"alpha\": 0.5", "\"alpha\": 0")), "rate_law.alpha");
  EXPECT_EQ(ErrorField(Edit(lda, "\"kind\": \"mn\"", "\"kind\": \"nm\"")), "rate_law.A.shape.kind");
  // ModelFileError is what load reports; the message starts with the field path
  try {
    lc::ParseModelJson(Edit(ok, "\"alpha\": 0.5", "\"alpha\": 0"));
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()).rfind("rate_law.mu_txc.alpha: ", 0), 0u);
  }
  // provenance must be an object when given to to_json
  EXPECT_THROW(lc::ToJson(lc::ParseModelJson(ok), "[1]"), ModelFileError);
}

// A version-2 file (written before the separable "law" and "parameter_covariance" keys, with the
// polynomial Lode map that version 2 introduced) still loads, keeps its map, and is written back
// as the current version with the same content.
TEST(ModelFile, ReadsVersionTwoWithPolynomialLodeMap) {
  const std::string path = std::string(LODE_SOURCE_DIR) + "/tests/capi/model_ww_mapped.json";
  std::ifstream in(path);
  ASSERT_TRUE(in) << path;
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  ASSERT_NE(text.find("\"schema_version\": 2"), std::string::npos);
  ASSERT_EQ(text.find("\"law\""), std::string::npos);

  const MaterialModel m = lc::ParseModelJson(text);
  EXPECT_EQ(m.rheology.GetEnvelopeKind(), EnvelopeKind::kWw);
  EXPECT_EQ(m.rheology.GetRateLawKind(), lc::RateLawKind::kPower);
  EXPECT_DOUBLE_EQ(m.rheology.TxcLaw().mu_c, 0.62);
  EXPECT_DOUBLE_EQ(m.rheology.TxeLaw().a, 0.55);
  EXPECT_TRUE(m.covariance.Empty());
  ASSERT_EQ(m.tensorial.lode_map, lc::LodeMap::kPolynomial);
  const lc::LodeAngleMap& g = m.tensorial.lode_map_polynomial;
  EXPECT_EQ(g.terms, 2);
  EXPECT_DOUBLE_EQ(g.c[0], -0.55);
  EXPECT_DOUBLE_EQ(g.c[1], -0.28);
  EXPECT_DOUBLE_EQ(g.c_log_i[0], -0.034);
  EXPECT_DOUBLE_EQ(g.reference_inertial_number, 0.0173);
  EXPECT_DOUBLE_EQ(g.inertial_number_min, 0.003);
  EXPECT_DOUBLE_EQ(g.inertial_number_max, 0.1);
  // g(x) = x + (1 - x^2)(c0 + d0 ln(I/I_ref) + c1 x) at I = I_ref, x = 0: c0
  EXPECT_NEAR(g.XStress(0.0, 0.0173), -0.55, 1e-15);

  // written back as version 3 with "law" and the same map; reading that gives the same model
  const std::string again = lc::ToJson(m);
  EXPECT_NE(again.find("\"schema_version\": " + std::to_string(lc::kModelSchemaVersion)),
            std::string::npos);
  EXPECT_EQ(lc::kModelSchemaVersion, 3);
  EXPECT_NE(again.find("\"law\": \"power\""), std::string::npos);
  const MaterialModel back = lc::ParseModelJson(again);
  ExpectSameLaw(m.rheology, back.rheology);
  EXPECT_EQ(back.tensorial.lode_map, lc::LodeMap::kPolynomial);
  EXPECT_EQ(back.tensorial.lode_map_polynomial.c, g.c);
  EXPECT_EQ(back.tensorial.lode_map_polynomial.c_log_i, g.c_log_i);
  EXPECT_EQ(lc::ToJson(back), again);
}

// Keys newer than the file's declared version are errors naming the key; the same keys under
// the version that introduced them are accepted.
TEST(ModelFile, KeysNewerThanTheDeclaredVersionAreErrors) {
  const std::string v1 = kSeparableMn;
  const std::string with_law =
      Edit(v1, "{\"form\": \"separable\",", "{\"form\": \"separable\", \"law\": \"power\",");
  std::string what;
  EXPECT_EQ(ErrorField(with_law, &what), "rate_law.law");
  EXPECT_NE(what.find("schema_version 3"), std::string::npos) << what;
  EXPECT_EQ(ErrorField(Edit(with_law, "\"schema_version\": 1", "\"schema_version\": 2")),
            "rate_law.law");
  EXPECT_EQ(ErrorField(Edit(with_law, "\"schema_version\": 1", "\"schema_version\": 3")),
            "<no error>");

  const std::string cov = Edit(v1, "\"provenance\":",
                               "\"parameter_covariance\": {\"parameters\": [\"mu_txc.mu_c\", "
                               "\"mu_txc.A\", \"mu_txc.alpha\"], \"matrix\": [[1e-4, 0, 0], "
                               "[0, 1e-4, 0], [0, 0, 1e-4]]},\n  \"provenance\":");
  EXPECT_EQ(ErrorField(cov), "parameter_covariance");
  EXPECT_EQ(ErrorField(Edit(cov, "\"schema_version\": 1", "\"schema_version\": 2")),
            "parameter_covariance");
  EXPECT_EQ(ErrorField(Edit(cov, "\"schema_version\": 1", "\"schema_version\": 3")), "<no error>");

  const std::string poly = Edit(v1, "\"reference_rate\": 1e-9",
                                "\"reference_rate\": 1e-9, \"lode_map\": \"polynomial\", "
                                "\"lode_map_coefficients\": [-0.4]");
  EXPECT_EQ(ErrorField(poly).rfind("tensorial.lode_map", 0), 0u) << ErrorField(poly);
  EXPECT_EQ(ErrorField(Edit(poly, "\"schema_version\": 1", "\"schema_version\": 2")), "<no error>");
}

// Willam-Warnke Psi(0) = mu_txe(0)/mu_txc(0) must lie in [1/2, 1] (1e-9 rounding): a fit that
// holds Psi(0) at 1 writes exactly that, and the 1.03 an unconstrained fit once wrote is
// refused again (the reader accepted Psi(0) within 10 % of the range for a while).
TEST(ModelFile, WillamWarnkePsiZeroMustLieInItsRange) {
  const std::string mn = kSeparableMn;
  const std::string ww =
      Edit(Edit(mn, "\"envelope\": \"mn\"", "\"envelope\": \"ww\""), "\"alpha\": 0.5}}",
           "\"alpha\": 0.5}, \"mu_txe\": {\"mu_c\": TXE, \"A\": 0.4, "
           "\"alpha\": 0.5}}");
  auto with_txe = [&](const std::string& mu_c) { return Edit(ww, "TXE", mu_c); };
  // mu_txc.mu_c = 0.3
  EXPECT_EQ(ErrorField(with_txe("0.3")), "<no error>");            // Psi(0) = 1
  EXPECT_EQ(ErrorField(with_txe("0.15")), "<no error>");           // 1/2
  EXPECT_EQ(ErrorField(with_txe("0.30000000001")), "<no error>");  // 1 + 3e-11
  std::string what;
  EXPECT_EQ(ErrorField(with_txe("0.309"), &what), "rate_law.mu_txe.mu_c");  // 1.03
  EXPECT_NE(what.find("must lie in [0.5, 1] for ww"), std::string::npos) << what;
  EXPECT_EQ(ErrorField(with_txe("0.3000003")), "rate_law.mu_txe.mu_c");  // 1 + 1e-6
  EXPECT_EQ(ErrorField(with_txe("0.1499997")), "rate_law.mu_txe.mu_c");  // 1/2 − 1e-6
  EXPECT_EQ(ErrorField(with_txe("0.14")), "rate_law.mu_txe.mu_c");

  // The Jop law: Psi(0) = mu_txe.mu_1 / mu_txc.mu_1.
  const std::string jop =
      Edit(Edit(Edit(ww, "\"form\": \"separable\"", "\"form\": \"separable\", \"law\": \"jop\""),
                "{\"mu_c\": 0.3, \"A\": 0.6, \"alpha\": 0.5}",
                "{\"mu_1\": 0.3, \"mu_2\": 0.6, \"I_0\": 0.3}"),
           "{\"mu_c\": TXE, \"A\": 0.4, \"alpha\": 0.5}",
           "{\"mu_1\": TXE, \"mu_2\": 0.5, \"I_0\": 0.3}");
  const std::string jop3 = Edit(jop, "\"schema_version\": 1", "\"schema_version\": 3");
  EXPECT_EQ(ErrorField(Edit(jop3, "TXE", "0.27")), "<no error>");
  EXPECT_EQ(ErrorField(Edit(jop3, "TXE", "0.309")), "rate_law.mu_txe.mu_1");
}
