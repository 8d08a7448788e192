// pkm's option parser (services/pkm/cli_args, on CLI11): what every subcommand accepts, and
// each usage error in the one-line form the command line prints (exit code 2 there).

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "cli_args.hpp"

namespace pkm::cli {
namespace {

Args parse(const std::vector<std::string>& argv) {
  return Args(argv, {"quiet", "json"}, {"x", "y", "config"});
}

std::string error(const std::vector<std::string>& argv) {
  try {
    parse(argv);
  } catch (const UsageError& e) {
    return e.what();
  }
  return "";
}

TEST(CliArgs, TakesValuesFlagsAndTheLastOfARepeat) {
  const Args a = parse({"--x", "0.3", "--y=-0.05", "--quiet", "--x", "0.31"});
  EXPECT_EQ(a.get("x"), "0.31") << "the last wins";
  EXPECT_EQ(a.number("y"), -0.05) << "--key=value, a negative number";
  EXPECT_TRUE(a.has("quiet"));
  EXPECT_FALSE(a.has("json"));
  EXPECT_FALSE(a.has("config"));
  EXPECT_EQ(a.get("config", "rig.yaml"), "rig.yaml");
  EXPECT_EQ(parse({"--y", "-2"}).number("y"), -2.0);
  EXPECT_EQ(parse({"--x", "1,2,3"}).numbers("x"), (std::vector<double>{1, 2, 3}));
}

TEST(CliArgs, EachUsageErrorIsOneLineNamingTheOption) {
  EXPECT_EQ(error({"--bogus", "1"}), "unknown option --bogus");
  EXPECT_EQ(error({"--bogus=1"}), "unknown option --bogus");
  EXPECT_EQ(error({"stray"}), "unexpected argument 'stray'");
  EXPECT_EQ(error({"-x"}), "unexpected argument '-x'");
  EXPECT_EQ(error({"--x"}), "option --x needs a value");
  EXPECT_EQ(error({"--quiet=1"}), "option --quiet takes no value");
  EXPECT_EQ(error({"--x", "0.3"}), "");
  try {
    parse({"--x", "0.3"}).get("y");
    FAIL() << "no error";
  } catch (const UsageError& e) {
    EXPECT_EQ(std::string(e.what()), "missing required option --y");
  }
  try {
    parse({"--x", "abc"}).number("x");
    FAIL() << "no error";
  } catch (const UsageError& e) {
    EXPECT_EQ(std::string(e.what()), "--x: 'abc' is not a finite number");
  }
}

}  // namespace
}  // namespace pkm::cli
