<launch>
  <!-- SafetyManager in a given manager: the speed command to the robot from the fused distance,
       the scanners, the cell I/O and the commands. Parameters: config/safety_manager.yaml.
       Topics: safety/speed_command, safety/state, safety/events, safety/phase; service
       safety/reset. -->
  <arg name="manager" default="cell_manager" doc="nodelet manager to load into"/>
  <arg name="config" default="$(find cell_description)/config/safety_manager.yaml" doc="rules and watchdogs"/>
  <arg name="event_log_file" default="" doc="also append the events to this file"/>
  <arg name="command_publishers" default="" doc="YAML list of node names whose commands count (empty: the config's)"/>
  <node pkg="nodelet" type="nodelet" name="safety_manager" args="load safety_manager/SafetyManager $(arg manager)"
        output="screen" required="true">
    <rosparam command="load" file="$(arg config)"/>
    <param name="event_log_file" value="$(arg event_log_file)"/>
    <rosparam unless="$(eval command_publishers == '')" param="command_publishers" subst_value="true">$(arg command_publishers)</rosparam>
  </node>
</launch>
