<library path="lib/libscanner_zones_nodelets">
  <class name="scanner_zones/ScannerZones" type="scanner_zones::ScannerZonesNodelet" base_class_type="nodelet::Nodelet">
    <description>Both laser scanners: reference, intrusion clusters, persons, zone banks and health (paper section 4.2).</description>
  </class>
</library>
