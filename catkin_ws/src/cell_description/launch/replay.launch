<launch>
  <!-- The depth pipeline on a bag recorded with cell.launch record:=<bag>, without the simulator,
       on the bag's clock: ./cell env roslaunch cell_description replay.launch bag:=/abs/run.bag
       The launch ends when the bag has been played. -->
  <arg name="bag" default="" doc="bag file to play (absolute path; required)"/>
  <arg name="rate" default="1.0" doc="playback rate (1: as recorded)"/>
  <arg name="start_delay_s" default="4.0" doc="wall seconds between advertising and playing, for the pipeline to start"/>
  <arg name="manager" default="cell_manager" doc="name of the nodelet manager"/>
  <arg name="depth_config" default="$(find cell_description)/config/depth_safety.yaml" doc="parameters of the depth pipeline"/>
  <arg name="distance" default="true" doc="distance per inner camera and their fusion"/>
  <arg name="scanners" default="true" doc="the laser scanners' zones, persons and health"/>
  <arg name="scanner_config" default="$(find cell_description)/config/scanner_zones.yaml" doc="zones and detection parameters"/>

  <param name="use_sim_time" value="true"/>
  <include file="$(find cell_description)/launch/description.launch"/>
  <include file="$(find cell_description)/launch/include/manager.launch">
    <arg name="manager" value="$(arg manager)"/>
  </include>
  <include file="$(find cell_description)/launch/include/depth_pipeline.launch">
    <arg name="manager" value="$(arg manager)"/>
    <arg name="config" value="$(arg depth_config)"/>
    <arg name="distance" value="$(arg distance)"/>
  </include>
  <include if="$(arg scanners)" file="$(find cell_description)/launch/include/scanner_zones.launch">
    <arg name="manager" value="$(arg manager)"/>
    <arg name="config" value="$(arg scanner_config)"/>
  </include>
  <node pkg="rosbag" type="play" name="play" output="screen" required="true"
        args="--clock --quiet -d $(arg start_delay_s) -r $(arg rate) $(arg bag)"/>
</launch>
