cmake_minimum_required(VERSION 3.16)
project(depth_safety)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
add_compile_options(-Wall -Wextra)

find_package(catkin REQUIRED COMPONENTS cell_model cell_msgs depth_render diagnostic_updater geometry_msgs message_filters
  nodelet pluginlib roscpp safety_channel sensor_msgs tf2_eigen tf2_ros visualization_msgs)
find_package(OpenCV REQUIRED COMPONENTS core imgproc)
set(core_include_dirs ${catkin_INCLUDE_DIRS})
set(core_libraries ${catkin_LIBRARIES})
if(CATKIN_ENABLE_TESTING)
  # The tests and the benchmark use the simulator as the reference.
  find_package(cell_sim REQUIRED)
endif()

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES depth_safety_core
  CATKIN_DEPENDS cell_model cell_msgs depth_render diagnostic_updater geometry_msgs message_filters nodelet pluginlib roscpp safety_channel
    sensor_msgs tf2_eigen tf2_ros visualization_msgs
)

include_directories(include ${core_include_dirs} ${OpenCV_INCLUDE_DIRS})

# ROS-free core
add_library(depth_safety_core src/camera_pipeline.cpp src/calibration_check.cpp src/config.cpp src/depth_distance.cpp src/distance_fusion.cpp src/joint_history.cpp src/robot_depth_model.cpp)
# OpenMP's simd pragmas only (no runtime): the inner distance loop is a min-reduction.
target_compile_options(depth_safety_core PRIVATE -fopenmp-simd)
target_link_libraries(depth_safety_core ${cell_model_LIBRARIES} ${depth_render_LIBRARIES} ${OpenCV_LIBRARIES})

# Thin nodelet layer
add_library(depth_safety_nodelets src/nodelets/robot_render.cpp src/nodelets/robot_filter.cpp src/nodelets/distance.cpp
  src/nodelets/camera_pipeline_nodelet.cpp src/nodelets/distance_fusion.cpp src/nodelets/latency_probe.cpp src/nodelets/depth_input.cpp)
target_link_libraries(depth_safety_nodelets depth_safety_core ${core_libraries})
add_dependencies(depth_safety_nodelets ${catkin_EXPORTED_TARGETS})

install(FILES nodelet_plugins.xml DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
install(TARGETS depth_safety_core depth_safety_nodelets ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION})
install(DIRECTORY include/${PROJECT_NAME}/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  include_directories(${cell_sim_INCLUDE_DIRS})
  catkin_add_gtest(test_depth_safety_config test/test_config.cpp)
  target_link_libraries(test_depth_safety_config depth_safety_core gtest_main)
  target_compile_definitions(test_depth_safety_config PRIVATE CONFIG_DIR="${CMAKE_CURRENT_SOURCE_DIR}/../../../config")
  catkin_add_gtest(test_robot_filter test/test_robot_filter.cpp)
  target_link_libraries(test_robot_filter depth_safety_core ${cell_sim_LIBRARIES} gtest_main)

  catkin_add_gtest(test_calibration_check test/test_calibration_check.cpp)
  target_link_libraries(test_calibration_check depth_safety_core ${cell_sim_LIBRARIES} gtest_main)

  catkin_add_gtest(test_camera_pipeline test/test_camera_pipeline.cpp)
  target_link_libraries(test_camera_pipeline depth_safety_core ${cell_sim_LIBRARIES} gtest_main)
  target_compile_definitions(test_camera_pipeline PRIVATE CONFIG_DIR="${CMAKE_CURRENT_SOURCE_DIR}/../../../config")

  catkin_add_gtest(test_render_info test/test_render_info.cpp)
  target_link_libraries(test_render_info depth_safety_core gtest_main)
  add_dependencies(test_render_info ${catkin_EXPORTED_TARGETS})

  catkin_add_gtest(test_depth_distance test/test_depth_distance.cpp)
  target_link_libraries(test_depth_distance depth_safety_core gtest_main)

  catkin_add_gtest(test_distance_fusion test/test_distance_fusion.cpp)
  target_link_libraries(test_distance_fusion depth_safety_core gtest_main)

  # Benchmark (not run by the tests): ./cell env rosrun depth_safety bench_robot_filter
  add_executable(bench_robot_filter src/bench/bench_robot_filter.cpp)
  target_link_libraries(bench_robot_filter depth_safety_core ${cell_sim_LIBRARIES})
  # Benchmark and accuracy report: ./cell env rosrun depth_safety bench_distance
  add_executable(bench_distance src/bench/bench_distance.cpp)
  target_link_libraries(bench_distance depth_safety_core ${cell_sim_LIBRARIES})
  # The kernels side by side (Google Benchmark): ./cell bench. The PCL KD-tree peer when PCL is
  # there (./cell bench installs libpcl-dev; the cell itself does not need it).
  find_package(benchmark REQUIRED)
  find_package(PCL 1.10 QUIET COMPONENTS common kdtree)
  add_executable(bench_kernels src/bench/bench_kernels.cpp)
  target_link_libraries(bench_kernels depth_safety_core ${cell_sim_LIBRARIES} benchmark::benchmark)
  if(PCL_FOUND)
    target_compile_definitions(bench_kernels PRIVATE CELL_HAVE_PCL)
    target_include_directories(bench_kernels SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
    target_link_libraries(bench_kernels ${PCL_LIBRARIES})
  endif()
  install(TARGETS bench_robot_filter bench_distance bench_kernels RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
endif()
