#include "pkm/control/closed_loop.hpp"

#include <algorithm>
#include <cmath>
#include <deque>
#include <memory>
#include <stdexcept>

#include "pkm/control/trajectory_check.hpp"

namespace pkm::ctl {

ClosedLoopResult runClosedLoop(const model::Mechanism& m, ControllerKind kind,
                               const ControllerConfig& cfg, const Trajectory& trajectory,
                               const ClosedLoopOptions& options) {
  if (!(options.duration > 0.0) || !std::isfinite(options.duration)) {
    throw std::invalid_argument("the duration must be positive");
  }
  if (options.latency_cycles < 0 || options.latency_cycles > 10) {
    throw std::invalid_argument("latency_cycles must be in 0..10");
  }
  const kin::Geometry g = kin::Geometry::fromMechanism(m);
  if (options.check_trajectory) {
    const TrajectoryCheck check = checkTrajectory(g, trajectory, cfg.trajectory);
    if (!check.ok) throw std::invalid_argument("trajectory rejected: " + check.reason);
  }
  sim::PlantOptions po;
  po.period = cfg.period;
  po.substeps = options.substeps;
  po.encoders.quantise = options.quantise;
  po.encoders.noise_stddev = options.encoder_noise;
  po.encoders.seed = options.seed;
  const std::unique_ptr<sim::PlantInterface> plant_ptr = sim::makePlant(options.plant, m, po);
  sim::PlantInterface& plant = *plant_ptr;
  const TrajectorySample start = trajectory.sample(0.0);
  if (plant.reset(start.p, start.v) != kin::Status::kOk) {
    throw std::invalid_argument("the plant cannot start at the trajectory's first point");
  }
  ControlStep control(m, kind, cfg);
  kin::ActuatorVector qa;
  plant.readEncoders(qa);
  if (const Status s = control.reset(qa, start.p); s != Status::kOk) {
    throw std::invalid_argument(std::string("the estimator cannot start: ") + toString(s));
  }

  ClosedLoopResult r;
  r.kind = kind;
  const int nu = g.num_actuated;
  r.peak_torque.assign(static_cast<std::size_t>(nu), 0.0);
  const auto cycles = static_cast<long>(std::llround(options.duration / cfg.period));
  if (options.record_trace) r.trace.reserve(static_cast<std::size_t>(cycles));
  // Commands waiting for their cycle (latency), oldest first; zero torque until the first.
  std::deque<kin::ActuatorVector> pending;
  for (int k = 0; k < options.latency_cycles; ++k) pending.push_back(kin::ActuatorVector::Zero(nu));
  double sum_sq = 0.0;
  kin::ActuatorVector tau;
  TrajectorySample ref;
  for (long k = 0; k < cycles; ++k) {
    const double t = static_cast<double>(k) * cfg.period;
    plant.readEncoders(qa);
    trajectory.sample(t, ref);
    const Status s = control.step(qa, ref, tau);
    ++r.status_counts[static_cast<std::size_t>(s)];
    const sim::PlantState& ps = plant.state();
    const double e = (ref.p - ps.X).norm();
    sum_sq += e * e;
    r.max_error = std::max(r.max_error, e);
    for (int i = 0; i < nu; ++i) {
      auto& peak = r.peak_torque[static_cast<std::size_t>(i)];
      peak = std::max(peak, std::fabs(tau(i)));
    }
    if (options.record_trace) {
      ClosedLoopSample c;
      c.t = t;
      c.X_d = ref.p;
      c.X = ps.X;
      c.X_hat = control.estimate().X;
      c.error = e;
      for (int i = 0; i < nu; ++i) c.tau[static_cast<std::size_t>(i)] = tau(i);
      c.status = s;
      r.trace.push_back(c);
    }
    ++r.cycles;
    pending.push_back(tau);
    const kin::ActuatorVector applied = pending.front();
    pending.pop_front();
    r.plant_status = plant.step(applied);
    if (r.plant_status != kin::Status::kOk) break;
  }
  r.rms_error = r.cycles > 0 ? std::sqrt(sum_sq / static_cast<double>(r.cycles)) : 0.0;
  return r;
}

}  // namespace pkm::ctl
