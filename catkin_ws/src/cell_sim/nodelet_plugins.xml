<library path="lib/libcell_sim_nodelets">
  <class name="cell_sim/Simulator" type="cell_sim::Simulator" base_class_type="nodelet::Nodelet">
    <description>The cell simulator: runs a scenario and publishes /clock, joint states, depth images, scans, cell I/O, robot status and ground truth.</description>
  </class>
  <class name="cell_sim/FramePlayer" type="cell_sim::FramePlayer" base_class_type="nodelet::Nodelet">
    <description>Plays a bag recorded with cell.launch record:= into the manager in place of the sensors: every message at its stamp's time, in stamp order, on /clock; images, camera infos, joint states and scans as typed messages (no copy).</description>
  </class>
</library>
