cmake_minimum_required(VERSION 3.16)
project(scanner_zones)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
add_compile_options(-Wall -Wextra)

find_package(catkin REQUIRED COMPONENTS cell_model cell_msgs diagnostic_updater geometry_msgs nodelet pluginlib
  roscpp safety_channel sensor_msgs std_msgs tf2_eigen tf2_ros visualization_msgs)
find_package(OpenCV REQUIRED COMPONENTS core imgproc)
find_package(yaml-cpp REQUIRED)
find_package(Boost REQUIRED)
if(CATKIN_ENABLE_TESTING)
  # The acceptance tests and the benchmark run the simulator's core.
  find_package(cell_sim REQUIRED)
endif()

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES scanner_zones_core
  CATKIN_DEPENDS cell_model cell_msgs diagnostic_updater geometry_msgs nodelet pluginlib roscpp safety_channel sensor_msgs
    std_msgs tf2_eigen tf2_ros visualization_msgs
  DEPENDS Boost
)

include_directories(include ${catkin_INCLUDE_DIRS} ${OpenCV_INCLUDE_DIRS} ${Boost_INCLUDE_DIRS})

# ROS-free core
add_library(scanner_zones_core src/geometry.cpp src/scan_points.cpp src/cell_reference.cpp src/detection.cpp src/zones.cpp
  src/scanner_zones.cpp)
target_link_libraries(scanner_zones_core ${cell_model_LIBRARIES} ${OpenCV_LIBRARIES} yaml-cpp)

# Thin nodelet layer
add_library(scanner_zones_nodelets src/nodelets/scanner_zones_nodelet.cpp)
target_link_libraries(scanner_zones_nodelets scanner_zones_core ${catkin_LIBRARIES})
add_dependencies(scanner_zones_nodelets ${catkin_EXPORTED_TARGETS})

install(FILES nodelet_plugins.xml DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
install(TARGETS scanner_zones_core scanner_zones_nodelets ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION})
install(DIRECTORY include/${PROJECT_NAME}/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  include_directories(${cell_sim_INCLUDE_DIRS})
  catkin_add_gtest(test_scanner_core test/test_scanner_core.cpp)
  target_link_libraries(test_scanner_core scanner_zones_core gtest_main)
  # The acceptance figures on the simulator: detection, the empty cell over 10 minutes.
  catkin_add_gtest(test_scanner_on_simulator test/test_scanner_on_simulator.cpp)
  target_link_libraries(test_scanner_on_simulator scanner_zones_core ${cell_sim_LIBRARIES} gtest_main)

  # Benchmark and accuracy report (not run by the tests): ./cell env rosrun scanner_zones bench_scanner_zones
  add_executable(bench_scanner_zones src/bench/bench_scanner_zones.cpp)
  target_link_libraries(bench_scanner_zones scanner_zones_core ${cell_sim_LIBRARIES})
  # The scanners' kernels (Google Benchmark), beside the depth pipeline's: ./cell bench
  find_package(benchmark REQUIRED)
  add_executable(bench_scan_kernels src/bench/bench_scan_kernels.cpp)
  target_link_libraries(bench_scan_kernels scanner_zones_core ${cell_sim_LIBRARIES} benchmark::benchmark)
  install(TARGETS bench_scanner_zones bench_scan_kernels RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
endif()
