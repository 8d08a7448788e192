#pragma once
// Reads a mechanism description (YAML) into a validated Mechanism.

#include <stdexcept>
#include <string>

#include "pkm/model/mechanism.hpp"

namespace pkm::model {

/// A configuration error. what() is one line: "FILE:LINE: KEY: problem".
class ConfigError : public std::runtime_error {
 public:
  ConfigError(const std::string& file, int line, const std::string& key, const std::string& what);
  const std::string& file() const { return file_; }
  int line() const { return line_; }
  const std::string& key() const { return key_; }

 private:
  std::string file_;
  int line_;
  std::string key_;
};

/// Loads and validates the `mechanism:` and `drives:` sections of a YAML file, including that
/// the chains can close somewhere and the actuation controls the mechanism somewhere
/// (workspace_check.hpp; reported at mechanism.chains / mechanism.actuated).
/// Throws ConfigError naming the file, the (1-based) line and the key of the first problem.
Mechanism loadMechanism(const std::string& path);

/// As loadMechanism, from YAML text; `name` stands for the file in messages.
Mechanism parseMechanism(const std::string& yaml_text, const std::string& name);

}  // namespace pkm::model
