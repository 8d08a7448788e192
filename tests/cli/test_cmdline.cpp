// pkm::cmdline, the one parser of pkm, the services and bench_stack: the help it generates
// from the declared options (layout, wrapping, defaults, environment variables, groups) and
// each usage error in its one-line form. Expected texts are written out by hand here.

#include <gtest/gtest.h>

#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

#include "pkm/cmdline/cmdline.hpp"

namespace pkm::cmdline {
namespace {

// A program like a service: a required value, an env default, a range, a flag, a group.
struct Program {
  CLI::App app;
  std::string config, domain = "0", mode;
  bool json = false;
  Program() {
    setUp(app, "pkm-test", "what the test program does, in one line",
          "Prose, printed as written.\n  Indented lines stay.\n");
    value(app, "config", config, "FILE", "mechanism YAML")->required();
    value(app, "domain", domain, "N", "DDS domain id 0..232")
        ->envname("PKM_CMDLINE_TEST_DOMAIN")
        ->default_str("0")
        ->check(integerIn(0, 232, "a domain id 0..232"));
    flag(app, "json", json, "machine-readable output");
    value(app, "mode", mode, "kinematic|pd", "a choice")
        ->check(oneOf({"kinematic", "pd"}, "kinematic or pd"));
    value(app, "a-rather-long-option-name", "LONG_VALUE",
          "a description long enough that it has to be wrapped over more than one line of "
          "the help, at one hundred columns, with its continuation lines indented")
        ->group("more options");
  }
};

std::string error(const std::vector<std::string>& args) {
  Program p;
  try {
    parse(p.app, args);
  } catch (const UsageError& e) {
    return e.what();
  }
  return "";
}

TEST(Cmdline, HelpIsGeneratedFromTheDeclarations) {
  Program p;
  const std::string h = help(p.app);
  const std::string expected =
      "usage: pkm-test --config FILE [options]\n"
      "what the test program does, in one line\n"
      "\n"
      "Prose, printed as written.\n"
      "  Indented lines stay.\n"
      "\n"
      "options:\n"
      "  --config FILE          mechanism YAML (required)\n"
      "  --domain N             DDS domain id 0..232 (default $PKM_CMDLINE_TEST_DOMAIN, else 0)\n"
      "  --json                 machine-readable output\n"
      "  --mode kinematic|pd    a choice\n"
      "  -h, --help             this help\n"
      "\n"
      "more options:\n"
      "  --a-rather-long-option-name LONG_VALUE\n"
      "                         a description long enough that it has to be wrapped over more "
      "than one line\n"
      "                         of the help, at one hundred columns, with its continuation lines "
      "indented\n";
  EXPECT_EQ(h, expected);
  std::istringstream lines(h);
  for (std::string line; std::getline(lines, line);) EXPECT_LE(line.size(), kWidth) << line;
}

TEST(Cmdline, SubcommandsAreListedAndEachHasItsOwnHelp) {
  CLI::App app;
  setUp(app, "tool", "", "", "COMMAND [OPTIONS]");
  CLI::App* go = subcommand(app, "go", "go somewhere");
  positional(*go, "target", "sim|hw", "where");
  value(*go, "speed", "V", "how fast")->required();
  subcommand(app, "stop", "stop");
  EXPECT_EQ(help(app),
            "usage: tool COMMAND [OPTIONS]\n\ncommands:\n  go          go somewhere\n"
            "  stop        stop\n");
  EXPECT_EQ(help(*go),
            "usage: tool go [sim|hw] --speed V [options]\ngo somewhere\n\noptions:\n"
            "  sim|hw                 where\n"
            "  --speed V              how fast (required)\n"
            "  -h, --help             this help\n");
  parse(app, {"go", "hw", "--speed", "2"});
  ASSERT_EQ(selected(app), go);
  EXPECT_EQ(go->get_option("target")->as<std::string>(), "hw");
  EXPECT_EQ(go->get_option("--speed")->as<std::string>(), "2");
}

TEST(Cmdline, TakesValuesFlagsTheLastOfARepeatAndKeyEqualsValue) {
  Program p;
  parse(p.app, {"--config", "a", "--domain=7", "--json", "--config", "b", "--mode", "pd"});
  EXPECT_EQ(p.config, "b") << "the last wins";
  EXPECT_EQ(p.domain, "7");
  EXPECT_TRUE(p.json);
  EXPECT_EQ(p.mode, "pd");
  Program q;
  parse(q.app, {"--config", "-0.5"});  // a negative number is a value, not an option
  EXPECT_EQ(q.config, "-0.5");
  // CLI11 gives a value option the next word whatever it is: "--json" here is --config's value.
  Program r;
  parse(r.app, {"--config", "--json"});
  EXPECT_EQ(r.config, "--json");
  EXPECT_FALSE(r.json);
}

TEST(Cmdline, EachUsageErrorIsOneLineInTheHouseWording) {
  EXPECT_EQ(error({"--config", "x", "--bogus", "1"}), "unknown option '--bogus'");
  EXPECT_EQ(error({"--config", "x", "--bogus=1"}), "unknown option '--bogus'");
  EXPECT_EQ(error({"--config", "x", "-q"}), "unknown option '-q'");
  EXPECT_EQ(error({"--config", "x", "stray"}), "unexpected argument 'stray'");
  EXPECT_EQ(error({"--config", "x", "--domain"}), "option --domain needs a value");
  EXPECT_EQ(error({"--config", "x", "--json", "--domain"}), "option --domain needs a value");
  EXPECT_EQ(error({"--config", "x", "--json=1"}), "option --json takes no value");
  EXPECT_EQ(error({"--config", "x", "--domain", "233"}),
            "--domain: '233' is not a domain id 0..232");
  EXPECT_EQ(error({"--config", "x", "--mode", "pid"}), "--mode: 'pid' is not kinematic or pd");
  EXPECT_EQ(error({"--domain", "3"}), "missing required option --config FILE");
  EXPECT_EQ(error({"--config", "x"}), "");
}

TEST(Cmdline, AnOptionsVariableIsItsDefaultAndAnErrorNamesTheVariable) {
  ::setenv("PKM_CMDLINE_TEST_DOMAIN", "12", 1);
  {
    Program p;
    parse(p.app, {"--config", "x"});
    EXPECT_EQ(p.domain, "12");
    Program q;
    parse(q.app, {"--config", "x", "--domain", "3"});
    EXPECT_EQ(q.domain, "3") << "the command line wins over the variable";
  }
  ::setenv("PKM_CMDLINE_TEST_DOMAIN", "999", 1);
  EXPECT_EQ(error({"--config", "x"}), "PKM_CMDLINE_TEST_DOMAIN: '999' is not a domain id 0..232");
  EXPECT_EQ(error({"--config", "x", "--domain", "4"}), "") << "a given option hides the variable";
  ::unsetenv("PKM_CMDLINE_TEST_DOMAIN");
}

TEST(Cmdline, SourceOfNamesTheOptionOrItsVariable) {
  ::setenv("PKM_CMDLINE_TEST_DOMAIN", "12", 1);
  Program p;
  parse(p.app, {"--config", "x"});
  EXPECT_EQ(sourceOf(*p.app.get_option("--domain"), {"--config", "x"}), "PKM_CMDLINE_TEST_DOMAIN");
  EXPECT_EQ(sourceOf(*p.app.get_option("--domain"), {"--domain=3"}), "--domain");
  EXPECT_EQ(sourceOf(*p.app.get_option("--config"), {}), "--config") << "no variable";
  ::unsetenv("PKM_CMDLINE_TEST_DOMAIN");
}

TEST(Cmdline, HelpAnywhereWins) {
  EXPECT_TRUE(helpWanted({"--domain", "999", "--help"}));
  EXPECT_TRUE(helpWanted({"-h"}));
  EXPECT_FALSE(helpWanted({"--helpful"}));
  EXPECT_FALSE(helpWanted({}));
}

TEST(Cmdline, WrapBreaksAtWordsAndKeepsExplicitLines) {
  EXPECT_EQ(wrap("aaa bbb ccc", 2, 0, 7), "aaa bbb\n  ccc");
  EXPECT_EQ(wrap("one\ntwo", 4, 0), "one\n    two");
  EXPECT_EQ(wrap("", 4, 0), "");
}

}  // namespace
}  // namespace pkm::cmdline
