<launch>
  <!-- One depth camera's driver layout as the pipeline's input (depth_safety/DepthInput, in a
       given manager): /<camera>/<image_topic> + /<camera>/<info_topic> in,
       /<camera>/depth/image_raw + /<camera>/depth/camera_info out, stamps moved back by
       stamp_offset_s; a distorted image on an input that must be rectified is refused. -->
  <!-- The loaders of these nodelets only load them and wait: under /use_sim_time each would
       otherwise take /clock at the data's rate (200 Hz) and wake for nothing (README, "Distance in depth space",
       "Fewer wake-ups"). A nodelet loaded this way never uses /clock itself (the manager's time
       is the process's). -->
  <remap from="/clock" to="/clock_unused_by_nodelet_loaders"/>
  <arg name="camera" default="kinect_inner_left" doc="camera name (the driver's base_name)"/>
  <arg name="manager" default="cell_manager" doc="nodelet manager to load into"/>
  <arg name="image_topic" default="sd/image_depth_rect" doc="the driver's depth image, under /{camera}/"/>
  <arg name="info_topic" default="sd/camera_info" doc="the driver's camera_info, under /{camera}/"/>
  <arg name="rectified" default="true" doc="the driver rectified image_topic"/>
  <arg name="stamp_offset_s" default="0.0" doc="how much later than the exposure the driver stamps (s)"/>
  <node pkg="nodelet" type="nodelet" name="$(arg camera)_depth_input" args="load depth_safety/DepthInput $(arg manager)"
        output="screen" required="true">
    <param name="camera" value="$(arg camera)"/>
    <param name="image_topic" value="/$(arg camera)/$(arg image_topic)"/>
    <param name="info_topic" value="/$(arg camera)/$(arg info_topic)"/>
    <param name="rectified" value="$(arg rectified)"/>
    <param name="stamp_offset_s" value="$(arg stamp_offset_s)"/>
  </node>
</launch>
