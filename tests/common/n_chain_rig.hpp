#pragma once
// Mechanisms with more (or fewer) chains than the HKUST rig, for the tests and benchmarks of
// higher redundancy. Built as YAML text and read by the model's own loader (its validation).
//  - rigWithExtraChains(k): the rig plus k = 1 or 2 chains: the fourth chain of the 4-chain
//    variant of issue 15 at (0.23, -0.35) m, branch +1, and its mirror image (0.23, 0.35) m
//    as a fifth (branch -1, the mirror of +1); every theta actuated, the rig's drives.
//  - evenChains(N): N = 2..8 chains with the rig's links and drives, bases evenly on a circle
//    of radius 0.3 m about the workspace centre (0.30, 0) m (the centre of the demo circle),
//    the first at the rig's A1 = (0, 0), all branch +1 (rotational symmetry), all actuated.
// ASSUMED: these are design variants for tests, not measured machines.

#include <cmath>
#include <numbers>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "pkm/model/config_loader.hpp"

namespace pkm::test {

inline model::Mechanism mechanismFromBases(const std::string& name,
                                           const std::vector<std::pair<double, double>>& bases,
                                           const std::vector<int>& branches) {
  std::ostringstream y;
  y.precision(17);
  y << "mechanism:\n  name: " << name << "\n  gravity: [0.0, 0.0]\n  chains:\n";
  for (std::size_t i = 0; i < bases.size(); ++i) {
    y << "    - base: [" << bases[i].first << ", " << bases[i].second << "]\n"
      << "      proximal: {length: 0.300, mass: 0.5, com: 0.150, inertia: 3.75e-3}\n"
      << "      distal:   {length: 0.175, mass: 0.3, com: 0.0875, inertia: 7.65625e-4}\n"
      << "      branch: " << branches[i] << "\n";
  }
  y << "  end_effector: {mass: 0.2, chain: 1}\n  actuated: [";
  for (std::size_t i = 0; i < bases.size(); ++i) y << (i ? ", " : "") << "theta" << i + 1;
  y << "]\ndrives:\n";
  for (std::size_t i = 0; i < bases.size(); ++i) {
    y << "  - {joint: theta" << i + 1
      << ", rotor_inertia: 1.0e-4, gear_ratio: 1.0, torque_limit: 5.0,"
         " viscous_friction: 0.01, coulomb_friction: 0.02, encoder_counts: 20000}\n";
  }
  return model::parseMechanism(y.str(), name);
}

inline model::Mechanism rigWithExtraChains(int k) {
  std::vector<std::pair<double, double>> bases = {{0.0, 0.0}, {0.46, -0.155}, {0.46, 0.155}};
  std::vector<int> branches = {1, -1, -1};
  if (k >= 1) {
    bases.emplace_back(0.23, -0.35);
    branches.push_back(1);
  }
  if (k >= 2) {
    bases.emplace_back(0.23, 0.35);
    branches.push_back(-1);
  }
  return mechanismFromBases("rig+" + std::to_string(k), bases, branches);
}

inline model::Mechanism evenChains(int n) {
  std::vector<std::pair<double, double>> bases;
  std::vector<int> branches;
  for (int i = 0; i < n; ++i) {
    const double a = std::numbers::pi + 2.0 * std::numbers::pi * i / n;
    bases.emplace_back(0.30 + 0.3 * std::cos(a), 0.3 * std::sin(a));
    branches.push_back(1);
  }
  return mechanismFromBases("even-" + std::to_string(n), bases, branches);
}

}  // namespace pkm::test
