#pragma once
// Option parsing for the pkm subcommands (CLI11, as the services'): --key value, --key=value,
// --flag, nothing positional; the last of a repeated option wins.

#include <map>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

namespace pkm::cli {

/// A usage error: printed as one line, exit code 2.
class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class Args {
 public:
  /// flags: options that take no value; values: options that take one. Anything else is an error.
  Args(const std::vector<std::string>& argv, const std::set<std::string>& flags,
       const std::set<std::string>& values);

  bool has(const std::string& key) const;
  std::string get(const std::string& key) const;  ///< throws UsageError when absent
  std::string get(const std::string& key, const std::string& fallback) const;
  double number(const std::string& key) const;
  double number(const std::string& key, double fallback) const;
  /// "a,b,c" -> numbers; throws UsageError naming the option on a bad entry.
  std::vector<double> numbers(const std::string& key) const;
  std::vector<std::string> list(const std::string& key) const;

 private:
  std::map<std::string, std::string> values_;
  std::set<std::string> flags_;
};

double parseNumber(const std::string& text, const std::string& what);
std::vector<std::string> splitComma(const std::string& text);

}  // namespace pkm::cli
