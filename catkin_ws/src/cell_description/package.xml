<?xml version="1.0"?>
<package format="2">
  <name>cell_description</name>
  <version>0.1.0</version>
  <description>
    The cell as users run it: the description (urdf/: ABB IRB 4600-60/2.05 on its track, tools,
    cabin, doors, sensors), sensor calibration (config/), launch files (launch/), rviz configs
    (rviz/) and the integration tests (test/). The repository's top-level folders of those names
    link here, so package://cell_description/... and $(find cell_description) are those folders.
  </description>
  <maintainer email="cell-stack@example.com">Cell stack developers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>
  <exec_depend>robot_state_publisher</exec_depend>
  <exec_depend>nodelet</exec_depend>
  <exec_depend>rviz</exec_depend>
  <exec_depend>cell_sim</exec_depend>
  <exec_depend>depth_image_proc</exec_depend>
  <exec_depend>depth_safety</exec_depend>
  <exec_depend>scanner_zones</exec_depend>
  <exec_depend>safety_manager</exec_depend>
  <exec_depend>gesture_tracking</exec_depend>
  <exec_depend>cell_process</exec_depend>
  <exec_depend>cell_hmi</exec_depend>
  <exec_depend>robot_interface</exec_depend>
  <exec_depend>rosbag</exec_depend>
  <exec_depend>rospy</exec_depend>
  <test_depend>cell_model</test_depend>
  <test_depend>rostest</test_depend>
  <test_depend>roslaunch</test_depend>
  <test_depend>roscpp</test_depend>
  <test_depend>tf2_ros</test_depend>
  <test_depend>tf2_msgs</test_depend>
  <test_depend>sensor_msgs</test_depend>
  <test_depend>message_filters</test_depend>
  <test_depend>cell_msgs</test_depend>
  <test_depend>safety_channel</test_depend>
  <test_depend>robot_interface</test_depend>
  <test_depend>diagnostic_msgs</test_depend>
  <test_depend>geometry_msgs</test_depend>
  <test_depend>visualization_msgs</test_depend>
  <test_depend>std_srvs</test_depend>
  <test_depend>rosgraph_msgs</test_depend>
  <test_depend>cell_sim</test_depend>
  <test_depend>yaml-cpp</test_depend>
  <test_depend>rostopic</test_depend>
  <test_depend>nodelet</test_depend>
</package>
