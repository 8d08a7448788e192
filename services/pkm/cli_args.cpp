#include "cli_args.hpp"

#include <cmath>
#include <cstdlib>
#include <stdexcept>
#include <utility>

#include <CLI/CLI.hpp>

namespace pkm::cli {

Args::Args(const CLI::App& command, std::vector<std::string> words)
    : command_(&command), words_(std::move(words)) {}

std::string Args::source(const std::string& key) const {
  const CLI::Option* opt = find(key);
  return opt == nullptr ? "--" + key : cmdline::sourceOf(*opt, words_);
}

const CLI::Option* Args::find(const std::string& key) const {
  const CLI::Option* opt = command_->get_option_no_throw("--" + key);
  return opt != nullptr ? opt : command_->get_option_no_throw(key);  // a positional
}

bool Args::has(const std::string& key) const {
  const CLI::Option* opt = find(key);  // a shared helper may ask for what a command lacks
  return opt != nullptr && opt->count() > 0;
}

std::string Args::get(const std::string& key) const {
  const CLI::Option* opt = find(key);
  // A read of a value the command did not declare is the program's defect, not the user's.
  if (opt == nullptr) {
    throw std::logic_error("pkm " + command_->get_name() + ": no option --" + key + " declared");
  }
  if (opt->count() == 0) throw UsageError("missing required option --" + key);
  return opt->as<std::string>();  // the last of a repeat
}

std::string Args::get(const std::string& key, const std::string& fallback) const {
  return has(key) ? get(key) : fallback;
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
