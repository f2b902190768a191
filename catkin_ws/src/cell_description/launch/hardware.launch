<launch>
  <!-- The whole stack on a real cell: no simulator and no /use_sim_time (the devices' clocks are
       the hosts', NTP/PTP-synchronised); the stock drivers' layouts through adapters in the one
       manager, then the same stack as the simulated cell (launch/include/stack.launch):
         ./cell hardware [kinect_inner_left_stamp_offset_s:=0.03] [speed_override:=true robot_host:=192.168.125.1] ...
       The drivers themselves run on their own (their launch files, their hosts):
       - depth cameras: iai_kinect2's kinect2_bridge per camera with base_name = the camera's name
         (kinect_inner_left, ...): /<camera>/sd/image_depth_rect (16UC1 mm) and
         /<camera>/sd/camera_info (with the IR lens' D; the rectified image follows P), frames
         <camera>_ir_optical_frame (the description adds them), stamped on reception: each
         camera's stamp offset moves its stamps back to the exposure (depth_safety/DepthInput,
         which also refuses a distorted image on this rectified input);
       - safety laser scanners: sick_safetyscanners in each scanner's namespace
         (/<scanner>/sick_safetyscanners/scan, ~frame_id <scanner>_scan), its beam layout exactly
         config/sensors.yaml's (angles, increment, ranges: checked on every scan);
       - the robot driver: its axes' joint states and the controller's status
         (cell_msgs/RobotStatus) on robot_joint_states and robot_status;
       - the cell PLC: the doors' joint states (its own rate), the cell I/O (cell_msgs/CellIO) and
         the safety PLC's safe I/O image (cell_msgs/SafeIO);
       - the safety decisions reach the robot as the safety manager's telegrams
         (safety/speed_telegram) to the safety PLC / SafeMove bridge: stops go through the safe
         I/O, never through the network. speed_override:=true adds the speed override through
         RWS (robot_interface's rws_speed_adapter), a comfort, not a safety function.
       The devices' topics are relayed under the stack's names (robot_interface/Relay: the joint
       states of both into /joint_states, merged per joint name by every consumer), so that
       recording, replay, rviz and the status line work as on the simulated cell.
       The simulator emits the same layout (cell_sim ~layout drivers): test/hardware_fig18.test
       and test/hardware_fig19.test run the paper's figures through this file. -->
  <arg name="process" default="false" doc="the polishing session executor (launch/include/process.launch): sessions of a strategy, the cell's database"/>
  <arg name="rviz" default="false" doc="open rviz with rviz_config (and make point clouds of the inner cameras)"/>
  <arg name="rviz_config" default="$(find cell_description)/rviz/cell.rviz" doc="rviz config to open"/>
  <arg name="manager" default="cell_manager" doc="name of the nodelet manager every nodelet joins"/>
  <arg name="clouds" default="$(arg rviz)" doc="depth_image_proc point clouds of the inner cameras"/>
  <arg name="filtering" default="true" doc="robot render + filter + health for both inner cameras"/>
  <arg name="remote_camera" default="" doc="an inner camera whose pipeline runs on a second host (launch/camera_host.launch), not in this manager: kinect_inner_left or kinect_inner_right"/>
  <arg name="distance" default="$(arg filtering)" doc="distance per inner camera (eqs. 6-9) and their fusion (eq. 10); needs filtering"/>
  <arg name="depth_config" default="$(find cell_description)/config/depth_safety.yaml" doc="parameters of the depth pipeline"/>
  <arg name="scanners" default="true" doc="the laser scanners' zones, persons and health (launch/include/scanner_zones.launch)"/>
  <arg name="scanner_config" default="$(find cell_description)/config/scanner_zones.yaml" doc="zones and detection parameters of the scanners"/>
  <arg name="safety" default="$(eval arg('distance') and arg('scanners'))" doc="the safety manager (launch/include/safety_manager.launch); needs distance and scanners (on with both)"/>
  <arg name="safety_config" default="$(find cell_description)/config/safety_manager.yaml" doc="rules and watchdogs of the safety manager"/>
  <arg name="gestures" default="false" doc="gesture tracking on the outer cameras and the gesture commands to the safety manager (launch/include/gesture_tracking.launch); off by default: the outer cameras' rendering then shares the 2 cores"/>
  <arg name="gesture_config" default="$(find cell_description)/config/gesture_tracking.yaml" doc="tracking and gesture parameters"/>
  <arg name="status" default="true" doc="print a one-line status of the cell every second (scripts/cell_status.py)"/>
  <arg name="record" default="" doc="record what a replay needs to this bag file (absolute path)"/>
  <arg name="safety_process" default="false" doc="the safety manager in a nodelet manager of its own (safety_process), as a real cell's Safety PLC is a device of its own: the controller's watchdog then sees it stall or die alone (test/safety_link_loss.test)"/>
  <arg name="key_file" default="$(optenv CELL_KEY_FILE)" doc="the cell's safety key: 32 random bytes in a file only the cell's user can read (./cell makes one in the data folder)"/>
  <arg name="data_dir" default="$(eval optenv('CELL_DATA_DIR', env('HOME') + '/.local/share/cell') + ('/runs/' + anon('run') if optenv('CELL_DATA_PER_RUN', '') != '' else ''))"
       doc="the cell's data folder: the safety manager's state file (the emergency-stop latch) and event log (CELL_DATA_PER_RUN set: a fresh subfolder per launch, for tests)"/>
  <arg name="event_log_file" default="$(arg data_dir)/safety_events.log" doc="the safety manager's event log"/>
  <arg name="state_file" default="$(arg data_dir)/safety_state" doc="the safety manager's persisted state (the emergency-stop latch)"/>
  <arg name="strategy" default="" doc="process: load this strategy at start and run it in cascade (e.g. $(find cell_process)/strategies/mould_insert_A.yaml)"/>
  <arg name="database_url" default="sqlite://$(arg data_dir)/process.db" doc="process: the cell's database (sqlite:///path or postgresql://user@host/db)"/>
  <arg name="process_config" default="$(find cell_description)/config/process" doc="process: the catalogue (parameters.yaml), thresholds.yaml, qa_model.yaml and warehouse.yaml"/>
  <arg name="demo_operator" default="$(eval arg('strategy') != '')" doc="process: a scripted operator who intervenes once during the second QA and confirms (scripts/demo_operator.py); off for tests that are the operator themselves"/>

  <!-- The devices' layouts. -->
  <arg name="camera_image_topic" default="sd/image_depth_rect" doc="each camera's depth image: /{camera}/{camera_image_topic} (kinect2_bridge: sd/image_depth_rect)"/>
  <arg name="camera_info_topic" default="sd/camera_info" doc="and its camera_info: /{camera}/{camera_info_topic}"/>
  <arg name="camera_rectified" default="true" doc="the driver rectifies camera_image_topic (its camera_info's D is then the raw lens', and the image follows P); false: a non-zero D is refused"/>
  <arg name="camera_frame_suffix" default="_ir_optical_frame" doc="the cameras' frames are {camera}{camera_frame_suffix} (kinect2_bridge: _ir_optical_frame; the description adds them)"/>
  <arg name="kinect_inner_left_stamp_offset_s" default="0.0" doc="how much later than the exposure kinect_inner_left's driver stamps its frames (s, measured per device)"/>
  <arg name="kinect_inner_right_stamp_offset_s" default="0.0" doc="the same for kinect_inner_right"/>
  <arg name="kinect_outer_left_stamp_offset_s" default="0.0" doc="the same for kinect_outer_left (gestures)"/>
  <arg name="kinect_outer_right_stamp_offset_s" default="0.0" doc="the same for kinect_outer_right (gestures)"/>
  <arg name="scan_topic" default="sick_safetyscanners/scan" doc="each scanner's scans: /{scanner}/{scan_topic} (sick_safetyscanners in the scanner's namespace)"/>
  <arg name="scanner_frame_suffix" default="_scan" doc="the scanners' frames are {scanner}{scanner_frame_suffix} (the driver's ~frame_id; the description adds them)"/>
  <arg name="robot_joint_states" default="/robot_driver/joint_states" doc="the robot driver's joint states (its axes)"/>
  <arg name="robot_status" default="/robot_driver/status" doc="the robot driver's controller status (cell_msgs/RobotStatus)"/>
  <arg name="plc_joint_states" default="/plc/joint_states" doc="the cell PLC's joint states (the doors)"/>
  <arg name="plc_cell_io" default="/plc/cell_io" doc="the cell PLC's cell I/O (cell_msgs/CellIO)"/>
  <arg name="plc_safe_io" default="/plc/safe_io" doc="the safety PLC's safe I/O image (cell_msgs/SafeIO)"/>
  <arg name="speed_override" default="false" doc="the speed override through RWS (robot_interface/rws_speed_adapter, a process of its own)"/>
  <arg name="robot_host" default="192.168.125.1" doc="speed_override: the controller's address (an IRC5's service port default)"/>
  <arg name="robot_port" default="80" doc="speed_override: its RWS port"/>
  <arg name="rws_user" default="Default User" doc="speed_override: the controller user"/>
  <arg name="rws_password_file" default="$(arg data_dir)/rws_password" doc="speed_override: a file holding that user's password (never a parameter)"/>

  <include file="$(find cell_description)/launch/description.launch"/>
  <include file="$(find cell_description)/launch/include/manager.launch">
    <arg name="manager" value="$(arg manager)"/>
  </include>

  <!-- The devices' topics under the stack's names. -->
  <include file="$(find cell_description)/launch/include/device_adapters.launch">
    <arg name="manager" value="$(arg manager)"/>
    <arg name="filtering" value="$(arg filtering)"/>
    <arg name="gestures" value="$(arg gestures)"/>
    <arg name="camera_image_topic" value="$(arg camera_image_topic)"/>
    <arg name="camera_info_topic" value="$(arg camera_info_topic)"/>
    <arg name="camera_rectified" value="$(arg camera_rectified)"/>
    <arg name="kinect_inner_left_stamp_offset_s" value="$(arg kinect_inner_left_stamp_offset_s)"/>
    <arg name="kinect_inner_right_stamp_offset_s" value="$(arg kinect_inner_right_stamp_offset_s)"/>
    <arg name="kinect_outer_left_stamp_offset_s" value="$(arg kinect_outer_left_stamp_offset_s)"/>
    <arg name="kinect_outer_right_stamp_offset_s" value="$(arg kinect_outer_right_stamp_offset_s)"/>
    <arg name="robot_joint_states" value="$(arg robot_joint_states)"/>
    <arg name="robot_status" value="$(arg robot_status)"/>
    <arg name="plc_joint_states" value="$(arg plc_joint_states)"/>
    <arg name="plc_cell_io" value="$(arg plc_cell_io)"/>
    <arg name="plc_safe_io" value="$(arg plc_safe_io)"/>
  </include>

  <node if="$(arg speed_override)" pkg="robot_interface" type="rws_speed_adapter" name="robot_interface" output="screen" respawn="true" respawn_delay="2">
    <param name="host" value="$(arg robot_host)"/>
    <param name="port" value="$(arg robot_port)"/>
    <param name="user" value="$(arg rws_user)"/>
    <param name="password_file" value="$(arg rws_password_file)"/>
    <param name="key_file" value="$(arg key_file)"/>
  </node>

  <include file="$(find cell_description)/launch/include/stack.launch">
    <arg name="manager" value="$(arg manager)"/>
    <arg name="process" value="$(arg process)"/>
    <arg name="strategy" value="$(arg strategy)"/>
    <arg name="database_url" value="$(arg database_url)"/>
    <arg name="process_config" value="$(arg process_config)"/>
    <arg name="demo_operator" value="$(arg demo_operator)"/>
    <arg name="filtering" value="$(arg filtering)"/>
    <arg name="remote_camera" value="$(arg remote_camera)"/>
    <arg name="distance" value="$(arg distance)"/>
    <arg name="depth_config" value="$(arg depth_config)"/>
    <arg name="scanners" value="$(arg scanners)"/>
    <arg name="scanner_config" value="$(arg scanner_config)"/>
    <arg name="safety" value="$(arg safety)"/>
    <arg name="safety_config" value="$(arg safety_config)"/>
    <arg name="safety_process" value="$(arg safety_process)"/>
    <arg name="gestures" value="$(arg gestures)"/>
    <arg name="gesture_config" value="$(arg gesture_config)"/>
    <arg name="key_file" value="$(arg key_file)"/>
    <arg name="event_log_file" value="$(arg event_log_file)"/>
    <arg name="state_file" value="$(arg state_file)"/>
    <arg name="record" value="$(arg record)"/>
    <arg name="clouds" value="$(arg clouds)"/>
    <arg name="status" value="$(arg status)"/>
    <arg name="rviz" value="$(arg rviz)"/>
    <arg name="rviz_config" value="$(arg rviz_config)"/>
    <arg name="camera_frame_suffix" value="$(arg camera_frame_suffix)"/>
    <arg name="scan_topic" value="$(arg scan_topic)"/>
    <arg name="scanner_frame_suffix" value="$(arg scanner_frame_suffix)"/>
  </include>
</launch>
