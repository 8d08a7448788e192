#pragma once
// The input of the control-cycle benches: one revolution of the 1 Hz demo circle (radius
// 0.08 m about (0.30, 0) m, no ramp) at 1 kHz, with the encoder readings of a mechanism that
// follows it 0.2 mm off, quantised to 20 000 counts, so the FK update does the work it does on
// the rig.

#include <cmath>
#include <vector>

#include "pkm/control/trajectory.hpp"
#include "pkm/kinematics/actuation.hpp"
#include "pkm/kinematics/geometry.hpp"
#include "pkm/kinematics/inverse_kinematics.hpp"
#include "pkm/model/mechanism.hpp"

namespace pkm::bench {

inline ctl::Trajectory demoCircle() {
  ctl::CircleTrajectory::Params p;
  p.centre = {0.30, 0.0};
  p.radius = 0.08;
  p.frequency = 1.0;
  p.ramp_time = 0.0;
  return ctl::CircleTrajectory(p);
}

struct CircleCycles {
  std::vector<kin::ActuatorVector> readings;
  std::vector<ctl::TrajectorySample> refs;
};

inline CircleCycles circleCycles(const model::Mechanism& m) {
  CircleCycles out;
  const kin::Geometry g = kin::Geometry::fromMechanism(m);
  const ctl::Trajectory tr = demoCircle();
  const double quantum = 2.0 * 3.141592653589793 / 20000.0;
  for (int k = 0; k < 1000; ++k) {
    const ctl::TrajectorySample s = tr.sample(k * 1e-3);
    kin::JointVector q;
    kin::inverseKinematics(g, s.p + Eigen::Vector2d(2e-4, -1e-4), g.branch, q);
    kin::ActuatorVector qa;
    kin::selectActuated(g, q, qa);
    for (int i = 0; i < qa.size(); ++i) qa(i) = quantum * std::floor(qa(i) / quantum);
    out.readings.push_back(qa);
    out.refs.push_back(s);
  }
  return out;
}

}  // namespace pkm::bench
