<launch>
  <!-- Measures the end-to-end latency of the depth pipeline in the one manager: from a depth
       frame's arrival to the first fused distance that uses it (both inner cameras at 30 Hz,
       joint states at 200 Hz, the simulator paced to the wall clock). Prints the figures when the
       scenario ends: ./cell env roslaunch cell_description measure_latency.launch -->
  <arg name="scenario" default="$(find cell_description)/config/scenarios/fig16_approach.yaml" doc="scenario to run"/>
  <arg name="output_file" default="" doc="also write the figures to this YAML file"/>
  <include file="$(find cell_description)/launch/cell.launch">
    <arg name="scenario" value="$(arg scenario)"/>
  </include>
  <node pkg="nodelet" type="nodelet" name="latency_probe" args="load depth_safety/LatencyProbe cell_manager" output="screen">
    <param name="output_file" value="$(arg output_file)"/>
  </node>
</launch>
