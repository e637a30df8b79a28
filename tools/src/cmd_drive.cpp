// `lode drive`: one material point driven through a prescribed history, with per-component
// rate or stress control (lode/constitutive/material_point_driver.hpp; formats in
// docs/linking.md "Material-point driver").
#include <cstdio>
#include <memory>
#include <stdexcept>
#include <string>

#include "cli_grammar.hpp"
#include "command.hpp"
#include "lode/constitutive/material_point_driver.hpp"

namespace lode::tools {
namespace {

void RunDrive(constitutive::DriveOptions o) {
  std::string error;
  if (!o.IsValid(&error)) throw UsageError(error);
  o.command = Invocation();
  const constitutive::DriveSummary s = constitutive::DriveMaterialPoint(o);
  std::fprintf(stderr,
               "lode drive: %ld steps -> %s (rest %ld, corner %ld, separated %ld, "
               "ill-conditioned %ld, failed %ld; mixed-control steps %ld, at most %d Newton "
               "iterations)\n",
               s.steps, o.out_csv.c_str(), s.rest, s.corner, s.separated, s.ill_conditioned,
               s.failed, s.mixed_steps, s.max_newton_iterations);
  if (s.failed > 0) {
    throw std::runtime_error(std::to_string(s.failed) + " step(s) failed (see " + o.out_csv +
                             "); first: " + s.first_error);
  }
}

void Setup(CLI::App& parent) {
  auto o = std::make_shared<constitutive::DriveOptions>();
  CLI::App* cmd = parent.add_subcommand(
      "drive",
      "Drive one material point through a history (PATH.csv) in which each component's rate "
      "or stress is imposed, and report stress, I, theta, mu, tangent condition and "
      "extreme-state flags per step (formats: docs/linking.md)");
  auto* model_file = cmd->add_option("--model-file", o->model_path, "model JSON file (lode.model)")
                         ->required()
                         ->check(InputFile());
  AddDeprecatedAlias(cmd, model_file, "--model");
  cmd->add_option("--path", o->path_csv,
                  "PATH.csv: columns dt, L11..L33 or de11..de23, T11..T23 (imposed stresses), "
                  "optional steps and P")
      ->required()
      ->check(InputFile());
  cmd->add_option("--out", o->out_csv, "output CSV (a .json sidecar is written beside it)")
      ->required();
  cmd->add_option("--pressure", o->pressure, "initial pressure P > 0 (model units)")
      ->capture_default_str();
  cmd->add_option("--bulk-modulus", o->bulk_modulus,
                  "K >= 0: P evolves as P - K tr(D) dt; 0 holds P (or follows the P column)")
      ->capture_default_str();
  cmd->add_option("--ill-conditioned", o->ill_conditioned,
                  "flag steps whose deviatoric tangent condition number exceeds this")
      ->capture_default_str();
  cmd->add_option("--stress-tolerance", o->stress_tolerance,
                  "mixed control: imposed stresses met to this fraction of max(P, |T*|)")
      ->capture_default_str();
  cmd->add_option("--max-iterations", o->max_iterations, "mixed control: Newton iterations")
      ->capture_default_str();
  cmd->callback([o] { RunDrive(*o); });
}

}  // namespace

LODE_REGISTER_COMMAND(Setup, 60);

}  // namespace lode::tools
