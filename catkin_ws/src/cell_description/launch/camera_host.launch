<launch>
  <!-- One inner camera's depth pipeline on a computer of its own (issue 18 item 7): a nodelet
       manager with that camera's RobotRender, RobotFilter and Distance (robot_filter.launch). On a
       real cell the camera's driver runs here too, so that its images never cross the network;
       what goes to the cell's computer is the camera's distance (<camera>/distance) and health
       (<camera>/health, <camera>/calibration) and /diagnostics; what comes from it is the robot
       description (parameter), /joint_states, /tf, /tf_static and /cell/io. Start the cell with
       remote_camera:=<camera> so that it does not run this camera's pipeline itself; its
       DistanceFusion and safety manager then watch this host's outputs with their own watchdogs
       (a late or lost link is a camera fault).
       Both hosts use the cell's master (ROS_MASTER_URI); host_ip is the address this host's
       manager is reached at. On one machine any second loopback address stands in for the
       second host (test/two_hosts.test: 127.0.0.2). -->
  <arg name="camera" default="kinect_inner_left" doc="the inner camera whose pipeline runs here"/>
  <arg name="manager" default="camera_host_manager" doc="this host's nodelet manager"/>
  <arg name="host_ip" default="$(optenv ROS_IP 127.0.0.2)" doc="the address this host's nodes advertise and listen on (ROS_IP)"/>
  <arg name="config" default="$(find cell_description)/config/depth_safety.yaml" doc="pipeline parameters (the cell's own file: the same configuration hash)"/>
  <arg name="camera_pipeline" default="$(optenv CELL_CAMERA_PIPELINE combined)" doc="(default: $CELL_CAMERA_PIPELINE, else combined) split: RobotRender, RobotFilter and Distance per camera as three nodelets; combined: one depth_safety/CameraPipeline nodelet per camera (the same topics)"/>

  <node pkg="nodelet" type="nodelet" name="$(arg manager)" args="manager" output="screen" required="true">
    <param name="num_worker_threads" value="2"/>
    <!-- Reached at host_ip. As ROS_HOSTNAME, with ROS_IP empty: roscpp binds its sockets to
         127.0.0.1 alone whenever ROS_IP starts with "127." (loopback only), which would make a
         127.0.0.2 stand-in unreachable. -->
    <env name="ROS_HOSTNAME" value="$(arg host_ip)"/>
    <env name="ROS_IP" value=""/>
    <env name="MALLOC_MMAP_THRESHOLD_" value="67108864"/>
    <env name="MALLOC_TRIM_THRESHOLD_" value="268435456"/>
  </node>
  <include file="$(find cell_description)/launch/include/robot_filter.launch">
    <arg name="camera_pipeline" value="$(arg camera_pipeline)"/>
    <arg name="camera" value="$(arg camera)"/>
    <arg name="manager" value="$(arg manager)"/>
    <arg name="config" value="$(arg config)"/>
  </include>
</launch>
