// Micro-benchmarks of the dynamics and of the simulated plant on the HKUST rig (three chains).

#include <benchmark/benchmark.h>

#include "bench_main.hpp"
#include "pkm/dynamics/dynamics.hpp"
#include "pkm/kinematics/inverse_kinematics.hpp"
#include "pkm/model/config_loader.hpp"
#include "pkm/sim/plant.hpp"

namespace {

using namespace pkm;

const model::Mechanism& rig() {
  static const model::Mechanism m = model::loadMechanism(PKM_RIG_CONFIG);
  return m;
}

struct RigState {
  dyn::InertialModel im = dyn::InertialModel::fromMechanism(rig());
  kin::JointVector q, qd, tau;
  RigState() {
    const Eigen::Vector2d X(0.33, -0.04), X_d(0.2, -0.1);
    kin::inverseKinematics(im.geometry, X, im.geometry.branch, q);
    kin::VelocityMap J;
    kin::velocityMap(im.geometry, q, J);
    qd = J * X_d;
    kin::ActuatorVector tau_a(3);
    tau_a << 0.5, -0.2, 0.3;
    dyn::ambientTorque(im.geometry, tau_a, tau);
  }
};

// M, M^-1, C, N, A, A_dot, (A M^-1 A^T)^-1, P_w, P_T at one state (eq. 7-13).
void BM_DynamicsEvaluate(benchmark::State& state) {
  RigState r;
  dyn::DynamicsState s;
  for (auto _ : state) {
    benchmark::DoNotOptimize(r.q.data());
    dyn::evaluate(r.im, r.q, r.qd, s);
    benchmark::DoNotOptimize(s.P_T.data());
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_DynamicsEvaluate);

// lambda (eq. 10) and Theta_dd (eq. 11-12) from an evaluated state.
void BM_ForwardDynamics(benchmark::State& state) {
  RigState r;
  dyn::DynamicsState s;
  dyn::evaluate(r.im, r.q, r.qd, s);
  kin::JointVector qdd;
  kin::ConstraintVector lambda;
  for (auto _ : state) {
    benchmark::DoNotOptimize(r.tau.data());
    dyn::forwardDynamics(s, r.qd, r.tau, qdd, lambda);
    benchmark::DoNotOptimize(qdd.data());
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_ForwardDynamics);

// One 1 ms plant period (default: 4 RK4 substeps, projection, friction, encoders).
void BM_PlantStep(benchmark::State& state) {
  sim::PlantOptions o;
  o.integrator =
      state.range(0) == 0 ? sim::Integrator::kAmbientProjected : sim::Integrator::kReduced;
  o.substeps = static_cast<int>(state.range(1));
  sim::Plant plant;
  plant.configure(rig(), o);
  plant.reset({0.30, 0.0}, {0.0, 0.0});
  kin::ActuatorVector tau(3);
  tau << 0.02, -0.01, 0.015;
  long k = 0;
  for (auto _ : state) {
    if (plant.step(tau) != kin::Status::kOk || ++k % 2000 == 0) {
      state.PauseTiming();
      plant.reset({0.30, 0.0}, {0.0, 0.0});
      state.ResumeTiming();
    }
    benchmark::DoNotOptimize(plant.state().q.data());
  }
}
BENCHMARK(BM_PlantStep)
    ->ArgNames({"reduced", "substeps"})
    ->Args({0, 4})
    ->Args({0, 1})
    ->Args({1, 4});

}  // namespace

PKM_BENCHMARK_MAIN("bench_dynamics",
                   "micro-benchmarks of the dynamics and of the simulated plant on the HKUST rig")
