cmake_minimum_required(VERSION 3.16)
project(safety_manager)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
add_compile_options(-Wall -Wextra)

find_package(catkin REQUIRED COMPONENTS cell_model cell_msgs diagnostic_updater nodelet pluginlib roscpp safety_channel sensor_msgs std_msgs)

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES safety_manager_core
  CATKIN_DEPENDS cell_model cell_msgs diagnostic_updater nodelet pluginlib roscpp safety_channel sensor_msgs std_msgs
)

include_directories(include ${catkin_INCLUDE_DIRS})

# ROS-free core: the rules as a state machine, the persisted latch, the event log's writer thread.
find_package(Threads REQUIRED)
add_library(safety_manager_core src/config.cpp src/safety_logic.cpp src/state_file.cpp src/event_log.cpp)
target_link_libraries(safety_manager_core Threads::Threads ${cell_model_LIBRARIES})

# Thin nodelet layer
add_library(safety_manager_nodelets src/nodelets/safety_manager_nodelet.cpp)
target_link_libraries(safety_manager_nodelets safety_manager_core ${catkin_LIBRARIES})
add_dependencies(safety_manager_nodelets ${catkin_EXPORTED_TARGETS})

# `rosrun safety_manager safety_request reset | phase P`: a signed request on the black channel.
add_executable(safety_request src/tools/safety_request.cpp)
target_link_libraries(safety_request ${catkin_LIBRARIES})
add_dependencies(safety_request ${catkin_EXPORTED_TARGETS})

install(FILES nodelet_plugins.xml DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
install(TARGETS safety_manager_core safety_manager_nodelets safety_request RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION} ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION})
install(DIRECTORY include/${PROJECT_NAME}/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  catkin_add_gtest(test_safety_logic test/test_safety_logic.cpp)
  target_link_libraries(test_safety_logic safety_manager_core gtest_main)
  catkin_add_gtest(test_safety_manager_config test/test_config.cpp)
  target_link_libraries(test_safety_manager_config safety_manager_core gtest_main)
  target_compile_definitions(test_safety_manager_config PRIVATE CONFIG_DIR="${CMAKE_CURRENT_SOURCE_DIR}/../../../config")
  catkin_add_gtest(test_state_file test/test_state_file.cpp)
  target_link_libraries(test_state_file safety_manager_core gtest_main)
  catkin_add_gtest(test_event_log test/test_event_log.cpp)
  target_link_libraries(test_event_log safety_manager_core gtest_main)
endif()
