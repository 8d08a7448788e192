#include "pkm/model/config_loader.hpp"

#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

#include <yaml-cpp/yaml.h>

#include "pkm/model/workspace_check.hpp"
#include "pkm/model/yaml_field.hpp"

namespace pkm::model {

ConfigError::ConfigError(const std::string& file, int line, const std::string& key,
                         const std::string& what)
    : std::runtime_error(file + ":" + std::to_string(line) + ": " + key + ": " + what),
      file_(file),
      line_(line),
      key_(key) {}

namespace {

Link readLink(const Field& f) {
  f.rejectUnknownKeys({"length", "mass", "com", "inertia"});
  Link link;
  link.length = f.required("length").positive();
  link.mass = f.required("mass").positive();
  const Field com = f.required("com");
  link.com = com.nonNegative();
  if (link.com > link.length) com.fail("centre of mass lies beyond the link's length");
  link.inertia = f.required("inertia").nonNegative();
  return link;
}

int readJoint(const Field& f, int num_chains) {
  const std::string name = f.text();
  const auto joint = parseJointName(name, num_chains);
  if (!joint) {
    f.fail("unknown joint '" + name + "' (expected theta1..theta" + std::to_string(num_chains) +
           " or phi1..phi" + std::to_string(num_chains) + ")");
  }
  return *joint;
}

Mechanism build(const YAML::Node& root, const std::string& file) {
  const Field top = Field::root(&file, root);
  if (!root.IsMap()) top.fail("expected a mapping at the top level");
  const Field mech = top.required("mechanism");
  mech.rejectUnknownKeys({"name", "gravity", "chains", "end_effector", "actuated"});

  Mechanism m;
  m.name = mech.required("name").text();
  if (const Field g = mech.child("gravity"); g.defined()) m.gravity = g.vector2();

  const Field chains = mech.required("chains");
  const std::size_t n = chains.sequenceSize();
  if (n < 2) chains.fail("need at least 2 chains, got " + std::to_string(n));
  if (n > static_cast<std::size_t>(kMaxChains)) {
    chains.fail("at most " + std::to_string(kMaxChains) + " chains are supported");
  }
  for (std::size_t i = 0; i < n; ++i) {
    const Field c = chains.element(i);
    c.rejectUnknownKeys({"base", "proximal", "distal", "branch"});
    Chain chain;
    chain.base = c.required("base").vector2();
    chain.proximal = readLink(c.required("proximal"));
    chain.distal = readLink(c.required("distal"));
    const Field b = c.required("branch");
    chain.branch = b.integer();
    if (chain.branch != 1 && chain.branch != -1) b.fail("must be +1 or -1");
    m.chains.push_back(chain);
  }
  const int num_chains = m.numChains();

  const Field ee = mech.required("end_effector");
  ee.rejectUnknownKeys({"mass", "chain"});
  m.end_effector.mass = ee.required("mass").positive();
  const Field eec = ee.required("chain");
  const int chain_no = eec.integer();
  if (chain_no < 1 || chain_no > num_chains) {
    eec.fail("must name a chain 1.." + std::to_string(num_chains));
  }
  m.end_effector.chain = chain_no - 1;

  const Field act = mech.required("actuated");
  const std::size_t na = act.sequenceSize();
  for (std::size_t i = 0; i < na; ++i) {
    const Field j = act.element(i);
    const int joint = readJoint(j, num_chains);
    for (int other : m.actuated) {
      if (other == joint) j.fail("duplicate joint '" + jointName(joint, num_chains) + "'");
    }
    m.actuated.push_back(joint);
  }
  if (m.actuated.size() < 2) {
    act.fail("fewer actuators (" + std::to_string(m.actuated.size()) +
             ") than degrees of freedom (2)");
  }

  if (const Field drives = top.child("drives"); drives.defined()) {
    const std::size_t nd = drives.sequenceSize();
    for (std::size_t i = 0; i < nd; ++i) {
      const Field d = drives.element(i);
      d.rejectUnknownKeys({"joint", "rotor_inertia", "gear_ratio", "torque_limit",
                           "viscous_friction", "coulomb_friction", "encoder_counts"});
      Drive drive;
      const Field jf = d.required("joint");
      drive.joint = readJoint(jf, num_chains);
      bool actuated = false;
      for (int a : m.actuated) actuated = actuated || a == drive.joint;
      if (!actuated) {
        jf.fail("drive for joint '" + jointName(drive.joint, num_chains) +
                "', which is not actuated");
      }
      if (m.driveFor(drive.joint) != nullptr) {
        jf.fail("duplicate drive for joint '" + jointName(drive.joint, num_chains) + "'");
      }
      drive.rotor_inertia = d.required("rotor_inertia").nonNegative();
      drive.gear_ratio = d.required("gear_ratio").positive();
      drive.torque_limit = d.required("torque_limit").positive();
      drive.viscous_friction = d.required("viscous_friction").nonNegative();
      drive.coulomb_friction = d.required("coulomb_friction").nonNegative();
      const Field ec = d.required("encoder_counts");
      drive.encoder_counts = ec.integer();
      if (drive.encoder_counts <= 0) ec.fail("must be a positive integer");
      m.drives.push_back(drive);
    }
  }
  // Can the chains close at all, and does the actuation control the mechanism somewhere?
  const WorkspaceCheck wc = checkWorkspace(m);
  if (wc.problem == WorkspaceCheck::Problem::kUncontrollable) act.fail(wc.reason);
  if (wc.problem != WorkspaceCheck::Problem::kNone) chains.fail(wc.reason);
  return m;
}

}  // namespace

YAML::Node parseYaml(const std::string& yaml_text, const std::string& name) {
  try {
    return YAML::Load(yaml_text);
  } catch (const YAML::ParserException& e) {
    throw ConfigError(name, e.mark.line + 1, "(yaml)", e.msg);
  }
}

std::string readConfigFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw ConfigError(path, 0, "(file)", "cannot open the file");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

Mechanism parseMechanism(const std::string& yaml_text, const std::string& name) {
  return build(parseYaml(yaml_text, name), name);
}

Mechanism loadMechanism(const std::string& path) {
  return parseMechanism(readConfigFile(path), path);
}

}  // namespace pkm::model
