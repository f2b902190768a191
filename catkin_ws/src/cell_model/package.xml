<?xml version="1.0"?>
<package format="2">
  <name>cell_model</name>
  <version>0.1.0</version>
  <description>
    ROS-free core that reads a cell or robot description: URDF parsing (urdfdom), mesh loading
    (assimp: STL, OBJ, DAE) with package:// and file:// resolution, URDF primitives as meshes,
    and forward kinematics of every link (orocos-kdl through kdl_parser); and the concepts every
    pipeline shares, at the bottom of the layers: the robot's parts, the input checks, the sensor
    health monitor, the REP 118 depth traits and the contactless commands.
  </description>
  <maintainer email="cell-stack@example.com">Cell stack developers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>
  <depend>kdl_parser</depend>
  <depend>orocos_kdl</depend>
  <depend>urdfdom</depend>
  <depend>eigen</depend>
  <depend>assimp</depend>
  <depend>yaml-cpp</depend>
  <build_depend>libsodium-dev</build_depend>
  <exec_depend>libsodium23</exec_depend>
  <test_depend>rosunit</test_depend>
  <test_depend>sensor_msgs</test_depend>
</package>
