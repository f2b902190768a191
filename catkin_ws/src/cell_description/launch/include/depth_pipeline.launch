<launch>
  <!-- The depth-space pipeline of both inner cameras in a given manager (robot_filter.launch per
       camera) and, with distance, their fusion (distance_fusion.launch). -->
  <arg name="manager" default="cell_manager" doc="nodelet manager to load into"/>
  <arg name="config" default="$(find cell_description)/config/depth_safety.yaml" doc="pipeline parameters"/>
  <arg name="camera_pipeline" default="$(optenv CELL_CAMERA_PIPELINE combined)" doc="(default: $CELL_CAMERA_PIPELINE, else combined) split: RobotRender, RobotFilter and Distance per camera as three nodelets; combined: one depth_safety/CameraPipeline nodelet per camera (the same topics)"/>
  <arg name="distance" default="true" doc="distance per camera and the fusion too"/>
  <arg name="key_file" default="$(optenv CELL_KEY_FILE)" doc="the cell's safety key (a file only the cell's user can read)"/>
  <arg name="frame_suffix" default="_depth_optical_frame" doc="the cameras' image frames are {camera}{frame_suffix} (launch/hardware.launch: kinect2_bridge's _ir_optical_frame)"/>
  <arg name="remote_camera" default="" doc="an inner camera whose pipeline runs on another host (launch/camera_host.launch): not started here; the fusion still watches it"/>
  <include unless="$(eval remote_camera == 'kinect_inner_left')" file="$(find cell_description)/launch/include/robot_filter.launch">
    <arg name="camera" value="kinect_inner_left"/>
    <arg name="manager" value="$(arg manager)"/>
    <arg name="config" value="$(arg config)"/>
    <arg name="camera_pipeline" value="$(arg camera_pipeline)"/>
    <arg name="distance" value="$(arg distance)"/>
    <arg name="optical_frame" value="kinect_inner_left$(arg frame_suffix)"/>
  </include>
  <include unless="$(eval remote_camera == 'kinect_inner_right')" file="$(find cell_description)/launch/include/robot_filter.launch">
    <arg name="camera" value="kinect_inner_right"/>
    <arg name="manager" value="$(arg manager)"/>
    <arg name="config" value="$(arg config)"/>
    <arg name="camera_pipeline" value="$(arg camera_pipeline)"/>
    <arg name="distance" value="$(arg distance)"/>
    <arg name="optical_frame" value="kinect_inner_right$(arg frame_suffix)"/>
  </include>
  <include if="$(arg distance)" file="$(find cell_description)/launch/include/distance_fusion.launch">
    <arg name="manager" value="$(arg manager)"/>
    <arg name="config" value="$(arg config)"/>
    <arg name="key_file" value="$(arg key_file)"/>
    <arg name="frame_suffix" value="$(arg frame_suffix)"/>
  </include>
</launch>
