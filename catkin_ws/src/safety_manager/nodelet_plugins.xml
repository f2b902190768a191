<library path="lib/libsafety_manager_nodelets">
  <class name="safety_manager/SafetyManager" type="safety_manager::SafetyManagerNodelet" base_class_type="nodelet::Nodelet">
    <description>The cell's Safety PLC and SafeMove logic: speed command, safety state, events.</description>
  </class>
</library>
