<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>pkm</name>
  <version>0.1.0</version>
  <description>ROS 2 interfaces of the pkm control stack's DDS topics: one message per struct
    of idl/pkm_msgs.idl, with the same CDR, for a stack started with --ros2-names (topics
    /pkm/..., types pkm/msg/...).</description>
  <maintainer email="maintainers@users.noreply.pkm.example">pkm maintainers</maintainer>
  <license>Proprietary</license>

  <buildtool_depend>ament_cmake</buildtool_depend>
  <buildtool_depend>rosidl_default_generators</buildtool_depend>
  <exec_depend>rosidl_default_runtime</exec_depend>
  <member_of_group>rosidl_interface_packages</member_of_group>

  <export>
    <build_type>ament_cmake</build_type>
  </export>
</package>
