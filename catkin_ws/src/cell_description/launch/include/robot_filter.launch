<launch>
  <!-- The depth-space pipeline of one inner camera in a given manager: RobotRender (the virtual
       robot and background depth for each frame), RobotFilter (eq. 5 and the camera's health)
       and Distance (eqs. 6-9, per frame and per joint state). Parameters: config/depth_safety.yaml.
       Topics: <camera>/robot_depth/image, <camera>/robot_depth/labels,
       <camera>/background_depth/image, <camera>/background_depth/exact (for the calibration
       check's frames), <camera>/filtered_depth/image, <camera>/health, <camera>/calibration,
       <camera>/distance. -->
  <arg name="camera" default="kinect_inner_left" doc="camera name"/>
  <arg name="manager" default="cell_manager" doc="nodelet manager to load into"/>
  <arg name="config" default="$(find cell_description)/config/depth_safety.yaml" doc="pipeline parameters"/>
  <arg name="distance" default="true" doc="also load the Distance nodelet"/>
  <arg name="optical_frame" default="$(arg camera)_depth_optical_frame" doc="the frame the camera's images are stamped in (launch/hardware.launch: kinect2_bridge's $(arg camera)_ir_optical_frame)"/>

  <node pkg="nodelet" type="nodelet" name="$(arg camera)_robot_render"
        args="load depth_safety/RobotRender $(arg manager)" output="screen" required="true">
    <rosparam command="load" file="$(arg config)"/>
    <param name="camera" value="$(arg camera)"/>
    <param name="optical_frame" value="$(arg optical_frame)"/>
  </node>
  <node pkg="nodelet" type="nodelet" name="$(arg camera)_robot_filter"
        args="load depth_safety/RobotFilter $(arg manager)" output="screen" required="true">
    <rosparam command="load" file="$(arg config)"/>
    <param name="camera" value="$(arg camera)"/>
    <param name="optical_frame" value="$(arg optical_frame)"/>
  </node>
  <node if="$(arg distance)" pkg="nodelet" type="nodelet" name="$(arg camera)_distance"
        args="load depth_safety/Distance $(arg manager)" output="screen" required="true">
    <rosparam command="load" file="$(arg config)"/>
    <param name="camera" value="$(arg camera)"/>
    <param name="optical_frame" value="$(arg optical_frame)"/>
  </node>
</launch>
