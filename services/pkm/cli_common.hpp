#pragma once
// Shared helpers of the pkm subcommands.

#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include <CLI/CLI.hpp>

#include "cli_args.hpp"
#include "pkm/kinematics/geometry.hpp"
#include "pkm/model/mechanism.hpp"

namespace pkm::cli {

/// A subcommand: name, one-line summary, the declaration of its options (and its help's
/// prose: pkm::cmdline generates the help from them), entry point.
struct Command {
  const char* name;
  const char* summary;
  void (*declare)(CLI::App& command);
  int (*run)(const Args& args);
};

/// Every subcommand, in the order `pkm --help` lists them (defined in main.cpp).
const std::vector<Command>& commands();

/// The options several commands share, declared the same way everywhere.
/// --config FILE, required (the kinematics and dynamics commands).
void declareConfig(CLI::App& c);
/// --actuated theta1,theta2 (which joints are driven; default the config's).
void declareActuated(CLI::App& c);
/// --branch B: the working mode, e.g. +1,-1,-1 (default the config's).
void declareBranch(CLI::App& c);
/// --json with what it prints.
void declareJson(CLI::App& c, const std::string& what);

/// --config FILE -> the validated mechanism (ConfigError propagates with file, line, key).
model::Mechanism loadConfig(const Args& args);

/// The geometry of the mechanism, with --actuated and --branch applied when given.
kin::Geometry geometryFrom(const model::Mechanism& m, const Args& args);

/// "theta1,theta2" -> joint indices; throws UsageError naming an unknown or duplicate joint.
std::vector<int> parseJointList(const std::string& text, int num_chains);

nlohmann::json toJson(const Eigen::Ref<const Eigen::MatrixXd>& m);  ///< rows of numbers
nlohmann::json toJsonVector(const Eigen::Ref<const Eigen::VectorXd>& v);
nlohmann::json branchJson(const kin::Branch& b);

/// Prints JSON (pretty) to stdout.
void printJson(const nlohmann::json& j);

}  // namespace pkm::cli
