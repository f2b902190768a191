<launch>
  <!-- The depth-space pipeline of one inner camera in a given manager: RobotRender (the virtual
       robot and background depth for each frame), RobotFilter (eq. 5 and the camera's health)
       and Distance (eqs. 6-9, per frame and per joint state). Parameters: config/depth_safety.yaml.
       Topics: <camera>/robot_depth/image, <camera>/robot_depth/labels,
       <camera>/background_depth/image, <camera>/background_depth/exact (for the calibration
       check's frames), <camera>/filtered_depth/image, <camera>/health, <camera>/calibration,
       <camera>/distance, <camera>/render_info (what the images were rendered from).
       camera_pipeline:=combined loads the three as one nodelet, depth_safety/CameraPipeline (the
       same topics, parameters and checks; a frame goes from the render to the distance in one
       callback instead of through three queues). -->
  <!-- The loaders of these nodelets only load them and wait: under /use_sim_time each would
       otherwise take /clock at the data's rate (200 Hz) and wake for nothing (README, "Distance in depth space",
       "Fewer wake-ups"). A nodelet loaded this way never uses /clock itself (the manager's time
       is the process's). -->
  <remap from="/clock" to="/clock_unused_by_nodelet_loaders"/>
  <arg name="camera" default="kinect_inner_left" doc="camera name"/>
  <arg name="manager" default="cell_manager" doc="nodelet manager to load into"/>
  <arg name="config" default="$(find cell_description)/config/depth_safety.yaml" doc="pipeline parameters"/>
  <arg name="distance" default="true" doc="also load the Distance nodelet"/>
  <arg name="camera_pipeline" default="$(optenv CELL_CAMERA_PIPELINE combined)" doc="(default: $CELL_CAMERA_PIPELINE, else combined) split: RobotRender, RobotFilter and Distance as three nodelets; combined: one depth_safety/CameraPipeline nodelet (with distance only)"/>
  <arg name="optical_frame" default="$(arg camera)_depth_optical_frame" doc="the frame the camera's images are stamped in (launch/hardware.launch: kinect2_bridge's $(arg camera)_ir_optical_frame)"/>

  <arg name="combined" value="$(eval camera_pipeline == 'combined' and distance)"/>
  <arg name="split" value="$(eval camera_pipeline == 'split' or not distance)"/>
  <!-- Any other value refuses to launch: "arg 'camera_pipeline_must_be_split_or_combined' is not defined". -->
  <arg if="$(eval camera_pipeline not in ('split', 'combined'))" name="bad" value="$(arg camera_pipeline_must_be_split_or_combined)"/>
  <node if="$(arg combined)" pkg="nodelet" type="nodelet" name="$(arg camera)_pipeline"
        args="load depth_safety/CameraPipeline $(arg manager)" output="screen" required="true">
    <rosparam command="load" file="$(arg config)"/>
    <param name="camera" value="$(arg camera)"/>
    <param name="optical_frame" value="$(arg optical_frame)"/>
  </node>
  <node if="$(arg split)" pkg="nodelet" type="nodelet" name="$(arg camera)_robot_render"
        args="load depth_safety/RobotRender $(arg manager)" output="screen" required="true">
    <rosparam command="load" file="$(arg config)"/>
    <param name="camera" value="$(arg camera)"/>
    <param name="optical_frame" value="$(arg optical_frame)"/>
  </node>
  <node if="$(arg split)" pkg="nodelet" type="nodelet" name="$(arg camera)_robot_filter"
        args="load depth_safety/RobotFilter $(arg manager)" output="screen" required="true">
    <rosparam command="load" file="$(arg config)"/>
    <param name="camera" value="$(arg camera)"/>
    <param name="optical_frame" value="$(arg optical_frame)"/>
  </node>
  <node if="$(eval split and distance)" pkg="nodelet" type="nodelet" name="$(arg camera)_distance"
        args="load depth_safety/Distance $(arg manager)" output="screen" required="true">
    <rosparam command="load" file="$(arg config)"/>
    <param name="camera" value="$(arg camera)"/>
    <param name="optical_frame" value="$(arg optical_frame)"/>
  </node>
</launch>
