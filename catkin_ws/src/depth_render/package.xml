<?xml version="1.0"?>
<package format="2">
  <name>depth_render</name>
  <version>0.1.0</version>
  <description>
    ROS-free depth renderer core for the cell simulator and the robot filter: metric depth images
    and per-pixel object labels of triangle meshes for a pinhole camera, rendered offscreen with
    OSMesa (llvmpipe) on a thread the renderer owns.
  </description>
  <maintainer email="cell-stack@example.com">Cell stack developers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>
  <depend>cell_model</depend>
  <depend>eigen</depend>
  <!-- OpenCV (libopencv-dev) and OSMesa (libosmesa6-dev) come from scripts/install_deps.sh:
       their Debian names are not keys that this workspace's dependency tools resolve. -->
  <test_depend>rosunit</test_depend>
</package>
