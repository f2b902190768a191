# diagnostic_aggregator analyzers for the cell (aggregator_node's ~analyzers; the package is not
# in Debian, so the cell does not start one itself: load this with `rosparam load` where it is
# installed, e.g. on the second host or an operator's machine). Every nodelet reports under its own
# name ("kinect_inner_left_robot_filter: kinect_inner_left depth health", the node name without its slash), so each group matches
# by the nodelets' names. test/fuzz_inputs.test checks that every status the cell publishes falls
# into exactly one group here.
analyzers:
  depth:
    type: diagnostic_aggregator/AnalyzerGroup
    path: Depth pipeline (inner cameras)
    analyzers:
      inner_left:
        type: diagnostic_aggregator/GenericAnalyzer
        path: Inner left camera
        startswith: ['kinect_inner_left_']
      inner_right:
        type: diagnostic_aggregator/GenericAnalyzer
        path: Inner right camera
        startswith: ['kinect_inner_right_']
      fusion:
        type: diagnostic_aggregator/GenericAnalyzer
        path: Distance fusion
        startswith: ['distance_fusion']
  scanners:
    type: diagnostic_aggregator/GenericAnalyzer
    path: Laser scanners
    startswith: ['scanner_zones']
  safety:
    type: diagnostic_aggregator/GenericAnalyzer
    path: Safety manager
    startswith: ['safety_manager']
  gestures:
    type: diagnostic_aggregator/GenericAnalyzer
    path: Gestures (outer cameras)
    startswith: ['gesture_tracker_', 'gesture_commander']
  devices:
    type: diagnostic_aggregator/GenericAnalyzer
    path: Devices (launch/hardware.launch's adapters, the robot interface)
    startswith: ['joint_states_relay', 'robot_status_relay', 'cell_io_relay', 'safe_io_relay', 'kinect_outer_left_depth_input',
                 'kinect_outer_right_depth_input', 'robot_interface']
