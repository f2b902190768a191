cmake_minimum_required(VERSION 3.16)
project(gesture_tracking)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
add_compile_options(-Wall -Wextra)

find_package(catkin REQUIRED COMPONENTS cell_model cell_msgs cv_bridge human_model nodelet pluginlib roscpp safety_channel
  sensor_msgs std_msgs tf2_eigen tf2_ros visualization_msgs)
find_package(OpenCV REQUIRED COMPONENTS core)
find_package(yaml-cpp REQUIRED)
if(CATKIN_ENABLE_TESTING)
  # The acceptance tests and the evaluation run the simulator's core.
  find_package(cell_sim REQUIRED)
endif()

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES gesture_tracking_core
  CATKIN_DEPENDS cell_model cell_msgs cv_bridge human_model nodelet pluginlib roscpp safety_channel
    sensor_msgs std_msgs tf2_eigen tf2_ros visualization_msgs
)

include_directories(include ${catkin_INCLUDE_DIRS} ${OpenCV_INCLUDE_DIRS})

# ROS-free core
add_library(gesture_tracking_core src/person_segmentation.cpp src/skeleton_estimator.cpp src/people_tracker.cpp
  src/gesture_machine.cpp src/config.cpp)
target_link_libraries(gesture_tracking_core ${human_model_LIBRARIES} ${cell_model_LIBRARIES} ${OpenCV_LIBRARIES} yaml-cpp)

# Thin nodelet layer
add_library(gesture_tracking_nodelets src/nodelets/gesture_tracker.cpp src/nodelets/gesture_commander.cpp)
target_link_libraries(gesture_tracking_nodelets gesture_tracking_core ${catkin_LIBRARIES})
add_dependencies(gesture_tracking_nodelets ${catkin_EXPORTED_TARGETS})

install(FILES nodelet_plugins.xml DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
install(TARGETS gesture_tracking_core gesture_tracking_nodelets ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION})
install(DIRECTORY include/${PROJECT_NAME}/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  include_directories(${cell_sim_INCLUDE_DIRS})
  catkin_add_gtest(test_gesture_core test/test_gesture_core.cpp)
  target_link_libraries(test_gesture_core gesture_tracking_core gtest_main)
  # The acceptance figures on the simulator, a reduced set (the whole set: gesture_eval).
  catkin_add_gtest(test_gestures_on_simulator test/test_gestures_on_simulator.cpp)
  target_link_libraries(test_gestures_on_simulator gesture_tracking_core ${cell_sim_LIBRARIES} gtest_main)
  # Evaluation and benchmark (not run by the tests): ./cell env rosrun gesture_tracking gesture_eval
  add_executable(gesture_eval src/bench/gesture_eval.cpp)
  target_link_libraries(gesture_eval gesture_tracking_core ${cell_sim_LIBRARIES})
  install(TARGETS gesture_eval RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
endif()
