// How the real-time cost grows with the number of chains N = 2..8 (all actuated, nu = N,
// d = N - 2 degrees of redundancy): one control step (encoders -> FK update + observers ->
// controller -> distribution), the estimator step alone, and one 1 ms plant period (4 RK4
// substeps, projection, friction, encoders). The mechanisms are tests/common/n_chain_rig.hpp's
// evenChains(N): the rig's links and drives, bases evenly on a circle of radius 0.3 m about
// (0.30, 0) m, all branch +1 (ASSUMED design variants). The encoder readings follow one
// revolution of the 1 Hz demo circle (radius 0.08 m), quantised to 20 000 counts.
// Counter `failed`: fraction of cycles without a torque (or plant steps that failed).
// The growth exponent b of t = a N^b: fit log t against log N, e.g.
//   bench_scaling --benchmark_format=json | python3 -c '...'   (see README / the report).

#include <benchmark/benchmark.h>

#include <cmath>
#include <vector>

#include "bench_main.hpp"
#include "circle_cycles.hpp"
#include "n_chain_rig.hpp"
#include "pkm/control/control_step.hpp"
#include "pkm/control/state_estimator.hpp"
#include "pkm/dynamics/dynamics.hpp"
#include "pkm/kinematics/actuation.hpp"
#include "pkm/kinematics/inverse_kinematics.hpp"
#include "pkm/sim/plant.hpp"

namespace {

using namespace pkm;

struct Rig {
  model::Mechanism m;
  std::vector<kin::ActuatorVector> readings;
  std::vector<ctl::TrajectorySample> refs;
};

const Rig& rigOf(int n) {
  static std::vector<Rig> rigs = [] {
    std::vector<Rig> out(kin::kMaxChains + 1);
    for (int k = 2; k <= kin::kMaxChains; ++k) {
      Rig& r = out[static_cast<std::size_t>(k)];
      r.m = test::evenChains(k);
      bench::CircleCycles c = bench::circleCycles(r.m);
      r.readings = std::move(c.readings);
      r.refs = std::move(c.refs);
    }
    return out;
  }();
  return rigs[static_cast<std::size_t>(n)];
}

void BM_ControlStepN(benchmark::State& state, ctl::ControllerKind kind) {
  const Rig& r = rigOf(static_cast<int>(state.range(0)));
  ctl::ControllerConfig cfg;
  cfg.preload.min_torque = 0.1;  // the distribution does its full work
  ctl::ControlStep step(r.m, kind, cfg);
  step.reset(r.readings[0], r.refs[0].p);
  kin::ActuatorVector tau(static_cast<Eigen::Index>(r.m.actuated.size()));
  std::size_t k = 0;
  double failed = 0, limited = 0;
  for (auto _ : state) {
    const ctl::Status s = step.step(r.readings[k], r.refs[k], tau);
    benchmark::DoNotOptimize(s);
    benchmark::DoNotOptimize(tau.data());
    failed += !ctl::producedTorque(s);
    limited += s == ctl::Status::kRedistributed || s == ctl::Status::kSaturated;
    k = (k + 1) % r.readings.size();
  }
  const double n = static_cast<double>(state.iterations());
  state.counters["failed"] = failed / n;
  state.counters["limited"] = limited / n;
  state.SetComplexityN(state.range(0));
}
BENCHMARK_CAPTURE(BM_ControlStepN, computed_torque, ctl::ControllerKind::kComputedTorque)
    ->ArgName("N")
    ->DenseRange(2, kin::kMaxChains)
    ->Complexity();
BENCHMARK_CAPTURE(BM_ControlStepN, kinematic, ctl::ControllerKind::kKinematic)
    ->ArgName("N")
    ->DenseRange(2, kin::kMaxChains)
    ->Complexity();

void BM_EstimatorN(benchmark::State& state) {
  const Rig& r = rigOf(static_cast<int>(state.range(0)));
  ctl::StateEstimator est(kin::Geometry::fromMechanism(r.m), ctl::EstimatorConfig{});
  est.reset(r.readings[0], r.refs[0].p);
  std::size_t k = 0;
  double failed = 0;
  for (auto _ : state) {
    const ctl::Status s = est.update(r.readings[k]);
    benchmark::DoNotOptimize(s);
    failed += s != ctl::Status::kOk;
    k = (k + 1) % r.readings.size();
  }
  state.counters["failed"] = failed / static_cast<double>(state.iterations());
  state.SetComplexityN(state.range(0));
}
BENCHMARK(BM_EstimatorN)->ArgName("N")->DenseRange(2, kin::kMaxChains)->Complexity();

// The dense dynamics evaluation at one state of the circle (M, C, N, A, (A M^-1 A^T)^-1, P_w,
// P_T in the 2N ambient coordinates, eq. 7-13): what made the computed-torque step grow faster
// than N while it formed P_w (it no longer does: tau_a = G~^T J^T (M Theta_dd + C + N), O(N)).
// The plant still evaluates it every substep.
void BM_DynamicsEvaluateN(benchmark::State& state) {
  const Rig& r = rigOf(static_cast<int>(state.range(0)));
  const dyn::InertialModel im = dyn::InertialModel::fromMechanism(r.m);
  kin::JointVector q, qd;
  kin::inverseKinematics(im.geometry, r.refs[100].p, im.geometry.branch, q);
  kin::VelocityMap J;
  kin::velocityMap(im.geometry, q, J);
  qd = J * r.refs[100].v;
  dyn::DynamicsState s;
  for (auto _ : state) {
    benchmark::DoNotOptimize(q.data());
    benchmark::DoNotOptimize(dyn::evaluate(im, q, qd, s));
    benchmark::DoNotOptimize(s.P_T.data());
    benchmark::ClobberMemory();
  }
  state.SetComplexityN(state.range(0));
}
BENCHMARK(BM_DynamicsEvaluateN)->ArgName("N")->DenseRange(2, kin::kMaxChains)->Complexity();

void BM_PlantPeriodN(benchmark::State& state) {
  const Rig& r = rigOf(static_cast<int>(state.range(0)));
  sim::Plant plant;
  plant.configure(r.m, sim::PlantOptions{});
  const Eigen::Vector2d X0(0.30, 0.0);
  plant.reset(X0, {0.0, 0.0});
  kin::ActuatorVector tau(static_cast<Eigen::Index>(r.m.actuated.size()));
  for (int i = 0; i < tau.size(); ++i) tau(i) = (i % 2 == 0 ? 0.02 : -0.015);
  long k = 0;
  double failed = 0;
  for (auto _ : state) {
    const kin::Status s = plant.step(tau);
    failed += s != kin::Status::kOk;
    if (s != kin::Status::kOk || ++k % 2000 == 0) {
      state.PauseTiming();
      plant.reset(X0, {0.0, 0.0});
      state.ResumeTiming();
    }
    benchmark::DoNotOptimize(plant.state().q.data());
  }
  state.counters["failed"] = failed / static_cast<double>(state.iterations());
  state.SetComplexityN(state.range(0));
}
BENCHMARK(BM_PlantPeriodN)->ArgName("N")->DenseRange(2, kin::kMaxChains)->Complexity();

}  // namespace

PKM_BENCHMARK_MAIN(
    "bench_scaling",
    "cost of one control step, one estimator step and one plant period against the number\n"
    "of chains N = 2..8 (all actuated; evenly placed variants of the rig)")
