#include "supervisor_core.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <sstream>

#include "pkm/kinematics/actuation.hpp"
#include "pkm/kinematics/inverse_kinematics.hpp"
#include "pkm/singularity/measures.hpp"

namespace pkm::svc {

const char* modeName(Mode m) noexcept {
  switch (m) {
    case Mode::kInit:
      return "INIT";
    case Mode::kReady:
      return "READY";
    case Mode::kRunning:
      return "RUNNING";
    case Mode::kDegraded:
      return "DEGRADED";
    case Mode::kHold:
      return "HOLD";
    case Mode::kEstop:
      return "ESTOP";
    case Mode::kFault:
      return "FAULT";
  }
  return "?";
}

// The drive fault table of the header, most specific entries first.
DriveFaultClass driveFaultReaction(std::uint32_t fault_code) noexcept {
  struct Entry {
    std::uint16_t code, mask;
    DriveFaultReaction reaction;
    const char* text;
  };
  using R = DriveFaultReaction;
  static constexpr Entry kTable[] = {
      {0x2310, 0xFFFF, R::kDegraded, "over-current"},
      {0x2000, 0xF000, R::kDegraded, "current"},
      {0x4310, 0xFFFF, R::kDegraded, "over-temperature"},
      {0x4000, 0xF000, R::kDegraded, "temperature"},
      {0x8611, 0xFFFF, R::kFault, "following error"},
      {0x8600, 0xFF00, R::kFault, "position controller"},
      {0x7121, 0xFFFF, R::kFault, "motor blocked"},
      {0x7300, 0xFF00, R::kFault, "sensor"},
      {0x3000, 0xF000, R::kFault, "voltage"},
  };
  constexpr std::uint32_t kSourceDrive = 1;  // FaultSource::kDrive of drive_network.hpp
  if ((fault_code >> 16) != kSourceDrive) return {};
  const auto code = static_cast<std::uint16_t>(fault_code & 0xFFFFU);
  for (const Entry& e : kTable) {
    if ((code & e.mask) == e.code) return {e.reaction, e.text};
  }
  return {};
}

const char* SupervisorCore::peerName(Peer p) {
  switch (p) {
    case Peer::kGateway:
      return "gateway";
    case Peer::kEstimator:
      return "estimator";
    case Peer::kController:
      return "controller";
  }
  return "?";
}

SupervisorCore::SupervisorCore(const model::Mechanism& m, const SupervisorConfig& cfg,
                               const ctl::TrajectoryLimits& limits)
    : m_(m), cfg_(cfg), limits_(limits), full_(kin::Geometry::fromMechanism(m)), active_(full_) {
  limits_.min_singular_value = std::max(limits_.min_singular_value, cfg_.sigma_hold);
  notes_.reserve(16);
  setActive(m_.actuated);
}

void SupervisorCore::setActive(const std::vector<int>& joints) {
  active_joints_ = joints;
  active_ = full_.withActuated(joints);
}

void SupervisorCore::setMode(Mode mode, const std::string& why) {
  if (mode == mode_ && why == reason_) return;
  notes_.push_back({SupervisorNote::Kind::kModeChange, mode_, mode, why});
  mode_ = mode;
  reason_ = why.substr(0, 255);
  if (mode == Mode::kHold || mode == Mode::kEstop || mode == Mode::kFault) {
    accepted_ = 0;
    running_ = false;
  }
  changed_ = true;
}

// The operating mode with all else well: DEGRADED with a drive lost, else READY/RUNNING.
Mode SupervisorCore::normalMode() const {
  if (!faulted_.empty()) return Mode::kDegraded;
  return running_ ? Mode::kRunning : Mode::kReady;
}

void SupervisorCore::updateFaults(const std::set<int>& now_faulted, const std::string& why) {
  if (now_faulted == faulted_) return;
  faulted_ = now_faulted;
  std::vector<int> remaining;
  for (int j : m_.actuated) {
    if (!faulted_.contains(j)) remaining.push_back(j);
  }
  if (remaining.size() < 2) {
    setMode(Mode::kEstop, why + ": fewer than 2 drives left");
    return;
  }
  setActive(remaining);
  // A trajectory accepted for the old actuation is not valid for the new one.
  accepted_ = 0;
  running_ = false;
  if (!stopped() && mode_ != Mode::kInit && mode_ != Mode::kHold) {
    setMode(normalMode(), faulted_.empty() ? "all drives available"
                                           : why + ": degraded mode on the remaining drives");
  }
  changed_ = true;
}

void SupervisorCore::refreshFaults(const std::string& why) {
  std::set<int> f = operator_faulted_;
  f.insert(drive_faulted_.begin(), drive_faulted_.end());
  updateFaults(f, why);
}

const char* SupervisorCore::missingPeer(const PeerLiveness& alive) const {
  for (std::size_t p = 0; p < kNumPeers; ++p) {
    if (!alive[p]) return peerName(static_cast<Peer>(p));
  }
  return nullptr;
}

SupervisorStatus SupervisorCore::onOperator(OperatorAction action, int joint,
                                            const PeerLiveness& alive) {
  if (static_cast<std::uint32_t>(action) > kLastOperatorAction) return SupervisorStatus::kRejected;
  std::set<int> f = operator_faulted_;
  switch (action) {
    case OperatorAction::kEstop:
      setMode(Mode::kEstop, "operator emergency stop");
      break;
    case OperatorAction::kHold:
      if (!stopped()) setMode(Mode::kHold, "operator hold");
      break;
    case OperatorAction::kEnable:
      // Enabling the drives is the gateway's business; it changes no supervisor mode
      // (leaving ESTOP, FAULT or HOLD takes a reset).
      changed_ = true;
      break;
    case OperatorAction::kReset:
      if (const char* missing = missingPeer(alive)) {
        // Not a fault: the peer may still be starting. The mode stays until it is up.
        if (mode_ != Mode::kInit) {
          setMode(mode_, std::string("reset refused: ") + missing + " not running");
        }
      } else if (ready_inputs_) {
        running_ = false;
        for (PeerWatch& p : peers_) p.seen = true;
        setMode(normalMode(), "operator reset");
      }
      break;
    case OperatorAction::kMarkFaulted:
      f.insert(joint);
      break;
    case OperatorAction::kClearFaulted:
      f.erase(joint);
      break;
    default:
      break;
  }
  if (action == OperatorAction::kMarkFaulted || action == OperatorAction::kClearFaulted) {
    if (std::find(m_.actuated.begin(), m_.actuated.end(), joint) == m_.actuated.end()) {
      return SupervisorStatus::kRejected;
    }
    operator_faulted_ = f;
    refreshFaults("operator marked " + model::jointName(joint, m_.numChains()) +
                  (action == OperatorAction::kMarkFaulted ? " faulted" : " healthy"));
  }
  return SupervisorStatus::kOk;
}

SupervisorStatus SupervisorCore::onDriveFaults(std::span<const int> faulted_joints,
                                               std::span<const std::uint32_t> fault_codes) {
  if (!fault_codes.empty() && fault_codes.size() != faulted_joints.size()) {
    return SupervisorStatus::kRejected;
  }
  for (int j : faulted_joints) {
    if (j < 0 || j >= kin::kMaxJoints) return SupervisorStatus::kRejected;
  }
  // The same set as before? (compared without building one: the cycle does not allocate)
  bool same = true;
  for (int j : faulted_joints) same = same && drive_faulted_.contains(j);
  for (int j : drive_faulted_) {
    same =
        same && std::find(faulted_joints.begin(), faulted_joints.end(), j) != faulted_joints.end();
  }
  if (!same) {
    drive_faulted_ = std::set<int>(faulted_joints.begin(), faulted_joints.end());
    refreshFaults(drive_faulted_.empty() ? "drive fault cleared" : "drive fault reported");
  }
  // The drive fault table: a FAULT-class code not reported before stops the stack (unless it
  // is stopped already: ESTOP for fewer than two drives stays ESTOP).
  std::array<std::uint32_t, kin::kMaxJoints> now{};
  int first_new = -1;
  for (std::size_t i = 0; i < faulted_joints.size(); ++i) {
    const std::uint32_t code = fault_codes.empty() ? 0U : fault_codes[i];
    if (driveFaultReaction(code).reaction != DriveFaultReaction::kFault) continue;
    const auto j = static_cast<std::size_t>(faulted_joints[i]);
    now[j] = code;
    if (fault_class_code_[j] != code && first_new < 0) first_new = faulted_joints[i];
  }
  fault_class_code_ = now;
  if (first_new >= 0 && !stopped()) {
    const std::uint32_t code = now[static_cast<std::size_t>(first_new)];
    char hex[8];
    std::snprintf(hex, sizeof hex, "%04X", static_cast<unsigned>(code & 0xFFFFU));
    setMode(Mode::kFault, model::jointName(first_new, m_.numChains()) + ": drive fault " + hex +
                              "h " + driveFaultReaction(code).text + " (drive fault table: FAULT)");
  }
  return SupervisorStatus::kOk;
}

// A lost peer stops the stack. Every lost peer is named: a killed estimator also silences
// the controller (no ee_state, no command), and whichever the watch notices first, the
// reason ends up with both. After a reset, a peer still gone stops the stack again.
void SupervisorCore::watchPeers(const PeerLiveness& alive) {
  const bool was_stopped = stopped();
  std::string lost;  // empty (no allocation) unless a peer is lost
  for (std::size_t p = 0; p < kNumPeers; ++p) {
    PeerWatch& w = peers_[p];
    if (alive[p]) {
      w.seen = true;
      w.reported = false;
      continue;
    }
    if (!w.seen || (was_stopped && w.reported)) continue;
    w.reported = true;
    lost += (lost.empty() ? "" : "; ") + std::string(peerName(static_cast<Peer>(p))) +
            " lost (liveliness)";
  }
  if (lost.empty()) return;
  if (!was_stopped) {
    setMode(Mode::kEstop, lost);
  } else {
    setMode(mode_, reason_ + "; " + lost);
  }
}

SupervisorStatus SupervisorCore::onEstimate(const EstimateSample& e, const PeerLiveness& alive) {
  const int n = full_.numJoints();
  if (!e.valid || static_cast<int>(e.theta.size()) != n || !std::isfinite(e.X.x()) ||
      !std::isfinite(e.X.y())) {
    return SupervisorStatus::kRejected;
  }
  X_now_ = e.X;
  now_ns_ = e.time_ns;
  const kin::JointVector& q = e.theta;
  double chain_margin = 1.0;
  for (int c = 0; c < full_.num_chains; ++c) {
    chain_margin = std::min(chain_margin, std::fabs(std::sin(q(full_.phi(c)) - q(full_.theta(c)))));
  }
  kin::VelocityMap J;
  sigma_ = 0.0;
  cond_ = std::numeric_limits<double>::infinity();
  if (kin::velocityMap(active_, q, J) == kin::Status::kOk) {
    kin::ActuationJacobianT GT;
    kin::actuationJacobianT(active_, J, GT);
    const sing::SingularValues2 sv = sing::singularValues(GT);
    sigma_ = sv.min;
    cond_ = sv.condition();
  }
  ready_inputs_ = true;
  if (mode_ == Mode::kInit) {
    // READY once every peer's writers are alive (liveliness), not just on the first sample.
    if (const char* missing = missingPeer(alive)) {
      setMode(Mode::kInit, std::string("waiting for the ") + missing);
    } else {
      setMode(normalMode(), "gateway, estimator and controller up");
    }
  }
  if (stopped()) return SupervisorStatus::kOk;
  if (e.residual > cfg_.residual_limit) {
    std::ostringstream why;
    why << "encoder-consistency residual " << e.residual << " rad above " << cfg_.residual_limit;
    setMode(Mode::kEstop, why.str());
  } else if (chain_margin < cfg_.chain_margin && mode_ != Mode::kHold) {
    std::ostringstream why;
    why << "workspace limit: a chain is nearly stretched or folded (|sin| = " << chain_margin
        << ")";
    setMode(Mode::kHold, why.str());
  } else if (sigma_ < cfg_.sigma_hold && mode_ != Mode::kHold) {
    std::ostringstream why;
    why << "sigma_min(G^T) = " << sigma_ << " rad/m below the hold threshold " << cfg_.sigma_hold;
    setMode(Mode::kHold, why.str());
  }
  if (running_ && now_ns_ > plan_end_ns_) {
    running_ = false;
    if (mode_ == Mode::kRunning) setMode(normalMode(), "trajectory finished");
  }
  return SupervisorStatus::kOk;
}

SupervisorStatus SupervisorCore::onTrajectory(const TrajectoryRequest& request) {
  if (request.id == 0 || seen_ids_.contains(request.id)) return SupervisorStatus::kOk;
  seen_ids_.insert(request.id);
  std::string why;
  if (stopped() || mode_ == Mode::kHold || mode_ == Mode::kInit) {
    why = std::string("mode is ") + modeName(mode_);
  } else {
    try {
      const TrajectoryPlan plan = makePlan(request, X_now_);
      for (const auto* part : {&plan.approach, &plan.motion}) {
        if (!*part || !why.empty()) continue;
        const ctl::TrajectoryCheck check = ctl::checkTrajectory(active_, **part, limits_);
        if (!check.ok) why = check.reason;
      }
      if (why.empty()) {
        accepted_ = request.id;
        running_ = true;
        plan_end_ns_ = now_ns_ + static_cast<long long>(std::min(plan.duration(), 1e9) * 1e9);
        std::ostringstream ok;
        ok << "trajectory " << request.id << " accepted for "
           << (faulted_.empty() ? "all drives" : "the remaining drives");
        setMode(normalMode(), ok.str());
      }
    } catch (const std::exception& e) {
      why = e.what();
    }
  }
  if (!why.empty()) {
    rejected_ = request.id;
    std::ostringstream r;
    r << "trajectory " << request.id << " rejected: " << why;
    reason_ = r.str().substr(0, 255);
    notes_.push_back({SupervisorNote::Kind::kTrajectoryRejected, mode_, mode_, r.str()});
  }
  changed_ = true;
  return SupervisorStatus::kOk;
}

}  // namespace pkm::svc
