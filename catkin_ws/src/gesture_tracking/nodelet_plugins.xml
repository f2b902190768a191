<library path="lib/libgesture_tracking_nodelets">
  <class name="gesture_tracking/GestureTracker" type="gesture_tracking::GestureTrackerNodelet" base_class_type="nodelet::Nodelet">
    <description>People, skeletons and hand states in front of one outer camera's door, from depth alone (paper section 7.1).</description>
  </class>
  <class name="gesture_tracking/GestureCommander" type="gesture_tracking::GestureCommanderNodelet" base_class_type="nodelet::Nodelet">
    <description>The gesture state machine over the outer cameras' people: commands to the safety manager.</description>
  </class>
</library>
