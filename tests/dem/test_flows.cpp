// Flows with particles: GKR reductions leave pair distances and stress unchanged; smoke runs
// of TXC, TXE and simple shear give the expected Lode angles and finite μ, P; the
// checkpoint of a run resumes bit-identically; blow-ups name the step and keep the checkpoint.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <map>
#include <numbers>
#include <string>
#include <utility>

#include <Eigen/LU>

#include "lode/dem/cell.hpp"
#include "lode/dem/gkr_cell.hpp"
#include "lode/dem/protocol.hpp"
#include "lode/dem/run_record.hpp"
#include "lode/dem/system.hpp"

namespace {

using namespace lode::dem;
constexpr double kDeg = std::numbers::pi / 180.0;

std::string TempPath(const std::string& name) {
  const auto dir = std::filesystem::path(LODE_TEST_BINARY_DIR) / "flows_tmp";
  std::filesystem::create_directories(dir);
  return (dir / name).string();
}

// Minimum-image distances of all pairs closer than `range`, keyed by ids.
std::map<std::pair<long, long>, double> PairDistances(const System& s, double range) {
  const Eigen::Matrix3d h = s.Cell();
  const Eigen::Matrix3d hinv = h.inverse();
  const auto& p = s.GetParticles();
  std::map<std::pair<long, long>, double> out;
  for (int i = 0; i < s.Size(); ++i) {
    for (int j = 0; j < s.Size(); ++j) {
      if (p.id[i] >= p.id[j]) continue;
      Eigen::Vector3d ds = hinv * (p.position[i] - p.position[j]);
      for (int k = 0; k < 3; ++k) ds[k] -= std::round(ds[k]);
      const double r = (h * ds).norm();
      if (r < range) out[{p.id[i], p.id[j]}] = r;
    }
  }
  return out;
}

// Drive a small frictional packing in a GKR cell until the first reduction; apply it the way
// the protocol does and compare pair distances and the virial just before and after.
TEST(GkrFlow, ReductionPreservesPairDistancesAndStress) {
  SystemOptions so;
  so.particles = 200;
  so.seed = 5;
  so.contact.mu_s = 0.3;
  so.cell_policy = CellPolicy::kNone;
  so.cell_shape = GkrLattice::UnitCell();
  System sys(so);
  const double rate = 5e-3;  // fast, so the first reduction comes within ~10^3 steps
  const Eigen::Vector3d e = PrincipalRates(rate, -20.0 * kDeg);
  sys.SetVelocityGradient(e.asDiagonal());
  GkrCell gkr(e, sys.Volume());
  sys.SetCell(gkr.Basis(), true);
  sys.SetupForces(false);
  int reductions = 0;
  for (int step = 0; step < 20000 && reductions < 2; ++step) {
    sys.Step(false);
    gkr.Advance(so.dt, 1.0);
    // Compress a little so that contacts carry force.
    if (step < 2000) {
      sys.ScaleIsotropic(1.0 - 2e-5);
      gkr.Advance(0.0, 1.0 - 2e-5);
    }
    const auto m = gkr.Reduce();
    if (!m) continue;
    ++reductions;
    sys.SetupForces(true);
    const StressSample before = sys.LastStress();
    const double range = 0.49 * CellMinWidth(sys.Cell());
    const auto d_before = PairDistances(sys, range);
    sys.ChangeBasis(*m);
    sys.SetCell(gkr.Basis(), true);
    sys.SetupForces(true);
    const StressSample after = sys.LastStress();
    const auto d_after = PairDistances(sys, range);
    ASSERT_GT(before.contacts, 50);
    EXPECT_EQ(before.contacts, after.contacts);
    EXPECT_LT((after.virial - before.virial).norm(), 1e-9 * before.virial.norm());
    EXPECT_LT((after.kinetic - before.kinetic).norm(), 1e-9 * before.kinetic.norm() + 1e-300);
    // Same pairs (within the valid min-image range, up to round-off at its edge).
    int compared = 0;
    for (const auto& [key, r] : d_before) {
      const auto it = d_after.find(key);
      if (it == d_after.end()) {
        EXPECT_GT(r, range * (1.0 - 1e-9));
        continue;
      }
      EXPECT_NEAR(it->second, r, 1e-10 * range);
      ++compared;
    }
    EXPECT_GT(compared, 1000);
    EXPECT_GE(gkr.Compactness(), 0.7);
  }
  EXPECT_EQ(reductions, 2);
}

RunOptions Smoke(lode::FlowType flow) {
  RunOptions o;
  o.flow = flow;
  o.flow_name = std::string(flow.KindName());
  o.inertial_number = 0.1;
  o.mu_s = 0.3;
  o.fidelity = *FidelityPreset("smoke");
  o.seed = 3;
  o.progress_interval = 1e9;
  return o;
}

void ExpectSane(const RunSummary& s, const RunOptions& o) {
  EXPECT_TRUE(std::isfinite(s.mu));
  EXPECT_GT(s.mu, 0.05);
  EXPECT_LT(s.mu, 1.5);
  EXPECT_GT(s.mu_stderr, 0.0);
  EXPECT_TRUE(std::isfinite(s.pressure));
  // The barostat holds P near P_T (loose bound: a smoke run is short and small).
  EXPECT_GT(s.pressure, 0.3 * o.fidelity.target_pressure);
  EXPECT_LT(s.pressure, 3.0 * o.fidelity.target_pressure);
  EXPECT_GT(s.volume_fraction, 0.45);
  EXPECT_LT(s.volume_fraction, 0.70);
  EXPECT_GT(s.samples, 10);
  EXPECT_GE(s.cell_min_width_ratio, 0.7);
}

TEST(SmokeRuns, TriaxialCompressionAndExtension) {
  for (double theta : {-30.0, 30.0}) {
    const RunOptions o = Smoke(lode::FlowType::Irrotational(theta));
    const RunSummary s = RunSteadyState(o);
    ExpectSane(s, o);
    EXPECT_NEAR(s.lode_angle_rate / kDeg, theta, 1e-9);
    EXPECT_NEAR(s.lode_angle_stress / kDeg, theta, 5.0) << s.FullReport();
    EXPECT_GT(s.cell_reductions, 0) << s.FullReport();
    // The compression axis (3) of TXC is the most compressive principal stress axis.
    const int axis = theta < 0 ? 2 : 0;
    EXPECT_GT(std::abs(s.stress_principal_axes(axis, axis)), 0.95) << s.FullReport();
  }
}

TEST(SmokeRuns, SimpleShear) {
  const RunOptions o = Smoke(lode::FlowType::SimpleShear());
  const RunSummary s = RunSteadyState(o);
  ExpectSane(s, o);
  EXPECT_NEAR(s.shear_rate, 2.0 * s.strain_rate, 1e-18);
  // Shear stress opposes the flow: T_xy > 0 for u = γ̇ y x̂ (tension positive).
  EXPECT_GT(s.stress(0, 1), 0.0);
  const std::string json = RunRecordJson(o, s, "test");
  for (const char* key :
       {"\"flow\": \"simple-shear\"", "\"mu_stderr\"", "\"inertial_number_gamma\"",
        "\"lode_angle_stress_deg\"", "\"misalignment_deg\"", "\"stress_stderr\"",
        "\"strain_window\"", "\"particle_steps_per_second\"", "\"conventions\"", "\"command\""}) {
    EXPECT_NE(json.find(key), std::string::npos) << key;
  }
}

TEST(Checkpoint, ResumedRunIsBitIdentical) {
  RunOptions o = Smoke(lode::FlowType::Irrotational(-10.0));
  o.fidelity.window_end = 0.6;
  const RunSummary straight = RunSteadyState(o);
  // Same run writing checkpoints; the file then holds the last one (inside the window).
  RunOptions c = o;
  c.checkpoint_path = TempPath("resume_lode.ckpt");
  std::filesystem::remove(c.checkpoint_path);
  c.checkpoint_every = straight.steps / 3 + 7;
  const RunSummary written = RunSteadyState(c);
  ASSERT_TRUE(std::filesystem::exists(c.checkpoint_path));
  c.resume = true;
  const RunSummary resumed = RunSteadyState(c);
  EXPECT_TRUE(resumed.resumed);
  EXPECT_GT(resumed.resumed_from_step, straight.steps / 2);
  for (const RunSummary* s : {&written, &resumed}) {
    EXPECT_EQ(s->steps, straight.steps);
    EXPECT_EQ(s->stress, straight.stress);  // bit-identical
    EXPECT_EQ(s->mu, straight.mu);
    EXPECT_EQ(s->mu_stderr, straight.mu_stderr);
    EXPECT_EQ(s->lode_angle_stress, straight.lode_angle_stress);
    EXPECT_EQ(s->cell_reductions, straight.cell_reductions);
    EXPECT_EQ(s->volume_fraction, straight.volume_fraction);
  }
  // A checkpoint of a different run is refused with the differing setting named.
  RunOptions other = c;
  other.mu_s = 0.2;
  try {
    RunSteadyState(other);
    ADD_FAILURE() << "expected a refusal";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("mu_s"), std::string::npos) << e.what();
  }
}

TEST(BlowUp, NamesTheStepAndKeepsTheCheckpoint) {
  RunOptions o = Smoke(lode::FlowType::SimpleShear());
  // A tight overlap bound that the compressing packing exceeds after a few tens of steps.
  o.max_overlap = 4e-3;
  o.checkpoint_path = TempPath("blowup.ckpt");
  std::filesystem::remove(o.checkpoint_path);
  o.checkpoint_every = 10;
  try {
    RunSteadyState(o);
    ADD_FAILURE() << "expected a blow-up";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("blow-up at step"), std::string::npos) << what;
    EXPECT_NE(what.find("last checkpoint kept"), std::string::npos) << what;
  }
  EXPECT_TRUE(std::filesystem::exists(o.checkpoint_path));
}

}  // namespace
