<launch>
  <!-- Robot filtering for one camera in a given manager: RobotRender (the virtual robot depth
       for each frame) and RobotFilter (eq. 5 and the camera's health).
       Topics: <camera>/robot_depth/image, <camera>/filtered_depth/image, <camera>/health. -->
  <arg name="camera" default="kinect_inner_left" doc="camera name"/>
  <arg name="manager" default="cell_manager" doc="nodelet manager to load into"/>
  <arg name="padding_offset_m" default="0.02" doc="robot meshes grown along their normals (m)"/>
  <arg name="margin_m" default="0.03" doc="how far in front of the virtual robot a pixel must be to count as an obstacle (m)"/>
  <arg name="max_depth_m" default="4.5" doc="what robot pixels are set to (m)"/>
  <arg name="min_rate_hz" default="20.0" doc="F_th"/>
  <arg name="max_invalid_fraction" default="0.3" doc="n_th / pixels"/>

  <node pkg="nodelet" type="nodelet" name="$(arg camera)_robot_render"
        args="load depth_safety/RobotRender $(arg manager)" output="screen" required="true">
    <param name="camera" value="$(arg camera)"/>
    <param name="padding_offset_m" value="$(arg padding_offset_m)"/>
  </node>
  <node pkg="nodelet" type="nodelet" name="$(arg camera)_robot_filter"
        args="load depth_safety/RobotFilter $(arg manager)" output="screen" required="true">
    <param name="camera" value="$(arg camera)"/>
    <param name="margin_m" value="$(arg margin_m)"/>
    <param name="max_depth_m" value="$(arg max_depth_m)"/>
    <param name="min_rate_hz" value="$(arg min_rate_hz)"/>
    <param name="max_invalid_fraction" value="$(arg max_invalid_fraction)"/>
  </node>
</launch>
