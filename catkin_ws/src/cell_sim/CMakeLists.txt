cmake_minimum_required(VERSION 3.16)
project(cell_sim)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
add_compile_options(-Wall -Wextra)

find_package(catkin REQUIRED COMPONENTS cell_model cell_msgs geometry_msgs nodelet pluginlib roscpp sensor_msgs tf2_ros)
find_package(yaml-cpp REQUIRED)

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES cell_sim_core
  CATKIN_DEPENDS cell_model cell_msgs geometry_msgs nodelet pluginlib roscpp sensor_msgs tf2_ros
)

include_directories(include ${catkin_INCLUDE_DIRS})

# ROS-free core
add_library(cell_sim_core
  src/joint_path.cpp
  src/robot_controller.cpp
  src/robot_program.cpp
)
target_link_libraries(cell_sim_core ${cell_model_LIBRARIES})

# Thin nodelet layer
add_library(cell_sim_nodelets src/nodelets/demo_motion.cpp)
target_link_libraries(cell_sim_nodelets cell_sim_core ${catkin_LIBRARIES} yaml-cpp)
add_dependencies(cell_sim_nodelets ${catkin_EXPORTED_TARGETS})

install(TARGETS cell_sim_core cell_sim_nodelets
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION})
install(DIRECTORY include/${PROJECT_NAME}/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})
install(FILES nodelet_plugins.xml DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  catkin_add_gtest(test_joint_path test/test_joint_path.cpp)
  target_link_libraries(test_joint_path cell_sim_core gtest_main)
  catkin_add_gtest(test_robot_controller test/test_robot_controller.cpp)
  target_link_libraries(test_robot_controller cell_sim_core gtest_main)
endif()
