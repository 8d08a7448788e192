#pragma once
// "Is the stack up?": every service's writers are matched by our readers, its readers of
// the command topics are matched by our writers, and the supervisor has published a state.
//   gateway:    writes joint_state, drive_status;        reads operator_command
//   estimator:  writes ee_state
//   controller: writes drive_command, controller_status; reads trajectory
//   supervisor: writes supervisor_state (a sample has arrived), singularity;
//               reads operator_command, trajectory
// Matching is by topic, not by participant name, so the counts of readers on
// operator_command / trajectory are what tells the services apart. A DDS Security identity
// that may not publish those topics (the read-only monitor) cannot see those readers and
// checks the services' writers only.

#include <atomic>
#include <chrono>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "pkm/dds/endpoint.hpp"

namespace pkm::stack_client {

/// "; no answer from discovery server 0 at IP:PORT (...)" for every Discovery Server of the
/// participant that has not answered, to append to a "stack not up" message; "" otherwise.
std::string unansweredServers(const dds::Participant& participant);

/// The four services of the stack, as `pkm launch` names them.
const std::vector<std::string>& stackServices();

class StackReadiness {
 public:
  /// services: which of stackServices() must be up.
  StackReadiness(dds::Participant& participant, const std::set<std::string>& services);
  ~StackReadiness();
  StackReadiness(const StackReadiness&) = delete;
  StackReadiness& operator=(const StackReadiness&) = delete;

  /// What is still missing, e.g. "ee_state writer (estimator)"; empty when up.
  std::vector<std::string> missing();
  /// Polls until up, the timeout passes or *stop is set; true when up.
  bool waitReady(std::chrono::milliseconds timeout, const std::atomic<bool>* stop = nullptr);
  /// The newest SupervisorState seen.
  const std::optional<msg::SupervisorState>& supervisorState() const { return state_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::optional<msg::SupervisorState> state_;
};

}  // namespace pkm::stack_client
