cmake_minimum_required(VERSION 3.16)
project(cell_sim)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
add_compile_options(-Wall -Wextra)

find_package(catkin REQUIRED COMPONENTS cell_model cell_msgs cell_process depth_render geometry_msgs human_model nodelet pluginlib roscpp safety_channel
  rosbag_storage rosgraph_msgs sensor_msgs std_msgs std_srvs tf2_ros topic_tools visualization_msgs)
find_package(yaml-cpp REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc)
find_package(PkgConfig REQUIRED)
pkg_check_modules(BULLET REQUIRED bullet)

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES cell_sim_core
  CATKIN_DEPENDS cell_model cell_msgs depth_render geometry_msgs human_model nodelet pluginlib roscpp safety_channel rosbag_storage rosgraph_msgs
    sensor_msgs std_msgs std_srvs tf2_ros topic_tools visualization_msgs
)

include_directories(include ${catkin_INCLUDE_DIRS} ${BULLET_INCLUDE_DIRS} ${OpenCV_INCLUDE_DIRS})

# ROS-free core
add_library(cell_sim_core
  src/cell_simulator.cpp
  src/cell_world.cpp
  src/person_timeline.cpp
  src/robot_controller.cpp
  src/robot_program.cpp
  src/scenario.cpp
  src/sensor_models.cpp
)
target_link_libraries(cell_sim_core ${cell_model_LIBRARIES} ${human_model_LIBRARIES} ${depth_render_LIBRARIES}
  ${BULLET_LIBRARIES} ${OpenCV_LIBRARIES} yaml-cpp)

# Benchmark (not run by the tests): ./cell env rosrun cell_sim bench_simulator
add_executable(bench_simulator src/bench/bench_simulator.cpp)
target_link_libraries(bench_simulator cell_sim_core)

# Thin nodelet layer
add_library(cell_sim_nodelets src/nodelets/simulator.cpp src/nodelets/frame_player.cpp)
target_link_libraries(cell_sim_nodelets cell_sim_core ${catkin_LIBRARIES} yaml-cpp)
add_dependencies(cell_sim_nodelets ${catkin_EXPORTED_TARGETS})

install(TARGETS cell_sim_core cell_sim_nodelets bench_simulator
  RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION}
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION})
install(DIRECTORY include/${PROJECT_NAME}/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})
install(FILES nodelet_plugins.xml DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  foreach(t test_robot_controller test_sensor_models test_scenario test_cell_simulator test_program_interface test_stamp_order)
    catkin_add_gtest(${t} test/${t}.cpp)
    target_link_libraries(${t} cell_sim_core gtest_main)
  endforeach()
endif()
