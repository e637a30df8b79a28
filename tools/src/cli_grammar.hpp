#pragma once
// The grammar every `lode` subcommand follows (docs/cli.md): how input files are checked, how a
// renamed flag keeps its old spelling for one release, and which help an error points to.

#include <CLI/CLI.hpp>

#include <string>

namespace lode::tools {

// "lode", "lode eval", "lode dem run": the names of `app` and of its parents.
std::string CommandPath(const CLI::App& app);

// The innermost subcommand named on the command line parsed by `root` (root itself if none);
// valid also after a parse error.
const CLI::App& InnermostSubcommand(const CLI::App& root);

// " (run 'lode eval --help')": the hint every usage error ends with.
std::string HelpHint(const CLI::App& root);

// The message of a parse error of the command line parsed by `root`. Arguments that no option
// takes are named first: CLI11 checks required options before it reports extras, so a
// misspelt flag would otherwise be reported as "--data is required".
std::string ParseErrorMessage(const CLI::App& root, const CLI::ParseError& error);

// Check for a flag or argument naming an input file: the path must exist, not be a folder and
// be readable. Otherwise a usage error (exit code 2), "PATH: No such file or directory".
CLI::Validator InputFile();

// Adds `old_name` to `cmd` as the deprecated spelling of `current` for one release: hidden from
// --help, it sets `current` (its checks, its requiredness) and prints
// "lode: warning: OLD is deprecated for SUBCOMMAND, use NEW" on stderr. Both given: usage error.
// It takes as many values as `current`, split at the same delimiter.
void AddDeprecatedAlias(CLI::App* cmd, CLI::Option* current, const std::string& old_name);

// "lode: warning: MESSAGE" on stderr.
void Warn(const std::string& message);

}  // namespace lode::tools
