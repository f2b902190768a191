<launch>
  <!-- The simulated cell in one nodelet manager: description, simulator, optional rviz.
       ./cell run [scenario:=...] [rviz:=true] [realtime:=false] [lockstep:=true] [gestures:=true] -->
  <arg name="process" default="false" doc="the polishing session executor (launch/include/process.launch): sessions of a strategy, the cell's database; with the process scenario (config/scenarios/process_session.yaml) unless scenario:= says otherwise"/>
  <arg name="scenario" default="$(eval find('cell_description') + '/config/scenarios/' + ('process_session.yaml' if arg('process') else 'default.yaml'))" doc="scenario file (config/scenarios/; process:=true: process_session.yaml)"/>
  <arg name="rviz" default="false" doc="open rviz with rviz_config (and make point clouds of the inner cameras)"/>
  <arg name="rviz_config" default="$(find cell_description)/rviz/cell.rviz" doc="rviz config to open"/>
  <arg name="manager" default="cell_manager" doc="name of the nodelet manager every nodelet joins"/>
  <arg name="realtime" default="true" doc="pace the simulation to the wall clock (false: as fast as possible)"/>
  <arg name="lockstep" default="false" doc="after each sensor frame, wait for lockstep_ack_topics"/>
  <arg name="lockstep_ack_topics" default="[]" doc="YAML list of std_msgs/Header topics the simulator waits for in lockstep"/>
  <arg name="exit_at_end" default="true" doc="shut the manager down when the scenario ends"/>
  <arg name="clouds" default="$(arg rviz)" doc="depth_image_proc point clouds of the inner cameras"/>
  <arg name="filtering" default="true" doc="robot render + filter + health for both inner cameras"/>
  <arg name="remote_camera" default="" doc="an inner camera whose pipeline runs on a second host (launch/camera_host.launch), not in this manager: kinect_inner_left or kinect_inner_right"/>
  <arg name="distance" default="$(arg filtering)" doc="distance per inner camera (eqs. 6-9) and their fusion (eq. 10); needs filtering"/>
  <arg name="depth_config" default="$(find cell_description)/config/depth_safety.yaml" doc="parameters of the depth pipeline"/>
  <arg name="camera_pipeline" default="$(optenv CELL_CAMERA_PIPELINE combined)" doc="(default: $CELL_CAMERA_PIPELINE, else combined) split: RobotRender, RobotFilter and Distance per camera as three nodelets; combined: one depth_safety/CameraPipeline nodelet per camera (the same topics)"/>
  <arg name="scanners" default="true" doc="the laser scanners' zones, persons and health (launch/include/scanner_zones.launch)"/>
  <arg name="scanner_config" default="$(find cell_description)/config/scanner_zones.yaml" doc="zones and detection parameters of the scanners"/>
  <arg name="safety" default="$(eval arg('distance') and arg('scanners'))" doc="the safety manager (launch/include/safety_manager.launch): the robot then follows its speed commands; needs distance and scanners (on with both)"/>
  <arg name="safety_config" default="$(find cell_description)/config/safety_manager.yaml" doc="rules and watchdogs of the safety manager"/>
  <arg name="gestures" default="false" doc="gesture tracking on the outer cameras and the gesture commands to the safety manager (launch/include/gesture_tracking.launch); off by default: the outer cameras' rendering then shares the 2 cores"/>
  <arg name="gesture_config" default="$(find cell_description)/config/gesture_tracking.yaml" doc="tracking and gesture parameters"/>
  <arg name="sim_static_background" default="true" doc="render each camera's static cell once and only the moving parts' region against it (the same frames, about half the cost per frame); false renders every frame whole"/>
  <arg name="sim_nice" default="10" doc="nice value of the simulator's threads (0-19): 10 lets the pipeline it feeds go first (latency measurements), but a starved simulator is a cell whose sensors all stall"/>
  <arg name="fault_file" default="" doc="add the faults of this file (config/faults/) to the scenario's"/>
  <arg name="status" default="true" doc="print a one-line status of the cell every second (scripts/cell_status.py)"/>
  <arg name="record" default="" doc="record what a replay needs to this bag file (absolute path)"/>
  <arg name="layout" default="native" doc="native: the simulator publishes the stack's own topics and frames; drivers: a real cell's stock drivers' layout (kinect2_bridge, sick_safetyscanners, a robot driver and a door PLC on topics of their own), taken through launch/hardware.launch's adapters (launch/include/device_adapters.launch)"/>
  <arg name="camera_stamp_offset_s" default="$(eval 0.025 if arg('layout') == 'drivers' else 0.0)" doc="layout drivers: the simulated drivers stamp their depth frames this much after the exposure, and the adapters move them back by as much (s)"/>
  <arg name="split_joint_states" default="$(eval arg('layout') == 'drivers')" doc="the simulator publishes joint states as a real cell's robot driver (its axes, 200 Hz) and door PLC (the doors, 10 Hz) do: separate messages, merged per joint name by every consumer"/>
  <arg name="robot_without_safety" default="$(eval not arg('safety'))" doc="the simulated robot runs its program with no safety manager (the controller's watchdog off): only for component runs without the safety manager, which is why it follows safety:=false; the simulator warns loudly"/>
  <arg name="safety_process" default="false" doc="the safety manager in a nodelet manager of its own (safety_process), as a real cell's Safety PLC is a device of its own: the controller's watchdog then sees it stall or die alone (test/safety_link_loss.test)"/>
  <arg name="key_file" default="$(optenv CELL_KEY_FILE)" doc="the cell's safety key: 32 random bytes in a file only the cell's user can read (./cell makes one in the data folder)"/>
  <arg name="data_dir" default="$(eval optenv('CELL_DATA_DIR', env('HOME') + '/.local/share/cell') + ('/runs/' + anon('run') if optenv('CELL_DATA_PER_RUN', '') != '' else ''))"
       doc="the cell's data folder: the safety manager's state file (the emergency-stop latch) and event log (CELL_DATA_PER_RUN set: a fresh subfolder per launch, for tests)"/>
  <arg name="event_log_file" default="$(arg data_dir)/safety_events.log" doc="the safety manager's event log"/>
  <arg name="state_file" default="$(arg data_dir)/safety_state" doc="the safety manager's persisted state (the emergency-stop latch)"/>
  <arg name="strategy" default="" doc="process: load this strategy at start and run it in cascade (e.g. $(find cell_process)/strategies/mould_insert_A.yaml)"/>
  <arg name="database_url" default="sqlite://$(arg data_dir)/process.db" doc="process: the cell's database (sqlite:///path or postgresql://user@host/db)"/>
  <arg name="process_config" default="$(find cell_description)/config/process" doc="process: the catalogue (parameters.yaml), thresholds.yaml, qa_model.yaml and warehouse.yaml"/>
  <arg name="hmi" default="false" doc="the cell's HMI in the browser (launch/include/hmi.launch): prints its URL; with process:=true the sessions too"/>
  <arg name="hmi_address" default="127.0.0.1" doc="hmi: the address it listens on (another than the loopback is a warning)"/>
  <arg name="hmi_port" default="8080" doc="hmi: its TCP port"/>
  <arg name="demo_operator" default="$(eval arg('strategy') != '')" doc="process: a scripted operator who intervenes once during the second QA and confirms (scripts/demo_operator.py); off for tests that are the operator themselves"/>

  <!-- Everything runs on the simulator's /clock. -->
  <param name="use_sim_time" value="true"/>

  <include file="$(find cell_description)/launch/description.launch"/>

  <include file="$(find cell_description)/launch/include/manager.launch">
    <arg name="manager" value="$(arg manager)"/>
  </include>

  <node pkg="nodelet" type="nodelet" name="simulator" args="load cell_sim/Simulator $(arg manager)" output="screen"
        required="true">
    <param name="scenario_file" value="$(arg scenario)"/>
    <param name="sensors_file" value="$(find cell_description)/config/sensors.yaml"/>
    <param name="realtime" value="$(arg realtime)"/>
    <param name="lockstep" value="$(arg lockstep)"/>
    <rosparam param="lockstep_ack_topics" subst_value="true">$(arg lockstep_ack_topics)</rosparam>
    <param name="exit_at_end" value="$(arg exit_at_end)"/>
    <param name="fault_file" value="$(arg fault_file)"/>
    <param name="nice" value="$(arg sim_nice)"/>
    <param name="static_background" value="$(arg sim_static_background)"/>
    <param name="key_file" value="$(arg key_file)"/>
    <!-- Without the safety manager the robot would never get a valid speed telegram and stand
         still: component runs say so explicitly. -->
    <param name="robot_without_safety" value="$(arg robot_without_safety)"/>
    <param name="split_joint_states" value="$(arg split_joint_states)"/>
    <param name="layout" value="$(arg layout)"/>
    <param name="camera_stamp_offset_s" value="$(arg camera_stamp_offset_s)"/>
    <!-- The part a scenario puts on the table: its thresholds and surface model. -->
    <param name="thresholds_file" value="$(arg process_config)/thresholds.yaml"/>
    <param name="qa_model_file" value="$(arg process_config)/qa_model.yaml"/>
  </node>

  <!-- The drivers' layout: through the adapters of a real cell (launch/hardware.launch). -->
  <include if="$(eval layout == 'drivers')" file="$(find cell_description)/launch/include/device_adapters.launch">
    <arg name="manager" value="$(arg manager)"/>
    <arg name="filtering" value="$(arg filtering)"/>
    <arg name="gestures" value="$(arg gestures)"/>
    <arg name="camera_image_topic" value="sd/image_depth_rect"/>
    <arg name="camera_info_topic" value="sd/camera_info"/>
    <arg name="camera_rectified" value="true"/>
    <arg name="kinect_inner_left_stamp_offset_s" value="$(arg camera_stamp_offset_s)"/>
    <arg name="kinect_inner_right_stamp_offset_s" value="$(arg camera_stamp_offset_s)"/>
    <arg name="kinect_outer_left_stamp_offset_s" value="$(arg camera_stamp_offset_s)"/>
    <arg name="kinect_outer_right_stamp_offset_s" value="$(arg camera_stamp_offset_s)"/>
    <arg name="robot_joint_states" value="/robot_driver/joint_states"/>
    <arg name="robot_status" value="/robot_driver/status"/>
    <arg name="plc_joint_states" value="/plc/joint_states"/>
    <arg name="plc_cell_io" value="/plc/cell_io"/>
    <arg name="plc_safe_io" value="/plc/safe_io"/>
  </include>

  <!-- Everything that runs on the simulator's sensors, as on a real cell's (launch/hardware.launch). -->
  <include file="$(find cell_description)/launch/include/stack.launch">
    <arg name="camera_pipeline" value="$(arg camera_pipeline)"/>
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
    <arg name="camera_frame_suffix" value="$(eval '_ir_optical_frame' if arg('layout') == 'drivers' else '_depth_optical_frame')"/>
    <arg name="scan_topic" value="$(eval 'sick_safetyscanners/scan' if arg('layout') == 'drivers' else 'scan')"/>
    <arg name="scanner_frame_suffix" value="$(eval '_scan' if arg('layout') == 'drivers' else '_link')"/>
  </include>
  <include if="$(arg hmi)" file="$(find cell_description)/launch/include/hmi.launch">
    <arg name="address" value="$(arg hmi_address)"/>
    <arg name="port" value="$(arg hmi_port)"/>
    <arg name="database_url" value="$(arg database_url)"/>
    <arg name="key_file" value="$(arg key_file)"/>
    <arg name="initial_password_file" value="$(arg data_dir)/hmi_initial_password"/>
    <arg name="uploads_dir" value="$(arg data_dir)/strategies"/>
    <arg name="process_config" value="$(arg process_config)"/>
  </include>
</launch>
