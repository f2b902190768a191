<?xml version="1.0"?>
<package format="2">
  <name>safety_manager</name>
  <version>0.1.0</version>
  <description>
    The cell's safety manager (paper sections 2, 3.1, 4, 6.3: the Safety PLC and SafeMove logic):
    speed and separation monitoring with hysteresis and dwell, the fall-back on the laser
    scanners when a camera fails, doors, tools and working phases, gesture commands, watchdogs.
    A ROS-free core state machine under a thin nodelet.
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
  <depend>safety_channel</depend>
  <depend>sensor_msgs</depend>
  <depend>std_msgs</depend>
  <test_depend>rosunit</test_depend>

  <export>
    <nodelet plugin="${prefix}/nodelet_plugins.xml"/>
  </export>
</package>
