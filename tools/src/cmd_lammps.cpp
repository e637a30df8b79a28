// `lode lammps export` / `lode lammps import`: the LAMMPS bridge (lode/sweep/lammps.hpp).
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "cli_grammar.hpp"
#include "command.hpp"
#include "lode/calibration/dataset.hpp"
#include "lode/constitutive/angle_label.hpp"
#include "lode/constitutive/file_io.hpp"
#include "lode/constitutive/flow_type.hpp"
#include "lode/sweep/lammps.hpp"

namespace {

using lode::tools::UsageError;
namespace sw = lode::sweep;

struct ExportArgs {
  std::string flow;
  double theta_deg = 0.0;
  double inertial_number = 0.0;
  double mu_s = -1.0;
  std::uint64_t seed = 1;
  std::string fidelity = "quick";
  std::vector<std::pair<std::string, std::string>> knobs;  // option name, value
  std::string out;
  sw::LammpsExportOptions options;
};

CLI::App* FindOrAddLammps(CLI::App& parent) {
  for (auto* s : parent.get_subcommands([](CLI::App* a) { return a->get_name() == "lammps"; })) {
    return s;
  }
  auto* l = parent.add_subcommand(
      "lammps", "Bridge to LAMMPS: export a run as an input deck, import LAMMPS logs");
  l->require_subcommand(1);
  return l;
}

void Setup(CLI::App& parent) {
  auto* lammps = FindOrAddLammps(parent);
  auto a = std::make_shared<ExportArgs>();
  auto knob_values = std::make_shared<std::map<std::string, std::string>>();
  auto* ex = lammps->add_subcommand(
      "export",
      "Write one steady-state point as a LAMMPS input deck (simple shear with Lees-Edwards; "
      "irrotational flows on a conventional box, to limited strain only)");
  ex->add_option("--flow", a->flow, "simple-shear, lode (with --theta-deg), txc, pure-shear, txe")
      ->required();
  ex->add_option("--theta-deg", a->theta_deg, "Lode angle theta_D of the flow, degrees");
  ex->add_option("--inertial-number", a->inertial_number, "Target inertial number I")->required();
  ex->add_option("--mu-s", a->mu_s, "Sliding friction mu_s")->required();
  ex->add_option("--seed", a->seed, "Random seed");
  ex->add_option("--fidelity", a->fidelity,
                 "Fidelity preset (smoke, quick, standard, paper, targeted, reference)");
  for (const char* k :
       {"particles", "target-pressure", "dt", "equilibration-strain", "equilibration-time",
        "window-start", "window-end", "blocks", "sample-interval"}) {
    ex->add_option(std::string("--") + k, (*knob_values)[k],
                   std::string("Override the preset's ") + k);
  }
  ex->add_option("--lammps-data", a->options.lammps_data,
                 "Start from this LAMMPS data file (atom style sphere) instead of a lattice")
      ->check(lode::tools::InputFile());
  ex->add_option("--phi", a->options.volume_fraction,
                 "Volume fraction of a (constant-volume) irrotational flow (default 0.60)");
  ex->add_option("--setup-steps", a->options.setup_steps,
                 "Steps of the initial compression to phi0 = 0.52 (default 20000)");
  ex->add_option("--min-box-length", a->options.min_box_length,
                 "Irrotational flows stop when a box edge reaches this length (default 4)");
  ex->add_option("--barostat-damping", a->options.barostat_damping,
                 "Pdamp of fix nph/sphere in simple shear, tau (default 100)");
  ex->add_option("--out", a->out, "Deck to write (e.g. in.lode)")->required();
  ex->callback([a, knob_values]() {
    // --theta-deg (default 0) belongs to --flow lode; the named flows carry their own angle.
    std::string flow_error;
    const auto flow = lode::FlowType::Parse(
        a->flow, a->flow == "lode" ? std::optional<double>(a->theta_deg) : std::nullopt,
        &flow_error);
    if (!flow) throw UsageError("--flow/--theta-deg: " + flow_error);
    std::vector<std::pair<std::string, double>> knobs;
    for (const auto& [k, v] : *knob_values) {
      if (v.empty()) continue;
      double x = 0.0;
      std::string why;
      if (!lode::io::ParseNumber(v, &x, &why))
        throw UsageError("--" + k + ": '" + lode::io::Excerpt(v) + "' " + why);
      knobs.emplace_back(k, x);
    }
    sw::LammpsDeck deck;
    try {
      const sw::LammpsExportOptions point =
          sw::LammpsPointOptions(*flow, a->inertial_number, a->mu_s, a->seed, a->fidelity, knobs);
      a->options.point = point.point;
      a->options.fidelity = point.fidelity;
      a->options.fidelity_label = point.fidelity_label;
      a->options.command = lode::tools::Invocation();
      std::string error;
      if (!a->options.IsValid(&error)) throw UsageError(error);
      deck = sw::ExportLammpsDeck(a->options);
    } catch (const std::invalid_argument& e) {
      throw UsageError(e.what());
    }
    lode::io::WriteFileAtomic(a->out, deck.text);
    for (const auto& w : deck.warnings)
      std::fprintf(stderr, "lode lammps export: warning: %s\n", w.c_str());
    std::fprintf(stderr,
                 "lode lammps export: %s: %lld flow steps to eps_S = %.4g, averaging from %.4g; "
                 "run: lmp -in %s -log log.lammps\n",
                 a->out.c_str(), deck.steps, deck.end_strain, deck.window_start, a->out.c_str());
  });

  auto logs = std::make_shared<std::vector<std::string>>();
  auto dataset = std::make_shared<std::string>();
  auto append = std::make_shared<bool>(false);
  auto* im = lammps->add_subcommand("import",
                                    "Read logs of exported decks into a dataset (one row per log)");
  im->add_option("logs", *logs, "LAMMPS log files")->required()->check(lode::tools::InputFile());
  im->add_option("--out", *dataset, "Dataset CSV to write")->required();
  im->add_flag("--append", *append,
               "Add to an existing dataset (rows of the same point are replaced)");
  im->callback([logs, dataset, append]() {
    std::vector<lode::calibration::DatasetRow> rows;
    try {
      rows = sw::ImportLammpsLogs(*logs, *dataset, *append, lode::tools::Invocation());
    } catch (const std::invalid_argument& e) {
      throw UsageError(e.what());
    }
    for (std::size_t k = 0; k < rows.size(); ++k) {
      const auto& row = rows[k];
      std::fprintf(stderr, "lode lammps import: %s: %s mu = %.4f ± %.4f, P = %.4g, %s\n",
                   (*logs)[k].c_str(), row.point_id.c_str(), row.mu, row.mu_stderr, row.pressure,
                   lode::AngleLabel("θ_σ", row.lode_angle_stress_deg).c_str());
    }
  });
}

}  // namespace

LODE_REGISTER_COMMAND(Setup, 60);
