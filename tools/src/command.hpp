#pragma once
// Subcommand registry of the `lode` program. Each tools/src/cmd_<name>.cpp defines
//
//   static void Setup(CLI::App& parent);          // adds its subcommand(s) to `parent`
//   LODE_REGISTER_COMMAND(Setup, <order>);         // order: position in `lode --help`
//
// Setup() creates the subcommand, its options and a callback, following the grammar of
// docs/cli.md (input files checked with InputFile(), renamed flags kept with
// AddDeprecatedAlias(), cli_grammar.hpp). A callback reports a usage problem by throwing
// lode::tools::UsageError (exit code 2, one line on stderr ending with the subcommand's help)
// and a runtime failure by throwing any other std::exception (exit code 1, one line).

#include <CLI/CLI.hpp>

#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

namespace lode::tools {

// Bad arguments: main() prints "lode: <message> (run 'lode SUBCOMMAND --help')", exits with 2.
struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

using CommandSetup = std::function<void(CLI::App&)>;

struct CommandEntry {
  int order;
  CommandSetup setup;
};

inline std::vector<CommandEntry>& CommandRegistry() {
  static std::vector<CommandEntry> registry;
  return registry;
}

struct CommandRegistrar {
  CommandRegistrar(CommandSetup setup, int order) {
    CommandRegistry().push_back({order, std::move(setup)});
  }
};

// The full command line of this invocation, for the "command" field of every output.
const std::string& Invocation();

}  // namespace lode::tools

#define LODE_REGISTER_COMMAND_CAT2(a, b) a##b
#define LODE_REGISTER_COMMAND_CAT(a, b) LODE_REGISTER_COMMAND_CAT2(a, b)
#define LODE_REGISTER_COMMAND(setup_fn, order)                                                    \
  static const ::lode::tools::CommandRegistrar LODE_REGISTER_COMMAND_CAT(lode_command_registrar_, \
                                                                         __LINE__) {              \
    setup_fn, order                                                                               \
  }
