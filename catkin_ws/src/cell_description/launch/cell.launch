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
  <arg name="scanners" default="true" doc="the laser scanners' zones, persons and health (launch/include/scanner_zones.launch)"/>
  <arg name="scanner_config" default="$(find cell_description)/config/scanner_zones.yaml" doc="zones and detection parameters of the scanners"/>
  <arg name="safety" default="$(eval arg('distance') and arg('scanners'))" doc="the safety manager (launch/include/safety_manager.launch): the robot then follows its speed commands; needs distance and scanners (on with both)"/>
  <arg name="safety_config" default="$(find cell_description)/config/safety_manager.yaml" doc="rules and watchdogs of the safety manager"/>
  <arg name="gestures" default="false" doc="gesture tracking on the outer cameras and the gesture commands to the safety manager (launch/include/gesture_tracking.launch); off by default: the outer cameras' rendering then shares the 2 cores"/>
  <arg name="gesture_config" default="$(find cell_description)/config/gesture_tracking.yaml" doc="tracking and gesture parameters"/>
  <arg name="sim_nice" default="10" doc="nice value of the simulator's threads (0-19): 10 lets the pipeline it feeds go first (latency measurements), but a starved simulator is a cell whose sensors all stall"/>
  <arg name="fault_file" default="" doc="add the faults of this file (config/faults/) to the scenario's"/>
  <arg name="status" default="true" doc="print a one-line status of the cell every second (scripts/cell_status.py)"/>
  <arg name="record" default="" doc="record what a replay needs to this bag file (absolute path)"/>
  <arg name="split_joint_states" default="false" doc="the simulator publishes joint states as a real cell's robot driver (its axes, 200 Hz) and door PLC (the doors, 10 Hz) do: separate messages, merged per joint name by every consumer"/>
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
    <param name="key_file" value="$(arg key_file)"/>
    <!-- Without the safety manager the robot would never get a valid speed telegram and stand
         still: component runs say so explicitly. -->
    <param name="robot_without_safety" value="$(arg robot_without_safety)"/>
    <param name="split_joint_states" value="$(arg split_joint_states)"/>
    <!-- The part a scenario puts on the table: its thresholds and surface model. -->
    <param name="thresholds_file" value="$(arg process_config)/thresholds.yaml"/>
    <param name="qa_model_file" value="$(arg process_config)/qa_model.yaml"/>
  </node>

  <include if="$(arg process)" file="$(find cell_description)/launch/include/process.launch">
    <arg name="strategy" value="$(arg strategy)"/>
    <arg name="database_url" value="$(arg database_url)"/>
    <arg name="config" value="$(arg process_config)"/>
    <arg name="key_file" value="$(arg key_file)"/>
    <arg name="demo_operator" value="$(arg demo_operator)"/>
  </include>

  <include if="$(arg filtering)" file="$(find cell_description)/launch/include/depth_pipeline.launch">
    <arg name="manager" value="$(arg manager)"/>
    <arg name="remote_camera" value="$(arg remote_camera)"/>
    <arg name="config" value="$(arg depth_config)"/>
    <arg name="distance" value="$(arg distance)"/>
    <arg name="key_file" value="$(arg key_file)"/>
  </include>

  <include if="$(arg scanners)" file="$(find cell_description)/launch/include/scanner_zones.launch">
    <arg name="manager" value="$(arg manager)"/>
    <arg name="config" value="$(arg scanner_config)"/>
    <arg name="key_file" value="$(arg key_file)"/>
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
