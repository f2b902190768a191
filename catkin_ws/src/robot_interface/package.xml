<?xml version="1.0"?>
<package format="2">
  <name>robot_interface</name>
  <version>0.1.0</version>
  <description>
    The robot interface of a real ABB cell: the safety manager's speed command (received as
    black-channel telegrams) as the controller's speed override through Robot Web Services 1.0,
    watching the safety PLC's safe I/O image. The stops are the safety PLC's and SafeMove's, not
    this override's. With a protocol-level fake of the controller's RWS for the tests.
  </description>
  <maintainer email="cell-stack@example.com">Cell stack developers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>
  <depend>cell_model</depend>
  <depend>cell_msgs</depend>
  <depend>diagnostic_updater</depend>
  <depend>nodelet</depend>
  <depend>pluginlib</depend>
  <depend>roscpp</depend>
  <depend>topic_tools</depend>
  <depend>safety_channel</depend>
  <build_depend>libcpp-httplib-dev</build_depend>
  <build_depend>libssl-dev</build_depend>
  <exec_depend>libcpp-httplib0.11</exec_depend>
  <exec_depend>libssl3</exec_depend>
  <test_depend>rosunit</test_depend>
  <export>
    <nodelet plugin="${prefix}/nodelet_plugins.xml"/>
  </export>
</package>
