<library path="lib/librobot_interface_nodelets">
  <class name="robot_interface/Relay" type="robot_interface::Relay" base_class_type="nodelet::Nodelet">
    <description>A real cell's device topics (robot driver, door PLC) under the names the stack reads, any message type.</description>
  </class>
</library>
