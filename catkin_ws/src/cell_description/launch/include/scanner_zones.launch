<launch>
  <!-- ScannerZones in a given manager: both laser scanners' reference, intrusion clusters,
       persons, zone banks and health (paper section 4.2). Parameters: config/scanner_zones.yaml.
       Topics: scanner_zones/state (cell_msgs/ScannerZones), scanner_zones/markers,
       <scanner>/health. -->
  <arg name="manager" default="cell_manager" doc="nodelet manager to load into"/>
  <arg name="config" default="$(find cell_description)/config/scanner_zones.yaml" doc="zones and detection parameters"/>
  <node pkg="nodelet" type="nodelet" name="scanner_zones" args="load scanner_zones/ScannerZones $(arg manager)"
        output="screen" required="true">
    <param name="config_file" value="$(arg config)"/>
  </node>
</launch>
