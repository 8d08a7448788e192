#include "cli_args.hpp"

#include <cmath>
#include <cstdlib>

#include <CLI/CLI.hpp>

namespace pkm::cli {

Args::Args(const std::vector<std::string>& argv, const std::set<std::string>& flags,
           const std::set<std::string>& values) {
  // One CLI11 parser (as the services'), its errors re-worded to the command line's one-line
  // forms (tests/cli pin them): the last of a repeated option wins, --key=value as --key value.
  CLI::App app;
  app.set_help_flag();  // the command's help is main.cpp's
  app.allow_extras();
  app.option_defaults()->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
  std::map<std::string, CLI::Option*> flag_options, value_options;
  std::map<std::string, std::string> given;
  for (const std::string& key : flags) {
    flag_options[key] = app.add_flag("--" + key)->disable_flag_override();
  }
  for (const std::string& key : values) {
    value_options[key] = app.add_option("--" + key, given[key])->allow_extra_args(false);
  }
  std::vector<std::string> args(argv.rbegin(), argv.rend());  // CLI11 takes them reversed
  try {
    app.parse(args);
  } catch (const CLI::ArgumentMismatch& e) {
    // "--key: 1 required TEXT missing", or "--flag was given a disallowed flag override".
    const std::string what = e.what();
    const std::string name = what.substr(0, what.find_first_of(": "));
    const std::string key = name.rfind("--", 0) == 0 ? name.substr(2) : name;
    throw UsageError(flags.contains(key) ? "option --" + key + " takes no value"
                                         : "option --" + key + " needs a value");
  } catch (const CLI::ParseError& e) {
    throw UsageError(e.what());
  }
  if (!app.remaining().empty()) {
    const std::string a = app.remaining().front();
    if (a.size() < 3 || a.rfind("--", 0) != 0) throw UsageError("unexpected argument '" + a + "'");
    throw UsageError("unknown option " + a.substr(0, a.find('=')));
  }
  for (const auto& [key, option] : flag_options) {
    if (option->count() > 0) flags_.insert(key);
  }
  for (const auto& [key, option] : value_options) {
    if (option->count() > 0) values_[key] = given[key];
  }
}

bool Args::has(const std::string& key) const {
  return flags_.contains(key) || values_.contains(key);
}

std::string Args::get(const std::string& key) const {
  const auto it = values_.find(key);
  if (it == values_.end()) throw UsageError("missing required option --" + key);
  return it->second;
}

std::string Args::get(const std::string& key, const std::string& fallback) const {
  const auto it = values_.find(key);
  return it == values_.end() ? fallback : it->second;
}

double parseNumber(const std::string& text, const std::string& what) {
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || end != text.c_str() + text.size() || !std::isfinite(v)) {
    throw UsageError(what + ": '" + text + "' is not a finite number");
  }
  return v;
}

double Args::number(const std::string& key) const {
  return parseNumber(get(key), "--" + key);
}

double Args::number(const std::string& key, double fallback) const {
  return has(key) ? number(key) : fallback;
}

std::vector<std::string> splitComma(const std::string& text) {
  std::vector<std::string> out;
  std::size_t pos = 0;
  while (true) {
    const auto comma = text.find(',', pos);
    out.push_back(text.substr(pos, comma == std::string::npos ? std::string::npos : comma - pos));
    if (comma == std::string::npos) break;
    pos = comma + 1;
  }
  return out;
}

std::vector<double> Args::numbers(const std::string& key) const {
  std::vector<double> out;
  for (const auto& item : splitComma(get(key))) out.push_back(parseNumber(item, "--" + key));
  return out;
}

std::vector<std::string> Args::list(const std::string& key) const {
  return splitComma(get(key));
}

}  // namespace pkm::cli
