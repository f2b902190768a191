<library path="lib/libdepth_safety_nodelets">
  <class name="depth_safety/RobotRender" type="depth_safety::RobotRender" base_class_type="nodelet::Nodelet">
    <description>The virtual depth image of the robot for one camera, paired with each real frame.</description>
  </class>
  <class name="depth_safety/RobotFilter" type="depth_safety::RobotFilter" base_class_type="nodelet::Nodelet">
    <description>Robot filtering (eq. 5) and camera health (section 6.3) for one camera.</description>
  </class>
</library>
