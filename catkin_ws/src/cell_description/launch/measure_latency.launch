<launch>
  <!-- Measures the end-to-end latency of the depth pipeline in the one manager: from a depth
       frame's arrival to the first fused distance that uses it (both inner cameras at 30 Hz,
       joint states at 200 Hz, in real time). The frames come from the simulator in the same
       process (default), or, with bag:=, from a recording played by rosbag in place of the
       cameras, so that the simulator's rendering does not share the CPU: by default
       cell_sim/FramePlayer in the manager (player:=inprocess), or rosbag play (player:=rosbag).
       Prints the figures at the end:
         ./cell env roslaunch cell_description measure_latency.launch [bag:=/abs/run.bag] [player:=rosbag] -->
  <arg name="scenario" default="$(find cell_description)/config/scenarios/fig16_approach.yaml" doc="scenario to run (without bag)"/>
  <arg name="bag" default="" doc="play this bag (recorded with cell.launch record:=) instead of running the simulator"/>
  <arg name="depth_config" default="$(find cell_description)/config/depth_safety.yaml" doc="parameters of the depth pipeline"/>
  <arg name="camera_pipeline" default="$(optenv CELL_CAMERA_PIPELINE combined)" doc="(default: $CELL_CAMERA_PIPELINE, else combined) split: RobotRender, RobotFilter and Distance per camera as three nodelets; combined: one depth_safety/CameraPipeline nodelet per camera (the same topics)"/>
  <arg name="output_file" default="" doc="also write the figures to this YAML file"/>
  <arg name="player" default="inprocess" doc="with bag: inprocess (cell_sim/FramePlayer in the manager, no copy) or rosbag (rosbag play)"/>
  <arg name="status" default="false" doc="the one-line status (scripts/cell_status.py); off by default: a display is not part of the pipeline measured, and it takes every fused distance, safety state and robot status over TCP"/>
  <arg name="frame_delay_s" default="0.0" doc="(player:=inprocess) the frames come this long after their stamps (s); 0: each frame with the joint states of its instant; 0.025: as late as kinect2_bridge stamps them in the drivers' layout (camera_stamp_offset_s)"/>
  <include if="$(eval bag == '')" file="$(find cell_description)/launch/cell.launch">
    <arg name="camera_pipeline" value="$(arg camera_pipeline)"/>
    <arg name="scenario" value="$(arg scenario)"/>
    <arg name="depth_config" value="$(arg depth_config)"/>
    <arg name="status" value="$(arg status)"/>
  </include>
  <include unless="$(eval bag == '')" file="$(find cell_description)/launch/replay.launch">
    <arg name="camera_pipeline" value="$(arg camera_pipeline)"/>
    <arg name="bag" value="$(arg bag)"/>
    <arg name="player" value="$(arg player)"/>
    <arg name="frame_delay_s" value="$(arg frame_delay_s)"/>
    <arg name="status" value="$(arg status)"/>
      <arg name="depth_config" value="$(arg depth_config)"/>
  </include>
  <node pkg="nodelet" type="nodelet" name="latency_probe" args="load depth_safety/LatencyProbe cell_manager" output="screen">
    <param name="output_file" value="$(arg output_file)"/>
    <remap from="/clock" to="/clock_unused_by_nodelet_loaders"/>  <!-- as in launch/include/*.launch -->
  </node>
</launch>
