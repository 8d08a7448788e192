// Micro-benchmarks of the kinematic hot paths on the HKUST rig (three chains).

#include <benchmark/benchmark.h>

#include "bench_main.hpp"
#include "pkm/kinematics/actuation.hpp"
#include "pkm/kinematics/forward_kinematics.hpp"
#include "pkm/kinematics/inverse_kinematics.hpp"
#include "pkm/model/config_loader.hpp"
#include "pkm/singularity/measures.hpp"

namespace {

using namespace pkm;

const kin::Geometry& rig() {
  static const kin::Geometry g = kin::Geometry::fromMechanism(model::loadMechanism(PKM_RIG_CONFIG));
  return g;
}

// IK of every chain + J + G^T + G~ at a point of the demo circle.
void BM_IkGtGtilde(benchmark::State& state) {
  const kin::Geometry& g = rig();
  Eigen::Vector2d X(0.35, 0.03);
  kin::JointVector q;
  kin::VelocityMap J;
  kin::ActuationJacobianT GT;
  kin::ForwardMap Gt;
  for (auto _ : state) {
    benchmark::DoNotOptimize(X);
    kin::inverseKinematics(g, X, g.branch, q);
    kin::velocityMap(g, q, J);
    kin::actuationJacobianT(g, J, GT);
    kin::forwardMap(GT, Gt);
    benchmark::DoNotOptimize(Gt.data());
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_IkGtGtilde);

// One G~ FK update as the estimator runs it each cycle: from last cycle's estimate, for
// encoders that moved by one cycle of a 0.5 m/s motion.
void BM_FkUpdate(benchmark::State& state) {
  const kin::Geometry& g = rig();
  const Eigen::Vector2d X_true(0.35, 0.03);
  kin::JointVector q;
  kin::inverseKinematics(g, X_true, g.branch, q);
  kin::ActuatorVector qa;
  kin::selectActuated(g, q, qa);
  kin::FkOptions opt;
  opt.step_tol = 1e-9;
  for (auto _ : state) {
    Eigen::Vector2d X = X_true + Eigen::Vector2d(5e-4, -2e-4);
    benchmark::DoNotOptimize(X);
    const kin::FkResult r = kin::refineForward(g, qa, g.branch, X, q, opt);
    benchmark::DoNotOptimize(r);
    benchmark::DoNotOptimize(X);
  }
}
BENCHMARK(BM_FkUpdate);

void BM_SigmaMin(benchmark::State& state) {
  const kin::Geometry& g = rig();
  kin::JointVector q;
  kin::inverseKinematics(g, Eigen::Vector2d(0.35, 0.03), g.branch, q);
  kin::VelocityMap J;
  kin::velocityMap(g, q, J);
  kin::ActuationJacobianT GT;
  kin::actuationJacobianT(g, J, GT);
  for (auto _ : state) {
    benchmark::DoNotOptimize(GT.data());
    const auto sv = sing::singularValues(GT);
    benchmark::DoNotOptimize(sv);
  }
}
BENCHMARK(BM_SigmaMin);

}  // namespace

PKM_BENCHMARK_MAIN(
    "bench_kinematics",
    "micro-benchmarks of the kinematic hot paths (IK, FK, G^T, G~, sigma_min) on the HKUST rig")
