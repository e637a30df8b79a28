// `lode dem run`: one steady-state DEM point (docs/conventions.md §3) for simple shear or an
// irrotational flow of any Lode angle (generalized Kraynik–Reinelt cell), written as a JSON run
// record. Protocol and record keys: dem/include/lode/dem/protocol.hpp, run_record.hpp,
// docs/flow_types.md.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include "cli_grammar.hpp"
#include "command.hpp"
#include "lode/constitutive/file_io.hpp"
#include "lode/constitutive/flow_type.hpp"
#include "lode/dem/checkpoint.hpp"
#include "lode/dem/fidelity.hpp"
#include "lode/dem/lammps_data.hpp"
#include "lode/dem/particle_dump.hpp"
#include "lode/dem/protocol.hpp"
#include "lode/dem/run_options_json.hpp"
#include "lode/dem/run_record.hpp"

namespace lode::tools {
namespace {

struct DemRunCli {
  std::string options_file;  // --options: every run option from RunOptions JSON
  std::string flow = "simple-shear";
  std::optional<double> theta_deg;
  double inertial_number = 0.0;
  double mu_s = 0.0;
  std::string fidelity = "quick";
  std::optional<int> particles;
  std::optional<double> target_pressure, dt, equilibration_strain, equilibration_time, window_start,
      window_end;
  std::optional<int> blocks, sample_interval;
  std::optional<double> target_error_mu, target_error_theta_deg, max_strain;
  std::optional<bool> detect_start;
  std::string from_state, write_state;
  std::uint64_t seed = 1;
  int threads = 1;
  std::string contact_velocity = "peculiar";
  double skin = 0.25;
  double near_skin = 0.03;
  double max_overlap = 0.25;
  double barostat_max_rate = 1.0;
  double barostat_max_step = 1e-3;
  std::string checkpoint;
  std::int64_t checkpoint_every = 0;
  bool resume = false;
  bool keep_checkpoint = false;
  bool quiet = false;
  double progress_interval = 5.0;
  std::string out;
  std::string dump;  // particle dump (LAMMPS dump or .vtu series)
  std::int64_t dump_every = 0;
  std::string dump_format;  // "" = by extension
  std::string write_data;   // final state as a LAMMPS data file
};

CLI::App* FindOrCreateDem(CLI::App& parent) {
  CLI::App* dem = nullptr;
  for (auto* s : parent.get_subcommands([](CLI::App* a) { return a->get_name() == "dem"; })) {
    dem = s;
  }
  if (!dem) {
    dem = parent.add_subcommand("dem", "Discrete-element simulations");
    dem->require_subcommand(1);
  }
  return dem;
}

// The options that --options FILE replaces (everything but --out, --keep-checkpoint, --quiet).
constexpr const char* kRunOptionFlags[] = {"--target-error-mu",
                                           "--target-error-theta-deg",
                                           "--max-strain",
                                           "--detect-start",
                                           "--from-state",
                                           "--write-state",
                                           "--flow",
                                           "--theta-deg",
                                           "--inertial-number",
                                           "--mu-s",
                                           "--fidelity",
                                           "--particles",
                                           "--target-pressure",
                                           "--dt",
                                           "--equilibration-strain",
                                           "--equilibration-time",
                                           "--window-start",
                                           "--window-end",
                                           "--blocks",
                                           "--sample-interval",
                                           "--seed",
                                           "--threads",
                                           "--contact-velocity",
                                           "--skin",
                                           "--near-skin",
                                           "--max-overlap",
                                           "--barostat-max-rate",
                                           "--barostat-max-step",
                                           "--checkpoint",
                                           "--checkpoint-every",
                                           "--resume",
                                           "--progress-interval"};

dem::RunOptions FromOptionsFile(const DemRunCli& c, const CLI::App& run) {
  for (const char* flag : kRunOptionFlags) {
    if (run.count(flag) > 0) {
      throw UsageError(std::string(flag) + " cannot be combined with --options (set it in " +
                       c.options_file + ")");
    }
  }
  std::string text;
  try {
    text = io::ReadFile(c.options_file, io::kMaxConfigBytes, "run options");
  } catch (const std::exception& e) {
    throw UsageError("--options: " + std::string(e.what()));
  }
  dem::RunOptions o;
  try {
    o = dem::RunOptionsFromJson(text, c.options_file);
  } catch (const std::invalid_argument& e) {
    throw UsageError(e.what());
  }
  if (o.checkpoint_path.empty() && (o.checkpoint_every > 0 || o.resume)) {
    o.checkpoint_path = c.out + ".ckpt";
  }
  std::string error;
  if (!o.IsValid(&error)) throw UsageError(c.options_file + ": " + error);
  return o;
}

dem::RunOptions ToRunOptions(const DemRunCli& c, const CLI::App& run) {
  for (const char* flag : {"--inertial-number", "--mu-s"}) {
    if (run.count(flag) == 0) {
      throw UsageError(std::string(flag) + " is required (or --options FILE)");
    }
  }
  dem::RunOptions o;
  std::string flow_error;
  const auto flow = FlowType::Parse(c.flow, c.theta_deg, &flow_error);
  if (!flow) throw UsageError("--flow/--theta-deg: " + flow_error);
  o.flow = *flow;
  o.flow_name = c.flow;
  o.inertial_number = c.inertial_number;
  o.mu_s = c.mu_s;
  const auto preset = dem::FidelityPreset(c.fidelity);
  if (!preset) throw UsageError("--fidelity: unknown preset '" + io::Excerpt(c.fidelity) + "'");
  o.fidelity = *preset;
  dem::Fidelity& f = o.fidelity;
  bool overridden = false;
  auto take = [&](const auto& opt, auto& field) {
    if (opt) {
      field = *opt;
      overridden = true;
    }
  };
  take(c.particles, f.particles);
  take(c.target_pressure, f.target_pressure);
  take(c.dt, f.timestep);
  take(c.equilibration_strain, f.equilibration_strain);
  take(c.equilibration_time, f.equilibration_time);
  take(c.window_start, f.window_start);
  take(c.window_end, f.window_end);
  take(c.blocks, f.blocks);
  take(c.sample_interval, f.sample_interval);
  take(c.target_error_mu, f.target_error_mu);
  take(c.target_error_theta_deg, f.target_error_theta_deg);
  take(c.max_strain, f.max_strain);
  take(c.detect_start, f.detect_start);
  if (overridden) f.name = c.fidelity + "+overrides";
  o.seed = c.seed;
  o.threads = c.threads;
  if (!dem::ParseContactVelocity(c.contact_velocity, &o.contact_velocity)) {
    throw UsageError("--contact-velocity must be peculiar or full");
  }
  o.skin = c.skin;
  o.near_skin = c.near_skin;
  o.max_overlap = c.max_overlap;
  o.barostat_max_rate = c.barostat_max_rate;
  o.barostat_max_step = c.barostat_max_step;
  o.checkpoint_path = c.checkpoint.empty() ? c.out + ".ckpt" : c.checkpoint;
  o.checkpoint_every = c.checkpoint_every;
  o.resume = c.resume;
  o.progress_interval = c.progress_interval;
  o.from_state_path = c.from_state;
  o.write_state_path = c.write_state;
  std::string error;
  if (!o.IsValid(&error)) throw UsageError(error);
  return o;
}

void Run(const DemRunCli& c, const CLI::App& run) {
  const dem::RunOptions o = c.options_file.empty() ? ToRunOptions(c, run) : FromOptionsFile(c, run);
  // Fail early (exit 2) if an output cannot be written: a run must not compute for an hour and
  // then fail to write its record.
  try {
    io::ProbeOutput(c.out);
  } catch (const io::FileError& e) {
    throw UsageError(std::string("--out: ") + e.what());
  }
  if (o.checkpoint_every > 0 || o.resume) {
    try {
      io::ProbeOutput(o.checkpoint_path);
    } catch (const io::FileError& e) {
      throw UsageError(std::string("--checkpoint: ") + e.what());
    }
  }
  if (!o.write_state_path.empty()) {
    try {
      io::ProbeOutput(o.write_state_path);
    } catch (const io::FileError& e) {
      throw UsageError(std::string("--write-state: ") + e.what());
    }
  }
  dem::ProgressCallback progress;
  if (!c.quiet) {
    progress = [](const dem::RunProgress& p) {
      std::fprintf(stderr,
                   "lode dem run: step %lld/%lld strain %.3f%s mu %.4f P %.3e wall %.0f s "
                   "ETA %.0f s\n",
                   static_cast<long long>(p.step), static_cast<long long>(p.total_steps_estimate),
                   p.strain, p.equilibrated ? "" : " (equilibrating)", p.mu, p.pressure,
                   p.wall_seconds, p.eta_seconds);
    };
  }
  if (c.dump.empty() && (c.dump_every != 0 || !c.dump_format.empty())) {
    throw UsageError("--dump-every and --dump-format need --dump FILE");
  }
  if (!c.dump.empty() && c.dump_every < 1) throw UsageError("--dump needs --dump-every N >= 1");
  std::optional<dem::DumpFormat> format;
  if (!c.dump.empty()) {
    format = c.dump_format.empty() ? dem::DumpFormatForPath(c.dump)
                                   : dem::ParseDumpFormat(c.dump_format);
    if (!format) throw UsageError("--dump-format must be lammps or vtu");
  }
  std::unique_ptr<dem::ParticleDumpWriter> dump;
  if (format) dump = std::make_unique<dem::ParticleDumpWriter>(c.dump, *format, Invocation());
  dem::StepObserver observer;
  if (dump || !c.write_data.empty()) {
    observer = [&](std::int64_t step, double, const dem::System& sys, bool final) {
      const double time = static_cast<double>(step) * o.fidelity.timestep;
      if (dump && (final ? dump->LastStep() != step : step % c.dump_every == 0)) {
        dump->Write(step, time, sys.GetParticles(), sys.Cell(), sys.VelocityGradient());
      }
      if (final && !c.write_data.empty()) {
        dem::WriteLammpsData(c.write_data, sys.GetParticles(), sys.Cell(), sys.VelocityGradient());
      }
    };
  }
  const dem::RunSummary s = dem::RunSteadyState(o, progress, observer);
  if (dump) dump->Finish();
  dem::WriteRunRecord(o, s, Invocation(), c.out);
  if (!c.keep_checkpoint && !o.checkpoint_path.empty()) {
    std::error_code ec;
    std::filesystem::remove(o.checkpoint_path, ec);
  }
  if (!c.quiet) std::fprintf(stderr, "lode dem run: %s\n", s.BriefReport().c_str());
}

void Setup(CLI::App& parent) {
  CLI::App* dem = FindOrCreateDem(parent);
  auto c = std::make_shared<DemRunCli>();
  CLI::App* run = dem->add_subcommand(
      "run",
      "Run one steady-state DEM point (docs/conventions.md §3) and write its JSON run record.\n"
      "Flows: simple-shear (Lees-Edwards), lode --theta-deg T (T in [-30, 30]; -30 = TXC), "
      "txc, pure-shear, txe (generalized Kraynik-Reinelt cell). Presets: smoke, quick, "
      "standard, paper, targeted; every knob can be overridden. The time series is written "
      "beside the record (OUT without .json + .series.csv).");
  run->add_option("--flow", c->flow, "simple-shear | lode | txc | pure-shear | txe")
      ->check(CLI::IsMember({"simple-shear", "lode", "txc", "pure-shear", "txe"}))
      ->capture_default_str();
  run->add_option("--theta-deg", c->theta_deg, "Lode angle of the flow, degrees (-30 = TXC)");
  run->add_option("--options", c->options_file,
                  "every run option from this RunOptions JSON file (dem/run_options_json.hpp) "
                  "instead of the options below; only --out, --keep-checkpoint and --quiet go "
                  "with it")
      ->check(InputFile());
  run->add_option("--inertial-number", c->inertial_number,
                  "target inertial number I (required without --options)");
  run->add_option("--mu-s", c->mu_s, "sliding friction coefficient (required without --options)");
  run->add_option("--fidelity", c->fidelity, "preset: smoke | quick | standard | paper | targeted")
      ->capture_default_str();
  run->add_option("--particles", c->particles, "override: number of particles N");
  run->add_option("--target-pressure", c->target_pressure, "override: P_T (k/a)");
  run->add_option("--dt", c->dt, "override: time step (tau)");
  run->add_option("--equilibration-strain", c->equilibration_strain,
                  "override: strain eps_S of phase 2 (T_B = 0.2 tau)");
  run->add_option("--equilibration-time", c->equilibration_time,
                  "override: minimum time of phase 2 (tau)");
  run->add_option("--window-start", c->window_start, "override: averaging starts (eps_S)");
  run->add_option("--window-end", c->window_end, "override: averaging and run end (eps_S)");
  run->add_option("--blocks", c->blocks, "override: number of averaging blocks");
  run->add_option("--sample-interval", c->sample_interval,
                  "override: steps between stress samples / barostat updates");
  run->add_option("--target-error-mu", c->target_error_mu,
                  "override: run until the relative 1-sigma error of mu is at most this "
                  "(averaging window, see --detect-start; needs --max-strain)");
  run->add_option("--target-error-theta-deg", c->target_error_theta_deg,
                  "override: run until the 1-sigma error of theta_sigma (degrees) is at most this");
  run->add_option("--max-strain", c->max_strain,
                  "override: strain cap eps_S of a run with target errors");
  run->add_option("--detect-start", c->detect_start,
                  "override: a run with target errors averages from the start detected from its "
                  "mu series (true) or from --window-start (false; the detection is only "
                  "reported)");
  run->add_option("--from-state", c->from_state,
                  "continue from the final state of another run (file of --write-state)")
      ->check(InputFile());
  run->add_option("--write-state", c->write_state, "write the final state here for a continuation");
  run->add_option("--seed", c->seed, "random seed of the initial state")->capture_default_str();
  run->add_option("--threads", c->threads, "OpenMP threads")->capture_default_str();
  run->add_option("--contact-velocity", c->contact_velocity,
                  "peculiar (paper, LAMMPS remap x) | full (adds L r_ij, remap v)")
      ->capture_default_str();
  run->add_option("--skin", c->skin, "neighbour-list skin (a)")->capture_default_str();
  run->add_option("--near-skin", c->near_skin,
                  "skin of the second-level contact list (a; 0 = off; speed only, same physics)")
      ->capture_default_str();
  run->add_option("--max-overlap", c->max_overlap, "blow-up bound: overlap / smaller diameter")
      ->capture_default_str();
  run->add_option("--barostat-max-rate", c->barostat_max_rate,
                  "barostat cap: linear rate <= this x eps_dot_S")
      ->capture_default_str();
  run->add_option("--barostat-max-step", c->barostat_max_step, "barostat cap: |s - 1| per update")
      ->capture_default_str();
  run->add_option("--checkpoint", c->checkpoint, "checkpoint file (default: OUT.ckpt)");
  run->add_option("--checkpoint-every", c->checkpoint_every,
                  "write a checkpoint every N steps (0: never)")
      ->capture_default_str();
  run->add_flag("--resume", c->resume,
                "continue from the checkpoint if it exists (else start fresh)");
  run->add_flag("--keep-checkpoint", c->keep_checkpoint,
                "keep the checkpoint after a successful run");
  run->add_option("--progress-interval", c->progress_interval, "seconds between progress lines")
      ->capture_default_str();
  run->add_flag("--quiet", c->quiet, "no progress or summary on stderr");
  run->add_option("--dump", c->dump,
                  "particle dump: LAMMPS dump text (id type diameter x v omega force), or a .vtu "
                  "series STEM_<step>.vtu + STEM.pvd for ParaView (docs/dem_engine.md)");
  run->add_option("--dump-every", c->dump_every,
                  "write a dump frame every N steps (and at the last step)");
  run->add_option("--dump-format", c->dump_format, "lammps | vtu (default: by extension)");
  run->add_option("--write-data", c->write_data,
                  "write the final state as a LAMMPS data file (atom style sphere)");
  run->add_option("--out", c->out, "run record (JSON), written atomically")->required();
  run->callback([c, run] { Run(*c, *run); });
}

}  // namespace

LODE_REGISTER_COMMAND(Setup, 20);

}  // namespace lode::tools
