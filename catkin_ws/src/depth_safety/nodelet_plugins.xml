<library path="lib/libdepth_safety_nodelets">
  <class name="depth_safety/RobotRender" type="depth_safety::RobotRender" base_class_type="nodelet::Nodelet">
    <description>The virtual depth image of the robot for one camera, paired with each real frame.</description>
  </class>
  <class name="depth_safety/RobotFilter" type="depth_safety::RobotFilter" base_class_type="nodelet::Nodelet">
    <description>Robot filtering (eq. 5) and camera health (section 6.3) for one camera.</description>
  </class>
  <class name="depth_safety/Distance" type="depth_safety::Distance" base_class_type="nodelet::Nodelet">
    <description>Robot-obstacle distance in depth space (eqs. 6-9) for one camera, per frame and per joint state.</description>
  </class>
  <class name="depth_safety/CameraPipeline" type="depth_safety::CameraPipelineNodelet" base_class_type="nodelet::Nodelet">
    <description>RobotRender, RobotFilter and Distance of one camera in one nodelet: a frame goes from the render to the distance in one callback (the same topics, parameters and checks).</description>
  </class>
  <class name="depth_safety/DistanceFusion" type="depth_safety::DistanceFusionNodelet" base_class_type="nodelet::Nodelet">
    <description>Minimum distance over the working cameras, eq. 10 scaling, ISO/TS 15066 S_p, discontinuity check, markers.</description>
  </class>
  <class name="depth_safety/DepthInput" type="depth_safety::DepthInput" base_class_type="nodelet::Nodelet">
    <description>A stock depth driver's layout (kinect2_bridge: sd/image_depth_rect, a stamp offset, the raw lens' D) as the pipeline's input; refuses a distorted image.</description>
  </class>
  <class name="depth_safety/LatencyProbe" type="depth_safety::LatencyProbe" base_class_type="nodelet::Nodelet">
    <description>Measuring tool: time from a depth frame's arrival to the first fused distance using it.</description>
  </class>
</library>
