<launch>
  <!-- DistanceFusion in a given manager: the minimum over the inner cameras' distances, eq. 10,
       ISO/TS 15066 S_p and the discontinuity check. Parameters: config/depth_safety.yaml.
       Topics: depth_safety/distance (cell_msgs/FusedDistance), depth_safety/markers. -->
  <arg name="manager" default="cell_manager" doc="nodelet manager to load into"/>
  <arg name="config" default="$(find cell_description)/config/depth_safety.yaml" doc="pipeline parameters"/>
  <node pkg="nodelet" type="nodelet" name="distance_fusion" args="load depth_safety/DistanceFusion $(arg manager)"
        output="screen" required="true">
    <rosparam command="load" file="$(arg config)"/>
  </node>
</launch>
