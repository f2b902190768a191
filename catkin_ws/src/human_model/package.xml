<?xml version="1.0"?>
<package format="2">
  <name>human_model</name>
  <version>0.1.0</version>
  <description>
    ROS-free articulated human for the cell simulator: body dimensions from DIN 33402 stature
    percentiles, triangle meshes and matching convex primitives of every body part, poses for
    standing, walking, sitting, reaching and raised hands, and the ground-truth skeleton.
  </description>
  <maintainer email="cell-stack@example.com">Cell stack developers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>
  <depend>cell_model</depend>
  <depend>eigen</depend>
  <test_depend>rosunit</test_depend>
</package>
