#pragma once
// The grid of a sweep: which DEM points (mu_s x I x flow type x seed) to run and at what
// fidelity. A SWEEP.json config (docs/sweeps.md) is read once, its overrides are checked
// against dem::RunOptions right then (an unknown knob or an out-of-range value is refused when
// the config is read, not when the points run), and the grid is expanded into SweepPoints in
// one canonical order, so that a serial, a sharded and an MPI sweep of the same config name and
// order the points alike and write identical datasets.

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "lode/constitutive/flow_type.hpp"
#include "lode/dem/fidelity.hpp"
#include "lode/dem/protocol.hpp"

namespace lode::sweep {

// One entry of the config's "overrides": a run option that every point gets. The name is a
// `lode dem run` option without its dashes ("dt", "target-pressure", "contact-velocity") or a
// dem::RunOptions JSON key (run_options_json.hpp; "skin", "fidelity.timestep").
struct SweepOverride {
  std::string name;          // as written in the config
  std::string value_text;    // the value as the fidelity label writes it ("0.02", "full")
  std::string options_json;  // the RunOptions JSON it applies, e.g. {"fidelity":{"timestep":0.02}}
  bool fidelity_knob = false;  // one of the Fidelity knobs (changes the preset's cost)
};

struct SweepConfig {
  std::string name = "sweep";
  std::vector<double> mu_s;
  std::vector<double> inertial_numbers;
  std::vector<FlowType> flows;
  std::vector<std::uint64_t> seeds = {1};
  std::string fidelity = "quick";        // preset name
  std::vector<SweepOverride> overrides;  // in config order
  int threads_per_run = 1;
  // Checkpoint interval of every run, in steps; "auto" picks about 30 s of wall time from the
  // cost model's measured throughput.
  std::string checkpoint_every = "auto";
  // "continuation": "none" (default) or "descending-inertial-number": each point starts from
  // the final state of the point at the next-higher I of its chain (continuation.hpp).
  std::string continuation = "none";
  std::string source_json;  // the config as read (compact JSON text), for the dataset sidecar

  // The preset with the overrides' Fidelity knobs applied (name: the preset's). What the cost
  // model and the dataset sidecar describe.
  dem::Fidelity resolved_fidelity;
  // Run options common to every point (preset, overrides, threads); PointRunOptions adds the
  // point. Its fidelity is resolved_fidelity named "<preset>+overrides" when a knob is
  // overridden, as `lode dem run` names it.
  dem::RunOptions base_options;

  // "quick", or "quick+particles=500+dt=0.01" with the overrides: the dataset's `fidelity`.
  std::string FidelityLabel() const;

  bool IsValid(std::string* error) const;
};

// Parses a config (JSON text); throws std::invalid_argument naming `origin` and the bad key.
SweepConfig ParseSweepConfig(const std::string& json_text, const std::string& origin);
SweepConfig LoadSweepConfig(const std::filesystem::path& path);

// A config for one point and a fidelity preset with overrides, given as name -> value text
// (e.g. from `lode lammps export --dt 0.01`). Throws std::invalid_argument.
SweepConfig SinglePointConfig(const std::string& fidelity,
                              const std::vector<std::pair<std::string, double>>& knob_overrides);

// The identity of a point inside any dataset: two rows with equal keys are the same run.
struct PointKey {
  FlowType flow;
  double inertial_number = 0.0;
  double mu_s = 0.0;
  std::uint64_t seed = 0;

  // Canonical order of rows in a dataset: mu_s, I, then flows from TXC to TXE, simple shear
  // last, then seed. Values equal to 1e-9 relative count as equal.
  friend bool operator<(const PointKey& a, const PointKey& b);
  friend bool operator==(const PointKey& a, const PointKey& b);
};

struct SweepPoint {
  std::size_t index = 0;  // position in the canonical order of the grid
  double mu_s = 0.0;
  double inertial_number = 0.0;
  FlowType flow;
  std::uint64_t seed = 1;
  std::string id;  // file-name-safe, unique in the grid, e.g. "mu0.1_I0.01_lode-15_s1"

  PointKey Key() const;
  std::string Describe() const;  // "mu_s=0.1 I=0.01 txc seed=1"
};

// Every point of the grid, in canonical order (PointKey order).
std::vector<SweepPoint> ExpandGrid(const SweepConfig& config);

// The points that shard `shard` of `shards` runs: every shards-th point of the canonical
// order, starting at `shard`. Interleaving spreads cheap and costly points over the shards.
std::vector<SweepPoint> SelectShard(const std::vector<SweepPoint>& points, int shard, int shards);

// The run options of one point: the config's base options with the point's flow, I, mu_s and
// seed, checkpointing to `checkpoint_path` every `checkpoint_every` steps and resuming from it.
dem::RunOptions PointRunOptions(const SweepConfig& config, const SweepPoint& point,
                                const std::string& checkpoint_path, std::int64_t checkpoint_every);

// Shortest text that round-trips a double (used in ids, labels and keys).
std::string FormatNumber(double value);

}  // namespace lode::sweep
