// lode — DEM-calibrated mu(I, theta) rheology: one command, many subcommands.
#include <algorithm>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <new>
#include <string>

#include "cli_grammar.hpp"
#include "command.hpp"
#include "lode/constitutive/file_io.hpp"
#include "lode/constitutive/version.hpp"

namespace lode::tools {

namespace {
std::string g_invocation;
}

const std::string& Invocation() {
  return g_invocation;
}

}  // namespace lode::tools

namespace {

std::string QuoteArg(const std::string& arg) {
  if (!arg.empty() && arg.find_first_of(" \t\n'\"\\$`*?[]{}();&|<>!#") == std::string::npos) {
    return arg;
  }
  std::string out = "'";
  for (char c : arg) {
    if (c == '\'') {
      out += "'\\''";
    } else {
      out += c;
    }
  }
  return out + "'";
}

// One line, at most kMaxMessage characters: a message never floods the terminal, whatever
// input it echoes.
std::string OneLine(std::string message) {
  constexpr std::size_t kMaxMessage = 1000;
  for (char& c : message) {
    if (c == '\n' || c == '\r' || c == '\0') c = ' ';
  }
  if (message.size() > kMaxMessage) {
    message.resize(kMaxMessage);
    message += "... (message cut)";
  }
  return message;
}

}  // namespace

int main(int argc, char** argv) {
  for (int i = 0; i < argc; ++i) {
    if (i > 0) lode::tools::g_invocation += ' ';
    lode::tools::g_invocation += QuoteArg(i == 0 ? std::string("lode") : std::string(argv[i]));
  }

  CLI::App app{
      "lode: discrete-element simulations of granular flow turned into calibrated, "
      "Lode-angle-dependent mu(I, theta) constitutive models.\n"
      "Conventions: " +
      std::string(lode::Conventions())};
  app.name("lode");
  app.set_version_flag("--version", std::string("lode ") + std::string(lode::Version()));
  // The subcommand requirement is checked after parsing, so an unknown option is reported
  // by name rather than as a missing subcommand.
  app.require_subcommand(0, 1);
  app.fallthrough(false);

  auto& registry = lode::tools::CommandRegistry();
  std::stable_sort(registry.begin(), registry.end(),
                   [](const auto& a, const auto& b) { return a.order < b.order; });
  for (const auto& entry : registry) entry.setup(app);

  try {
    app.parse(argc, argv);
    if (app.get_subcommands().empty()) {
      throw lode::tools::UsageError("a subcommand is required");
    }
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    // Usage errors (docs/cli.md): exit code 2, one line that names the subcommand's help.
    std::fprintf(stderr, "lode: %s%s\n", OneLine(lode::tools::ParseErrorMessage(app, e)).c_str(),
                 lode::tools::HelpHint(app).c_str());
    return 2;
  } catch (const lode::tools::UsageError& e) {
    std::fprintf(stderr, "lode: %s%s\n", OneLine(e.what()).c_str(),
                 lode::tools::HelpHint(app).c_str());
    return 2;
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "lode: out of memory\n");
    return 1;
  } catch (const std::filesystem::filesystem_error& e) {
    // "lode: PATH: what is wrong", as every other file error.
    std::string what = e.code().message();
    if (!e.path1().empty()) what = e.path1().string() + ": " + what;
    std::fprintf(stderr, "lode: %s\n", OneLine(what).c_str());
    return 1;
  } catch (const std::exception& e) {
    // Data errors: "lode: FILE[:LINE[:COL]]: what is wrong" (docs/reliability.md).
    std::fprintf(stderr, "lode: %s\n", OneLine(lode::io::WithoutLibraryTag(e.what())).c_str());
    return 1;
  }
  return 0;
}
