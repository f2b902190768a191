<launch>
  <!-- A real cell's devices' layouts as the stack's names, in a given manager (launch/hardware.launch,
       and launch/cell.launch layout:=drivers for the simulator emitting them): the robot driver's
       and the PLC's joint states relayed into /joint_states (merged per joint name by every
       consumer), the driver's status to /robot/status, the PLC's cell I/O and safe I/O to
       /cell/io and /cell/safe_io (robot_interface/Relay); each depth camera's driver topics
       through depth_safety/DepthInput (include/depth_input.launch). Arguments: hardware.launch's. -->
  <!-- The loaders of these nodelets only load them and wait: under /use_sim_time each would
       otherwise take /clock at the data's rate (200 Hz) and wake for nothing (README, "Distance in depth space",
       "Fewer wake-ups"). A nodelet loaded this way never uses /clock itself (the manager's time
       is the process's). -->
  <remap from="/clock" to="/clock_unused_by_nodelet_loaders"/>
  <arg name="manager" default="cell_manager"/>
  <arg name="filtering" default="true"/>
  <arg name="gestures" default="false"/>
  <arg name="camera_image_topic" default="sd/image_depth_rect"/>
  <arg name="camera_info_topic" default="sd/camera_info"/>
  <arg name="camera_rectified" default="true"/>
  <arg name="kinect_inner_left_stamp_offset_s" default="0.0"/>
  <arg name="kinect_inner_right_stamp_offset_s" default="0.0"/>
  <arg name="kinect_outer_left_stamp_offset_s" default="0.0"/>
  <arg name="kinect_outer_right_stamp_offset_s" default="0.0"/>
  <arg name="robot_joint_states" default="/robot_driver/joint_states"/>
  <arg name="robot_status" default="/robot_driver/status"/>
  <arg name="plc_joint_states" default="/plc/joint_states"/>
  <arg name="plc_cell_io" default="/plc/cell_io"/>
  <arg name="plc_safe_io" default="/plc/safe_io"/>

  <node pkg="nodelet" type="nodelet" name="joint_states_relay" args="load robot_interface/Relay $(arg manager)" output="screen" required="true">
    <rosparam param="inputs" subst_value="true">[$(arg robot_joint_states), $(arg plc_joint_states)]</rosparam>
    <param name="output" value="/joint_states"/>
  </node>
  <node pkg="nodelet" type="nodelet" name="robot_status_relay" args="load robot_interface/Relay $(arg manager)" output="screen" required="true">
    <rosparam param="inputs" subst_value="true">[$(arg robot_status)]</rosparam>
    <param name="output" value="/robot/status"/>
  </node>
  <node pkg="nodelet" type="nodelet" name="cell_io_relay" args="load robot_interface/Relay $(arg manager)" output="screen" required="true">
    <rosparam param="inputs" subst_value="true">[$(arg plc_cell_io)]</rosparam>
    <param name="output" value="/cell/io"/>
  </node>
  <node pkg="nodelet" type="nodelet" name="safe_io_relay" args="load robot_interface/Relay $(arg manager)" output="screen" required="true">
    <rosparam param="inputs" subst_value="true">[$(arg plc_safe_io)]</rosparam>
    <param name="output" value="/cell/safe_io"/>
  </node>
  <include if="$(arg filtering)" file="$(find cell_description)/launch/include/depth_input.launch">
    <arg name="camera" value="kinect_inner_left"/>
    <arg name="manager" value="$(arg manager)"/>
    <arg name="image_topic" value="$(arg camera_image_topic)"/>
    <arg name="info_topic" value="$(arg camera_info_topic)"/>
    <arg name="rectified" value="$(arg camera_rectified)"/>
    <arg name="stamp_offset_s" value="$(arg kinect_inner_left_stamp_offset_s)"/>
  </include>
  <include if="$(arg filtering)" file="$(find cell_description)/launch/include/depth_input.launch">
    <arg name="camera" value="kinect_inner_right"/>
    <arg name="manager" value="$(arg manager)"/>
    <arg name="image_topic" value="$(arg camera_image_topic)"/>
    <arg name="info_topic" value="$(arg camera_info_topic)"/>
    <arg name="rectified" value="$(arg camera_rectified)"/>
    <arg name="stamp_offset_s" value="$(arg kinect_inner_right_stamp_offset_s)"/>
  </include>
  <include if="$(arg gestures)" file="$(find cell_description)/launch/include/depth_input.launch">
    <arg name="camera" value="kinect_outer_left"/>
    <arg name="manager" value="$(arg manager)"/>
    <arg name="image_topic" value="$(arg camera_image_topic)"/>
    <arg name="info_topic" value="$(arg camera_info_topic)"/>
    <arg name="rectified" value="$(arg camera_rectified)"/>
    <arg name="stamp_offset_s" value="$(arg kinect_outer_left_stamp_offset_s)"/>
  </include>
  <include if="$(arg gestures)" file="$(find cell_description)/launch/include/depth_input.launch">
    <arg name="camera" value="kinect_outer_right"/>
    <arg name="manager" value="$(arg manager)"/>
    <arg name="image_topic" value="$(arg camera_image_topic)"/>
    <arg name="info_topic" value="$(arg camera_info_topic)"/>
    <arg name="rectified" value="$(arg camera_rectified)"/>
    <arg name="stamp_offset_s" value="$(arg kinect_outer_right_stamp_offset_s)"/>
  </include>

</launch>
