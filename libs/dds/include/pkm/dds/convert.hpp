#pragma once
// The one place besides the nodes that knows the IDL types: each topic's sample to the plain
// type its consumer takes (libs/stack: the cores, the gateway's guard and gate), and each
// plain output back to its sample. Views point into the sample they were made from.
// Everything here is real-time safe: no allocation once a sample's sequences have reached
// their size (sizeFor at configure time, or the bound of a sample taken before), no
// exceptions. A value out of an enum's range is carried as it is, for the receiver to refuse.

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include <pkm_msgs.h>

#include "controller_core.hpp"
#include "estimator_core.hpp"
#include "pkm/kinematics/types.hpp"
#include "stack_samples.hpp"
#include "supervisor_core.hpp"
#include "trajectory_request.hpp"

namespace pkm::dds {

// --- samples in ---

svc::Stamp toStamp(const msg::CycleStamp& s);

/// joint_state as the estimator takes it.
svc::JointSample jointSample(const msg::JointState& js);
/// The joints whose drive_state is FAULT, in order, into `joints` (cleared first; reserve
/// kMaxJoints for no allocation).
void faultedJoints(const msg::JointState& js, std::vector<int>& joints);
/// drive_status's fault codes by ambient joint (0 for joints it does not name).
void faultCodesByJoint(const msg::DriveStatus& ds,
                       std::array<std::uint32_t, kin::kMaxJoints>& codes);
/// drive_command as the gateway's guard checks it.
svc::DriveCommandView driveCommand(const msg::DriveCommand& cmd);
/// operator_command.
svc::OperatorCommandSample operatorCommand(const msg::OperatorCommand& op);
/// supervisor_state as the controller (and the gateway, its mode) take it.
svc::SupervisorSample supervisorSample(const msg::SupervisorState& s);
/// ee_state as the controller takes it.
svc::ControllerEstimate controllerEstimate(const msg::EndEffectorState& ee);
/// ee_state as the supervisor takes it (theta only when valid and within kMaxJoints).
svc::EstimateSample estimateSample(const msg::EndEffectorState& ee);
/// trajectory (a request, checked by makePlan).
svc::TrajectoryRequest trajectoryRequest(const msg::Trajectory& t);

// --- samples out ---

/// Sizes joint_state (and drive_status) for these drives and names their joints: configure
/// time, so that toMsg allocates nothing.
void sizeFor(std::span<const int> joints, msg::JointState& js);
void sizeFor(std::span<const int> joints, msg::DriveStatus& ds);
/// Sizes drive_command for these drives (torques zero).
void sizeFor(std::span<const int> joints, msg::DriveCommand& cmd);
/// Sizes ee_state for n ambient joints.
void sizeFor(int num_joints, msg::EndEffectorState& ee);

msg::DriveState toMsg(svc::DriveState s);
msg::Mode toMsg(svc::Mode m);
/// joint_state of one cycle (sizeFor first; the spans have one entry per drive).
void toMsg(const svc::JointStateOut& in, msg::JointState& js);
/// drive_status (sizeFor first).
void toMsg(const svc::DriveStatusOut& in, msg::DriveStatus& ds);
/// The estimator's ee_state for one accepted joint_state (sizeFor first).
void toMsg(const svc::Stamp& stamp, const svc::Estimate& e, std::uint64_t rejected_inputs,
           msg::EndEffectorState& ee);
/// The controller's drive_command: tau per drive (sizeFor first).
void toMsg(const svc::Stamp& stamp, const kin::ActuatorVector& tau, msg::DriveCommand& cmd);
void toMsg(const svc::ControllerStatusOut& in, msg::ControllerStatus& status);
void toMsg(const svc::SupervisorStateOut& in, msg::SupervisorState& state);
void toMsg(const svc::SingularityOut& in, msg::SingularityStatus& s);

}  // namespace pkm::dds
