<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>tf2_msgs</name>
  <version>0.36.4</version>
  <description>
    tf2_msgs/msg/TFMessage, built from its standard definition (ros2/geometry2, Jazzy) for a
    venv of the ROS 2 PyPI wheels, which lack it. On a full ROS 2 install the system's
    tf2_msgs is used instead; this copy is never part of a user's workspace.
  </description>
  <maintainer email="auv-afhsmc@example.org">auv_afhsmc</maintainer>
  <license>BSD</license>
  <buildtool_depend>ament_cmake</buildtool_depend>
  <buildtool_depend>rosidl_default_generators</buildtool_depend>
  <depend>geometry_msgs</depend>
  <exec_depend>rosidl_default_runtime</exec_depend>
  <member_of_group>rosidl_interface_packages</member_of_group>
  <export>
    <build_type>ament_cmake</build_type>
  </export>
</package>
