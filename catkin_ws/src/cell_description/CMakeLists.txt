cmake_minimum_required(VERSION 3.16)
project(cell_description)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(catkin REQUIRED)
if(CATKIN_ENABLE_TESTING)
  find_package(catkin REQUIRED COMPONENTS cell_model cell_msgs cell_sim diagnostic_msgs geometry_msgs message_filters nodelet robot_interface roscpp rosgraph_msgs roslaunch rostest safety_channel sensor_msgs std_srvs tf2_msgs tf2_ros visualization_msgs)
  find_package(yaml-cpp REQUIRED)
endif()

catkin_package()

# urdf/, launch/, config/, rviz/ and test/ live here; the repository's top level links to them
# (roslaunch-check and rostest need a file's real path to lie inside its package).
get_filename_component(CELL_REPO_ROOT "${CMAKE_CURRENT_SOURCE_DIR}/../../.." REALPATH)

install(DIRECTORY config launch rviz urdf DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
catkin_install_python(PROGRAMS scripts/cell_status.py scripts/demo_operator.py DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  include_directories(${catkin_INCLUDE_DIRS})

  # roslaunch-check on every launch file.
  roslaunch_add_file_check(launch)
  roslaunch_add_file_check(launch/include)

  # The description itself: URDF, meshes, kinematics, limits, sensor frames, generator output.
  catkin_add_gtest(test_cell_description test/description/test_cell_description.cpp)
  target_link_libraries(test_cell_description ${catkin_LIBRARIES} yaml-cpp gtest_main)
  target_compile_definitions(test_cell_description PRIVATE CELL_REPO_ROOT="${CELL_REPO_ROOT}")

  # The install script names packages it cannot get.
  catkin_add_gtest(test_install_script test/description/test_install_script.cpp)
  target_link_libraries(test_install_script gtest_main)
  target_compile_definitions(test_install_script PRIVATE CELL_REPO_ROOT="${CELL_REPO_ROOT}")

  # catkin_lint on every package of the workspace.
  catkin_add_gtest(test_packaging test/description/test_packaging.cpp)
  target_link_libraries(test_packaging gtest_main)
  target_compile_definitions(test_packaging PRIVATE CELL_REPO_ROOT="${CELL_REPO_ROOT}")

  # Graph tests.
  add_rostest_gtest(test_tf_reaches_every_link test/tf_reaches_every_link.test test/nodes/tf_reaches_every_link.cpp)
  target_link_libraries(test_tf_reaches_every_link ${catkin_LIBRARIES})
  add_rostest_gtest(test_point_cloud_on_geometry test/point_cloud_xyz.test test/nodes/point_cloud_on_geometry.cpp)
  target_link_libraries(test_point_cloud_on_geometry ${catkin_LIBRARIES})
  add_rostest(test/sim_rates.test)
  add_rostest_gtest(test_robot_filter_in_the_graph test/robot_filter.test test/nodes/robot_filter_in_the_graph.cpp)
  target_link_libraries(test_robot_filter_in_the_graph ${catkin_LIBRARIES})
  add_rostest_gtest(test_robot_filter_bad_input test/robot_filter_bad_input.test test/nodes/robot_filter_bad_input.cpp)
  target_link_libraries(test_robot_filter_bad_input ${catkin_LIBRARIES})
  add_rostest_gtest(test_distance_contract test/distance_contract.test test/nodes/distance_contract.cpp)
  target_link_libraries(test_distance_contract ${catkin_LIBRARIES})
  add_rostest_gtest(test_distance_in_the_graph test/distance_in_the_graph.test test/nodes/distance_in_the_graph.cpp)
  target_link_libraries(test_distance_in_the_graph ${catkin_LIBRARIES})
  add_rostest_gtest(test_distance_discontinuity test/distance_discontinuity.test test/nodes/distance_discontinuity.cpp)
  target_link_libraries(test_distance_discontinuity ${catkin_LIBRARIES})
  add_rostest_gtest(test_robot_interface_in_the_graph test/robot_interface.test test/nodes/robot_interface_in_the_graph.cpp)
  target_link_libraries(test_robot_interface_in_the_graph ${catkin_LIBRARIES})
  # A second host (127.0.0.2) with the left inner camera's pipeline: fig. 18 decided as in one
  # process (the fig. 18 test node), and the link cut and restored.
  add_rostest(test/two_hosts.test DEPENDENCIES test_safety_fig18)
  add_rostest_gtest(test_two_hosts_link_loss test/two_hosts_link_loss.test test/nodes/two_hosts_link_loss.cpp)
  target_link_libraries(test_two_hosts_link_loss ${catkin_LIBRARIES})
  add_rostest_gtest(test_walkers_no_camera_fault test/walkers_no_camera_fault.test test/nodes/walkers_no_camera_fault.cpp)
  target_link_libraries(test_walkers_no_camera_fault ${catkin_LIBRARIES})
  add_rostest_gtest(test_render_ahead_matches test/render_ahead.test test/nodes/render_ahead_matches.cpp)
  target_link_libraries(test_render_ahead_matches ${catkin_LIBRARIES})
  add_rostest_gtest(test_scanner_zones_in_the_graph test/scanner_zones_in_the_graph.test test/nodes/scanner_zones_in_the_graph.cpp)
  target_link_libraries(test_scanner_zones_in_the_graph ${catkin_LIBRARIES})
  add_rostest_gtest(test_scanner_zones_bad_input test/scanner_zones_bad_input.test test/nodes/scanner_zones_bad_input.cpp)
  target_link_libraries(test_scanner_zones_bad_input ${catkin_LIBRARIES})
  add_rostest_gtest(test_safety_fig18 test/safety_fig18.test test/nodes/safety_fig18.cpp)
  target_link_libraries(test_safety_fig18 ${catkin_LIBRARIES})
  add_rostest_gtest(test_safety_fig19 test/safety_fig19.test test/nodes/safety_fig19.cpp)
  # The same figures on a real cell's layout (issue 18 item 4): the simulator emits the stock
  # drivers' topics and frames, the stack takes them through launch/hardware.launch's adapters.
  add_rostest(test/safety_fig18.test ARGS layout:=drivers DEPENDENCIES test_safety_fig18)
  add_rostest(test/safety_fig19.test ARGS layout:=drivers DEPENDENCIES test_safety_fig19)
  add_rostest(test/depth_input.test)
  add_rostest(test/frame_player.test)
  add_rostest(test/calibrate_check.test)
  target_link_libraries(test_safety_fig19 ${catkin_LIBRARIES})
  add_rostest_gtest(test_safety_manager_contract test/safety_manager_contract.test test/nodes/safety_manager_contract.cpp)
  target_link_libraries(test_safety_manager_contract ${catkin_LIBRARIES})
  # Python rostests: the rviz review; record and replay (fig. 18 live, then replay.launch on it).
  add_rostest(test/rviz_review.test)
  add_rostest(test/replay_matches_live.test)
  # Gesture tracking and commands in the graph (the acceptance figures: gesture_tracking's tests and gesture_eval).
  add_rostest(test/gestures_in_the_graph.test)
  # A whole polishing session (cell_process): the shipped strategy with the operator's
  # intervention (about 400 simulated seconds); and the database failing in the middle of one.
  add_rostest(test/process_session.test)
  add_rostest(test/process_db_failure.test)
  # The HMI in a real browser (cell_hmi; playwright-core and Debian's chromium), then killed.
  add_rostest(test/hmi_browser.test)
  add_rostest_gtest(test_lockstep_matches_core test/sim_lockstep.test test/nodes/lockstep_matches_core.cpp)
  target_link_libraries(test_lockstep_matches_core ${catkin_LIBRARIES})

  # The fault table (README, "Faults and reactions"): every fault of the simulator's list, in the
  # empty cell and with a person near the robot, and the documented reaction to it:
  # fault file, cell, first state after the onset, the state it ends in. The faults whose
  # reaction is the collaborative cap run in empty_cell_fast (programmed at 400 mm/s, above the
  # 250 mm/s cap, so that the cap has to slow the robot down).
  set(FAULT_TABLE
      "camera_silent empty_cell_fast COLLABORATIVE_CAP COLLABORATIVE_CAP"
      "camera_silent person_near EMERGENCY_STOP EMERGENCY_STOP"
      "camera_frozen empty_cell_fast COLLABORATIVE_CAP COLLABORATIVE_CAP"
      "camera_frozen person_near EMERGENCY_STOP EMERGENCY_STOP"
      "camera_low_rate empty_cell_fast COLLABORATIVE_CAP COLLABORATIVE_CAP"
      "camera_low_rate person_near EMERGENCY_STOP EMERGENCY_STOP"
      "camera_blinded empty_cell_fast COLLABORATIVE_CAP COLLABORATIVE_CAP"
      "camera_blinded person_near EMERGENCY_STOP EMERGENCY_STOP"
      "camera_drift empty_cell_fast COLLABORATIVE_CAP COLLABORATIVE_CAP"
      "camera_drift person_near EMERGENCY_STOP EMERGENCY_STOP"
      "joint_states_delay empty_cell_fast COLLABORATIVE_CAP COLLABORATIVE_CAP"
      "joint_states_delay person_near EMERGENCY_STOP EMERGENCY_STOP"
      "joint_states_stop empty_cell_fast COLLABORATIVE_CAP EMERGENCY_STOP"
      "joint_states_stop person_near EMERGENCY_STOP EMERGENCY_STOP"
      "scanner_silent empty_cell PROTECTIVE_STOP PROTECTIVE_STOP"
      "scanner_silent person_near PROTECTIVE_STOP PROTECTIVE_STOP")
  add_executable(test_fault_reaction EXCLUDE_FROM_ALL test/nodes/fault_reaction.cpp)
  target_include_directories(test_fault_reaction PRIVATE ${GTEST_INCLUDE_DIRS})
  target_link_libraries(test_fault_reaction ${catkin_LIBRARIES} ${GTEST_LIBRARIES})
  add_dependencies(tests test_fault_reaction)
  foreach(row ${FAULT_TABLE})
    separate_arguments(row)
    list(GET row 0 fault)
    list(GET row 1 cell)
    list(GET row 2 first)
    list(GET row 3 final)
    add_rostest(test/fault_reaction.test DEPENDENCIES test_fault_reaction
                ARGS fault:=${fault} cell:=${cell} first_state:=${first} final_state:=${final})
  endforeach()
  # A real cell's layout: the robot driver (200 Hz) and the door PLC (10 Hz) publish joint states
  # apart. Stopping either is a fault that names that publisher's joints, and not the other's.
  foreach(publisher robot doors)
    add_rostest(test/joint_states_split.test DEPENDENCIES test_fault_reaction ARGS publisher:=${publisher})
  endforeach()

  # Safety integrity: the attacks, the fuzz, the lost safety link.
  include(test/safety_integrity_tests.cmake)
endif()
