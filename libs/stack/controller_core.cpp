#include "controller_core.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <exception>

namespace pkm::svc {

namespace {

// The degraded sets built at configure time, largest first, each in the order of m.actuated
// (the supervisor's active_joints keep that order): every subset of at least two drives for
// nu <= kAllSubsetsUpTo (the four-chain rig: 4 with one drive lost, 6 with two), else those
// with one or two drives lost (nu = 8: 36 sets instead of 246).
constexpr std::size_t kAllSubsetsUpTo = 5;

std::vector<std::vector<std::size_t>> degradedSubsets(std::size_t nu) {
  std::vector<std::vector<std::size_t>> out;
  if (nu < 3) return out;
  const std::size_t smallest = nu <= kAllSubsetsUpTo ? 2 : std::max<std::size_t>(2, nu - 2);
  for (std::size_t size = nu - 1; size >= smallest; --size) {
    for (unsigned mask = (1U << nu) - 1; mask > 0; --mask) {
      if (static_cast<std::size_t>(std::popcount(mask)) != size) continue;
      std::vector<std::size_t> keep;
      for (std::size_t k = 0; k < nu; ++k) {
        if ((mask >> (nu - 1 - k)) & 1U) keep.push_back(k);
      }
      out.push_back(std::move(keep));
    }
  }
  return out;
}

}  // namespace

ControllerCore::ControllerCore(const model::Mechanism& m, ctl::ControllerKind kind,
                               const ctl::ControllerConfig& cfg)
    : m_(m), kind_(kind) {
  const std::vector<std::vector<std::size_t>> subsets = degradedSubsets(m.actuated.size());
  actuations_.reserve(subsets.size() + 1);
  actuations_.push_back({m.actuated, std::make_unique<ctl::ControlStep>(m, kind, cfg)});
  // Every degraded set the supervisor may switch to (any drives lost, at least two left:
  // supervisor_core.hpp): one drive lost leaves a redundant set (nu >= 4) or the exactly
  // actuated pair of Example 2; two or more lost (nu >= 4) the smaller sets down to a pair.
  for (const std::vector<std::size_t>& keep : subsets) {
    model::Mechanism d = m;
    d.actuated.clear();
    d.drives.clear();
    ctl::ControllerConfig c = cfg;
    if (cfg.preload.v.size() != 0) c.preload.v.resize(static_cast<Eigen::Index>(keep.size()));
    for (std::size_t i = 0; i < keep.size(); ++i) {
      const int joint = m.actuated[keep[i]];
      d.actuated.push_back(joint);
      if (const model::Drive* drive = m.driveFor(joint)) d.drives.push_back(*drive);
      // The preload vector's entries of the remaining drives (projected onto their null(G)).
      if (cfg.preload.v.size() != 0) {
        c.preload.v(static_cast<Eigen::Index>(i)) =
            cfg.preload.v(static_cast<Eigen::Index>(keep[i]));
      }
    }
    actuations_.push_back({d.actuated, std::make_unique<ctl::ControlStep>(d, kind, c)});
  }
  active_ = &actuations_.front();
  nu_ = static_cast<int>(m.actuated.size());
  tau_active_.setZero(nu_);
}

ControllerCore::~ControllerCore() = default;

double ControllerCore::rmsError() const {
  return err_count_ ? std::sqrt(sum_sq_ / static_cast<double>(err_count_)) : 0.0;
}

bool ControllerCore::accept(const ControllerEstimate& e) noexcept {
  const bool usable = e.valid && e.X.allFinite() && e.X_dot.allFinite();
  if (!usable || (has_last_ && e.cycle <= last_cycle_)) {
    ++rejected_;
    return false;
  }
  has_last_ = true;
  last_cycle_ = e.cycle;
  return true;
}

void ControllerCore::supervisorAlive(bool alive) noexcept {
  if (have_supervisor_ && !alive) mode_ = Mode::kEstop;
}

SupervisorUpdate ControllerCore::onSupervisor(const SupervisorSample& s) noexcept {
  if (static_cast<std::uint32_t>(s.mode) > kLastMode) return SupervisorUpdate::kRejected;
  have_supervisor_ = true;
  const Mode previous = mode_;
  mode_ = s.mode;
  accepted_id_ = s.accepted_trajectory;
  SupervisorUpdate result = SupervisorUpdate::kOk;
  const auto same = [&](const std::vector<int>& joints) {
    return std::equal(joints.begin(), joints.end(), s.active_joints.begin(), s.active_joints.end());
  };
  if (!s.active_joints.empty() && (unsupported_ || !same(active_->joints))) {
    const auto it = std::find_if(actuations_.begin(), actuations_.end(),
                                 [&](const Actuation& a) { return same(a.joints); });
    if (it != actuations_.end()) {
      active_ = &*it;
      unsupported_ = false;
      result = SupervisorUpdate::kActuationChanged;
    } else if (s.active_joints.size() >= 2 &&
               std::all_of(s.active_joints.begin(), s.active_joints.end(), [&](int j) {
                 return std::find(m_.actuated.begin(), m_.actuated.end(), j) != m_.actuated.end();
               })) {
      // A set of the mechanism's drives that was not built (nu > kAllSubsetsUpTo, more than
      // two lost): no torque rather than a distribution over drives that are gone.
      if (!unsupported_) result = SupervisorUpdate::kActuationChanged;
      unsupported_ = true;
    }
    // Anything else (joints that are not actuated) is malformed: ignored.
  }
  if (mode_ == Mode::kHold && previous != Mode::kHold) holdHere();
  return result;
}

void ControllerCore::onTrajectory(const TrajectoryRequest& request) {
  requests_[request.id] = request;
  if (requests_.size() > 16) requests_.erase(requests_.begin());
}

void ControllerCore::holdHere() noexcept {
  plan_.reset();
  hold_point_ = X_now_;
}

// Starts the accepted plan (an event; the plan's construction may allocate). False when the
// accepted trajectory is malformed (the supervisor should not have accepted it; stay holding).
bool ControllerCore::maybeStartPlan(long long stamp_ns) noexcept {
  if (accepted_id_ == 0 || accepted_id_ == running_id_) return true;
  const auto it = requests_.find(accepted_id_);
  if (it == requests_.end()) return true;
  try {
    plan_ = makePlan(it->second, X_now_);
    running_id_ = accepted_id_;
    plan_t0_ns_ = stamp_ns;
    sum_sq_ = 0.0;
    max_err_ = 0.0;
    err_count_ = 0;
  } catch (const std::exception&) {
    running_id_ = accepted_id_;
    return false;
  }
  return true;
}

ControllerCycle ControllerCore::cycle(const ControllerEstimate& e,
                                      kin::ActuatorVector& tau) noexcept {
  ControllerCycle out;
  X_now_ = e.X;
  if (!started_) {
    hold_point_ = X_now_;
    started_ = true;
  }
  out.zero_torque =
      !have_supervisor_ || mode_ == Mode::kEstop || mode_ == Mode::kFault || mode_ == Mode::kInit;
  if (!out.zero_torque && mode_ != Mode::kHold) out.malformed_plan = !maybeStartPlan(e.time_ns);
  ctl::TrajectorySample ref;
  ref.p = hold_point_;
  double t = 0.0;
  if (plan_ && mode_ != Mode::kHold) {
    t = static_cast<double>(e.time_ns - plan_t0_ns_) * 1e-9;
    plan_->sample(t, ref);
    if (t > plan_->duration()) {  // finished: hold its end
      hold_point_ = ref.p;
      plan_.reset();
      finished_id_ = running_id_;
    }
  }
  tau.setZero(nu_);
  if (!out.zero_torque && unsupported_) {
    out.status = ctl::Status::kInvalidInput;
    out.no_torque = true;
  } else if (!out.zero_torque) {
    ctl::ControlStep& step = *active_->step;
    out.status = ctl::exactState(step.geometry(), X_now_, e.X_dot, state_);
    if (out.status == ctl::Status::kOk) out.status = step.control(state_, ref, tau_active_);
    if (ctl::producedTorque(out.status)) {
      if (out.status == ctl::Status::kSaturated) ++saturated_;
      // Map the active drives' torques onto the full set (a lost drive gets zero).
      const std::vector<int>& active = active_->joints;
      for (int k = 0, a = 0; k < nu_; ++k) {
        if (a < static_cast<int>(active.size()) &&
            m_.actuated[static_cast<std::size_t>(k)] == active[static_cast<std::size_t>(a)]) {
          tau(k) = tau_active_(a++);
        }
      }
    } else {
      out.no_torque = true;
    }
    const double err = (ref.p - X_now_).norm();
    if (plan_ && t >= plan_->approach_time) {  // the tracking figures cover the motion only
      sum_sq_ += err * err;
      ++err_count_;
      max_err_ = std::max(max_err_, err);
    }
    last_err_ = ref.p - X_now_;
  }
  ++cycle_;
  out.publish_status = cycle_ % 10 == 0;
  return out;
}

}  // namespace pkm::svc
