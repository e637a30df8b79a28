// Checkpoints (resume) and final-state files (continuation) of a steady-state run
// (steady_state_run.hpp; byte streams of checkpoint.hpp).
#include "lode/constitutive/version.hpp"
#include "lode/dem/checkpoint.hpp"
#include "steady_state_run.hpp"

#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace lode::dem {
namespace {

// Both files are checkpoint containers (checkpoint.hpp: format version, identity, XXH3-64 of
// the payload). A checkpoint's identity is the run's fingerprint; a state file's is kStateKind
// (a continuation checks the fields it needs itself).
constexpr const char* kStateKind = "lode-dem-run-state-v1";

void PutGkr(CheckpointWriter& w, const GkrCell::State& gs) {
  w.PutDoubles(gs.rates.data(), 3);
  w.PutDoubles(gs.strain.data(), 3);
  w.PutDoubles(gs.theta.data(), 2);
  w.PutI64(gs.rounded[0]);
  w.PutI64(gs.rounded[1]);
  for (int k = 0; k < 9; ++k) w.PutI64(gs.integer_basis.data()[k]);
  w.PutDouble(gs.initial_scale);
  w.PutDouble(gs.log_scale);
  for (int k = 0; k < 9; ++k) w.PutI64(gs.change_total.data()[k]);
  w.PutBool(gs.change_valid);
  w.PutI64(gs.reductions);
}

GkrCell::State GetGkr(CheckpointReader& r) {
  GkrCell::State gs;
  // (One read per statement: argument evaluation order is unspecified.)
  r.GetDoubles(gs.rates.data(), 3);
  r.GetDoubles(gs.strain.data(), 3);
  r.GetDoubles(gs.theta.data(), 2);
  gs.rounded[0] = static_cast<int>(r.GetI64());
  gs.rounded[1] = static_cast<int>(r.GetI64());
  for (int k = 0; k < 9; ++k) gs.integer_basis.data()[k] = static_cast<int>(r.GetI64());
  gs.initial_scale = r.GetDouble();
  gs.log_scale = r.GetDouble();
  for (int k = 0; k < 9; ++k) gs.change_total.data()[k] = r.GetI64();
  gs.change_valid = r.GetBool();
  gs.reductions = r.GetI64();
  return gs;
}

// Value of `key` in "key=value" lines ("" if absent).
std::string Field(const std::string& lines, const std::string& key) {
  std::istringstream in(lines);
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind(key + "=", 0) == 0) return line.substr(key.size() + 1);
  }
  return "";
}

}  // namespace

void SteadyStateRun::WriteCheckpoint() {
  const System& sys = *system_;
  CheckpointWriter w;
  std::ostringstream engine_bytes;
  sys.SaveState(engine_bytes);
  w.PutString(engine_bytes.str());
  if (lode_) PutGkr(w, gkr_->GetState());
  w.PutBool(ps_.equilibrated);
  w.PutDouble(ps_.equilibration_end_strain);
  w.PutDouble(ps_.window_start);
  w.PutDouble(ps_.window_end);
  w.PutI64(ps_.end_step);
  w.PutDouble(ps_.min_width_ratio);
  w.PutDouble(ps_.max_overlap_seen);
  w.PutDouble(ps_.last_mu);
  w.PutDouble(ps_.last_pressure);
  w.PutI64(ps_.basis_changes);
  w.PutI64(ps_.list_builds);
  w.PutDouble(ps_.wall_before + WallNow());
  if (ps_.equilibrated && !o_.fidelity.Targeted()) {
    const BlockAverager::State bs = averager_.GetState();
    w.PutI64(bs.blocks);
    w.PutI64(bs.components);
    w.PutDouble(bs.begin);
    w.PutDouble(bs.end);
    w.PutU64(bs.sums.size());
    w.PutDoubles(bs.sums.data(), bs.sums.size());
    w.PutU64(bs.counts.size());
    for (long c : bs.counts) w.PutI64(c);
  }
  w.PutI64(ps_.origin_step);
  w.PutI64(ps_.next_check_step);
  w.PutI64(ps_.stop);
  const std::vector<double> series = series_.GetState();
  w.PutU64(series.size());
  w.PutDoubles(series.data(), series.size());
  WriteCheckpointFile(o_.checkpoint_path, fingerprint_, w.Bytes());
  last_checkpoint_step_ = sys.StepCount();
}

void SteadyStateRun::Resume() {
  // Format version, identity (the options fingerprint) and checksum: checkpoint.hpp.
  CheckpointReader r = ReadCheckpointFile(o_.checkpoint_path, fingerprint_);
  // load_state replaces particles and cell, but the constructor builds a random state first
  // (cost: one relaxation of the initial state, small next to a run).
  system_ = std::make_unique<System>(so_);
  std::istringstream engine_bytes(r.GetString());
  try {
    system_->LoadState(engine_bytes);
  } catch (const std::runtime_error& e) {
    r.Fail(e.what());
  }
  if (lode_) {
    const GkrCell::State gs = GetGkr(r);
    gkr_.emplace(gs.rates, 1.0, go_);
    gkr_->SetState(gs);
  }
  ps_.equilibrated = r.GetBool();
  ps_.equilibration_end_strain = r.GetDouble();
  ps_.window_start = r.GetDouble();
  ps_.window_end = r.GetDouble();
  ps_.end_step = r.GetI64();
  ps_.min_width_ratio = r.GetDouble();
  ps_.max_overlap_seen = r.GetDouble();
  ps_.last_mu = r.GetDouble();
  ps_.last_pressure = r.GetDouble();
  ps_.basis_changes = r.GetI64();
  ps_.list_builds = r.GetI64();
  ps_.wall_before = r.GetDouble();
  if (ps_.equilibrated && !o_.fidelity.Targeted()) {
    BlockAverager::State bs;
    bs.blocks = static_cast<int>(r.GetI64());
    bs.components = static_cast<int>(r.GetI64());
    bs.begin = r.GetDouble();
    bs.end = r.GetDouble();
    bs.sums.resize(r.GetCount(8));
    r.GetDoubles(bs.sums.data(), bs.sums.size());
    bs.counts.resize(r.GetCount(8));
    for (auto& c : bs.counts) c = static_cast<long>(r.GetI64());
    averager_.SetState(bs);
  }
  ps_.origin_step = r.GetI64();
  ps_.next_check_step = r.GetI64();
  ps_.stop = static_cast<int>(r.GetI64());
  std::vector<double> series(r.GetCount(8));
  r.GetDoubles(series.data(), series.size());
  series_.SetState(series);
  if (!r.AtEnd()) r.Fail("trailing bytes");
  ps_.resumed = true;
  ps_.start_step = system_->StepCount();
}

void SteadyStateRun::WriteState(const std::string& path) const {
  std::ostringstream d;
  d << "flow=" << (lode_ ? "lode" : "simple-shear") << "\n"
    << "theta_deg=" << o_.flow.ThetaDeg() << "\n"
    << "particles=" << system_->Size() << "\n"
    << "mu_s=" << o_.mu_s << "\n"
    << "inertial_number=" << o_.inertial_number << "\n"
    << "target_pressure=" << o_.fidelity.target_pressure << "\n"
    << "step=" << system_->StepCount() << "\n"
    << "version=" << lode::Version() << "\n";
  CheckpointWriter w;
  w.PutString(d.str());
  std::ostringstream engine_bytes;
  system_->SaveState(engine_bytes);
  w.PutString(engine_bytes.str());
  w.PutBool(lode_);
  if (lode_) PutGkr(w, gkr_->GetState());
  WriteCheckpointFile(path, kStateKind, w.Bytes());
}

void SteadyStateRun::StartFromState(const std::string& path) {
  CheckpointReader r = ReadCheckpointFile(path, kStateKind);
  const std::string d = r.GetString();
  const bool saved_lode = Field(d, "flow") == "lode";
  if (saved_lode != lode_) {
    throw std::runtime_error(path + " holds a " + Field(d, "flow") +
                             " state; a continuation keeps the flow kind (simple shear or "
                             "an irrotational flow)");
  }
  if (Field(d, "particles") != std::to_string(so_.particles)) {
    throw std::runtime_error(path + " holds " + Field(d, "particles") +
                             " particles, the run asks for " + std::to_string(so_.particles));
  }
  system_ = std::make_unique<System>(so_);
  std::istringstream engine_bytes(r.GetString());
  try {
    system_->LoadState(engine_bytes);
  } catch (const std::runtime_error& e) {
    throw std::runtime_error(
        path + ": " + e.what() +
        " (a continuation keeps mu_s, dt, skin and the contact-velocity mode)");
  }
  const bool has_gkr = r.GetBool();
  if (has_gkr != lode_) throw std::runtime_error(path + ": inconsistent state");
  if (lode_) {
    // Every flow of the family shares the GKR lattice: the cell goes on at the new rates.
    GkrCell::State gs = GetGkr(r);
    gs.rates = principal_;
    gkr_.emplace(gs.rates, 1.0, go_);
    gkr_->SetState(gs);
  }
  if (!r.AtEnd()) r.Fail("trailing bytes");
  system_->SetVelocityGradient(l_);
  ps_.origin_step = system_->StepCount();
  ps_.start_step = ps_.origin_step;
}

}  // namespace lode::dem
