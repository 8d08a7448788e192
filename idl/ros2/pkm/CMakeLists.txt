# The ROS 2 interface package of pkm (an ament package for a ROS 2 workspace, not part of
# pkm's own build): `ln -s .../idl/ros2/pkm ~/ws/src/pkm && colcon build --packages-select pkm`.
# The package is named pkm so that its types are pkm/msg/X, on the wire pkm::msg::dds_::X_:
# the names pkm --ros2-names registers. tests/interop checks the wire format against the stack.
cmake_minimum_required(VERSION 3.8)
project(pkm)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)

rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/CycleStamp.msg"
  "msg/JointState.msg"
  "msg/EndEffectorState.msg"
  "msg/DriveCommand.msg"
  "msg/DriveStatus.msg"
  "msg/Trajectory.msg"
  "msg/SupervisorState.msg"
  "msg/SingularityStatus.msg"
  "msg/OperatorCommand.msg"
  "msg/ControllerStatus.msg"
)

ament_export_dependencies(rosidl_default_runtime)
ament_package()
