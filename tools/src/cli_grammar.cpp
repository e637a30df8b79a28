#include "cli_grammar.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <vector>

namespace lode::tools {

std::string CommandPath(const CLI::App& app) {
  std::string path = app.get_name();
  for (const CLI::App* p = app.get_parent(); p != nullptr; p = p->get_parent()) {
    path = p->get_name() + " " + path;
  }
  return path;
}

const CLI::App& InnermostSubcommand(const CLI::App& root) {
  const CLI::App* app = &root;
  for (;;) {
    const auto subs = app->get_subcommands();
    if (subs.empty()) return *app;
    app = subs.back();
  }
}

std::string HelpHint(const CLI::App& root) {
  return " (run '" + CommandPath(InnermostSubcommand(root)) + " --help')";
}

std::string ParseErrorMessage(const CLI::App& root, const CLI::ParseError& error) {
  if (dynamic_cast<const CLI::RequiredError*>(&error) != nullptr) {
    const std::vector<std::string> extras = InnermostSubcommand(root).remaining();
    if (!extras.empty()) {
      std::string list;
      for (const std::string& arg : extras) list += (list.empty() ? "" : " ") + arg;
      return (extras.size() == 1 ? "The following argument was not expected: "
                                 : "The following arguments were not expected: ") +
             list;
    }
  }
  return error.what();
}

CLI::Validator InputFile() {
  return CLI::Validator(
      [](std::string& path) -> std::string {
        namespace fs = std::filesystem;
        std::error_code ec;
        const fs::file_status st = fs::status(path, ec);
        if (!fs::exists(st)) return path + ": No such file or directory";
        if (fs::is_directory(st)) return path + ": is a directory, not a file";
        std::ifstream in(path, std::ios::binary);
        if (!in) return path + ": cannot be read (" + std::strerror(errno) + ")";
        return {};
      },
      "FILE");
}

void AddDeprecatedAlias(CLI::App* cmd, CLI::Option* current, const std::string& old_name) {
  const std::string new_name = current->get_name();
  CLI::Option* alias = cmd->add_option(
      old_name,
      [cmd, current, old_name, new_name](const CLI::results_t& results) {
        if (current->count() > 0) {
          throw CLI::ValidationError(
              old_name, "is the deprecated spelling of " + new_name + "; give only " + new_name);
        }
        Warn(old_name + " is deprecated for " + CommandPath(*cmd).substr(5) + ", use " + new_name);
        for (const std::string& r : results) current->add_result(r);
        current->run_callback();  // its checks and its variable, as if spelt the new way
        return true;
      },
      "deprecated spelling of " + new_name);
  alias->type_name(current->get_type_name());
  alias->expected(current->get_expected_min(), current->get_expected_max());
  alias->delimiter(current->get_delimiter());
  alias->group("");
}

void Warn(const std::string& message) {
  std::fprintf(stderr, "lode: warning: %s\n", message.c_str());
}

}  // namespace lode::tools
