// Micro-benchmarks of one real-time control cycle on the HKUST rig (three chains, three
// drives): encoders -> G~ FK update from the last estimate + observers -> controller
// (computed torque: dynamics evaluation, P_w1 minimal-norm solve) -> distribution (preload,
// limits). The encoder readings follow one revolution of the 1 Hz demo circle, quantised to
// 20 000 counts, so the FK update does the work it does on the rig.

#include <benchmark/benchmark.h>

#include <cmath>
#include <vector>

#include "bench_main.hpp"
#include "circle_cycles.hpp"
#include "n_chain_rig.hpp"
#include "pkm/control/computed_torque_controller.hpp"
#include "pkm/control/control_step.hpp"
#include "pkm/control/state_estimator.hpp"
#include "pkm/control/torque_distribution.hpp"
#include "pkm/kinematics/actuation.hpp"
#include "pkm/kinematics/inverse_kinematics.hpp"
#include "pkm/model/config_loader.hpp"

namespace {

using namespace pkm;

const model::Mechanism& rig() {
  static const model::Mechanism m = model::loadMechanism(PKM_RIG_CONFIG);
  return m;
}

using Cycles = bench::CircleCycles;

const Cycles& cycles() {
  static const Cycles c = bench::circleCycles(rig());
  return c;
}

void BM_ControlStep(benchmark::State& state, ctl::ControllerKind kind) {
  ctl::ControllerConfig cfg;
  cfg.preload.min_torque = 0.1;  // the distribution does its full work
  ctl::ControlStep step(rig(), kind, cfg);
  const Cycles& c = cycles();
  step.reset(c.readings[0], c.refs[0].p);
  kin::ActuatorVector tau(3);
  std::size_t k = 0;
  for (auto _ : state) {
    const ctl::Status s = step.step(c.readings[k], c.refs[k], tau);
    benchmark::DoNotOptimize(s);
    benchmark::DoNotOptimize(tau.data());
    k = (k + 1) % c.readings.size();
  }
}
BENCHMARK_CAPTURE(BM_ControlStep, kinematic, ctl::ControllerKind::kKinematic);
BENCHMARK_CAPTURE(BM_ControlStep, pd, ctl::ControllerKind::kJointPd);
BENCHMARK_CAPTURE(BM_ControlStep, computed_torque, ctl::ControllerKind::kComputedTorque);

// d = 2: the 4-chain variant of issue 15 (rig + a fourth chain at (0.23, -0.35) m, theta4
// actuated) with the drive limits lowered to 1 N m and a preload vector (2.5 N m entries)
// whose null part exceeds them, so that the null-space QP (null_space_qp.hpp) runs with
// active limits in every cycle. Counters: fraction of cycles redistributed / saturated, mean QP
// steps.
model::Mechanism fourChains(double torque_limit) {
  model::Mechanism out = test::rigWithExtraChains(1);
  for (model::Drive& d : out.drives) d.torque_limit = torque_limit;
  return out;
}

void BM_ControlStepRedundant(benchmark::State& state, ctl::ControllerKind kind, bool active) {
  const model::Mechanism m = fourChains(active ? 1.0 : 5.0);
  ctl::ControllerConfig cfg;
  cfg.preload.min_torque = 0.1;
  if (active) {
    cfg.preload.v.resize(4);
    cfg.preload.v << 2.5, -2.5, 2.5, -2.5;
  }
  ctl::ControlStep step(m, kind, cfg);
  static const Cycles c = bench::circleCycles(m);
  step.reset(c.readings[0], c.refs[0].p);
  kin::ActuatorVector tau(4);
  std::size_t k = 0;
  double redistributed = 0, saturated = 0, iterations = 0, failed = 0;
  for (auto _ : state) {
    const ctl::Status s = step.step(c.readings[k], c.refs[k], tau);
    benchmark::DoNotOptimize(s);
    benchmark::DoNotOptimize(tau.data());
    redistributed += s == ctl::Status::kRedistributed;
    saturated += s == ctl::Status::kSaturated;
    failed += !ctl::producedTorque(s);
    iterations += step.distribution().iterations;
    k = (k + 1) % c.readings.size();
  }
  const double n = static_cast<double>(state.iterations());
  state.counters["redistributed"] = redistributed / n;
  state.counters["saturated"] = saturated / n;
  state.counters["failed"] = failed / n;
  state.counters["qp_steps"] = iterations / n;
}
BENCHMARK_CAPTURE(BM_ControlStepRedundant, d2_kinematic, ctl::ControllerKind::kKinematic, true);
BENCHMARK_CAPTURE(BM_ControlStepRedundant, d2_computed_torque, ctl::ControllerKind::kComputedTorque,
                  true);
// The same with the rig's 5 N m limits and no preload vector (the QP rarely runs): the cost
// of the solver is the difference.
BENCHMARK_CAPTURE(BM_ControlStepRedundant, d2_computed_torque_within_limits,
                  ctl::ControllerKind::kComputedTorque, false);

// The estimator alone (FK update + observers + J, G^T, G~).
void BM_EstimatorUpdate(benchmark::State& state) {
  const kin::Geometry g = kin::Geometry::fromMechanism(rig());
  ctl::StateEstimator est(g, ctl::EstimatorConfig{});
  const Cycles& c = cycles();
  est.reset(c.readings[0], c.refs[0].p);
  std::size_t k = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(est.update(c.readings[k]));
    k = (k + 1) % c.readings.size();
  }
}
BENCHMARK(BM_EstimatorUpdate);

// The computed-torque law alone at an exact state (eq. 15 + P_w1 minimal-norm solve).
void BM_ComputedTorque(benchmark::State& state) {
  const kin::Geometry g = kin::Geometry::fromMechanism(rig());
  ctl::ComputedTorqueController ct(rig(), ctl::ComputedTorqueGains{});
  const Cycles& c = cycles();
  std::vector<ctl::EndEffectorState> states(c.refs.size());
  for (std::size_t k = 0; k < c.refs.size(); ++k) {
    ctl::exactState(g, c.refs[k].p, c.refs[k].v, states[k]);
  }
  kin::ActuatorVector tau(3);
  std::size_t k = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(ct.compute(states[k], c.refs[k], tau));
    benchmark::DoNotOptimize(tau.data());
    k = (k + 1) % states.size();
  }
}
BENCHMARK(BM_ComputedTorque);

}  // namespace

PKM_BENCHMARK_MAIN(
    "bench_control",
    "micro-benchmarks of one real-time control cycle on the HKUST rig (FK update, observers,\n"
    "computed torque, distribution), and on its 4-chain variant (d = 2) with the drive\n"
    "limits active (the null-space QP in every cycle)")
