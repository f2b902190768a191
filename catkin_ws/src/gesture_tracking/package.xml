<?xml version="1.0"?>
<package format="2">
  <name>gesture_tracking</name>
  <version>0.1.0</version>
  <description>
    Contactless commands (paper section 7.1) from the outer depth cameras alone: people in front
    of the doors (background model, floor and door planes removed with the camera's pose), their
    skeletons and hand states, and the gesture state machine that turns held poses into commands
    for the safety manager.
  </description>
  <maintainer email="cell-stack@example.com">Cell stack developers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>
  <depend>cell_model</depend>
  <depend>cell_msgs</depend>
  <depend>cv_bridge</depend>
  <depend>human_model</depend>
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
