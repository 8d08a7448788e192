#include "cli_common.hpp"

#include <iostream>

#include "pkm/model/config_loader.hpp"

namespace pkm::cli {

void declareConfig(CLI::App& c) {
  cmdline::value(c, "config", "FILE", "mechanism YAML (deploy/config/hkust-rig.yaml)")->required();
}

void declareActuated(CLI::App& c) {
  cmdline::value(c, "actuated", "theta1,theta2",
                 "the actuated joints, at least two (default: the config's actuation)");
}

void declareBranch(CLI::App& c) {
  cmdline::value(c, "branch", "+1,-1,-1",
                 "the working mode, one sign per chain (default: the config's)");
}

void declareJson(CLI::App& c, const std::string& what) {
  cmdline::flag(c, "json", what);
}

model::Mechanism loadConfig(const Args& args) {
  return model::loadMechanism(args.get("config"));
}

std::vector<int> parseJointList(const std::string& text, int num_chains) {
  std::vector<int> joints;
  for (const auto& name : splitComma(text)) {
    const auto j = model::parseJointName(name, num_chains);
    if (!j) throw UsageError("unknown joint '" + name + "'");
    for (int other : joints) {
      if (other == *j) throw UsageError("duplicate joint '" + name + "'");
    }
    joints.push_back(*j);
  }
  if (joints.size() < 2)
    throw UsageError("need at least 2 actuated joints for 2 degrees of freedom");
  return joints;
}

kin::Geometry geometryFrom(const model::Mechanism& m, const Args& args) {
  kin::Geometry g = kin::Geometry::fromMechanism(m);
  if (args.has("actuated")) g = g.withActuated(parseJointList(args.get("actuated"), g.num_chains));
  if (args.has("branch")) {
    try {
      g = g.withBranch(kin::parseBranch(args.get("branch"), g.num_chains));
    } catch (const std::invalid_argument& e) {
      throw UsageError(e.what());
    }
  }
  return g;
}

nlohmann::json toJson(const Eigen::Ref<const Eigen::MatrixXd>& m) {
  nlohmann::json rows = nlohmann::json::array();
  for (Eigen::Index r = 0; r < m.rows(); ++r) {
    nlohmann::json row = nlohmann::json::array();
    for (Eigen::Index c = 0; c < m.cols(); ++c) row.push_back(m(r, c));
    rows.push_back(row);
  }
  return rows;
}

nlohmann::json toJsonVector(const Eigen::Ref<const Eigen::VectorXd>& v) {
  nlohmann::json out = nlohmann::json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) out.push_back(v(i));
  return out;
}

nlohmann::json branchJson(const kin::Branch& b) {
  nlohmann::json out = nlohmann::json::array();
  for (int i = 0; i < b.size; ++i) out.push_back(b[i]);
  return out;
}

void printJson(const nlohmann::json& j) {
  std::cout << j.dump(2) << "\n";
}

}  // namespace pkm::cli
