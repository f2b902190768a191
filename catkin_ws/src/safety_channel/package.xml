<?xml version="1.0"?>
<package format="2">
  <name>safety_channel</name>
  <version>0.1.0</version>
  <description>
    The black channel for the cell's safety decisions (IEC 61784-3, the way PROFIsafe carries
    safety data over a network it does not trust): telegrams with a consecutive number, the
    sender's identity, a timestamp and an HMAC-SHA256 check value with the cell's key, bound to
    the receiver's challenge. A ROS-free core (libsodium) under thin ROS publisher and subscriber
    templates.
  </description>
  <maintainer email="cell-stack@example.com">Cell stack developers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>
  <depend>cell_model</depend>
  <depend>cell_msgs</depend>
  <depend>yaml-cpp</depend>
  <depend>image_geometry</depend>
  <depend>roscpp</depend>
  <depend>sensor_msgs</depend>
  <depend>tf2_msgs</depend>
  <depend>tf2_ros</depend>
  <build_depend>libsodium-dev</build_depend>
  <exec_depend>libsodium23</exec_depend>
  <test_depend>rosunit</test_depend>
  <test_depend>rostest</test_depend>
</package>
