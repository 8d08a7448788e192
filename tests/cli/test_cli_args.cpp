// pkm's subcommand options (services/pkm/cli_args: a view of the CLI::App pkm::cmdline parsed):
// what the subcommands read, and the errors of those reads in the one-line form the command
// line prints (exit code 2 there).

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>
#include <vector>

#include "cli_args.hpp"

namespace pkm::cli {
namespace {

// A command with the options of the old test: --quiet, --json flags; --x, --y, --config values.
struct Command {
  CLI::App app;
  Command() {
    cmdline::setUp(app, "pkm test", "a test command");
    cmdline::flag(app, "quiet", "");
    cmdline::flag(app, "json", "");
    cmdline::value(app, "x", "X", "");
    cmdline::value(app, "y", "Y", "");
    cmdline::value(app, "config", "FILE", "");
  }
};

TEST(CliArgs, ReadsValuesFlagsAndTheLastOfARepeat) {
  Command c;
  cmdline::parse(c.app, {"--x", "0.3", "--y=-0.05", "--quiet", "--x", "0.31"});
  const Args a(c.app);
  EXPECT_EQ(a.get("x"), "0.31") << "the last wins";
  EXPECT_EQ(a.number("y"), -0.05) << "--key=value, a negative number";
  EXPECT_TRUE(a.has("quiet"));
  EXPECT_FALSE(a.has("json"));
  EXPECT_FALSE(a.has("config"));
  EXPECT_EQ(a.get("config", "rig.yaml"), "rig.yaml");
  EXPECT_EQ(a.number("x", 7.0), 0.31);
  EXPECT_EQ(a.number("config", 7.0), 7.0);
  Command d;
  cmdline::parse(d.app, {"--x", "1,2,3", "--y", "a,,b"});
  EXPECT_EQ(Args(d.app).numbers("x"), (std::vector<double>{1, 2, 3}));
  EXPECT_EQ(Args(d.app).list("y"), (std::vector<std::string>{"a", "", "b"}));
}

TEST(CliArgs, EachReadErrorIsOneLineNamingTheOption) {
  Command c;
  cmdline::parse(c.app, {"--x", "abc", "--y", "1,z"});
  const Args a(c.app);
  const auto message = [&](auto read) -> std::string {
    try {
      read();
    } catch (const UsageError& e) {
      return e.what();
    }
    return "";
  };
  EXPECT_EQ(message([&] { a.get("config"); }), "missing required option --config");
  EXPECT_EQ(message([&] { a.number("x"); }), "--x: 'abc' is not a finite number");
  EXPECT_EQ(message([&] { a.numbers("y"); }), "--y: 'z' is not a finite number");
  // An option the command does not declare is never given; reading its value is the
  // program's defect, not a usage error.
  EXPECT_FALSE(a.has("bogus"));
  EXPECT_EQ(a.get("bogus", "fallback"), "fallback");
  EXPECT_THROW(a.get("bogus"), std::logic_error);
}

}  // namespace
}  // namespace pkm::cli
