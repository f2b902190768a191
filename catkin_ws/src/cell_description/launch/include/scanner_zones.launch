<launch>
  <!-- ScannerZones in a given manager: both laser scanners' reference, intrusion clusters,
       persons, zone banks and health (paper section 4.2). Parameters: config/scanner_zones.yaml.
       Topics: scanner_zones/state (cell_msgs/ScannerZones), scanner_zones/markers,
       <scanner>/health; black channel (the cell's key): scanner_zones/state_telegram out (what
       the safety manager acts on), safety/phase_telegram in (the phase, only from the safety
       manager: it chooses the zone bank). -->
  <!-- The loaders of these nodelets only load them and wait: under /use_sim_time each would
       otherwise take /clock at the data's rate (200 Hz) and wake for nothing (README, "Distance in depth space",
       "Fewer wake-ups"). A nodelet loaded this way never uses /clock itself (the manager's time
       is the process's). -->
  <remap from="/clock" to="/clock_unused_by_nodelet_loaders"/>
  <arg name="manager" default="cell_manager" doc="nodelet manager to load into"/>
  <arg name="config" default="$(find cell_description)/config/scanner_zones.yaml" doc="zones and detection parameters"/>
  <arg name="key_file" default="$(optenv CELL_KEY_FILE)" doc="the cell's safety key (a file only the cell's user can read)"/>
  <arg name="scan_topic" default="scan" doc="each scanner's scans are on /{scanner}/{scan_topic} (launch/hardware.launch: sick_safetyscanners/scan)"/>
  <arg name="frame_suffix" default="_link" doc="and stamped in {scanner}{frame_suffix} (launch/hardware.launch: _scan)"/>
  <node pkg="nodelet" type="nodelet" name="scanner_zones" args="load scanner_zones/ScannerZones $(arg manager)"
        output="screen" required="true">
    <param name="config_file" value="$(arg config)"/>
    <param name="key_file" value="$(arg key_file)"/>
    <rosparam param="scanner_frames" subst_value="true">[scanner_1$(arg frame_suffix), scanner_2$(arg frame_suffix)]</rosparam>
    <remap from="scanner_1/scan" to="scanner_1/$(arg scan_topic)"/>
    <remap from="scanner_2/scan" to="scanner_2/$(arg scan_topic)"/>
  </node>
</launch>
