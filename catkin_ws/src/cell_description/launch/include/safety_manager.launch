<launch>
  <!-- SafetyManager in a given manager: the speed command to the robot from the fused distance,
       the scanners, the cell I/O and the commands. Parameters: config/safety_manager.yaml.
       Black channel (telegrams, the cell's key): depth_safety/distance_telegram,
       scanner_zones/state_telegram, safety/command_telegram, safety/request_telegram in;
       safety/speed_telegram, robot/request_telegram, safety/phase_telegram out. Plain (display,
       logs, tests): safety/speed_command, safety/state, safety/events, safety/phase. -->
  <!-- The loaders of these nodelets only load them and wait: under /use_sim_time each would
       otherwise take /clock at the data's rate (200 Hz) and wake for nothing (README, "Distance in depth space",
       "Fewer wake-ups"). A nodelet loaded this way never uses /clock itself (the manager's time
       is the process's). -->
  <remap from="/clock" to="/clock_unused_by_nodelet_loaders"/>
  <arg name="manager" default="cell_manager" doc="nodelet manager to load into"/>
  <arg name="config" default="$(find cell_description)/config/safety_manager.yaml" doc="rules and watchdogs"/>
  <arg name="key_file" default="$(optenv CELL_KEY_FILE)" doc="the cell's safety key (a file only the cell's user can read)"/>
  <arg name="data_dir" default="$(eval optenv('CELL_DATA_DIR', env('HOME') + '/.local/share/cell'))" doc="the cell's data folder"/>
  <arg name="event_log_file" default="$(arg data_dir)/safety_events.log" doc="the event log (one line per event, fsynced per batch)"/>
  <arg name="state_file" default="$(arg data_dir)/safety_state" doc="the persisted emergency-stop latch"/>
  <arg name="required" default="true" doc="its end ends the launch (false: a test stops and kills it, the controller's watchdog must catch it)"/>
  <node pkg="nodelet" type="nodelet" name="safety_manager" args="load safety_manager/SafetyManager $(arg manager)"
        output="screen" required="$(arg required)">
    <rosparam command="load" file="$(arg config)"/>
    <param name="key_file" value="$(arg key_file)"/>
    <param name="event_log_file" value="$(arg event_log_file)"/>
    <param name="state_file" value="$(arg state_file)"/>
  </node>
</launch>
