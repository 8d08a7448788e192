#include "estimator_core.hpp"

#include <cmath>
#include <exception>

#include "pkm/kinematics/forward_kinematics.hpp"
#include "pkm/singularity/measures.hpp"

namespace pkm::svc {

EstimatorCore::EstimatorCore(const kin::Geometry& g, const ctl::EstimatorConfig& cfg)
    : geometry_(g), estimator_(g, cfg) {
  qa_.resize(geometry_.num_actuated);
  out_.state = &estimator_.state();
}

// A joint sample is used only if it is for this mechanism's drives, finite, and newer.
bool EstimatorCore::accept(const JointSample& js) noexcept {
  const int nu = geometry_.num_actuated;
  if (static_cast<int>(js.positions.size()) != nu || static_cast<int>(js.joints.size()) != nu) {
    return false;
  }
  for (int k = 0; k < nu; ++k) {
    const auto i = static_cast<std::size_t>(k);
    if (js.joints[i] != geometry_.actuated[i]) return false;
    const double p = js.positions[i];
    if (!std::isfinite(p)) return false;
    qa_(k) = p;
  }
  if (has_last_ && js.cycle <= last_cycle_) return false;  // repeated or old
  return true;
}

// The first sample only (configure-time path: the full FK allocates, once).
bool EstimatorCore::coldStart() noexcept {
  try {
    const kin::FkAllResult all = kin::solveForward(geometry_, qa_);
    for (const auto& s : all.solutions) {
      if (s.branch == geometry_.branch) return estimator_.reset(qa_, s.X) == ctl::Status::kOk;
    }
  } catch (const std::exception&) {
  }
  return false;
}

EstimatorStatus EstimatorCore::update(const JointSample& js) noexcept {
  if (!accept(js)) {
    ++rejected_;
    return EstimatorStatus::kRejected;
  }
  has_last_ = true;
  last_cycle_ = js.cycle;
  EstimatorStatus status = EstimatorStatus::kOk;
  if (!started_) {
    started_ = coldStart();
    if (!started_) status = EstimatorStatus::kColdStartFailed;
  } else if (estimator_.update(qa_) != ctl::Status::kOk) {
    status = EstimatorStatus::kUpdateFailed;
  }
  out_.valid = status == EstimatorStatus::kOk;
  if (out_.valid) {
    const sing::SingularValues2 sv = sing::singularValues(estimator_.state().GT);
    out_.sigma_min = sv.min;
    out_.condition = sv.condition();
  } else {
    out_.sigma_min = 0.0;
    out_.condition = 0.0;
  }
  return status;
}

}  // namespace pkm::svc
