// RunOptions <-> JSON (run_options_json.hpp): exact round trip of every field, refusal of
// unknown keys and wrong types, partial documents on top of a base, and a structural check
// that fails when a field is added to RunOptions, Fidelity or BarostatSchedule without being
// added to the JSON.
#include "lode/dem/run_options_json.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cstddef>
#include <stdexcept>
#include <string>

namespace {

using lode::FlowType;
using lode::dem::RunOptions;
using lode::dem::RunOptionsFromJson;
using lode::dem::RunOptionsToJson;

// Number of fields of an aggregate: the largest N for which T{x1, ..., xN} compiles with
// arguments convertible to anything.
struct AnyField {
  template <class T>
  operator T() const;
};
template <class T, class... A>
consteval std::size_t FieldCount() {
  if constexpr (requires { T{A{}..., AnyField{}}; }) {
    return FieldCount<T, A..., AnyField>();
  } else {
    return sizeof...(A);
  }
}

// Every field away from its default (and from the others' values where it matters).
RunOptions AllNonDefault() {
  RunOptions o;
  o.flow = FlowType::Irrotational(-12.345678901234567);
  o.flow_name = "lode";
  o.inertial_number = 0.0123456789;
  o.mu_s = 0.321;
  o.fidelity.name = "quick+overrides";
  o.fidelity.particles = 321;
  o.fidelity.target_pressure = 2.5e-5;
  o.fidelity.timestep = 0.0173;
  o.fidelity.equilibration_strain = 0.61;
  o.fidelity.equilibration_time = 17.5;
  o.fidelity.window_start = 1.1;
  o.fidelity.window_end = 3.3;
  o.fidelity.blocks = 7;
  o.fidelity.sample_interval = 13;
  o.fidelity.target_error_mu = 0.01;
  o.fidelity.target_error_theta_deg = 0.5;
  o.fidelity.max_strain = 20.0;
  o.fidelity.detect_start = false;
  o.seed = 18446744073709551557ull;  // needs all 64 bits
  o.threads = 3;
  o.contact_velocity = lode::dem::ContactVelocity::kFull;
  o.skin = 0.31;
  o.near_skin = 0.021;
  o.max_overlap = 0.2;
  o.barostat_max_rate = 0.7;
  o.barostat_max_step = 7e-4;
  o.schedule.equilibration_time_constant = 0.3;
  o.schedule.late_factor = 0.05;
  o.schedule.tc_prefactor = 0.2;
  o.gkr_hysteresis = 0.02;
  o.checkpoint_path = "/tmp/some point/checkpoint.bin";
  o.checkpoint_every = 123456789012LL;
  o.resume = true;
  o.from_state_path = "/tmp/from.state";
  o.write_state_path = "/tmp/to.state";
  o.progress_interval = 0.25;
  return o;
}

TEST(RunOptionsJson, EveryFieldRoundTripsExactly) {
  const RunOptions o = AllNonDefault();
  const std::string text = RunOptionsToJson(o);
  const RunOptions back = RunOptionsFromJson(text, "test");
  EXPECT_TRUE(back == o) << text;
  EXPECT_EQ(RunOptionsToJson(back), text);
  // Defaults and simple shear round-trip too.
  EXPECT_TRUE(RunOptionsFromJson(RunOptionsToJson(RunOptions{})) == RunOptions{});
}

// Each field of AllNonDefault differs from the default: so the round trip above sees every
// field, and a field the JSON forgot would come back as its default.
TEST(RunOptionsJson, EveryFieldIsWrittenAndCounted) {
  const auto j = nlohmann::json::parse(RunOptionsToJson(AllNonDefault()));
  EXPECT_EQ(j.size(), FieldCount<RunOptions>()) << j.dump(2);
  EXPECT_EQ(j.at("fidelity").size(), FieldCount<lode::dem::Fidelity>());
  EXPECT_EQ(j.at("schedule").size(), FieldCount<lode::dem::BarostatSchedule>());
  // The default options differ from AllNonDefault in every written value.
  const auto d = nlohmann::json::parse(RunOptionsToJson(RunOptions{}));
  for (const auto& [k, v] : j.items()) {
    if (v.is_object()) {
      for (const auto& [k2, v2] : v.items()) {
        EXPECT_NE(v2, d.at(k).at(k2)) << k << "." << k2 << " is its default in AllNonDefault";
      }
    } else {
      EXPECT_NE(v, d.at(k)) << k << " is its default in AllNonDefault";
    }
  }
}

std::string ErrorOf(const std::string& json) {
  try {
    RunOptionsFromJson(json, "opts.json");
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  ADD_FAILURE() << "accepted: " << json;
  return "";
}

TEST(RunOptionsJson, RefusesUnknownKeysAndWrongTypesNamingTheKey) {
  EXPECT_EQ(ErrorOf(R"({"mu_s": 0.1, "mu-s": 0.2})"), "opts.json: unknown key 'mu-s'");
  EXPECT_EQ(ErrorOf(R"({"fidelity": {"dt": 0.01}})"), "opts.json: unknown key 'fidelity.dt'");
  EXPECT_EQ(ErrorOf(R"({"flow": {"kind": "lode", "angle": 3}})"),
            "opts.json: unknown key 'flow.angle'");
  EXPECT_NE(ErrorOf(R"({"mu_s": "0.1"})").find("'mu_s' must be a number"), std::string::npos);
  EXPECT_NE(ErrorOf(R"({"threads": 1.5})").find("'threads' must be an integer"), std::string::npos);
  EXPECT_NE(ErrorOf(R"({"fidelity": {"particles": 1e12}})").find("fidelity.particles"),
            std::string::npos);
  EXPECT_NE(ErrorOf(R"({"fidelity": {"particles": 3000000000}})").find("out of range"),
            std::string::npos);
  EXPECT_NE(ErrorOf(R"({"seed": -1})").find("'seed' must be a non-negative integer"),
            std::string::npos);
  EXPECT_NE(ErrorOf(R"({"resume": 1})").find("'resume' must be true or false"), std::string::npos);
  EXPECT_NE(ErrorOf(R"({"contact_velocity": "half"})").find("contact_velocity"), std::string::npos);
  EXPECT_NE(ErrorOf(R"({"flow": {"kind": "txc"}})").find("flow.kind"), std::string::npos);
  EXPECT_NE(ErrorOf(R"({"flow": {"kind": "simple-shear", "theta_deg": 5}})").find("flow.theta_deg"),
            std::string::npos);
  EXPECT_NE(ErrorOf("[1, 2]").find("must be a JSON object"), std::string::npos);
  EXPECT_NE(ErrorOf("{").find("not valid JSON"), std::string::npos);
}

TEST(RunOptionsJson, PartialDocumentsKeepTheBase) {
  RunOptions base = AllNonDefault();
  const RunOptions o = RunOptionsFromJson(
      R"({"fidelity": {"timestep": 0.01}, "flow": {"theta_deg": 30}, "skin": 0.4})", base);
  EXPECT_EQ(o.fidelity.timestep, 0.01);
  EXPECT_EQ(o.fidelity.particles, base.fidelity.particles);
  EXPECT_TRUE(o.flow.IsTxe());
  EXPECT_EQ(o.skin, 0.4);
  base.fidelity.timestep = 0.01;
  base.flow = FlowType::Txe();
  base.skin = 0.4;
  EXPECT_TRUE(o == base);
  EXPECT_TRUE(RunOptionsFromJson("{}", base) == base);
}

}  // namespace
