// The `lode` program's contract for every subcommand: --help and --version work, bad
// arguments give exit code 2 and a one-line reason, never a stack trace.
#include <gtest/gtest.h>

#include <string>

#include "lode/constitutive/version.hpp"
#include "run_command.hpp"

namespace {

using lode::testing::LodeCommand;
using lode::testing::RunCommand;

int CountLines(const std::string& s) {
  int n = 0;
  for (char c : s) n += (c == '\n');
  return n;
}

TEST(Cli, VersionPrintsTheLibraryVersion) {
  const auto r = RunCommand(LodeCommand() + " --version");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.out.find(std::string(lode::Version())), std::string::npos) << r.out;
}

TEST(Cli, HelpListsSubcommands) {
  const auto r = RunCommand(LodeCommand() + " --help");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.out.find("Subcommands"), std::string::npos) << r.out;
}

TEST(Cli, MissingSubcommandIsAUsageError) {
  const auto r = RunCommand(LodeCommand());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(CountLines(r.err), 1) << r.err;
}

TEST(Cli, UnknownOptionIsAUsageErrorNamingIt) {
  const auto r = RunCommand(LodeCommand() + " --no-such-option");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--no-such-option"), std::string::npos) << r.err;
  EXPECT_EQ(CountLines(r.err), 1) << r.err;
}

}  // namespace
