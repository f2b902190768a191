cmake_minimum_required(VERSION 3.16)
project(safety_manager)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
add_compile_options(-Wall -Wextra)

find_package(catkin REQUIRED COMPONENTS cell_msgs diagnostic_updater nodelet pluginlib roscpp sensor_msgs std_msgs std_srvs)

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES safety_manager_core
  CATKIN_DEPENDS cell_msgs diagnostic_updater nodelet pluginlib roscpp sensor_msgs std_msgs std_srvs
)

include_directories(include ${catkin_INCLUDE_DIRS})

# ROS-free core: the rules as a state machine.
add_library(safety_manager_core src/safety_logic.cpp)

# Thin nodelet layer
add_library(safety_manager_nodelets src/nodelets/safety_manager_nodelet.cpp)
target_link_libraries(safety_manager_nodelets safety_manager_core ${catkin_LIBRARIES})
add_dependencies(safety_manager_nodelets ${catkin_EXPORTED_TARGETS})

install(FILES nodelet_plugins.xml DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
install(TARGETS safety_manager_core safety_manager_nodelets ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION})
install(DIRECTORY include/${PROJECT_NAME}/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  catkin_add_gtest(test_safety_logic test/test_safety_logic.cpp)
  target_link_libraries(test_safety_logic safety_manager_core gtest_main)
endif()
