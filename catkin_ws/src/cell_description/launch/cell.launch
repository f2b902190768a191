<launch>
  <!-- The cell in one nodelet manager: description, joint-state source, optional rviz.
       ./cell run [rviz:=true] [manager:=...] [demo:=false] -->
  <arg name="rviz" default="false" doc="open rviz with rviz/cell.rviz"/>
  <arg name="rviz_config" default="$(find cell_description)/rviz/cell.rviz" doc="rviz config to open"/>
  <arg name="manager" default="cell_manager" doc="name of the nodelet manager every nodelet joins"/>
  <arg name="demo" default="true" doc="drive robot, track and doors along config/demo_path.yaml"/>
  <arg name="demo_path" default="$(find cell_description)/config/demo_path.yaml" doc="demo path file"/>
  <arg name="use_sim_time" default="false" doc="use /clock (bag replay, simulator)"/>

  <param name="use_sim_time" value="$(arg use_sim_time)"/>

  <include file="$(find cell_description)/launch/description.launch"/>

  <node pkg="nodelet" type="nodelet" name="$(arg manager)" args="manager" output="screen" required="true">
    <param name="num_worker_threads" value="4"/>
  </node>

  <node if="$(arg demo)" pkg="nodelet" type="nodelet" name="demo_motion"
        args="load cell_sim/DemoMotion $(arg manager)" output="screen" required="true">
    <param name="path_file" value="$(arg demo_path)"/>
    <param name="rate_hz" value="200"/>
  </node>

  <node if="$(arg rviz)" pkg="rviz" type="rviz" name="rviz" args="-d $(arg rviz_config)"/>
</launch>
