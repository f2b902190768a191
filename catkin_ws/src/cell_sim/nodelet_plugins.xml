<library path="lib/libcell_sim_nodelets">
  <class name="cell_sim/Simulator" type="cell_sim::Simulator" base_class_type="nodelet::Nodelet">
    <description>The cell simulator: runs a scenario and publishes /clock, joint states, depth images, scans, cell I/O, robot status and ground truth.</description>
  </class>
</library>
