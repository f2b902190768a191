<launch>
  <!-- The safety pipeline (depth, scanners, safety manager) on a bag recorded with cell.launch
       record:=<bag>, without the simulator, on the bag's clock:
         ./cell env roslaunch cell_description replay.launch bag:=/abs/run.bag
       The launch ends when the bag has been played. -->
  <arg name="bag" default="" doc="bag file to play (absolute path; required)"/>
  <arg name="rate" default="1.0" doc="playback rate (1: as recorded)"/>
  <arg name="player" default="rosbag" doc="rosbag: rosbag play in a process of its own, by the bag's order; inprocess: cell_sim/FramePlayer in the manager, by the stamps' order, the frames passed without a copy (as a cell computer whose cameras cost nothing)"/>
  <arg name="order_window_s" default="0.3" doc="(player:=inprocess) how far a stamp may lie behind its place in the bag (s)"/>
  <arg name="frame_delay_s" default="0.0" doc="(player:=inprocess) the depth frames and camera infos come this long after their stamps (s), as a camera's frame reaches the computer after its exposure"/>
  <arg name="start_delay_s" default="4.0" doc="wall seconds between advertising and playing, for the pipeline to start"/>
  <arg name="manager" default="cell_manager" doc="name of the nodelet manager"/>
  <arg name="depth_config" default="$(find cell_description)/config/depth_safety.yaml" doc="parameters of the depth pipeline"/>
  <arg name="camera_pipeline" default="$(optenv CELL_CAMERA_PIPELINE combined)" doc="(default: $CELL_CAMERA_PIPELINE, else combined) split: RobotRender, RobotFilter and Distance per camera as three nodelets; combined: one depth_safety/CameraPipeline nodelet per camera (the same topics)"/>
  <arg name="distance" default="true" doc="distance per inner camera and their fusion"/>
  <arg name="scanners" default="true" doc="the laser scanners' zones, persons and health"/>
  <arg name="scanner_config" default="$(find cell_description)/config/scanner_zones.yaml" doc="zones and detection parameters"/>
  <arg name="safety" default="$(eval arg('distance') and arg('scanners'))" doc="the safety manager (needs distance and scanners)"/>
  <arg name="safety_config" default="$(find cell_description)/config/safety_manager.yaml" doc="rules and watchdogs of the safety manager"/>
  <arg name="status" default="true" doc="print a one-line status every second"/>
  <arg name="watchdog_s" default="0.5" doc="the steady-time watchdogs of the depth pipeline, the scanners and the safety manager, widened to this (s; 0: the configs' own)"/>
  <arg name="key_file" default="$(optenv CELL_KEY_FILE)" doc="the cell's safety key"/>
  <arg name="data_dir" default="$(eval optenv('CELL_DATA_DIR', env('HOME') + '/.local/share/cell') + '/replays/' + anon('replay'))" doc="the replay's own safety state and event log (never the live cell's)"/>
  <arg name="order_tolerance_s" default="0.25" doc="how far a frame may lag the joint states, and one scanner the other, in data time (s; 0: the configs' own)"/>
  <!-- A frame's distance may follow newer joint states' by up to order_tolerance_s here: the
       fused stamp (its oldest sample's) steps back as far, which the fusion and the safety manager
       must not read as a clock going back. -->
  <arg name="step_back_s" default="$(eval float(arg('order_tolerance_s')) + 0.1)" doc="how far a distance's stamp may step back (s)"/>

  <param name="use_sim_time" value="true"/>
  <include file="$(find cell_description)/launch/description.launch"/>
  <include file="$(find cell_description)/launch/include/manager.launch">
    <arg name="manager" value="$(arg manager)"/>
  </include>
  <include file="$(find cell_description)/launch/include/depth_pipeline.launch">
    <arg name="camera_pipeline" value="$(arg camera_pipeline)"/>
    <arg name="manager" value="$(arg manager)"/>
    <arg name="config" value="$(arg depth_config)"/>
    <arg name="distance" value="$(arg distance)"/>
    <arg name="key_file" value="$(arg key_file)"/>
  </include>
  <include if="$(arg scanners)" file="$(find cell_description)/launch/include/scanner_zones.launch">
    <arg name="manager" value="$(arg manager)"/>
    <arg name="config" value="$(arg scanner_config)"/>
    <arg name="key_file" value="$(arg key_file)"/>
  </include>
  <include if="$(arg safety)" file="$(find cell_description)/launch/include/safety_manager.launch">
    <arg name="manager" value="$(arg manager)"/>
    <arg name="config" value="$(arg safety_config)"/>
    <arg name="key_file" value="$(arg key_file)"/>
    <arg name="event_log_file" value="$(arg data_dir)/safety_events.log"/>
    <arg name="state_file" value="$(arg data_dir)/safety_state"/>
  </include>
  <!-- In a replay the steady-time watchdogs ("is the input alive") would judge rosbag play and
       this machine, not the sensors: a stall of either is not a sensor fault, and what the live
       run's watchdogs decided is in the bag (under /recorded/). They are widened to watchdog_s;
       the checks in data time (rates, ages of the data, skew) stay as configured. -->
  <rosparam unless="$(eval float(watchdog_s) == 0)" subst_value="true">
    kinect_inner_left_robot_filter: {max_age_s: $(arg watchdog_s)}
    kinect_inner_right_robot_filter: {max_age_s: $(arg watchdog_s)}
    kinect_inner_left_pipeline: {max_age_s: $(arg watchdog_s)}
    kinect_inner_right_pipeline: {max_age_s: $(arg watchdog_s)}
    distance_fusion: {max_sample_age_s: $(arg watchdog_s), max_health_age_s: $(arg watchdog_s)}
    scanner_zones: {watchdog_override_s: $(arg watchdog_s)}
    safety_manager:
      inputs:
        distance: {max_age_s: $(arg watchdog_s)}
        scanners: {max_age_s: $(arg watchdog_s)}
        cell_io: {max_age_s: $(arg watchdog_s)}
        joint_states: {max_age_s: $(arg watchdog_s)}
  </rosparam>
  <!-- A bag holds the messages in the order the recorder received them, not in the order of
       their stamps: a depth frame, rendered and sent later than the joint states of its instant,
       and one scanner's scans can come up to a few frames behind. The data-time checks of that
       order are widened to order_tolerance_s (the Distance nodelets, or with camera_pipeline:=combined the
       CameraPipeline nodelets, and the fusion all get both
       keys: each checks that a distance may step back at least as far as a frame may lag). The
       bag's /clock (rosbag play, 100 Hz) can reach the safety manager after the data it times: a
       distance "in the future" by a stalled clock message is that order too (a replay once saw
       52 ms, a joint state "in the future" by 104 ms at the depth pipeline under a fresh-clone
       run's load, and a scan by 116 ms at the scanners and a camera's distance by 102 ms at the
       fusion in another): the future-stamp checks are widened to order_tolerance_s too, in every
       nodelet that checks them. -->
  <rosparam unless="$(eval float(order_tolerance_s) == 0)" subst_value="true">
    kinect_inner_left_distance: {max_frame_age_s: $(arg order_tolerance_s), max_stamp_step_back_s: $(arg step_back_s), max_future_stamp_s: $(arg order_tolerance_s)}
    kinect_inner_right_distance: {max_frame_age_s: $(arg order_tolerance_s), max_stamp_step_back_s: $(arg step_back_s), max_future_stamp_s: $(arg order_tolerance_s)}
    kinect_inner_left_pipeline: {max_frame_age_s: $(arg order_tolerance_s), max_stamp_step_back_s: $(arg step_back_s), max_future_stamp_s: $(arg order_tolerance_s)}
    kinect_inner_right_pipeline: {max_frame_age_s: $(arg order_tolerance_s), max_stamp_step_back_s: $(arg step_back_s), max_future_stamp_s: $(arg order_tolerance_s)}
    kinect_inner_left_robot_render: {max_future_stamp_s: $(arg order_tolerance_s)}
    kinect_inner_right_robot_render: {max_future_stamp_s: $(arg order_tolerance_s)}
    kinect_inner_left_robot_filter: {max_future_stamp_s: $(arg order_tolerance_s)}
    kinect_inner_right_robot_filter: {max_future_stamp_s: $(arg order_tolerance_s)}
    scanner_zones: {max_scan_skew_override_s: $(arg order_tolerance_s), max_future_stamp_s: $(arg order_tolerance_s)}
    distance_fusion: {max_frame_age_s: $(arg order_tolerance_s), max_stamp_step_back_s: $(arg step_back_s), max_future_stamp_s: $(arg order_tolerance_s)}
    safety_manager: {max_stamp_step_back_s: $(arg step_back_s), max_future_stamp_s: $(arg order_tolerance_s)}
  </rosparam>
  <node if="$(arg status)" pkg="cell_description" type="cell_status.py" name="cell_status" output="screen"/>
  <!-- What the recorded run made of its inputs is played under /recorded/, beside what this
       replay makes of them. -->
  <node if="$(eval player == 'inprocess')" pkg="nodelet" type="nodelet" name="frame_player"
        args="load cell_sim/FramePlayer $(arg manager)" output="screen" required="true">
    <param name="bag" value="$(arg bag)"/>
    <param name="rate" value="$(arg rate)"/>
    <param name="start_delay_s" value="$(arg start_delay_s)"/>
    <param name="order_window_s" value="$(arg order_window_s)"/>
    <param name="frame_delay_s" value="$(arg frame_delay_s)"/>
    <rosparam param="recorded_topics">[/kinect_inner_left/distance, /kinect_inner_right/distance, /depth_safety/distance, /scanner_zones/state, /safety/state, /safety/speed_command, /safety/events, /safety/phase]</rosparam>
  </node>
  <node if="$(eval player == 'rosbag')" pkg="rosbag" type="play" name="play" output="screen" required="true"
        args="--clock --quiet -d $(arg start_delay_s) -r $(arg rate) $(arg bag)">
    <remap from="/kinect_inner_left/distance" to="/recorded/kinect_inner_left/distance"/>
    <remap from="/kinect_inner_right/distance" to="/recorded/kinect_inner_right/distance"/>
    <remap from="/depth_safety/distance" to="/recorded/depth_safety/distance"/>
    <remap from="/scanner_zones/state" to="/recorded/scanner_zones/state"/>
    <remap from="/safety/state" to="/recorded/safety/state"/>
    <remap from="/safety/speed_command" to="/recorded/safety/speed_command"/>
    <remap from="/safety/events" to="/recorded/safety/events"/>
    <remap from="/safety/phase" to="/recorded/safety/phase"/>
  </node>
</launch>
