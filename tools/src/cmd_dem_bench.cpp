// `lode dem bench`: fixed-work timing on a LAMMPS data file, for side-by-side comparison with
// LAMMPS on the very same system (bench/lammps_compare.sh). Constant-volume simple shear with
// the decks' settings: gran/hooke/history kn = kt = 1, gamma_n 0.5, gamma_t 0.25, dt 0.02,
// velocity gradient L_xy = shear rate, Lees-Edwards flips. Prints one JSON object.
#include "command.hpp"

#include "lode/constitutive/version.hpp"
#include "lode/dem/lammps_data.hpp"
#include "lode/dem/system.hpp"

#include <nlohmann/json.hpp>

#include <chrono>
#include <ctime>
#include <fstream>
#include <iostream>
#include <string>

namespace {

struct BenchArgs {
  std::string data;
  long long steps = 10000;
  long long warmup = 0;
  double shear_rate = 3e-4;
  double mu_s = 0.1;
  int threads = 1;
  double skin = 0.25;
  std::string contact_velocity = "peculiar";
  long long sample_every = 0;
  bool no_sort = false;
  std::string out;
};

void RunBench(const BenchArgs& a) {
  using lode::tools::UsageError;
  if (a.steps < 1) throw UsageError("--steps must be >= 1");
  if (a.warmup < 0) throw UsageError("--warmup must be >= 0");
  if (a.threads < 1) throw UsageError("--threads must be >= 1");
  if (!(a.skin > 0.0)) throw UsageError("--skin must be > 0");
  if (!(a.mu_s >= 0.0)) throw UsageError("--mu-s must be >= 0");
  if (a.sample_every < 0) throw UsageError("--sample-every must be >= 0");
  lode::dem::SystemOptions opt;
  if (!lode::dem::ParseContactVelocity(a.contact_velocity, &opt.contact_velocity))
    throw UsageError("--contact-velocity must be peculiar or full");
  opt.contact.mu_s = a.mu_s;
  opt.skin = a.skin;
  opt.threads = a.threads;
  opt.dt = 0.02;
  opt.spatial_sort = !a.no_sort;
  opt.cell_policy = lode::dem::CellPolicy::kLeesEdwards;
  lode::dem::LammpsData data = lode::dem::ReadLammpsData(a.data);
  const auto t_setup = std::chrono::steady_clock::now();
  lode::dem::System sys(opt, std::move(data.particles), data.cell);
  Eigen::Matrix3d l = Eigen::Matrix3d::Zero();
  l(0, 1) = a.shear_rate;
  sys.set_velocity_gradient(l);
  sys.setup_forces(false);
  if (a.warmup > 0) sys.run(a.warmup, a.sample_every, false);
  const std::int64_t builds0 = sys.counters().list_builds;
  const auto t0 = std::chrono::steady_clock::now();
  const std::clock_t c0 = std::clock();
  sys.run(a.steps, a.sample_every, true);
  const std::clock_t c1 = std::clock();
  const auto t1 = std::chrono::steady_clock::now();
  // Process CPU time (all threads): on a shared, oversubscribed machine the wall time mostly
  // measures the load, CPU time the work.
  const double cpu = static_cast<double>(c1 - c0) / CLOCKS_PER_SEC;
  const double wall = std::chrono::duration<double>(t1 - t0).count();
  const double setup = std::chrono::duration<double>(t0 - t_setup).count();
  const lode::dem::StressSample& st = sys.last_stress();
  const Eigen::Matrix3d cauchy = st.cauchy();
  nlohmann::json j;
  j["command"] = lode::tools::invocation();
  j["version"] = lode::version();
  j["conventions"] =
      "stress: Cauchy, tension positive (T = -Pi); pressure_tensor: Pi, compression positive; "
      "row-major 9 components (Pi[a][b] = sum r_a F_b / V + kinetic)";
  j["lammps_data"] = a.data;
  j["particles"] = sys.size();
  j["steps"] = a.steps;
  j["warmup_steps"] = a.warmup;
  j["threads"] = a.threads;
  j["mu_s"] = a.mu_s;
  j["shear_rate"] = a.shear_rate;
  j["skin"] = a.skin;
  j["contact_velocity"] = a.contact_velocity;
  j["spatial_sort"] = !a.no_sort;
  j["wall_seconds"] = wall;
  j["setup_seconds"] = setup;
  j["particle_steps_per_second"] = static_cast<double>(sys.size()) * a.steps / wall;
  j["cpu_seconds"] = cpu;
  j["particle_steps_per_cpu_second"] = static_cast<double>(sys.size()) * a.steps / cpu;
  j["ns_per_particle_step"] = 1e9 * wall / (static_cast<double>(sys.size()) * a.steps);
  j["list_builds"] = sys.counters().list_builds - builds0;
  j["listed_pairs_per_particle"] = static_cast<double>(sys.counters().listed_pairs) / sys.size();
  j["coordination"] = st.coordination;
  j["max_overlap"] = st.max_overlap;
  j["volume_fraction"] = sys.volume_fraction();
  j["pressure"] = st.pressure();
  j["mu"] = cauchy(0, 1) / st.pressure();  // sigma_xy / P = -Pi_xy / P (> 0 for u_x = g y)
  std::vector<double> stress, pt, vir;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) {
      stress.push_back(cauchy(r, c));
      pt.push_back(st.total(r, c));
      vir.push_back(st.virial(r, c));
    }
  j["stress"] = stress;
  j["pressure_tensor"] = pt;
  j["virial_pressure_tensor"] = vir;
  const std::string text = j.dump(2);
  if (!a.out.empty()) {
    std::ofstream f(a.out);
    if (!f) throw std::runtime_error("cannot write " + a.out);
    f << text << "\n";
  }
  std::cout << text << "\n";
}

void Setup(CLI::App& parent) {
  CLI::App* dem = nullptr;
  for (auto* s : parent.get_subcommands([](CLI::App* x) { return x->get_name() == "dem"; }))
    dem = s;
  if (!dem) {
    dem = parent.add_subcommand("dem", "Discrete-element simulations");
    dem->require_subcommand(1);
  }
  auto args = std::make_shared<BenchArgs>();
  CLI::App* cmd = dem->add_subcommand(
      "bench", "Fixed-work timing: constant-volume simple shear from a LAMMPS data file");
  cmd->add_option("--lammps-data", args->data, "LAMMPS data file (atom style sphere)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--steps", args->steps, "timed steps")->capture_default_str();
  cmd->add_option("--warmup", args->warmup, "untimed steps before timing")->capture_default_str();
  cmd->add_option("--shear-rate", args->shear_rate, "shear rate (1/tau)")->capture_default_str();
  cmd->add_option("--mu-s", args->mu_s, "sliding friction coefficient")->capture_default_str();
  cmd->add_option("--threads", args->threads, "OpenMP threads")->capture_default_str();
  cmd->add_option("--skin", args->skin, "neighbour skin (a)")->capture_default_str();
  cmd->add_option("--contact-velocity", args->contact_velocity,
                  "peculiar (remap x) or full (remap v)")
      ->capture_default_str();
  cmd->add_option("--sample-every", args->sample_every,
                  "sample stress every N steps (0: only the last step)")
      ->capture_default_str();
  cmd->add_flag("--no-sort", args->no_sort, "do not re-sort particles spatially at rebuilds");
  cmd->add_option("--out", args->out, "also write the JSON to this file");
  cmd->callback([args]() { RunBench(*args); });
}

}  // namespace

LODE_REGISTER_COMMAND(Setup, 40);
