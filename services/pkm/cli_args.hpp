#pragma once
// The parsed options of one pkm subcommand: a view of the CLI::App that pkm::cmdline parsed
// (services/pkm/main.cpp), with the typed reads the subcommands share.

#include <string>
#include <vector>

#include "pkm/cmdline/cmdline.hpp"

namespace CLI {
class App;
class Option;
}  // namespace CLI

namespace pkm::cli {

/// A usage error: printed as one line, exit code 2.
using UsageError = cmdline::UsageError;

class Args {
 public:
  /// command: a parsed subcommand; its options are looked up as --key, its positionals as key.
  /// words: what was parsed (for source()).
  explicit Args(const CLI::App& command, std::vector<std::string> words = {});

  /// Given on the command line, or by its environment variable (false for an option the
  /// command does not declare: the helpers commands share ask for what some lack).
  bool has(const std::string& key) const;
  /// Throws UsageError when absent, std::logic_error when the command does not declare it.
  std::string get(const std::string& key) const;
  std::string get(const std::string& key, const std::string& fallback) const;
  double number(const std::string& key) const;
  double number(const std::string& key, double fallback) const;
  /// "a,b,c" -> numbers; throws UsageError naming the option on a bad entry.
  std::vector<double> numbers(const std::string& key) const;
  std::vector<std::string> list(const std::string& key) const;
  /// Where --key's value came from, as a message names it: "--key", or its variable.
  std::string source(const std::string& key) const;

 private:
  const CLI::Option* find(const std::string& key) const;
  const CLI::App* command_;
  std::vector<std::string> words_;
};

double parseNumber(const std::string& text, const std::string& what);
std::vector<std::string> splitComma(const std::string& text);

}  // namespace pkm::cli
