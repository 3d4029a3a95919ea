// The command-line contract: help, unknown commands and options, exit codes.
#include "support/test_support.h"

using qc::test::run_cli;

TEST(Cli, HelpListsCommandsAndExitsZero) {
  auto r = run_cli({"--help"});
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.out.find("usage: quadcage"), std::string::npos);
}

TEST(Cli, NoArgumentsIsUsageError) { EXPECT_EQ(run_cli({}).exit_code, 2); }

TEST(Cli, UnknownCommandIsUsageError) {
  auto r = run_cli({"frobnicate"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err.rfind("error: ", 0), 0u);
}

TEST(Cli, VersionPrints) {
  auto r = run_cli({"--version"});
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.out.find("quadcage "), std::string::npos);
}
