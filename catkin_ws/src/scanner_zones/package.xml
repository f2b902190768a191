<?xml version="1.0"?>
<package format="2">
  <name>scanner_zones</name>
  <version>0.1.0</version>
  <description>
    The laser scanners' channel (paper section 4.2): scans of both scanners in the cell frame, the
    reference contour of what belongs in the cell (the description cut at the scan plane, the
    robot, carriage and doors following the joint states), intrusion clusters at least the
    detection capability wide, legs paired into persons, zone banks chosen by the cell state, and
    the scanners' health.
  </description>
  <maintainer email="cell-stack@example.com">Cell stack developers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>
  <depend>boost</depend>
  <depend>cell_model</depend>
  <depend>cell_msgs</depend>
  <depend>diagnostic_updater</depend>
  <depend>geometry_msgs</depend>
  <depend>nodelet</depend>
  <depend>opencv</depend>
  <depend>pluginlib</depend>
  <depend>roscpp</depend>
  <depend>safety_channel</depend>
  <depend>sensor_msgs</depend>
  <depend>std_msgs</depend>
  <depend>tf2_eigen</depend>
  <depend>tf2_ros</depend>
  <depend>visualization_msgs</depend>
  <depend>yaml-cpp</depend>
  <test_depend>cell_sim</test_depend>
  <test_depend>rosunit</test_depend>

  <export>
    <nodelet plugin="${prefix}/nodelet_plugins.xml"/>
  </export>
</package>
