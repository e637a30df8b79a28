// `lode dem bench`: fixed-work timing on a LAMMPS data file, for side-by-side comparison with
// LAMMPS on the very same system (bench/lammps_compare.sh). Constant-volume simple shear with
// the decks' settings: gran/hooke/history kn = kt = 1, gamma_n 0.5, gamma_t 0.25, dt 0.02,
// velocity gradient L_xy = shear rate, Lees-Edwards flips. Prints one JSON object.
//
// Long runs (bench/lammps_longrun.sh): with --sample-every K the stress is sampled on every step
// that is a multiple of K (as LAMMPS `fix ave/time K 1 K`), and the JSON gets an "average"
// object: means over a window (default: the second half of the timed run) of P, sigma_xy and
// mu = sigma_xy / P, total (peculiar kinetic + virial, = LAMMPS `compute pressure` with
// temp/deform under remap v, plain temp under remap x) and virial only (= `pressure NULL
// virial`), with block-averaged standard errors (BlockAverager, dem_methods.md §4: blocks
// equal in steps, i.e. in strain). Signs (docs/conventions.md §2): sigma = -Pi, sigma_xy = -pxy.
#include "cli_grammar.hpp"
#include "command.hpp"

#include "lode/constitutive/file_io.hpp"
#include "lode/constitutive/version.hpp"
#include "lode/dem/block_average.hpp"
#include "lode/dem/lammps_data.hpp"
#include "lode/dem/system.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <iostream>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

namespace {

struct BenchArgs {
  std::string data;
  long long steps = 10000;
  long long warmup = 0;
  double shear_rate = 3e-4;
  double mu_s = 0.1;
  int threads = 1;
  double skin = 0.25;
  double near_skin = lode::dem::SystemOptions{}.near_skin;
  std::string contact_velocity = "peculiar";
  long long sample_every = 0;
  double average_from_strain = -1.0;  // < 0: second half of the timed run
  int blocks = 10;
  std::string series;
  bool no_sort = false;
  bool wrap_atoms = false;
  std::string out;
};

// Components of one sample: Pi total (9, row-major), Pi virial (9), coordination.
constexpr int kTotal = 0;
constexpr int kVirial = 9;
constexpr int kCoordination = 18;
constexpr int kComponents = 19;
// LAMMPS pressure-vector order: xx yy zz xy xz yz.
constexpr std::pair<int, int> kVoigtSlots[6] = {{0, 0}, {1, 1}, {2, 2}, {0, 1}, {0, 2}, {1, 2}};

double Pressure(const Eigen::VectorXd& m, int base) {
  return (m[base + 0] + m[base + 4] + m[base + 8]) / 3.0;
}
// sigma_xy = -Pi_xy, the LAMMPS pxy slot (sum r_x F_y), > 0 for u_x = rate * y.
double ShearStress(const Eigen::VectorXd& m, int base) {
  return -m[base + 1];
}
double Friction(const Eigen::VectorXd& m, int base) {
  return ShearStress(m, base) / Pressure(m, base);
}

Eigen::VectorXd SampleVector(const lode::dem::StressSample& st) {
  Eigen::VectorXd v(kComponents);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) {
      v[kTotal + 3 * r + c] = st.total(r, c);
      v[kVirial + 3 * r + c] = st.virial(r, c);
    }
  v[kCoordination] = st.coordination;
  return v;
}

// Means and block standard errors of P, sigma_xy, mu for one part (total or virial).
nlohmann::json PartAverage(const lode::dem::BlockAverager& avg, int base) {
  const Eigen::VectorXd mean = avg.Mean();
  nlohmann::json j;
  j["pressure"] = Pressure(mean, base);
  j["pressure_stderr"] =
      avg.StandardError([base](const Eigen::VectorXd& m) { return Pressure(m, base); });
  j["shear_stress"] = ShearStress(mean, base);
  j["shear_stress_stderr"] =
      avg.StandardError([base](const Eigen::VectorXd& m) { return ShearStress(m, base); });
  // mu of the averaged stress (ratio of means); its error from the spread of the block ratios.
  j["mu"] = Friction(mean, base);
  j["mu_stderr"] =
      avg.StandardError([base](const Eigen::VectorXd& m) { return Friction(m, base); });
  std::vector<double> pi;
  for (int k = 0; k < 9; ++k) pi.push_back(mean[base + k]);
  j["pressure_tensor"] = pi;
  return j;
}

void RunBench(const BenchArgs& a) {
  using lode::tools::UsageError;
  if (a.steps < 1) throw UsageError("--steps must be >= 1");
  if (a.warmup < 0) throw UsageError("--warmup must be >= 0");
  if (a.threads < 1) throw UsageError("--threads must be >= 1");
  if (!(a.skin > 0.0)) throw UsageError("--skin must be > 0");
  if (!(a.near_skin >= 0.0 && a.near_skin <= a.skin))
    throw UsageError("--near-skin must lie in [0, --skin]");
  if (!(a.mu_s >= 0.0)) throw UsageError("--mu-s must be >= 0");
  if (a.sample_every < 0) throw UsageError("--sample-every must be >= 0");
  if (a.blocks < 2) throw UsageError("--blocks must be >= 2");
  if (a.average_from_strain >= 0.0 && !(a.shear_rate > 0.0))
    throw UsageError("--average-from-strain needs --shear-rate > 0");
  if (!a.series.empty() && a.sample_every == 0)
    throw UsageError("--series needs --sample-every > 0");
  lode::dem::SystemOptions opt;
  if (!lode::dem::ParseContactVelocity(a.contact_velocity, &opt.contact_velocity))
    throw UsageError("--contact-velocity must be peculiar or full");
  opt.contact.mu_s = a.mu_s;
  opt.skin = a.skin;
  opt.near_skin = a.near_skin;
  opt.threads = a.threads;
  opt.dt = 0.02;
  opt.spatial_sort = !a.no_sort;
  opt.cell_policy = lode::dem::CellPolicy::kLeesEdwards;
  if (!a.out.empty()) lode::io::ProbeOutput(a.out);
  if (!a.series.empty()) lode::io::ProbeOutput(a.series);
  lode::dem::LammpsReadOptions read_options;
  read_options.wrap_atoms = a.wrap_atoms;
  lode::dem::LammpsData data = lode::dem::ReadLammpsData(a.data, read_options);
  const auto t_setup = std::chrono::steady_clock::now();
  lode::dem::System sys(opt, std::move(data.particles), data.cell);
  Eigen::Matrix3d l = Eigen::Matrix3d::Zero();
  l(0, 1) = a.shear_rate;
  sys.SetVelocityGradient(l);
  sys.SetupForces(false);
  if (a.warmup > 0) sys.Run(a.warmup, a.sample_every, false);
  const std::int64_t builds0 = sys.Counters().list_builds;
  const std::int64_t near_builds0 = sys.Counters().near_builds;
  // Averaging window in steps (the abscissa of the blocks); strain = step * dt * rate counted
  // from the data file (warm-up included). The end lies half a sample interval past the last
  // step so that the last sample falls inside [begin, end).
  const double strain_per_step = a.shear_rate * opt.dt;
  const std::int64_t first_step = sys.StepCount();
  const std::int64_t end_step = first_step + a.steps;
  std::int64_t from_step = first_step + a.steps / 2;
  if (a.average_from_strain >= 0.0)
    from_step = static_cast<std::int64_t>(std::llround(a.average_from_strain / strain_per_step));
  if (a.sample_every > 0 && from_step >= end_step)
    throw UsageError("--average-from-strain lies beyond the end of the run");
  if (a.sample_every > 0) {
    const std::int64_t k = a.sample_every;
    if ((std::max<std::int64_t>(from_step, first_step + 1) + k - 1) / k * k > end_step)
      throw UsageError("no stress sample falls in the averaging window (--sample-every too large)");
  }
  lode::dem::BlockAverager avg;
  std::ostringstream series;
  if (a.sample_every > 0) {
    avg = lode::dem::BlockAverager(a.blocks, kComponents, static_cast<double>(from_step),
                                   static_cast<double>(end_step) + 0.5 * a.sample_every);
    if (!a.series.empty()) {
      series << "# step  Pi_total xx yy zz xy xz yz  Pi_virial xx yy zz xy xz yz "
                "(compression positive, LAMMPS pxx.. slots)\n";
      series.precision(17);
    }
  }
  const auto t0 = std::chrono::steady_clock::now();
  const std::clock_t c0 = std::clock();
  if (a.sample_every == 0) {
    sys.Run(a.steps, 0, true);
  } else {
    // Run to the next multiple of K, sample there (the virial is only tallied on that step).
    while (sys.StepCount() < end_step) {
      const std::int64_t k = a.sample_every;
      const std::int64_t next = std::min(end_step, (sys.StepCount() / k + 1) * k);
      sys.Run(next - sys.StepCount(), 0, true);
      if (next % k != 0) continue;  // the final step off the grid: last_stress only
      const lode::dem::StressSample& st = sys.LastStress();
      avg.Add(static_cast<double>(next), SampleVector(st));
      if (!a.series.empty()) {
        series << next;
        for (const Eigen::Matrix3d* m : {&st.total, &st.virial})
          for (const auto& [r, c] : kVoigtSlots) series << ' ' << (*m)(r, c);
        series << '\n';
      }
    }
  }
  const std::clock_t c1 = std::clock();
  const auto t1 = std::chrono::steady_clock::now();
  // Process CPU time (all threads): on a shared, oversubscribed machine the wall time mostly
  // measures the load, CPU time the work.
  const double cpu = static_cast<double>(c1 - c0) / CLOCKS_PER_SEC;
  const double wall = std::chrono::duration<double>(t1 - t0).count();
  const double setup = std::chrono::duration<double>(t0 - t_setup).count();
  const lode::dem::StressSample& st = sys.LastStress();
  const Eigen::Matrix3d cauchy = st.Cauchy();
  nlohmann::json j;
  j["command"] = lode::tools::Invocation();
  j["version"] = lode::Version();
  j["conventions"] =
      "stress: Cauchy, tension positive (T = -Pi); pressure_tensor: Pi, compression positive; "
      "row-major 9 components (Pi[a][b] = sum r_a F_b / V + kinetic)";
  j["lammps_data"] = a.data;
  j["particles"] = sys.Size();
  j["steps"] = a.steps;
  j["warmup_steps"] = a.warmup;
  j["threads"] = a.threads;
  j["mu_s"] = a.mu_s;
  j["shear_rate"] = a.shear_rate;
  j["skin"] = a.skin;
  j["near_skin"] = a.near_skin;
  j["contact_velocity"] = a.contact_velocity;
  j["spatial_sort"] = !a.no_sort;
  j["wall_seconds"] = wall;
  j["setup_seconds"] = setup;
  j["particle_steps_per_second"] = static_cast<double>(sys.Size()) * a.steps / wall;
  j["cpu_seconds"] = cpu;
  j["particle_steps_per_cpu_second"] = static_cast<double>(sys.Size()) * a.steps / cpu;
  j["ns_per_particle_step"] = 1e9 * wall / (static_cast<double>(sys.Size()) * a.steps);
  j["list_builds"] = sys.Counters().list_builds - builds0;
  j["near_builds"] = sys.Counters().near_builds - near_builds0;
  j["near_pairs_per_particle"] =
      static_cast<double>(sys.Counters().near_pairs) / static_cast<double>(sys.Size());
  j["listed_pairs_per_particle"] = static_cast<double>(sys.Counters().listed_pairs) / sys.Size();
  j["coordination"] = st.coordination;
  j["max_overlap"] = st.max_overlap;
  j["volume_fraction"] = sys.VolumeFraction();
  j["pressure"] = st.Pressure();
  j["mu"] = cauchy(0, 1) / st.Pressure();  // sigma_xy / P = -Pi_xy / P (> 0 for u_x = g y)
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
  if (a.sample_every > 0) {
    nlohmann::json av;
    av["sample_every"] = a.sample_every;
    av["blocks"] = a.blocks;
    av["filled_blocks"] = avg.FilledBlocks();
    av["samples"] = avg.Samples();
    av["step_window"] = {from_step, end_step};
    av["strain_window"] = {strain_per_step * static_cast<double>(from_step),
                           strain_per_step * static_cast<double>(end_step)};
    av["stderr_method"] =
        "sd of the block values / sqrt(blocks), blocks equal in steps over the window; mu = "
        "mean sigma_xy / mean P, its error from the block ratios";
    av["total"] = PartAverage(avg, kTotal);
    av["virial"] = PartAverage(avg, kVirial);
    av["coordination"] = avg.Mean()[kCoordination];
    j["average"] = av;
  }
  const std::string text = j.dump(2);
  if (!a.series.empty()) lode::io::WriteFileAtomic(a.series, series.str());
  if (!a.out.empty()) lode::io::WriteFileAtomic(a.out, text + "\n");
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
      ->check(lode::tools::InputFile());
  cmd->add_option("--steps", args->steps, "timed steps")->capture_default_str();
  cmd->add_option("--warmup", args->warmup, "untimed steps before timing")->capture_default_str();
  cmd->add_option("--shear-rate", args->shear_rate, "shear rate (1/tau)")->capture_default_str();
  cmd->add_option("--mu-s", args->mu_s, "sliding friction coefficient")->capture_default_str();
  cmd->add_option("--threads", args->threads, "OpenMP threads")->capture_default_str();
  cmd->add_option("--skin", args->skin, "neighbour skin (a)")->capture_default_str();
  cmd->add_option("--near-skin", args->near_skin,
                  "skin of the second-level contact list (a; 0 = off; speed only)")
      ->capture_default_str();
  cmd->add_option("--contact-velocity", args->contact_velocity,
                  "peculiar (remap x) or full (remap v)")
      ->capture_default_str();
  cmd->add_option("--sample-every", args->sample_every,
                  "sample stress on every step that is a multiple of N and average it "
                  "(0: only the last step)")
      ->capture_default_str();
  cmd->add_option("--average-from-strain", args->average_from_strain,
                  "start of the averaging window (shear strain from the data file; default: "
                  "second half of the timed run)");
  cmd->add_option("--blocks", args->blocks, "blocks for the standard errors")
      ->capture_default_str();
  cmd->add_option("--series", args->series,
                  "write every stress sample (step, Pi total and virial) to this file");
  cmd->add_flag("--no-sort", args->no_sort, "do not re-sort particles spatially at rebuilds");
  cmd->add_flag("--wrap-atoms", args->wrap_atoms,
                "wrap atoms outside the data file's box into it (otherwise they are refused)");
  cmd->add_option("--out", args->out, "also write the JSON to this file");
  cmd->callback([args]() { RunBench(*args); });
}

}  // namespace

LODE_REGISTER_COMMAND(Setup, 40);
