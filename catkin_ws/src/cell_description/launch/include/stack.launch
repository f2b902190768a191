<launch>
  <!-- The cell's stack in a given manager, whatever feeds it (launch/cell.launch: the simulator;
       launch/hardware.launch: a real cell's drivers through their adapters): the process layer,
       the depth pipeline, the scanners' zones, the safety manager, gestures, the recorder, point
       clouds, the status line and rviz. Its arguments are the top-level launches' (documented
       there; the defaults here only let it be checked alone); the layout arguments say what the devices name their frames and scans. -->
  <arg name="manager" default="cell_manager"/>
  <arg name="process" default="false"/>
  <arg name="strategy" default=""/>
  <arg name="database_url" default=""/>
  <arg name="process_config" default="$(find cell_description)/config/process"/>
  <arg name="demo_operator" default="false"/>
  <arg name="filtering" default="true"/>
  <arg name="remote_camera" default=""/>
  <arg name="distance" default="true"/>
  <arg name="depth_config" default="$(find cell_description)/config/depth_safety.yaml"/>
  <arg name="camera_pipeline" default="$(optenv CELL_CAMERA_PIPELINE combined)" doc="(default: $CELL_CAMERA_PIPELINE, else combined) split: RobotRender, RobotFilter and Distance per camera as three nodelets; combined: one depth_safety/CameraPipeline nodelet per camera (the same topics)"/>
  <arg name="scanners" default="true"/>
  <arg name="scanner_config" default="$(find cell_description)/config/scanner_zones.yaml"/>
  <arg name="safety" default="true"/>
  <arg name="safety_config" default="$(find cell_description)/config/safety_manager.yaml"/>
  <arg name="safety_process" default="false"/>
  <arg name="gestures" default="false"/>
  <arg name="gesture_config" default="$(find cell_description)/config/gesture_tracking.yaml"/>
  <arg name="key_file" default="$(optenv CELL_KEY_FILE)"/>
  <arg name="event_log_file" default="$(eval optenv('CELL_DATA_DIR', env('HOME') + '/.local/share/cell') + '/safety_events.log')"/>
  <arg name="state_file" default="$(eval optenv('CELL_DATA_DIR', env('HOME') + '/.local/share/cell') + '/safety_state')"/>
  <arg name="record" default=""/>
  <arg name="clouds" default="false"/>
  <arg name="status" default="true"/>
  <arg name="rviz" default="false"/>
  <arg name="rviz_config" default="$(find cell_description)/rviz/cell.rviz"/>
  <arg name="camera_frame_suffix" default="_depth_optical_frame" doc="the cameras' image frames are {camera}{camera_frame_suffix}"/>
  <arg name="scan_topic" default="scan" doc="each scanner's scans are on /{scanner}/{scan_topic}"/>
  <arg name="scanner_frame_suffix" default="_link" doc="and stamped in {scanner}{scanner_frame_suffix}"/>

  <include if="$(arg process)" file="$(find cell_description)/launch/include/process.launch">
    <arg name="strategy" value="$(arg strategy)"/>
    <arg name="database_url" value="$(arg database_url)"/>
    <arg name="config" value="$(arg process_config)"/>
    <arg name="key_file" value="$(arg key_file)"/>
    <arg name="demo_operator" value="$(arg demo_operator)"/>
  </include>

  <include if="$(arg filtering)" file="$(find cell_description)/launch/include/depth_pipeline.launch">
    <arg name="camera_pipeline" value="$(arg camera_pipeline)"/>
    <arg name="manager" value="$(arg manager)"/>
    <arg name="remote_camera" value="$(arg remote_camera)"/>
    <arg name="config" value="$(arg depth_config)"/>
    <arg name="distance" value="$(arg distance)"/>
    <arg name="key_file" value="$(arg key_file)"/>
    <arg name="frame_suffix" value="$(arg camera_frame_suffix)"/>
  </include>

  <include if="$(arg scanners)" file="$(find cell_description)/launch/include/scanner_zones.launch">
    <arg name="manager" value="$(arg manager)"/>
    <arg name="config" value="$(arg scanner_config)"/>
    <arg name="key_file" value="$(arg key_file)"/>
    <arg name="scan_topic" value="$(arg scan_topic)"/>
    <arg name="frame_suffix" value="$(arg scanner_frame_suffix)"/>
  </include>

  <node if="$(eval arg('safety') and arg('safety_process'))" pkg="nodelet" type="nodelet" name="safety_process" args="manager" output="screen"/>
  <include if="$(arg safety)" file="$(find cell_description)/launch/include/safety_manager.launch">
    <arg name="manager" value="$(eval 'safety_process' if arg('safety_process') else arg('manager'))"/>
    <arg name="required" value="$(eval not arg('safety_process'))"/>
    <arg name="config" value="$(arg safety_config)"/>
    <arg name="key_file" value="$(arg key_file)"/>
    <arg name="event_log_file" value="$(arg event_log_file)"/>
    <arg name="state_file" value="$(arg state_file)"/>
  </include>

  <include if="$(arg gestures)" file="$(find cell_description)/launch/include/gesture_tracking.launch">
    <arg name="manager" value="$(arg manager)"/>
    <arg name="config" value="$(arg gesture_config)"/>
    <arg name="key_file" value="$(arg key_file)"/>
    <arg name="frame_suffix" value="$(arg camera_frame_suffix)"/>
  </include>

  <!-- What a replay (launch/replay.launch) needs: the sensors, joint states, cell I/O, static TF
       (the rest of TF comes again from robot_state_publisher) and the ground truth; and what the
       run made of them (the distances, the scanners' state, the safety manager's outputs), for
       the plots (scripts/plot_run.py) and to compare a replay with (it plays them under
       /recorded/). -->
  <node if="$(eval record != '')" pkg="rosbag" type="record" name="record" output="screen"
        args="-O $(arg record) --lz4 -e '/kinect_[a-z_]+/depth/(image_raw|camera_info)|/scanner_[0-9]+/scan|/joint_states|/cell/io|/robot/status|/tf_static|/ground_truth/(distance|people)|/sim/status|/kinect_inner_[a-z]+/distance|/depth_safety/distance|/scanner_zones/state|/safety/(state|speed_command|speed_telegram|events|phase|command)|/gestures/.*'"/>

  <group if="$(arg clouds)">
    <include file="$(find cell_description)/launch/include/depth_cloud.launch">
      <arg name="camera" value="kinect_inner_left"/>
      <arg name="manager" value="$(arg manager)"/>
    </include>
    <include file="$(find cell_description)/launch/include/depth_cloud.launch">
      <arg name="camera" value="kinect_inner_right"/>
      <arg name="manager" value="$(arg manager)"/>
    </include>
  </group>

  <node if="$(arg status)" pkg="cell_description" type="cell_status.py" name="cell_status" output="screen"/>

  <node if="$(arg rviz)" pkg="rviz" type="rviz" name="rviz" args="-d $(arg rviz_config)"/>
</launch>
