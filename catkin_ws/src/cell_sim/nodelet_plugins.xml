<library path="lib/libcell_sim_nodelets">
  <class name="cell_sim/DemoMotion" type="cell_sim::DemoMotion" base_class_type="nodelet::Nodelet">
    <description>Looping demo path on /joint_states (robot, track, doors) and the tool frames; the stand-in joint-state source until the simulator exists.</description>
  </class>
</library>
