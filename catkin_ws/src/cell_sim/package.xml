<?xml version="1.0"?>
<package format="2">
  <name>cell_sim</name>
  <version>0.1.0</version>
  <description>
    The cell simulator. For now: a timed joint-space path core and the DemoMotion nodelet that
    drives the cell description through a looping demo path.
  </description>
  <maintainer email="cell-stack@example.com">Cell stack developers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>
  <depend>cell_model</depend>
  <depend>cell_msgs</depend>
  <depend>cell_process</depend>
  <depend>depth_render</depend>
  <depend>human_model</depend>
  <depend>bullet</depend>
  <depend>opencv</depend>
  <depend>roscpp</depend>
  <depend>safety_channel</depend>
  <depend>nodelet</depend>
  <depend>pluginlib</depend>
  <depend>rosbag_storage</depend>
  <depend>rosgraph_msgs</depend>
  <depend>sensor_msgs</depend>
  <depend>std_msgs</depend>
  <depend>std_srvs</depend>
  <depend>geometry_msgs</depend>
  <depend>tf2_ros</depend>
  <depend>topic_tools</depend>
  <depend>visualization_msgs</depend>
  <depend>yaml-cpp</depend>
  <test_depend>rosunit</test_depend>

  <export>
    <nodelet plugin="${prefix}/nodelet_plugins.xml"/>
  </export>
</package>
